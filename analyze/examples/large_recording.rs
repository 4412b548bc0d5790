//! Writes a large synthetic recording for timing the analyzer: a column of
//! N discs (r = 0.3 on a square lattice of spacing 0.6, 100 per row) that
//! spreads as x = x0·s(t), y = y0/s(t), s = 1 + 2·(1 − e^(−t/5)), over
//! FRAMES collapse frames 0.1 apart, each with its contacts (lattice
//! neighbours) and floor contacts. Not physics: a file of the size and
//! shape of a real 10 000-disc run.
//!
//! cargo run --release -p analyze --example large_recording -- OUT.h5 [N [FRAMES [no-contacts]]]

use schemas::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let path = std::path::PathBuf::from(args.get(1).ok_or("usage: large_recording OUT.h5 [N [FRAMES]]")?);
    let n: usize = args.get(2).map_or(Ok(10_000), |s| s.parse())?;
    let frames: usize = args.get(3).map_or(Ok(1000), |s| s.parse())?;
    let with_contacts = args.get(4).is_none_or(|s| s != "no-contacts");
    let per_row = 100usize;
    let st = StaticData {
        discs_per_grain: 1,
        radius: vec![0.3; n],
        disc_mass: vec![0.9; n],
        grain: (0..n as u32).collect(),
        body_offset: vec![0.0; n],
        grain_mass: vec![0.9; n],
        grain_inertia: vec![0.04; n],
        walls: vec![WallInfo {
            name: "floor".into(),
            normal: [0.0, 1.0],
            offset: 0.0,
        }],
    };
    let lattice: Vec<(f64, f64)> = (0..n)
        .map(|i| (-29.7 + 0.6 * (i % per_row) as f64, 0.3 + 0.6 * (i / per_row) as f64))
        .collect();
    let mut pairs = Vec::new();
    for i in 0..n {
        if i % per_row + 1 < per_row && i + 1 < n {
            pairs.push([i as u32, i as u32 + 1]);
        }
        if i + per_row < n {
            pairs.push([i as u32, (i + per_row) as u32]);
        }
    }
    let floor: Vec<u32> = (0..per_row.min(n) as u32).collect();
    let prov = Provenance {
        scene_toml: format!("[column]\ngrains = {n}\nhalf_width = 30.0\n"),
        scene_name: "large synthetic".into(),
        half_width: 30.0,
        law: "wca".into(),
        dt: 1e-4,
        ..Provenance::default()
    };
    let start = std::time::Instant::now();
    let mut w = Writer::create(&path, &st, &prov, WriteOptions::default())?;
    for k in 0..frames {
        let t = 0.1 * k as f64;
        let (s, ds) = (1.0 + 2.0 * (1.0 - (-t / 5.0).exp()), 0.4 * (-t / 5.0).exp());
        let pos: Vec<f64> = lattice
            .iter()
            .flat_map(|&(x, y)| [x * s, 0.3 + (y - 0.3) / s])
            .collect();
        let vel: Vec<f64> = lattice
            .iter()
            .flat_map(|&(x, y)| [x * ds, -(y - 0.3) * ds / (s * s)])
            .collect();
        let m = pairs.len();
        let f = Frame {
            step: (t / 1e-4).round() as u64,
            time: t,
            phase: 1,
            disc_position: pos.clone(),
            disc_velocity: vel.clone(),
            grain_position: pos,
            grain_velocity: vel,
            grain_orientation: vec![0.0; n],
            grain_angular_velocity: vec![0.0; n],
            grain_force: vec![0.0; 2 * n],
            grain_torque: vec![0.0; n],
            walls_active: vec![1],
            observables: Observables {
                kinetic_translation: 0.5 * 0.9 * n as f64 * ds * ds,
                potential_gravity: 0.9 * 9.81 * n as f64 * 30.0 / s,
                ..Observables::default()
            },
            contacts: with_contacts.then(|| Contacts {
                pair: pairs.clone(),
                normal_force: vec![1.0; m],
                tangential_force: vec![0.1; m],
                overlap: vec![1e-3; m],
                tangential_spring: vec![0.0; m],
                sliding: vec![0; m],
                rolling_torque: Vec::new(),
                rolling_spring: Vec::new(),
            }),
            wall_contacts: with_contacts.then(|| WallContacts {
                disc: floor.clone(),
                wall: vec![0; floor.len()],
                normal_force: vec![1.0; floor.len()],
                tangential_force: vec![0.0; floor.len()],
                overlap: vec![1e-3; floor.len()],
                tangential_spring: vec![0.0; floor.len()],
                sliding: vec![0; floor.len()],
                rolling_torque: Vec::new(),
                rolling_spring: Vec::new(),
            }),
        };
        w.append(&f)?;
    }
    w.finish(&Status::Completed)?;
    eprintln!(
        "wrote {} ({n} discs, {frames} frames) in {:.1} s",
        path.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
