//! The contact model of MODEL.md §3, composed of sub-models written once:
//! the elastic law f_el(δ) ([`law`]), the normal viscous term ([`damping`])
//! and the tangential spring with its Coulomb cap ([`tangential`]) and the
//! rolling resistance ([`rolling`]). The
//! pair pass (lanes of 64 contacts), the walls (one contact at a time) and
//! the recorder all call [`ContactStep::resolve`] on a contact's relative
//! motion; only the geometry that gives that motion is theirs.
//!
//! The model is stateless: a contact's springs (ξ, and θ_r for EPSD
//! rolling) live beside its neighbour pair (or disc–wall entry) and go in
//! and out through [`Approach`] and [`Response`]. A new sub-model is a file here
//! and one step in [`ContactStep::resolve`], with its inputs in
//! [`Approach`] and its outputs in [`Response`].

pub mod capped;
pub mod damping;
pub mod law;
pub mod rolling;
pub mod tangential;

use law::ElasticLaw;
pub use rolling::{RollingModel, RollingParams};

/// Constants of the contact model that do not depend on the elastic law.
#[derive(Clone, Copy, Debug)]
pub struct ContactParams {
    /// β_n, force per unit rate of approach.
    pub normal_damping: f64,
    /// μ, Coulomb coefficient (grain–grain and grain–wall).
    pub friction: f64,
    /// κ_t, force per unit tangential displacement.
    pub tangential_stiffness: f64,
    /// γ_t, force per unit tangential speed: the dashpot beside the
    /// tangential spring (zero in the study's model: [`tangential`]).
    pub tangential_damping: f64,
    /// Clamp F_n at zero instead of letting damping make it attractive.
    pub clamp_attractive: bool,
    /// Rolling resistance ([`rolling`]); none in the study's model.
    pub rolling: RollingParams,
}

/// Energy dissipated by contacts (energy), accumulated when WORK is on.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Dissipation {
    /// Work of the normal viscous term: Σ (F_n − f_el(δ))·δ̇·dt.
    pub normal_damping: f64,
    /// Work lost to friction while sliding, −F_t·v_t·dt − Δ(½·κ_t·ξ²), plus
    /// the spring energy of contacts that open.
    pub friction: f64,
    /// Work of the rolling torques, −Σ M_r·ω_r·dt (less the change of the
    /// rolling springs' energy, EPSD).
    pub rolling: f64,
    /// Work of the tangential dashpot while a contact sticks, Σ γ_t·v_t²·dt.
    pub tangential_damping: f64,
}

impl Dissipation {
    #[inline(always)]
    pub fn merge(self, o: Self) -> Self {
        Dissipation {
            normal_damping: self.normal_damping + o.normal_damping,
            friction: self.friction + o.friction,
            rolling: self.rolling + o.rolling,
            tangential_damping: self.tangential_damping + o.tangential_damping,
        }
    }
}

/// What a pass does with the tangential springs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Springs {
    /// A step of `dt` (time): each spring takes the slip v_t·dt.
    Advance { dt: f64 },
    /// The forces of the current state: springs as they are, evaluated as
    /// an advance of no time (ξ + v_t·0).
    Hold,
}

/// The contact model as one pass applies it: the law, the constants and
/// the step the springs take.
#[derive(Clone, Copy, Debug)]
pub struct ContactStep<L> {
    pub law: L,
    pub params: ContactParams,
    /// The springs' step (time); zero for [`Springs::Hold`].
    pub dt: f64,
}

