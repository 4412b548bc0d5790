//! A team of spinning helper threads for the per-step parallel passes.
//!
//! A step of a 2000-disc column takes tens of microseconds and runs three
//! parallel passes; a rayon worker that has gone to sleep between two of
//! them takes about as long to wake as the pass itself. A team's helpers
//! spin on the team's state between passes (and sleep only after [`SPIN`]
//! of nothing to do), so a pass starts on every core at once.
//!
//! A pass is `count` chunks cut into one contiguous share per thread (the
//! caller's first), given by the caller: no chunk is handed over between
//! threads, so each thread keeps the same grains, in its own cache, pass
//! after pass, and a pass costs one announcement and one "done" per helper
//! (each a single cache line crossing cores). Balancing the shares is the
//! caller's job ([`even_split`] when the chunks cost the same). Each
//! chunk's result goes to its own index, so which thread ran a chunk never
//! changes the results.

use std::cell::UnsafeCell;
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex, OnceLock};
use std::time::{Duration, Instant};

/// How long a helper spins with nothing to do before it sleeps.
const SPIN: Duration = Duration::from_micros(200);

/// One pass: runs chunk `c`.
type Chunk<'a> = dyn Fn(usize) + Sync + 'a;

/// Most threads a team has (a larger count gets this many).
pub const MAX_THREADS: usize = 256;

/// Split entries a posted pass carries itself: teams of up to seven
/// threads; a larger team's helpers read the caller's split.
const POSTED_SPLIT: usize = 8;

/// A pass as the caller posts it: the chunks and thread k's share of them,
/// `split[k]..split[k + 1]` (valid until every helper has said it is done).
#[derive(Clone, Copy)]
struct Posted {
    run: *const Chunk<'static>,
    /// `split[..=threads]` when it fits ([`POSTED_SPLIT`]).
    split: [usize; POSTED_SPLIT],
    /// The caller's split, for larger teams.
    caller_split: *const usize,
}

impl Posted {
    /// Thread `me`'s chunks.
    ///
    /// # Safety
    /// `caller_split` must still point at the pass's split when the team
    /// has more threads than the posted split holds.
    unsafe fn share(&self, me: usize, threads: usize) -> std::ops::Range<usize> {
        if threads < POSTED_SPLIT {
            self.split[me]..self.split[me + 1]
        } else {
            // SAFETY: the caller's split has threads + 1 entries (the caller's promise).
            unsafe { *self.caller_split.add(me)..*self.caller_split.add(me + 1) }
        }
    }
}

/// The epoch of the current pass (helpers watch it) and the pass itself,
/// in one 128-byte line pair: a helper that sees a new epoch finds what it
/// needs to start in the same line. (With the pass's pointer beside the
/// epoch, the pass on the caller's stack and its split elsewhere, a helper
/// fetched three more lines from the caller's core, one after another.)
#[repr(C, align(128))]
struct Mailbox {
    epoch: AtomicU64,
    /// Written by the caller before it publishes `epoch` and only after
    /// every helper has reported the previous epoch done; read by helpers
    /// after they see `epoch`.
    posted: UnsafeCell<Posted>,
}

const _: () = assert!(std::mem::size_of::<Mailbox>() == 128);

/// A helper's report, on its own cache line: the last epoch it finished
/// and how long its share of that pass took (ns).
#[repr(align(128))]
struct Done {
    epoch: AtomicU64,
    busy: AtomicU64,
}

pub struct Team {
    threads: usize,
    mailbox: Mailbox,
    /// Each helper's report (index 0 unused).
    done: Vec<Done>,
    panicked: Mutex<Option<Box<dyn std::any::Any + Send>>>,
    /// One caller at a time; others run their pass on their own.
    busy: Mutex<()>,
    sleepers: AtomicUsize,
    wake: (Mutex<()>, Condvar),
}

// SAFETY: the mailbox's posted pass is written by the one caller holding
// `busy`, only while no helper reads it (before the epoch that announces it
// and after every helper has reported the epoch before), and read by
// helpers only after the epoch (Release/Acquire); its pointers are used
// only during the pass they were posted for.
unsafe impl Sync for Team {}

/// Shares of `count` chunks for `threads` threads as even as whole chunks allow:
/// thread k gets `split[k]..split[k + 1]`.
fn even_split(count: usize, threads: usize, split: &mut [usize]) {
    for (k, s) in split[..=threads].iter_mut().enumerate() {
        *s = k * count / threads;
    }
}

impl Team {
    /// The team for `threads` threads in all (the caller and threads − 1
    /// helpers, at most [`MAX_THREADS`]), started on first use and kept for
    /// the process. Called for every pass: after the first call a lookup is
    /// one atomic load.
    pub fn get(threads: usize) -> &'static Team {
        static TEAMS: [OnceLock<&'static Team>; MAX_THREADS] = [const { OnceLock::new() }; MAX_THREADS];
        let threads = threads.clamp(1, MAX_THREADS);
        TEAMS[threads - 1].get_or_init(|| {
            let team: &'static Team = Box::leak(Box::new(Team::new(threads)));
            for k in 1..threads {
                let spawned = std::thread::Builder::new()
                    .name(format!("team-{threads}-{k}"))
                    .spawn(move || team.help(k));
                if spawned.is_err() {
                    // Fewer helpers than asked: a team that cannot run its
                    // shares runs none (the helpers started sleep on it).
                    return Box::leak(Box::new(Team::new(1)));
                }
            }
            team
        })
    }

