//! Helpers shared by the verification tests.
#![allow(dead_code)]

use sim::model::contact::ContactParams;
use sim::model::contact::law::{Law, Linear, Wca};
use sim::model::walls::Wall;
use sim::{GrainSpec, World, WorldSettings};

pub const DENSITY: f64 = 8.0;

/// Settings with the given law, damping, friction, no drag and no gravity.
pub fn settings(law: Law, damping: f64, friction: f64, dt: f64) -> WorldSettings {
    WorldSettings {
        gravity: [0.0, 0.0],
        law,
        contact: ContactParams {
            normal_damping: damping,
            friction,
            tangential_stiffness: 5714.644,
            tangential_damping: 0.0,
            clamp_attractive: false,
            rolling: Default::default(),
        },
        density: DENSITY,
        mass_shape: sim::model::grains::MassShape::Sphere,
        drag: 0.0,
        rotational_drag: 0.0,
        dt,
        skin: 0.1,
        threads: 1,
    }
}

pub fn linear() -> Law {
    Law::Linear(Linear { stiffness: 5714.644 })
}

pub fn wca() -> Law {
    Law::Wca(Wca::new(1.0, 0.1))
}

pub fn world(specs: &[GrainSpec], walls: Vec<Wall>, s: WorldSettings) -> World {
    World::new(specs, walls, s)
}

pub fn disc(x: f64, y: f64, r: f64, vx: f64, vy: f64) -> GrainSpec {
    GrainSpec {
        vx,
        vy,
        ..GrainSpec::disc(x, y, r)
    }
}

pub fn total_energy(w: &World) -> f64 {
    w.measure_kinetic().kinetic() + w.gravitational_energy() + w.elastic_energy()
}

/// Prints a verification test's measured error beside its tolerance, as
/// `verification: TEST | QUANTITY | error E | tolerance T` (docs/VERIFICATION.md
/// quotes these; `cargo test --release -- --nocapture` shows them).
pub fn measured(test: &str, quantity: &str, error: f64, tolerance: f64) {
    println!("verification: {test} | {quantity} | error {error:.2e} | tolerance {tolerance:.0e}");
}
