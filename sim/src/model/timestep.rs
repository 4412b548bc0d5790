//! Choice of the time step from the stiffest contact a scene can produce
//! (MODEL.md §4): dt = T/n with T = 2π·sqrt(m_eff/k*) the contact period
//! of the lightest pair, n the steps per period, and k* = f_el'(δ*) the
//! stiffness at the deepest overlap δ* the scene implies: the larger of the
//! overlap that carries the static load at the bottom of the column and the
//! overlap that stops the fastest impact.

use std::f64::consts::PI;
use std::fmt;

#[cfg(doc)]
use crate::model::contact::law::SceneLaw;
use crate::model::contact::law::{Law, LawKind};

/// The default number of steps per contact period T of the stiffest
/// expected contact, per law, from the work–precision study
/// (`bench/work_precision.sh`, docs/PERFORMANCE.md): the largest multiple m
/// ≥ 1 of the step at 50 per period whose runout shows no bias above 1 %
/// and no scatter beyond the flow's chaos floor, whose energy budget closes
/// to 1 %, and which is at most half the largest stable multiple. `wca`:
/// each law states its own ([`SceneLaw::STEPS_PER_PERIOD`]).
pub fn default_steps_per_period(law: LawKind) -> f64 {
    law.steps_per_period()
}

/// What the scene implies for the stiffest contact.
#[derive(Clone, Copy, Debug)]
pub struct LoadEstimate {
    /// Smallest disc mass (mass).
    pub lightest_disc: f64,
    /// Mean grain mass M̄ (mass).
    pub mean_grain: f64,
    /// Smallest disc radius (length).
    pub smallest_radius: f64,
    /// Number of grains N.
    pub grains: usize,
    /// |g| (length/time²).
    pub gravity: f64,
    /// Column half-width R0 (length).
    pub half_width: f64,
    /// Mean disc diameter d̄ (length).
    pub mean_diameter: f64,
    /// Fastest impact speed (length/time): the smaller of the terminal
    /// velocity and the free-fall speed from the top of the placement.
    pub impact_speed: f64,
}

/// The chosen step and why.
#[derive(Clone, Copy, Debug)]
pub struct TimeStepChoice {
    pub dt: f64,
    /// Contact period T of the stiffest, lightest contact (time).
    pub period: f64,
    /// k* (force/length).
    pub stiffness: f64,
    /// δ* (length).
    pub overlap: f64,
    /// Static load carried by the most loaded contact (force).
    pub static_load: f64,
    /// The law's overlap limit for a pair of the smallest discs (length):
    /// δ* near it leaves no margin for a rare deeper contact.
    pub overlap_limit: f64,
    pub steps_per_period: f64,
}

/// Fraction of the law's overlap limit above which δ* is reported as
/// leaving too little margin: the deepest contacts of a large packing
/// exceed the estimate, and the run then stops at the limit.
pub const OVERLAP_MARGIN: f64 = 0.5;

impl TimeStepChoice {
    /// δ*/δ_limit.
    pub fn overlap_fraction(&self) -> f64 {
        self.overlap / self.overlap_limit
    }

    /// A warning when δ* exceeds [`OVERLAP_MARGIN`] of the limit: the law
    /// is soft for the scene's load, whatever the step.
    pub fn margin_warning(&self) -> Option<String> {
        let f = self.overlap_fraction();
        (f > OVERLAP_MARGIN).then(|| {
            format!(
                "the deepest expected overlap {:.3e} is {:.0} % of the law's limit {:.3e} (more than {:.0} %): the law is soft for this load, and a rarer, deeper contact may stop the run at the limit whatever the time step; stiffen the law (contact.normal_stiffness for linear, contact.hertz_stiffness for hertz) or lower the load (fewer grains, a wider column, lower drop)",
                self.overlap,
                100.0 * f,
                self.overlap_limit,
                100.0 * OVERLAP_MARGIN
            )
        })
    }
}

