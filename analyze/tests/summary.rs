//! The summary on a synthetic file with known answers, and end to end on a
//! small recorded collapse.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

mod common;

use analyze::summary::{FrontOptions, summarize, summarize_at};
use common::{dir, synthetic};
use schemas::*;

#[test]
fn synthetic_deposit_gives_its_runout_front_and_height() {
    let (st, f) = synthetic();
    let path = dir("synthetic").join("run.h5");
    let prov = Provenance {
        half_width: 2.0,
        law: "wca".into(),
        scene_toml: "[column]\ngrains = 31\nhalf_width = 2.0\n[contact]\nfriction = 0.3\n".into(),
        ..Provenance::default()
    };
    let mut w = Writer::create(&path, &st, &prov, WriteOptions::default()).unwrap();
    let mut first = f.clone();
    first.time = 0.0;
    first.observables.potential_gravity = 10.0;
    // At t = 0 the lone grain is still at x = 1 (within the deposit's span).
    let lone = first.disc_position.len() - 2;
    first.disc_position[lone] = 1.0;
    w.append(&first).unwrap();
    let mut last = f;
    last.observables.potential_gravity = 4.0;
    last.observables.dissipated_friction = 6.0 - 1e-3;
    w.append(&last).unwrap();
    w.write_summary(&RunSummary {
        initial_height: Some(8.0),
        ..RunSummary::default()
    })
    .unwrap();
    w.finish(&Status::Completed).unwrap();

    let s = summarize(&Recording::open(&path).unwrap(), FrontOptions::default()).unwrap();
    assert_eq!(s.runout, 12.3, "the farthest disc edge, lone grain included");
    assert_eq!(s.runout_centre, 12.0, "the study's measure: the farthest grain centre");
    assert!((s.front_right - 5.7).abs() < 1e-12, "right front {}", s.front_right);
    assert!((s.front_left - 6.3).abs() < 1e-12, "left front {}", s.front_left);
    assert!((s.final_height - 1.1).abs() < 1e-12);
    assert_eq!(s.aspect_ratio, 4.0);
    assert_eq!((s.law.name(), s.friction), ("wca", 0.3), "from the recorded scene");
    assert_eq!(s.rest_time, 5.0);
    assert_eq!(s.time, 5.0, "measured at the final frame");
    // At a chosen time: the nearest collapse frame is measured, the time to rest stays.
    let rec = Recording::open(&path).unwrap();
    let early = summarize_at(&rec, FrontOptions::default(), Some(1.2)).unwrap();
    assert_eq!((early.time, early.rest_time), (0.0, 5.0));
    assert_eq!(early.runout, 6.3, "the deposit's left edge, the lone grain not yet out");
    let late = summarize_at(&rec, FrontOptions::default(), Some(4.0)).unwrap();
    assert_eq!((late.time, late.runout), (5.0, 12.3));
    // Budget: 10 → 4 + 5.999 dissipated: closure 1e-3 of 5.999.
    assert!((s.energy_closure - 1e-3 / 5.999).abs() < 1e-12, "{}", s.energy_closure);
}

