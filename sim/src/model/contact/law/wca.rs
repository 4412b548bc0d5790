//! `wca`: the study's purely repulsive shifted Lennard-Jones (WCA) law of
//! the overlap (MODEL.md §3). With s = 2^(1/6)σ − δ,
//! u = 4ε[(σ/s)^12 − (σ/s)^6] + ε and f_el = (24ε/s)·[2(σ/s)^12 − (σ/s)^6].

use super::{ElasticLaw, LawConstants, SceneLaw};

/// 2^(1/6): the WCA cut-off in units of σ.
pub const WCA_CUTOFF: f64 = 1.122_462_048_309_373;

/// Fraction of the WCA divergence 2^(1/6)·σ at which an overlap is treated
/// as a numerical failure (the force there is already ~10^11 ε/σ).
pub const WCA_FAILURE_FRACTION: f64 = 0.9;

#[derive(Clone, Copy, Debug)]
pub struct Wca {
    /// ε (energy).
    pub epsilon: f64,
    /// σ (length).
    pub sigma: f64,
    /// 2^(1/6)·σ, the overlap at which the force diverges.
    pub divergence: f64,
}

impl Wca {
    pub fn new(epsilon: f64, sigma: f64) -> Self {
        Wca {
            epsilon,
            sigma,
            divergence: WCA_CUTOFF * sigma,
        }
    }
}

impl SceneLaw for Wca {
    const NAME: &'static str = "wca";
    /// m = 4 of the step at 50 per period: its stiffness is taken at the
    /// deepest overlap the static load implies, far stiffer than a typical
    /// contact.
    const STEPS_PER_PERIOD: f64 = 12.5;

    fn from_constants(c: &LawConstants) -> Self {
        Wca::new(c.epsilon, c.sigma)
    }
}

impl ElasticLaw for Wca {
    #[inline(always)]
    fn force(&self, overlap: f64) -> f64 {
        let inv_s = 1.0 / (self.divergence - overlap);
        let q = self.sigma * inv_s;
        let q2 = q * q;
        let p = q2 * q2 * q2;
        24.0 * self.epsilon * inv_s * p * (2.0 * p - 1.0)
    }
    fn energy(&self, overlap: f64) -> f64 {
        let q = self.sigma / (self.divergence - overlap);
        let p = q.powi(6);
        4.0 * self.epsilon * (p * p - p) + self.epsilon
    }
    fn stiffness(&self, overlap: f64) -> f64 {
        // d/dδ of (24ε/s)(2q^12 − q^6) with ds/dδ = −1, q = σ/s.
        let s = self.divergence - overlap;
        let p = (self.sigma / s).powi(6);
        24.0 * self.epsilon / (s * s) * (26.0 * p * p - 7.0 * p)
    }
    #[inline(always)]
    fn overlap_limit(&self, _rk: f64, _rl: f64) -> f64 {
        WCA_FAILURE_FRACTION * self.divergence
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The curvature of the WCA potential at first contact is
    /// 36·2^(2/3)·ε/σ² (MODEL.md §1), to 1e-9 relative.
    #[test]
    fn wca_stiffness_at_contact_is_36_two_two_thirds_eps_over_sigma_squared() {
        let w = Wca::new(1.0, 0.1);
        let expected = 36.0 * 2f64.powf(2.0 / 3.0) / 0.01;
        assert!((w.stiffness(0.0) / expected - 1.0).abs() < 1e-9);
        // The force vanishes at first contact and its derivative matches a
        // central difference at a loaded overlap.
        assert!(w.force(0.0).abs() < 1e-10);
        let d = 0.03;
        let h = 1e-7;
        let fd = (w.force(d + h) - w.force(d - h)) / (2.0 * h);
        assert!((fd / w.stiffness(d) - 1.0).abs() < 1e-6);
        let ed = (w.energy(d + h) - w.energy(d - h)) / (2.0 * h);
        assert!((ed / w.force(d) - 1.0).abs() < 1e-6);
        assert!(w.energy(0.0).abs() < 1e-12);
    }
}