/// The relative motion of one contact, from the pass's geometry (MODEL.md
/// §3: n from the second body to the first, t = n rotated by +90°).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Approach {
    /// δ > 0: the bodies touch. Lanes that do not are resolved too (to zero
    /// force and a forgotten spring), so that a batch has no branch.
    pub touching: bool,
    /// δ (length); zero when not touching.
    pub overlap: f64,
    /// δ̇, minus the relative normal velocity at the contact (length/time).
    pub approach_rate: f64,
    /// v_t, the first body's tangential velocity relative to the second's at
    /// the contact point (length/time).
    pub tangential_velocity: f64,
    /// ξ before the step (length).
    pub spring: f64,
    /// ω_r = ω_first − ω_second, the relative rolling rate (rad/time; a
    /// wall's ω is zero). Read only with ROLLING.
    pub rolling_rate: f64,
    /// R_r, the rolling radius ([`rolling::rolling_radius`]; r against a
    /// wall) (length). Read only with ROLLING.
    pub rolling_radius: f64,
    /// I_r, the rolling inertia ([`rolling::rolling_inertia`]) (mass·length²).
    /// Read only with ROLLING.
    pub rolling_inertia: f64,
    /// θ_r, the rolling spring before the step (rad); zero but for EPSD.
    /// Read only with ROLLING.
    pub rolling_spring: f64,
}

/// The model's answer for one contact: forces on the first body (the
/// second takes the opposite), the new spring and, with WORK, the energy.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Response {
    /// F_n along n and F_t along t (force).
    pub normal: f64,
    pub tangential: f64,
    /// ξ after the step (length): zero when open; the old one without FRICTION.
    pub spring: f64,
    pub sliding: bool,
    /// With WORK: (F_n − f_el)·δ̇, the viscous power ([`damping::power`]).
    pub damping_power: f64,
    /// With WORK and FRICTION: the friction work in units of ½κ_t
    /// ([`tangential::dissipated`]).
    pub friction_work: f64,
    /// With WORK, FRICTION and tangential damping: the dashpot's work over
    /// the step while the contact sticks, γ_t·v_t²·dt (energy).
    pub tangential_damping_work: f64,
    /// With ROLLING: M_r, the rolling torque on the first body (−M_r on
    /// the second) (torque).
    pub rolling_torque: f64,
    /// With ROLLING: θ_r after the step (rad); zero when open and for the
    /// constant torque.
    pub rolling_spring: f64,
    /// With ROLLING and WORK: the energy the rolling torque dissipated over
    /// the step: −M_r·ω_r·dt for the constant torque, that less the change
    /// of ½·k_r·θ_r² for EPSD ([`rolling::capped_dissipated`]).
    pub rolling_work: f64,
}

impl<L: ElasticLaw> ContactStep<L> {
    pub fn new(law: L, params: ContactParams, springs: Springs) -> Self {
        let dt = match springs {
            Springs::Advance { dt } => dt,
            Springs::Hold => 0.0,
        };
        ContactStep { law, params, dt }
    }

    /// Whether the tangential spring has a dashpot (γ_t > 0).
    #[inline(always)]
    pub fn damped(&self) -> bool {
        self.params.tangential_damping != 0.0
    }

    /// Whether the rolling resistance is EPSD (with a rolling spring).
    #[inline(always)]
    pub fn epsd(&self) -> bool {
        self.params.rolling.model == RollingModel::Epsd
    }

    /// [`Self::resolve_with`] for one contact, the tangential dashpot and
    /// the rolling model as the constants have them (the pair pass makes
    /// those choices once a batch).
    #[inline(always)]
    pub fn resolve<const FRICTION: bool, const ROLLING: bool, const WORK: bool>(&self, a: Approach) -> Response {
        match (FRICTION && self.damped(), ROLLING && self.epsd()) {
            (true, true) => self.resolve_with::<FRICTION, true, ROLLING, true, WORK>(a),
            (true, false) => self.resolve_with::<FRICTION, true, ROLLING, false, WORK>(a),
            (false, true) => self.resolve_with::<FRICTION, false, ROLLING, true, WORK>(a),
            (false, false) => self.resolve_with::<FRICTION, false, ROLLING, false, WORK>(a),
        }
    }

