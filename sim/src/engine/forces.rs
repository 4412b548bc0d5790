//! The force loop: pair forces over the neighbour list block by block of
//! discs, each thread summing into its own share of the discs in list
//! order (the pairs that reach into a share from an earlier one computed
//! again by its thread), then a pass per disc that adds the walls. Forces are in the contact frame of
//! MODEL.md §3: n = (x_k − x_l)/|x_k − x_l| from l to k, t = n rotated +90°,
//! contact point at distance a_k = r_k − δ/2 from k's centre.

use crate::engine::batch::{BatchScratch, PairSprings, for_each_batch};
pub use crate::engine::batch::{ContactTotals, DiscState};
use crate::engine::neighbour::NeighbourList;
use crate::model::contact::law::ElasticLaw;
use crate::model::contact::rolling::wall_rolling_inertia;
use crate::model::contact::{Approach, ContactStep, tangential};
use crate::model::walls::{MAX_WALLS, Wall};

/// Pair forces on a disc summed in list order while the force pass runs
/// (scratch of that pass: all zero between steps, as the gather takes them).
/// One 32-byte vector: the block pass adds a pair's (fx, fy, torque, 0) to
/// it at once.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(32))]
pub struct PendingSum {
    pub fx: f64,
    pub fy: f64,
    pub torque: f64,
    /// Always zero: the fourth lane of those vector adds.
    pub zero: f64,
}

const _: () = assert!(std::mem::align_of::<PendingSum>() == 32 && std::mem::size_of::<PendingSum>() == 32);

impl PendingSum {
    /// The sum as (fx, fy, torque), leaving zeros behind.
    #[inline(always)]
    pub fn take(&mut self) -> (f64, f64, f64) {
        let s = std::mem::take(self);
        (s.fx, s.fy, s.torque)
    }
}

/// The pair pass of one block of discs (see [`crate::engine::neighbour::DISCS_PER_BLOCK`])
/// within a thread's share of the discs: `pairs` are the block's pairs (first
/// disc in the block) with their springs, the new springs going to the
/// second buffers ([`PairSprings`]); `pending` holds the sums of discs `base..share_end`, from the
/// block's first disc to the end of the share. Each pair's force is added to
/// both its discs' sums in list order, except the second disc's share when
/// that disc is in a later share: its own thread computes the pair again
/// ([`boundary_pass`]). So every disc sums its pairs in list order, as one
/// thread would: the same bits for any thread count and any shares.
#[inline(always)]
pub fn block_pass<L: ElasticLaw, const FRICTION: bool, const ROLLING: bool, const WORK: bool>(
    step: &ContactStep<L>,
    state: &[DiscState],
    pairs: PairSprings,
    (base, pending): (usize, &mut [PendingSum]),
    scratch: &mut BatchScratch,
) -> ContactTotals {
    let share_end = (base + pending.len()) as u32;
    for_each_batch::<L, FRICTION, ROLLING, WORK, _>(step, state, pairs, scratch, |p, forces| {
        add_to_sums(forces, p, base, share_end, pending)
    })
}

/// The forces of a batch's pairs `p` added to both discs' sums in pair
/// order, the second disc's only when it is before `share_end`; `pending`
/// holds the sums of discs from `base`.
#[inline(always)]
fn add_to_sums(
    forces: &crate::engine::batch::LaneForces,
    p: &[[u32; 2]],
    base: usize,
    share_end: u32,
    pending: &mut [PendingSum],
) {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    let start = {
        let whole = p.len() - p.len() % 4;
        for k in (0..whole).step_by(4) {
            add_four_avx2(forces, k, &p[k..k + 4], base, share_end, pending);
        }
        whole
    };
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
    let start = 0;
    add_plain(forces, start, &p[start..], base, share_end, pending);
}

