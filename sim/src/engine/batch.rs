//! Pair forces in batches: the pairs of a batch are gathered into lanes
//! (structure of arrays), then one branch-free loop computes every lane, so
//! that the compiler turns it into vector instructions (four or eight pairs
//! per square root and division). Both outcomes of each choice (contact or
//! not, sliding or sticking) are computed and one is selected.
//!
//! Every lane calls the one contact model ([`ContactStep::resolve`]), and
//! Rust never fuses a multiply and an add, so the vector and scalar builds,
//! and the walls and the recorder that call the model one contact at a
//! time, give the same bits. The vector unit is the widest the build
//! targets (`target-cpu`).

use crate::model::contact::law::ElasticLaw;
use crate::model::contact::rolling::{rolling_inertia, rolling_radius};
use crate::model::contact::{Approach, ContactStep, Dissipation};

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

/// Pairs per batch.
pub const BATCH: usize = 64;

/// One batch of pairs as lanes: the geometry and relative motion of pair k
/// of the batch (i its first disc, j its second) in lane k. Aligned so that
/// every array starts a cache line (the AVX-512 gather stores whole lines).
#[derive(Clone, Copy)]
#[repr(C, align(64))]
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
    /// With ROLLING: the rolling spring θ_r, as `xi`.
    pub roll: [f64; BATCH],
}

/// What [`compute`] gives per lane: the force on i (−force on j), the
/// torques about each centre, and (with WORK) the energy dissipated, per
/// lane and added to eight running sums (so that a run of batches sums it
/// in a fixed order).
#[derive(Clone, Copy)]
pub struct LaneForces {
    pub fx: [f64; BATCH],
    pub fy: [f64; BATCH],
    pub torque_i: [f64; BATCH],
    pub torque_j: [f64; BATCH],
    pub exceeded: [bool; BATCH],
    /// With WORK: the work of each lane of the batch, the damping work
    /// without its factor dt, the friction work without its factor ½κ_t.
    pub damping_lane: [f64; BATCH],
    pub friction_lane: [f64; BATCH],
    /// With ROLLING and WORK: the rolling torque's work over the step.
    pub rolling_lane: [f64; BATCH],
    /// With tangential damping and WORK: the dashpot's work over the step.
    pub tangential_damping_lane: [f64; BATCH],
    /// Lane l holds the work of lanes l, l + 8, l + 16, … of every batch
    /// so far: eight sums, one vector register's worth.
    pub damping_work: [f64; WORK_LANES],
    pub friction_work: [f64; WORK_LANES],
    pub rolling_work: [f64; WORK_LANES],
    pub tangential_damping_work: [f64; WORK_LANES],
}

/// Sums of the dissipated work per batch (see [`LaneForces::damping_work`]).
pub const WORK_LANES: usize = 8;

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
            roll: [0.0; BATCH],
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
            damping_lane: [0.0; BATCH],
            friction_lane: [0.0; BATCH],
            rolling_lane: [0.0; BATCH],
            tangential_damping_lane: [0.0; BATCH],
            damping_work: [0.0; WORK_LANES],
            friction_work: [0.0; WORK_LANES],
            rolling_work: [0.0; WORK_LANES],
            tangential_damping_work: [0.0; WORK_LANES],
        }
    }
}

/// One thread's lanes and lane forces, kept between blocks and steps: made
/// anew for every block they were 8 KiB of stores before its first batch.
/// Nothing is left over from an earlier batch: [`Lanes::gather`] resets
/// every lane it does not fill to a pair that does not touch, and
/// [`compute`] writes every output lane (the work lanes, which it adds to,
/// are zeroed by [`for_each_batch`]).
#[derive(Clone, Copy, Default)]
pub struct BatchScratch {
    lanes: Lanes,
    forces: LaneForces,
}

impl std::fmt::Debug for BatchScratch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("BatchScratch")
    }
}

