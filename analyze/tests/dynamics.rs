//! Failure plane, detachment and rod orientation on synthetic files with
//! known answers, written through the `schemas` writer.

use std::path::{Path, PathBuf};

use analyze::motion::{RunScale, Thresholds};
use schemas::*;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("analyze-dyn-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A scene text the engine accepts (only g = 9.81 matters here).
const SCENE: &str = "[column]\ngrains = 10\nhalf_width = 2.0\n";

/// Static data of `n` discs of radius `r` in grains of `nl` discs.
fn statics(n: usize, r: f64, nl: u32) -> StaticData {
    let g = n / nl as usize;
    StaticData {
        discs_per_grain: nl,
        radius: vec![r; n],
        disc_mass: vec![1.0; n],
        grain: (0..n as u32).map(|i| i / nl).collect(),
        body_offset: (0..n).map(|i| (i % nl as usize) as f64 * 2.0 * r).collect(),
        grain_mass: vec![nl as f64; g],
        grain_inertia: vec![1.0; g],
        walls: vec![WallInfo {
            name: "floor".into(),
            normal: [0.0, 1.0],
            offset: 0.0,
        }],
    }
}

/// A frame of discs at `p` (interleaved) that are their own grains, or of
/// grains at `centres` with axes `theta` when given.
fn frame(time: f64, phase: u8, p: &[f64], grains: Option<(&[f64], &[f64])>) -> Frame {
    let (gp, th) = grains.unwrap_or((p, &[]));
    let g = gp.len() / 2;
    Frame {
        step: (time * 1000.0).round().max(0.0) as u64,
        time,
        phase,
        disc_position: p.to_vec(),
        disc_velocity: vec![0.0; p.len()],
        grain_position: gp.to_vec(),
        grain_velocity: vec![0.0; 2 * g],
        grain_orientation: if th.is_empty() { vec![0.0; g] } else { th.to_vec() },
        grain_angular_velocity: vec![0.0; g],
        grain_force: vec![0.0; 2 * g],
        grain_torque: vec![0.0; g],
        walls_active: vec![1],
        observables: Observables::default(),
        contacts: None,
        wall_contacts: None,
    }
}

fn write(path: &Path, st: &StaticData, frames: &[Frame]) {
    let prov = Provenance {
        scene_toml: SCENE.into(),
        half_width: 2.0,
        ..Provenance::default()
    };
    let mut w = Writer::create(path, st, &prov, WriteOptions::default()).unwrap();
    for f in frames {
        w.append(f).unwrap();
    }
    w.finish(&Status::Completed).unwrap();
}

#[test]
fn a_static_wedge_gives_its_failure_angle() {
    // Discs of r = 0.1 on a square lattice of spacing 0.2 over |x| < 10,
    // 0 < y < 10. Those with centre |x| ≤ b − y/tan θ (b = 8) stay; the
    // rest move 3 outward. The fitted plane must have angle θ within 1°.
    for theta in [40.0f64, 55.0, 70.0] {
        let t = theta.to_radians().tan();
        let mut start = Vec::new();
        let mut end = Vec::new();
        let (mut stays, mut rows) = (0, 0);
        for j in 0..50 {
            // A row holds static discs while the nearest lattice |x| = 0.1 stays.
            rows += (8.0 - (0.1 + 0.2 * j as f64) / t >= 0.1) as usize;
            for i in 0..100 {
                let (x, y) = (-9.9 + 0.2 * i as f64, 0.1 + 0.2 * j as f64);
                start.extend([x, y]);
                if x.abs() <= 8.0 - y / t {
                    end.extend([x, y]);
                    stays += 1;
                } else {
                    end.extend([x + 3.0 * x.signum(), y]);
                }
            }
        }
        let st = statics(5000, 0.1, 1);
        let d = dir(&format!("wedge{theta}"));
        let path = d.join("run.h5");
        write(&path, &st, &[frame(0.0, 1, &start, None), frame(1.0, 1, &end, None)]);
        let rec = Recording::open(&path).unwrap();
        let scale = RunScale::of(&rec).unwrap();
        assert!((scale.mean_diameter - 0.2).abs() < 1e-12 && scale.gravity == 9.81);
        let z = analyze::failure::static_zone(&rec, 1, scale, Thresholds::default(), 0.2).unwrap();
        assert_eq!(z.static_grains(), stays);
        assert!((z.static_area - stays as f64 * std::f64::consts::PI * 0.01).abs() < 1e-9);
        for side in [&z.left, &z.right] {
            let p = side.as_ref().expect("a plane on each side");
            assert_eq!(p.points.len(), rows, "one boundary point per row holding static discs");
            assert!((p.angle - theta).abs() < 1.0, "angle {} for {theta}", p.angle);
            eprintln!("wedge of {theta}°: fitted {:.3}°", p.angle);
            // The edge of the outermost disc: about b + r at the floor.
            assert!((p.x_floor - 8.1).abs() < 0.2, "x at the floor {}", p.x_floor);
        }
        // At t = 0 nothing has moved: the whole block is static, sides vertical.
        let z0 = analyze::failure::static_zone(&rec, 0, scale, Thresholds::default(), 0.2).unwrap();
        assert_eq!(z0.static_grains(), 5000);
        assert!((z0.right.as_ref().unwrap().angle - 90.0).abs() < 1e-9);
        std::fs::remove_dir_all(d).ok();
    }
}

/// A static layer four rows high (the rest of the block moving away) gives
/// no failure plane, one five rows high gives one on each side
/// (`analyze::failure::MIN_ROWS`).
#[test]
fn a_static_zone_a_few_rows_high_gives_no_failure_plane() {
    for (height, planes) in [(4, false), (5, true)] {
        let (mut start, mut end) = (Vec::new(), Vec::new());
        for j in 0..20 {
            for i in 0..50 {
                let (x, y) = (-4.9 + 0.2 * i as f64, 0.1 + 0.2 * j as f64);
                start.extend([x, y]);
                let stays = j < height && x.abs() <= 3.0 - 0.2 * j as f64;
                end.extend(if stays { [x, y] } else { [x + 3.0 * x.signum(), y] });
            }
        }
        let d = dir(&format!("layer{height}"));
        let path = d.join("run.h5");
        write(
            &path,
            &statics(1000, 0.1, 1),
            &[frame(0.0, 1, &start, None), frame(1.0, 1, &end, None)],
        );
        let rec = Recording::open(&path).unwrap();
        let scale = RunScale::of(&rec).unwrap();
        let z = analyze::failure::static_zone(&rec, 1, scale, Thresholds::default(), 0.2).unwrap();
        assert!(z.static_grains() > 40, "{} static", z.static_grains());
        assert_eq!(z.left.is_some(), planes, "{height} rows");
        assert_eq!(z.right.is_some(), planes, "{height} rows");
        std::fs::remove_dir_all(d).ok();
    }
}

/// Four single-disc grains (r = 0.3) over frames t = 0, 0.1, …, 0.8:
/// grain 0 rests on the floor (y = 0.29); grain 1 rests on it (y = 0.88)
/// except in frames 3–5 and 7–8, when it is at y = 3; grain 2 sits in a
/// cage at x = 3 under grain 3, which touches nothing (clearance 0.01).
fn scripted(with_contacts: bool) -> Vec<Frame> {
    (0..9)
        .map(|k| {
            let up = matches!(k, 3..=5 | 7 | 8);
            let y1 = if up { 3.0 } else { 0.88 };
            let p = [0.0, 0.29, 0.0, y1, 3.0, 0.35, 3.0, 0.96];
            let mut f = frame(0.1 * k as f64, 1, &p, None);
            if with_contacts {
                let pairs: Vec<[u32; 2]> = if up { vec![] } else { vec![[0, 1]] };
                f.contacts = Some(Contacts {
                    normal_force: vec![1.0; pairs.len()],
                    tangential_force: vec![0.0; pairs.len()],
                    overlap: vec![0.02; pairs.len()],
                    tangential_spring: vec![0.0; pairs.len()],
                    sliding: vec![0; pairs.len()],
                    rolling_torque: Vec::new(),
                    rolling_spring: Vec::new(),
                    pair: pairs,
                });
                f.wall_contacts = Some(WallContacts {
                    disc: vec![0],
                    wall: vec![0],
                    normal_force: vec![1.0],
                    tangential_force: vec![0.0],
                    overlap: vec![0.01],
                    tangential_spring: vec![0.0],
                    sliding: vec![0],
                    rolling_torque: Vec::new(),
                    rolling_spring: Vec::new(),
                });
            }
            f
        })
        .collect()
}

#[test]
fn scripted_contact_histories_give_known_detachment_times() {
    use analyze::detachment::{ContactSource, detachment};
    let d = dir("detach");
    for (with, source) in [(true, ContactSource::Recorded), (false, ContactSource::Geometric)] {
        let path = d.join(format!("run-{with}.h5"));
        let mut frames = scripted(with);
        // A preparation frame before: not part of the collapse.
        let mut prep = frames[3].clone();
        prep.time = -1.0;
        prep.step = 0;
        prep.phase = 0;
        frames.insert(0, prep);
        write(&path, &statics(4, 0.3, 1), &frames);
        let rec = Recording::open(&path).unwrap();
        let det = detachment(&rec).unwrap();
        assert_eq!(det.source, source);
        assert_eq!(det.history.len(), 9, "collapse frames only");
        let counts: Vec<usize> = det.history.iter().map(|h| h.2).collect();
        assert_eq!(counts, [1, 1, 1, 2, 2, 2, 1, 2, 2], "grain 3 always, grain 1 when up");
        let grains: Vec<usize> = det.falls.iter().map(|f| f.grain).collect();
        assert_eq!(grains, [3, 1], "by first time; the caged grain 2 and grain 0 never");
        let (g3, g1) = (&det.falls[0], &det.falls[1]);
        assert_eq!((g3.first_time, g3.episodes), (0.0, 1));
        assert!((g3.first_duration - 0.8).abs() < 1e-12 && (g3.clearance - 0.01).abs() < 1e-9);
        assert!((g1.first_time - 0.3).abs() < 1e-12);
        assert!((g1.first_duration - 0.3).abs() < 1e-12, "lands again at t = 0.6");
        assert_eq!(g1.episodes, 2);
        assert!((g1.total_time - 0.4).abs() < 1e-12, "0.3 + the open 0.1 at the end");
        assert_eq!((g1.x, g1.y), (0.0, 3.0));
        assert!((g1.clearance - (3.0 - 0.3 - 0.59)).abs() < 1e-12);
    }
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn rods_with_known_orientations_give_known_order() {
    // Four rods of 3 discs with axes ±α; rods 2 and 3 move (flowing), and
    // those two lie at +α: S = cos 2α overall, 1 among the flowing.
    let alpha = 0.35f64;
    let theta = [alpha, -alpha, alpha, alpha + std::f64::consts::PI];
    let centres0 = [0.0, 1.0, 2.0, 1.0, 4.0, 1.0, 6.0, 1.0];
    let mut centres1 = centres0;
    centres1[4] += 5.0;
    centres1[6] += 5.0;
    let discs = vec![0.0; 24];
    let st = statics(12, 0.3, 3);
    let d = dir("order");
    let path = d.join("run.h5");
    write(
        &path,
        &st,
        &[
            frame(0.0, 1, &discs, Some((&centres0, &theta))),
            frame(1.0, 1, &discs, Some((&centres1, &theta))),
        ],
    );
    let rec = Recording::open(&path).unwrap();
    let scale = RunScale::of(&rec).unwrap();
    let o = analyze::orientation::frame_order(&rec, 1, scale, Thresholds::default()).unwrap();
    // ⟨cos 2θ⟩ = cos 2α, ⟨sin 2θ⟩ = sin 2α / 2 (three at +α, one at −α).
    let (c, s) = ((2.0 * alpha).cos(), 0.5 * (2.0 * alpha).sin());
    assert!((o.all.s - c.hypot(s)).abs() < 1e-12, "S {}", o.all.s);
    assert!((o.all.alignment - c).abs() < 1e-12);
    assert_eq!(o.flowing.rods, 2);
    assert!((o.flowing.s - 1.0).abs() < 1e-12 && (o.flowing.director - alpha.to_degrees()).abs() < 1e-9);
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn missing_rods_and_collapse_are_named() {
    let d = dir("missing");
    let path = d.join("discs.h5");
    let p = [0.0, 0.3, 1.0, 0.3];
    write(
        &path,
        &statics(2, 0.3, 1),
        &[frame(-1.0, 0, &p, None), frame(-0.5, 0, &p, None)],
    );
    let rec = Recording::open(&path).unwrap();
    let scale = RunScale::of(&rec).unwrap();
    let e = analyze::orientation::frame_order(&rec, 0, scale, Thresholds::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("needs rods") && e.contains("column.discs_per_grain"), "{e}");
    let e = analyze::detachment::detachment(&rec).unwrap_err().to_string();
    assert!(e.contains("no collapse frame"), "{e}");
    let e = analyze::failure::static_zone(&rec, 1, scale, Thresholds::default(), 0.6)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no collapse frame"), "{e}");
    std::fs::remove_dir_all(d).ok();
}
