//! What recording costs: 10 time units of the 2000-disc `linear` collapse
//! (data/scenes/bench-linear.toml, ≈ 11 700 steps) without recording, and
//! with the recorder at the default cadence (a frame every 0.1, contacts
//! included: 100 frames), one thread and two; and with only the
//! dissipated-energy tracking that recording turns on, and the fixed part
//! of recording alone (file created, one frame, closed). Target: at most 10 % slower.
//! Each sample starts from the same prepared column and writes a new file.
//! Criterion measures the variants one after the other, so a change in the
//! machine's load between them biases their ratios; `bench/recording.sh`
//! alternates them and reports ratios within a round (the figures quoted).

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use criterion::{Criterion, criterion_group, criterion_main};
use schemas::{RunSummary, Status};
use sim::run::column::{Column, Observer, Phase, Silent};
use sim::run::recorder::Recorder;
use sim::run::scene::Scene;

/// A page left free after each large allocation (see `sim::par::alloc`).
#[global_allocator]
static ALLOC: sim::par::alloc::Gapped = sim::par::alloc::Gapped;

const DURATION: f64 = 10.0;

fn prepared(threads: usize) -> Column {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/bench-linear.toml");
    let overrides = vec![
        format!("run.threads={threads}"),
        "collapse.max_time=0.001".into(),
        "collapse.min_time=0.0".into(),
    ];
    let overrides: Vec<String> = overrides
        .into_iter()
        .chain(std::env::var("RECORDING_BENCH_SET").ok().map(|s| s.to_string()))
        .collect();
    let scene = Scene::load(&path, &overrides).unwrap();
    let mut column = Column::new(scene).unwrap();
    // Prepared to rest, walls removed; the (near empty) collapse ends in a time-limit error.
    let _ = column.run(&mut Silent);
    column.world.time = 0.0;
    column
}

fn collapse(column: &mut Column, recorder: Option<&mut Recorder>) {
    let w = &mut column.world;
    let settings = column.scene.collapse.clone();
    let mut recorder = recorder;
    if let Some(r) = recorder.as_deref_mut() {
        r.phase_started(Phase::Collapse, &settings, w);
    }
    while w.time < DURATION {
        w.step().unwrap();
        if let Some(r) = recorder.as_deref_mut() {
            r.stepped(Phase::Collapse, w.time, w);
        }
    }
}

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("sim-bench-recording-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut group = c.benchmark_group("recording-2000-discs-linear-10-time-units");
    group.sample_size(10);
    for threads in [1usize, 2] {
        let mut column = prepared(threads);
        let start = column.world.clone();
        group.bench_function(format!("{threads}-thread/off"), |b| {
            b.iter(|| {
                column.world = start.clone();
                column.world.set_work_tracking(false);
                collapse(&mut column, None);
            })
        });
        group.bench_function(format!("{threads}-thread/work-tracking-only"), |b| {
            b.iter(|| {
                column.world = start.clone();
                column.world.set_work_tracking(true);
                collapse(&mut column, None);
            })
        });
        group.bench_function(format!("{threads}-thread/frames-only"), |b| {
            b.iter(|| {
                column.world = start.clone();
                column.world.set_work_tracking(true);
                let w = &mut column.world;
                let mut next = 0.0;
                let mut frame = schemas::Frame::default();
                while w.time < DURATION {
                    w.step().unwrap();
                    if w.time >= next {
                        sim::engine::snapshot::fill_frame(w, 1, w.time, true, &mut frame);
                        next += 0.1;
                    }
                }
                frame.disc_position.len()
            })
        });
        group.bench_function(format!("{threads}-thread/open-and-close-only"), |b| {
            // The fixed part of "on": the file created, the first frame, closed.
            b.iter(|| {
                column.world = start.clone();
                let path = dir.join("bench-fixed.h5");
                let mut r = Recorder::start(&path, &column, None, Arc::new(AtomicBool::new(false))).unwrap();
                r.phase_started(Phase::Collapse, &column.scene.collapse.clone(), &column.world);
                r.finish(Status::Completed, &column.world, RunSummary::default())
                    .unwrap();
            })
        });
        group.bench_function(format!("{threads}-thread/on"), |b| {
            b.iter(|| {
                column.world = start.clone();
                column.world.set_work_tracking(true);
                let path = dir.join("bench.h5");
                let mut r = Recorder::start(&path, &column, None, Arc::new(AtomicBool::new(false))).unwrap();
                collapse(&mut column, Some(&mut r));
                r.finish(Status::Completed, &column.world, RunSummary::default())
                    .unwrap();
            })
        });
    }
    group.finish();
    std::fs::remove_dir_all(&dir).ok();
}

criterion_group!(benches, bench);
criterion_main!(benches);