    /// A team's state for `threads` threads, with no helper started.
    fn new(threads: usize) -> Team {
        Team {
            threads,
            mailbox: Mailbox {
                epoch: AtomicU64::new(0),
                posted: UnsafeCell::new(Posted {
                    run: std::ptr::null::<fn(usize)>() as *const Chunk<'static>,
                    split: [0; POSTED_SPLIT],
                    caller_split: std::ptr::null(),
                }),
            },
            done: (0..threads)
                .map(|_| Done {
                    epoch: AtomicU64::new(0),
                    busy: AtomicU64::new(0),
                })
                .collect(),
            panicked: Mutex::new(None),
            busy: Mutex::new(()),
            sleepers: AtomicUsize::new(0),
            wake: (Mutex::new(()), Condvar::new()),
        }
    }

    /// Number of threads of the team (the caller included).
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Runs chunks `0..count` of `run`, split evenly over the team.
    pub fn run(&self, count: usize, run: &(dyn Fn(usize) + Sync)) {
        let mut split = [0; MAX_THREADS + 1];
        even_split(count, self.threads, &mut split);
        self.run_split(&split[..=self.threads], run, &mut []);
    }

    /// Runs the chunks `split[0]..split[threads]` of `run`, thread k those of
    /// `split[k]..split[k + 1]` (the caller is thread 0), or all on the
    /// caller when the team is busy with another caller's pass. Returns when
    /// every chunk is done; a panic in a chunk is raised here once all
    /// chunks have finished. When `busy` holds one entry per thread, each
    /// thread's time on its share is added to it (none when run alone).
    pub fn run_split(&self, split: &[usize], run: &(dyn Fn(usize) + Sync), busy: &mut [Duration]) {
        assert!(split.len() == self.threads + 1 && split.windows(2).all(|w| w[0] <= w[1]));
        let all = split[0]..split[self.threads];
        let guard = if self.threads > 1 && all.len() > 1 {
            self.busy.try_lock().ok()
        } else {
            None
        };
        let Some(_guard) = guard else {
            // Alone on the caller, panics deferred as the team defers them.
            let mut panicked = None;
            for c in all {
                if let Err(p) = catch_unwind(AssertUnwindSafe(|| run(c))) {
                    panicked.get_or_insert(p);
                }
            }
            if let Some(p) = panicked {
                resume_unwind(p);
            }
            return;
        };
        // SAFETY: the same fat pointer with its lifetime erased: helpers
        // call it only for this pass's epoch, and this function returns only
        // when every helper has finished that epoch.
        let run_erased = unsafe { std::mem::transmute::<*const Chunk<'_>, *const Chunk<'static>>(run) };
        let mut posted = Posted {
            run: run_erased,
            split: [0; POSTED_SPLIT],
            caller_split: split.as_ptr(),
        };
        if self.threads < POSTED_SPLIT {
            posted.split[..split.len()].copy_from_slice(split);
        }
        // SAFETY: no helper reads the posted pass now (see `Team`'s Sync).
        unsafe { *self.mailbox.posted.get() = posted };
        let epoch = self.mailbox.epoch.load(Ordering::Relaxed).wrapping_add(1);
        self.mailbox.epoch.store(epoch, Ordering::SeqCst);
        if self.sleepers.load(Ordering::SeqCst) > 0 {
            let _lock = self.wake.0.lock().unwrap_or_else(|e| e.into_inner());
            self.wake.1.notify_all();
        }
        let start = Instant::now();
        self.run_share(run, split[0]..split[1]);
        let own = start.elapsed();
        for done in &self.done[1..] {
            while done.epoch.load(Ordering::Acquire) != epoch {
                std::hint::spin_loop();
            }
        }
        if busy.len() == self.threads {
            busy[0] += own;
            for (b, done) in busy[1..].iter_mut().zip(&self.done[1..]) {
                *b += Duration::from_nanos(done.busy.load(Ordering::Relaxed));
            }
        }
        if let Some(p) = self.panicked.lock().unwrap_or_else(|e| e.into_inner()).take() {
            resume_unwind(p);
        }
    }

    /// Runs chunks `chunks` of `run`, keeping a panic for the caller.
    fn run_share(&self, run: &Chunk<'_>, chunks: std::ops::Range<usize>) {
        for c in chunks {
            if let Err(p) = catch_unwind(AssertUnwindSafe(|| run(c))) {
                self.panicked.lock().unwrap_or_else(|e| e.into_inner()).get_or_insert(p);
            }
        }
    }

