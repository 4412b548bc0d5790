//! The process's allocator for `sim` and its benchmarks: the system
//! allocator with a gap of [`GAP`] bytes after every allocation of at
//! least [`GAP`] bytes.
//!
//! Why: the per-grain arrays (x, y, v, F, the kick coefficients, the
//! packed disc states, …) are split between the team's threads by index,
//! the last thread taking the end of every array. Allocated back to back,
//! one array's end and the next array's start share a 4 KiB page, and the
//! hardware prefetcher of the last thread's core, streaming to the end of
//! one array, runs on into the start of the next, which belongs to the
//! first thread: those lines then cross between the cores every pass (the
//! measurements are in docs/PERFORMANCE.md). The prefetcher stays within a
//! page, so a gap of one page is enough.
//!
//! Install it in a binary with
//! `#[global_allocator] static ALLOC: sim::par::alloc::Gapped = sim::par::alloc::Gapped;`.

use std::alloc::{GlobalAlloc, Layout, System};

/// Bytes left unused after each allocation of at least this size.
pub const GAP: usize = 4096;

/// The system allocator with a [`GAP`] after every allocation of at least
/// [`GAP`] bytes (smaller ones as they are).
pub struct Gapped;

/// The layout asked of the system for a request of `layout`.
fn with_gap(layout: Layout) -> Layout {
    if layout.size() < GAP {
        return layout;
    }
    // A size this close to isize::MAX is refused by the system anyway.
    Layout::from_size_align(layout.size().saturating_add(GAP), layout.align()).unwrap_or(layout)
}

// SAFETY: every call is passed to the system allocator with a layout that
// depends only on the caller's (the same one at allocation, reallocation
// and release), at least as large and with the caller's alignment.
unsafe impl GlobalAlloc for Gapped {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's layout has a non-zero size; so has ours.
        unsafe { System.alloc(with_gap(layout)) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as in `alloc`.
        unsafe { System.alloc_zeroed(with_gap(layout)) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` with this caller layout, so from
        // the system with `with_gap(layout)`.
        unsafe { System.dealloc(ptr, with_gap(layout)) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let old = with_gap(layout);
        let new = Layout::from_size_align(new_size, layout.align()).map(with_gap);
        match new {
            // SAFETY: `ptr` is the system's block of layout `old`; the new
            // size is non-zero and, rounded to the alignment, fits isize.
            Ok(new) => unsafe { System.realloc(ptr, old, new.size()) },
            Err(_) => std::ptr::null_mut(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Small requests are unchanged, large ones get the gap; contents
    /// survive reallocation across the threshold both ways, and the
    /// system's blocks are released with the layout they were made with.
    #[test]
    fn allocations_keep_their_contents_and_large_ones_get_the_gap() {
        let small = Layout::from_size_align(100, 8).unwrap();
        assert_eq!(with_gap(small), small);
        let large = Layout::from_size_align(GAP, 64).unwrap();
        assert_eq!(with_gap(large).size(), 2 * GAP);
        assert_eq!(with_gap(large).align(), 64);
        // SAFETY: each block is used within its size and released once.
        unsafe {
            let a = Gapped;
            let layout = Layout::from_size_align(1000, 8).unwrap();
            let p = a.alloc(layout);
            assert!(!p.is_null());
            for k in 0..1000 {
                *p.add(k) = (k % 251) as u8;
            }
            let q = a.realloc(p, layout, 3 * GAP);
            assert!(!q.is_null());
            assert!((0..1000).all(|k| *q.add(k) == (k % 251) as u8));
            for k in 1000..3 * GAP {
                *q.add(k) = 7;
            }
            let grown = Layout::from_size_align(3 * GAP, 8).unwrap();
            let r = a.realloc(q, grown, 500);
            assert!((0..500).all(|k| *r.add(k) == (k % 251) as u8));
            a.dealloc(r, Layout::from_size_align(500, 8).unwrap());
            let z = a.alloc_zeroed(grown);
            assert!((0..3 * GAP).all(|k| *z.add(k) == 0));
            a.dealloc(z, grown);
        }
    }
}