impl Lanes {
    /// Fills lanes 0..pairs.len() from the disc states and springs (the
    /// rolling springs `roll` with `rolls`, EPSD; otherwise they are not
    /// read and the lanes' stay as they are, zero); the other lanes are
    /// reset to a pair of resting discs of zero radius that do not touch.
    #[inline(always)]
    pub fn gather(&mut self, state: &[DiscState], pairs: &[[u32; 2]], (xi, roll): (&[f64], &[f64]), rolls: bool) {
        let len = pairs.len();
        debug_assert!(len <= BATCH && xi.len() == len);
        copy_lanes(&mut self.xi[..len], xi);
        if rolls {
            copy_lanes(&mut self.roll[..len], roll);
        }
        #[cfg(all(target_arch = "x86_64", target_feature = "avx512f"))]
        let start = {
            let whole = len - len % 8;
            for k in (0..whole).step_by(8) {
                // SAFETY: k + 8 ≤ len ≤ BATCH; every pair indexes `state`
                // (checked inside).
                unsafe { self.gather_eight_avx512(state, &pairs[k..k + 8], k) };
            }
            whole
        };
        #[cfg(not(all(target_arch = "x86_64", target_feature = "avx512f")))]
        let start = 0;
        for (k, p) in pairs.iter().enumerate().skip(start) {
            let (a, b) = (&state[p[0] as usize], &state[p[1] as usize]);
            self.dx[k] = a.x - b.x;
            self.dy[k] = a.y - b.y;
            self.ri[k] = a.radius;
            self.rj[k] = b.radius;
            self.dvx[k] = a.vx - b.vx;
            self.dvy[k] = a.vy - b.vy;
            self.wi[k] = a.omega;
            self.wj[k] = b.omega;
        }
        // Every field, not just the geometry: the lanes are reused, and a
        // lane's outputs must not depend on what an earlier batch left.
        for k in len..BATCH {
            self.dx[k] = 1.0;
            self.dy[k] = 0.0;
            self.ri[k] = 0.0;
            self.rj[k] = 0.0;
            self.dvx[k] = 0.0;
            self.dvy[k] = 0.0;
            self.wi[k] = 0.0;
            self.wj[k] = 0.0;
            self.xi[k] = 0.0;
            if rolls {
                self.roll[k] = 0.0;
            }
        }
    }

