//! Rods as rigid bodies through the shared force loop (MODEL.md §2, §4).

mod common;
use common::*;

use sim::GrainSpec;
use sim::model::rng::Rng;
use sim::model::walls::Wall;
use sim::run::placement;

/// Single-disc grains routed through the rod path (derived disc states,
/// reduction to grains) give exactly the disc engine's results.
#[test]
fn single_discs_through_the_rod_path_equal_the_disc_engine_bit_for_bit() {
    let mut rng = Rng::new(4);
    let radii: Vec<Vec<f64>> = (0..150).map(|_| vec![rng.range(0.25, 0.35)]).collect();
    let placed = placement::place(
        &mut rng,
        &radii,
        4.0,
        0.4,
        (DENSITY, sim::model::grains::MassShape::Sphere),
    );
    let mut s = settings(wca(), 0.5, 0.5, 1e-4);
    s.gravity = [0.0, -9.81];
    s.drag = 1.0;
    s.rotational_drag = 1.0;
    let walls = || vec![Wall::floor(), Wall::left(4.0), Wall::right(4.0)];
    let mut discs = world(&placed.grains, walls(), s);
    let mut rods = world(&placed.grains, walls(), s);
    rods.set_rod_path(true);
    assert!(rods.rod_path() && !discs.rod_path());
    for step in 0..20_000 {
        discs.step().unwrap();
        rods.step().unwrap();
        if step == 10_000 {
            discs.remove_wall("left wall");
            rods.remove_wall("left wall");
        }
    }
    let g = (&discs.grains, &rods.grains);
    assert!(discs.contact_count() > 100, "the test must exercise contacts");
    for (a, b) in [
        (&g.0.x, &g.1.x),
        (&g.0.y, &g.1.y),
        (&g.0.vx, &g.1.vx),
        (&g.0.omega, &g.1.omega),
        (&g.0.theta, &g.1.theta),
    ] {
        assert!(a.iter().zip(b.iter()).all(|(p, q)| p == q), "paths differ");
    }
}

/// A free rod (no force, no drag) translates and spins uniformly: X = X0 + V·t
/// and θ = θ0 + ω·t to round-off, and its discs keep their spacing.
#[test]
fn free_rod_moves_and_spins_uniformly() {
    let spec = GrainSpec {
        x: 1.0,
        y: 2.0,
        theta: 0.3,
        vx: 0.7,
        vy: -0.2,
        omega: 2.5,
        radii: vec![0.3, 0.25, 0.35, 0.28, 0.32],
    };
    let dt = 1e-3;
    let mut w = world(std::slice::from_ref(&spec), vec![], settings(linear(), 0.0, 0.0, dt));
    let n = 10_000;
    for _ in 0..n {
        w.step().unwrap();
    }
    let t = n as f64 * dt;
    let g = &w.grains;
    // Round-off of 10^4 additions: n·ε·|value| ≈ 10^4 · 2.2e-16 · 25 ≈ 6e-11.
    assert!((g.x[0] - (1.0 + 0.7 * t)).abs() < 1e-10);
    assert!((g.y[0] - (2.0 - 0.2 * t)).abs() < 1e-10);
    assert!((g.theta[0] - (0.3 + 2.5 * t)).abs() < 1e-10);
    assert_eq!(
        (g.vx[0], g.vy[0], g.omega[0]),
        (0.7, -0.2, 2.5),
        "f = {:?}",
        (g.fx[0], g.fy[0], g.torque[0])
    );
    let (x, y) = w.disc_positions();
    for k in 0..4 {
        let spacing = (x[k + 1] - x[k]).hypot(y[k + 1] - y[k]);
        let expected = spec.radii[k] + spec.radii[k + 1];
        assert!(
            (spacing / expected - 1.0).abs() < 1e-12,
            "spacing {k}: {spacing} vs {expected}"
        );
    }
}

/// With drag only, a rod's V and ω decay by the scheme's factor per step
/// (1 − c)/(1 + c), c = α_g·dt/2M with α_g = N_l·α, and with
/// α_g,r = α·Σ(1 + b_k²) for rotation (MODEL.md §4); to 1e-12.
#[test]
fn rod_drag_follows_the_model_coefficients() {
    let r = 0.3;
    let spec = GrainSpec {
        vx: 1.0,
        omega: 1.0,
        radii: vec![r; 5],
        ..GrainSpec::disc(0.0, 0.0, r)
    };
    let dt = 1e-3;
    let mut s = settings(linear(), 0.0, 0.0, dt);
    s.drag = 1.0;
    s.rotational_drag = 1.0;
    let mut w = world(&[spec], vec![], s);
    let body = sim::model::grains::Body::new(&[r; 5], DENSITY);
    let ct = 5.0 * dt / (2.0 * body.mass);
    let cr = (5.0 + body.offsets.iter().map(|b| b * b).sum::<f64>()) * dt / (2.0 * body.inertia);
    let n = 500;
    for _ in 0..n {
        w.step().unwrap();
    }
    let vt = ((1.0 - ct) / (1.0 + ct)).powi(n);
    let wr = ((1.0 - cr) / (1.0 + cr)).powi(n);
    assert!(
        (w.grains.vx[0] / vt - 1.0).abs() < 1e-12,
        "V = {}, expected {vt}",
        w.grains.vx[0]
    );
    assert!(
        (w.grains.omega[0] / wr - 1.0).abs() < 1e-12,
        "ω = {}, expected {wr}",
        w.grains.omega[0]
    );
}

