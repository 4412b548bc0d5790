//! A spring–dashpot under a Coulomb-like cap, after one step: the spring s
//! takes an increment (rate·dt), the trial force is −k·s − c·rate, and
//! where it exceeds the cap the force is the cap and s is cut back so that
//! spring and dashpot give it. The damped tangential spring (κ_t, γ_t, cap
//! μ·|F_n|: [`super::tangential`]) and the EPSD rolling spring (k_r, C_r, cap
//! μ_r·R_r·|F_n|: [`super::rolling`]) are this, with their constants.

/// A spring–dashpot with a Coulomb-like cap after one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CappedSpring {
    /// The generalised force −k·s − c·rate, or the cap with its sign.
    pub force: f64,
    /// s after the step; zero when the contact is open.
    pub spring: f64,
    /// The trial force exceeded the cap.
    pub capped: bool,
}

/// The spring `old` advanced by `increment` (rate·dt) at `rate`, stiffness
/// `stiffness`, dashpot `damping`, under the cap `cap` (≥ 0): the trial
/// force −k·(s + increment) − c·rate; beyond the cap the force is the cap
/// with the trial's sign and the spring is set so that −k·s − c·rate gives
/// it. Branch-free. With `damping` = 0 it is the tangential spring's
/// [`super::tangential::advance`], to the bit.
#[inline(always)]
pub fn capped_spring(
    old: f64,
    increment: f64,
    rate: f64,
    cap: f64,
    stiffness: f64,
    damping: f64,
    touching: bool,
) -> CappedSpring {
    let trial_spring = old + increment;
    let dashpot = damping * rate;
    let trial = -stiffness * trial_spring - dashpot;
    let capped = trial.abs() > cap;
    let force = if capped { cap * trial.signum() } else { trial };
    let spring = if capped {
        -(force + dashpot) / stiffness
    } else {
        trial_spring
    };
    CappedSpring {
        force,
        spring: if touching { spring } else { 0.0 },
        capped,
    }
}

/// The energy a [`capped_spring`] step dissipated (energy): the work the
/// relative motion did against the force, −force·increment, less the
/// change of the stored ½·k·s². Sticking without a dashpot stores and
/// returns its energy: zero (the step's ½·k·increment², first order in dt,
/// is the integrator's, as for the undamped tangential spring). An open
/// contact's forgotten spring: ½·k·s_old².
#[inline(always)]
pub fn capped_dissipated(
    old: f64,
    after: &CappedSpring,
    increment: f64,
    rate: f64,
    stiffness: f64,
    damping: f64,
    touching: bool,
) -> f64 {
    let stored = 0.5 * stiffness * (old * old - after.spring * after.spring);
    let worked = stored - after.force * increment;
    let sticking = damping * rate * increment;
    if !touching {
        0.5 * stiffness * old * old
    } else if after.capped {
        worked
    } else {
        sticking
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::contact::tangential;
    use crate::model::rng::Rng;

    /// Without a dashpot the capped spring is the tangential spring, to the
    /// bit, sticking, sliding, open; so the tangential damping at zero
    /// changes nothing.
    #[test]
    fn undamped_capped_spring_is_the_tangential_spring() {
        let mut rng = Rng::new(3);
        let mut capped = 0;
        for _ in 0..10_000 {
            let (old, slip) = (rng.range(-0.01, 0.01), rng.range(-0.01, 0.01));
            let (normal, mu, k) = (rng.range(-5.0, 50.0), rng.range(0.0, 1.0), rng.range(10.0, 1e4));
            let touching = rng.uniform() < 0.9;
            let t = tangential::advance(old, slip, normal, mu, k, touching);
            let c = capped_spring(old, slip, slip / 1e-4, mu * normal.abs(), k, 0.0, touching);
            assert_eq!(
                [t.force, t.spring].map(f64::to_bits),
                [c.force, c.spring].map(f64::to_bits),
                "{old} {slip} {normal} {mu} {k} {touching}"
            );
            assert_eq!(t.sliding, c.capped);
            capped += c.capped as usize;
        }
        assert!(capped > 1000 && capped < 9000, "{capped} of the trials capped");
    }
}
