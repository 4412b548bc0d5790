//! Step rate of a collapse started from a recorded preparation, for
//! profiling the hot loop without re-preparing the column each time:
//!
//! ```text
//! sim run data/scenes/bench-linear.toml -o prep.h5 --set collapse.max_time=0.1
//! cargo run --release -p sim --example step_rate -- data/scenes/bench-linear.toml prep.h5 [STEPS [THREADS [REPEATS]]]
//! ```
//!
//! Removes the side walls, takes STEPS (default 2000) collapse steps
//! REPEATS times (default 5; any KEY=VALUE argument overrides the scene) from the same state and prints the median
//! particle-steps per second, the per-phase breakdown of the median run
//! (on more than one thread also each thread's time in its shares of the
//! passes, and the rest of those phases' time, its waits),
//! the neighbour-list builds, and a checksum of the final state (equal
//! checksums: bit-identical trajectories). With `STEP_RATE_WORK=alternate`
//! work tracking is switched on and off every 50 steps and the two halves
//! are timed apart (its cost within one run). With `STEP_RATE_WALLS=keep` in
//! the environment the side walls stay (for the cost of wall work); with
//! `STEP_RATE_WORK=on` the dissipated energy is summed every step (as
//! recording does); with `STEP_RATE_FRAME_EVERY=K` a frame is built every K
//! steps as the recorder builds it on the simulation's thread (its contact
//! records left to the writer's thread: their inputs copied), not written;
//! with `STEP_RATE_RECORD=FILE.h5` each repeat is recorded into FILE.h5 by
//! the recorder at the scene's collapse cadence (file creation and closing
//! included in the time; `record.*` settings apply). The grains are
//! renumbered by position at the start and every 1000 steps, as in a
//! collapse (`STEP_RATE_RENUMBER=STEPS` for another interval, `=off` for
//! none).

use std::path::Path;
use std::time::Instant;

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use sim::run::column::{Column, Observer, Phase};
use sim::run::recorder::Recorder;
use sim::run::scene::Scene;

/// A page left free after each large allocation (see `sim::par::alloc`).
#[global_allocator]
static ALLOC: sim::par::alloc::Gapped = sim::par::alloc::Gapped;

