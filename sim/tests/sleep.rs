//! Sleeping grains (`integration.sleep`): a settled pile falls asleep and
//! stays where it was to the bit; a disc dropped on a sleeping pile wakes
//! the grains it reaches, without overlaps beyond the law's limit, and the
//! pile falls asleep again; sleep on with nobody asleep is the step without
//! sleep to the bit; results are the same at any thread count.

mod common;

use sim::engine::checksum;
use sim::engine::sleep::SleepParams;
use sim::model::walls::Wall;
use sim::run::column::{Column, Observer, Phase, Silent};
use sim::run::scene::Scene;
use sim::{GrainSpec, World};

fn budget(w: &World) -> f64 {
    w.measure_kinetic().kinetic() + w.gravitational_energy() + w.elastic_energy() + w.dissipated.total()
}

/// The column of scene text `scene` with `first` then `extra` settings,
/// its work tracked.
fn column(scene: &str, first: &str, extra: &[&str]) -> Column {
    let overrides: Vec<String> = std::iter::once(first)
        .chain(extra.iter().copied())
        .map(String::from)
        .collect();
    let mut column = Column::new(Scene::parse(scene, "sleep test", &overrides).unwrap()).unwrap();
    column.world.set_work_tracking(true);
    column
}

/// The 120-disc pile of the resting-pile test with sleep (thresholds 10⁻²:
/// it falls asleep within the preparation), and `extra` settings.
fn pile(extra: &[&str]) -> Column {
    let sleep = ["integration.sleep.speed=1e-2", "integration.sleep.angular_speed=1e-2"];
    let extra: Vec<&str> = sleep.iter().chain(extra).copied().collect();
    column(
        "seed = 3\n[column]\ngrains = 120\nhalf_width = 4.0\n",
        "integration.sleep.enabled=true",
        &extra,
    )
}

/// Watches a preparation: the first time every grain is asleep, the grain
/// state then, and whether anything moved or woke afterwards.
#[derive(Default)]
struct AllAsleep {
    grains: usize,
    /// Time every grain first slept, the state's checksum then, the budget then.
    first: Option<(f64, u64, f64)>,
    steps_after: u64,
    changed_after: bool,
    kinetic_after: f64,
    budget_change: f64,
    initial_budget: Option<f64>,
    /// |budget − initial| / dissipated at the last step of the preparation.
    closure: f64,
}

impl Observer for AllAsleep {
    fn stepped(&mut self, phase: Phase, t: f64, w: &World) {
        if phase != Phase::Preparation {
            return;
        }
        let b0 = *self.initial_budget.get_or_insert(budget(w));
        self.closure = (budget(w) - b0).abs() / w.dissipated.total().max(1e-300);
        let asleep = w.sleep_counts().asleep;
        match self.first {
            None if asleep == self.grains => self.first = Some((t, checksum::state(w), budget(w))),
            None => {}
            Some((_, sum, b)) => {
                self.steps_after += 1;
                self.changed_after |= checksum::state(w) != sum || asleep != self.grains;
                self.kinetic_after = self.kinetic_after.max(w.measure_kinetic().kinetic());
                self.budget_change = self.budget_change.max((budget(w) - b).abs());
            }
        }
    }
}

/// A settled pile between its walls falls asleep whole, and from then on
/// its state is the same to the bit (the checksum of every position and
/// velocity), its kinetic energy is exactly zero and its budget does not
/// change; over the whole settling, with the kinetic energy of the grains
/// that fell asleep counted as its own term, the budget closes as it does
/// without sleep (within 10⁻³ of the dissipated energy of the closure
/// without sleep, the integrator's).
#[test]
fn a_settled_pile_falls_asleep_and_stays_where_it_was_to_the_bit() {
    let settings = ["preparation.duration=12", "collapse.duration=1e-9"];
    let mut column = pile(&settings);
    let mut watch = AllAsleep {
        grains: column.world.grains.len(),
        ..Default::default()
    };
    column.run(&mut watch).unwrap();
    let mut without = AllAsleep::default();
    pile(&[settings[0], settings[1], "integration.sleep.enabled=false"])
        .run(&mut without)
        .unwrap();
    let (t, _, _) = watch.first.expect("every grain fell asleep within the preparation");
    let counts = column.world.sleep_counts();
    eprintln!(
        "all {} grains asleep at t = {t:.2}; {} steps after; falls {}, wakes {}; sleep term {:.3e} of {:.3e} dissipated; closure {:.2e} (without sleep {:.2e})",
        watch.grains,
        watch.steps_after,
        counts.fell,
        counts.woke,
        column.world.dissipated.sleep,
        column.world.dissipated.total(),
        watch.closure,
        without.closure
    );
    assert!(watch.steps_after > 10_000, "{} steps asleep", watch.steps_after);
    assert!(!watch.changed_after, "a sleeping pile moved or woke");
    assert_eq!(watch.kinetic_after, 0.0);
    assert_eq!(watch.budget_change, 0.0);
    assert!(column.world.dissipated.sleep > 0.0);
    assert!((watch.closure - without.closure).abs() < 1e-3);
}