/// Pairs `k..k + pairs.len()` of a batch added to their discs' sums, one
/// field at a time.
#[inline(always)]
fn add_plain(
    forces: &crate::engine::batch::LaneForces,
    k: usize,
    pairs: &[[u32; 2]],
    base: usize,
    share_end: u32,
    pending: &mut [PendingSum],
) {
    for (k, pair) in (k..).zip(pairs) {
        let (fx, fy) = (forces.fx[k], forces.fy[k]);
        let a = &mut pending[pair[0] as usize - base];
        a.fx += fx;
        a.fy += fy;
        a.torque += forces.torque_i[k];
        if pair[1] < share_end {
            let q = &mut pending[pair[1] as usize - base];
            q.fx -= fx;
            q.fy -= fy;
            q.torque += forces.torque_j[k];
        }
    }
}

/// Pairs `k..k + 4` of a batch added to their discs' sums as the plain loop
/// of [`block_pass`] adds them, in the same order and to the same bits
/// (q − f is q + (−f) in IEEE arithmetic): the four pairs' (fx, fy, τ_i)
/// and (−fx, −fy, τ_j) are transposed from the lanes in registers, and each
/// disc's sum takes one 32-byte add instead of a 16- and an 8-byte one.
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
#[inline(always)]
fn add_four_avx2(
    forces: &crate::engine::batch::LaneForces,
    k: usize,
    pairs: &[[u32; 2]],
    base: usize,
    share_end: u32,
    pending: &mut [PendingSum],
) {
    use std::arch::x86_64::*;
    assert!(pairs.len() == 4 && k + 4 <= crate::engine::batch::BATCH);
    // SAFETY: lanes k..k + 4 exist (checked); the sums are indexed with
    // bounds checks; a PendingSum is four f64, 32-byte aligned (checked at
    // compile time), as the aligned load and store need.
    unsafe {
        let transpose = |[a, b, c, d]: [__m256d; 4]| {
            let (ab02, ab13) = (_mm256_unpacklo_pd(a, b), _mm256_unpackhi_pd(a, b));
            let (cd02, cd13) = (_mm256_unpacklo_pd(c, d), _mm256_unpackhi_pd(c, d));
            [
                _mm256_permute2f128_pd::<0x20>(ab02, cd02),
                _mm256_permute2f128_pd::<0x20>(ab13, cd13),
                _mm256_permute2f128_pd::<0x31>(ab02, cd02),
                _mm256_permute2f128_pd::<0x31>(ab13, cd13),
            ]
        };
        let lane = |l: &[f64; crate::engine::batch::BATCH]| _mm256_loadu_pd(l.as_ptr().add(k));
        let (fx, fy) = (lane(&forces.fx), lane(&forces.fy));
        let zero = _mm256_setzero_pd();
        let on_i = transpose([fx, fy, lane(&forces.torque_i), zero]);
        let minus = _mm256_set1_pd(-0.0);
        let on_j = transpose([
            _mm256_xor_pd(fx, minus),
            _mm256_xor_pd(fy, minus),
            lane(&forces.torque_j),
            zero,
        ]);
        let add = |sum: &mut PendingSum, v: __m256d| {
            let p = sum as *mut PendingSum as *mut f64;
            _mm256_store_pd(p, _mm256_add_pd(_mm256_load_pd(p), v));
        };
        for (m, pair) in pairs.iter().enumerate() {
            add(&mut pending[pair[0] as usize - base], on_i[m]);
            if pair[1] < share_end {
                add(&mut pending[pair[1] as usize - base], on_j[m]);
            }
        }
    }
}

/// Scratch of one thread's force pass, kept between steps: the lanes of
/// its batches and the pairs of its [`boundary_pass`].
#[derive(Clone, Debug, Default)]
pub struct ForceScratch {
    pub batch: BatchScratch,
    /// The list indices of the pairs reaching into the share, in the order
    /// the pass computes them, found for the list build and share
    /// `found_for` (they change only when either does).
    found: Vec<u32>,
    found_for: Option<(u64, std::ops::Range<usize>)>,
    pairs: Vec<[u32; 2]>,
    xi: Vec<f64>,
    xi_next: Vec<f64>,
    roll: Vec<f64>,
    roll_next: Vec<f64>,
}