    /// One contact through every sub-model: F_n = f_el(δ) + β_n·δ̇ (clamped
    /// when asked), then the tangential spring under F_n (with DAMPED its
    /// dashpot γ_t too), then the rolling torque under F_n (EPSD's with
    /// EPSD, else the constant torque). FRICTION off: no tangential force,
    /// the spring untouched; ROLLING off: no rolling torque, nothing
    /// computed for it. Branch-free: with it the pair pass
    /// computes 64 contacts in vector lanes, and every caller gets the same
    /// bits for the same contact.
    #[inline(always)]
    pub fn resolve_with<
        const FRICTION: bool,
        const DAMPED: bool,
        const ROLLING: bool,
        const EPSD: bool,
        const WORK: bool,
    >(
        &self,
        a: Approach,
    ) -> Response {
        let p = &self.params;
        // f_el(0) is not exactly zero for every law (wca); the laws see δ ≥ 0 only.
        let elastic = if a.touching { self.law.force(a.overlap) } else { 0.0 };
        let approach_rate = if a.touching { a.approach_rate } else { 0.0 };
        let normal = damping::normal_force(elastic, approach_rate, p.normal_damping, p.clamp_attractive);
        let mut r = Response {
            normal,
            spring: a.spring,
            ..Response::default()
        };
        if WORK {
            r.damping_power = damping::power(normal, elastic, approach_rate);
        }
        if FRICTION && !DAMPED {
            let slip = a.tangential_velocity * self.dt;
            let s = tangential::advance(a.spring, slip, normal, p.friction, p.tangential_stiffness, a.touching);
            if WORK {
                r.friction_work = tangential::dissipated(a.spring, &s, slip, a.touching);
            }
            r.tangential = s.force;
            r.spring = s.spring;
            r.sliding = s.sliding;
        }
        if FRICTION && DAMPED {
            let (stiffness, damping, rate) = (p.tangential_stiffness, p.tangential_damping, a.tangential_velocity);
            let slip = rate * self.dt;
            let s = capped::capped_spring(
                a.spring,
                slip,
                rate,
                p.friction * normal.abs(),
                stiffness,
                damping,
                a.touching,
            );
            if WORK {
                let e = capped::capped_dissipated(a.spring, &s, slip, rate, stiffness, damping, a.touching);
                // Sticking, the dashpot dissipates; sliding or opening, the slider.
                let sticking = a.touching & !s.capped;
                r.tangential_damping_work = if sticking { e } else { 0.0 };
                r.friction_work = if sticking { 0.0 } else { e / (0.5 * stiffness) };
            }
            r.tangential = s.force;
            r.spring = s.spring;
            r.sliding = s.capped;
        }
        if ROLLING && EPSD {
            self.roll_epsd::<WORK>(&a, normal, &mut r);
        }
        if ROLLING && !EPSD {
            let torque = rolling::constant(a.rolling_rate, normal, self.params.rolling.friction, a.rolling_radius);
            r.rolling_torque = if a.touching { torque } else { 0.0 };
            if WORK {
                r.rolling_work = -r.rolling_torque * a.rolling_rate * self.dt;
            }
        }
        r
    }

    /// The EPSD rolling torque and spring under F_n = `normal` into `r`
    /// (branch-free, as [`Self::resolve_with`]).
    #[inline(always)]
    fn roll_epsd<const WORK: bool>(&self, a: &Approach, normal: f64, r: &mut Response) {
        let p = &self.params.rolling;
        let rate = a.rolling_rate;
        let stiffness = p.stiffness * a.rolling_radius * a.rolling_radius;
        let damping = rolling::damping_of(p.damping, a.rolling_inertia, stiffness);
        let increment = rate * self.dt;
        let s = rolling::epsd(
            a.rolling_spring,
            rate,
            self.dt,
            normal,
            p.friction,
            a.rolling_radius,
            (stiffness, damping),
            a.touching,
        );
        r.rolling_torque = if a.touching { s.force } else { 0.0 };
        r.rolling_spring = s.spring;
        if WORK {
            let spring_work =
                rolling::capped_dissipated(a.rolling_spring, &s, increment, rate, stiffness, damping, a.touching);
            // A spring at zero stores nothing (and the padding lanes of a
            // batch, of zero radius, would give 0·NaN).
            let spring_work = if a.rolling_spring == 0.0 && !a.touching {
                0.0
            } else {
                spring_work
            };
            r.rolling_work = spring_work;
        }
    }

