//! Writer throughput: 100 frames of a 2000-disc column with 3200 contacts
//! per frame (the study's disc column at the default cadence), default
//! options, file created and closed in each sample.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use schemas::*;

const DISCS: usize = 2000;
const CONTACTS: usize = 3200;
const FRAMES: usize = 100;

fn statics() -> StaticData {
    StaticData {
        discs_per_grain: 1,
        radius: vec![0.3; DISCS],
        disc_mass: vec![0.9; DISCS],
        grain: (0..DISCS as u32).collect(),
        body_offset: vec![0.0; DISCS],
        grain_mass: vec![0.9; DISCS],
        grain_inertia: vec![0.03; DISCS],
        walls: vec![WallInfo {
            name: "floor".into(),
            normal: [0.0, 1.0],
            offset: 0.0,
        }],
    }
}

fn frame(k: usize) -> Frame {
    let v = |n: usize| (0..n).map(|i| (i as f64 * 0.618 + k as f64).sin()).collect::<Vec<_>>();
    let p = v(2 * DISCS);
    Frame {
        step: k as u64,
        time: k as f64 * 0.1,
        phase: 1,
        disc_position: p.clone(),
        disc_velocity: v(2 * DISCS),
        grain_position: p,
        grain_velocity: v(2 * DISCS),
        grain_orientation: v(DISCS),
        grain_angular_velocity: v(DISCS),
        grain_force: v(2 * DISCS),
        grain_torque: v(DISCS),
        walls_active: vec![1],
        observables: Observables::default(),
        contacts: Some(Contacts {
            pair: (0..CONTACTS as u32).map(|i| [i % 2000, (i + 7) % 2000]).collect(),
            normal_force: v(CONTACTS),
            tangential_force: v(CONTACTS),
            overlap: v(CONTACTS),
            tangential_spring: v(CONTACTS),
            sliding: vec![0; CONTACTS],
            rolling_torque: Vec::new(),
            rolling_spring: Vec::new(),
        }),
        wall_contacts: Some(WallContacts::default()),
    }
}

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("schemas-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let frames: Vec<Frame> = (0..FRAMES).map(frame).collect();
    let st = statics();
    let prov = Provenance::default();
    let mut g = c.benchmark_group("writer-100-frames-2000-discs-3200-contacts");
    g.sample_size(10);
    g.throughput(Throughput::Elements(FRAMES as u64));
    for (name, opts) in [
        ("default", WriteOptions::default()),
        (
            "floats-compressed",
            WriteOptions {
                compress_floats: true,
                ..WriteOptions::default()
            },
        ),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut w = Writer::create(&dir.join("bench.h5"), &st, &prov, opts.clone()).unwrap();
                for f in &frames {
                    w.append(f).unwrap();
                }
                w.finish(&Status::Completed).unwrap();
            })
        });
    }
    g.finish();
    std::fs::remove_dir_all(&dir).ok();
}

criterion_group!(benches, bench);
criterion_main!(benches);
