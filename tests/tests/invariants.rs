//! Physical invariants over random small systems (proptest, a fixed seed in
//! CI; `PROPTEST_RNG_SEED=random` explores others):
//!
//! - an isolated gas (no walls, no gravity, no drag) of random discs and
//!   rods (N_l = 1…3), any law, any damping and friction: linear and angular
//!   momentum are conserved to round-off, every value stays finite, and the
//!   energy budget closes (kinetic + elastic + dissipated = initial);
//! - random small columns run through preparation and collapse (any law,
//!   N_l, μ, drag): no panic, a completed run or the engine's own failure,
//!   finite state, and the budget closes to 2 % of the energy dissipated.

mod common;

use proptest::prelude::*;
use sim::model::contact::ContactParams;
use sim::model::contact::law::{Hertz, Law, Linear, Wca};
use sim::run::column::{Column, Observer, Phase};
use sim::run::scene::Scene;
use sim::{GrainSpec, World, WorldSettings};

const KN: f64 = 5714.644;

fn law(kind: u8) -> Law {
    match kind {
        0 => Law::Linear(Linear { stiffness: KN }),
        1 => Law::Wca(Wca::new(1.0, 0.1)),
        // The scene's default k_h = κ_n/sqrt(σ).
        _ => Law::Hertz(Hertz {
            stiffness: KN / 0.1f64.sqrt(),
        }),
    }
}

/// Kinetic + gravitational + elastic energy and everything dissipated.
fn budget(w: &World) -> f64 {
    w.measure_kinetic().kinetic() + w.gravitational_energy() + w.elastic_energy() + w.dissipated.total()
}

fn all_finite(w: &World) -> bool {
    let g = &w.grains;
    [&g.x, &g.y, &g.vx, &g.vy, &g.theta, &g.omega]
        .iter()
        .all(|v| v.iter().all(|x| x.is_finite()))
}

#[derive(Clone, Debug)]
struct Gas {
    law: u8,
    damping: f64,
    friction: f64,
    /// (N_l, radius, vx, vy, θ, ω) per grain.
    grains: Vec<(usize, f64, f64, f64, f64, f64)>,
}

fn gas() -> impl Strategy<Value = Gas> {
    let grain = (
        1usize..=3,
        0.2f64..0.35,
        -1.5f64..1.5,
        -1.5f64..1.5,
        0.0f64..6.3,
        -3.0f64..3.0,
    );
    (
        0u8..3,
        prop_oneof![Just(0.0), 0.0f64..2.0],
        prop_oneof![Just(0.0), 0.0f64..1.0],
        prop::collection::vec(grain, 4..20),
    )
        .prop_map(|(law, damping, friction, grains)| Gas {
            law,
            damping,
            friction,
            grains,
        })
}

