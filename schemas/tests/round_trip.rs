//! Writes synthetic frames through the writer and reads every field back.

mod support;

use schemas::*;
use support::{frame, provenance, statics};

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
