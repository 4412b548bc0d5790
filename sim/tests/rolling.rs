//! Rolling resistance against analytic values: a disc rolling without slip
//! on the floor under the constant torque decelerates at (5/7)·μ_r·g (masses
//! and inertias of spheres, J = (2/5)·m·r²) and stops at v0²/(2a); under
//! EPSD a disc on an incline stays at rest for tan θ < μ_r and rolls down at
//! (5/7)·g·(sin θ − μ_r·cos θ) above; the energy goes to the rolling term of
//! the budget; a scene without rolling resistance is untouched by it.

mod common;
use common::{DENSITY, measured};

use sim::model::contact::law::{Law, Linear};
use sim::model::contact::{ContactParams, RollingModel, RollingParams, rolling};
use sim::model::walls::Wall;
use sim::run::column::Column;
use sim::run::scene::Scene;
use sim::{GrainSpec, World, WorldSettings};

const G: f64 = 9.81;

fn world(rolling: RollingParams, v0: f64, radius: f64) -> World {
    tilted_world(rolling, v0, radius, 0.0)
}

/// A disc on the floor under gravity tilted by `slope` (rad): the floor is
/// an incline of that angle, x down the slope.
fn tilted_world(rolling: RollingParams, v0: f64, radius: f64, slope: f64) -> World {
    let stiffness = 5714.644;
    let settings = WorldSettings {
        gravity: [G * slope.sin(), -G * slope.cos()],
        law: Law::Linear(Linear { stiffness }),
        contact: ContactParams {
            normal_damping: 0.5,
            friction: 0.5,
            tangential_stiffness: stiffness,
            tangential_damping: 0.0,
            clamp_attractive: false,
            rolling,
        },
        density: DENSITY,
        mass_shape: sim::model::grains::MassShape::Sphere,
        drag: 0.0,
        rotational_drag: 0.0,
        dt: 1e-4,
        skin: 0.1,
        threads: 1,
    };
    let mass = 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3) * DENSITY;
    // At its resting overlap m·g·cos θ/κ_n, rolling without slip: ω = −v/r.
    let spec = GrainSpec {
        vx: v0,
        omega: -v0 / radius,
        ..GrainSpec::disc(0.0, radius - mass * G * slope.cos() / stiffness, radius)
    };
    World::new(&[spec], vec![Wall::floor()], settings)
}

/// The constant torque on a rolling disc: v(t) falls at (5/7)·μ_r·g (slope
/// fitted over the middle of the deceleration, 0.2 %) and the disc stops
/// (v first ≤ 0) after v0²/(2a) (1 %); the kinetic energy lost is in the
/// rolling term (1 %), friction and damping taking almost none (rolling
/// without slip).
#[test]
fn constant_torque_stops_a_rolling_disc_at_the_analytic_distance() {
    let (mu_r, v0, radius) = (0.1, 1.0, 0.3);
    let rolling = RollingParams {
        model: RollingModel::Constant,
        friction: mu_r,
        ..RollingParams::default()
    };
    let mut w = world(rolling, v0, radius);
    w.set_work_tracking(true);
    let a = 5.0 / 7.0 * mu_r * G;
    let stop_time = v0 / a;
    let (x0, e0) = (w.grains.x[0], w.measure_kinetic().kinetic());
    let mut samples = Vec::new();
    let mut stopped = None;
    while w.time < 2.0 * stop_time {
        w.step().unwrap();
        let t = w.time;
        if t > 0.2 * stop_time && t < 0.8 * stop_time {
            samples.push((t, w.grains.vx[0]));
        }
        if stopped.is_none() && w.grains.vx[0] <= 0.0 {
            stopped = Some((t, w.grains.x[0] - x0, e0 - w.measure_kinetic().kinetic(), w.dissipated));
        }
    }
    let (t_stop, distance, lost, d) = stopped.expect("the disc stops");
    let n = samples.len() as f64;
    let (mt, mv) = samples
        .iter()
        .fold((0.0, 0.0), |(a, b), &(t, v)| (a + t / n, b + v / n));
    let slope = samples.iter().map(|&(t, v)| (t - mt) * (v - mv)).sum::<f64>()
        / samples.iter().map(|&(t, _)| (t - mt) * (t - mt)).sum::<f64>();
    let expected_distance = v0 * v0 / (2.0 * a);
    eprintln!(
        "deceleration {:.5} (analytic {a:.5}), stopped at t = {t_stop:.4} (analytic {stop_time:.4}) after \
         {distance:.5} (analytic {expected_distance:.5}); kinetic energy lost {lost:.4e}, rolling {:.4e}, \
         friction {:.3e}, damping {:.3e}",
        -slope, d.rolling, d.friction, d.normal_damping
    );
    let slope_error = (-slope - a).abs() / a;
    let distance_error = (distance - expected_distance).abs() / expected_distance;
    measured(
        "constant_torque_stops_a_rolling_disc_at_the_analytic_distance",
        "stopping distance against v0²/(2a)",
        distance_error,
        1e-2,
    );
    assert!(slope_error < 2e-3, "deceleration {} against {a}", -slope);
    assert!(distance_error < 1e-2, "distance {distance} against {expected_distance}");
    assert!(
        (d.rolling - lost).abs() < 1e-2 * lost,
        "rolling work {} against {lost}",
        d.rolling
    );
}

