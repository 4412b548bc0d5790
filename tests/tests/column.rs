//! The column scene end to end through the library: a small column
//! prepares, collapses and comes to rest; a seed names one result; thread
//! counts do not change results; a failing scene is caught.

use std::path::Path;

use sim::model::failure::FailureKind;
use sim::run::column::{Column, RunError, Silent};
use sim::run::scene::Scene;

fn small(overrides: &[&str]) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/small.toml");
    let mut all: Vec<String> = vec![
        "column.grains=120".into(),
        "column.half_width=3.0".into(),
        "contact.law=linear".into(),
    ];
    all.extend(overrides.iter().map(|s| s.to_string()));
    Scene::load(&path, &all).unwrap()
}

fn run_in_pool(scene: Scene, threads: usize) -> (sim::run::column::Outcome, Vec<f64>) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut c = Column::new(scene).unwrap();
        let o = c.run(&mut Silent).unwrap();
        let (x, y) = c.world.disc_positions();
        (o, x.iter().chain(y).copied().collect())
    })
}

/// The column settles, spreads and rests: runout beyond R0, final height
/// below H0, every disc above the floor (overlap < 0.1 d) and no disc lost.
#[test]
fn small_column_prepares_collapses_and_rests() {
    let (o, xy) = run_in_pool(small(&["run.threads=1"]), 1);
    assert_eq!(o.grains, 120);
    assert!(o.aspect_ratio > 1.0 && o.aspect_ratio < 5.0, "a = {}", o.aspect_ratio);
    assert!(o.runout > 1.5 * o.half_width, "R∞/R0 = {}", o.runout / o.half_width);
    assert!(
        o.final_height < 0.8 * o.initial_height,
        "H∞/H0 = {}",
        o.final_height / o.initial_height
    );
    let n = xy.len() / 2;
    assert!(xy[n..].iter().all(|&y| y > 0.25 - 0.06), "a disc sank into the floor");
    assert!(xy.iter().all(|v| v.is_finite()));
}

/// Same seed, same result (bit for bit); another seed, another column;
/// one thread and two threads give identical results.
#[test]
fn determinism_for_a_seed_and_across_thread_counts() {
    let short = ["collapse.max_time=400", "preparation.duration=3.0"];
    let (a, xa) = run_in_pool(small(&[&short[..], &["run.threads=1"]].concat()), 1);
    let (b, xb) = run_in_pool(small(&[&short[..], &["run.threads=1"]].concat()), 1);
    assert_eq!(xa, xb, "two runs of one seed differ");
    assert_eq!(a.steps, b.steps);
    let (c, xc) = run_in_pool(small(&[&short[..], &["run.threads=2"]].concat()), 2);
    assert_eq!(xa, xc, "one thread and two threads differ");
    assert_eq!(a.steps, c.steps);
    let (_, xd) = run_in_pool(small(&[&short[..], &["seed=2", "run.threads=1"]].concat()), 1);
    assert_ne!(xa, xd);
}

/// A column of five force blocks (640 discs, 128 a block), short phases,
/// on `threads` threads.
fn five_blocks(threads: usize) -> Scene {
    small(&[
        "column.grains=640",
        "column.half_width=8.0",
        "preparation.duration=2.0",
        "collapse.duration=3.0",
        &format!("run.threads={threads}"),
    ])
}

/// [`five_blocks`] on one, two and three threads: every share boundary has
/// pairs reaching across it (each computed by both threads), and the
/// results are the same bit for bit.
#[test]
fn shares_of_several_blocks_give_the_one_thread_result() {
    let scene = five_blocks;
    let (a, xa) = run_in_pool(scene(1), 1);
    for threads in [2, 3] {
        let (b, xb) = run_in_pool(scene(threads), threads);
        assert_eq!(xa, xb, "one thread and {threads} differ");
        assert_eq!(a.steps, b.steps);
    }
}

/// Switches the world's passes to one thread for 37 steps out of every 74,
/// as the recorder does while its writer catches up.
struct Toggling(u64);

impl sim::run::column::Observer for Toggling {
    fn stepped(&mut self, _phase: sim::run::column::Phase, _t: f64, world: &sim::World) {
        self.0 += 1;
        world.alone().set(self.0 % 74 < 37);
    }
}

/// Passes run on one thread now and then (the recorder's [`sim::par::Alone`])
/// give the same bits as the team all along and as one thread.
#[test]
fn passes_run_alone_now_and_then_give_the_same_result() {
    let scene = five_blocks;
    let (a, xa) = run_in_pool(scene(1), 1);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let (b, xb, toggles) = pool.install(|| {
        let mut c = Column::new(scene(2)).unwrap();
        let mut toggling = Toggling(0);
        let o = c.run(&mut toggling).unwrap();
        let (x, y) = c.world.disc_positions();
        (o, x.iter().chain(y).copied().collect::<Vec<_>>(), toggling.0 / 37)
    });
    assert!(toggles > 10, "{toggles} switches");
    assert_eq!(xa, xb, "passes alone now and then changed the result");
    assert_eq!(a.steps, b.steps);
}

