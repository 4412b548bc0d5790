//! The physical settings of a scene: material, contact law, column,
//! integration, phase limits and rest criterion (MODEL.md §1, §3, §5).

use serde::{Deserialize, Serialize};

use crate::engine::rest::{Criterion, CriterionKind};
use crate::engine::sleep::SleepParams;
use crate::model::contact::law::{Law, LawConstants, LawKind};
use crate::model::contact::{ContactParams, RollingModel, RollingParams, rolling};
use crate::model::grains::MassShape;

/// Grain material and surrounding medium (MODEL.md §1).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Material {
    /// g, along −y (length/time²).
    pub gravity: f64,
    /// ρ: per unit volume for masses as spheres, per unit area as discs.
    pub density: f64,
    /// Disc masses and inertias as those of spheres, (4/3)·π·r³·ρ and
    /// (2/5)·m·r² (MODEL.md §1), or of flat discs, π·r²·ρ and (1/2)·m·r².
    pub mass_shape: MassShape,
    /// Disc diameters: normal(mean, sd), redrawn until inside [min, max] (length).
    pub diameter_mean: f64,
    pub diameter_sd: f64,
    pub diameter_min: f64,
    pub diameter_max: f64,
    /// α, translational drag per disc (force per unit speed).
    pub drag: f64,
    /// α_r, rotational drag per disc (torque per unit angular speed); α by default.
    pub rotational_drag: Option<f64>,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            gravity: 9.81,
            density: 8.0,
            mass_shape: MassShape::Sphere,
            diameter_mean: 0.6,
            diameter_sd: 0.1,
            diameter_min: 0.5,
            diameter_max: 0.7,
            drag: 1.0,
            rotational_drag: None,
        }
    }
}

/// How κ_n is derived when not given.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum StiffnessConvention {
    /// κ_n = 36·2^(2/3)·ε/σ², the curvature of the WCA potential at contact.
    Curvature,
    /// κ_n = 6·2^(2/3)·ε/σ², the value printed in the study.
    Printed,
}

/// The contact law and its constants (MODEL.md §1, §3).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ContactSettings {
    /// `wca` (the study's), `linear` or `hertz`.
    pub law: LawKind,
    /// ε, strength of the WCA interaction (energy).
    pub epsilon: f64,
    /// σ, length scale of the WCA interaction (length).
    pub sigma: f64,
    /// β_n, normal viscous coefficient (force per unit speed).
    pub normal_damping: f64,
    /// μ, Coulomb friction, grain–grain and grain–wall.
    pub friction: f64,
    /// κ_n of the `linear` law (force/length); from the convention when absent.
    pub normal_stiffness: Option<f64>,
    pub stiffness_convention: StiffnessConvention,
    /// κ_t (force/length); κ_n when absent.
    pub tangential_stiffness: Option<f64>,
    /// γ_t, the tangential dashpot (force per unit tangential speed); 0,
    /// none, in the study's model.
    pub tangential_damping: f64,
    /// k_h of the `hertz` law (force/length^(3/2)); κ_n/√σ when absent, so
    /// that it matches `linear` at δ = σ.
    pub hertz_stiffness: Option<f64>,
    /// Clamp the normal force at zero instead of letting damping pull.
    pub clamp_attractive: bool,
    /// Rolling resistance, `[contact.rolling]`: none by default (the study's model).
    pub rolling: RollingSettings,
}

/// Which rolling resistance (`contact.rolling.model`).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum RollingKind {
    /// None: nothing resists rolling (the study's model).
    #[default]
    None,
    /// A torque μ_r·R_r·|F_n| against the relative rolling rate, whatever
    /// its size (Ai et al. 2011, type A).
    Constant,
    /// An elastic–plastic spring–dashpot on the relative rolling rotation,
    /// capped at μ_r·R_r·|F_n| (Ai et al. 2011, type C; LAMMPS's `rolling sds`).
    Epsd,
}

