//! The contact model of MODEL.md §3, composed of its parts: the elastic law
//! (see [`crate::law`]), the normal viscous term β_n·δ̇ and the tangential
//! spring with its Coulomb cap. The model is shared and stateless; the
//! tangential history ξ lives beside the neighbour pair (or the disc–wall
//! contact) it belongs to.

use crate::law::ElasticLaw;

/// Constants of the contact model that do not depend on the elastic law.
#[derive(Clone, Copy, Debug)]
pub struct ContactParams {
    /// β_n, force per unit rate of approach.
    pub normal_damping: f64,
    /// μ, Coulomb coefficient (grain–grain and grain–wall).
    pub friction: f64,
    /// κ_t, force per unit tangential displacement.
    pub tangential_stiffness: f64,
    /// Clamp F_n at zero instead of letting damping make it attractive.
    pub clamp_attractive: bool,
}

/// Forces of one contact in its own frame (n from l to k, t = n rotated
/// by +90°), acting on k; l receives the opposite.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactForce {
    /// F_n = f_el(δ) + β_n·δ̇ along n.
    pub normal: f64,
    /// F_t along t.
    pub tangential: f64,
}

/// Energy dissipated by contacts (energy), accumulated when WORK is on.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Dissipation {
    /// Work of the normal viscous term: Σ (F_n − f_el(δ))·δ̇·dt.
    pub normal_damping: f64,
    /// Work lost to friction while sliding, −F_t·v_t·dt − Δ(½·κ_t·ξ²), plus
    /// the spring energy of contacts that open.
    pub friction: f64,
}

impl Dissipation {
    #[inline(always)]
    pub fn merge(self, o: Self) -> Self {
        Dissipation {
            normal_damping: self.normal_damping + o.normal_damping,
            friction: self.friction + o.friction,
        }
    }
}

/// Resolves one contact of overlap δ > 0.
///
/// `approach_rate` is δ̇ (minus the relative normal velocity of the two
/// material points at the contact), `tangential_velocity` is v_t (the
/// relative tangential velocity of k with respect to l at the contact) and
/// `xi` the accumulated tangential displacement, updated here:
/// ξ ← ξ + v_t·dt, F_t = −κ_t·ξ, capped at μ·|F_n| with ξ cut back to
/// μ·|F_n|/κ_t when sliding. Returns the forces and whether the contact
/// slides; with WORK adds the step's dissipation to `work`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn resolve<L: ElasticLaw, const FRICTION: bool, const WORK: bool>(
    law: &L,
    params: &ContactParams,
    overlap: f64,
    approach_rate: f64,
    tangential_velocity: f64,
    xi: &mut f64,
    dt: f64,
    work: &mut Dissipation,
) -> (ContactForce, bool) {
    let elastic = law.force(overlap);
    let mut normal = elastic + params.normal_damping * approach_rate;
    if params.clamp_attractive && normal < 0.0 {
        normal = 0.0;
    }
    if WORK {
        work.normal_damping += (normal - elastic) * approach_rate * dt;
    }
    if !FRICTION {
        return (
            ContactForce {
                normal,
                tangential: 0.0,
            },
            false,
        );
    }
    let mut spring = *xi + tangential_velocity * dt;
    let cap = params.friction * normal.abs();
    let mut tangential = -params.tangential_stiffness * spring;
    let sliding = tangential.abs() > cap;
    if sliding {
        let sign = spring.signum();
        tangential = -cap * sign;
        spring = sign * cap / params.tangential_stiffness;
        if WORK {
            // Sliding, the force μ·|F_n| works against v_t and the spring
            // changes by ½·κ_t·(ξ² − ξ_old²); a sticking spring,
            // F_t = −κ_t·ξ, stores and returns its energy.
            let kt = params.tangential_stiffness;
            work.friction -= tangential * tangential_velocity * dt + 0.5 * kt * (spring * spring - *xi * *xi);
        }
    }
    *xi = spring;
    (ContactForce { normal, tangential }, sliding)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::law::Linear;

    fn params(mu: f64) -> ContactParams {
        ContactParams {
            normal_damping: 0.5,
            friction: mu,
            tangential_stiffness: 100.0,
            clamp_attractive: false,
        }
    }

    #[test]
    fn coulomb_cap_cuts_the_spring_back() {
        let law = Linear { stiffness: 1000.0 };
        let mut w = Dissipation::default();
        let mut xi = 0.0;
        // δ = 0.01 → F_n = 10 (+ damping 0.5·2 = 1) = 11; cap = 0.5·11 = 5.5.
        // Trial spring 0.1 → trial force −10, beyond the cap: slides.
        let (f, sliding) = resolve::<_, true, false>(&law, &params(0.5), 0.01, 2.0, 1.0, &mut xi, 0.1, &mut w);
        assert!(sliding);
        assert_eq!(f.normal, 11.0);
        assert_eq!(f.tangential, -5.5);
        assert!((xi - 0.055).abs() < 1e-15);
        // Below the cap the spring is kept as it is.
        let mut xi = 0.0;
        let (f, sliding) = resolve::<_, true, false>(&law, &params(0.5), 0.01, 2.0, 0.1, &mut xi, 0.1, &mut w);
        assert!(!sliding);
        assert!((f.tangential + 1.0).abs() < 1e-12);
        assert!((xi - 0.01).abs() < 1e-15);
    }

    #[test]
    fn frictionless_keeps_no_history_and_clamp_works() {
        let law = Linear { stiffness: 1000.0 };
        let mut w = Dissipation::default();
        let mut xi = 0.25;
        let mut p = params(0.0);
        p.clamp_attractive = true;
        let (f, _) = resolve::<_, false, false>(&law, &p, 0.001, -10.0, 3.0, &mut xi, 0.1, &mut w);
        assert_eq!(xi, 0.25);
        assert_eq!(f.normal, 0.0); // 1 − 5 clamped to zero
        assert_eq!(f.tangential, 0.0);
    }
}