fn main() -> anyhow::Result<()> {
    let (sets, args): (Vec<String>, Vec<String>) = std::env::args().skip(1).partition(|a| a.contains('='));
    if args.len() < 2 {
        anyhow::bail!("usage: step_rate SCENE PREPARED.h5 [STEPS [THREADS [REPEATS]]]");
    }
    let arg = |k: usize, default: usize| -> anyhow::Result<usize> {
        Ok(args.get(k).map(|s| s.parse()).transpose()?.unwrap_or(default))
    };
    let (steps, threads, repeats) = (arg(2, 2000)?, arg(3, 1)?, arg(4, 5)?);
    let mut overrides = vec![format!("run.threads={threads}"), "record.enabled=false".to_string()];
    overrides.extend(sets);
    let scene = Scene::load(Path::new(&args[0]), &overrides)?;
    let recording = schemas::Recording::open(Path::new(&args[1]))?;
    let mut column = Column::from_recording(scene, &recording, None)?;
    if std::env::var("STEP_RATE_WALLS").as_deref() != Ok("keep") {
        column.world.remove_wall("left wall");
        column.world.remove_wall("right wall");
    }
    // Renumbered as a collapse is, unless STEP_RATE_RENUMBER says otherwise.
    match std::env::var("STEP_RATE_RENUMBER").as_deref() {
        Ok("off") => {}
        Ok(every) => {
            column.world.renumber();
            column.world.set_renumbering(every.parse()?);
        }
        Err(_) => {
            column.world.renumber();
            column.world.set_renumbering(sim::run::column::RENUMBER_EVERY_STEPS);
        }
    }
    if std::env::var("STEP_RATE_WORK").as_deref() == Ok("on") {
        column.world.set_work_tracking(true);
    }
    // Work tracking switched on and off every ALTERNATE steps (it does not
    // change the trajectory), each half timed apart: the cost of tracking
    // measured within one run, under the same disturbance.
    const ALTERNATE: usize = 50;
    let alternate = std::env::var("STEP_RATE_WORK").as_deref() == Ok("alternate");
    let mut halves = [std::time::Duration::ZERO; 2];
    let frame_every: usize = match std::env::var("STEP_RATE_FRAME_EVERY") {
        Ok(v) => v.parse()?,
        Err(_) => 0,
    };
    let record = std::env::var("STEP_RATE_RECORD").ok().map(std::path::PathBuf::from);
    if record.is_some() {
        column.world.set_work_tracking(true);
        column.scene.record.enabled = true;
    }
    let start = column.world.clone();
    let mut runs = Vec::new();
    let mut kept = 0;
    let mut frame = schemas::Frame::default();
    let mut inputs = sim::engine::snapshot::ContactInputs::default();
    for _ in 0..repeats {
        column.world = start.clone();
        let t = Instant::now();
        let mut recorder = match &record {
            Some(path) => Some(Recorder::start(path, &column, None, Arc::new(AtomicBool::new(false)))?),
            None => None,
        };
        if let Some(r) = recorder.as_mut() {
            r.phase_started(Phase::Collapse, &column.scene.collapse.clone(), &column.world);
        }
        // Time the simulation's thread spends in the recorder (building and
        // handing over frames), and closing the file.
        let mut recording = t.elapsed();
        let w = &mut column.world;
        let mut timed = || -> anyhow::Result<()> {
            for k in 1..=steps {
                if alternate {
                    let on = (k - 1) / ALTERNATE % 2 == 1;
                    w.set_work_tracking(on);
                    let t = Instant::now();
                    w.step()?;
                    halves[usize::from(on)] += t.elapsed();
                } else {
                    w.step()?;
                }
                if let Some(r) = recorder.as_mut() {
                    let t = Instant::now();
                    r.stepped(Phase::Collapse, w.time, w);
                    recording += t.elapsed();
                }
                if frame_every > 0 && k % frame_every == 0 {
                    // The simulation thread's half, as the recorder builds it.
                    sim::engine::snapshot::fill_frame_deferred(w, 1, w.time, &mut frame, &mut inputs);
                    kept += inputs.bytes();
                }
            }
            Ok(())
        };
        timed()?;
        let closing = Instant::now();
        if let Some(r) = recorder {
            r.finish(
                schemas::Status::Completed,
                &column.world,
                schemas::RunSummary::default(),
            )?;
        }
        let closing = closing.elapsed();
        let seconds = t.elapsed().as_secs_f64();
        runs.push((seconds, column.world.clone(), recording, closing));
    }
    runs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (seconds, w, recording, closing) = &runs[runs.len() / 2];
    let n = w.discs.len() as f64;
    let rate = steps as f64 * n / seconds;
    let per = |d: std::time::Duration| d.as_secs_f64() / (steps as f64 * n) * 1e9;
    let checksum = sim::engine::checksum::state(w);
    println!(
        "{} discs, {steps} steps, {threads} thread(s): median {:.3} s = {:.2} M particle-steps/s \
         (fastest {:.2} M; runs {:.3}..{:.3} s)",
        w.discs.len(),
        seconds,
        rate / 1e6,
        steps as f64 * n / runs[0].0 / 1e6,
        runs[0].0,
        runs[runs.len() - 1].0
    );
    println!(
        "ns per particle-step: integration {:.1}, neighbour {:.1}, forces {:.1}; list builds {}, pairs {}, \
         contacts {}",
        per(w.times.integration),
        per(w.times.neighbour),
        per(w.times.forces),
        w.list().builds - start.list().builds,
        w.list().pairs.len(),
        w.contact_count()
    );
    if w.share_busy().len() > 1 {
        // Each thread's time in its shares, against the integration and
        // force phases' (the step's team passes and its serial sums and
        // checks): the rest is the thread's wait.
        let phases = per(w.times.integration + w.times.forces);
        let busy: Vec<String> = w
            .share_busy()
            .iter()
            .zip(start.share_busy())
            .map(|(b, b0)| {
                let b = per(*b - b0);
                format!("{b:.1} (waits {:.1})", phases - b)
            })
            .collect();
        println!(
            "ns per particle-step in the threads' shares of the passes: {}",
            busy.join(", ")
        );
    }
    if record.is_some() {
        println!(
            "recorder: {:.1} ms on the simulation's thread while stepping, {:.1} ms closing the file",
            recording.as_secs_f64() * 1e3,
            closing.as_secs_f64() * 1e3
        );
    }
    if frame_every > 0 {
        println!("frames every {frame_every} steps ({kept} bytes of contact inputs copied in all)");
    }
    if w.dissipated.normal_damping != 0.0 || w.dissipated.friction != 0.0 {
        let d = &w.dissipated;
        println!(
            "dissipated: damping {:e} ({:016x}), friction {:e} ({:016x}), drag {:e} ({:016x})",
            d.normal_damping,
            d.normal_damping.to_bits(),
            d.friction,
            d.friction.to_bits(),
            d.drag,
            d.drag.to_bits()
        );
    }
    if alternate {
        println!(
            "work tracking, alternating every {ALTERNATE} steps: on/off {:.4} ({:.3} s on, {:.3} s off)",
            halves[1].as_secs_f64() / halves[0].as_secs_f64(),
            halves[1].as_secs_f64(),
            halves[0].as_secs_f64()
        );
    }
    println!("checksum {checksum:016x}");
    Ok(())
}