/// Over a small rod collapse (preparation and 2 time units after wall
/// removal), every rod keeps its disc spacings r_k + r_{k+1} and its discs
/// on one line to 1e-12 relative.
#[test]
fn rods_stay_rigid_through_a_collapse() {
    use sim::run::column::{Column, Silent};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/small-rods.toml");
    let over = [
        "contact.law=linear",
        "preparation.duration=3.0",
        "collapse.max_time=2.0",
        "run.threads=1",
    ];
    let scene = sim::run::scene::Scene::load(&path, &over.map(String::from)).unwrap();
    let mut column = Column::new(scene).unwrap();
    // The collapse ends at its time limit by construction.
    assert!(matches!(
        column.run(&mut Silent),
        Err(sim::run::column::RunError::TimeLimit { .. })
    ));
    let w = &column.world;
    let (x, y) = w.disc_positions();
    let mut worst: f64 = 0.0;
    for g in 0..w.grains.len() {
        let discs = w.grains.discs_of(g);
        let (ux, uy) = (w.grains.theta[g].cos(), w.grains.theta[g].sin());
        for k in discs.start..discs.end - 1 {
            let spacing = (x[k + 1] - x[k]).hypot(y[k + 1] - y[k]);
            let expected = w.discs.radius[k] + w.discs.radius[k + 1];
            worst = worst.max((spacing / expected - 1.0).abs());
            // Distance of disc k from the grain's axis, relative to its spacing.
            let off_axis = ((x[k] - w.grains.x[g]) * uy - (y[k] - w.grains.y[g]) * ux).abs();
            worst = worst.max(off_axis / expected);
        }
    }
    eprintln!("largest relative deviation from rigidity: {worst:.3e}");
    measured(
        "rods_stay_rigid_through_a_collapse",
        "disc spacing and collinearity",
        worst,
        1e-12,
    );
    assert!(worst < 1e-12, "largest deviation {worst}");
    assert!(w.contact_count() > 100);
}

fn rod(x: f64, y: f64, theta: f64) -> GrainSpec {
    GrainSpec {
        theta,
        radii: vec![0.3; 5],
        ..GrainSpec::disc(x, y, 0.3)
    }
}

fn rod_settings() -> sim::WorldSettings {
    let mut s = settings(linear(), 0.5, 0.5, 1e-4);
    s.gravity = [0.0, -9.81];
    s.drag = 1.0;
    s.rotational_drag = 1.0;
    s
}

/// A rod dropped flat lands without turning (|ω| stays at round-off); one
/// dropped tilted by 0.3 rad picks up rotation when its low end strikes.
#[test]
fn tilted_rod_picks_up_rotation_flat_rod_does_not() {
    let mut flat = world(&[rod(0.0, 1.5, 0.0)], vec![Wall::floor()], rod_settings());
    let mut tilted = world(&[rod(0.0, 1.5, 0.3)], vec![Wall::floor()], rod_settings());
    let (mut flat_spin, mut tilted_spin): (f64, f64) = (0.0, 0.0);
    for _ in 0..10_000 {
        flat.step().unwrap();
        tilted.step().unwrap();
        flat_spin = flat_spin.max(flat.grains.omega[0].abs());
        tilted_spin = tilted_spin.max(tilted.grains.omega[0].abs());
    }
    assert!(flat_spin < 1e-9, "flat rod spun at {flat_spin}");
    assert!(tilted_spin > 1.0, "tilted rod reached only |ω| = {tilted_spin}");
}

/// A rod lying on the floor at its static overlap (each disc carrying its
/// own weight, δ = m·g/κ_n) stays at rest: over 10^5 steps its centre moves
/// less than 1e-9 and its orientation less than 1e-9 rad.
#[test]
fn rod_lying_on_the_floor_does_not_creep() {
    let overlap = sim::model::grains::disc_mass(0.3, DENSITY) * 9.81 / 5714.644;
    let mut w = world(&[rod(0.0, 0.3 - overlap, 0.0)], vec![Wall::floor()], rod_settings());
    let (x0, y0, t0) = (w.grains.x[0], w.grains.y[0], w.grains.theta[0]);
    for _ in 0..100_000 {
        w.step().unwrap();
    }
    let g = &w.grains;
    assert!(
        (g.x[0] - x0).abs() < 1e-9 && (g.y[0] - y0).abs() < 1e-9,
        "moved by ({}, {})",
        g.x[0] - x0,
        g.y[0] - y0
    );
    assert!((g.theta[0] - t0).abs() < 1e-9, "turned by {}", g.theta[0] - t0);
}