impl ForceScratch {
    /// Room for `pairs` pairs, so that a pass does not allocate.
    pub fn reserve(&mut self, pairs: usize) {
        self.found.clear();
        self.found.reserve(pairs);
        self.found_for = None;
        self.pairs.clear();
        self.pairs.reserve(pairs);
        for v in [&mut self.xi, &mut self.xi_next, &mut self.roll, &mut self.roll_next] {
            v.clear();
            v.reserve(pairs);
        }
    }
}

/// Before the first block of a thread's share `share` (not the first
/// share): the pairs (i, d) with i before the share and d in it, which
/// come first in each such disc's list order, computed again from the
/// springs before the step (the thread owning i computes them too and
/// keeps their new springs and their checks), their forces added to the
/// share's sums `pending`.
#[inline(always)]
pub fn boundary_pass<L: ElasticLaw, const FRICTION: bool, const ROLLING: bool>(
    step: &ContactStep<L>,
    state: &[DiscState],
    list: &NeighbourList,
    share: std::ops::Range<usize>,
    scratch: &mut ForceScratch,
    pending: &mut [PendingSum],
) {
    let ForceScratch {
        batch,
        found,
        found_for,
        pairs,
        xi,
        xi_next,
        roll,
        roll_next,
    } = scratch;
    // Which pairs reach in: a scan of the cross lists of every disc of the
    // share, once per list build and share (they change only then).
    let wanted = Some((list.builds, share.clone()));
    if *found_for != wanted {
        found.clear();
        for d in share.clone() {
            found.extend(
                list.cross_pairs(d)
                    .iter()
                    .filter(|&&p| (list.pairs[p as usize][0] as usize) < share.start),
            );
        }
        *found_for = wanted;
    }
    pairs.clear();
    xi.clear();
    roll.clear();
    for &p in found.iter() {
        pairs.push(list.pairs[p as usize]);
        xi.push(list.xi[p as usize]);
        if ROLLING && list.rolling {
            roll.push(list.roll[p as usize]);
        }
    }
    xi_next.clear();
    xi_next.resize(xi.len(), 0.0);
    roll_next.clear();
    roll_next.resize(roll.len(), 0.0);
    let base = share.start;
    let springs = PairSprings {
        pairs,
        xi,
        xi_next,
        roll,
        roll_next,
    };
    // Without WORK: the thread owning the first disc counts these pairs' work.
    for_each_batch::<L, FRICTION, ROLLING, false, _>(step, state, springs, batch, |p, forces| {
        for (k, pair) in p.iter().enumerate() {
            let q = &mut pending[pair[1] as usize - base];
            q.fx -= forces.fx[k];
            q.fy -= forces.fy[k];
            q.torque += forces.torque_j[k];
        }
    });
}

/// A disc within reach of a wall at the last list build (a gap below the
/// skin): the only discs the walls are evaluated for until the next build.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NearWall {
    pub disc: u32,
    pub wall: u32,
}

/// The discs near each active wall, sorted by (disc, wall): a disc farther
/// than the skin from a wall cannot touch it before the list is rebuilt (no
/// disc moves half a skin between builds), and its spring against it is
/// zero. A wall removed between builds keeps its entries until the next
/// build ([`wall_force`] skips them); walls are only ever activated at a
/// build (a state restored from a frame).
pub fn near_walls(walls: &[Wall], x: &[f64], y: &[f64], radius: &[f64], skin: f64, out: &mut Vec<NearWall>) {
    out.clear();
    for d in 0..radius.len() {
        for (k, w) in walls.iter().enumerate() {
            if w.active && w.overlap(x[d], y[d], radius[d]) > -skin {
                out.push(NearWall {
                    disc: d as u32,
                    wall: k as u32,
                });
            }
        }
    }
}

