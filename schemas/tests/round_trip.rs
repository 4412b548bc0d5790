//! Writes synthetic frames through the writer and reads every field back.

use schemas::*;

fn statics(grains: usize, nl: usize) -> StaticData {
    let n = grains * nl;
    StaticData {
        discs_per_grain: nl as u32,
        radius: (0..n).map(|k| 0.25 + 0.001 * k as f64).collect(),
        disc_mass: (0..n).map(|k| 0.5 + 0.01 * k as f64).collect(),
        grain: (0..n).map(|k| (k / nl) as u32).collect(),
        body_offset: (0..n)
            .map(|k| 0.6 * ((k % nl) as f64 - (nl as f64 - 1.0) / 2.0))
            .collect(),
        grain_mass: (0..grains).map(|g| 1.0 + g as f64).collect(),
        grain_inertia: (0..grains).map(|g| 0.1 + g as f64).collect(),
        walls: vec![
            WallInfo {
                name: "floor".into(),
                normal: [0.0, 1.0],
                offset: 0.0,
            },
            WallInfo {
                name: "left wall".into(),
                normal: [1.0, 0.0],
                offset: -4.0,
            },
        ],
    }
}

fn frame(st: &StaticData, k: usize, contacts: bool) -> Frame {
    let (n, g) = (st.discs(), st.grains());
    let v = |len: usize, salt: f64| {
        (0..len)
            .map(|i| (i as f64 + salt) * 0.37 + k as f64)
            .collect::<Vec<_>>()
    };
    let nc = 3 + k;
    Frame {
        step: 100 * k as u64,
        time: 0.5 * k as f64 - 1.0,
        phase: u8::from(k > 1),
        disc_position: v(2 * n, 0.1),
        disc_velocity: v(2 * n, 0.2),
        grain_position: v(2 * g, 0.3),
        grain_velocity: v(2 * g, 0.4),
        grain_orientation: v(g, 0.5),
        grain_angular_velocity: v(g, 0.6),
        grain_force: v(2 * g, 0.7),
        grain_torque: v(g, 0.8),
        walls_active: vec![1, u8::from(k < 2)],
        observables: Observables {
            kinetic_translation: 1.0 + k as f64,
            kinetic_rotation: 0.1,
            potential_gravity: -3.0,
            potential_elastic: 0.01,
            dissipated_damping: 0.2 * k as f64,
            dissipated_friction: 0.3 * k as f64,
            dissipated_drag: 0.4 * k as f64,
            dissipated_wall_removal: 0.0,
            contacts: nc as u64,
        },
        contacts: contacts.then(|| Contacts {
            pair: (0..nc).map(|i| [i as u32, (i + 1) as u32]).collect(),
            normal_force: v(nc, 1.0),
            tangential_force: v(nc, 2.0),
            overlap: v(nc, 3.0),
            tangential_spring: v(nc, 4.0),
            sliding: (0..nc).map(|i| (i % 2) as u8).collect(),
        }),
        wall_contacts: contacts.then(|| WallContacts {
            disc: vec![0, 1],
            wall: vec![0, 1],
            normal_force: vec![1.0, 2.0],
            tangential_force: vec![0.5, -0.5],
            overlap: vec![1e-3, 2e-3],
            tangential_spring: vec![1e-4, -1e-4],
            sliding: vec![0, 1],
        }),
    }
}

fn provenance() -> Provenance {
    Provenance {
        scene_toml: "seed = 1\n[column]\ngrains = 4\n".into(),
        scene_name: "test".into(),
        seed: 1,
        program: "sim".into(),
        program_version: "0.1.0".into(),
        created: now_rfc3339(),
        law: "wca".into(),
        half_width: 4.0,
        dt: 1e-4,
        prepared_from: None,
    }
}

fn round_trip(grains: usize, nl: usize) {
    let dir = std::env::temp_dir().join(format!("schemas-rt-{}-{grains}-{nl}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.h5");
    let st = statics(grains, nl);
    let mut w = Writer::create(&path, &st, &provenance(), WriteOptions::default()).unwrap();
    let mut frames: Vec<Frame> = (0..4).map(|k| frame(&st, k, k != 1)).collect();
    if nl == 1 {
        // One disc per grain: the grain's centre and velocity are its disc's.
        for f in &mut frames {
            f.grain_position = f.disc_position.clone();
            f.grain_velocity = f.disc_velocity.clone();
        }
    }
    for f in &frames {
        w.append(f).unwrap();
    }
    w.write_checkpoint("prepared", &frames[2]).unwrap();
    let summary = RunSummary {
        initial_height: Some(3.5),
        aspect_ratio: Some(0.875),
        preparation_stop: Some("at rest".into()),
        collapse_stop: Some("at rest".into()),
        runout: Some(9.0),
        final_height: Some(1.5),
        wall_seconds: Some(2.0),
    };
    w.write_summary(&summary).unwrap();
    w.finish(&Status::Completed).unwrap();

    let r = Recording::open(&path).unwrap();
    assert_eq!(r.statics, st);
    assert_eq!(r.provenance, provenance());
    assert_eq!(r.status, Status::Completed);
    assert_eq!(r.summary, summary);
    assert_eq!(r.frames(), 4);
    for (k, f) in frames.iter().enumerate() {
        assert_eq!(&r.frame(k, true).unwrap(), f, "frame {k}");
    }
    assert_eq!(r.checkpoint("prepared").unwrap(), frames[2]);
    let obs = r.observables().unwrap();
    assert_eq!(obs[3], frames[3].observables);
    // Frame 1 recorded no contacts: asking for them names the setting.
    let e = r.contacts(1).unwrap_err().to_string();
    assert!(e.contains("record.preparation.contacts"), "{e}");
    assert!(r.frame(9, false).unwrap_err().to_string().contains("has 4 frames"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn discs_round_trip_exactly() {
    round_trip(6, 1);
}

#[test]
fn rods_round_trip_exactly() {
    round_trip(4, 3);
}
