//! `hertz`: f_el = k_h·δ^(3/2), u = (2/5)·k_h·δ^(5/2) (MODEL.md §3).

use super::{ElasticLaw, LawConstants, SceneLaw};

#[derive(Clone, Copy, Debug)]
pub struct Hertz {
    /// k_h (force/length^(3/2)).
    pub stiffness: f64,
}

impl SceneLaw for Hertz {
    const NAME: &'static str = "hertz";
    /// As `linear` (not measured).
    const STEPS_PER_PERIOD: f64 = 50.0;

    /// k_h as set, or κ_n/√σ, so that it matches `linear` at δ = σ.
    fn from_constants(c: &LawConstants) -> Self {
        Hertz {
            stiffness: c.hertz_stiffness.unwrap_or(c.normal_stiffness / c.sigma.sqrt()),
        }
    }
}

impl ElasticLaw for Hertz {
    #[inline(always)]
    fn force(&self, overlap: f64) -> f64 {
        self.stiffness * overlap * overlap.sqrt()
    }
    fn energy(&self, overlap: f64) -> f64 {
        0.4 * self.stiffness * overlap * overlap * overlap.sqrt()
    }
    fn stiffness(&self, overlap: f64) -> f64 {
        1.5 * self.stiffness * overlap.max(0.0).sqrt()
    }
    #[inline(always)]
    fn overlap_limit(&self, rk: f64, rl: f64) -> f64 {
        rk.min(rl)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hertz_energy_is_the_integral_of_its_force() {
        let h = Hertz { stiffness: 1e4 };
        let d = 0.02;
        let e = 1e-7;
        let ed = (h.energy(d + e) - h.energy(d - e)) / (2.0 * e);
        assert!((ed / h.force(d) - 1.0).abs() < 1e-6);
    }
}