/// The entries of `near` (sorted by disc) whose disc is in `discs`.
pub fn near_walls_of<'a>(near: &'a [NearWall], discs: &std::ops::Range<usize>) -> &'a [NearWall] {
    let lo = near.partition_point(|e| (e.disc as usize) < discs.start);
    let hi = near.partition_point(|e| (e.disc as usize) < discs.end);
    &near[lo..hi]
}

/// Adds the force of wall `w` (if active) on one disc to (sx, sy, st),
/// updating the disc's springs (ξ, θ_r) against it: n is the wall's normal,
/// δ the disc's overlap with it, the contact point at a = r − δ/2 from the
/// centre, δ̇ = −v·n and v_t = v·t − a·ω; with ROLLING, ω_r = ω, R_r = r and
/// I_r = J + m·r².
#[inline(always)]
pub fn wall_force<L: ElasticLaw, const FRICTION: bool, const ROLLING: bool, const WORK: bool>(
    step: &ContactStep<L>,
    (w, state): (&Wall, &DiscState),
    (spring, roll): (&mut f64, &mut f64),
    sum: (&mut f64, &mut f64, &mut f64),
    totals: &mut ContactTotals,
) {
    if !w.active {
        return;
    }
    let DiscState {
        x,
        y,
        vx,
        vy,
        omega,
        radius: r,
    } = *state;
    let overlap = w.overlap(x, y, r);
    if overlap <= 0.0 {
        if FRICTION {
            if WORK {
                let forgotten = tangential::forgotten(*spring);
                totals.work.friction += step.friction_energy(forgotten);
            }
            *spring = 0.0;
        }
        if ROLLING && *roll != 0.0 {
            // The opening contact's rolling spring, forgotten as the pairs' are.
            let f = step.resolve::<false, true, WORK>(Approach {
                rolling_radius: r,
                rolling_inertia: wall_rolling_inertia(r, &step.params.rolling.inertia),
                rolling_spring: *roll,
                ..Approach::default()
            });
            if WORK {
                totals.work.rolling += f.rolling_work;
            }
            *roll = f.rolling_spring;
        }
        return;
    }
    totals.exceeded |= overlap >= step.law.overlap_limit(r, r);
    let [nx, ny] = w.normal;
    let a = r - 0.5 * overlap;
    let f = step.resolve::<FRICTION, ROLLING, WORK>(Approach {
        touching: true,
        overlap,
        approach_rate: -(vx * nx + vy * ny),
        tangential_velocity: vy * nx - vx * ny - a * omega,
        spring: *spring,
        rolling_rate: omega,
        rolling_radius: r,
        rolling_inertia: wall_rolling_inertia(r, &step.params.rolling.inertia),
        rolling_spring: *roll,
    });
    if WORK {
        totals.work.normal_damping += f.damping_power * step.dt;
        totals.work.friction += step.friction_energy(f.friction_work);
        if FRICTION && step.damped() {
            totals.work.tangential_damping += f.tangential_damping_work;
        }
        if ROLLING {
            totals.work.rolling += f.rolling_work;
        }
    }
    *spring = f.spring;
    if ROLLING {
        *roll = f.rolling_spring;
    }
    *sum.0 += f.normal * nx - f.tangential * ny;
    *sum.1 += f.normal * ny + f.tangential * nx;
    *sum.2 += -a * f.tangential;
    if ROLLING {
        *sum.2 += f.rolling_torque;
    }
}

