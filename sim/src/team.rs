//! A team of spinning helper threads for the per-step parallel passes.
//!
//! A step of a 2000-disc column takes tens of microseconds and runs three
//! parallel passes; a rayon worker that has gone to sleep between two of
//! them takes about as long to wake as the pass itself. A team's helpers
//! spin on the team's state between passes (and sleep only after
//! [`SPIN`] of nothing to do), so a pass starts on every core at once.
//!
//! A pass is `count` chunks cut into one contiguous block per thread; each
//! thread claims the chunks of its own block first (so it keeps the same
//! grains, in its own cache, pass after pass), then those left in the
//! others'. Each chunk's result goes to its own index, so which thread ran a
//! chunk never changes the results. Measured against rayon's work stealing
//! on the 2000-disc bench column at two threads: 31.9 M particle-steps/s
//! against 28.4–30.5 M (one shared counter instead of blocks: 24 M).

use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::atomic::{AtomicPtr, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex, OnceLock};
use std::time::{Duration, Instant};

/// How long a helper spins with nothing to do before it sleeps.
const SPIN: Duration = Duration::from_micros(200);

/// One pass: runs chunk `c`.
type Chunk<'a> = dyn Fn(usize) + Sync + 'a;

/// The pass being run, behind a thin pointer (valid while its chunks are
/// not all claimed: the caller waits for every claimed chunk to finish).
struct Pass<'a> {
    run: &'a Chunk<'a>,
}

/// Most threads a team has (a larger count gets this many).
pub const MAX_THREADS: usize = 256;

/// Most chunks a pass can have on the team (more run on the caller alone).
const MAX_CHUNKS: usize = 0xffff;

/// A cursor word: epoch (32 bits, changes with every pass), the end of the
/// block of chunks (16 bits), the next chunk of it to claim (16 bits).
fn pack(epoch: u64, end: usize, next: usize) -> u64 {
    (epoch << 32) | ((end as u64) << 16) | next as u64
}

fn unpack(cursor: u64) -> (u64, usize, usize) {
    (
        cursor >> 32,
        ((cursor >> 16) & 0xffff) as usize,
        (cursor & 0xffff) as usize,
    )
}

/// A cursor on its own cache line (claims on one do not slow the others).
#[repr(align(128))]
struct Cursor(AtomicU64);

