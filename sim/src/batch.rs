//! Pair forces in batches: the pairs of a batch are gathered into lanes
//! (structure of arrays), then one branch-free loop computes every lane, so
//! that the compiler turns it into vector instructions (four or eight pairs
//! per square root and division). Both outcomes of each choice (contact or
//! not, sliding or sticking) are computed and one is selected.
//!
//! Every lane performs exactly the operations of the scalar contact model
//! ([`crate::contact::resolve`]) in the same order, and Rust never fuses a
//! multiply and an add, so the vector and scalar builds give the same bits.
//! On x86-64 the widest vector unit the processor has is chosen at run time.

use crate::contact::ContactParams;
use crate::forces::{ContactTotals, DiscState};
use crate::law::ElasticLaw;

/// Pairs per batch.
pub const BATCH: usize = 64;

/// One batch of pairs as lanes: the geometry and relative motion of pair k
/// of the batch (i its first disc, j its second) in lane k.
#[derive(Clone, Copy)]
pub struct Lanes {
    /// x_i − x_j, y_i − y_j
    pub dx: [f64; BATCH],
    pub dy: [f64; BATCH],
    pub ri: [f64; BATCH],
    pub rj: [f64; BATCH],
    /// v_i − v_j
    pub dvx: [f64; BATCH],
    pub dvy: [f64; BATCH],
    pub wi: [f64; BATCH],
    pub wj: [f64; BATCH],
    /// Tangential spring ξ before the step; after [`compute`], the new one.
    pub xi: [f64; BATCH],
}

/// What [`compute`] gives per lane: the force on i (−force on j), the
/// torques about each centre, and (with WORK) the energy dissipated, added
/// to what the lane held (so that a run of batches sums it lane by lane).
#[derive(Clone, Copy)]
pub struct LaneForces {
    pub fx: [f64; BATCH],
    pub fy: [f64; BATCH],
    pub torque_i: [f64; BATCH],
    pub torque_j: [f64; BATCH],
    pub exceeded: [bool; BATCH],
    pub damping_work: [f64; BATCH],
    pub friction_work: [f64; BATCH],
}

impl Default for Lanes {
    fn default() -> Self {
        Lanes {
            // A pair of discs of zero radius one length apart: no contact.
            dx: [1.0; BATCH],
            dy: [0.0; BATCH],
            ri: [0.0; BATCH],
            rj: [0.0; BATCH],
            dvx: [0.0; BATCH],
            dvy: [0.0; BATCH],
            wi: [0.0; BATCH],
            wj: [0.0; BATCH],
            xi: [0.0; BATCH],
        }
    }
}

impl Default for LaneForces {
    fn default() -> Self {
        LaneForces {
            fx: [0.0; BATCH],
            fy: [0.0; BATCH],
            torque_i: [0.0; BATCH],
            torque_j: [0.0; BATCH],
            exceeded: [false; BATCH],
            damping_work: [0.0; BATCH],
            friction_work: [0.0; BATCH],
        }
    }
}

impl Lanes {
    /// Fills lanes 0..pairs.len() from the disc states; the other lanes
    /// are reset to a pair that does not touch.
    #[inline(always)]
    pub fn gather(&mut self, state: &[DiscState], pairs: &[[u32; 2]], xi: &[f64]) {
        let len = pairs.len();
        debug_assert!(len <= BATCH && xi.len() == len);
        for (k, (p, &spring)) in pairs.iter().zip(xi).enumerate() {
            let (a, b) = (&state[p[0] as usize], &state[p[1] as usize]);
            self.dx[k] = a.x - b.x;
            self.dy[k] = a.y - b.y;
            self.ri[k] = a.radius;
            self.rj[k] = b.radius;
            self.dvx[k] = a.vx - b.vx;
            self.dvy[k] = a.vy - b.vy;
            self.wi[k] = a.omega;
            self.wj[k] = b.omega;
            self.xi[k] = spring;
        }
        for k in len..BATCH {
            self.dx[k] = 1.0;
            self.dy[k] = 0.0;
            self.ri[k] = 0.0;
            self.rj[k] = 0.0;
            self.xi[k] = 0.0;
        }
    }
}