/// The pair and wall forces on the discs `discs` (a chunk): pending sums
/// into (fx, fy, torque), then the walls of the discs near
/// them, in (disc, wall) order, so that each disc sums pairs then walls as
/// one loop over it would. Slices are the chunk's own.
#[inline(always)]
pub fn disc_forces<L: ElasticLaw, const FRICTION: bool, const ROLLING: bool, const WORK: bool>(
    step: &ContactStep<L>,
    (walls, near, state): (&[Wall], &[NearWall], &[DiscState]),
    (discs, pending): (std::ops::Range<usize>, &mut [PendingSum]),
    (wall_xi, wall_roll): (&mut [[f64; MAX_WALLS]], &mut [[f64; MAX_WALLS]]),
    (fx, fy, tq): (&mut [f64], &mut [f64], &mut [f64]),
) -> ContactTotals {
    let base = discs.start;
    let len = discs.len();
    let (fx, fy, tq, pending) = (&mut fx[..len], &mut fy[..len], &mut tq[..len], &mut pending[..len]);
    for k in 0..len {
        (fx[k], fy[k], tq[k]) = pending[k].take();
    }
    let mut totals = ContactTotals::default();
    for e in near_walls_of(near, &discs) {
        let (d, k) = (e.disc as usize, e.disc as usize - base);
        let w = e.wall as usize;
        let sum = (&mut fx[k], &mut fy[k], &mut tq[k]);
        let springs = (&mut wall_xi[k][w], &mut wall_roll[k][w]);
        wall_force::<L, FRICTION, ROLLING, WORK>(step, (&walls[w], &state[d]), springs, sum, &mut totals);
    }
    totals
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::batch::{BATCH, LaneForces};
    use crate::model::rng::Rng;

    /// A batch's forces added to the sums through [`add_to_sums`] (groups of
    /// four with AVX2, the plain loop for the rest) equal the plain loop's
    /// sums bit for bit, for batches of every length, with pairs sharing
    /// discs (so that sums are added to more than once) and second discs
    /// beyond the share's end (left alone). Fails when a transposed row or
    /// the sign of the second disc's force is wrong.
    #[test]
    fn vector_adds_equal_the_plain_loop() {
        let mut rng = Rng::new(11);
        let mut forces = LaneForces::default();
        for k in 0..BATCH {
            forces.fx[k] = rng.range(-1.0, 1.0);
            forces.fy[k] = rng.range(-1.0, 1.0);
            forces.torque_i[k] = rng.range(-1.0, 1.0);
            forces.torque_j[k] = rng.range(-1.0, 1.0);
        }
        let (base, discs, share_end) = (40, 24, 56);
        let mut beyond = 0;
        for len in 0..=BATCH {
            // Pairs (i, j), i < j, sorted by i, some j past the share's end.
            let mut pairs: Vec<[u32; 2]> = (0..len)
                .map(|_| {
                    let i = base + (rng.uniform() * (discs - 1) as f64) as usize;
                    let j = i + 1 + (rng.uniform() * 12.0) as usize;
                    [i as u32, j.min(base + discs - 1) as u32]
                })
                .collect();
            pairs.sort_unstable();
            let start: Vec<PendingSum> = (0..discs)
                .map(|_| PendingSum {
                    fx: rng.range(-1.0, 1.0),
                    fy: rng.range(-1.0, 1.0),
                    torque: rng.range(-1.0, 1.0),
                    zero: 0.0,
                })
                .collect();
            let (mut vector, mut plain) = (start.clone(), start);
            add_to_sums(&forces, &pairs, base, share_end as u32, &mut vector);
            add_plain(&forces, 0, &pairs, base, share_end as u32, &mut plain);
            for (d, (v, p)) in vector.iter().zip(&plain).enumerate() {
                let bits = |s: &PendingSum| [s.fx, s.fy, s.torque, s.zero].map(f64::to_bits);
                assert_eq!(bits(v), bits(p), "disc {} of a batch of {len}", base + d);
            }
            beyond += pairs.iter().filter(|p| p[1] as usize >= share_end).count();
        }
        assert!(beyond > 0, "some second discs are past the share's end");
    }
}
