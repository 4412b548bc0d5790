//! Scene files: TOML descriptions of a column experiment. Every parameter
//! of MODEL.md §1 is a setting with its default; unknown keys are rejected;
//! `--set key=value` overrides any entry. Units are the study's: lengths in
//! the unit in which the mean diameter is 0.6, g = 9.81.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::engine::rest::{Criterion, CriterionKind};
use crate::model::contact::ContactParams;
use crate::model::contact::law::{Law, LawConstants, LawKind};

/// A scene: one column experiment.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Free text naming the experiment.
    #[serde(default)]
    pub name: String,
    /// Seed of the random diameters and placement.
    #[serde(default = "default_seed")]
    pub seed: u64,
    #[serde(default)]
    pub material: Material,
    #[serde(default)]
    pub contact: ContactSettings,
    pub column: ColumnSettings,
    #[serde(default)]
    pub integration: Integration,
    #[serde(default)]
    pub preparation: PhaseSettings,
    #[serde(default)]
    pub collapse: PhaseSettings,
    #[serde(default)]
    pub rest: RestSettings,
    #[serde(default)]
    pub record: RecordSettings,
    #[serde(default)]
    pub output: OutputSettings,
    #[serde(default)]
    pub run: RunSettings,
}

fn default_seed() -> u64 {
    1
}

/// Grain material and surrounding medium (MODEL.md §1).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Material {
    /// g, along −y (length/time²).
    pub gravity: f64,
    /// ρ; disc masses are those of spheres, (4/3)·π·r³·ρ.
    pub density: f64,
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
    /// k_h of the `hertz` law (force/length^(3/2)); κ_n/√σ when absent, so
    /// that it matches `linear` at δ = σ.
    pub hertz_stiffness: Option<f64>,
    /// Clamp the normal force at zero instead of letting damping pull.
    pub clamp_attractive: bool,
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
            hertz_stiffness: None,
            clamp_attractive: false,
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
            clamp_attractive: self.clamp_attractive,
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
}

impl Default for Integration {
    fn default() -> Self {
        Integration {
            dt: None,
            steps_per_period: None,
            skin: 0.2,
        }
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
}

impl Default for PhaseSettings {
    fn default() -> Self {
        PhaseSettings {
            min_time: 1.0,
            max_time: 200.0,
            duration: None,
        }
    }
}

/// Rest criterion (MODEL.md §5.3).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RestSettings {
    /// `robust` (default) or `study`.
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
        }
    }
}

/// What the HDF5 recording holds and how it is written.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RecordSettings {
    /// Write the recording (`<output>.h5` and its XDMF sidecars).
    pub enabled: bool,
    /// Longest wall time before a recorded frame is flushed to disk
    /// (seconds): what a killed run can lose.
    pub flush_seconds: f64,
    /// gzip level 0–9 (with shuffle) of the integer datasets (contact pairs,
    /// flags); 0 stores everything uncompressed.
    pub compression: u8,
    /// Compress the floating-point datasets too: 10–30 % smaller files, at
    /// the writer's CPU cost (see README, "Recording").
    pub compress_floats: bool,
    pub preparation: PhaseRecordSettings<PreparationDefaults>,
    pub collapse: PhaseRecordSettings<CollapseDefaults>,
}

impl Default for RecordSettings {
    fn default() -> Self {
        RecordSettings {
            enabled: true,
            flush_seconds: 5.0,
            compression: 1,
            compress_floats: false,
            preparation: PhaseRecordSettings::default(),
            collapse: PhaseRecordSettings::default(),
        }
    }
}

impl RecordSettings {
    /// What `phase` records.
    pub fn phase(&self, collapse: bool) -> PhaseRecord {
        if collapse {
            self.collapse.record()
        } else {
            self.preparation.record()
        }
    }
}

/// What one phase records: a frame at t = 0, every `interval` of phase
/// time, and at the phase's end; its contacts when `contacts`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseRecord {
    pub interval: f64,
    pub contacts: bool,
}