/// The contact model of MODEL.md §3 on every lane: n = (x_i − x_j)/|·|,
/// δ = r_i + r_j − |x_i − x_j|, F_n = f_el(δ) + β_n·δ̇ (clamped at zero when
/// asked), ξ ← ξ + v_t·dt, F_t = −κ_t·ξ capped at μ·|F_n|. Lanes that do not
/// touch get zero force and a forgotten spring (with WORK, its energy in
/// `friction_work`). The work is added to `out`'s lanes, not stored; the
/// damping work without its factor dt, which [`for_each_batch`] applies to
/// the sum.
/// Every lane is computed, the unused lanes of a partial batch on the
/// no-contact pair [`Lanes::gather`] leaves there (zero force, zero work):
/// a loop of fixed length is vectorized whole, with WORK too, where a loop
/// over the filled lanes only fell back to scalar code with WORK (2.7× the
/// force time).
/// On a lane without contact, δ̇ and f_el are set to zero, which makes F_n,
/// then F_t, every force and torque and the damping work zero (of either
/// sign) without a select per output.
#[inline(always)]
pub fn compute<L: ElasticLaw, const FRICTION: bool, const WORK: bool>(
    law: &L,
    params: &ContactParams,
    dt: f64,
    lanes: &mut Lanes,
    out: &mut LaneForces,
) {
    let beta = params.normal_damping;
    let mu = params.friction;
    let kt = params.tangential_stiffness;
    let half_kt = 0.5 * kt;
    let clamp = params.clamp_attractive;
    for k in 0..BATCH {
        let (dx, dy) = (lanes.dx[k], lanes.dy[k]);
        let (ri, rj) = (lanes.ri[k], lanes.rj[k]);
        let dist2 = dx * dx + dy * dy;
        let reach = ri + rj;
        let contact = dist2 < reach * reach;
        let dist = dist2.sqrt();
        let inv = 1.0 / dist;
        let (nx, ny) = (dx * inv, dy * inv);
        // The laws see δ ≥ 0 only (lanes without contact are discarded).
        let overlap = if contact { reach - dist } else { 0.0 };
        out.exceeded[k] = contact & (overlap >= law.overlap_limit(ri, rj));
        let ai = ri - 0.5 * overlap;
        let aj = rj - 0.5 * overlap;
        let (dvx, dvy) = (lanes.dvx[k], lanes.dvy[k]);
        let approach = if contact { -(dvx * nx + dvy * ny) } else { 0.0 };
        // f_el(0) is not exactly zero for every law (wca).
        let elastic = if contact { law.force(overlap) } else { 0.0 };
        let damped = elastic + beta * approach;
        let normal = if clamp & (damped < 0.0) { 0.0 } else { damped };
        let mut tangential = 0.0;
        if FRICTION {
            let old = lanes.xi[k];
            let vt = dvy * nx - dvx * ny - (ai * lanes.wi[k] + aj * lanes.wj[k]);
            let slip = vt * dt;
            let trial = old + slip;
            let cap = mu * normal.abs();
            let sticking = -kt * trial;
            let sliding = sticking.abs() > cap;
            let sign = trial.signum();
            tangential = if sliding { -cap * sign } else { sticking };
            let spring = if sliding { sign * cap / kt } else { trial };
            lanes.xi[k] = if contact { spring } else { 0.0 };
            if WORK {
                // Sliding: ½κ_t·ξ_old² − ½κ_t·ξ² − F_t·v_t·dt, where
                // ½κ_t·ξ² = −½F_t·ξ; without contact F_t is zero and this
                // is the forgotten spring's ½κ_t·ξ_old²; sticking: zero.
                let work = half_kt * old * old + tangential * (0.5 * spring - slip);
                out.friction_work[k] += if contact & !sliding { 0.0 } else { work };
            }
        }
        if WORK {
            out.damping_work[k] += (normal - elastic) * approach;
        }
        out.fx[k] = normal * nx - tangential * ny;
        out.fy[k] = normal * ny + tangential * nx;
        out.torque_i[k] = -ai * tangential;
        out.torque_j[k] = -aj * tangential;
    }
}