    /// [`Self::resolve_with`] on `W` contacts at once (a scalar is width 1).
    #[inline(always)]
    pub fn resolve_lanes<
        const W: usize,
        const FRICTION: bool,
        const DAMPED: bool,
        const ROLLING: bool,
        const EPSD: bool,
        const WORK: bool,
    >(
        &self,
        a: &[Approach; W],
    ) -> [Response; W] {
        std::array::from_fn(|k| self.resolve_with::<FRICTION, DAMPED, ROLLING, EPSD, WORK>(a[k]))
    }

    /// The friction work of [`Response::friction_work`] in energy units.
    #[inline(always)]
    pub fn friction_energy(&self, work: f64) -> f64 {
        0.5 * self.params.tangential_stiffness * work
    }
}

#[cfg(test)]
mod tests {
    use super::law::Linear;
    use super::*;

    fn step(mu: f64, dt: f64) -> ContactStep<Linear> {
        let params = ContactParams {
            normal_damping: 0.5,
            friction: mu,
            tangential_stiffness: 100.0,
            tangential_damping: 0.0,
            clamp_attractive: false,
            rolling: RollingParams::default(),
        };
        ContactStep::new(Linear { stiffness: 1000.0 }, params, Springs::Advance { dt })
    }

    fn touching(overlap: f64, approach_rate: f64, tangential_velocity: f64, spring: f64) -> Approach {
        Approach {
            touching: true,
            overlap,
            approach_rate,
            tangential_velocity,
            spring,
            ..Approach::default()
        }
    }

    #[test]
    fn coulomb_cap_cuts_the_spring_back() {
        // δ = 0.01 → F_n = 10 (+ damping 0.5·2 = 1) = 11; cap = 0.5·11 = 5.5.
        // Trial spring 0.1 → trial force −10, beyond the cap: slides.
        let r = step(0.5, 0.1).resolve::<true, false, false>(touching(0.01, 2.0, 1.0, 0.0));
        assert!(r.sliding);
        assert_eq!(r.normal, 11.0);
        assert_eq!(r.tangential, -5.5);
        assert!((r.spring - 0.055).abs() < 1e-15);
        // Below the cap the spring is kept as it is.
        let r = step(0.5, 0.1).resolve::<true, false, false>(touching(0.01, 2.0, 0.1, 0.0));
        assert!(!r.sliding);
        assert!((r.tangential + 1.0).abs() < 1e-12);
        assert!((r.spring - 0.01).abs() < 1e-15);
    }

    #[test]
    fn frictionless_keeps_no_history_and_clamp_works() {
        let mut s = step(0.0, 0.1);
        s.params.clamp_attractive = true;
        let r = s.resolve::<false, false, false>(touching(0.001, -10.0, 3.0, 0.25));
        assert_eq!(r.spring, 0.25);
        assert_eq!(r.normal, 0.0); // 1 − 5 clamped to zero
        assert_eq!(r.tangential, 0.0);
    }

    /// A sliding contact dissipates −F_t·v_t·dt − Δ(½κ_t·ξ²); an open one
    /// gives back its spring's energy ½κ_t·ξ² and forgets the spring;
    /// holding the springs leaves them as they are.
    #[test]
    fn work_and_holding() {
        let s = step(0.5, 0.1);
        let r = s.resolve::<true, false, true>(touching(0.01, 2.0, 1.0, 0.0));
        let expected = -r.tangential * 1.0 * 0.1 - 0.5 * 100.0 * r.spring * r.spring;
        assert!((s.friction_energy(r.friction_work) - expected).abs() < 1e-12);
        assert!((r.damping_power - 2.0).abs() < 1e-12); // β_n·δ̇² = 0.5·4
        let open = Approach {
            spring: 0.02,
            ..Approach::default()
        };
        let r = s.resolve::<true, false, true>(open);
        assert_eq!((r.normal, r.tangential, r.spring), (0.0, 0.0, 0.0));
        assert!((s.friction_energy(r.friction_work) - 0.5 * 100.0 * 0.02 * 0.02).abs() < 1e-15);
        let held = ContactStep::new(s.law, s.params, Springs::Hold);
        let r = held.resolve::<true, false, false>(touching(0.01, 0.0, 5.0, 0.01));
        assert_eq!(r.spring, 0.01);
    }
}
