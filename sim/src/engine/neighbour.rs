//! Neighbour search (MODEL.md §3 needs every pair with δ > 0): a cell grid
//! builds a Verlet list of disc pairs closer than r_k + r_l + skin, which is
//! reused until some disc has moved more than half the skin since the
//! build. Work per build and per step is O(N).
//!
//! The list is a half list sorted by (i, j), i < j, discs of different
//! grains only. The tangential history ξ of each pair lives beside it and is
//! carried over to the new list at a rebuild. Discs are cut into blocks of
//! [`DISCS_PER_BLOCK`] by index; a block's pairs (those whose first disc is
//! in it) are a contiguous range of the list, and every disc has the list
//! of its cross pairs: pairs (i, d) with i in an earlier block, in pair
//! order. The force pass runs block by block, each thread over its own
//! share of whole blocks, and finds through the cross lists the pairs that
//! reach into a share from an earlier one.

/// Discs per block of the force pass (and the unit of the threads' shares
/// of it). Column runs number the grains by position (see
/// [`crate::engine::numbering`]), so few pairs cross from one block into another
/// (the block size chosen by measurement: docs/PERFORMANCE.md).
pub const DISCS_PER_BLOCK: usize = 128;

use crate::par::{Shared, for_each_chunk};

/// Verlet neighbour list with per-pair tangential history.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    /// Extra distance beyond contact kept in the list (length).
    pub skin: f64,
    /// Disc pairs (i, j), i < j, sorted.
    pub pairs: Vec<[u32; 2]>,
    /// Tangential spring ξ of each pair (length).
    pub xi: Vec<f64>,
    /// The springs a force pass writes (read from `xi`, so that two
    /// threads may both compute one pair): see [`Self::advance_springs`].
    pub(crate) xi_next: Vec<f64>,
    /// Pairs of disc i are `start[i]..start[i + 1]`.
    start: Vec<u32>,
    /// Cross pairs (i, d), i in an earlier block than d, are
    /// `cross[cross_start[d]..cross_start[d + 1]]`, in pair order.
    cross_start: Vec<u32>,
    cross: Vec<u32>,
    /// Disc positions at the last build.
    ref_x: Vec<f64>,
    ref_y: Vec<f64>,
    /// Number of builds so far.
    pub builds: u64,
    // Scratch kept between builds so that a rebuild allocates nothing once warm.
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    cell_discs: Vec<u32>,
    /// Disc data copied into cell order.
    sorted: SortedDiscs,
    /// Each build chunk's pairs, before they are joined in chunk order.
    chunks: Vec<ChunkPairs>,
    old_pairs: Vec<[u32; 2]>,
    old_xi: Vec<f64>,
    old_start: Vec<u32>,
    /// Pairs and springs being renumbered (see [`Self::renumber`]).
    renumbered: Vec<([u32; 2], f64)>,
}

impl NeighbourList {
    pub fn new(skin: f64) -> Self {
        NeighbourList {
            skin,
            ..Default::default()
        }
    }

    /// Whether the list must be rebuilt for `discs` discs of which the one
    /// that moved most moved by √`moved_squared` since the last build (the
    /// step measures it while it moves them).
    pub fn needs_rebuild_after(&self, moved_squared: f64, discs: usize) -> bool {
        self.ref_x.len() != discs || moved_squared > self.rebuild_threshold()
    }

    /// (skin/2)²: the squared displacement that triggers a rebuild.
    pub fn rebuild_threshold(&self) -> f64 {
        0.25 * self.skin * self.skin
    }

    pub fn reference_positions(&self) -> (&[f64], &[f64]) {
        (&self.ref_x, &self.ref_y)
    }

