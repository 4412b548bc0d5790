//! Helpers shared by the analyzer's test binaries.

use std::path::PathBuf;

use schemas::*;

/// A fresh folder for one test's files.
pub fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("analyze-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A deposit of 20 touching discs (r = 0.3) on the floor from x = −6 to
/// 5.4, a second layer over the middle ten, and a lone disc at x = 12.
pub fn synthetic() -> (StaticData, Frame) {
    let mut x: Vec<(f64, f64)> = (0..20).map(|k| (-6.0 + 0.6 * k as f64, 0.3)).collect();
    x.extend((0..10).map(|k| (-3.0 + 0.6 * k as f64, 0.8)));
    x.push((12.0, 0.3));
    let n = x.len();
    let st = StaticData {
        discs_per_grain: 1,
        radius: vec![0.3; n],
        disc_mass: vec![0.9; n],
        grain: (0..n as u32).collect(),
        body_offset: vec![0.0; n],
        grain_mass: vec![0.9; n],
        grain_inertia: vec![0.03; n],
        walls: vec![WallInfo {
            name: "floor".into(),
            normal: [0.0, 1.0],
            offset: 0.0,
        }],
    };
    let pos: Vec<f64> = x.iter().flat_map(|&(a, b)| [a, b]).collect();
    let f = Frame {
        step: 10,
        time: 5.0,
        phase: 1,
        disc_position: pos.clone(),
        disc_velocity: vec![0.0; 2 * n],
        grain_position: pos,
        grain_velocity: vec![0.0; 2 * n],
        grain_orientation: vec![0.0; n],
        grain_angular_velocity: vec![0.0; n],
        grain_force: vec![0.0; 2 * n],
        grain_torque: vec![0.0; n],
        walls_active: vec![1],
        observables: Observables::default(),
        contacts: None,
        wall_contacts: None,
    };
    (st, f)
}
