//! Neighbour search (MODEL.md §3 needs every pair with δ > 0): a cell grid
//! builds a Verlet list of disc pairs closer than r_k + r_l + skin, which is
//! reused until some disc has moved more than half the skin since the
//! build. Work per build and per step is O(N).
//!
//! The list is a half list sorted by (i, j), i < j, discs of different
//! grains only. The tangential history ξ of each pair (and, with EPSD
//! rolling resistance, the rolling spring θ_r) lives beside it and is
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

mod search;
#[cfg(test)]
mod tests;

use crate::par::{Shared, for_each_chunk};
use search::{BUILD_CHUNK, ChunkPairs, Extents, Grid, OldList, SortedDiscs, extents};

/// Verlet neighbour list with per-pair tangential history.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    /// Extra distance beyond contact kept in the list (length).
    pub skin: f64,
    /// Disc pairs (i, j), i < j, sorted.
    pub pairs: Vec<[u32; 2]>,
    /// Tangential spring ξ of each pair (length). A force pass reads these
    /// and writes the new springs elsewhere (so that two threads may both
    /// compute one pair): see [`Self::advance_springs`].
    pub xi: Vec<f64>,
    /// Whether the list keeps a rolling spring per pair in `roll`; when not,
    /// `roll` stays empty.
    pub rolling: bool,
    /// Rolling spring θ_r of each pair (rad), as `xi`: see [`Self::advance_rolling`].
    pub roll: Vec<f64>,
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
    old_roll: Vec<f64>,
    old_start: Vec<u32>,
    /// Pairs and springs (ξ, θ_r) being renumbered (see [`Self::renumber`]).
    renumbered: Vec<([u32; 2], f64, f64)>,
}

impl NeighbourList {
    pub fn new(skin: f64) -> Self {
        NeighbourList {
            skin,
            ..Default::default()
        }
    }

    /// The list keeping a rolling spring per pair (`on`) or not.
    pub fn with_rolling(mut self, on: bool) -> Self {
        self.rolling = on;
        self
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
    /// springs (ξ, and θ_r with `rolling`) of every pair present before and
    /// after are kept.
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
        std::mem::swap(&mut self.roll, &mut self.old_roll);
        std::mem::swap(&mut self.start, &mut self.old_start);
        let old = OldList {
            pairs: &self.old_pairs,
            xi: &self.old_xi,
            rolling: self.rolling,
            roll: (self.rolling && self.old_roll.len() == self.old_pairs.len()).then_some(&self.old_roll[..]),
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
        // discs' starts and the reference positions.
        let mut total = 0;
        for buffer in &mut self.chunks[..chunks] {
            buffer.offset = total;
            total += buffer.pairs.len();
        }
        self.pairs.resize(total, [0, 0]);
        self.xi.resize(total, 0.0);
        self.roll.resize(if self.rolling { total } else { 0 }, 0.0);
        self.start.resize(n + 1, 0);
        self.start[0] = 0;
        self.ref_x.resize(n, 0.0);
        self.ref_y.resize(n, 0.0);
        {
            let pairs = Shared::new(&mut self.pairs);
            let xi = Shared::new(&mut self.xi);
            let roll = Shared::new(&mut self.roll);
            let rolling = self.rolling;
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
                    if rolling {
                        roll.range(own).copy_from_slice(&b.roll);
                    }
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
    /// pair's springs (ξ does not change sign when a pair's discs swap: the
    /// normal and the tangent both turn over; θ_r, the integral of
    /// ω_first − ω_second, does). The list then holds the old
    /// pairs, for the history of the next build, which must follow at once
    /// (the cross lists and reference positions are stale until then).
    pub fn renumber(&mut self, new_of_old: &[u32]) {
        self.renumbered.clear();
        for (k, (p, &xi)) in self.pairs.iter().zip(&self.xi).enumerate() {
            let (a, b) = (new_of_old[p[0] as usize], new_of_old[p[1] as usize]);
            let roll = if self.rolling { self.roll[k] } else { 0.0 };
            let roll = if a < b { roll } else { -roll };
            self.renumbered.push(([a.min(b), a.max(b)], xi, roll));
        }
        self.renumbered.sort_unstable_by_key(|&(p, _, _)| p);
        let n = new_of_old.len();
        self.pairs.clear();
        self.xi.clear();
        self.roll.clear();
        self.start.clear();
        self.start.resize(n + 1, 0);
        for &(p, xi, roll) in &self.renumbered {
            self.pairs.push(p);
            self.xi.push(xi);
            if self.rolling {
                self.roll.push(roll);
            }
            self.start[p[0] as usize + 1] += 1;
        }
        running_sum(&mut self.start);
        self.ref_x.clear();
        self.ref_y.clear();
    }

    /// After a force pass that wrote every pair's new spring into `next`
    /// (one per pair, in list order): those become the springs, and `next`
    /// holds the old ones.
    pub fn advance_springs(&mut self, next: &mut Vec<f64>) {
        assert_eq!(next.len(), self.xi.len(), "one new spring per pair");
        std::mem::swap(&mut self.xi, next);
    }

    /// [`Self::advance_springs`] for the rolling springs.
    pub fn advance_rolling(&mut self, next: &mut Vec<f64>) {
        assert!(self.rolling, "the list keeps rolling springs");
        assert_eq!(next.len(), self.roll.len(), "one new rolling spring per pair");
        std::mem::swap(&mut self.roll, next);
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