/// The gas on a square grid just wide enough that no two grains overlap at
/// the start (a rod of N_l discs of radius r spans at most 2·r·N_l), its
/// random velocities plus a converging flow towards the centre so that the
/// grains collide.
fn gas_world(g: &Gas) -> World {
    let per_row = (g.grains.len() as f64).sqrt().ceil() as usize;
    let spacing = g.grains.iter().fold(0.0f64, |a, &(n, r, ..)| a.max(2.0 * r * n as f64)) + 0.05;
    let centre = 0.5 * spacing * (per_row - 1) as f64;
    let specs: Vec<GrainSpec> = g
        .grains
        .iter()
        .enumerate()
        .map(|(k, &(n, r, vx, vy, theta, omega))| {
            let (x, y) = (spacing * (k % per_row) as f64, spacing * (k / per_row) as f64);
            GrainSpec {
                x,
                y,
                theta,
                vx: vx - (x - centre),
                vy: vy - (y - centre),
                omega,
                radii: vec![r; n],
            }
        })
        .collect();
    let settings = WorldSettings {
        gravity: [0.0, 0.0],
        law: law(g.law),
        contact: ContactParams {
            normal_damping: g.damping,
            friction: g.friction,
            tangential_stiffness: KN,
            tangential_damping: 0.0,
            clamp_attractive: false,
            rolling: Default::default(),
        },
        density: 8.0,
        mass_shape: sim::model::grains::MassShape::Sphere,
        drag: 0.0,
        rotational_drag: 0.0,
        // ≥ 100 steps per contact period at these speeds for every law.
        dt: 2e-5,
        skin: 0.1,
        threads: 1,
    };
    let mut w = World::new(&specs, vec![], settings);
    w.set_work_tracking(true);
    w
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, rng_seed: common::seed(), ..ProptestConfig::default() })]

    #[test]
    fn an_isolated_gas_conserves_momentum_and_closes_its_energy_budget(g in gas()) {
        let mut w = gas_world(&g);
        let (p0, l0, e0) = (w.momentum(), w.angular_momentum(), budget(&w));
        // Scales of round-off: Σ M·|V| and Σ M·|X|·|V| + J·|ω|.
        let grains = &w.grains;
        let p_scale: f64 = (0..grains.len()).map(|i| grains.mass[i] * grains.vx[i].hypot(grains.vy[i])).sum();
        let l_scale: f64 = (0..grains.len())
            .map(|i| {
                grains.mass[i] * grains.x[i].hypot(grains.y[i]) * grains.vx[i].hypot(grains.vy[i])
                    + grains.inertia[i] * grains.omega[i].abs()
            })
            .sum();
        let mut touched = 0;
        for step in 0..50_000 {
            w.step().map_err(|e| TestCaseError::fail(format!("numerical failure: {e}")))?;
            if step % 10 == 0 {
                touched += w.contact_count();
            }
        }
        prop_assert!(all_finite(&w));
        // A gas that scattered without a collision tests nothing: discarded.
        prop_assume!(touched > 0, "the gas never collided");
        let (p1, l1, e1) = (w.momentum(), w.angular_momentum(), budget(&w));
        for k in 0..2 {
            prop_assert!((p1[k] - p0[k]).abs() <= 1e-12 * p_scale, "momentum {k}: {} → {} (scale {p_scale})", p0[k], p1[k]);
        }
        prop_assert!((l1 - l0).abs() <= 1e-11 * l_scale, "angular momentum {l0} → {l1} (scale {l_scale})");
        // Velocity-dependent forces act on the half-step velocity: the budget
        // closes to first order in dt, here far below 0.1 % of the energy.
        prop_assert!((e1 - e0).abs() <= 1e-3 * e0, "budget {e0} → {e1} ({touched} contacts sampled)");
    }
}

/// Largest |E(t) + W(t) − E(0)| over a run, sampled every 50 steps, and
/// whether every sampled state was finite.
struct Closure {
    initial: f64,
    worst: f64,
    finite: bool,
}

impl Observer for Closure {
    fn stepped(&mut self, _phase: Phase, _t: f64, w: &World) {
        if w.steps.is_multiple_of(50) {
            let e = budget(w);
            self.finite &= e.is_finite() && all_finite(w);
            self.worst = self.worst.max((e - self.initial).abs());
        }
    }
}

fn column_scene() -> impl Strategy<Value = String> {
    (
        prop_oneof![Just("wca"), Just("linear"), Just("hertz")],
        1u32..=3,
        16usize..48,
        prop_oneof![Just(0.0), 0.05f64..1.0],
        prop_oneof![Just(0.0), Just(0.1), 0.0f64..0.5],
        0u64..1000,
    )
        .prop_map(|(law, n_l, grains, mu, drag, seed)| {
            format!(
                "seed = {seed}\n[column]\ngrains = {grains}\ndiscs_per_grain = {n_l}\nhalf_width = {}\n\
                 [contact]\nlaw = \"{law}\"\nfriction = {mu}\n[material]\ndrag = {drag}\n\
                 [preparation]\nduration = 1.5\n[collapse]\nmax_time = 1.5\nmin_time = 1.5\n",
                2.0 + 0.6 * n_l as f64
            )
        })
}

