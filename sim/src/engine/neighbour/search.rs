//! The pair search of a build: the discs in cell order, the candidates of
//! a row of three cells tested eight at a time, each chunk of discs
//! finding its own pairs with the springs the old list held.

use super::is_cross;
use crate::par::{Shared, for_each_chunk};

/// The discs' data in cell order (slot s holds disc `index[s]`), so that the
/// candidates of a row of three cells are one contiguous run of slots, read
/// eight at a time.
#[derive(Clone, Debug, Default)]
pub(super) struct SortedDiscs {
    pub(super) x: Vec<f64>,
    pub(super) y: Vec<f64>,
    pub(super) radius: Vec<f64>,
    pub(super) index: Vec<u32>,
    pub(super) grain: Vec<u32>,
}

impl SortedDiscs {
    /// The discs `order` (in slot order) from the disc arrays, in chunks of
    /// slots on `threads` threads.
    pub(super) fn fill(&mut self, order: &[u32], x: &[f64], y: &[f64], radius: &[f64], grain: &[u32], threads: usize) {
        let n = order.len();
        self.x.resize(n, 0.0);
        self.y.resize(n, 0.0);
        self.radius.resize(n, 0.0);
        self.index.resize(n, 0);
        self.grain.resize(n, 0);
        let (to_x, to_y, to_radius) = (
            Shared::new(&mut self.x),
            Shared::new(&mut self.y),
            Shared::new(&mut self.radius),
        );
        let (to_index, to_grain) = (Shared::new(&mut self.index), Shared::new(&mut self.grain));
        let mut done = vec![(); n.div_ceil(BUILD_CHUNK)];
        /// Slots `slots` of `to` from `from` in the order `order` of those slots.
        fn gather<T: Copy>(to: &Shared<'_, T>, from: &[T], order: &[u32], slots: std::ops::Range<usize>) {
            // SAFETY: each chunk writes its own slots.
            let to = unsafe { to.range(slots) };
            for (t, &i) in to.iter_mut().zip(order) {
                *t = from[i as usize];
            }
        }
        for_each_chunk(threads, n, BUILD_CHUNK, &mut done, |slots| {
            let order = &order[slots.clone()];
            gather(&to_x, x, order, slots.clone());
            gather(&to_y, y, order, slots.clone());
            gather(&to_radius, radius, order, slots.clone());
            gather(&to_grain, grain, order, slots.clone());
            // SAFETY: each chunk writes its own slots.
            unsafe { to_index.range(slots) }.copy_from_slice(order);
        });
    }
}

/// A disc whose pairs are searched: its position, its radius plus the
/// skin, its index and its grain.
#[derive(Clone, Copy, Debug)]
pub(super) struct Probe {
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) reach: f64,
    pub(super) index: u32,
    pub(super) grain: u32,
}

/// Room `found` must have beyond the candidates of a disc: the vector
/// search stores eight indices at a time.
pub(super) const FOUND_SLACK: usize = 8;