/// `[contact.rolling]`: the rolling resistance of every contact.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields, default)]
pub struct RollingSettings {
    pub model: RollingKind,
    /// μ_r, dimensionless: the torque is at most μ_r·R_r·|F_n|, R_r =
    /// r_i·r_j/(r_i + r_j) (r against a wall).
    pub friction: f64,
    /// EPSD: K_r (force/length), the rolling stiffness k_r = K_r·R_r²
    /// (torque per radian); 2.25·κ_n·μ_r² when absent (Iwashita & Oda 1998).
    pub stiffness: Option<f64>,
    /// EPSD: η_r, the rolling dashpot as a fraction of critical,
    /// C_r = η_r·2·sqrt(I_r·k_r); 0.3 when absent (Ai et al. 2011).
    pub damping: Option<f64>,
}

impl RollingSettings {
    /// The constants for a contact model of normal stiffness κ_n (force/length).
    pub fn params(&self, normal_stiffness: f64) -> RollingParams {
        RollingParams {
            model: match self.model {
                RollingKind::None => RollingModel::None,
                RollingKind::Constant => RollingModel::Constant,
                RollingKind::Epsd => RollingModel::Epsd,
            },
            friction: self.friction,
            stiffness: self
                .stiffness
                .unwrap_or_else(|| rolling::default_stiffness(normal_stiffness, self.friction)),
            damping: self.damping.unwrap_or(rolling::DEFAULT_DAMPING_RATIO),
            inertia: Default::default(),
        }
    }
}

impl Default for ContactSettings {
    fn default() -> Self {
        ContactSettings {
            law: LawKind::Wca,
            epsilon: 1.0,
            sigma: 0.1,
            normal_damping: 0.5,
            friction: 0.5,
            normal_stiffness: None,
            stiffness_convention: StiffnessConvention::Curvature,
            tangential_stiffness: None,
            tangential_damping: 0.0,
            hertz_stiffness: None,
            clamp_attractive: false,
            rolling: RollingSettings::default(),
        }
    }
}

impl ContactSettings {
    /// κ_n as set, or from the convention.
    pub fn normal_stiffness(&self) -> f64 {
        self.normal_stiffness.unwrap_or_else(|| {
            let factor = match self.stiffness_convention {
                StiffnessConvention::Curvature => 36.0,
                StiffnessConvention::Printed => 6.0,
            };
            factor * 2f64.powf(2.0 / 3.0) * self.epsilon / (self.sigma * self.sigma)
        })
    }

    pub fn law(&self) -> Law {
        self.law.with_constants(&LawConstants {
            epsilon: self.epsilon,
            sigma: self.sigma,
            normal_stiffness: self.normal_stiffness(),
            hertz_stiffness: self.hertz_stiffness,
        })
    }

    pub fn params(&self) -> ContactParams {
        ContactParams {
            normal_damping: self.normal_damping,
            friction: self.friction,
            tangential_stiffness: self.tangential_stiffness.unwrap_or_else(|| self.normal_stiffness()),
            tangential_damping: self.tangential_damping,
            clamp_attractive: self.clamp_attractive,
            rolling: self.rolling.params(self.normal_stiffness()),
        }
    }
}

/// The column's geometry.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ColumnSettings {
    /// N, the number of grains.
    pub grains: usize,
    /// N_l, discs per grain (1 = disc, 3, 5, … = rod).
    #[serde(default = "one")]
    pub discs_per_grain: usize,
    /// R0, half the distance between the side walls (length).
    pub half_width: f64,
    /// Area fraction of the placement region; 0.4 for discs, 0.25 for rods when absent.
    #[serde(default)]
    pub placement_fraction: Option<f64>,
}

fn one() -> usize {
    1
}

impl ColumnSettings {
    pub fn placement_fraction(&self) -> f64 {
        self.placement_fraction
            .unwrap_or(if self.discs_per_grain > 1 { 0.25 } else { 0.4 })
    }
}

/// Time step and neighbour list.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Integration {
    /// Fixed time step (time); chosen from the stiffest contact when absent.
    pub dt: Option<f64>,
    /// Steps per contact period of the stiffest expected contact when dt is
    /// chosen; absent: the law's default ([`timestep::default_steps_per_period`]).
    pub steps_per_period: Option<f64>,
    /// Neighbour-list skin (length).
    pub skin: f64,
    /// Sleeping grains (off by default).
    pub sleep: SleepSettings,
}

impl Default for Integration {
    fn default() -> Self {
        Integration {
            dt: None,
            steps_per_period: None,
            skin: 0.2,
            sleep: SleepSettings::default(),
        }
    }
}