    /// Lanes `k..k + 8` from eight pairs, with the values of the plain loop
    /// of [`Self::gather`]: each pair's two states are read as one masked
    /// 64-byte load each (the six fields, not the padding) and combined into
    /// (dx, dy, dvx, dvy, ω_i, r_i, ω_j, r_j); the eight rows are transposed
    /// in registers (three rounds of eight shuffles) and each field written
    /// as one store (docs/PERFORMANCE.md, "The gather").
    #[cfg(all(target_arch = "x86_64", target_feature = "avx512f"))]
    #[inline(always)]
    unsafe fn gather_eight_avx512(&mut self, state: &[DiscState], pairs: &[[u32; 2]], k: usize) {
        use std::arch::x86_64::*;
        const FIELDS: __mmask8 = 0b0011_1111;
        const DIFFERENCES: __mmask8 = 0b0000_1111;
        assert!(pairs.len() == 8 && k + 8 <= BATCH);
        // SAFETY: indices are checked against `state` before each load; a
        // DiscState holds its six f64 fields first (repr(C)); the eight
        // stores go to lanes k..k + 8 of arrays of BATCH.
        unsafe {
            let rows_of_a_and_b = _mm512_set_epi64(13, 12, 5, 4, 3, 2, 1, 0);
            let row = |p: &[u32; 2]| {
                let (a, b) = (&state[p[0] as usize], &state[p[1] as usize]);
                let a = _mm512_maskz_loadu_pd(FIELDS, a as *const DiscState as *const f64);
                let b = _mm512_maskz_loadu_pd(FIELDS, b as *const DiscState as *const f64);
                // (x_i, y_i, vx_i, vy_i, ω_i, r_i, ω_j, r_j), then the first
                // four minus j's.
                let t = _mm512_permutex2var_pd(a, rows_of_a_and_b, b);
                _mm512_mask_sub_pd(t, DIFFERENCES, t, b)
            };
            let v: [__m512d; 8] = std::array::from_fn(|m| row(&pairs[m]));
            // Round 1: pairs (0,1), (2,3), … interleaved by even and odd field.
            let even = |m: usize| _mm512_unpacklo_pd(v[m], v[m + 1]);
            let odd = |m: usize| _mm512_unpackhi_pd(v[m], v[m + 1]);
            let t = [even(0), odd(0), even(2), odd(2), even(4), odd(4), even(6), odd(6)];
            // Round 2: fields f and f + 4 (f = 0, 2 | 1, 3) of four pairs.
            let low = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0);
            let high = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
            let u = [
                _mm512_permutex2var_pd(t[0], low, t[2]),  // fields 0, 4 of pairs 0-3
                _mm512_permutex2var_pd(t[1], low, t[3]),  // 1, 5
                _mm512_permutex2var_pd(t[0], high, t[2]), // 2, 6
                _mm512_permutex2var_pd(t[1], high, t[3]), // 3, 7
                _mm512_permutex2var_pd(t[4], low, t[6]),  // the same of pairs 4-7
                _mm512_permutex2var_pd(t[5], low, t[7]),
                _mm512_permutex2var_pd(t[4], high, t[6]),
                _mm512_permutex2var_pd(t[5], high, t[7]),
            ];
            // Round 3: field f of pairs 0-3 and of 4-7.
            let first = |m: usize| _mm512_shuffle_f64x2::<0b0100_0100>(u[m], u[m + 4]);
            let second = |m: usize| _mm512_shuffle_f64x2::<0b1110_1110>(u[m], u[m + 4]);
            let field = [
                first(0),
                first(1),
                first(2),
                first(3),
                second(0),
                second(1),
                second(2),
                second(3),
            ];
            let out = [
                &mut self.dx,
                &mut self.dy,
                &mut self.dvx,
                &mut self.dvy,
                &mut self.wi,
                &mut self.ri,
                &mut self.wj,
                &mut self.rj,
            ];
            for (lanes, f) in out.into_iter().zip(field) {
                _mm512_storeu_pd(lanes.as_mut_ptr().add(k), f);
            }
        }
    }
}

/// The pair geometry of every lane and the contact model on it
/// ([`ContactStep::resolve`]): n = (x_i − x_j)/|·|,
/// δ = r_i + r_j − |x_i − x_j|, the contact point at a_i = r_i − δ/2 from
/// i's centre, δ̇ = −(v_i − v_j)·n and v_t = (v_i − v_j)·t − (a_i·ω_i + a_j·ω_j);
/// with ROLLING, ω_r = ω_i − ω_j, R_r = r_i·r_j/(r_i + r_j) and the rolling
/// inertia I_r of the two discs, the rolling torque M_r added to i's torque
/// and taken from j's, the new rolling spring in the lane.
/// Lanes that do not touch get zero force and a forgotten spring (with
/// WORK, its energy in `friction_work`). The work is added to `out`'s
/// [`WORK_LANES`] sums, not stored; the damping work without its factor dt
/// and the friction work without its factor ½κ_t, which [`for_each_batch`]
/// applies to the sum. Every lane is computed, the unused lanes of a
/// partial batch on the no-contact pair [`Lanes::gather`] leaves there
/// (zero force, zero work): a loop of fixed length is vectorized whole.
/// Whether the tangential spring has a dashpot is chosen here, once a
/// batch, so that the loop has no branch and the undamped one pays nothing.
#[inline(always)]
pub fn compute<L: ElasticLaw, const FRICTION: bool, const ROLLING: bool, const WORK: bool>(
    step: &ContactStep<L>,
    lanes: &mut Lanes,
    out: &mut LaneForces,
) {
    match (FRICTION && step.damped(), ROLLING && step.epsd()) {
        (true, true) => compute_with::<L, FRICTION, true, ROLLING, true, WORK>(step, lanes, out),
        (true, false) => compute_with::<L, FRICTION, true, ROLLING, false, WORK>(step, lanes, out),
        (false, true) => compute_with::<L, FRICTION, false, ROLLING, true, WORK>(step, lanes, out),
        (false, false) => compute_with::<L, FRICTION, false, ROLLING, false, WORK>(step, lanes, out),
    }
}

