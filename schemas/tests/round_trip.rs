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
    assert_eq!(r.provenance.origin.engine(), "0123456-dirty");
    assert_eq!(Origin::default().engine(), "unrecorded");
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

#[test]
fn a_file_takes_its_name_only_once_created_and_replaces_an_earlier_one() {
    let dir = std::env::temp_dir().join(format!("schemas-rt-{}-name", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.h5");
    // An earlier run's file and sidecars, here unreadable.
    let (xdmf3, xdmf2) = (dir.join("run.xdmf"), dir.join("run.xdmf2"));
    for p in [&path, &xdmf3, &xdmf2] {
        std::fs::write(p, "an earlier run").unwrap();
    }
    let st = statics(3, 1);
    let w = Writer::create(&path, &st, &provenance(), WriteOptions::default()).unwrap();
    assert!(!partial_path(&path).exists(), "the partial name is gone once created");
    assert!(!xdmf3.exists() && !xdmf2.exists(), "the earlier sidecars are removed");
    drop(w);
    // Created and closed without a frame: it opens, with its static data.
    let r = Recording::open(&path).unwrap();
    assert_eq!(r.statics, st);
    assert_eq!(r.status, Status::Running);
    assert_eq!(r.frames(), 0);
    assert_eq!(partial_path(&path), dir.join("run.h5.partial"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Contact rows are written a whole chunk (8192 rows) at a time and the
/// rest kept until the next flush: frames whose rows straddle chunk
/// boundaries, a flush in the middle of a chunk and a frame without
/// contacts all read back exactly, the rolling torques and springs of a
/// run with EPSD rolling resistance with them.
#[test]
fn contacts_across_chunks_and_flushes_round_trip_exactly() {
    let dir = std::env::temp_dir().join(format!("schemas-rt-chunks-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.h5");
    let st = statics(6, 1);
    let opts = WriteOptions {
        rolling_torque: true,
        rolling_spring: true,
        ..WriteOptions::default()
    };
    let mut w = Writer::create(&path, &st, &provenance(), opts).unwrap();
    let frames: Vec<Frame> = (0..12)
        .map(|k| {
            let mut f = frame(&st, k, k != 7);
            // One disc per grain: the grain's centre and velocity are its disc's.
            f.grain_position = f.disc_position.clone();
            f.grain_velocity = f.disc_velocity.clone();
            if let Some(c) = &mut f.contacts {
                let nc = 2500 + 611 * k;
                let v = |salt: f64| (0..nc).map(|i| i as f64 * salt + k as f64).collect::<Vec<_>>();
                *c = Contacts {
                    pair: (0..nc).map(|i| [i as u32, (i + k) as u32]).collect(),
                    normal_force: v(0.5),
                    tangential_force: v(-0.25),
                    overlap: v(1e-6),
                    tangential_spring: v(-1e-7),
                    sliding: (0..nc).map(|i| ((i + k) % 3 == 0) as u8).collect(),
                    rolling_torque: v(0.125),
                    rolling_spring: v(-0.0625),
                };
                f.observables.contacts = nc as u64;
            }
            if let Some(c) = &mut f.wall_contacts {
                c.rolling_torque = vec![0.5; c.len()];
                c.rolling_spring = vec![-0.75; c.len()];
            }
            f
        })
        .collect();
    for (k, f) in frames.iter().enumerate() {
        w.append(f).unwrap();
        if k == 4 {
            w.flush().unwrap();
        }
    }
    w.finish(&Status::Completed).unwrap();
    let rows: usize = frames.iter().filter_map(|f| f.contacts.as_ref()).map(|c| c.len()).sum();
    assert!(rows > 5 * 8192, "the frames span several chunks ({rows} rows)");
    let r = Recording::open(&path).unwrap();
    for (k, f) in frames.iter().enumerate() {
        let back = r.frame(k, true).unwrap();
        // Field by field, so that a failure does not print 10^4 rows.
        let (a, b) = (back.contacts.as_ref(), f.contacts.as_ref());
        assert_eq!(a.map(|c| c.len()), b.map(|c| c.len()), "frame {k}: contact count");
        if let (Some(a), Some(b)) = (a, b) {
            let first_bad = |x: &[f64], y: &[f64]| x.iter().zip(y).position(|(p, q)| p.to_bits() != q.to_bits());
            assert!(a.pair == b.pair, "frame {k}: pairs differ");
            assert!(a.sliding == b.sliding, "frame {k}: sliding differs");
            for (name, x, y) in [
                ("normal_force", &a.normal_force, &b.normal_force),
                ("tangential_force", &a.tangential_force, &b.tangential_force),
                ("overlap", &a.overlap, &b.overlap),
                ("tangential_spring", &a.tangential_spring, &b.tangential_spring),
                ("rolling_torque", &a.rolling_torque, &b.rolling_torque),
                ("rolling_spring", &a.rolling_spring, &b.rolling_spring),
            ] {
                assert_eq!(first_bad(x, y), None, "frame {k}: {name} differs");
            }
        }
        let (mut a, mut b) = (back, f.clone());
        (a.contacts, b.contacts) = (None, None);
        assert_eq!(a, b, "frame {k} without its contacts");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A file written before rolling resistance, tangential damping and
/// sleeping grains (no `dissipated_rolling`, `dissipated_tangential_damping`,
/// `dissipated_sleep`, `sleeping`, `wake_events`) still opens: every frame,
/// those read as zero, the other energies as written.
#[test]
fn files_before_rolling_resistance_read_their_rolling_work_as_zero() {
    let path = support::recorded("before-rolling");
    let written = Recording::open(&path).unwrap().observables().unwrap();
    assert!(written.iter().any(|o| o.dissipated_rolling > 0.0));
    assert!(written.iter().any(|o| o.dissipated_tangential_damping > 0.0));
    assert!(
        written
            .iter()
            .any(|o| o.dissipated_sleep > 0.0 && o.sleeping > 0 && o.wake_events > 0)
    );
    {
        let f = hdf5::File::open_rw(&path).unwrap();
        for name in layout::OPTIONAL_ENERGIES.iter().chain(&layout::SLEEP_COUNTS) {
            f.unlink(&format!("{}/{name}", layout::OBSERVABLES)).unwrap();
        }
    }
    let rec = Recording::open(&path).unwrap();
    assert_eq!(rec.frames(), written.len());
    let read = rec.observables().unwrap();
    for (k, (r, w)) in read.iter().zip(&written).enumerate() {
        assert_eq!(r.dissipated_rolling, 0.0);
        assert_eq!(r.dissipated_tangential_damping, 0.0);
        assert_eq!((r.dissipated_sleep, r.sleeping, r.wake_events), (0.0, 0, 0));
        assert_eq!(r.dissipated_drag, w.dissipated_drag);
        assert_eq!(rec.frame(k, false).unwrap().observables, *r);
    }
}
