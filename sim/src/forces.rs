//! The force loop: pair forces over the neighbour list (in parallel, each
//! pair writing its own slot), then a gather per disc over its incidence
//! list in a fixed order, plus the walls. Forces are in the contact frame of
//! MODEL.md §3: n = (x_k − x_l)/|x_k − x_l| from l to k, t = n rotated +90°,
//! contact point at distance a_k = r_k − δ/2 from k's centre.

use crate::batch::{BATCH, for_each_batch};
use crate::contact::{ContactParams, Dissipation, resolve};
use crate::law::ElasticLaw;
use crate::neighbour::NeighbourList;
use crate::walls::{MAX_WALLS, Wall};

/// Force of one listed pair: force on i (the opposite acts on j) and the
/// torques about each disc's centre.
#[derive(Clone, Copy, Debug, Default)]
pub struct PairForce {
    pub fx: f64,
    pub fy: f64,
    pub torque_i: f64,
    pub torque_j: f64,
}

/// The state of one disc as the pair loop reads it, packed so that a
/// neighbour's data is one cache line: position, velocity (v½ during a
/// step), angular velocity (its grain's ω) and radius.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(64))]
pub struct DiscState {
    pub x: f64,
    pub y: f64,
    pub vx: f64,
    pub vy: f64,
    pub omega: f64,
    pub radius: f64,
}

/// What a pass over contacts found: whether some overlap reached the law's
/// limit (the failing contact is looked up afterwards, off the hot path),
/// and the energy its contacts dissipated (when WORK is on).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactTotals {
    pub exceeded: bool,
    pub work: Dissipation,
}

impl ContactTotals {
    #[inline(always)]
    pub fn merge(self, other: Self) -> Self {
        ContactTotals {
            exceeded: self.exceeded | other.exceeded,
            work: self.work.merge(other.work),
        }
    }
}

/// Computes the forces of pairs `pairs` (with their springs `xi`) into
/// `out`, in batches of [`BATCH`] lanes; the checks and dissipation are
/// summed per batch, in pair order.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn pair_forces<L: ElasticLaw, const FRICTION: bool, const WORK: bool>(
    law: &L,
    params: &ContactParams,
    dt: f64,
    state: &[DiscState],
    pairs: &[[u32; 2]],
    xi: &mut [f64],
    out: &mut [PairForce],
) -> ContactTotals {
    let mut out = out.chunks_mut(BATCH);
    for_each_batch::<L, FRICTION, WORK, _>(law, params, dt, state, pairs, xi, |_, forces| {
        let out = out.next().expect("one output slice per batch");
        for (k, o) in out.iter_mut().enumerate() {
            *o = PairForce {
                fx: forces.fx[k],
                fy: forces.fy[k],
                torque_i: forces.torque_i[k],
                torque_j: forces.torque_j[k],
            };
        }
    })
}

/// Pair forces on a disc from pairs (k, d) in which it is second, summed
/// while the serial pass walks the discs before it (scratch of that pass;
/// all zero between passes).
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(32))]
pub struct PendingSum {
    pub fx: f64,
    pub fy: f64,
    pub torque: f64,
}

impl PendingSum {
    /// The sum as (fx, fy, torque), leaving zeros behind.
    #[inline(always)]
    pub fn take(&mut self) -> (f64, f64, f64) {
        let s = std::mem::take(self);
        (s.fx, s.fy, s.torque)
    }
}

/// Serial pass over the list in batches of [`BATCH`] pairs: each pair's
/// force is added to the pending sums of both its discs in list order, so
/// each disc receives its terms in the order [`gather_pairs`] sums them;
/// the checks are summed per batch and per `chunk` pairs, as the parallel
/// pass (one [`pair_forces`] call per chunk) sums them. Both paths give the
/// same bits (non-contacts add zeros, which leave every sum as it is).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn pair_pass<L: ElasticLaw, const FRICTION: bool, const WORK: bool>(
    law: &L,
    params: &ContactParams,
    dt: f64,
    state: &[DiscState],
    list: &mut NeighbourList,
    pending: &mut [PendingSum],
    chunk: usize,
) -> ContactTotals {
    let (pairs, xi) = list.pairs_and_springs();
    assert!(pending.len() == state.len() && xi.len() == pairs.len());
    assert!(chunk % BATCH == 0);
    let mut totals = ContactTotals::default();
    for (p, x) in pairs.chunks(chunk).zip(xi.chunks_mut(chunk)) {
        let chunk_totals = for_each_batch::<L, FRICTION, WORK, _>(law, params, dt, state, p, x, |p, forces| {
            for (k, pair) in p.iter().enumerate() {
                let (i, j) = (pair[0] as usize, pair[1] as usize);
                let a = &mut pending[i];
                a.fx += forces.fx[k];
                a.fy += forces.fy[k];
                a.torque += forces.torque_i[k];
                let q = &mut pending[j];
                q.fx -= forces.fx[k];
                q.fy -= forces.fy[k];
                q.torque += forces.torque_j[k];
            }
        });
        totals = totals.merge(chunk_totals);
    }
    totals
}

/// Sum of the pair forces on disc `disc` in increasing pair order (pairs
/// where it is second, then its own): (fx, fy, torque about its centre).
#[inline(always)]
pub fn gather_pairs(list: &NeighbourList, out: &[PairForce], disc: usize) -> (f64, f64, f64) {
    let (mut sx, mut sy, mut st) = (0.0, 0.0, 0.0);
    for &p in list.reverse_pairs(disc) {
        let pf = &out[p as usize];
        sx -= pf.fx;
        sy -= pf.fy;
        st += pf.torque_j;
    }
    for pf in &out[list.own_pairs(disc)] {
        sx += pf.fx;
        sy += pf.fy;
        st += pf.torque_i;
    }
    (sx, sy, st)
}

/// Adds the forces of the active walls on one disc to (sx, sy, st),
/// updating the disc's wall springs.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn wall_forces<L: ElasticLaw, const FRICTION: bool, const WORK: bool>(
    law: &L,
    params: &ContactParams,
    dt: f64,
    walls: &[Wall],
    state: [f64; 6],
    springs: &mut [f64; MAX_WALLS],
    sum: &mut (f64, f64, f64),
    totals: &mut ContactTotals,
) {
    let [x, y, vx, vy, omega, r] = state;
    for (w, spring) in walls.iter().zip(springs.iter_mut()) {
        if !w.active {
            continue;
        }
        let overlap = w.overlap(x, y, r);
        if overlap <= 0.0 {
            if FRICTION {
                if WORK {
                    totals.work.friction += 0.5 * params.tangential_stiffness * *spring * *spring;
                }
                *spring = 0.0;
            }
            continue;
        }
        totals.exceeded |= overlap >= law.overlap_limit(r, r);
        let [nx, ny] = w.normal;
        let a = r - 0.5 * overlap;
        let approach = -(vx * nx + vy * ny);
        let vt = vy * nx - vx * ny - a * omega;
        let (f, _) = resolve::<L, FRICTION, WORK>(law, params, overlap, approach, vt, spring, dt, &mut totals.work);
        sum.0 += f.normal * nx - f.tangential * ny;
        sum.1 += f.normal * ny + f.tangential * nx;
        sum.2 += -a * f.tangential;
    }
}