/// Computes pairs `pairs` (springs `xi` before the step, the new ones into
/// `xi_next`) batch by batch and hands each batch's forces to
/// `each(pairs of the batch, forces)`;
/// returns the checks and dissipation. The dissipation is summed lane by
/// lane over the batches (independent sums the vector unit adds at once),
/// then over the lanes in order: a fixed order, so the same bits whatever
/// the thread count.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn for_each_batch<L, const FRICTION: bool, const WORK: bool, F>(
    law: &L,
    params: &ContactParams,
    dt: f64,
    state: &[DiscState],
    pairs: &[[u32; 2]],
    xi: &[f64],
    xi_next: &mut [f64],
    mut each: F,
) -> ContactTotals
where
    L: ElasticLaw,
    F: FnMut(&[[u32; 2]], &LaneForces),
{
    let mut lanes = Lanes::default();
    let mut forces = LaneForces::default();
    let mut exceeded = [false; BATCH];
    assert!(xi.len() == pairs.len() && xi_next.len() == pairs.len());
    for ((p, x), next) in pairs.chunks(BATCH).zip(xi.chunks(BATCH)).zip(xi_next.chunks_mut(BATCH)) {
        lanes.gather(state, p, x);
        compute_fastest::<L, FRICTION, WORK>(law, params, dt, &mut lanes, &mut forces);
        each(p, &forces);
        if FRICTION {
            next.copy_from_slice(&lanes.xi[..next.len()]);
        }
        // Padding lanes (beyond p.len()) touch nothing: no check, no work.
        for (e, &f) in exceeded.iter_mut().zip(&forces.exceeded) {
            *e |= f;
        }
    }
    let mut totals = ContactTotals {
        exceeded: exceeded.iter().any(|&e| e),
        ..ContactTotals::default()
    };
    if WORK {
        for (d, f) in forces.damping_work.iter().zip(&forces.friction_work) {
            totals.work.normal_damping += d;
            totals.work.friction += f;
        }
        totals.work.normal_damping *= dt;
    }
    totals
}

/// [`compute`] with the widest vector unit of this processor.
#[inline(always)]
pub fn compute_fastest<L: ElasticLaw, const FRICTION: bool, const WORK: bool>(
    law: &L,
    params: &ContactParams,
    dt: f64,
    lanes: &mut Lanes,
    out: &mut LaneForces,
) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the processor has AVX-512F (checked above).
            return unsafe { compute_avx512::<L, FRICTION, WORK>(law, params, dt, lanes, out) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2 (checked above).
            return unsafe { compute_avx2::<L, FRICTION, WORK>(law, params, dt, lanes, out) };
        }
    }
    compute::<L, FRICTION, WORK>(law, params, dt, lanes, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn compute_avx512<L: ElasticLaw, const FRICTION: bool, const WORK: bool>(
    law: &L,
    params: &ContactParams,
    dt: f64,
    lanes: &mut Lanes,
    out: &mut LaneForces,
) {
    compute::<L, FRICTION, WORK>(law, params, dt, lanes, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn compute_avx2<L: ElasticLaw, const FRICTION: bool, const WORK: bool>(
    law: &L,
    params: &ContactParams,
    dt: f64,
    lanes: &mut Lanes,
    out: &mut LaneForces,
) {
    compute::<L, FRICTION, WORK>(law, params, dt, lanes, out)
}
