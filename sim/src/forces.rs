//! The force loop: pair forces over the neighbour list (in parallel, each
//! pair writing its own slot), then a gather per disc over its incidence
//! list in a fixed order, plus the walls. Forces are in the contact frame of
//! MODEL.md §3: n = (x_k − x_l)/|x_k − x_l| from l to k, t = n rotated +90°,
//! contact point at distance a_k = r_k − δ/2 from k's centre.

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

/// Read-only disc state for the force loop.
#[derive(Clone, Copy)]
pub struct DiscView<'a> {
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub vx: &'a [f64],
    pub vy: &'a [f64],
    /// Angular velocity of the disc (its grain's ω).
    pub omega: &'a [f64],
    pub radius: &'a [f64],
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

/// Force of the listed pair (i, j) with spring `spring`, or `None` (and
/// the spring forgotten, its energy dissipated) when the discs do not
/// overlap. Sets `totals.exceeded` when the overlap reaches the law's limit.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pair_force<L: ElasticLaw, const FRICTION: bool, const WORK: bool>(
    law: &L,
    params: &ContactParams,
    dt: f64,
    d: &DiscView,
    i: usize,
    j: usize,
    spring: &mut f64,
    totals: &mut ContactTotals,
) -> Option<PairForce> {
    let dx = d.x[i] - d.x[j];
    let dy = d.y[i] - d.y[j];
    let dist2 = dx * dx + dy * dy;
    let (ri, rj) = (d.radius[i], d.radius[j]);
    let reach = ri + rj;
    if dist2 >= reach * reach {
        if FRICTION {
            if WORK {
                totals.work.friction += 0.5 * params.tangential_stiffness * *spring * *spring;
            }
            *spring = 0.0;
        }
        return None;
    }
    let dist = dist2.sqrt();
    let inv = 1.0 / dist;
    let (nx, ny) = (dx * inv, dy * inv);
    let overlap = reach - dist;
    // A NaN here comes with NaN velocities, caught by the energy check.
    totals.exceeded |= overlap >= law.overlap_limit(ri, rj);
    let ai = ri - 0.5 * overlap;
    let aj = rj - 0.5 * overlap;
    let dvx = d.vx[i] - d.vx[j];
    let dvy = d.vy[i] - d.vy[j];
    let approach = -(dvx * nx + dvy * ny);
    let vt = dvy * nx - dvx * ny - (ai * d.omega[i] + aj * d.omega[j]);
    let (f, _) = resolve::<L, FRICTION, WORK>(law, params, overlap, approach, vt, spring, dt, &mut totals.work);
    Some(PairForce {
        fx: f.normal * nx - f.tangential * ny,
        fy: f.normal * ny + f.tangential * nx,
        torque_i: -ai * f.tangential,
        torque_j: -aj * f.tangential,
    })
}

/// Computes the forces of pairs `pairs` (with their springs `xi`) into `out`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn pair_forces<L: ElasticLaw, const FRICTION: bool, const WORK: bool>(
    law: &L,
    params: &ContactParams,
    dt: f64,
    d: &DiscView,
    pairs: &[[u32; 2]],
    xi: &mut [f64],
    out: &mut [PairForce],
) -> ContactTotals {
    let mut totals = ContactTotals::default();
    for ((p, spring), o) in pairs.iter().zip(xi.iter_mut()).zip(out.iter_mut()) {
        let (i, j) = (p[0] as usize, p[1] as usize);
        *o = pair_force::<L, FRICTION, WORK>(law, params, dt, d, i, j, spring, &mut totals).unwrap_or_default();
    }
    totals
}

/// Per-disc sums of pair forces and torques (scratch of the serial path).
#[derive(Clone, Debug, Default)]
pub struct PairSums {
    pub fx: Vec<f64>,
    pub fy: Vec<f64>,
    pub torque: Vec<f64>,
}

/// Serial path: computes every pair's force once and adds it to both discs
/// in pair order. Each disc then receives its terms in the same order as
/// [`gather_pairs`] sums them (pairs where it is second come first in the
/// list), so both paths give the same bits; skipped non-contacts would only
/// have added +0.
#[allow(clippy::too_many_arguments)]
pub fn scatter_pair_forces<L: ElasticLaw, const FRICTION: bool, const WORK: bool>(
    law: &L,
    params: &ContactParams,
    dt: f64,
    d: &DiscView,
    pairs: &[[u32; 2]],
    xi: &mut [f64],
    sums: &mut PairSums,
) -> ContactTotals {
    let n = d.radius.len();
    for v in [&mut sums.fx, &mut sums.fy, &mut sums.torque] {
        v.clear();
        v.resize(n, 0.0);
    }
    let (sx, sy, st) = (&mut sums.fx[..n], &mut sums.fy[..n], &mut sums.torque[..n]);
    let mut totals = ContactTotals::default();
    for (p, spring) in pairs.iter().zip(xi.iter_mut()) {
        let (i, j) = (p[0] as usize, p[1] as usize);
        if let Some(f) = pair_force::<L, FRICTION, WORK>(law, params, dt, d, i, j, spring, &mut totals) {
            sx[i] += f.fx;
            sy[i] += f.fy;
            st[i] += f.torque_i;
            sx[j] -= f.fx;
            sy[j] -= f.fy;
            st[j] += f.torque_j;
        }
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