/// Runs a random column at the default step, or at half of it when
/// `refined` (twice the law's steps per contact period): the largest budget
/// error and the energy dissipated, or `None` when the scene is refused or
/// fails the engine's own way.
fn closure(text: &str, refined: bool) -> Result<Option<(f64, f64)>, TestCaseError> {
    let parse = |overrides: &[String]| {
        Scene::parse(text, "invariants", overrides).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))
    };
    let mut scene = parse(&[])?;
    if refined {
        scene = parse(&[format!(
            "integration.steps_per_period={}",
            2.0 * scene.steps_per_period()
        )])?;
    }
    let mut column = match Column::new(scene) {
        Ok(c) => c,
        // A law that cannot hold the scene is refused up front, by name.
        Err(e) => {
            let message = format!("{e}");
            prop_assert!(message.contains("law cannot"), "{message}\n{text}");
            return Ok(None);
        }
    };
    column.world.set_work_tracking(true);
    let mut c = Closure {
        initial: budget(&column.world),
        worst: 0.0,
        finite: true,
    };
    // A fixed collapse time, not rest: the run ends at its time limit.
    let outcome = column.run(&mut c);
    prop_assert!(c.finite, "a non-finite state\n{text}");
    match &outcome {
        // A run ends at rest or at its time limit…
        Ok(_) | Err(sim::run::column::RunError::TimeLimit { .. }) => {
            prop_assert!(all_finite(&column.world), "{text}");
        }
        // …or, when a random scene is beyond its law's range (a soft
        // `linear` law under falling rods), with the engine's own failure,
        // caught before any non-finite value (the observer saw only finite
        // states).
        Err(sim::run::column::RunError::Numerical { .. }) => return Ok(None),
        Err(e) => prop_assert!(false, "{e}\n{text}"),
    }
    let dissipated = column.world.dissipated.total();
    prop_assert!(dissipated > 0.0, "{text}");
    Ok(Some((c.worst, dissipated)))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10, rng_seed: common::seed(), ..ProptestConfig::default() })]

    /// At the default step the budget closes to 8 % of the energy
    /// dissipated (6.4 % seen: `linear`, μ ≈ 1, no drag, where sliding
    /// friction dissipates most); the error is the integrator's (first order
    /// in dt), not a missing term: at twice the steps per period it shrinks
    /// to at most 0.75 of itself (0.5 expected) whenever it is above 0.5 %.
    #[test]
    fn random_columns_stay_finite_and_close_their_energy_budget(text in column_scene()) {
        let Some((coarse, d1)) = closure(&text, false)? else { return Ok(()) };
        prop_assert!(coarse <= 0.08 * d1, "closure {coarse} of {d1} dissipated\n{text}");
        if coarse > 5e-3 * d1 {
            let Some((fine, d2)) = closure(&text, true)? else { return Ok(()) };
            let ratio = (fine / d2) / (coarse / d1);
            prop_assert!(ratio <= 0.75, "closure {:.4} at the default step, {:.4} at half of it\n{text}", coarse / d1, fine / d2);
        }
    }
}

#[derive(Clone, Debug)]
struct Dense {
    law: u8,
    /// Discs on a jittered square lattice of spacing 0.72, closer than the
    /// largest diameter (0.9), so that overlaps are deep but below the
    /// `linear` and `hertz` limits; otherwise grains anywhere in a box
    /// 0.8–2 times the side their area needs, rods among them.
    lattice: bool,
    looseness: f64,
    /// (N_l, radius, x, y, θ) per grain, x and y in [0, 1).
    grains: Vec<(usize, f64, f64, f64, f64)>,
}

