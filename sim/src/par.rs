//! Deterministic chunked loops: a pass over `n` items is cut into chunks of
//! a fixed size, each chunk's result is stored at its index, and reductions
//! over chunk results run in index order. Results are therefore identical
//! for any thread count (the chunking never depends on it).

use std::ops::Range;

use crate::team::Team;

/// A mutable slice shared between the chunks of one pass, each chunk
/// touching only its own disjoint range.
pub struct Shared<T> {
    ptr: *mut T,
    len: usize,
}

// SAFETY: `Shared` is only handed to `for_each_chunk`, whose chunks cover
// disjoint index ranges, so no element is reached by two threads.
unsafe impl<T: Send> Send for Shared<T> {}
unsafe impl<T: Send> Sync for Shared<T> {}

impl<T> Shared<T> {
    pub fn new(slice: &mut [T]) -> Self {
        Shared {
            ptr: slice.as_mut_ptr(),
            len: slice.len(),
        }
    }

    /// The sub-slice `range`.
    ///
    /// # Safety
    /// No two live sub-slices may overlap, and the original slice must
    /// outlive the pass: callers take ranges of their own chunk only.
    #[allow(clippy::mut_from_ref)]
    #[inline(always)]
    pub unsafe fn range(&self, range: Range<usize>) -> &mut [T] {
        assert!(range.start <= range.end && range.end <= self.len);
        // SAFETY: in bounds (checked above); disjointness is the caller's promise.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(range.start), range.len()) }
    }
}

/// Number of chunks of size `chunk` covering `n` items.
pub fn chunk_count(n: usize, chunk: usize) -> usize {
    n.div_ceil(chunk)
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