/// The pile's sleep settings, in physical units.
fn params(column: &Column) -> SleepParams {
    let s = &column.scene.integration.sleep;
    s.params(column.scene.material.gravity, column.scene.material.diameter_mean)
        .expect("sleep enabled")
}

/// A settled pile's grains at rest, and a disc of mean size `height` above
/// the pile's top at its centre line, thrown up at `speed`; and the top.
fn pile_and_thrown_disc(column: &Column, height: f64, speed: f64) -> (Vec<GrainSpec>, usize, f64) {
    let g = &column.world.grains;
    let r = &column.world.discs.radius;
    let mut specs: Vec<GrainSpec> = (0..g.len()).map(|i| GrainSpec::disc(g.x[i], g.y[i], r[i])).collect();
    let top = (0..g.len()).map(|i| g.y[i] + r[i]).fold(f64::MIN, f64::max);
    specs.push(GrainSpec {
        vy: speed,
        ..GrainSpec::disc(0.05, top + height, 0.3)
    });
    let dropped = specs.len() - 1;
    (specs, dropped, top)
}

/// Deepest overlap of any listed pair as a fraction of the law's limit.
fn deepest_overlap(w: &World) -> f64 {
    let (x, y) = w.disc_positions();
    let r = &w.discs.radius;
    let law = w.settings().law;
    w.list()
        .pairs
        .iter()
        .map(|p| {
            let (i, j) = (p[0] as usize, p[1] as usize);
            let overlap = r[i] + r[j] - (x[i] - x[j]).hypot(y[i] - y[j]);
            overlap / law.overlap_limit(r[i], r[j])
        })
        .fold(0.0, f64::max)
}

/// What a drop on the pile did: the deepest overlap (fraction of the law's
/// limit), the grains awake at most after the impact, whether the pile was
/// asleep before it, and the time every grain slept again.
struct Drop {
    deepest: f64,
    most_awake: usize,
    asleep_before: bool,
    asleep_again: Option<f64>,
    dropped_rest: [f64; 2],
}

fn drop_on_pile(sleep: bool) -> Drop {
    let mut column = pile(&["preparation.duration=12", "collapse.duration=1e-9"]);
    column.run(&mut Silent).unwrap();
    // Thrown up at 20 from 5 above the top: back at the top after about
    // 4.3 time units, at 22 length units per time unit. The pile, rebuilt
    // without its contacts' springs, settles again and sleeps before that.
    let (specs, dropped, top) = pile_and_thrown_disc(&column, 5.0, 20.0);
    // The walls as in the preparation (the run removed them at its end).
    let walls: Vec<Wall> = column.world.walls.iter().map(|w| Wall { active: true, ..*w }).collect();
    let mut w = World::new(&specs, walls, *column.world.settings());
    w.set_work_tracking(true);
    w.set_sleep(sleep.then(|| params(&column)));
    let n = specs.len();
    let (mut deepest, mut most_awake, mut asleep_before, mut asleep_again) = (0.0f64, 0, false, None);
    let mut landed = false;
    // The dropped disc's internal number (renumbering moves it).
    let internal = |w: &World| {
        w.numbering()
            .grain_id
            .iter()
            .position(|&g| g as usize == dropped)
            .unwrap()
    };
    while w.time < 15.0 {
        w.step().unwrap();
        deepest = deepest.max(deepest_overlap(&w));
        let asleep = w.sleep_counts().asleep;
        landed |= w.grains.y[internal(&w)] - 0.3 < top + 0.05;
        if !landed {
            asleep_before |= asleep == n - 1;
        } else {
            most_awake = most_awake.max(n - asleep);
            if asleep == n && asleep_again.is_none() {
                asleep_again = Some(w.time);
            }
        }
    }
    let id = internal(&w);
    Drop {
        deepest,
        most_awake,
        asleep_before,
        asleep_again,
        dropped_rest: [w.grains.x[id], w.grains.y[id]],
    }
}

