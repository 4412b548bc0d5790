//! The tangential spring with its Coulomb cap (MODEL.md §3): the spring ξ
//! (length) accumulates the slip v_t·dt, F_t = −κ_t·ξ, and where
//! |F_t| > μ·|F_n| the contact slides: F_t = −μ·|F_n|·sign ξ and ξ is cut
//! back to μ·|F_n|/κ_t. A contact that opens forgets its spring.
//!
//! With tangential damping γ_t > 0 (not in the study's model) the spring
//! has a dashpot beside it: F_t = −κ_t·ξ − γ_t·v_t under the same cap, ξ cut
//! back so that spring and dashpot give the cap when sliding (as LAMMPS's
//! `gran/hooke/history` does), so that a contact that stops sliding does
//! not keep oscillating at μ·|F_n|. That is [`super::capped::capped_spring`]
//! with these constants; at γ_t = 0 it is [`advance`] to the bit.

/// The spring of one contact after a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spring {
    /// F_t along t (force).
    pub force: f64,
    /// ξ after the step (length); zero when the contact is open.
    pub spring: f64,
    /// |−κ_t·(ξ + v_t·dt)| exceeded the cap.
    pub sliding: bool,
}

/// The spring `old` advanced by `slip` = v_t·dt under the normal force
/// `normal`, for μ = `friction` and κ_t = `stiffness`. Branch-free (both
/// outcomes computed, one selected) so that lanes of contacts vectorize.
#[inline(always)]
pub fn advance(old: f64, slip: f64, normal: f64, friction: f64, stiffness: f64, touching: bool) -> Spring {
    let trial = old + slip;
    let cap = friction * normal.abs();
    let sticking = -stiffness * trial;
    let sliding = sticking.abs() > cap;
    let sign = trial.signum();
    let force = if sliding { -cap * sign } else { sticking };
    let spring = if sliding { sign * cap / stiffness } else { trial };
    Spring {
        force,
        spring: if touching { spring } else { 0.0 },
        sliding,
    }
}

/// The energy the step dissipated by friction, in units of ½κ_t (length²):
/// sliding, ξ_old² − ξ² + 2·ξ·v_t·dt, i.e. ½κ_t·ξ_old² − ½κ_t·ξ² − F_t·v_t·dt
/// with F_t = −κ_t·ξ; an open contact's forgotten spring, ξ_old²; a
/// sticking spring stores and returns its energy: zero.
#[inline(always)]
pub fn dissipated(old: f64, after: &Spring, slip: f64, touching: bool) -> f64 {
    let work = old * old - after.spring * (after.spring - 2.0 * slip);
    if touching & !after.sliding { 0.0 } else { work }
}

/// The spring of a contact that is open.
pub const OPEN: Spring = Spring {
    force: 0.0,
    spring: 0.0,
    sliding: false,
};

/// [`dissipated`] for a contact that opened with spring `old`: ξ_old².
#[inline(always)]
pub fn forgotten(old: f64) -> f64 {
    dissipated(old, &OPEN, 0.0, false)
}