/// μ_r = 0 with the model on is the model off: the same trajectory to the
/// bit (the torque is zero and adds nothing), rolling on forever.
#[test]
fn zero_rolling_friction_is_no_rolling_resistance() {
    let off = RollingParams::default();
    let zero = RollingParams {
        model: RollingModel::Constant,
        friction: 0.0,
        ..RollingParams::default()
    };
    let (mut a, mut b) = (world(off, 1.0, 0.3), world(zero, 1.0, 0.3));
    for _ in 0..5000 {
        a.step().unwrap();
        b.step().unwrap();
    }
    let state = |w: &World| [w.grains.x[0], w.grains.y[0], w.grains.vx[0], w.grains.omega[0]].map(f64::to_bits);
    assert_eq!(state(&a), state(&b));
    assert!(
        a.grains.vx[0] > 0.99,
        "without rolling resistance the disc keeps rolling"
    );
}

/// A collapse with the constant rolling torque keeps its energy budget to
/// 1 % of the energy dissipated over its first three time units (seen:
/// 0.82 %, against 0.5 % without rolling resistance), the rolling term
/// taking part of it. Near rest the constant torque reverses every step
/// (the model's chatter) and −M_r·ω½·dt counts about cap²·dt/J a contact
/// and time unit that the grains never lose: over a whole run to rest the
/// closure is looser (1.9 % on data/scenes/small.toml, μ_r = 0.1).
#[test]
fn budget_closes_with_rolling_resistance() {
    let text = "seed = 3\n[column]\ngrains = 120\nhalf_width = 4.0\n[preparation]\nduration = 3.0\n\
                [collapse]\nmin_time = 3\nmax_time = 3\n[contact.rolling]\nmodel = \"constant\"\nfriction = 0.1\n";
    let scene = Scene::parse(text, "rolling", &[]).unwrap();
    let mut column = Column::new(scene).unwrap();
    column.world.set_work_tracking(true);
    let budget = |w: &World| {
        w.measure_kinetic().kinetic() + w.gravitational_energy() + w.elastic_energy() + w.dissipated.total()
    };
    struct Worst<F: Fn(&World) -> f64> {
        e0: f64,
        worst: f64,
        budget: F,
    }
    impl<F: Fn(&World) -> f64> sim::run::column::Observer for Worst<F> {
        fn stepped(&mut self, _: sim::run::column::Phase, _: f64, w: &World) {
            if w.steps.is_multiple_of(50) {
                self.worst = self.worst.max(((self.budget)(w) - self.e0).abs());
            }
        }
    }
    let mut o = Worst {
        e0: budget(&column.world),
        worst: 0.0,
        budget,
    };
    let _ = column.run(&mut o);
    let d = column.world.dissipated;
    eprintln!("closure {:.3e} of {:.3e} dissipated ({d:?})", o.worst, d.total());
    assert!(d.rolling > 0.0 && d.rolling < d.total());
    assert!(o.worst < 1e-2 * d.total(), "closure {} against {}", o.worst, d.total());
}

/// EPSD with the default constants (K_r = 2.25·κ_n·μ_r², η_r = 0.3).
fn epsd(mu_r: f64) -> RollingParams {
    RollingParams {
        model: RollingModel::Epsd,
        friction: mu_r,
        stiffness: rolling::default_stiffness(5714.644, mu_r),
        damping: rolling::DEFAULT_DAMPING_RATIO,
        ..RollingParams::default()
    }
}