pub struct Team {
    /// The epoch of the current pass (helpers watch it).
    state: AtomicU64,
    /// Each thread's block of the pass's chunks, in thread order (the
    /// caller's first): a thread runs its own block first, so each thread
    /// keeps the same grains pass after pass, then helps with the others'.
    cursors: Vec<Cursor>,
    pass: AtomicPtr<Pass<'static>>,
    /// Chunks of the current pass finished (run or panicked).
    finished: AtomicUsize,
    panicked: Mutex<Option<Box<dyn std::any::Any + Send>>>,
    /// One caller at a time; others run their pass on their own.
    busy: Mutex<()>,
    sleepers: AtomicUsize,
    wake: (Mutex<()>, Condvar),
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
            let team: &'static Team = Box::leak(Box::new(Team {
                state: AtomicU64::new(0),
                cursors: (0..threads).map(|_| Cursor(AtomicU64::new(0))).collect(),
                pass: AtomicPtr::new(std::ptr::null_mut()),
                finished: AtomicUsize::new(0),
                panicked: Mutex::new(None),
                busy: Mutex::new(()),
                sleepers: AtomicUsize::new(0),
                wake: (Mutex::new(()), Condvar::new()),
            }));
            for k in 1..threads {
                let spawned = std::thread::Builder::new()
                    .name(format!("team-{threads}-{k}"))
                    .spawn(move || team.help(k));
                if spawned.is_err() {
                    // Fewer helpers only means fewer hands: the caller runs what is left.
                    break;
                }
            }
            team
        })
    }

    /// Runs chunks `0..count` of `run` on the team, or alone when the team
    /// is busy with another caller's pass. Returns when every chunk is done;
    /// a panic in a chunk is raised here once all chunks have finished.
    pub fn run(&self, count: usize, run: &(dyn Fn(usize) + Sync)) {
        let guard = if count > 1 && count <= MAX_CHUNKS {
            self.busy.try_lock().ok()
        } else {
            None
        };
        let Some(_guard) = guard else {
            (0..count).for_each(run);
            return;
        };
        let pass = Pass { run };
        self.finished.store(0, Ordering::Relaxed);
        // SAFETY: the pointer is published for this pass only; helpers
        // dereference it only after claiming one of its chunks, and this
        // function returns only when every chunk has finished.
        let erased = &pass as *const Pass<'_> as *mut Pass<'static>;
        self.pass.store(erased, Ordering::SeqCst);
        let epoch = self.state.load(Ordering::Relaxed).wrapping_add(1) & 0xffff_ffff;
        let threads = self.cursors.len();
        for (k, c) in self.cursors.iter().enumerate() {
            let (start, end) = (k * count / threads, (k + 1) * count / threads);
            c.0.store(pack(epoch, end, start), Ordering::SeqCst);
        }
        self.state.store(epoch, Ordering::SeqCst);
        if self.sleepers.load(Ordering::SeqCst) > 0 {
            let _lock = self.wake.0.lock().unwrap_or_else(|e| e.into_inner());
            self.wake.1.notify_all();
        }
        while self.claim_and_run(epoch, 0) {}
        while self.finished.load(Ordering::Acquire) < count {
            std::hint::spin_loop();
        }
        if let Some(p) = self.panicked.lock().unwrap_or_else(|e| e.into_inner()).take() {
            resume_unwind(p);
        }
    }

    /// Claims the next chunk of pass `epoch`, from thread `me`'s block
    /// first, then from the others', and runs it; false when none is left.
    fn claim_and_run(&self, epoch: u64, me: usize) -> bool {
        let threads = self.cursors.len();
        for k in (me..threads).chain(0..me) {
            let cursor = &self.cursors[k].0;
            let mut word = cursor.load(Ordering::Acquire);
            loop {
                let (e, end, next) = unpack(word);
                if e != epoch || next >= end {
                    break;
                }
                // Read before the claim: a successful claim proves the pass
                // was still this one (the pointer is stored before the
                // cursors that announce it), so the pointer read here is its own.
                let pass = self.pass.load(Ordering::Acquire);
                match cursor.compare_exchange_weak(word, word + 1, Ordering::AcqRel, Ordering::Acquire) {
                    Ok(_) => {
                        // SAFETY: chunk `next` of this pass is claimed and not
                        // finished, so the caller is still waiting and `pass` lives.
                        let run = unsafe { (*pass).run };
                        if let Err(p) = catch_unwind(AssertUnwindSafe(|| run(next))) {
                            self.panicked.lock().unwrap_or_else(|e| e.into_inner()).get_or_insert(p);
                        }
                        self.finished.fetch_add(1, Ordering::Release);
                        return true;
                    }
                    Err(now) => word = now,
                }
            }
        }
        false
    }

    /// A helper's life: take part in every pass, spin between passes, sleep after [`SPIN`] idle.
    fn help(&self, me: usize) {
        let mut seen = self.state.load(Ordering::Acquire);
        loop {
            let since = Instant::now();
            let mut spins = 0u32;
            let epoch = loop {
                let e = self.state.load(Ordering::Acquire);
                if e != seen {
                    break e;
                }
                std::hint::spin_loop();
                spins = spins.wrapping_add(1);
                if spins % 64 == 0 && since.elapsed() > SPIN {
                    let lock = self.wake.0.lock().unwrap_or_else(|e| e.into_inner());
                    self.sleepers.fetch_add(1, Ordering::SeqCst);
                    let _lock = self
                        .wake
                        .1
                        .wait_while(lock, |_| self.state.load(Ordering::SeqCst) == seen)
                        .unwrap_or_else(|e| e.into_inner());
                    self.sleepers.fetch_sub(1, Ordering::SeqCst);
                }
            };
            seen = epoch;
            while self.claim_and_run(epoch, me) {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_chunk_runs_once_whatever_thread_runs_it() {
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