/// `[record.preparation]` and `[record.collapse]`: one table, two defaults
/// ([`RecordDefaults`]). The preparation records a frame every unit of time
/// without contacts (the prepared state is always stored whole, as the
/// `prepared` checkpoint); the collapse a frame every 0.1 with its contacts.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default, bound = "")]
pub struct PhaseRecordSettings<P: RecordDefaults> {
    /// Time between frames (time); 0 records only the first and last.
    pub interval: f64,
    /// Record every contact (pairs, forces, overlaps, springs) in each frame.
    pub contacts: bool,
    #[serde(skip)]
    phase: std::marker::PhantomData<P>,
}

/// The defaults of one phase's `[record.…]` table.
pub trait RecordDefaults: Clone + std::fmt::Debug + PartialEq {
    const INTERVAL: f64;
    const CONTACTS: bool;
}

/// `[record.preparation]`'s defaults: a frame every unit of time, no contacts.
#[derive(Clone, Debug, PartialEq)]
pub struct PreparationDefaults;
impl RecordDefaults for PreparationDefaults {
    const INTERVAL: f64 = 1.0;
    const CONTACTS: bool = false;
}

/// `[record.collapse]`'s defaults: a frame every 0.1, contacts included.
#[derive(Clone, Debug, PartialEq)]
pub struct CollapseDefaults;
impl RecordDefaults for CollapseDefaults {
    const INTERVAL: f64 = 0.1;
    const CONTACTS: bool = true;
}

impl<P: RecordDefaults> Default for PhaseRecordSettings<P> {
    fn default() -> Self {
        PhaseRecordSettings {
            interval: P::INTERVAL,
            contacts: P::CONTACTS,
            phase: std::marker::PhantomData,
        }
    }
}

impl<P: RecordDefaults> PhaseRecordSettings<P> {
    fn record(&self) -> PhaseRecord {
        PhaseRecord {
            interval: self.interval,
            contacts: self.contacts,
        }
    }
}

/// Other files a run writes.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSettings {
    /// Also write the final state of every disc as CSV (and a summary TOML).
    pub final_csv: bool,
}

/// How a run executes (no effect on results).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields, default)]
pub struct RunSettings {
    /// Worker threads; 0 uses every core.
    pub threads: usize,
}

/// A scene that could not be read or is not valid.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("cannot read scene {path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("scene {path} is not valid TOML: {message}")]
    Syntax { path: String, message: String },
    #[error("scene {path}: {key}: {message}")]
    Invalid { path: String, key: String, message: String },
    #[error("--set {text}: {message}")]
    Override { text: String, message: String },
}

