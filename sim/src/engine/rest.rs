//! Rest criteria (MODEL.md §5.3). The robust default: kinetic energy per
//! grain below a threshold (in units of M̄·g·d̄) and the largest grain speed
//! below a threshold (in units of sqrt(g·d̄)), both holding for a window of
//! simulated time. The study's criterion: the kinetic energy changed by less
//! than a relative tolerance between two consecutive steps (it also fires at
//! any extremum of the kinetic energy). With sleeping grains: every grain
//! asleep. None fires before a phase's minimum duration.

use serde::{Deserialize, Serialize};

use crate::engine::world::StepSummary;

/// Which criterion decides that a phase has come to rest.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CriterionKind {
    Robust,
    Study,
    Asleep,
}

/// A rest criterion in physical units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Criterion {
    Robust {
        /// Kinetic energy per grain (energy).
        kinetic_per_grain: f64,
        /// Largest |V| + |ω|·reach (length/time).
        speed: f64,
        /// Time both must hold (time).
        window: f64,
    },
    Study {
        /// Relative change of kinetic energy between consecutive steps.
        tolerance: f64,
    },
    /// Every grain asleep (`integration.sleep`).
    Asleep,
}

/// Watches a phase's steps for rest.
#[derive(Clone, Debug)]
pub struct RestDetector {
    pub criterion: Criterion,
    /// No rest before this phase time (time).
    pub min_time: f64,
    grains: usize,
    quiet_since: Option<f64>,
    previous_kinetic: Option<f64>,
}

impl RestDetector {
    pub fn new(criterion: Criterion, min_time: f64, grains: usize) -> Self {
        RestDetector {
            criterion,
            min_time,
            grains: grains.max(1),
            quiet_since: None,
            previous_kinetic: None,
        }
    }

    /// Feeds the state after a step at phase time `t`; true once at rest.
    pub fn update(&mut self, t: f64, s: &StepSummary) -> bool {
        let ke = s.kinetic();
        match self.criterion {
            Criterion::Robust {
                kinetic_per_grain,
                speed,
                window,
            } => {
                let quiet = ke / self.grains as f64 <= kinetic_per_grain && s.max_speed <= speed;
                if !quiet {
                    self.quiet_since = None;
                    return false;
                }
                let since = *self.quiet_since.get_or_insert(t);
                t >= self.min_time && t - since >= window
            }
            Criterion::Study { tolerance } => {
                let prev = self.previous_kinetic.replace(ke);
                match prev {
                    Some(p) if t >= self.min_time => (ke - p).abs() < tolerance * p,
                    _ => false,
                }
            }
            Criterion::Asleep => t >= self.min_time && s.asleep >= self.grains,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(ke: f64, speed: f64) -> StepSummary {
        StepSummary {
            kinetic_translation: ke,
            kinetic_rotation: 0.0,
            max_speed: speed,
            asleep: 0,
        }
    }

    #[test]
    fn robust_needs_the_whole_window_and_the_minimum_time() {
        let c = Criterion::Robust {
            kinetic_per_grain: 1e-6,
            speed: 1e-2,
            window: 0.5,
        };
        let mut r = RestDetector::new(c, 1.0, 10);
        assert!(!r.update(0.1, &summary(0.0, 0.0)));
        assert!(!r.update(0.7, &summary(0.0, 0.0))); // quiet 0.6 but before min_time
        assert!(!r.update(1.0, &summary(1.0, 0.5))); // moving: window restarts
        assert!(!r.update(1.2, &summary(1e-7, 1e-3)));
        assert!(!r.update(1.69, &summary(1e-7, 1e-3)));
        assert!(r.update(1.71, &summary(1e-7, 1e-3)));
    }

    #[test]
    fn study_criterion_fires_on_a_small_relative_change() {
        let mut r = RestDetector::new(Criterion::Study { tolerance: 1e-5 }, 0.0, 1);
        assert!(!r.update(0.0, &summary(1.0, 0.0)));
        assert!(!r.update(0.1, &summary(0.9, 0.0)));
        assert!(r.update(0.2, &summary(0.9 * (1.0 - 5e-6), 0.0)));
    }

    #[test]
    fn asleep_criterion_fires_when_every_grain_sleeps_after_the_minimum_time() {
        let mut r = RestDetector::new(Criterion::Asleep, 1.0, 10);
        let asleep = |n| StepSummary {
            asleep: n,
            ..summary(0.0, 0.0)
        };
        assert!(!r.update(0.5, &asleep(10)));
        assert!(!r.update(1.5, &asleep(9)));
        assert!(r.update(1.6, &asleep(10)));
    }
}
