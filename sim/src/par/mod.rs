//! Thread machinery, no physics. Deterministic chunked loops: a pass over
//! `n` items is cut into chunks of a fixed size, each chunk's result is
//! stored at its index, and reductions over chunk results run in index
//! order. Results are therefore identical for any thread count (the
//! chunking never depends on it). The threads are a spinning [`team`];
//! [`alloc`] is the allocator that keeps large arrays apart.

pub mod alloc;
pub mod team;

use std::marker::PhantomData;
use std::ops::Range;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use crate::par::team::{MAX_THREADS, Team};

/// A mutable slice shared between the chunks of one pass, each chunk
/// touching only its own disjoint range. It borrows the slice mutably for
/// `'a`, so the slice outlives every range taken from it and nothing else
/// reaches the slice meanwhile.
pub struct Shared<'a, T> {
    ptr: *mut T,
    len: usize,
    slice: PhantomData<&'a mut [T]>,
}

// SAFETY: `Shared` is only handed to `for_each_chunk`, whose chunks cover
// disjoint index ranges, so no element is reached by two threads.
unsafe impl<T: Send> Send for Shared<'_, T> {}
unsafe impl<T: Send> Sync for Shared<'_, T> {}

impl<'a, T> Shared<'a, T> {
    pub fn new(slice: &'a mut [T]) -> Self {
        Shared {
            ptr: slice.as_mut_ptr(),
            len: slice.len(),
            slice: PhantomData,
        }
    }

    /// The sub-slice `range`.
    ///
    /// # Safety
    /// No two live sub-slices may overlap: callers take ranges of their own
    /// chunk only.
    #[allow(clippy::mut_from_ref)]
    #[inline(always)]
    pub unsafe fn range(&self, range: Range<usize>) -> &mut [T] {
        assert!(range.start <= range.end && range.end <= self.len);
        // SAFETY: in bounds (checked above); disjointness is the caller's promise.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(range.start), range.len()) }
    }
}

/// Three arrays of a pass shared alike (x, y and θ; a force's x, y and
/// torque; …): [`Shared`] three times, cut to the same range at once.
pub struct SharedTriple<'a, T>(Shared<'a, T>, Shared<'a, T>, Shared<'a, T>);

impl<'a, T> SharedTriple<'a, T> {
    pub fn new(a: &'a mut [T], b: &'a mut [T], c: &'a mut [T]) -> Self {
        SharedTriple(Shared::new(a), Shared::new(b), Shared::new(c))
    }

    /// The sub-slices `range` of the three arrays.
    ///
    /// # Safety
    /// As [`Shared::range`], for each of the three.
    #[allow(clippy::mut_from_ref)]
    #[inline(always)]
    pub unsafe fn range(&self, range: Range<usize>) -> (&mut [T], &mut [T], &mut [T]) {
        // SAFETY: the caller's promise, passed on.
        unsafe {
            (
                self.0.range(range.clone()),
                self.1.range(range.clone()),
                self.2.range(range),
            )
        }
    }
}

/// A request that every pass run on the calling thread alone for a while,
/// leaving the team's other cores to another thread of the process (the
/// recorder's writer, which would otherwise take a core from one of the
/// team's threads and keep the others waiting for it). Results are the
/// same either way. Clones share the request.
#[derive(Clone, Debug, Default)]
pub struct Alone(Arc<AtomicBool>);

