//! `linear`: the Hookean law f_el = κ_n·δ, u = κ_n·δ²/2 (MODEL.md §3).

use super::{ElasticLaw, LawConstants, SceneLaw};

#[derive(Clone, Copy, Debug)]
pub struct Linear {
    /// κ_n (force/length).
    pub stiffness: f64,
}

impl SceneLaw for Linear {
    const NAME: &'static str = "linear";
    /// m = 1: at m = 2 the energy budget closes only to 1.3 %.
    const STEPS_PER_PERIOD: f64 = 50.0;

    fn from_constants(c: &LawConstants) -> Self {
        Linear {
            stiffness: c.normal_stiffness,
        }
    }
}

impl ElasticLaw for Linear {
    #[inline(always)]
    fn force(&self, overlap: f64) -> f64 {
        self.stiffness * overlap
    }
    fn energy(&self, overlap: f64) -> f64 {
        0.5 * self.stiffness * overlap * overlap
    }
    fn stiffness(&self, _overlap: f64) -> f64 {
        self.stiffness
    }
    /// Centres inside the smaller disc: the discs have passed through.
    #[inline(always)]
    fn overlap_limit(&self, rk: f64, rl: f64) -> f64 {
        rk.min(rl)
    }
}
