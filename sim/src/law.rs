//! Normal elastic laws f_el(δ) of MODEL.md §3, each with its potential, its
//! stiffness (for the time-step choice) and the overlap at which a state
//! stops being physics.

use serde::{Deserialize, Serialize};

/// 2^(1/6): the WCA cut-off in units of σ.
pub const WCA_CUTOFF: f64 = 1.122_462_048_309_373;

/// Fraction of the WCA divergence 2^(1/6)·σ at which an overlap is treated
/// as a numerical failure (the force there is already ~10^11 ε/σ).
pub const WCA_FAILURE_FRACTION: f64 = 0.9;

/// Which elastic law a scene uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LawKind {
    /// The study's purely repulsive shifted Lennard-Jones law of the overlap.
    Wca,
    /// f_el = κ_n·δ (Hookean).
    Linear,
    /// f_el = k_h·δ^(3/2).
    Hertz,
}

impl LawKind {
    /// The law called `name` (as in a scene file), if there is one.
    pub fn from_name(name: &str) -> Option<LawKind> {
        [LawKind::Wca, LawKind::Linear, LawKind::Hertz]
            .into_iter()
            .find(|k| k.name() == name)
    }

    pub fn name(self) -> &'static str {
        match self {
            LawKind::Wca => "wca",
            LawKind::Linear => "linear",
            LawKind::Hertz => "hertz",
        }
    }
}

/// The elastic part of the normal force.
pub trait ElasticLaw: Copy + Send + Sync {
    /// f_el(δ) for δ > 0 (force units, repulsive positive).
    fn force(&self, overlap: f64) -> f64;
    /// Potential u(δ) with u(0) = 0.
    fn energy(&self, overlap: f64) -> f64;
    /// df_el/dδ at δ.
    fn stiffness(&self, overlap: f64) -> f64;
    /// The overlap of discs of radii r_k, r_l beyond which the state is a
    /// numerical failure, not a result.
    fn overlap_limit(&self, rk: f64, rl: f64) -> f64;
}

/// `wca`: with s = 2^(1/6)σ − δ, u = 4ε[(σ/s)^12 − (σ/s)^6] + ε and
/// f_el = (24ε/s)·[2(σ/s)^12 − (σ/s)^6].
#[derive(Clone, Copy, Debug)]
pub struct Wca {
    pub epsilon: f64,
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

/// `linear`: f_el = κ_n·δ, u = κ_n·δ²/2.
#[derive(Clone, Copy, Debug)]
pub struct Linear {
    pub stiffness: f64,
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

/// `hertz`: f_el = k_h·δ^(3/2), u = (2/5)·k_h·δ^(5/2).
#[derive(Clone, Copy, Debug)]
pub struct Hertz {
    pub stiffness: f64,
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

/// A scene's law with its constants, dispatched once per step (not per pair).
#[derive(Clone, Copy, Debug)]
pub enum Law {
    Wca(Wca),
    Linear(Linear),
    Hertz(Hertz),
}

impl Law {
    pub fn kind(&self) -> LawKind {
        match self {
            Law::Wca(_) => LawKind::Wca,
            Law::Linear(_) => LawKind::Linear,
            Law::Hertz(_) => LawKind::Hertz,
        }
    }
    pub fn force(&self, overlap: f64) -> f64 {
        match self {
            Law::Wca(l) => l.force(overlap),
            Law::Linear(l) => l.force(overlap),
            Law::Hertz(l) => l.force(overlap),
        }
    }
    pub fn energy(&self, overlap: f64) -> f64 {
        match self {
            Law::Wca(l) => l.energy(overlap),
            Law::Linear(l) => l.energy(overlap),
            Law::Hertz(l) => l.energy(overlap),
        }
    }
    pub fn stiffness(&self, overlap: f64) -> f64 {
        match self {
            Law::Wca(l) => l.stiffness(overlap),
            Law::Linear(l) => l.stiffness(overlap),
            Law::Hertz(l) => l.stiffness(overlap),
        }
    }
    pub fn overlap_limit(&self, rk: f64, rl: f64) -> f64 {
        match self {
            Law::Wca(l) => l.overlap_limit(rk, rl),
            Law::Linear(l) => l.overlap_limit(rk, rl),
            Law::Hertz(l) => l.overlap_limit(rk, rl),
        }
    }

    /// The overlap at which f_el(δ) = `load`, by bisection (f_el is
    /// increasing on the domain of every law); `None` if the load is beyond
    /// the failure limit of a pair of radius `radius`.
    pub fn overlap_under_load(&self, load: f64, radius: f64) -> Option<f64> {
        self.invert(|d| self.force(d), load, radius)
    }

    /// The overlap at which u(δ) = `energy` (impact of kinetic energy
    /// `energy` stopped by the elastic law alone), by bisection.
    pub fn overlap_for_energy(&self, energy: f64, radius: f64) -> Option<f64> {
        self.invert(|d| self.energy(d), energy, radius)
    }

    /// Root of the increasing `f(δ) = target` on [0, limit], by bisection.
    fn invert(&self, f: impl Fn(f64) -> f64, target: f64, radius: f64) -> Option<f64> {
        let limit = self.overlap_limit(radius, radius);
        if f(limit) < target {
            return None;
        }
        let (mut lo, mut hi) = (0.0, limit);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if f(mid) < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(0.5 * (lo + hi))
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

    #[test]
    fn hertz_energy_is_the_integral_of_its_force() {
        let h = Hertz { stiffness: 1e4 };
        let d = 0.02;
        let e = 1e-7;
        let ed = (h.energy(d + e) - h.energy(d - e)) / (2.0 * e);
        assert!((ed / h.force(d) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn overlap_under_load_inverts_the_force() {
        let law = Law::Wca(Wca::new(1.0, 0.1));
        let d = law.overlap_under_load(500.0, 0.3).unwrap();
        assert!((law.force(d) / 500.0 - 1.0).abs() < 1e-12);
        let lin = Law::Linear(Linear { stiffness: 5715.0 });
        let d = lin.overlap_under_load(100.0, 0.3).unwrap();
        assert!((d - 100.0 / 5715.0).abs() < 1e-14);
    }
}