/// A disc thrown onto a sleeping pile lands at about 22 length units per
/// time unit: the grains it reaches wake (more than itself), the
/// overlaps stay below the law's limit and within 10 % of the deepest the
/// same drop makes on the pile without sleep, and the pile, disc included,
/// falls asleep again. The disc comes to rest where it does without
/// sleep, to a diameter (the pile's response is chaotic below that).
#[test]
fn a_disc_dropped_on_a_sleeping_pile_wakes_what_it_reaches_and_the_pile_sleeps_again() {
    let on = drop_on_pile(true);
    let off = drop_on_pile(false);
    eprintln!(
        "deepest overlap {:.3} (off {:.3}) of the limit; at most {} awake; asleep again at {:?}; disc at {:?} (off {:?})",
        on.deepest, off.deepest, on.most_awake, on.asleep_again, on.dropped_rest, off.dropped_rest
    );
    assert!(on.asleep_before, "the pile was asleep before the impact");
    assert!(on.most_awake > 5, "{} grains awake after the impact", on.most_awake);
    assert!(on.deepest < 1.0 && (on.deepest - off.deepest).abs() < 0.1 * off.deepest);
    assert!(on.asleep_again.is_some(), "the pile fell asleep again");
    let moved = (on.dropped_rest[0] - off.dropped_rest[0]).hypot(on.dropped_rest[1] - off.dropped_rest[1]);
    assert!(
        moved < 0.6,
        "the dropped disc rests {moved:.3} from where it does without sleep"
    );
}

/// The final grain state of a short collapse of the 200-grain demo column
/// (prepared to rest, collapsed for 3 time units) with `extra`.
fn short_collapse(extra: &[&str]) -> (u64, sim::engine::sleep::SleepCounts) {
    let mut column = column(
        "seed = 1\n[column]\ngrains = 200\nhalf_width = 5.0\n",
        "collapse.duration=3",
        extra,
    );
    column.run(&mut Silent).unwrap();
    (checksum::state(&column.world), column.world.sleep_counts())
}

/// Sleep on with a window longer than the run (nobody falls asleep) gives
/// the bits of the run without sleep: the masked kicks and the flags change
/// nothing while every grain is awake.
#[test]
fn sleep_with_nobody_asleep_is_the_step_without_sleep_to_the_bit() {
    let (off, _) = short_collapse(&[]);
    let (on, counts) = short_collapse(&["integration.sleep.enabled=true", "integration.sleep.window=1e6"]);
    assert_eq!(counts.fell, 0);
    assert_eq!(on, off);
}

/// With grains falling asleep and waking, the state after the collapse is
/// the same at 1, 2 and 3 threads, for discs and for rods.
#[test]
fn sleeping_grains_give_the_same_bits_at_any_thread_count() {
    for shape in ["column.discs_per_grain=1", "column.discs_per_grain=3"] {
        let run = |threads: &str| {
            short_collapse(&[
                "integration.sleep.enabled=true",
                "integration.sleep.speed=0.05",
                "integration.sleep.angular_speed=0.05",
                "integration.sleep.window=0.2",
                shape,
                threads,
            ])
        };
        let (one, counts) = run("run.threads=1");
        eprintln!(
            "{shape}: falls {}, wakes {}, asleep at the end {}",
            counts.fell, counts.woke, counts.asleep
        );
        assert!(counts.fell > 50 && counts.woke > 50, "{counts:?}");
        for threads in ["run.threads=2", "run.threads=3"] {
            let (sum, c) = run(threads);
            assert_eq!((sum, c), (one, counts), "{shape}, {threads}");
        }
    }
}
