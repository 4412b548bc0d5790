//! A scene's ranges: every check names the key and the allowed range.

use super::Scene;
use crate::model::contact::law::LawKind;

impl Scene {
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
            ("contact.tangential_damping", c.tangential_damping, Range::NonNegative),
            ("contact.rolling.friction", c.rolling.friction, Range::NonNegative),
            ("column.half_width", self.column.half_width, Range::Positive),
            ("integration.skin", self.integration.skin, Range::Positive),
            (
                "integration.sleep.speed",
                self.integration.sleep.speed,
                Range::NonNegative,
            ),
            (
                "integration.sleep.angular_speed",
                self.integration.sleep.angular_speed,
                Range::NonNegative,
            ),
            (
                "integration.sleep.window",
                self.integration.sleep.window,
                Range::Positive,
            ),
            (
                "integration.sleep.wake_force",
                self.integration.sleep.wake_force,
                Range::Positive,
            ),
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
            ("preparation.drag", self.preparation.drag, Range::NonNegative),
            (
                "preparation.rotational_drag",
                self.preparation.rotational_drag,
                Range::NonNegative,
            ),
            ("collapse.drag", self.collapse.drag, Range::NonNegative),
            (
                "collapse.rotational_drag",
                self.collapse.rotational_drag,
                Range::NonNegative,
            ),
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
        if self.rest.criterion == crate::engine::rest::CriterionKind::Asleep && !self.integration.sleep.enabled {
            return Err((
                "rest.criterion".into(),
                "\"asleep\" needs sleeping grains: set integration.sleep.enabled = true (or choose \"robust\")".into(),
            ));
        }
        if c.rolling.model != super::settings::RollingKind::None && c.rolling.friction <= 0.0 {
            return Err((
                "contact.rolling.friction".into(),
                format!(
                    "{} must be > 0 when contact.rolling.model is {:?} (or set the model to \"none\")",
                    c.rolling.friction,
                    format!("{:?}", c.rolling.model).to_lowercase()
                ),
            ));
        }
        for (key, value, range) in [
            ("contact.rolling.stiffness", c.rolling.stiffness, Range::Positive),
            ("contact.rolling.damping", c.rolling.damping, Range::NonNegative),
        ] {
            let Some(value) = value else { continue };
            if c.rolling.model != super::settings::RollingKind::Epsd {
                return Err((
                    key.into(),
                    format!(
                        "applies to contact.rolling.model = \"epsd\" only (the model is \"{}\")",
                        format!("{:?}", c.rolling.model).to_lowercase()
                    ),
                ));
            }
            range
                .check(value)
                .map_err(|m| (key.to_string(), format!("{value} {m}")))?;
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
}

/// The largest aspect ratio a scene may ask for.
pub const MAX_ASPECT: f64 = 100.0;

/// Smallest share of the normal law of diameters that [diameter_min,
/// diameter_max] may hold: below it, drawing by rejection would take more
/// than a thousand tries per disc.
const MIN_DIAMETER_ACCEPTANCE: f64 = 1e-3;

/// Φ(z), the standard normal distribution function (|error| < 1.5e-7:
/// Abramowitz & Stegun 7.1.26 for erf).
pub(super) fn normal_cdf(z: f64) -> f64 {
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
