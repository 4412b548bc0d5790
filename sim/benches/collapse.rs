//! Particle-steps per second of the collapse of the study's 2000-disc
//! column with the `linear` law (data/scenes/bench-linear.toml), one
//! thread and two, and the same for a column of 400 rods of 5 discs (the
//! same 2000 discs), whose throughput per disc-step is compared with the
//! discs' (target: a rod disc-step costs at most 1.3 disc-steps). Each
//! column is prepared once (to rest); each sample clones the prepared
//! world and times 400 collapse steps.

use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sim::run::column::{Column, Silent};
use sim::run::scene::Scene;

/// A page left free after each large allocation (see `sim::par::alloc`).
#[global_allocator]
static ALLOC: sim::par::alloc::Gapped = sim::par::alloc::Gapped;

const STEPS: u64 = 400;

fn prepared(threads: usize, extra: &[&str]) -> sim::World {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/bench-linear.toml");
    let mut overrides = vec![
        format!("run.threads={threads}"),
        "collapse.max_time=0.5".into(),
        "collapse.min_time=0.0".into(),
    ];
    overrides.extend(extra.iter().map(|s| s.to_string()));
    let scene = Scene::load(&path, &overrides).unwrap();
    let mut column = Column::new(scene).unwrap();
    // Prepare to rest; the short collapse that follows is discarded (it ends
    // in a time-limit error by construction).
    let _ = column.run(&mut Silent);
    column.world
}

fn bench(c: &mut Criterion) {
    let columns: [(&str, &[&str]); 2] = [
        ("collapse-2000-discs-linear", &[]),
        (
            "collapse-400-rods-of-5-linear",
            &["column.grains=400", "column.discs_per_grain=5"],
        ),
    ];
    for (name, extra) in columns {
        bench_column(c, name, extra);
    }
}

fn bench_column(c: &mut Criterion, name: &str, extra: &[&str]) {
    let mut group = c.benchmark_group(name);
    group.sample_size(10);
    for threads in [1usize, 2] {
        let world = prepared(threads, extra);
        group.throughput(Throughput::Elements(STEPS * world.discs.len() as u64));
        group.bench_function(format!("{threads}-thread"), |b| {
            b.iter_batched(
                || world.clone(),
                |mut w| {
                    for _ in 0..STEPS {
                        w.step().unwrap();
                    }
                    w
                },
                criterion::BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