/// Two frictionless, undamped rods colliding off-centre (no gravity, no
/// drag): linear momentum and angular momentum about the origin are kept to
/// round-off (the force pair acts at one contact point), and kinetic energy
/// after separation equals the energy before to 1e-5 (the velocity-Verlet
/// error at 800 steps per contact period).
#[test]
fn colliding_rods_conserve_momentum_angular_momentum_and_energy() {
    let moving = GrainSpec {
        vx: 1.0,
        ..rod(0.0, 0.0, 0.0)
    };
    // Vertical rod ahead, its centre 0.5 above the line of approach.
    let target = rod(3.2, 0.5, std::f64::consts::FRAC_PI_2);
    let mut w = world(&[moving, target], vec![], settings(linear(), 0.0, 0.0, 1e-4));
    let (p0, l0, e0) = (w.momentum(), w.angular_momentum(), total_energy(&w));
    let mut touched = false;
    for _ in 0..40_000 {
        w.step().unwrap();
        touched |= w.contact_count() > 0;
    }
    assert!(touched && w.contact_count() == 0, "the rods must collide and separate");
    assert!(
        w.grains.omega[1].abs() > 0.1,
        "an off-centre hit spins the target (ω = {})",
        w.grains.omega[1]
    );
    let (p1, l1, e1) = (w.momentum(), w.angular_momentum(), total_energy(&w));
    let m = w.grains.mass[0];
    assert!(
        (p1[0] - p0[0]).abs() < 1e-13 * m && (p1[1] - p0[1]).abs() < 1e-13 * m,
        "{p0:?} → {p1:?}"
    );
    assert!((l1 - l0).abs() < 1e-12 * m, "angular momentum {l0} → {l1}");
    let test = "colliding_rods_conserve_momentum_angular_momentum_and_energy";
    measured(test, "energy", ((e1 - e0) / e0).abs(), 1e-5);
    measured(test, "angular momentum (of M)", (l1 - l0).abs() / m, 1e-12);
    assert!(((e1 - e0) / e0).abs() < 1e-5, "energy {e0} → {e1}");
}

/// A rod lying along an incline of angle φ (gravity tilted) cannot roll:
/// it sticks for tan φ < μ and slides above with acceleration
/// g·(sin φ − μ·cos φ) (1 %). Sticking means no creep: without tangential
/// damping the springs keep oscillating about the static deflection
/// ξ_s = M·g·sin φ/(N_l·κ_t), so the rod stays within 2·ξ_s of where it was.
#[test]
fn rod_on_incline_sticks_below_tan_mu_and_slides_above() {
    let mu = 0.4;
    let g = 9.81;
    for (phi, slides) in [(0.3f64.atan(), false), (0.6f64.atan(), true)] {
        let mut s = settings(linear(), 5.0, mu, 1e-4);
        s.gravity = [g * phi.sin(), -g * phi.cos()];
        let overlap = sim::model::grains::disc_mass(0.3, DENSITY) * g * phi.cos() / 5714.644;
        let mut w = world(&[rod(0.0, 0.3 - overlap, 0.0)], vec![Wall::floor()], s);
        for _ in 0..2000 {
            w.step().unwrap();
        }
        let (x0, v0, t0) = (w.grains.x[0], w.grains.vx[0], w.time);
        for _ in 0..10_000 {
            w.step().unwrap();
        }
        let dt = w.time - t0;
        if slides {
            // Mean acceleration from the displacement: x − x0 = v0·Δt + a·Δt²/2.
            let a = 2.0 * (w.grains.x[0] - x0 - v0 * dt) / (dt * dt);
            let expected = g * (phi.sin() - mu * phi.cos());
            measured(
                "rod_on_incline_sticks_below_tan_mu_and_slides_above",
                "sliding acceleration g·(sin φ − μ·cos φ)",
                (a / expected - 1.0).abs(),
                0.01,
            );
            assert!(
                (a / expected - 1.0).abs() < 0.01,
                "φ = {phi}: a = {a}, expected {expected}"
            );
        } else {
            let static_deflection = w.grains.mass[0] * g * phi.sin() / (5.0 * 5714.644);
            let moved = (w.grains.x[0] - x0).abs();
            assert!(
                moved <= 2.0 * static_deflection,
                "φ = {phi}: a sticking rod moved {moved} (ξ_s = {static_deflection})"
            );
        }
        // Friction below the centre of mass tilts the load between the discs a
        // little, but nothing rolls: |ω|·r stays far below the speed.
        let (omega, v) = (w.grains.omega[0], w.grains.vx[0]);
        assert!(
            omega.abs() * 0.3 < 1e-3 * v.abs().max(1.0),
            "φ = {phi}: ω = {omega} at speed {v}"
        );
    }
}