    /// Rebuilds the list from disc positions; with `keep_history` the
    /// tangential spring of every pair present before and after is kept.
    /// The pair search runs on `threads` threads; the list is the same for any count.
    pub fn build(&mut self, x: &[f64], y: &[f64], radius: &[f64], grain: &[u32], keep_history: bool, threads: usize) {
        let n = x.len();
        self.builds += 1;
        // The grid spans the finite positions: a non-finite one (a step
        // about to fail its checks) must not make the grid infinite; it
        // lands in an edge cell and touches nothing.
        let Extents {
            x_min,
            x_max,
            y_min,
            y_max,
            r_max,
        } = extents(x, y, radius);
        // The grid's axes (u, v), rows of cells along u: the longer side, as
        // the grains are numbered (see `crate::engine::numbering`), so a wide pile
        // has (u, v) = (y, x). The cells' order then follows the discs' and
        // each thread's discs meet their neighbours in nearby slots. The
        // search is symmetric in x and y (dx² + dy² is dy² + dx² to the bit);
        // the reference positions stay (x, y).
        let transpose = x_max - x_min > y_max - y_min;
        let (u, v, u_min, u_max, v_min, v_max) = if transpose {
            (y, x, y_min, y_max, x_min, x_max)
        } else {
            (x, y, x_min, x_max, y_min, y_max)
        };
        // Cells at least as wide as the largest interaction range, enlarged
        // if a few far-flung discs would make the grid much larger than N.
        let mut cell = 2.0 * r_max + self.skin;
        let (mut nx, mut ny);
        loop {
            // Capped so that a far-flung disc cannot overflow the count.
            nx = ((u_max - u_min) / cell).min(1e15) as usize + 1;
            ny = ((v_max - v_min) / cell).min(1e15) as usize + 1;
            if nx.saturating_mul(ny) <= 4 * n + 64 {
                break;
            }
            cell *= 1.5;
        }
        let inv_cell = 1.0 / cell;
        let cells = nx * ny;

        // Counting sort of discs into cells. The cells in a pass of their
        // own, then the counts (an increment waits on the one before when
        // neighbours share a cell). The parallel passes write whole ranges of
        // arrays that keep their length between builds (a resize to the same
        // length writes nothing), in the search's chunks of discs: a thread
        // writes mostly what its share of the force pass reads next.
        let chunks = n.div_ceil(BUILD_CHUNK);
        // Zero-sized: no allocation.
        let mut done = vec![(); chunks];
        self.cell_of.resize(n, 0);
        {
            let cell_of = Shared::new(&mut self.cell_of);
            for_each_chunk(threads, n, BUILD_CHUNK, &mut done, |discs| {
                // SAFETY: each chunk writes the cells of its own discs.
                let out = unsafe { cell_of.range(discs.clone()) };
                for (c, i) in out.iter_mut().zip(discs) {
                    let cx = ((u[i] - u_min) * inv_cell) as usize;
                    let cy = ((v[i] - v_min) * inv_cell) as usize;
                    *c = (cy.min(ny - 1) * nx + cx.min(nx - 1)) as u32;
                }
            });
        }
        self.cell_start.clear();
        self.cell_start.resize(cells + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        running_sum(&mut self.cell_start);
        self.cell_discs.resize(n, 0);
        {
            // Fill in disc order, using old_start as the running cursor.
            self.old_start.clear();
            self.old_start.extend_from_slice(&self.cell_start[..cells]);
            for i in 0..n {
                let c = self.cell_of[i] as usize;
                self.cell_discs[self.old_start[c] as usize] = i as u32;
                self.old_start[c] += 1;
            }
        }
        self.sorted.fill(&self.cell_discs, u, v, radius, grain, threads);

        std::mem::swap(&mut self.pairs, &mut self.old_pairs);
        std::mem::swap(&mut self.xi, &mut self.old_xi);
        std::mem::swap(&mut self.start, &mut self.old_start);
        let old = OldList {
            pairs: &self.old_pairs,
            xi: &self.old_xi,
            start: &self.old_start,
            present: keep_history && self.old_start.len() == n + 1,
        };
        let grid = Grid {
            nx,
            ny,
            skin: self.skin,
            cell_of: &self.cell_of,
            cell_start: &self.cell_start,
            sorted: &self.sorted,
        };

        // Each chunk of discs finds its discs' pairs (i, j), j > i, in the
        // 3 × 3 cells around i, in parallel, into its own buffer.
        if self.chunks.len() < chunks {
            self.chunks.resize_with(chunks, ChunkPairs::default);
        }
        {
            let shared = Shared::new(&mut self.chunks[..chunks]);
            for_each_chunk(threads, n, BUILD_CHUNK, &mut done, |discs| {
                let c = discs.start / BUILD_CHUNK;
                // SAFETY: each chunk index is run once, so each buffer has one writer.
                let buffer = &mut unsafe { shared.range(c..c + 1) }[0];
                buffer.find(discs, &grid, (u, v, radius, grain), &old);
            });
        }

        // The chunks' pairs in chunk order (the list sorted by (i, j)), each
        // chunk copied by the thread that found it, with its springs, its
        // discs' starts, the cleared next springs and the reference positions.
        let mut total = 0;
        for buffer in &mut self.chunks[..chunks] {
            buffer.offset = total;
            total += buffer.pairs.len();
        }
        self.pairs.resize(total, [0, 0]);
        self.xi.resize(total, 0.0);
        self.xi_next.resize(total, 0.0);
        self.start.resize(n + 1, 0);
        self.start[0] = 0;
        self.ref_x.resize(n, 0.0);
        self.ref_y.resize(n, 0.0);
        {
            let pairs = Shared::new(&mut self.pairs);
            let xi = Shared::new(&mut self.xi);
            let xi_next = Shared::new(&mut self.xi_next);
            let start = Shared::new(&mut self.start[1..]);
            let (ref_x, ref_y) = (Shared::new(&mut self.ref_x), Shared::new(&mut self.ref_y));
            let buffers = &self.chunks[..chunks];
            for_each_chunk(threads, n, BUILD_CHUNK, &mut done, |discs| {
                let b = &buffers[discs.start / BUILD_CHUNK];
                let own = b.offset..b.offset + b.pairs.len();
                // SAFETY: chunk c writes its own pairs (offset onwards) and
                // its own discs' starts and positions: disjoint ranges.
                unsafe {
                    pairs.range(own.clone()).copy_from_slice(&b.pairs);
                    xi.range(own.clone()).copy_from_slice(&b.xi);
                    xi_next.range(own).fill(0.0);
                    let mut at = b.offset as u32;
                    for (s, &count) in start.range(discs.clone()).iter_mut().zip(&b.counts) {
                        at += count;
                        *s = at;
                    }
                    ref_x.range(discs.clone()).copy_from_slice(&x[discs.clone()]);
                    ref_y.range(discs.clone()).copy_from_slice(&y[discs]);
                }
            });
        }

        // Cross lists (pairs (i, d) with i in an earlier block), in pair
        // order: a counting sort by d of the cross pairs the chunks found.
        self.cross_start.clear();
        self.cross_start.resize(n + 1, 0);
        for buffer in &self.chunks[..chunks] {
            for &k in &buffer.cross {
                self.cross_start[buffer.pairs[k as usize][1] as usize + 1] += 1;
            }
        }
        running_sum(&mut self.cross_start);
        self.cross.resize(self.cross_start[n] as usize, 0);
        self.old_start.clear();
        self.old_start.extend_from_slice(&self.cross_start[..n]);
        for buffer in &self.chunks[..chunks] {
            let offset = buffer.offset as u32;
            for &k in &buffer.cross {
                let slot = &mut self.old_start[buffer.pairs[k as usize][1] as usize];
                self.cross[*slot as usize] = offset + k;
                *slot += 1;
            }
        }
    }

    /// Renames disc `i` to `new_of_old[i]` in every pair, keeping each
    /// pair's spring (ξ does not change sign when a pair's discs swap: the
    /// normal and the tangent both turn over). The list then holds the old
    /// pairs, for the history of the next build, which must follow at once
    /// (the cross lists and reference positions are stale until then).
    pub fn renumber(&mut self, new_of_old: &[u32]) {
        self.renumbered.clear();
        for (p, &xi) in self.pairs.iter().zip(&self.xi) {
            let (a, b) = (new_of_old[p[0] as usize], new_of_old[p[1] as usize]);
            self.renumbered.push(([a.min(b), a.max(b)], xi));
        }
        self.renumbered.sort_unstable_by_key(|&(p, _)| p);
        let n = new_of_old.len();
        self.pairs.clear();
        self.xi.clear();
        self.start.clear();
        self.start.resize(n + 1, 0);
        for &(p, xi) in &self.renumbered {
            self.pairs.push(p);
            self.xi.push(xi);
            self.start[p[0] as usize + 1] += 1;
        }
        running_sum(&mut self.start);
        self.ref_x.clear();
        self.ref_y.clear();
    }

    /// After a force pass that wrote every pair's new spring into
    /// `xi_next`: those become the springs.
    pub fn advance_springs(&mut self) {
        std::mem::swap(&mut self.xi, &mut self.xi_next);
    }

    /// Pairs (d, j) of disc d: a contiguous range of the list.
    #[inline(always)]
    pub fn own_pairs(&self, d: usize) -> std::ops::Range<usize> {
        self.start[d] as usize..self.start[d + 1] as usize
    }

    /// Pairs whose first disc is in `discs` (a contiguous range of the list).
    #[inline(always)]
    pub fn pairs_of(&self, discs: std::ops::Range<usize>) -> std::ops::Range<usize> {
        self.start[discs.start] as usize..self.start[discs.end] as usize
    }

    /// Number of cross pairs (pairs whose discs are in different blocks).
    pub fn cross_count(&self) -> usize {
        self.cross.len()
    }

    /// Cross pairs (i, d) of disc d (i in an earlier block), in pair order.
    #[inline(always)]
    pub fn cross_pairs(&self, d: usize) -> &[u32] {
        &self.cross[self.cross_start[d] as usize..self.cross_start[d + 1] as usize]
    }

    /// Index of pair (i, j), i < j, if listed.
    pub fn find(&self, i: usize, j: usize) -> Option<usize> {
        let (lo, hi) = (self.start[i] as usize, self.start[i + 1] as usize);
        self.pairs[lo..hi]
            .binary_search_by_key(&(j as u32), |p| p[1])
            .ok()
            .map(|k| lo + k)
    }
}

/// The discs' data in cell order (slot s holds disc `index[s]`), so that the
/// candidates of a row of three cells are one contiguous run of slots, read
/// eight at a time.
#[derive(Clone, Debug, Default)]
struct SortedDiscs {
    x: Vec<f64>,
    y: Vec<f64>,
    radius: Vec<f64>,
    index: Vec<u32>,
    grain: Vec<u32>,
}

impl SortedDiscs {
    /// The discs `order` (in slot order) from the disc arrays, in chunks of
    /// slots on `threads` threads.
    fn fill(&mut self, order: &[u32], x: &[f64], y: &[f64], radius: &[f64], grain: &[u32], threads: usize) {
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
        fn gather<T: Copy>(to: &Shared<T>, from: &[T], order: &[u32], slots: std::ops::Range<usize>) {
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
struct Probe {
    x: f64,
    y: f64,
    reach: f64,
    index: u32,
    grain: u32,
}

/// Room `found` must have beyond the candidates of a disc: the vector
/// search stores eight indices at a time.
const FOUND_SLACK: usize = 8;

/// Appends to `found[kept..]` the index of each disc of slots `run` that
/// pairs with `a`: a later index, another grain, and centres closer than
/// the two reaches (|Δx|² < (r_a + skin + r_b)²); returns the new count.
/// `found` has room for `kept + run.len() + FOUND_SLACK`.
#[inline(always)]
fn within_reach(s: &SortedDiscs, run: std::ops::Range<usize>, a: &Probe, found: &mut [u32], kept: usize) -> usize {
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
fn within_reach_plain(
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
unsafe fn within_reach_avx512(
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
const BUILD_CHUNK: usize = 256;

/// The cell grid of a build, read by every chunk of the pair search.
struct Grid<'a> {
    nx: usize,
    ny: usize,
    skin: f64,
    /// Cell of each disc.
    cell_of: &'a [u32],
    /// Discs of cell c are slots `cell_start[c]..cell_start[c + 1]` of `sorted`.
    cell_start: &'a [u32],
    sorted: &'a SortedDiscs,
}

/// The list before a build, for carrying the springs over.
struct OldList<'a> {
    pairs: &'a [[u32; 2]],
    xi: &'a [f64],
    start: &'a [u32],
    /// False for a first build or when history is not kept.
    present: bool,
}

/// One chunk's share of a build: its discs' pairs in list order, their
/// springs, each disc's number of pairs, and which of its pairs are cross
/// pairs (indices into its pairs, in order).
#[derive(Clone, Debug, Default)]
struct ChunkPairs {
    /// Where the chunk's pairs start in the joined list.
    offset: usize,
    pairs: Vec<[u32; 2]>,
    xi: Vec<f64>,
    counts: Vec<u32>,
    cross: Vec<u32>,
    /// The second discs one disc's search keeps (scratch).
    found: Vec<u32>,
}

impl ChunkPairs {
    /// Finds the pairs (i, j), j > i, of every disc i of `discs`, each
    /// disc's sorted by j, with the spring of each pair the old list held.
    fn find(
        &mut self,
        discs: std::ops::Range<usize>,
        grid: &Grid,
        (x, y, radius, grain): (&[f64], &[f64], &[f64], &[u32]),
        old: &OldList,
    ) {
        self.pairs.clear();
        self.xi.clear();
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
            if old.present {
                let xi = &mut self.xi[base..];
                let (mut a, a_end) = (old.start[i] as usize, old.start[i + 1] as usize);
                for (p, spring) in own.iter().zip(xi) {
                    while a < a_end && old.pairs[a][1] < p[1] {
                        a += 1;
                    }
                    if a < a_end && old.pairs[a][1] == p[1] {
                        *spring = old.xi[a];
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
struct Extents {
    x_min: f64,
    x_max: f64,
    y_min: f64,
    y_max: f64,
    r_max: f64,
}

/// [`Extents`] of the discs, eight lanes at a time: one running minimum
/// or maximum waits on each comparison before it.
fn extents(x: &[f64], y: &[f64], radius: &[f64]) -> Extents {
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

/// Each count replaced by the sum of the counts up to it: the running
/// total stays in a register (`a[k + 1] += a[k]` waits on the store of
/// the element before, about five cycles an element).
fn running_sum(counts: &mut [u32]) {
    let mut total = 0u32;
    for c in counts {
        total += *c;
        *c = total;
    }
}

/// Whether pair (i, j) crosses from one block into a later one.
#[inline(always)]
fn is_cross(p: &[u32; 2]) -> bool {
    p[0] as usize / DISCS_PER_BLOCK != p[1] as usize / DISCS_PER_BLOCK
}

/// max_i (x_i − x0_i)² + (y_i − y0_i)².
pub fn max_displacement_squared(x: &[f64], y: &[f64], x0: &[f64], y0: &[f64]) -> f64 {
    let mut m = 0.0f64;
    for i in 0..x.len().min(x0.len()) {
        let dx = x[i] - x0[i];
        let dy = y[i] - y0[i];
        m = m.max(dx * dx + dy * dy);
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::rng::Rng;

    /// The lane-wise extents equal a plain running min and max over the
    /// finite positions, for every count from 0 to 20 (whole lanes and
    /// remainders), with non-finite positions mixed in; none finite gives
    /// the zero box.
    #[test]
    fn extents_equal_the_plain_fold() {
        let mut rng = Rng::new(5);
        for n in 0..=20usize {
            let mut x: Vec<f64> = (0..n).map(|_| rng.range(-3.0, 3.0)).collect();
            let mut y: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 5.0)).collect();
            let r: Vec<f64> = (0..n).map(|_| rng.range(0.1, 0.6)).collect();
            for i in (0..n).step_by(7) {
                x[i] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][i % 3];
            }
            if n > 4 {
                y[4] = f64::NAN;
            }
            let finite: Vec<usize> = (0..n).filter(|&i| x[i].is_finite() && y[i].is_finite()).collect();
            let fold = |v: &[f64], pick: fn(f64, f64) -> f64, from: f64| finite.iter().map(|&i| v[i]).fold(from, pick);
            let want = if finite.is_empty() {
                [0.0; 4]
            } else {
                [
                    fold(&x, f64::min, f64::MAX),
                    fold(&x, f64::max, f64::MIN),
                    fold(&y, f64::min, f64::MAX),
                    fold(&y, f64::max, f64::MIN),
                ]
            };
            let e = extents(&x, &y, &r);
            assert_eq!([e.x_min, e.x_max, e.y_min, e.y_max], want, "{n} discs");
            assert_eq!(e.r_max, r.iter().copied().fold(0.0, f64::max), "{n} discs");
        }
    }

    /// The search of a run of slots (eight at a time with AVX-512) keeps
    /// the indices the plain loop keeps, in its order, for runs of every
    /// length from every start, whatever the found buffer held before; the
    /// candidates sit around the reach, so that both sides of it are tried.
    #[test]
    fn run_search_keeps_what_the_plain_loop_keeps() {
        let mut rng = Rng::new(9);
        let n = 40;
        let mut sorted = SortedDiscs::default();
        let order: Vec<u32> = (0..n as u32).rev().collect();
        let x: Vec<f64> = (0..n).map(|_| rng.range(0.3, 1.3)).collect();
        let y: Vec<f64> = (0..n).map(|_| rng.range(-0.2, 0.2)).collect();
        let r: Vec<f64> = (0..n).map(|_| rng.range(0.25, 0.35)).collect();
        let grain: Vec<u32> = (0..n as u32).map(|i| i / 3).collect();
        sorted.fill(&order, &x, &y, &r, &grain, 1);
        let mut total = 0;
        for (ai, start) in [(0u32, 0usize), (17, 3), (26, 9)] {
            let a = Probe {
                x: 0.0,
                y: 0.0,
                reach: 0.3 + 0.2,
                index: ai,
                grain: ai / 3,
            };
            for end in start..=n {
                let (mut vector, mut plain) = (vec![7u32; n + FOUND_SLACK + 2], vec![9u32; n + FOUND_SLACK + 2]);
                let kept = within_reach(&sorted, start..end, &a, &mut vector, 2);
                assert_eq!(
                    kept,
                    within_reach_plain(&sorted, start..end, &a, &mut plain, 2),
                    "run {start}..{end}"
                );
                assert_eq!(vector[2..kept], plain[2..kept], "run {start}..{end}");
                total += kept - 2;
            }
        }
        assert!(total > 0, "some candidates are kept");
    }

    /// The cell-grid list holds exactly the pairs an O(N²) search finds.
    #[test]
    fn list_equals_brute_force_and_keeps_history() {
        let mut rng = Rng::new(3);
        let n = 600;
        let x: Vec<f64> = (0..n).map(|_| rng.range(-10.0, 10.0)).collect();
        let y: Vec<f64> = (0..n).map(|_| rng.range(0.0, 12.0)).collect();
        let r: Vec<f64> = (0..n).map(|_| rng.range(0.25, 0.35)).collect();
        let grain: Vec<u32> = (0..n as u32).map(|i| i / 2).collect();
        let mut list = NeighbourList::new(0.2);
        list.build(&x, &y, &r, &grain, true, 1);
        let mut brute = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                let range = r[i] + r[j] + 0.2;
                if grain[i] != grain[j] && (x[i] - x[j]).powi(2) + (y[i] - y[j]).powi(2) < range * range {
                    brute.push([i as u32, j as u32]);
                }
            }
        }
        assert_eq!(list.pairs, brute);
        assert_eq!(list.reference_positions(), (&x[..], &y[..]));
        // The pile is wider than tall, so its cells ran along y; swapped, it
        // is taller than wide and searched as it is: the same pairs, on two
        // threads, with the positions kept unswapped.
        let mut tall = NeighbourList::new(0.2);
        tall.build(&y, &x, &r, &grain, true, 2);
        assert_eq!(tall.pairs, brute);
        assert_eq!(tall.reference_positions(), (&y[..], &x[..]));
        for (k, xi) in list.xi.iter_mut().enumerate() {
            *xi = k as f64 + 0.5;
        }
        let before: Vec<([u32; 2], f64)> = list.pairs.iter().copied().zip(list.xi.iter().copied()).collect();
        // Move a few discs a little and rebuild: common pairs keep ξ.
        let mut x2 = x.clone();
        for v in x2.iter_mut().step_by(7) {
            *v += 0.15;
        }
        let mut on_two = list.clone();
        list.build(&x2, &y, &r, &grain, true, 1);
        on_two.build(&x2, &y, &r, &grain, true, 2);
        assert_eq!((&on_two.pairs, &on_two.xi), (&list.pairs, &list.xi));
        let mut kept = 0;
        for (p, xi) in before {
            if let Some(k) = list.find(p[0] as usize, p[1] as usize) {
                assert_eq!(list.xi[k], xi);
                kept += 1;
            }
        }
        assert!(kept > 0);
        // Every pair is its first disc's own; a pair across blocks is
        // also in its second disc's cross list, once, in pair order.
        let mut own = vec![0u8; list.pairs.len()];
        let mut crossed = vec![0u8; list.pairs.len()];
        for d in 0..n {
            let cross = list.cross_pairs(d);
            assert!(cross.windows(2).all(|w| w[0] < w[1]));
            for &p in cross {
                let [i, j] = list.pairs[p as usize];
                assert_eq!(j as usize, d);
                assert!((i as usize) / DISCS_PER_BLOCK < d / DISCS_PER_BLOCK);
                crossed[p as usize] += 1;
            }
            for p in list.own_pairs(d) {
                assert_eq!(list.pairs[p][0] as usize, d);
                own[p] += 1;
            }
        }
        assert!(own.iter().all(|&s| s == 1));
        for (k, p) in list.pairs.iter().enumerate() {
            assert_eq!(crossed[k], u8::from(is_cross(p)), "pair {p:?}");
        }
        let blocks = n.div_ceil(DISCS_PER_BLOCK);
        let ranges: Vec<_> = (0..blocks)
            .map(|b| list.pairs_of(b * DISCS_PER_BLOCK..((b + 1) * DISCS_PER_BLOCK).min(n)))
            .collect();
        assert_eq!(ranges.first().map(|r| r.start), Some(0));
        assert_eq!(ranges.last().map(|r| r.end), Some(list.pairs.len()));
        assert!(ranges.windows(2).all(|w| w[0].end == w[1].start));
    }
}