/// Appends to `found[kept..]` the index of each disc of slots `run` that
/// pairs with `a`: a later index, another grain, and centres closer than
/// the two reaches (|Δx|² < (r_a + skin + r_b)²); returns the new count.
/// `found` has room for `kept + run.len() + FOUND_SLACK`.
#[inline(always)]
pub(super) fn within_reach(
    s: &SortedDiscs,
    run: std::ops::Range<usize>,
    a: &Probe,
    found: &mut [u32],
    kept: usize,
) -> usize {
    assert!(run.end <= s.index.len() && kept + run.len() + FOUND_SLACK <= found.len());
    #[cfg(all(target_arch = "x86_64", target_feature = "avx512f"))]
    {
        // SAFETY: the run is within the slots and found has the room (asserted).
        unsafe { within_reach_avx512(s, run, a, found, kept) }
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx512f")))]
    within_reach_plain(s, run, a, found, kept)
}

/// [`within_reach`] one slot at a time, without a branch per candidate
/// (every index is written at the end, which grows only when it is kept).
#[cfg_attr(all(target_arch = "x86_64", target_feature = "avx512f"), allow(dead_code))]
#[inline(always)]
pub(super) fn within_reach_plain(
    s: &SortedDiscs,
    run: std::ops::Range<usize>,
    a: &Probe,
    found: &mut [u32],
    mut kept: usize,
) -> usize {
    for slot in run {
        let dx = a.x - s.x[slot];
        let dy = a.y - s.y[slot];
        let range = a.reach + s.radius[slot];
        let keep = (s.index[slot] > a.index) & (a.grain != s.grain[slot]) & (dx * dx + dy * dy < range * range);
        found[kept] = s.index[slot];
        kept += usize::from(keep);
    }
    kept
}

/// [`within_reach`] eight slots at a time: masked loads of the run's tail,
/// the same arithmetic as the plain loop in each lane (so the same pairs),
/// the kept indices compressed into the low lanes and stored as one vector.
/// The caller guarantees that the run is within the slots and that `found`
/// has room for `kept + run.len() + FOUND_SLACK` indices.
#[cfg(all(target_arch = "x86_64", target_feature = "avx512f"))]
#[inline(always)]
pub(super) unsafe fn within_reach_avx512(
    s: &SortedDiscs,
    run: std::ops::Range<usize>,
    a: &Probe,
    found: &mut [u32],
    mut kept: usize,
) -> usize {
    use std::arch::x86_64::*;
    // SAFETY: masked loads read only the run's slots; each store writes
    // eight indices at found[kept..], within its room (see above).
    unsafe {
        let (ax, ay, reach) = (_mm512_set1_pd(a.x), _mm512_set1_pd(a.y), _mm512_set1_pd(a.reach));
        let (index, grain) = (_mm256_set1_epi32(a.index as i32), _mm256_set1_epi32(a.grain as i32));
        let mut slot = run.start;
        while slot < run.end {
            let left = run.end - slot;
            let valid: __mmask8 = if left >= 8 { 0xff } else { (1u8 << left) - 1 };
            let bx = _mm512_maskz_loadu_pd(valid, s.x.as_ptr().add(slot));
            let by = _mm512_maskz_loadu_pd(valid, s.y.as_ptr().add(slot));
            let br = _mm512_maskz_loadu_pd(valid, s.radius.as_ptr().add(slot));
            let bi = _mm256_maskz_loadu_epi32(valid, s.index.as_ptr().add(slot) as *const i32);
            let bg = _mm256_maskz_loadu_epi32(valid, s.grain.as_ptr().add(slot) as *const i32);
            let dx = _mm512_sub_pd(ax, bx);
            let dy = _mm512_sub_pd(ay, by);
            let range = _mm512_add_pd(reach, br);
            let distance2 = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
            let near = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(distance2, _mm512_mul_pd(range, range));
            let later = _mm256_cmpgt_epu32_mask(bi, index);
            let other = _mm256_cmpneq_epi32_mask(bg, grain);
            let keep = valid & near & later & other;
            let packed = _mm256_maskz_compress_epi32(keep, bi);
            _mm256_storeu_si256(found.as_mut_ptr().add(kept) as *mut __m256i, packed);
            kept += keep.count_ones() as usize;
            slot += 8;
        }
    }
    kept
}

/// Discs per chunk of the parallel pair search.
pub(super) const BUILD_CHUNK: usize = 256;

/// The cell grid of a build, read by every chunk of the pair search.
pub(super) struct Grid<'a> {
    pub(super) nx: usize,
    pub(super) ny: usize,
    pub(super) skin: f64,
    /// Cell of each disc.
    pub(super) cell_of: &'a [u32],
    /// Discs of cell c are slots `cell_start[c]..cell_start[c + 1]` of `sorted`.
    pub(super) cell_start: &'a [u32],
    pub(super) sorted: &'a SortedDiscs,
}

/// The list before a build, for carrying the springs over.
pub(super) struct OldList<'a> {
    pub(super) pairs: &'a [[u32; 2]],
    pub(super) xi: &'a [f64],
    /// The new list keeps rolling springs.
    pub(super) rolling: bool,
    /// The old rolling springs, when it kept them.
    pub(super) roll: Option<&'a [f64]>,
    pub(super) start: &'a [u32],
    /// False for a first build or when history is not kept.
    pub(super) present: bool,
}

/// One chunk's share of a build: its discs' pairs in list order, their
/// springs, each disc's number of pairs, and which of its pairs are cross
/// pairs (indices into its pairs, in order).
#[derive(Clone, Debug, Default)]
pub(super) struct ChunkPairs {
    /// Where the chunk's pairs start in the joined list.
    pub(super) offset: usize,
    pub(super) pairs: Vec<[u32; 2]>,
    pub(super) xi: Vec<f64>,
    /// With rolling springs kept: θ_r of each pair (else empty).
    pub(super) roll: Vec<f64>,
    pub(super) counts: Vec<u32>,
    pub(super) cross: Vec<u32>,
    /// The second discs one disc's search keeps (scratch).
    pub(super) found: Vec<u32>,
}

