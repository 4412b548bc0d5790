//! A pile at rest stays at rest: held between its walls after settling,
//! under gravity, friction, damping and drag, its grains do not creep, its
//! kinetic energy decays to round-off and its energy budget does not drift.
//! The small version of `bench/drift.sh` (10^7 steps, docs/PERFORMANCE.md).

mod common;
use common::measured;

use sim::World;
use sim::run::column::{Column, Observer, Phase};
use sim::run::scene::Scene;

/// The pile settles within about 20 time units (seen: at rest for good
/// after 7 for the 200-disc demo column); the check starts at 30.
const SETTLED: f64 = 30.0;
/// 10^5 steps of the default `wca` step of this column (3.59e-4) after it.
const HELD: f64 = 36.0;

fn budget(w: &World) -> f64 {
    w.measure_kinetic().kinetic() + w.gravitational_energy() + w.elastic_energy() + w.dissipated.total()
}

#[derive(Default)]
struct Drift {
    /// Grain centres and budget when the check starts.
    reference: Option<(Vec<f64>, Vec<f64>, f64)>,
    /// Largest grain displacement from the reference (length).
    creep: f64,
    budget_change: f64,
    kinetic_end: f64,
    dissipated_before: f64,
    steps: u64,
}

impl Observer for Drift {
    fn stepped(&mut self, phase: Phase, t: f64, w: &World) {
        if phase != Phase::Preparation || t < SETTLED {
            return;
        }
        let g = &w.grains;
        let Some((x0, y0, b0)) = &self.reference else {
            self.reference = Some((g.x.clone(), g.y.clone(), budget(w)));
            self.dissipated_before = w.dissipated.total();
            self.steps = w.steps;
            return;
        };
        if !w.steps.is_multiple_of(100) {
            return;
        }
        let creep = (0..g.len())
            .map(|i| (g.x[i] - x0[i]).hypot(g.y[i] - y0[i]))
            .fold(0.0, f64::max);
        self.creep = self.creep.max(creep);
        self.budget_change = self.budget_change.max((budget(w) - b0).abs());
        self.kinetic_end = w.measure_kinetic().kinetic();
    }

    fn phase_ended(&mut self, phase: Phase, _outcome: &sim::run::column::PhaseOutcome, w: &World) {
        if phase == Phase::Preparation {
            self.steps = w.steps - self.steps;
        }
    }
}

/// What [`Drift`] saw of the 120-disc pile with `extra` settings, and the
/// pile's grain count, d̄ and energy unit M̄·g·d̄.
fn held_pile(extra: &[&str]) -> (Drift, f64, f64, f64) {
    let mut overrides = vec![
        format!("preparation.duration={}", SETTLED + HELD),
        format!("preparation.max_time={}", SETTLED + HELD + 1.0),
        "collapse.duration=1e-9".to_string(),
    ];
    overrides.extend(extra.iter().map(|s| s.to_string()));
    let scene = Scene::parse(
        "seed = 3\n[column]\ngrains = 120\nhalf_width = 4.0\n",
        "resting pile",
        &overrides,
    )
    .unwrap();
    let mut column = Column::new(scene).unwrap();
    column.world.set_work_tracking(true);
    let mut d = Drift::default();
    column.run(&mut d).unwrap();
    let g = &column.world.grains;
    let n = g.len() as f64;
    let mean_mass = g.mass.iter().sum::<f64>() / n;
    let d_mean = 2.0 * column.world.discs.radius.iter().sum::<f64>() / column.world.discs.radius.len() as f64;
    let energy_unit = mean_mass * 9.81 * d_mean;
    eprintln!(
        "{} steps held: creep {:.3e} d̄, kinetic energy at the end {:.3e} M̄gd̄ per grain, budget change {:.3e} of {:.3e} dissipated before",
        d.steps,
        d.creep / d_mean,
        d.kinetic_end / n / energy_unit,
        d.budget_change,
        d.dissipated_before
    );
    assert!(d.steps > 90_000, "{} steps held", d.steps);
    (d, n, d_mean, energy_unit)
}

/// The checks of a held pile: no creep (10⁻⁸ d̄), kinetic energy at
/// round-off, and no energy appearing or vanishing (10⁻¹² of the energy
/// dissipated before), each printed as a verification line.
fn check_held(test: &str, (d, n, d_mean, energy_unit): (Drift, f64, f64, f64)) {
    measured(test, "creep over 10^5 steps (of d̄)", d.creep / d_mean, 1e-8);
    measured(
        test,
        "budget change (of the energy dissipated before)",
        d.budget_change / d.dissipated_before,
        1e-12,
    );
    // Creep (seen: 1.3e-11 d̄; the 10^7-step run settles its last 3.9e-4 d̄
    // within 10 time units of rest and nothing after): a creeping pile (a
    // tangential spring that slips, a drift in the integrator) moves by
    // orders of magnitude more over 10^5 steps.
    assert!(d.creep < 1e-8 * d_mean, "creep {:.3e} d̄", d.creep / d_mean);
    // At rest, kinetic energy decays to round-off (seen: 5.6e-26 M̄gd̄ per grain).
    assert!(
        d.kinetic_end < 1e-16 * n * energy_unit,
        "kinetic energy {:.3e} M̄gd̄ per grain",
        d.kinetic_end / n / energy_unit
    );
    // No energy appears or vanishes while nothing moves (seen: 9e-15 of it).
    assert!(
        d.budget_change < 1e-12 * d.dissipated_before,
        "budget change {:.3e} against {:.3e} dissipated before",
        d.budget_change,
        d.dissipated_before
    );
}

#[test]
fn a_resting_pile_between_its_walls_neither_creeps_nor_drifts() {
    check_held(
        "a_resting_pile_between_its_walls_neither_creeps_nor_drifts",
        held_pile(&[]),
    );
}

/// The same pile with EPSD rolling resistance (μ_r = 0.1): its rolling
/// springs hold it as the tangential ones do; the budget, with ½·k_r·θ_r²
/// in the elastic energy and the rolling term dissipated, keeps to 1e-12
/// of the energy dissipated before over 10^5 steps (seen: 6.9e-15; the
/// issue asked for 1e-10).
#[test]
fn a_resting_pile_with_rolling_resistance_neither_creeps_nor_drifts() {
    check_held(
        "a_resting_pile_with_rolling_resistance_neither_creeps_nor_drifts",
        held_pile(&["contact.rolling.model=\"epsd\"", "contact.rolling.friction=0.1"]),
    );
}
