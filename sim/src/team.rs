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

use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::atomic::{AtomicPtr, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex, OnceLock};
use std::time::{Duration, Instant};

/// How long a helper spins with nothing to do before it sleeps.
const SPIN: Duration = Duration::from_micros(200);

/// One pass: runs chunk `c`.
type Chunk<'a> = dyn Fn(usize) + Sync + 'a;

/// The pass being run: the chunks and thread k's share of them,
/// `split[k]..split[k + 1]` (valid until every helper has said it is done).
struct Pass<'a> {
    run: &'a Chunk<'a>,
    split: &'a [usize],
}

/// Most threads a team has (a larger count gets this many).
pub const MAX_THREADS: usize = 256;

/// An atomic on its own cache line (a write to one does not disturb the others).
#[repr(align(128))]
struct Line(AtomicU64);

/// A helper's report, on its own cache line: the last epoch it finished
/// and how long its share of that pass took (ns).
#[repr(align(128))]
struct Done {
    epoch: AtomicU64,
    busy: AtomicU64,
}

pub struct Team {
    threads: usize,
    /// The epoch of the current pass (helpers watch it); the pass is
    /// published before it.
    state: Line,
    pass: AtomicPtr<Pass<'static>>,
    /// Each helper's report (index 0 unused).
    done: Vec<Done>,
    panicked: Mutex<Option<Box<dyn std::any::Any + Send>>>,
    /// One caller at a time; others run their pass on their own.
    busy: Mutex<()>,
    sleepers: AtomicUsize,
    wake: (Mutex<()>, Condvar),
}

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
            state: Line(AtomicU64::new(0)),
            pass: AtomicPtr::new(std::ptr::null_mut()),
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
            all.for_each(run);
            return;
        };
        let pass = Pass { run, split };
        // SAFETY: the pointer is published for this pass only; helpers
        // dereference it only for an epoch they have not finished, and this
        // function returns only when every helper has finished this epoch.
        let erased = &pass as *const Pass<'_> as *mut Pass<'static>;
        self.pass.store(erased, Ordering::Relaxed);
        let epoch = self.state.0.load(Ordering::Relaxed).wrapping_add(1);
        self.state.0.store(epoch, Ordering::SeqCst);
        if self.sleepers.load(Ordering::SeqCst) > 0 {
            let _lock = self.wake.0.lock().unwrap_or_else(|e| e.into_inner());
            self.wake.1.notify_all();
        }
        let start = Instant::now();
        self.run_share(&pass, 0);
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

    /// Runs thread `me`'s share of `pass`, keeping a panic for the caller.
    fn run_share(&self, pass: &Pass<'_>, me: usize) {
        for c in pass.split[me]..pass.split[me + 1] {
            if let Err(p) = catch_unwind(AssertUnwindSafe(|| (pass.run)(c))) {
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
                let e = self.state.0.load(Ordering::Acquire);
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
                        .wait_while(lock, |_| self.state.0.load(Ordering::SeqCst) == seen)
                        .unwrap_or_else(|e| e.into_inner());
                    self.sleepers.fetch_sub(1, Ordering::SeqCst);
                }
            };
            seen = epoch;
            // SAFETY: the caller published the pass before the epoch, and
            // waits for this helper's "done" of this epoch before it returns.
            let pass = unsafe { &*self.pass.load(Ordering::Acquire) };
            let start = Instant::now();
            self.run_share(pass, me);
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
