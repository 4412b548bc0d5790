//! The energy budget: with work tracking on, kinetic + gravitational +
//! elastic energy + the dissipated terms stays at its initial value.

mod common;
use common::measured;

use sim::World;
use sim::run::column::{Column, Observer, Phase};
use sim::run::scene::Scene;

/// Largest |E(t) + W(t) − E(0)| seen, against the energy dissipated in all.
struct Budget {
    initial: Option<f64>,
    worst: f64,
}

fn budget(w: &World) -> f64 {
    w.measure_kinetic().kinetic() + w.gravitational_energy() + w.elastic_energy() + w.dissipated.total()
}

impl Observer for Budget {
    fn stepped(&mut self, _phase: Phase, _t: f64, w: &World) {
        if !w.steps.is_multiple_of(50) {
            return;
        }
        let e = budget(w);
        let e0 = *self.initial.get_or_insert(e);
        self.worst = self.worst.max((e - e0).abs());
    }
}

fn closure(scene: &str, extra: &[&str]) -> (f64, f64, sim::engine::world::DissipatedEnergy) {
    let mut overrides: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
    overrides.push("collapse.max_time=4".into());
    overrides.push("collapse.min_time=4".into());
    let scene = Scene::parse(scene, "budget", &overrides).unwrap();
    let mut column = Column::new(scene).unwrap();
    column.world.set_work_tracking(true);
    let mut b = Budget {
        initial: Some(budget(&column.world)),
        worst: 0.0,
    };
    // Not at rest at 4 time units: the run ends with TimeLimit, which is fine here.
    let _ = column.run(&mut b);
    (b.worst, column.world.dissipated.total(), column.world.dissipated)
}

const SCENE: &str = "seed = 3\n[column]\ngrains = 120\nhalf_width = 4.0\n[preparation]\nduration = 3.0\n";

/// The study's law at the default time step: the budget closes to 1 % of
/// the energy dissipated — the bound the rule for the default step imposes
/// (docs/PERFORMANCE.md). Seen: 0.52 % at the default 12.5 steps per
/// period, 0.13 % at the former 50 (the error is first order in dt).
#[test]
fn budget_closes_for_the_study_law_with_friction_damping_and_drag() {
    let (worst, dissipated, parts) = closure(SCENE, &[]);
    eprintln!("wca: worst closure {worst:.3e} of {dissipated:.3e} dissipated ({parts:?})");
    assert!(parts.normal_damping > 0.0 && parts.friction > 0.0 && parts.drag > 0.0 && parts.wall_removal > 0.0);
    measured(
        "budget_closes_for_the_study_law_with_friction_damping_and_drag",
        "closure (of the energy dissipated)",
        worst / dissipated,
        1e-2,
    );
    assert!(worst < 1e-2 * dissipated, "closure {worst} against {dissipated}");
}

/// Velocity-dependent forces act on the half-step velocity (MODEL.md §4),
/// so the closure error is first order in dt: halving dt halves it
/// (ratio 0.45–0.5 seen), which shows it is the integrator's, not a missing term.
#[test]
fn closure_error_is_first_order_in_the_time_step() {
    let law = "contact.law=\"linear\"";
    let (coarse, d1, _) = closure(SCENE, &[law, "integration.steps_per_period=50"]);
    let (fine, d2, _) = closure(SCENE, &[law, "integration.steps_per_period=100"]);
    eprintln!("linear: closure {coarse:.3e} of {d1:.3e} at 50 steps per period, {fine:.3e} of {d2:.3e} at 100");
    assert!(coarse < 2e-2 * d1 && fine < 1e-2 * d2);
    let ratio = fine / coarse;
    measured(
        "closure_error_is_first_order_in_the_time_step",
        "closure at dt/2 over closure at dt (0.5 expected)",
        (ratio - 0.5).abs(),
        0.2,
    );
    assert!((0.3..0.7).contains(&ratio), "ratio {ratio}");
}

/// Tracking the dissipated energy only adds sums: the trajectory is the same, bit for bit.
#[test]
fn tracking_does_not_change_the_trajectory() {
    let run = |track: bool| {
        let scene = Scene::parse(SCENE, "budget", &["collapse.max_time=1".into()]).unwrap();
        let mut column = Column::new(scene).unwrap();
        column.world.set_work_tracking(track);
        let _ = column.run(&mut sim::run::column::Silent);
        let g = &column.world.grains;
        (g.x.clone(), g.y.clone(), g.omega.clone())
    };
    assert!(run(true) == run(false));
}