impl Scene {
    /// Reads a scene file and applies `key=value` overrides.
    pub fn load(path: &Path, overrides: &[String]) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Scene::parse(&text, &path.display().to_string(), overrides)
    }

    /// Parses scene text (`origin` names it in messages).
    pub fn parse(text: &str, origin: &str, overrides: &[String]) -> Result<Scene, SceneError> {
        let mut table: toml::Table = text.parse().map_err(|e: toml::de::Error| SceneError::Syntax {
            path: origin.to_string(),
            message: e.message().to_string(),
        })?;
        for o in overrides {
            apply_override(&mut table, o)?;
        }
        let scene: Scene = serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
            let key = e.path().to_string();
            SceneError::Invalid {
                path: origin.to_string(),
                key: if key == "." { "(top level)".into() } else { key },
                message: e.into_inner().to_string(),
            }
        })?;
        scene.validate().map_err(|(key, message)| SceneError::Invalid {
            path: origin.to_string(),
            key,
            message,
        })?;
        Ok(scene)
    }

    /// The scene as TOML text (every setting, defaults included).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scene always serialises")
    }

    /// Checks ranges; the error names the key and the allowed range.
    pub fn validate(&self) -> Result<(), (String, String)> {
        let m = &self.material;
        let c = &self.contact;
        let mut checks: Vec<(&str, f64, Range)> = vec![
            ("material.gravity", m.gravity, Range::Positive),
            ("material.density", m.density, Range::Positive),
            ("material.diameter_mean", m.diameter_mean, Range::Positive),
            ("material.diameter_sd", m.diameter_sd, Range::NonNegative),
            ("material.diameter_min", m.diameter_min, Range::Positive),
            ("material.diameter_max", m.diameter_max, Range::Positive),
            ("material.drag", m.drag, Range::NonNegative),
            ("contact.epsilon", c.epsilon, Range::Positive),
            ("contact.sigma", c.sigma, Range::Positive),
            ("contact.normal_damping", c.normal_damping, Range::NonNegative),
            ("contact.friction", c.friction, Range::NonNegative),
            ("column.half_width", self.column.half_width, Range::Positive),
            ("integration.skin", self.integration.skin, Range::Positive),
            ("preparation.min_time", self.preparation.min_time, Range::NonNegative),
            ("preparation.max_time", self.preparation.max_time, Range::Positive),
            ("collapse.min_time", self.collapse.min_time, Range::NonNegative),
            ("collapse.max_time", self.collapse.max_time, Range::Positive),
            ("rest.kinetic_energy", self.rest.kinetic_energy, Range::Positive),
            ("rest.speed", self.rest.speed, Range::Positive),
            ("rest.window", self.rest.window, Range::NonNegative),
            ("rest.study_tolerance", self.rest.study_tolerance, Range::Positive),
            ("record.flush_seconds", self.record.flush_seconds, Range::Positive),
            (
                "record.preparation.interval",
                self.record.preparation.interval,
                Range::NonNegative,
            ),
            (
                "record.collapse.interval",
                self.record.collapse.interval,
                Range::NonNegative,
            ),
        ];
        let optional = [
            ("material.rotational_drag", m.rotational_drag, Range::NonNegative),
            ("contact.normal_stiffness", c.normal_stiffness, Range::Positive),
            ("contact.tangential_stiffness", c.tangential_stiffness, Range::Positive),
            ("contact.hertz_stiffness", c.hertz_stiffness, Range::Positive),
            (
                "column.placement_fraction",
                self.column.placement_fraction,
                Range::Fraction,
            ),
            ("integration.dt", self.integration.dt, Range::Positive),
            (
                "integration.steps_per_period",
                self.integration.steps_per_period,
                Range::AtLeast(5.0),
            ),
            ("preparation.duration", self.preparation.duration, Range::Positive),
            ("collapse.duration", self.collapse.duration, Range::Positive),
        ];
        checks.extend(optional.iter().filter_map(|(k, v, r)| v.map(|v| (*k, v, *r))));
        for (key, value, range) in checks {
            range
                .check(value)
                .map_err(|m| (key.to_string(), format!("{value} {m}")))?;
        }
        if !(m.diameter_min <= m.diameter_mean && m.diameter_mean <= m.diameter_max) {
            return Err((
                "material.diameter_mean".into(),
                format!(
                    "{} must lie inside [diameter_min, diameter_max] = [{}, {}]",
                    m.diameter_mean, m.diameter_min, m.diameter_max
                ),
            ));
        }
        if m.diameter_sd > 0.0 {
            // Diameters are drawn by rejection: the window must hold a fair share of the normal law.
            let inside = normal_cdf((m.diameter_max - m.diameter_mean) / m.diameter_sd)
                - normal_cdf((m.diameter_min - m.diameter_mean) / m.diameter_sd);
            if inside < MIN_DIAMETER_ACCEPTANCE {
                return Err((
                    "material.diameter_sd".into(),
                    format!(
                        "{} leaves only a fraction {inside:.1e} of the normal law inside [diameter_min, diameter_max] = \
                         [{}, {}], too little to draw diameters from (at least {MIN_DIAMETER_ACCEPTANCE:e}): narrow the \
                         sd, widen the window, or set sd = 0 for equal discs",
                        m.diameter_sd, m.diameter_min, m.diameter_max
                    ),
                ));
            }
        }
        if self.record.compression > 9 {
            return Err((
                "record.compression".into(),
                format!("{} must be a gzip level from 0 to 9", self.record.compression),
            ));
        }
        let col = &self.column;
        if col.grains == 0 {
            return Err(("column.grains".into(), "0 must be at least 1".into()));
        }
        if col.discs_per_grain == 0 || col.discs_per_grain > 100 {
            return Err((
                "column.discs_per_grain".into(),
                format!("{} must lie in 1..=100", col.discs_per_grain),
            ));
        }
        let longest = col.discs_per_grain as f64 * m.diameter_max;
        if 2.0 * col.half_width <= longest {
            return Err((
                "column.half_width".into(),
                format!(
                    "{} is too small: the column (width 2·R0 = {}) must be wider than the longest grain (N_l·diameter_max = {longest})",
                    col.half_width,
                    2.0 * col.half_width
                ),
            ));
        }
        // A settled column fills about 80 % of its area with discs (less with rods).
        let grain_area = col.discs_per_grain as f64 * std::f64::consts::PI * m.diameter_mean.powi(2) / 4.0;
        let height = col.grains as f64 * grain_area / (0.8 * 2.0 * col.half_width);
        let aspect = height / col.half_width;
        if aspect > MAX_ASPECT {
            let needed = (col.grains as f64 * grain_area / (0.8 * 2.0 * MAX_ASPECT)).sqrt();
            return Err((
                "column.half_width".into(),
                format!(
                    "{} is too small for {} grains: the settled column would reach an aspect ratio of about {aspect:.0} (at most {MAX_ASPECT} is allowed); use half_width ≥ {needed:.2}",
                    col.half_width, col.grains
                ),
            ));
        }
        if c.law == LawKind::Wca && c.sigma >= m.diameter_min {
            return Err((
                "contact.sigma".into(),
                format!(
                    "{} must be smaller than material.diameter_min = {}",
                    c.sigma, m.diameter_min
                ),
            ));
        }
        Ok(())
    }

    /// α_r as set, or α.
    pub fn rotational_drag(&self) -> f64 {
        self.material.rotational_drag.unwrap_or(self.material.drag)
    }

    /// Steps per contact period as set, or the law's default.
    pub fn steps_per_period(&self) -> f64 {
        self.integration
            .steps_per_period
            .unwrap_or(crate::model::timestep::default_steps_per_period(self.contact.law))
    }
}

