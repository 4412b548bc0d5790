//! Renumbering the grains by position changes the engine's internal order
//! only: the recorded state is the same to the bit right after it, and the
//! trajectory that follows differs only by the order of floating-point sums.

use std::collections::HashMap;
use std::path::Path;

use schemas::Frame;
use sim::World;
use sim::engine::snapshot::frame_of;
use sim::run::column::Column;
use sim::run::scene::Scene;

/// A column of `scene` a little way into its preparation: grains in
/// contact with each other and with the walls, springs loaded, velocities
/// not zero; renumbering switched off so that only the test renumbers.
fn settling(scene: &str, steps: usize) -> World {
    let overrides = ["run.threads=1".to_string()];
    let column = Column::new(Scene::load(Path::new(scene), &overrides).unwrap()).unwrap();
    let mut world = column.world;
    for _ in 0..steps {
        world.step().unwrap();
    }
    world
}

/// Each contact's record by its pair (or disc and wall), as bits.
fn contacts_by_pair(f: &Frame) -> HashMap<(u32, u32, u8), [u64; 5]> {
    let c = f.contacts.as_ref().unwrap();
    let w = f.wall_contacts.as_ref().unwrap();
    let mut out = HashMap::new();
    for k in 0..c.len() {
        let bits = [
            c.normal_force[k].to_bits(),
            c.tangential_force[k].to_bits(),
            c.overlap[k].to_bits(),
            c.tangential_spring[k].to_bits(),
            u64::from(c.sliding[k]),
        ];
        assert!(c.pair[k][0] < c.pair[k][1], "pair {:?} not ordered", c.pair[k]);
        assert!(out.insert((c.pair[k][0], c.pair[k][1], u8::MAX), bits).is_none());
    }
    for k in 0..w.len() {
        let bits = [
            w.normal_force[k].to_bits(),
            w.tangential_force[k].to_bits(),
            w.overlap[k].to_bits(),
            w.tangential_spring[k].to_bits(),
            u64::from(w.sliding[k]),
        ];
        assert!(out.insert((w.disc[k], u32::MAX, w.wall[k]), bits).is_none());
    }
    out
}

fn renumbering_keeps_the_state(scene: &str) {
    let before = settling(scene, 20_000);
    let mut after = before.clone();
    after.renumber();
    let ids = &after.numbering().grain_id;
    let moved = ids.iter().enumerate().filter(|&(k, &i)| i != k as u32).count();
    assert!(
        moved > ids.len() / 10,
        "only {moved} of {} grains renumbered",
        ids.len()
    );

    // The recorded state, in ids: the same bits.
    let (a, b) = (frame_of(&before, 0, 0.0, true), frame_of(&after, 0, 0.0, true));
    for (name, x, y) in [
        ("disc position", &a.disc_position, &b.disc_position),
        ("disc velocity", &a.disc_velocity, &b.disc_velocity),
        ("grain position", &a.grain_position, &b.grain_position),
        ("grain velocity", &a.grain_velocity, &b.grain_velocity),
        ("grain orientation", &a.grain_orientation, &b.grain_orientation),
        (
            "grain angular velocity",
            &a.grain_angular_velocity,
            &b.grain_angular_velocity,
        ),
        ("grain force", &a.grain_force, &b.grain_force),
        ("grain torque", &a.grain_torque, &b.grain_torque),
    ] {
        assert_eq!(x, y, "{name} changed by renumbering");
    }
    let contacts = contacts_by_pair(&a);
    assert!(contacts.len() > 100, "{} contacts", contacts.len());
    assert!(
        contacts.keys().any(|k| k.1 == u32::MAX),
        "no wall contact: the test must cover the wall springs"
    );
    assert_eq!(contacts, contacts_by_pair(&b), "contact records changed by renumbering");
    let (sa, sb) = (
        sim::run::recorder::static_data(&before),
        sim::run::recorder::static_data(&after),
    );
    assert_eq!(sa.radius, sb.radius);
    assert_eq!(sa.grain, sb.grain);
    assert_eq!(sa.body_offset, sb.body_offset);
    assert_eq!(sa.grain_mass, sb.grain_mass);
    assert_eq!(sa.grain_inertia, sb.grain_inertia);

    // The steps that follow sum in another order: the trajectories part by
    // rounding only. 400 steps of a settling pile amplify a last-bit
    // difference to far below 1e-9 of the column's size; a mass, spring or
    // coefficient left in the old order moves grains by a visible fraction
    // of the overlap (1e-3 and more).
    let (mut x, mut y) = (before, after);
    for _ in 0..400 {
        x.step().unwrap();
        y.step().unwrap();
    }
    let (a, b) = (frame_of(&x, 0, 0.0, false), frame_of(&y, 0, 0.0, false));
    let worst = a
        .grain_position
        .iter()
        .zip(&b.grain_position)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "positions part by {worst:e} after 400 steps");
    let (ea, eb) = (x.last.kinetic(), y.last.kinetic());
    assert!((ea - eb).abs() <= 1e-9 * ea, "kinetic energy {ea} vs {eb}");
}

#[test]
fn renumbering_discs_keeps_the_state_and_the_trajectory() {
    renumbering_keeps_the_state(concat!(env!("CARGO_MANIFEST_DIR"), "/../data/scenes/small.toml"));
}

#[test]
fn renumbering_rods_keeps_the_state_and_the_trajectory() {
    renumbering_keeps_the_state(concat!(env!("CARGO_MANIFEST_DIR"), "/../data/scenes/small-rods.toml"));
}
