//! Synthetic static data, frames and provenance for the schemas tests.
#![allow(dead_code)]

use schemas::*;

pub fn statics(grains: usize, nl: usize) -> StaticData {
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

pub fn frame(st: &StaticData, k: usize, contacts: bool) -> Frame {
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
            dissipated_rolling: 0.05 * k as f64,
            dissipated_tangential_damping: 0.025 * k as f64,
            dissipated_sleep: 0.0125 * k as f64,
            contacts: nc as u64,
            sleeping: 3 * k as u64,
            wake_events: 2 * k as u64,
        },
        contacts: contacts.then(|| Contacts {
            pair: (0..nc).map(|i| [i as u32, (i + 1) as u32]).collect(),
            normal_force: v(nc, 1.0),
            tangential_force: v(nc, 2.0),
            overlap: v(nc, 3.0),
            tangential_spring: v(nc, 4.0),
            sliding: (0..nc).map(|i| (i % 2) as u8).collect(),
            rolling_torque: Vec::new(),
            rolling_spring: Vec::new(),
        }),
        wall_contacts: contacts.then(|| WallContacts {
            disc: vec![0, 1],
            wall: vec![0, 1],
            normal_force: vec![1.0, 2.0],
            tangential_force: vec![0.5, -0.5],
            overlap: vec![1e-3, 2e-3],
            tangential_spring: vec![1e-4, -1e-4],
            sliding: vec![0, 1],
            rolling_torque: Vec::new(),
            rolling_spring: Vec::new(),
        }),
    }
}

pub fn provenance() -> Provenance {
    Provenance {
        scene_toml: "seed = 1\n[column]\ngrains = 4\n".into(),
        scene_name: "test".into(),
        seed: 1,
        program: "sim".into(),
        program_version: "0.1.0".into(),
        created: "2026-12-14T00:00:00Z".into(),
        law: "wca".into(),
        half_width: 4.0,
        dt: 1e-4,
        placement_height: 12.5,
        prepared_from: None,
        origin: Origin {
            commit: "0123456789abcdef0123456789abcdef01234567".into(),
            tree: "dirty".into(),
            profile: "release, opt-level 3".into(),
            vector_path: "avx2".into(),
            target_features: "avx,avx2,sse2".into(),
            host_cpu: "Test CPU".into(),
            threads: 2,
            command_line: "sim run 'a b.toml'".into(),
        },
    }
}

/// A completed three-frame recording of four discs (contacts in the last
/// frame only) in a folder of its own, named by `tag`.
pub fn recorded(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("schemas-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.h5");
    let st = statics(4, 1);
    let opts = WriteOptions {
        sidecars: false,
        ..WriteOptions::default()
    };
    let mut w = Writer::create(&path, &st, &provenance(), opts).unwrap();
    for k in 0..3 {
        let mut f = frame(&st, k, k == 2);
        f.grain_position = f.disc_position.clone();
        f.grain_velocity = f.disc_velocity.clone();
        w.append(&f).unwrap();
    }
    w.finish(&Status::Completed).unwrap();
    path
}