impl Alone {
    pub fn set(&self, on: bool) {
        self.0.store(on, Ordering::Relaxed);
    }
    pub fn is_set(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// Number of chunks of size `chunk` covering `n` items.
pub fn chunk_count(n: usize, chunk: usize) -> usize {
    n.div_ceil(chunk)
}

/// How the items of the per-grain (or per-disc) passes are shared between
/// threads: thread k takes items `bounds[k]..bounds[k + 1]` in every pass,
/// so that each grain stays in one core's cache. Every [`REBALANCE`]
/// passes a boundary moves by one unit towards equal busy times (a core
/// that a neighbouring tenant slows takes fewer grains). Which thread runs
/// an item never changes the results.
#[derive(Clone, Debug)]
pub struct Shares {
    bounds: Vec<usize>,
    /// Granularity of a boundary (items): the chunk size of the passes.
    unit: usize,
    busy: Vec<Duration>,
    passes: u32,
    /// While set, passes run on one thread.
    alone: Alone,
    /// A pass's chunk split and busy times, kept between passes: arrays
    /// for [`MAX_THREADS`] on the stack were 6 KiB to clear every pass.
    pass_split: Vec<usize>,
    pass_busy: Vec<Duration>,
    /// Each thread's time in its shares of every pass so far (for reports).
    busy_total: Vec<Duration>,
}

/// Passes between two moves of the share boundaries.
pub const REBALANCE: u32 = 48;

impl Shares {
    /// Even shares of `n` items for `threads` threads, in whole units.
    pub fn new(threads: usize, n: usize, unit: usize) -> Self {
        let threads = threads.clamp(1, MAX_THREADS);
        let units = n.div_ceil(unit);
        let bounds = (0..=threads).map(|k| (k * units / threads * unit).min(n)).collect();
        Shares {
            bounds,
            unit,
            busy: vec![Duration::ZERO; threads],
            passes: 0,
            alone: Alone::default(),
            pass_split: vec![0; threads + 1],
            pass_busy: vec![Duration::ZERO; threads],
            busy_total: vec![Duration::ZERO; threads],
        }
    }

    /// Each thread's time in its shares of the passes run on the team so
    /// far (none for passes run on one thread).
    pub fn busy_total(&self) -> &[Duration] {
        &self.busy_total
    }

    /// The shares, run on one thread while `alone` is set.
    pub fn with_alone(mut self, alone: Alone) -> Self {
        self.alone = alone;
        self
    }

    /// The shares of a pass over `n` items in chunks of `chunk`, as chunk
    /// boundaries: thread k takes chunks `split[k]..split[k + 1]`. Returns
    /// the number of threads (1 when the pass is run on one: one thread
    /// asked, one chunk, shares made for another item count, or [`Alone`] set).
    pub fn chunk_split(&self, n: usize, chunk: usize, split: &mut [usize]) -> usize {
        let threads = self.busy.len();
        let count = chunk_count(n, chunk);
        if threads == 1 || count <= 1 || self.bounds[threads] != n || self.alone.is_set() {
            split[0] = 0;
            split[1] = count;
            return 1;
        }
        for (s, b) in split.iter_mut().zip(&self.bounds) {
            *s = (b + chunk / 2) / chunk;
        }
        split[threads] = count;
        threads
    }

    /// After a pass: adds its busy times, and every [`REBALANCE`] passes
    /// moves each boundary one unit from the busier thread to the other
    /// when their times per item differ by more than one unit's worth.
    fn record(&mut self, busy: &[Duration]) {
        for ((b, t), d) in self.busy.iter_mut().zip(&mut self.busy_total).zip(busy) {
            *b += *d;
            *t += *d;
        }
        self.passes += 1;
        if self.passes < REBALANCE {
            return;
        }
        let n = self.bounds[self.bounds.len() - 1];
        for k in 1..self.bounds.len() - 1 {
            let (left, right) = (self.busy[k - 1].as_secs_f64(), self.busy[k].as_secs_f64());
            let (lo, mid, hi) = (self.bounds[k - 1], self.bounds[k], self.bounds[k + 1]);
            // The time one unit costs the busier side; move only beyond it.
            let unit_time = |t: f64, items: usize| t * self.unit as f64 / items.max(1) as f64;
            if left > right + unit_time(left, mid - lo) && mid - lo > self.unit {
                self.bounds[k] = mid - self.unit;
            } else if right > left + unit_time(right, hi - mid) && hi - mid > self.unit {
                self.bounds[k] = (mid + self.unit).min(n);
            }
        }
        self.busy.iter_mut().for_each(|b| *b = Duration::ZERO);
        self.passes = 0;
    }
}

/// The share a chunk belongs to: its thread's index and the items of the share.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Share {
    pub index: usize,
    pub items: Range<usize>,
}

/// [`for_each_chunk`] with the threads' shares of `shares` (in items, cut
/// to whole chunks), whose boundaries then move with the measured times.
/// `f` gets each chunk's items and its [`Share`]; all chunks of a share run
/// in order on one thread (a pass run on one thread has one share).
pub fn for_each_share<R, F>(shares: &mut Shares, n: usize, chunk: usize, results: &mut [R], f: F)
where
    R: Send,
    F: Fn(Range<usize>, &Share) -> R + Sync,
{
    // Taken and put back (a pass that panics leaves empty ones, refilled here).
    let mut split = std::mem::take(&mut shares.pass_split);
    split.resize(shares.busy.len() + 1, 0);
    let threads = shares.chunk_split(n, chunk, &mut split);
    let team = Team::get(threads);
    if threads == 1 || team.threads() != threads {
        shares.pass_split = split;
        let whole = Share { index: 0, items: 0..n };
        return for_each_chunk(1, n, chunk, results, |r| f(r, &whole));
    }
    let count = chunk_count(n, chunk);
    let results = &mut results[..count];
    let range = |c: usize| c * chunk..((c + 1) * chunk).min(n);
    let share_of = |c: usize| {
        let index = (0..threads).rfind(|&k| split[k] <= c).unwrap_or(0);
        Share {
            index,
            items: split[index] * chunk..(split[index + 1] * chunk).min(n),
        }
    };
    let shared = Shared::new(results);
    let mut busy = std::mem::take(&mut shares.pass_busy);
    busy.clear();
    busy.resize(threads, Duration::ZERO);
    team.run_split(
        &split[..=threads],
        &|c| {
            // SAFETY: each chunk index is run once, so each result slot has one writer.
            let slot = unsafe { shared.range(c..c + 1) };
            slot[0] = f(range(c), &share_of(c));
        },
        &mut busy,
    );
    shares.record(&busy);
    shares.pass_split = split;
    shares.pass_busy = busy;
}

/// Runs `f` on every chunk of `0..n`, storing chunk c's result in
/// `results[c]` (which must hold `chunk_count(n, chunk)` items). Serial when
/// `threads == 1`, on the [`Team`] of `threads` threads otherwise.
pub fn for_each_chunk<R, F>(threads: usize, n: usize, chunk: usize, results: &mut [R], f: F)
where
    R: Send,
    F: Fn(Range<usize>) -> R + Sync,
{
    let count = chunk_count(n, chunk);
    let results = &mut results[..count];
    let range = |c: usize| c * chunk..((c + 1) * chunk).min(n);
    if threads == 1 || count == 1 {
        for (c, r) in results.iter_mut().enumerate() {
            *r = f(range(c));
        }
    } else {
        let shared = Shared::new(results);
        Team::get(threads).run(count, &|c| {
            // SAFETY: each chunk index is run once, so each result slot has one writer.
            let slot = unsafe { shared.range(c..c + 1) };
            slot[0] = f(range(c));
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A thread twice as slow per item loses one unit after [`REBALANCE`]
    /// passes, and equal times move nothing.
    #[test]
    fn a_boundary_moves_one_unit_towards_the_slower_thread() {
        let mut shares = Shares::new(2, 1000, 100);
        assert_eq!(shares.bounds, [0, 500, 1000]);
        let even = [Duration::from_micros(10), Duration::from_micros(10)];
        for _ in 0..REBALANCE {
            shares.record(&even);
        }
        assert_eq!(shares.bounds, [0, 500, 1000]);
        let slow_second = [Duration::from_micros(10), Duration::from_micros(20)];
        for _ in 0..REBALANCE - 1 {
            shares.record(&slow_second);
        }
        assert_eq!(shares.bounds, [0, 500, 1000], "moved before {REBALANCE} passes");
        shares.record(&slow_second);
        assert_eq!(shares.bounds, [0, 600, 1000]);
        let slow_first = [Duration::from_micros(20), Duration::from_micros(10)];
        for _ in 0..REBALANCE {
            shares.record(&slow_first);
        }
        assert_eq!(shares.bounds, [0, 500, 1000]);
        let mut split = [0; 3];
        assert_eq!(shares.chunk_split(1000, 100, &mut split), 2);
        assert_eq!(split, [0, 5, 10]);
        // The totals keep every pass's times across the three windows.
        assert_eq!(
            shares.busy_total(),
            [
                Duration::from_micros(10 + 10 + 20) * REBALANCE,
                Duration::from_micros(10 + 20 + 10) * REBALANCE
            ]
        );
    }
}