/// [`compute`] with the tangential dashpot (DAMPED) or without, EPSD
/// rolling resistance or the constant torque (with ROLLING).
#[inline(always)]
fn compute_with<
    L: ElasticLaw,
    const FRICTION: bool,
    const DAMPED: bool,
    const ROLLING: bool,
    const EPSD: bool,
    const WORK: bool,
>(
    step: &ContactStep<L>,
    lanes: &mut Lanes,
    out: &mut LaneForces,
) {
    for k in 0..BATCH {
        let (dx, dy) = (lanes.dx[k], lanes.dy[k]);
        let (ri, rj) = (lanes.ri[k], lanes.rj[k]);
        let dist2 = dx * dx + dy * dy;
        let reach = ri + rj;
        let contact = dist2 < reach * reach;
        let dist = dist2.sqrt();
        let inv = 1.0 / dist;
        let (nx, ny) = (dx * inv, dy * inv);
        let overlap = if contact { reach - dist } else { 0.0 };
        out.exceeded[k] = contact & (overlap >= step.law.overlap_limit(ri, rj));
        let ai = ri - 0.5 * overlap;
        let aj = rj - 0.5 * overlap;
        let (dvx, dvy) = (lanes.dvx[k], lanes.dvy[k]);
        let r = step.resolve_with::<FRICTION, DAMPED, ROLLING, EPSD, WORK>(Approach {
            touching: contact,
            overlap,
            approach_rate: -(dvx * nx + dvy * ny),
            tangential_velocity: dvy * nx - dvx * ny - (ai * lanes.wi[k] + aj * lanes.wj[k]),
            spring: lanes.xi[k],
            rolling_rate: lanes.wi[k] - lanes.wj[k],
            rolling_radius: rolling_radius(ri, rj),
            rolling_inertia: rolling_inertia(ri, rj, &step.params.rolling.inertia),
            rolling_spring: lanes.roll[k],
        });
        if FRICTION {
            lanes.xi[k] = r.spring;
            if WORK {
                out.friction_lane[k] = r.friction_work;
                if DAMPED {
                    out.tangential_damping_lane[k] = r.tangential_damping_work;
                }
            }
        }
        if WORK {
            out.damping_lane[k] = r.damping_power;
        }
        out.fx[k] = r.normal * nx - r.tangential * ny;
        out.fy[k] = r.normal * ny + r.tangential * nx;
        out.torque_i[k] = -ai * r.tangential;
        out.torque_j[k] = -aj * r.tangential;
        if ROLLING {
            out.torque_i[k] += r.rolling_torque;
            out.torque_j[k] -= r.rolling_torque;
            if EPSD {
                lanes.roll[k] = r.rolling_spring;
            }
            if WORK {
                out.rolling_lane[k] = r.rolling_work;
            }
        }
    }
    if WORK {
        // Eight sums a batch, in registers, then added to `out`'s.
        let mut damping = [0.0; WORK_LANES];
        let mut friction = [0.0; WORK_LANES];
        let mut rolling = [0.0; WORK_LANES];
        let mut dashpot = [0.0; WORK_LANES];
        for v in 0..BATCH / WORK_LANES {
            for l in 0..WORK_LANES {
                damping[l] += out.damping_lane[v * WORK_LANES + l];
                if FRICTION {
                    friction[l] += out.friction_lane[v * WORK_LANES + l];
                }
                if ROLLING {
                    rolling[l] += out.rolling_lane[v * WORK_LANES + l];
                }
                if DAMPED {
                    dashpot[l] += out.tangential_damping_lane[v * WORK_LANES + l];
                }
            }
        }
        for l in 0..WORK_LANES {
            out.damping_work[l] += damping[l];
            out.friction_work[l] += friction[l];
            if ROLLING {
                out.rolling_work[l] += rolling[l];
            }
            if DAMPED {
                out.tangential_damping_work[l] += dashpot[l];
            }
        }
    }
}