/// Under EPSD a disc let go at rest on an incline of tan θ = 0.08 < μ_r =
/// 0.1 (static friction μ = 0.5 holds it from sliding) turns until its
/// rolling spring carries m·g·sin θ·r, then stays: over its last 3 time
/// units it moves less than 1e-9 r (seen: below 1e-12) and keeps its
/// energy budget to 1e-9 of m·g·r; at tan θ = 0.12 it rolls down at
/// (5/7)·g·(sin θ − μ_r·cos θ), with the lever of the contact point (1 %;
/// seen: 0.07 %).
#[test]
fn epsd_holds_a_disc_on_an_incline_below_tan_theta_equal_mu_r() {
    let (mu_r, radius) = (0.1, 0.3);
    let run = |tan: f64| {
        let slope = f64::atan(tan);
        let mut w = tilted_world(epsd(mu_r), 0.0, radius, slope);
        w.set_work_tracking(true);
        let budget = |w: &World| {
            w.measure_kinetic().kinetic() + w.gravitational_energy() + w.elastic_energy() + w.dissipated.total()
        };
        let mut track = Vec::new();
        while w.time < 12.0 {
            w.step().unwrap();
            if w.steps.is_multiple_of(100) {
                track.push((w.time, w.grains.x[0], w.grains.vx[0], budget(&w)));
            }
        }
        (w, track)
    };
    let mass = 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3) * DENSITY;
    let (held, track) = run(0.08);
    let late: Vec<_> = track.iter().filter(|p| p.0 > 9.0).collect();
    let travel = late.iter().map(|p| (p.1 - late[0].1).abs()).fold(0.0, f64::max);
    let drift = late.iter().map(|p| (p.3 - late[0].3).abs()).fold(0.0, f64::max);
    let (_, walls) = held.contact_records();
    let (torque, spring) = (walls.rolling_torque[0], walls.rolling_spring[0]);
    eprintln!(
        "tan θ = 0.08: rolling torque {torque:.5e}, spring {spring:.4e} rad (turned {:.4e}), travel over the last \
         3 T {travel:.3e}, budget drift {drift:.3e}",
        held.grains.theta[0]
    );
    // The spring carries the load: M_r = m·g·sin θ·r (1 %: the lever is
    // r − δ/2) = −k_r·θ_r at rest; the first swing overshot the cap, so the
    // disc turned further than the spring holds.
    let kr = epsd(mu_r).stiffness * radius * radius;
    let slope = f64::atan(0.08);
    let load = mass * G * slope.sin() * radius;
    assert!(
        (torque - load).abs() < 1e-2 * load,
        "rolling torque {torque} against {load}"
    );
    assert!(
        (-kr * spring - torque).abs() < 1e-9 * load,
        "spring {spring} against the torque {torque}"
    );
    assert!(travel < 1e-9 * radius, "travel {travel}");
    assert!(drift < 1e-9 * mass * G * radius, "budget drift {drift}");
    let (_, track) = run(0.12);
    let slope = f64::atan(0.12);
    // Friction acts at a = r − δ/2 from the centre (δ = m·g·cos θ/κ_n), so
    // rolling without slip is v = a·|ω| and the cap's lever r/a enters:
    // m·(1 + J/(m·a²))·dv/dt = m·g·(sin θ − μ_r·(r/a)·cos θ), 2.6 ‰ of a
    // difference of two nearly equal terms (1.3 % of the result here).
    let lever = radius - 0.5 * mass * G * slope.cos() / 5714.644;
    let ratio = radius / lever;
    let a = G * (slope.sin() - mu_r * ratio * slope.cos()) / (1.0 + 0.4 * ratio * ratio);
    let fit: Vec<_> = track.iter().filter(|p| p.0 > 1.0 && p.0 < 4.0).collect();
    let n = fit.len() as f64;
    let (mt, mv) = fit.iter().fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.2 / n));
    let slope_fit = fit.iter().map(|p| (p.0 - mt) * (p.2 - mv)).sum::<f64>()
        / fit.iter().map(|p| (p.0 - mt) * (p.0 - mt)).sum::<f64>();
    eprintln!("tan θ = 0.12: acceleration {slope_fit:.5} (analytic {a:.5})");
    measured(
        "epsd_holds_a_disc_on_an_incline_below_tan_theta_equal_mu_r",
        "acceleration above tan θ = μ_r against (5/7)·g·(sin θ − μ_r·cos θ), with the lever",
        (slope_fit - a).abs() / a,
        1e-2,
    );
    assert!((slope_fit - a).abs() < 1e-2 * a, "acceleration {slope_fit} against {a}");
}