impl fmt::Display for TimeStepChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "dt = {:.4e} = T/{} with contact period T = {:.4e} at stiffness k* = {:.4e} (deepest expected overlap {:.4e}, static load {:.4e})",
            self.dt, self.steps_per_period, self.period, self.stiffness, self.overlap, self.static_load
        )
    }
}

/// Force chains carry up to about this many times the mean load on a
/// bottom grain.
const FORCE_CHAIN_FACTOR: f64 = 3.0;

/// Chooses dt, or explains why the law cannot hold the scene's load.
pub fn choose(law: &Law, load: &LoadEstimate, steps_per_period: f64) -> Result<TimeStepChoice, String> {
    let weight = load.grains as f64 * load.mean_grain * load.gravity;
    // Weight shared by the bottom row of 2R0/d̄ grains, with force chains.
    let bottom = (2.0 * load.half_width / load.mean_diameter).max(1.0);
    let static_load = FORCE_CHAIN_FACTOR * weight / bottom;
    let r = load.smallest_radius;
    let static_overlap = law.overlap_under_load(static_load, r).ok_or_else(|| {
        format!(
            "the {} law cannot carry the static load {static_load:.3e} expected at the bottom of the column (N = {}, R0 = {}): widen the column, lower the grain count or stiffen the law",
            law.kind().name(),
            load.grains,
            load.half_width
        )
    })?;
    let impact_energy = 0.5 * (0.5 * load.mean_grain) * load.impact_speed * load.impact_speed;
    let impact_overlap = law.overlap_for_energy(impact_energy, r).ok_or_else(|| {
        format!(
            "the {} law cannot stop an impact at {:.3e} (kinetic energy {impact_energy:.3e}) before its overlap limit",
            law.kind().name(),
            load.impact_speed
        )
    })?;
    let overlap = static_overlap.max(impact_overlap);
    let stiffness = law.stiffness(overlap).max(law.stiffness(0.0));
    let m_eff = 0.5 * load.lightest_disc;
    let period = 2.0 * PI * (m_eff / stiffness).sqrt();
    Ok(TimeStepChoice {
        dt: period / steps_per_period,
        period,
        stiffness,
        overlap,
        static_load,
        overlap_limit: law.overlap_limit(r, r),
        steps_per_period,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::contact::law::{Linear, Wca};

    /// The study's disc column at R0 = 20 (unit discs, g = 1, 2000 grains)
    /// dropped from `drop` above the floor.
    fn load(drop: f64) -> LoadEstimate {
        let mass = PI / 6.0;
        LoadEstimate {
            lightest_disc: 0.5 * mass,
            mean_grain: mass,
            smallest_radius: 0.4,
            grains: 2000,
            gravity: 1.0,
            half_width: 20.0,
            mean_diameter: 1.0,
            impact_speed: (2.0 * drop).sqrt(),
        }
    }

    #[test]
    fn the_study_law_carries_its_column_with_margin() {
        let c = choose(&Law::Wca(Wca::new(1.0, 1.0)), &load(20.0), 12.5).unwrap();
        assert!(c.overlap_fraction() < OVERLAP_MARGIN, "{c}");
        assert!(c.margin_warning().is_none());
        assert!((c.dt * 12.5 / c.period - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_soft_law_near_its_limit_is_reported_whatever_the_step() {
        // Linear, κ_n chosen so that the static load (3·2000·m·g/40 ≈ 78.5)
        // needs an overlap of 0.3 against the limit 0.4 (75 %).
        let soft = Law::Linear(Linear { stiffness: 78.54 / 0.3 });
        let c = choose(&soft, &load(0.0), 500.0).unwrap();
        assert!((c.overlap_fraction() - 0.75).abs() < 0.01, "{c}");
        let w = c.margin_warning().expect("a warning");
        assert!(w.contains("75 %") && w.contains("contact.normal_stiffness"), "{w}");
        // Ten times stiffer: 7.5 % of the limit, no warning.
        let stiff = Law::Linear(Linear { stiffness: 785.4 / 0.3 });
        assert!(choose(&stiff, &load(0.0), 50.0).unwrap().margin_warning().is_none());
    }
}
