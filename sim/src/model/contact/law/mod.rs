//! Normal elastic laws f_el(δ) of MODEL.md §3, one file each: the force,
//! its potential, its stiffness (for the time-step choice) and the overlap
//! at which a state stops being physics.
//!
//! A new law is a file here implementing [`ElasticLaw`] and one line of
//! [`register_laws!`] below: the scene's `contact.law` name, the time-step
//! choice and every force pass follow from them.

use serde::{Deserialize, Serialize};

mod hertz;
mod linear;
mod wca;

pub use hertz::Hertz;
pub use linear::Linear;
pub use wca::{WCA_CUTOFF, WCA_FAILURE_FRACTION, Wca};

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

/// A law a scene can name: its name and how the scene's constants make it.
pub trait SceneLaw: ElasticLaw {
    /// The law's name in a scene's `contact.law`.
    const NAME: &'static str;
    /// The law with the scene's constants.
    fn from_constants(c: &LawConstants) -> Self;
    /// Steps per contact period of the stiffest expected contact when the
    /// time step is chosen (`crate::model::timestep`), from the work–precision study.
    const STEPS_PER_PERIOD: f64;
}

/// The constants a law is made from (MODEL.md §1), as the scene gives them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawConstants {
    /// ε (energy) and σ (length) of the WCA interaction.
    pub epsilon: f64,
    pub sigma: f64,
    /// κ_n (force/length), as set or from the stiffness convention.
    pub normal_stiffness: f64,
    /// k_h (force/length^(3/2)) when set.
    pub hertz_stiffness: Option<f64>,
}

/// Code generic over the elastic law, run with a scene's law by
/// [`Law::with`]: the one place where the law is chosen, once per pass,
/// not per pair.
pub trait WithLaw {
    type Output;
    fn run<L: ElasticLaw>(self, law: L) -> Self::Output;
}

/// Declares the laws: [`LawKind`] (the names a scene may give), [`Law`]
/// (a law with its constants) and their dispatch.
macro_rules! register_laws {
    ($($(#[$doc:meta])* $variant:ident($law:ty)),+ $(,)?) => {
        /// Which elastic law a scene uses.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
        #[serde(rename_all = "lowercase")]
        pub enum LawKind {
            $($(#[$doc])* $variant,)+
        }

        impl LawKind {
            /// Every law, in registration order.
            pub const ALL: &[LawKind] = &[$(LawKind::$variant),+];

            pub fn name(self) -> &'static str {
                match self {
                    $(LawKind::$variant => <$law as SceneLaw>::NAME,)+
                }
            }

            /// Default steps per contact period ([`SceneLaw::STEPS_PER_PERIOD`]).
            pub fn steps_per_period(self) -> f64 {
                match self {
                    $(LawKind::$variant => <$law as SceneLaw>::STEPS_PER_PERIOD,)+
                }
            }

            /// The law with the scene's constants.
            pub fn with_constants(self, c: &LawConstants) -> Law {
                match self {
                    $(LawKind::$variant => Law::$variant(<$law as SceneLaw>::from_constants(c)),)+
                }
            }
        }

        /// A scene's law with its constants.
        #[derive(Clone, Copy, Debug)]
        pub enum Law {
            $($variant($law),)+
        }

        impl Law {
            pub fn kind(&self) -> LawKind {
                match self {
                    $(Law::$variant(_) => LawKind::$variant,)+
                }
            }

            /// Runs `code` with the law as its own type.
            #[inline(always)]
            pub fn with<W: WithLaw>(&self, code: W) -> W::Output {
                match *self {
                    $(Law::$variant(l) => code.run(l),)+
                }
            }
        }

        /// One match per call: for set-up and records, not for force passes
        /// (those take the law as its own type through [`Law::with`]).
        impl Law {
            pub fn force(&self, overlap: f64) -> f64 {
                match self {
                    $(Law::$variant(l) => l.force(overlap),)+
                }
            }
            pub fn energy(&self, overlap: f64) -> f64 {
                match self {
                    $(Law::$variant(l) => l.energy(overlap),)+
                }
            }
            pub fn stiffness(&self, overlap: f64) -> f64 {
                match self {
                    $(Law::$variant(l) => l.stiffness(overlap),)+
                }
            }
            pub fn overlap_limit(&self, rk: f64, rl: f64) -> f64 {
                match self {
                    $(Law::$variant(l) => l.overlap_limit(rk, rl),)+
                }
            }
        }

        impl ElasticLaw for Law {
            fn force(&self, overlap: f64) -> f64 {
                Law::force(self, overlap)
            }
            fn energy(&self, overlap: f64) -> f64 {
                Law::energy(self, overlap)
            }
            fn stiffness(&self, overlap: f64) -> f64 {
                Law::stiffness(self, overlap)
            }
            fn overlap_limit(&self, rk: f64, rl: f64) -> f64 {
                Law::overlap_limit(self, rk, rl)
            }
        }
    };
}

register_laws! {
    /// The study's purely repulsive shifted Lennard-Jones law of the overlap.
    Wca(Wca),
    /// f_el = κ_n·δ (Hookean).
    Linear(Linear),
    /// f_el = k_h·δ^(3/2).
    Hertz(Hertz),
}

impl LawKind {
    /// The law called `name` (as in a scene file), if there is one.
    pub fn from_name(name: &str) -> Option<LawKind> {
        LawKind::ALL.iter().copied().find(|k| k.name() == name)
    }
}

impl Law {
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

    /// Every law's name is its scene name (serde's) and finds it back.
    #[test]
    fn law_names_are_the_scene_names() {
        for &k in LawKind::ALL {
            let serde_name = toml::Value::try_from(k).unwrap();
            assert_eq!(serde_name.as_str(), Some(k.name()));
            assert_eq!(LawKind::from_name(k.name()), Some(k));
        }
        assert_eq!(LawKind::from_name("hooke"), None);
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
