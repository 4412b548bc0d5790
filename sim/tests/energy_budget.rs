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

/// Drag set per phase: a column settled with drag and collapsed without
/// (`collapse.drag = 0`) dissipates nothing by drag after the walls go, and
/// its budget still closes: to 1.1 % of the energy dissipated at the
/// default step, 0.55 % and 0.27 % at 25 and 50 steps per period (first
/// order in dt, as above; larger than with drag because friction does more
/// of the dissipating), so within 2 % here.
#[test]
fn collapse_without_drag_dissipates_nothing_by_drag() {
    struct DragAtRemoval {
        budget: Budget,
        drag_at_removal: Option<f64>,
    }
    impl Observer for DragAtRemoval {
        fn phase_started(&mut self, phase: Phase, _s: &sim::run::scene::PhaseSettings, w: &World) {
            if phase == Phase::Collapse {
                self.drag_at_removal = Some(w.dissipated.drag);
            }
        }
        fn stepped(&mut self, phase: Phase, t: f64, w: &World) {
            self.budget.stepped(phase, t, w);
        }
    }
    let overrides = ["collapse.drag=0".into(), "collapse.max_time=3".into()];
    let scene = Scene::parse(SCENE, "budget", &overrides).unwrap();
    let mut column = Column::new(scene).unwrap();
    column.world.set_work_tracking(true);
    let mut observer = DragAtRemoval {
        budget: Budget {
            initial: Some(budget(&column.world)),
            worst: 0.0,
        },
        drag_at_removal: None,
    };
    let _ = column.run(&mut observer);
    let w = &column.world;
    let before = observer.drag_at_removal.expect("the collapse started");
    assert!(before > 0.0, "the preparation ran with drag");
    assert_eq!(w.dissipated.drag, before, "no drag work after the walls' removal");
    assert_eq!((w.settings().drag, w.settings().rotational_drag), (0.0, 0.0));
    let dissipated = w.dissipated.total();
    let worst = observer.budget.worst;
    eprintln!("collapse without drag: worst closure {worst:.3e} of {dissipated:.3e} dissipated");
    measured(
        "collapse_without_drag_dissipates_nothing_by_drag",
        "closure (of the energy dissipated)",
        worst / dissipated,
        2e-2,
    );
    assert!(worst < 2e-2 * dissipated, "closure {worst} of {dissipated}");
}

/// Drag changed at a phase's start gives the grains the coefficients they
/// get when built with that drag: settling at α = 2 set by the material or
/// by `preparation.drag`, then collapsing at α = 1 either way, gives the
/// same trajectory bit for bit (discs and rods).
#[test]
fn drag_set_per_phase_equals_drag_built_in() {
    let rods =
        "seed = 3\n[column]\ngrains = 60\ndiscs_per_grain = 3\nhalf_width = 4.0\n[preparation]\nduration = 2.0\n";
    for base in [SCENE, rods] {
        let run = |sets: &[&str]| {
            let mut overrides: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            overrides.push("collapse.duration=1".into());
            let scene = Scene::parse(base, "drag", &overrides).unwrap();
            let mut column = Column::new(scene).unwrap();
            column.run(&mut sim::run::column::Silent).unwrap();
            let g = &column.world.grains;
            (g.x.clone(), g.y.clone(), g.theta.clone(), g.omega.clone())
        };
        let built = run(&["material.drag=2", "collapse.drag=1"]);
        let set = run(&["preparation.drag=2"]);
        assert!(built == set, "trajectories differ");
        // And the drag does matter here: the same without the change differs.
        assert!(run(&["material.drag=2"]) != set);
    }
}