/// Sleeping grains (`[integration.sleep]`, see `engine::sleep`): a grain
/// whose speed and spin stay at or below the thresholds for the window is
/// not moved, and pairs of sleepers are not computed, until a neighbour's
/// push or a new contact changes its force by more than `wake_force` of its
/// weight. Removing the walls wakes every grain.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SleepSettings {
    pub enabled: bool,
    /// |V| threshold, in units of sqrt(g·d̄).
    pub speed: f64,
    /// |ω|·reach threshold (reach: the grain's farthest disc edge from its
    /// centre), in units of sqrt(g·d̄).
    pub angular_speed: f64,
    /// How long a grain must stay below both to fall asleep (time).
    pub window: f64,
    /// The change of force (in units of the grain's weight M·g; torque in
    /// M·g·reach) that wakes a sleeper.
    pub wake_force: f64,
}

impl Default for SleepSettings {
    fn default() -> Self {
        SleepSettings {
            enabled: false,
            // Chosen by bench/sleep_precision.sh (docs/PERFORMANCE.md, "Sleep against precision").
            speed: 1e-3,
            angular_speed: 1e-3,
            window: 0.5,
            wake_force: 0.1,
        }
    }
}

impl SleepSettings {
    /// The engine's parameters for gravity `gravity` and mean diameter
    /// `mean_diameter`, when enabled.
    pub fn params(&self, gravity: f64, mean_diameter: f64) -> Option<SleepParams> {
        let unit = (gravity * mean_diameter).sqrt();
        self.enabled.then_some(SleepParams {
            speed: self.speed * unit,
            spin: self.angular_speed * unit,
            window: self.window,
            wake_fraction: self.wake_force,
        })
    }
}

/// Limits of one phase.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct PhaseSettings {
    /// No rest before this phase time (time).
    pub min_time: f64,
    /// The phase fails if not at rest by then (time).
    pub max_time: f64,
    /// End the phase at this phase time instead of at rest: the walls are
    /// removed then (preparation), the run ends then (collapse: a completed
    /// run whose stop reason says so, for benchmarks and short trials).
    pub duration: Option<f64>,
    /// α in this phase (force per unit speed); `material.drag` when absent.
    pub drag: Option<f64>,
    /// α_r in this phase (torque per unit angular speed); when absent, the
    /// phase's `drag` if that is set, otherwise the material's α_r.
    pub rotational_drag: Option<f64>,
}

impl Default for PhaseSettings {
    fn default() -> Self {
        PhaseSettings {
            min_time: 1.0,
            max_time: 200.0,
            duration: None,
            drag: None,
            rotational_drag: None,
        }
    }
}

/// Rest criterion (MODEL.md §5.3).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RestSettings {
    /// `robust` (default), `study`, or `asleep` (every grain asleep: needs
    /// `integration.sleep.enabled`).
    pub criterion: CriterionKind,
    /// Robust: kinetic energy per grain, in units of M̄·g·d̄.
    pub kinetic_energy: f64,
    /// Robust: largest grain speed, in units of sqrt(g·d̄).
    pub speed: f64,
    /// Robust: how long both must hold (time).
    pub window: f64,
    /// Study: relative change of kinetic energy between two steps.
    pub study_tolerance: f64,
}

impl Default for RestSettings {
    fn default() -> Self {
        RestSettings {
            criterion: CriterionKind::Robust,
            kinetic_energy: 1e-6,
            speed: 1e-2,
            window: 0.5,
            study_tolerance: 1e-5,
        }
    }
}

impl RestSettings {
    /// The criterion in physical units for grains of mean mass `mean_mass`.
    pub fn criterion(&self, mean_mass: f64, gravity: f64, mean_diameter: f64) -> Criterion {
        match self.criterion {
            CriterionKind::Robust => Criterion::Robust {
                kinetic_per_grain: self.kinetic_energy * mean_mass * gravity * mean_diameter,
                speed: self.speed * (gravity * mean_diameter).sqrt(),
                window: self.window,
            },
            CriterionKind::Study => Criterion::Study {
                tolerance: self.study_tolerance,
            },
            CriterionKind::Asleep => Criterion::Asleep,
        }
    }
}