/// A time step 40 times too large is caught as a numerical failure, with
/// the step, time, grains and cause in the message; nothing non-finite is
/// returned as a result.
#[test]
fn huge_time_step_is_caught_with_a_clear_message() {
    for law in ["linear", "wca"] {
        let scene = small(&[&format!("contact.law={law}"), "integration.dt=0.02", "run.threads=1"]);
        let mut c = Column::new(scene).unwrap();
        match c.run(&mut Silent) {
            Err(RunError::Numerical { failure, .. }) => {
                let msg = failure.to_string();
                assert!(msg.contains("numerical failure at step"), "{msg}");
                assert!(msg.contains("grains involved"), "{msg}");
                assert!(msg.contains("time step"), "{msg}");
                assert!(!failure.grains.is_empty());
                assert!(matches!(
                    failure.kind,
                    FailureKind::Overlap { .. } | FailureKind::NonFinite | FailureKind::EnergyBlowUp { .. }
                ));
            }
            other => panic!("{law}: expected a numerical failure, got {:?}", other.map(|o| o.runout)),
        }
    }
}

/// A fixed collapse duration ends a completed run at that time (the first
/// step at or past it), however far from rest the grains are, and says why.
#[test]
fn fixed_collapse_duration_ends_the_run_there() {
    let (o, _) = run_in_pool(small(&["collapse.duration=0.5", "run.threads=1"]), 1);
    assert_eq!(o.collapse.reason, sim::run::column::StopReason::Duration);
    assert!(
        o.collapse.duration >= 0.5 && o.collapse.duration < 0.5 + 1.001 * o.dt,
        "ended at t = {}",
        o.collapse.duration
    );
    assert_eq!(o.collapse.steps, (0.5 / o.dt).ceil() as u64);
}

/// The neighbour-list skin changes how often the list is rebuilt and how
/// many non-touching pairs it carries (they add exact zeros), never the
/// trajectory: two skins give the same bits.
#[test]
fn the_skin_changes_speed_not_results() {
    let short = ["collapse.duration=2.0", "preparation.duration=2.0", "run.threads=1"];
    let (a, xa) = run_in_pool(small(&[&short[..], &["integration.skin=0.05"]].concat()), 1);
    let (b, xb) = run_in_pool(small(&[&short[..], &["integration.skin=0.3"]].concat()), 1);
    assert_eq!(xa, xb, "skins 0.05 and 0.3 give different trajectories");
    assert!(
        a.neighbour_builds > 2 * b.neighbour_builds,
        "{} vs {} builds",
        a.neighbour_builds,
        b.neighbour_builds
    );
}

/// Rolling resistance on: discs over five blocks and
/// a rod column give the one-thread result on two and three threads, and
/// the resistance changes the deposit (it is applied, to rods too), for
/// the constant torque and for EPSD.
#[test]
fn rolling_resistance_keeps_results_across_thread_counts_for_discs_and_rods() {
    for model in ["constant", "epsd"] {
        let rolling = [
            format!("contact.rolling.model=\"{model}\""),
            "contact.rolling.friction=0.2".to_string(),
        ];
        let discs = |threads: usize| {
            let text = five_blocks(threads).to_toml();
            Scene::parse(&text, "rolling", &rolling).unwrap()
        };
        let rods = |threads: usize, on: bool| {
            let mut o = vec![
                "column.grains=150".to_string(),
                "column.discs_per_grain=3".to_string(),
                "column.half_width=6.0".to_string(),
                "preparation.duration=2.0".to_string(),
                "collapse.duration=3.0".to_string(),
                format!("run.threads={threads}"),
            ];
            if on {
                o.extend(rolling.iter().cloned());
            }
            small(&o.iter().map(String::as_str).collect::<Vec<_>>())
        };
        let (_, xa) = run_in_pool(discs(1), 1);
        let (_, ra) = run_in_pool(rods(1, true), 1);
        for threads in [2, 3] {
            let (_, xb) = run_in_pool(discs(threads), threads);
            assert_eq!(
                xa, xb,
                "discs with {model} rolling resistance: one thread and {threads} differ"
            );
            let (_, rb) = run_in_pool(rods(threads, true), threads);
            assert_eq!(
                ra, rb,
                "rods with {model} rolling resistance: one thread and {threads} differ"
            );
        }
        let (_, x_off) = run_in_pool(five_blocks(1), 1);
        let (_, r_off) = run_in_pool(rods(1, false), 1);
        assert_ne!(xa, x_off, "{model} rolling resistance changed nothing for discs");
        assert_ne!(ra, r_off, "{model} rolling resistance changed nothing for rods");
    }
}