    /// A helper's life: run its share of every pass, spin between passes,
    /// sleep after [`SPIN`] idle.
    fn help(&self, me: usize) {
        // Epochs start at 1: a helper that starts late still runs the first pass.
        let mut seen = 0;
        loop {
            let since = Instant::now();
            let mut spins = 0u32;
            let epoch = loop {
                let e = self.mailbox.epoch.load(Ordering::Acquire);
                if e != seen {
                    break e;
                }
                std::hint::spin_loop();
                spins = spins.wrapping_add(1);
                if spins.is_multiple_of(64) && since.elapsed() > SPIN {
                    let lock = self.wake.0.lock().unwrap_or_else(|e| e.into_inner());
                    self.sleepers.fetch_add(1, Ordering::SeqCst);
                    let _lock = self
                        .wake
                        .1
                        .wait_while(lock, |_| self.mailbox.epoch.load(Ordering::SeqCst) == seen)
                        .unwrap_or_else(|e| e.into_inner());
                    self.sleepers.fetch_sub(1, Ordering::SeqCst);
                }
            };
            seen = epoch;
            // SAFETY: the caller posted the pass before the epoch (seen with
            // Acquire), does not post again before this helper reports it
            // done, and waits for that before it returns (so `run` and the
            // caller's split are alive).
            let posted = unsafe { *self.mailbox.posted.get() };
            let (run, chunks) = unsafe { (&*posted.run, posted.share(me, self.threads)) };
            let start = Instant::now();
            self.run_share(run, chunks);
            let done = &self.done[me];
            done.busy.store(start.elapsed().as_nanos() as u64, Ordering::Relaxed);
            done.epoch.store(epoch, Ordering::Release);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_chunk_runs_once() {
        let team = Team::get(3);
        for count in [2, 3, 7, 100, 1000] {
            let runs: Vec<AtomicUsize> = (0..count).map(|_| AtomicUsize::new(0)).collect();
            for _ in 0..50 {
                team.run(count, &|c| {
                    runs[c].fetch_add(1, Ordering::Relaxed);
                });
            }
            assert!(runs.iter().all(|r| r.load(Ordering::Relaxed) == 50), "count {count}");
        }
    }

    /// A team larger than the posted split (its helpers read the caller's
    /// split) runs every chunk once too, with uneven shares.
    #[test]
    fn a_team_beyond_the_posted_split_runs_every_chunk_once() {
        let threads = POSTED_SPLIT + 1;
        let team = Team::get(threads);
        let count = 40;
        let runs: Vec<AtomicUsize> = (0..count).map(|_| AtomicUsize::new(0)).collect();
        let split: Vec<usize> = (0..=threads).map(|k| (k * k * count) / (threads * threads)).collect();
        let mut busy = vec![Duration::ZERO; threads];
        for _ in 0..10 {
            team.run_split(
                &split,
                &|c| {
                    runs[c].fetch_add(1, Ordering::Relaxed);
                },
                &mut busy,
            );
        }
        assert!(runs.iter().all(|r| r.load(Ordering::Relaxed) == 10));
    }

    #[test]
    fn uneven_shares_run_each_chunk_once_on_its_thread() {
        // A team no other test uses: a busy team runs the whole pass on the caller.
        let team = Team::get(4);
        let caller = std::thread::current().id();
        let on_caller: Vec<AtomicUsize> = (0..10).map(|_| AtomicUsize::new(0)).collect();
        let runs: Vec<AtomicUsize> = (0..10).map(|_| AtomicUsize::new(0)).collect();
        let mut busy = [Duration::ZERO; 4];
        team.run_split(
            &[0, 7, 8, 8, 10],
            &|c| {
                runs[c].fetch_add(1, Ordering::Relaxed);
                if std::thread::current().id() == caller {
                    on_caller[c].fetch_add(1, Ordering::Relaxed);
                }
            },
            &mut busy,
        );
        // The third thread had no chunk; the others report some time.
        assert!(busy[0] > Duration::ZERO && busy[1] > Duration::ZERO && busy[3] > Duration::ZERO);
        assert!(runs.iter().all(|r| r.load(Ordering::Relaxed) == 1));
        let mine: Vec<usize> = on_caller.iter().map(|r| r.load(Ordering::Relaxed)).collect();
        assert_eq!(mine, [1, 1, 1, 1, 1, 1, 1, 0, 0, 0]);
    }

    #[test]
    fn a_panicking_chunk_is_raised_to_the_caller_after_every_chunk_ran() {
        let team = Team::get(2);
        let ran = AtomicUsize::new(0);
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            team.run(64, &|c| {
                ran.fetch_add(1, Ordering::Relaxed);
                if c == 40 {
                    panic!("chunk 40");
                }
            })
        }));
        assert!(outcome.is_err());
        assert_eq!(ran.load(Ordering::Relaxed), 64);
        // The team still works afterwards.
        let sum = AtomicUsize::new(0);
        team.run(10, &|c| {
            sum.fetch_add(c, Ordering::Relaxed);
        });
        assert_eq!(sum.load(Ordering::Relaxed), 45);
    }
}
