//! `sim run`: one scene, prepared and collapsed, recorded to one file.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use clap::Args;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use schemas::{RunSummary, Status};
use sim::engine::world::World;
use sim::run::column::{Column, Observer, Outcome, Phase, PhaseOutcome, RunError, effective_threads};
use sim::run::recorder::Recorder;
use sim::run::scene::{PhaseSettings, Scene};

use crate::progress::Progress;
use crate::stop_flag;

/// The arguments of `sim run`.
#[derive(Args)]
pub struct RunArgs {
    /// Scene file (TOML).
    pub scene: PathBuf,
    /// Recording (HDF5); default out/<scene name>.h5. Sidecars go beside it.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Start the collapse from the preparation recorded in this file
    /// (its `prepared` checkpoint, or --frame) instead of preparing anew.
    #[arg(long, value_name = "PREPARED.h5")]
    pub from: Option<PathBuf>,
    /// With --from: the preparation frame to start from (it must hold its contacts).
    #[arg(long, requires = "from")]
    pub frame: Option<usize>,
    /// Override a scene entry, e.g. --set contact.friction=0.3 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Worker threads (0 = every core); same as --set run.threads=N.
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress display.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Runs one scene: exit 0 completed, 1 numerical failure or I/O error, 2
/// bad input, 3 not at rest in time, 130 interrupted.
pub fn run(mut args: RunArgs) -> ExitCode {
    if let Some(t) = args.threads {
        args.overrides.push(format!("run.threads={t}"));
    }
    let scene = match Scene::load(&args.scene, &args.overrides) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let output = args.output.clone().unwrap_or_else(|| {
        let stem = args
            .scene
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or("run".into());
        PathBuf::from("out").join(format!("{stem}.h5"))
    });
    if let Some(from) = &args.from {
        let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
            (Ok(a), Ok(b)) => a == b,
            _ => false,
        };
        if same(from, &output) {
            eprintln!(
                "error: the output {} is the --from file: the run would replace the preparation it starts from; choose another -o",
                output.display()
            );
            return ExitCode::from(2);
        }
    }
    let threads = effective_threads(scene.run.threads);
    let scene_text = scene.to_toml();
    let prepared = match &args.from {
        None => None,
        Some(from) => match schemas::Recording::open(from) {
            Ok(r) => Some(r),
            Err(e) => {
                eprintln!("error: --from: {e}");
                return ExitCode::from(2);
            }
        },
    };
    let built = match &prepared {
        None => Column::new(scene),
        Some(rec) => Column::from_recording(scene, rec, args.frame),
    };
    let mut column = match built {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    announce(&args, &column, threads);
    let prepared_from = args.from.as_ref().map(|p| match args.frame {
        Some(k) => format!("{} (frame {k})", p.display()),
        None => format!("{} (checkpoint prepared)", p.display()),
    });
    if let Some(p) = &prepared_from {
        eprintln!("starting the collapse from {p}");
    }
    let stop = stop_flag();
    let recorder = if column.scene.record.enabled {
        column.world.set_work_tracking(true);
        match Recorder::start(&output, &column, prepared_from, stop.clone()) {
            Ok(r) => Some(r),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        }
    } else {
        None
    };
    let mut observer = RunObserver {
        progress: Progress::new(args.quiet, column.scene.column.half_width),
        recorder,
        stop,
    };
    let result = if prepared.is_some() {
        column.run_prepared(&mut observer)
    } else {
        column.run(&mut observer)
    };
    observer.progress.finish();
    let stopped = observer.stop.load(Ordering::Relaxed);
    let (status, summary, mut code) = ending(&result, stopped);
    if let Err(e) = &result {
        eprintln!("error: {e}");
    }
    if let Some(recorder) = observer.recorder.take() {
        let path = recorder.path().to_path_buf();
        match recorder.finish(status.clone(), &column.world, summary) {
            Ok(()) => {
                let (x3, x2) = schemas::xdmf::sidecar_paths(&path);
                eprintln!(
                    "recorded {} (status {}), sidecars {} and {}",
                    path.display(),
                    status.text(),
                    x3.display(),
                    x2.display()
                );
            }
            Err(e) => {
                eprintln!("error: {e}");
                code = ExitCode::from(1);
            }
        }
    }
    if let Ok(outcome) = &result {
        print_summary(outcome);
        if column.scene.output.final_csv
            && let Err(code) = write_final_state(&output, &column, outcome, &scene_text)
        {
            return code;
        }
    }
    code
}

/// What the run is about to do, on stderr: the scene, the grains, the law,
/// the threads and the time step (with the chooser's warning).
fn announce(args: &RunArgs, column: &Column, threads: usize) {
    let w = &column.world;
    eprintln!(
        "scene {}: {} grains of {} disc(s) ({} discs), R0 = {}, law {}, {} thread(s)",
        args.scene.display(),
        w.grains.len(),
        column.scene.column.discs_per_grain,
        w.discs.len(),
        column.scene.column.half_width,
        column.scene.contact.law.name(),
        threads
    );
    match &column.dt_choice {
        Some(choice) => {
            eprintln!("time step chosen: {choice}");
            if let Some(w) = choice.margin_warning() {
                eprintln!("warning: {w}");
            }
        }
        None => eprintln!("time step fixed by the scene: dt = {:.4e}", w.settings().dt),
    }
}

/// The recording's status and summary and the exit code of a run's result
/// (`stopped`: a signal asked it to stop).
fn ending(result: &Result<Outcome, RunError>, stopped: bool) -> (Status, RunSummary, ExitCode) {
    match result {
        Ok(o) => (
            Status::Completed,
            RunSummary {
                initial_height: Some(o.initial_height),
                aspect_ratio: Some(o.aspect_ratio),
                preparation_stop: o.preparation.map(|p| p.reason.describe().to_string()),
                collapse_stop: Some(o.collapse.reason.describe().to_string()),
                runout: Some(o.runout),
                final_height: Some(o.final_height),
                wall_seconds: Some(o.wall_seconds),
            },
            ExitCode::SUCCESS,
        ),
        Err(RunError::Interrupted { .. }) if stopped => {
            (Status::Interrupted, RunSummary::default(), ExitCode::from(130))
        }
        Err(e) => {
            let code = match e {
                RunError::TimeLimit { .. } => ExitCode::from(3),
                RunError::Setup(_) => ExitCode::from(2),
                _ => ExitCode::from(1),
            };
            (Status::Failed(e.to_string()), RunSummary::default(), code)
        }
    }
}

/// `output.final_csv`: the final state as CSV and the summary as TOML beside
/// the recording.
fn write_final_state(output: &Path, column: &Column, outcome: &Outcome, scene_text: &str) -> Result<(), ExitCode> {
    let csv = output.with_extension("csv");
    let summary = output.with_extension("summary.toml");
    let written = sim::run::output::write_final_state(&csv, &column.world).and_then(|_| {
        sim::run::output::write_atomically(&summary, |f| {
            f.write_all(sim::run::output::summary_toml(outcome, scene_text).as_bytes())
        })
    });
    if let Err(e) = written {
        eprintln!("error: cannot write {}: {e}", csv.display());
        return Err(ExitCode::from(1));
    }
    eprintln!("wrote {} and {}", csv.display(), summary.display());
    Ok(())
}

/// The progress display, the recorder and the stop flag, as one observer.
struct RunObserver {
    progress: Progress,
    recorder: Option<Recorder>,
    stop: Arc<AtomicBool>,
}

impl Observer for RunObserver {
    fn phase_started(&mut self, phase: Phase, settings: &PhaseSettings, world: &World) {
        self.progress.phase_started(phase, settings, world);
        if let Some(r) = &mut self.recorder {
            r.phase_started(phase, settings, world);
        }
    }
    fn stepped(&mut self, phase: Phase, t: f64, world: &World) {
        self.progress.stepped(phase, t, world);
        if let Some(r) = &mut self.recorder {
            r.stepped(phase, t, world);
        }
    }
    fn phase_ended(&mut self, phase: Phase, outcome: &PhaseOutcome, world: &World) {
        if let Some(r) = &mut self.recorder {
            r.phase_ended(phase, outcome, world);
        }
    }
    fn should_stop(&self) -> bool {
        self.stop.load(Ordering::Relaxed) || self.recorder.as_ref().is_some_and(|r| r.should_stop())
    }
}

fn print_summary(o: &Outcome) {
    let total = o.times.integration + o.times.neighbour + o.times.forces;
    let share = |d: Duration| 100.0 * d.as_secs_f64() / total.as_secs_f64().max(1e-12);
    println!(
        "N          {} grains ({} discs, N_l = {})",
        o.grains, o.discs, o.discs_per_grain
    );
    println!("R0         {:.4}", o.half_width);
    println!("H0         {:.4}", o.initial_height);
    println!("a = H0/R0  {:.4}", o.aspect_ratio);
    println!(
        "R∞/R0      {:.4}   ((R∞−R0)/R0 = {:.4})",
        o.runout / o.half_width,
        (o.runout - o.half_width) / o.half_width
    );
    println!(
        "H∞/R0      {:.4}   (H∞/H0 = {:.4})",
        o.final_height / o.half_width,
        o.final_height / o.initial_height
    );
    match &o.preparation {
        Some(p) => println!(
            "prepared   {:.3} time units ({} steps), {}",
            p.duration,
            p.steps,
            p.reason.describe()
        ),
        None => println!("prepared   in an earlier run (--from)"),
    }
    println!(
        "collapsed  {:.3} time units ({} steps), {}",
        o.collapse.duration,
        o.collapse.steps,
        o.collapse.reason.describe()
    );
    println!(
        "steps      {} (dt = {:.4e}), {} neighbour-list builds",
        o.steps, o.dt, o.neighbour_builds
    );
    if o.sleep.fell > 0 {
        let s = &o.sleep;
        println!(
            "sleep      {} falls asleep, {} wakes, {} of {} grains asleep at the end; {:.1} % of grain-steps asleep",
            s.fell,
            s.woke,
            s.asleep,
            o.grains,
            100.0 * s.asleep_grain_steps as f64 / (o.steps as f64 * o.grains as f64).max(1.0)
        );
    }
    println!(
        "wall time  {:.2} s, {:.3e} particle-steps/s",
        o.wall_seconds, o.particle_steps_per_second
    );
    println!(
        "breakdown  forces {:.0} %, neighbour search {:.0} %, integration {:.0} %",
        share(o.times.forces),
        share(o.times.neighbour),
        share(o.times.integration)
    );
}