/// The pairs of a pass with their springs before the step and the buffers
/// the new ones go to, one of each per pair; the rolling springs only with
/// EPSD rolling resistance (otherwise neither read nor written, and may be
/// empty).
pub struct PairSprings<'a> {
    pub pairs: &'a [[u32; 2]],
    pub xi: &'a [f64],
    pub xi_next: &'a mut [f64],
    pub roll: &'a [f64],
    pub roll_next: &'a mut [f64],
}

/// Computes the pairs of `springs` batch by batch and hands each batch's forces to
/// `each(pairs of the batch, forces)`;
/// returns the checks and dissipation. The dissipation is summed lane by
/// lane over the batches (independent sums the vector unit adds at once),
/// then over the lanes in order: a fixed order, so the same bits whatever
/// the thread count.
#[inline(always)]
pub fn for_each_batch<L, const FRICTION: bool, const ROLLING: bool, const WORK: bool, F>(
    step: &ContactStep<L>,
    state: &[DiscState],
    springs: PairSprings,
    scratch: &mut BatchScratch,
    mut each: F,
) -> ContactTotals
where
    L: ElasticLaw,
    F: FnMut(&[[u32; 2]], &LaneForces),
{
    let BatchScratch { lanes, forces } = scratch;
    if WORK {
        forces.damping_work = [0.0; WORK_LANES];
        forces.friction_work = [0.0; WORK_LANES];
        forces.rolling_work = [0.0; WORK_LANES];
        forces.tangential_damping_work = [0.0; WORK_LANES];
    }
    let mut exceeded = [false; BATCH];
    let PairSprings {
        pairs,
        xi,
        xi_next,
        roll,
        roll_next,
    } = springs;
    assert!(xi.len() == pairs.len() && xi_next.len() == pairs.len());
    // Rolling springs are kept for EPSD only.
    let rolls = ROLLING && step.epsd();
    if rolls {
        assert!(roll.len() == pairs.len() && roll_next.len() == pairs.len());
    }
    for (b, p) in pairs.chunks(BATCH).enumerate() {
        let batch = b * BATCH..b * BATCH + p.len();
        let roll = if rolls { &roll[batch.clone()] } else { &[][..] };
        lanes.gather(state, p, (&xi[batch.clone()], roll), rolls);
        compute_fastest::<L, FRICTION, ROLLING, WORK>(step, lanes, forces);
        each(p, forces);
        if FRICTION {
            copy_lanes(&mut xi_next[batch.clone()], &lanes.xi[..p.len()]);
        }
        if rolls {
            copy_lanes(&mut roll_next[batch], &lanes.roll[..p.len()]);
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
        totals.work.normal_damping *= step.dt;
        totals.work.friction = step.friction_energy(totals.work.friction);
        if ROLLING {
            for r in &forces.rolling_work {
                totals.work.rolling += r;
            }
        }
        if FRICTION && step.damped() {
            for d in &forces.tangential_damping_work {
                totals.work.tangential_damping += d;
            }
        }
    }
    totals
}

/// `dst` ← `src` (equal lengths, at most a batch) eight values at a time,
/// inline: `copy_from_slice` of a length unknown at compile time is a call
/// to `memcpy`, which costs more than these few hundred bytes.
#[inline(always)]
fn copy_lanes(dst: &mut [f64], src: &[f64]) {
    assert!(dst.len() == src.len());
    let mut to = dst.chunks_exact_mut(8);
    let mut from = src.chunks_exact(8);
    for (d, s) in (&mut to).zip(&mut from) {
        let s: &[f64; 8] = s.try_into().expect("chunks of eight");
        d.copy_from_slice(s);
    }
    for (d, s) in to.into_remainder().iter_mut().zip(from.remainder()) {
        *d = *s;
    }
}

/// [`compute`] with the widest vector unit the build targets. The choice is
/// made at compile time (`target-cpu`), never at run time, so that a
/// build's vector path is fixed and recorded (`crate::run::origin::VECTOR_PATH`).
#[inline(always)]
pub fn compute_fastest<L: ElasticLaw, const FRICTION: bool, const ROLLING: bool, const WORK: bool>(
    step: &ContactStep<L>,
    lanes: &mut Lanes,
    out: &mut LaneForces,
) {
    #[cfg(target_arch = "x86_64")]
    {
        if cfg!(target_feature = "avx512f") {
            // SAFETY: the build targets processors with AVX-512F.
            return unsafe { compute_avx512::<L, FRICTION, ROLLING, WORK>(step, lanes, out) };
        }
        if cfg!(target_feature = "avx2") {
            // SAFETY: the build targets processors with AVX2.
            return unsafe { compute_avx2::<L, FRICTION, ROLLING, WORK>(step, lanes, out) };
        }
    }
    compute::<L, FRICTION, ROLLING, WORK>(step, lanes, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn compute_avx512<L: ElasticLaw, const FRICTION: bool, const ROLLING: bool, const WORK: bool>(
    step: &ContactStep<L>,
    lanes: &mut Lanes,
    out: &mut LaneForces,
) {
    compute::<L, FRICTION, ROLLING, WORK>(step, lanes, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn compute_avx2<L: ElasticLaw, const FRICTION: bool, const ROLLING: bool, const WORK: bool>(
    step: &ContactStep<L>,
    lanes: &mut Lanes,
    out: &mut LaneForces,
) {
    compute::<L, FRICTION, ROLLING, WORK>(step, lanes, out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::rng::Rng;

    /// [`Lanes::gather`] (groups of eight with AVX-512, the plain loop for
    /// the rest) puts each pair's differences, radii, spins and springs in its
    /// lane and the no-contact pair in the lanes after, for batches of every
    /// length. Fails when a transposed row or field is misplaced.
    #[test]
    fn gathered_lanes_hold_each_pairs_own_values() {
        let mut rng = Rng::new(5);
        let state: Vec<DiscState> = (0..50)
            .map(|_| DiscState {
                x: rng.range(-5.0, 5.0),
                y: rng.range(-5.0, 5.0),
                vx: rng.range(-1.0, 1.0),
                vy: rng.range(-1.0, 1.0),
                omega: rng.range(-1.0, 1.0),
                radius: rng.range(0.4, 0.6),
            })
            .collect();
        let mut lanes = Lanes::default();
        for len in 0..=BATCH {
            let pairs: Vec<[u32; 2]> = (0..len)
                .map(|_| [(rng.uniform() * 25.0) as u32, 25 + (rng.uniform() * 25.0) as u32])
                .collect();
            let xi: Vec<f64> = (0..len).map(|_| rng.range(-0.1, 0.1)).collect();
            let roll: Vec<f64> = (0..len).map(|_| rng.range(-0.1, 0.1)).collect();
            // Whatever the last batch left is overwritten.
            lanes.dvx = [f64::NAN; BATCH];
            lanes.roll = [f64::NAN; BATCH];
            lanes.gather(&state, &pairs, (&xi, &roll), true);
            for (k, p) in pairs.iter().enumerate() {
                let (a, b) = (&state[p[0] as usize], &state[p[1] as usize]);
                let expected = [
                    a.x - b.x,
                    a.y - b.y,
                    a.radius,
                    b.radius,
                    a.vx - b.vx,
                    a.vy - b.vy,
                    a.omega,
                    b.omega,
                    xi[k],
                    roll[k],
                ];
                let got = [
                    lanes.dx[k],
                    lanes.dy[k],
                    lanes.ri[k],
                    lanes.rj[k],
                    lanes.dvx[k],
                    lanes.dvy[k],
                    lanes.wi[k],
                    lanes.wj[k],
                    lanes.xi[k],
                    lanes.roll[k],
                ];
                assert_eq!(got.map(f64::to_bits), expected.map(f64::to_bits), "lane {k} of {len}");
            }
            for k in len..BATCH {
                let got = [
                    lanes.dx[k],
                    lanes.dy[k],
                    lanes.ri[k],
                    lanes.rj[k],
                    lanes.xi[k],
                    lanes.roll[k],
                ];
                assert_eq!(got, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0], "padding lane {k} of {len}");
            }
        }
    }
}