#[test]
fn a_recorded_collapse_summarises_within_physical_bounds() {
    let d = dir("e2e");
    let path = d.join("run.h5");
    let text = "seed = 4\n[column]\ngrains = 60\nhalf_width = 2.5\n[contact]\nlaw = \"linear\"\n\
                [preparation]\nduration = 2.0\n";
    let scene = sim::run::scene::Scene::parse(text, "e2e", &["run.threads=1".into()]).unwrap();
    let mut column = sim::run::column::Column::new(scene).unwrap();
    column.world.set_work_tracking(true);
    let mut r = sim::run::recorder::Recorder::start(&path, &column, None, Arc::new(AtomicBool::new(false))).unwrap();
    let outcome = column.run(&mut r).unwrap();
    let summary = RunSummary {
        initial_height: Some(outcome.initial_height),
        runout: Some(outcome.runout),
        final_height: Some(outcome.final_height),
        ..RunSummary::default()
    };
    r.finish(Status::Completed, &column.world, summary).unwrap();

    let s = summarize(&Recording::open(&path).unwrap(), FrontOptions::default()).unwrap();
    assert_eq!(s.runout, outcome.runout, "same definition as the engine's");
    assert_eq!(s.final_height, outcome.final_height);
    let farthest_centre = column.world.grains.x.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert_eq!(s.runout_centre, farthest_centre, "the farthest grain centre");
    assert!(s.runout > s.half_width, "the column spread beyond its walls");
    assert!(s.front_left.max(s.front_right) <= s.runout && s.front_left > 0.0 && s.front_right > 0.0);
    assert!(s.final_height < s.initial_height, "the column got lower");
    assert!(s.energy_closure < 0.02, "closure {}", s.energy_closure);
    eprintln!(
        "e2e: R∞/R0 = {:.3}, fronts {:.3} / {:.3}, H∞/H0 = {:.3}, closure {:.2e}",
        s.runout / s.half_width,
        s.front_left,
        s.front_right,
        s.final_height / s.initial_height,
        s.energy_closure
    );
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn snapshot_draws_every_disc_to_scale() {
    let (st, f) = synthetic();
    let d = dir("snapshot");
    let path = d.join("run.h5");
    let mut w = Writer::create(&path, &st, &Provenance::default(), WriteOptions::default()).unwrap();
    w.append(&f).unwrap();
    w.finish(&Status::Completed).unwrap();
    let rec = Recording::open(&path).unwrap();
    let (span, height) = analyze::snapshot::extent(&rec, &[0]).unwrap();
    assert!((span - 1.02 * 12.3).abs() < 1e-12 && (height - 1.05 * 1.1).abs() < 1e-12);
    let svg = d.join("snap.svg");
    analyze::snapshot::draw(&rec, 0, &svg, analyze::snapshot::Colour::Speed, false, (span, height)).unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    // Each disc is a filled circle and its outline, of radius r·(1200 px / 2·span).
    assert_eq!(text.matches("<circle").count(), 2 * st.discs());
    let r_px = (0.3 * 1200.0 / (2.0 * span)) as i32;
    assert!(text.contains(&format!("r=\"{r_px}\"")), "radius {r_px} px");
    std::fs::remove_dir_all(d).ok();
}

/// Force chains: a disc–disc contact is the segment between the two centres,
/// a wall contact runs from the centre to the contact point x − (r − δ/2)·n,
/// contacts that pull (f_n ≤ 0) are left out, and the mean f_n is the
/// key's scale; the picture draws one line per chain over the discs; a
/// frame without contacts is refused naming the setting.
#[test]
fn force_chains_join_the_centres_and_the_wall_contact_points() {
    let (st, mut f) = synthetic();
    let d = dir("chains");
    let path = d.join("run.h5");
    let opts = WriteOptions {
        sidecars: false,
        ..WriteOptions::default()
    };
    let mut w = Writer::create(&path, &st, &Provenance::default(), opts.clone()).unwrap();
    f.contacts = Some(Contacts {
        pair: vec![[0, 1], [1, 2], [20, 21]],
        normal_force: vec![2.0, -0.5, 7.5],
        tangential_force: vec![0.0; 3],
        overlap: vec![0.01; 3],
        tangential_spring: vec![0.0; 3],
        sliding: vec![0; 3],
        rolling_torque: Vec::new(),
        rolling_spring: Vec::new(),
    });
    f.wall_contacts = Some(WallContacts {
        disc: vec![3],
        wall: vec![0],
        normal_force: vec![4.0],
        tangential_force: vec![0.0],
        overlap: vec![0.02],
        tangential_spring: vec![0.0],
        sliding: vec![0],
        rolling_torque: Vec::new(),
        rolling_spring: Vec::new(),
    });
    w.append(&f).unwrap();
    w.finish(&Status::Completed).unwrap();
    let rec = Recording::open(&path).unwrap();
    let chains = analyze::snapshot::force_chains(&rec, 0).unwrap();
    let at = |k: usize| [f.disc_position[2 * k], f.disc_position[2 * k + 1]];
    assert_eq!(chains.mean, (2.0 + 7.5 + 4.0) / 3.0);
    assert_eq!(chains.segments.len(), 3, "{chains:?}");
    assert_eq!(chains.segments[0], (at(0), at(1), 2.0));
    assert_eq!(chains.segments[1], (at(20), at(21), 7.5));
    let (x, reach) = (at(3), 0.3 - 0.5 * 0.02);
    assert_eq!(chains.segments[2], (x, [x[0], x[1] - reach], 4.0));
    let svg = d.join("chains.svg");
    let (span, height) = analyze::snapshot::extent(&rec, &[0]).unwrap();
    analyze::snapshot::draw(&rec, 0, &svg, analyze::snapshot::Colour::Grain, true, (span, height)).unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    // The floor, the three chains and the key's three sample widths.
    assert_eq!(text.matches("<polyline").count(), 1 + 3 + 3, "{text}");
    assert!(
        text.contains("normal force") && text.contains("one per grain"),
        "{text}"
    );

    let bare = d.join("bare.h5");
    let mut w = Writer::create(&bare, &st, &Provenance::default(), opts).unwrap();
    w.append(&synthetic().1).unwrap();
    w.finish(&Status::Completed).unwrap();
    let e = analyze::snapshot::force_chains(&Recording::open(&bare).unwrap(), 0).unwrap_err();
    assert!(e.to_string().contains("record.collapse.contacts"), "{e}");
    std::fs::remove_dir_all(d).ok();
}