/// The largest aspect ratio a scene may ask for.
pub const MAX_ASPECT: f64 = 100.0;

/// Smallest share of the normal law of diameters that [diameter_min,
/// diameter_max] may hold: below it, drawing by rejection would take more
/// than a thousand tries per disc.
const MIN_DIAMETER_ACCEPTANCE: f64 = 1e-3;

/// Φ(z), the standard normal distribution function (|error| < 1.5e-7:
/// Abramowitz & Stegun 7.1.26 for erf).
fn normal_cdf(z: f64) -> f64 {
    let x = z.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * x);
    let poly =
        t * (0.254_829_592 + t * (-0.284_496_736 + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let erf = 1.0 - poly * (-x * x).exp();
    if z >= 0.0 { 0.5 * (1.0 + erf) } else { 0.5 * (1.0 - erf) }
}

#[derive(Clone, Copy, Debug)]
enum Range {
    Positive,
    NonNegative,
    AtLeast(f64),
    Fraction,
}

impl Range {
    fn check(self, v: f64) -> Result<(), String> {
        if !v.is_finite() {
            return Err("is not a finite number".into());
        }
        match self {
            Range::Positive if v <= 0.0 => Err("must be > 0".into()),
            Range::NonNegative if v < 0.0 => Err("must be ≥ 0".into()),
            Range::AtLeast(lo) if v < lo => Err(format!("must be ≥ {lo}")),
            // Below 0.01 the placement region would be absurdly tall (found by fuzzing:
            // 1e-127 made the placement grid grow without end).
            Range::Fraction if !(0.01..0.9).contains(&v) => Err("must lie in [0.01, 0.9)".into()),
            _ => Ok(()),
        }
    }
}

/// Applies `a.b.c=value` to a TOML table. The value is read as TOML (a
/// number, boolean, quoted string, array) or, failing that, as a bare string.
fn apply_override(table: &mut toml::Table, text: &str) -> Result<(), SceneError> {
    let err = |message: String| SceneError::Override {
        text: text.to_string(),
        message,
    };
    let (key, value) = text
        .split_once('=')
        .ok_or_else(|| err("expected key=value, e.g. contact.friction=0.3".into()))?;
    let key = key.trim();
    let value = value.trim();
    if key.is_empty() || key.split('.').any(str::is_empty) {
        return Err(err(format!("`{key}` is not a key path such as contact.friction")));
    }
    let parsed: toml::Value = match format!("v = {value}").parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").expect("just parsed"),
        Err(_) => toml::Value::String(value.to_string()),
    };
    let parts: Vec<&str> = key.split('.').collect();
    let mut current = table;
    for part in &parts[..parts.len() - 1] {
        let entry = current
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        current = entry
            .as_table_mut()
            .ok_or_else(|| err(format!("`{part}` is a value, not a table")))?;
    }
    current.insert(parts[parts.len() - 1].to_string(), parsed);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = "[column]\ngrains = 100\nhalf_width = 4.0\n";

    #[test]
    fn normal_cdf_matches_known_values() {
        for (z, phi) in [
            (0.0, 0.5),
            (1.0, 0.841_344_746),
            (-1.96, 0.024_997_895),
            (3.0, 0.998_650_102),
        ] {
            assert!((normal_cdf(z) - phi).abs() < 2e-7, "Φ({z}) = {}", normal_cdf(z));
        }
    }

    /// Settings that would make preparation never end (found by fuzzing) are
    /// rejected, naming the key: a diameter window holding almost none of the
    /// normal law (the rejection draw would run forever) and a vanishing
    /// placement fraction (an endless placement region).
    #[test]
    fn settings_that_would_never_finish_preparing_are_rejected() {
        for set in ["material.diameter_sd=1e300", "material.diameter_min=0.6"] {
            let overrides = [set.to_string(), "material.diameter_max=0.6".to_string()];
            let overrides = if set.contains("sd") {
                &overrides[..1]
            } else {
                &overrides[..]
            };
            let e = Scene::parse(MINIMAL, "t", overrides).unwrap_err().to_string();
            assert!(e.contains("material.diameter_sd") && e.contains("too little"), "{e}");
        }
        // A vanishing placement fraction would ask for an endless placement region.
        let e = Scene::parse(MINIMAL, "t", &["column.placement_fraction=1e-127".into()]).unwrap_err();
        assert!(e.to_string().contains("column.placement_fraction"), "{e}");
        // The model's own window, [0.5, 0.7] at sd 0.1, holds 68 %: accepted.
        assert!(Scene::parse(MINIMAL, "t", &[]).is_ok());
    }

    #[test]
    fn defaults_are_the_model_table() {
        let s = Scene::parse(MINIMAL, "t", &[]).unwrap();
        assert_eq!(s.material.density, 8.0);
        assert_eq!(s.contact.friction, 0.5);
        assert_eq!(s.contact.law, LawKind::Wca);
        let kn = s.contact.normal_stiffness();
        assert!((kn - 5714.644).abs() < 1e-3, "κ_n = {kn}");
        let printed = Scene::parse(MINIMAL, "t", &["contact.stiffness_convention=printed".into()]).unwrap();
        assert!((printed.contact.normal_stiffness() * 6.0 / kn - 1.0).abs() < 1e-12);
    }

    #[test]
    fn overrides_apply_and_round_trip_through_toml() {
        let s = Scene::parse(
            MINIMAL,
            "t",
            &[
                "contact.law=linear".into(),
                "contact.friction=0.3".into(),
                "seed=9".into(),
            ],
        )
        .unwrap();
        assert_eq!(s.contact.law, LawKind::Linear);
        assert_eq!(s.contact.friction, 0.3);
        assert_eq!(s.seed, 9);
        let again = Scene::parse(&s.to_toml(), "t", &[]).unwrap();
        assert_eq!(again, s);
    }
}