impl ChunkPairs {
    /// Finds the pairs (i, j), j > i, of every disc i of `discs`, each
    /// disc's sorted by j, with the spring of each pair the old list held.
    pub(super) fn find(
        &mut self,
        discs: std::ops::Range<usize>,
        grid: &Grid,
        (x, y, radius, grain): (&[f64], &[f64], &[f64], &[u32]),
        old: &OldList,
    ) {
        self.pairs.clear();
        self.xi.clear();
        self.roll.clear();
        self.counts.clear();
        self.cross.clear();
        let (nx, ny) = (grid.nx, grid.ny);
        for i in discs {
            let a = Probe {
                x: x[i],
                y: y[i],
                reach: radius[i] + grid.skin,
                index: i as u32,
                grain: grain[i],
            };
            let c = grid.cell_of[i] as usize;
            let (cx, cy) = (c % nx, c / nx);
            // The three cells of a row are one contiguous run of slots.
            let (left, right) = (cx.saturating_sub(1), (cx + 1).min(nx - 1) + 1);
            let rows = cy.saturating_sub(1)..(cy + 1).min(ny - 1) + 1;
            let run =
                |row: usize| grid.cell_start[row * nx + left] as usize..grid.cell_start[row * nx + right] as usize;
            let candidates: usize = rows.clone().map(|row| run(row).len()).sum();
            if self.found.len() < candidates + FOUND_SLACK {
                self.found.resize(candidates + FOUND_SLACK, 0);
            }
            let mut kept = 0;
            for row in rows {
                kept = within_reach(grid.sorted, run(row), &a, &mut self.found, kept);
            }
            let first = self.pairs.len();
            self.pairs.extend(self.found[..kept].iter().map(|&j| [a.index, j]));
            let own = &mut self.pairs[first..];
            // By j (insertion sort: a disc has a few pairs).
            for k in 1..own.len() {
                let mut m = k;
                while m > 0 && own[m - 1][1] > own[m][1] {
                    own.swap(m - 1, m);
                    m -= 1;
                }
            }
            // Carry the springs over (merge of two lists sorted by j).
            let base = self.xi.len();
            self.xi.resize(base + own.len(), 0.0);
            if old.rolling {
                self.roll.resize(base + own.len(), 0.0);
            }
            if old.present {
                let (mut a, a_end) = (old.start[i] as usize, old.start[i + 1] as usize);
                for (k, p) in own.iter().enumerate() {
                    while a < a_end && old.pairs[a][1] < p[1] {
                        a += 1;
                    }
                    if a < a_end && old.pairs[a][1] == p[1] {
                        self.xi[base + k] = old.xi[a];
                        if let Some(roll) = old.roll {
                            self.roll[base + k] = roll[a];
                        }
                    }
                }
            }
            self.counts.push(own.len() as u32);
        }
        // The cross pairs, without a branch per pair (about one in seven is).
        self.cross.resize(self.pairs.len(), 0);
        let mut kept = 0;
        for (k, p) in self.pairs.iter().enumerate() {
            self.cross[kept] = k as u32;
            kept += usize::from(is_cross(p));
        }
        self.cross.truncate(kept);
    }
}

/// The box around the discs with finite positions (all zero when none
/// is finite) and the largest radius.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Extents {
    pub(super) x_min: f64,
    pub(super) x_max: f64,
    pub(super) y_min: f64,
    pub(super) y_max: f64,
    pub(super) r_max: f64,
}

/// [`Extents`] of the discs, eight lanes at a time: one running minimum
/// or maximum waits on each comparison before it.
pub(super) fn extents(x: &[f64], y: &[f64], radius: &[f64]) -> Extents {
    const LANES: usize = 8;
    let n = x.len();
    let (x, y, radius) = (&x[..n], &y[..n], &radius[..n]);
    let mut lo_x = [f64::INFINITY; LANES];
    let mut hi_x = [f64::NEG_INFINITY; LANES];
    let mut lo_y = [f64::INFINITY; LANES];
    let mut hi_y = [f64::NEG_INFINITY; LANES];
    let mut r = [0.0f64; LANES];
    let mut take = |l: usize, i: usize| {
        let (xi, yi) = (x[i], y[i]);
        let finite = xi.is_finite() & yi.is_finite();
        lo_x[l] = if finite & (xi < lo_x[l]) { xi } else { lo_x[l] };
        hi_x[l] = if finite & (xi > hi_x[l]) { xi } else { hi_x[l] };
        lo_y[l] = if finite & (yi < lo_y[l]) { yi } else { lo_y[l] };
        hi_y[l] = if finite & (yi > hi_y[l]) { yi } else { hi_y[l] };
        r[l] = if radius[i] > r[l] { radius[i] } else { r[l] };
    };
    let whole = n - n % LANES;
    for k in (0..whole).step_by(LANES) {
        for l in 0..LANES {
            take(l, k + l);
        }
    }
    for i in whole..n {
        take(i - whole, i);
    }
    let fold = |lanes: &[f64; LANES], pick: fn(f64, f64) -> f64| lanes.iter().copied().reduce(pick).unwrap_or(0.0);
    let e = Extents {
        x_min: fold(&lo_x, f64::min),
        x_max: fold(&hi_x, f64::max),
        y_min: fold(&lo_y, f64::min),
        y_max: fold(&hi_y, f64::max),
        r_max: fold(&r, f64::max),
    };
    if e.x_min > e.x_max {
        Extents {
            x_min: 0.0,
            x_max: 0.0,
            y_min: 0.0,
            y_max: 0.0,
            ..e
        }
    } else {
        e
    }
}
