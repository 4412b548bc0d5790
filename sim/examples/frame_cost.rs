//! What one recorded frame costs, apart from the simulation: building it
//! (on the simulation's thread) and writing it (on the writer's), on the
//! benchmark's 2000-disc collapse a thousand steps after wall removal:
//!
//! ```text
//! sim run data/scenes/bench-linear.toml -o prep.h5 --set collapse.max_time=0.1
//! cargo run --release -p sim --example frame_cost -- data/scenes/bench-linear.toml prep.h5 [FRAMES]
//! ```
//!
//! Prints milliseconds per frame: a frame built fresh and refilled (the
//! recorder refills the frames the writer hands back), and FRAMES (200)
//! frames appended to a new file per compression setting, with and without
//! closing it.

use std::path::Path;
use std::time::Instant;

use schemas::{Status, WriteOptions, Writer};
use sim::engine::snapshot::{fill_frame, frame_of};
use sim::run::column::Column;
use sim::run::scene::Scene;

/// A page left free after each large allocation (see `sim::par::alloc`).
#[global_allocator]
static ALLOC: sim::par::alloc::Gapped = sim::par::alloc::Gapped;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 2 {
        anyhow::bail!("usage: frame_cost SCENE PREPARED.h5 [FRAMES]");
    }
    let frames: usize = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(200);
    let scene = Scene::load(Path::new(&args[0]), &["record.enabled=false".to_string()])?;
    let recording = schemas::Recording::open(Path::new(&args[1]))?;
    let mut column = Column::from_recording(scene, &recording, None)?;
    column.world.remove_wall("left wall");
    column.world.remove_wall("right wall");
    column.world.set_work_tracking(true);
    for _ in 0..1000 {
        column.world.step()?;
    }
    let w = &column.world;
    let per_frame = |t: Instant| t.elapsed().as_secs_f64() * 1e3 / frames as f64;

    let t = Instant::now();
    let mut built: Vec<_> = (0..frames).map(|_| frame_of(w, 1, w.time, true)).collect();
    let fresh = per_frame(t);
    for (k, f) in built.iter_mut().enumerate() {
        (f.step, f.time) = (k as u64, k as f64);
    }
    let mut frame = frame_of(w, 1, w.time, true);
    let t = Instant::now();
    for _ in 0..frames {
        fill_frame(w, 1, w.time, true, &mut frame);
    }
    let refilled = per_frame(t);
    let contacts = frame.contacts.as_ref().map_or(0, |c| c.len());
    println!(
        "{} discs, {contacts} contacts: building a frame {fresh:.3} ms fresh, {refilled:.3} ms refilled",
        w.discs.len()
    );

    let statics = sim::run::recorder::static_data(w);
    let provenance = sim::run::recorder::provenance(&column, None);
    let dir = std::env::temp_dir().join(format!("frame-cost-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    for (compression, compress_floats) in [(1u8, false), (0, false), (1, true)] {
        let opts = WriteOptions {
            compression,
            compress_floats,
            sidecars: false,
            ..WriteOptions::default()
        };
        let path = dir.join("frames.h5");
        let mut writer = Writer::create(&path, &statics, &provenance, opts)?;
        let t = Instant::now();
        for f in &built {
            writer.append(f)?;
        }
        let appended = per_frame(t);
        writer.finish(&Status::Completed)?;
        let closed = per_frame(t);
        let bytes = std::fs::metadata(&path)?.len();
        println!(
            "record.compression = {compression}, compress_floats = {compress_floats}: writing {appended:.3} ms \
             a frame, {closed:.3} ms with closing; {:.0} KiB a frame on disk",
            bytes as f64 / 1024.0 / frames as f64
        );
    }
    std::fs::remove_dir_all(&dir)?;
    Ok(())
}
