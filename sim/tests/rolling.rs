//! Rolling resistance against analytic values: a disc rolling without slip
//! on the floor under the constant torque decelerates at (5/7)·μ_r·g (masses
//! and inertias of spheres, J = (2/5)·m·r²) and stops at v0²/(2a); its
//! energy goes to the rolling term of the budget; a scene without rolling
//! resistance is untouched by it.

mod common;
use common::{DENSITY, measured};

use sim::model::contact::law::{Law, Linear};
use sim::model::contact::{ContactParams, RollingModel, RollingParams};
use sim::model::walls::Wall;
use sim::run::column::Column;
use sim::run::scene::Scene;
use sim::{GrainSpec, World, WorldSettings};

const G: f64 = 9.81;

fn world(rolling: RollingParams, v0: f64, radius: f64) -> World {
    let stiffness = 5714.644;
    let settings = WorldSettings {
        gravity: [0.0, -G],
        law: Law::Linear(Linear { stiffness }),
        contact: ContactParams {
            normal_damping: 0.5,
            friction: 0.5,
            tangential_stiffness: stiffness,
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
    // At its resting overlap m·g/κ_n, rolling without slip: ω = −v/r.
    let spec = GrainSpec {
        vx: v0,
        omega: -v0 / radius,
        ..GrainSpec::disc(0.0, radius - mass * G / stiffness, radius)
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