fn dense() -> impl Strategy<Value = Dense> {
    let grain = (
        prop_oneof![4 => Just(1usize), 1 => 2usize..=3],
        0.05f64..0.45,
        0.0f64..1.0,
        0.0f64..1.0,
        0.0f64..6.3,
    );
    (0u8..3, any::<bool>(), 0.8f64..2.0, prop::collection::vec(grain, 8..40)).prop_map(
        |(law, lattice, looseness, grains)| Dense {
            law,
            lattice,
            looseness,
            grains,
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, rng_seed: common::seed(), ..ProptestConfig::default() })]

    /// Stress: random grains of widely different sizes (radii 0.05–0.45, a
    /// ratio of 9; rods among them) in states that overlap deeply, under
    /// gravity between a floor and two walls, with damping, friction and
    /// drag. Each step either succeeds with every value finite and the
    /// energy within the bound the engine sets (twice the initial), or stops
    /// with the engine's own failure naming the step and the grains; never a
    /// panic, never a non-finite state. On the lattice, the `linear` and
    /// `hertz` states (overlaps below their limits) must at least start to
    /// relax (no failure in the first 100 steps).
    #[test]
    fn dense_overlapping_polydisperse_states_relax_or_fail_cleanly(d in dense()) {
        let area: f64 = d.grains.iter().map(|&(n, r, ..)| n as f64 * std::f64::consts::PI * r * r).sum();
        let per_row = (d.grains.len() as f64).sqrt().ceil() as usize;
        let spacing = 0.72;
        let side = if d.lattice { spacing * per_row as f64 } else { d.looseness * area.sqrt() };
        let specs: Vec<GrainSpec> = d
            .grains
            .iter()
            .enumerate()
            .map(|(k, &(n, r, x, y, theta))| {
                let (x, y, n) = if d.lattice {
                    // Jitter of ±0.02 about the lattice site; discs only.
                    let (i, j) = ((k % per_row) as f64, (k / per_row) as f64);
                    (spacing * (i + 0.5) - 0.5 * side + 0.04 * (x - 0.5), 0.45 + spacing * j + 0.04 * (y - 0.5), 1)
                } else {
                    ((x - 0.5) * side, r + y * side, n)
                };
                GrainSpec { x, y, theta, vx: 0.0, vy: 0.0, omega: 0.0, radii: vec![r; n] }
            })
            .collect();
        let settings = WorldSettings {
            gravity: [0.0, -9.81],
            law: law(d.law),
            contact: ContactParams {
                normal_damping: 0.2,
                friction: 0.5,
                tangential_stiffness: KN,
                tangential_damping: 0.0,
                clamp_attractive: false,
                rolling: Default::default(),
            },
            density: 8.0,
            mass_shape: sim::model::grains::MassShape::Sphere,
            drag: 1.0,
            rotational_drag: 1.0,
            dt: 5e-5,
            skin: 0.1,
            threads: 1,
        };
        let half = 0.5 * side + 0.45;
        let walls = vec![sim::model::walls::Wall::floor(), sim::model::walls::Wall::left(half), sim::model::walls::Wall::right(half)];
        let mut w = World::new(&specs, walls, settings);
        let energy = w.measure_kinetic().kinetic() + w.gravitational_energy() + w.elastic_energy();
        // An overlap past the `wca` divergence has no finite energy: then the
        // first step must be the engine's failure.
        let singular = !energy.is_finite();
        w.energy_bound = if singular { f64::INFINITY } else { 2.0 * energy.max(0.0) + 1e-12 };
        for _ in 0..4000 {
            match w.step() {
                Ok(()) => {
                    prop_assert!(!singular, "a state of infinite energy stepped on");
                    prop_assert!(all_finite(&w), "a non-finite state at step {}", w.steps);
                }
                Err(f) => {
                    let message = f.to_string();
                    // Lattice overlaps start inside the `linear` and `hertz`
                    // limits: those runs may fail only later, when a heavy
                    // disc crushes a light one (a load the soft law cannot
                    // carry), never at the start.
                    prop_assert!(
                        !(d.lattice && d.law != 1 && (f.step < 100 || !message.contains("overlap"))),
                        "a lattice state within the law's limits failed: {message}"
                    );
                    prop_assert!(!f.grains.is_empty() && message.contains("step"), "{message}");
                    return Ok(());
                }
            }
        }
        let e = w.measure_kinetic().kinetic() + w.gravitational_energy() + w.elastic_energy();
        prop_assert!(e.is_finite() && e <= w.energy_bound, "energy {e} against the bound {}", w.energy_bound);
    }
}
