//! `sim`: runs column scenes.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use schemas::{RunSummary, Status};
use signal_hook::consts::{SIGINT, SIGTERM};
use sim::engine::world::World;
use sim::run::column::{Column, Observer, Outcome, Phase, PhaseOutcome, RunError, effective_threads};
use sim::run::recorder::Recorder;
use sim::run::scene::{PhaseSettings, Scene};

/// A page left free after each large allocation (see `sim::par::alloc`).
#[global_allocator]
static ALLOC: sim::par::alloc::Gapped = sim::par::alloc::Gapped;

/// Two-dimensional DEM simulator of granular column collapse.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Prepare a column, remove its walls and follow the collapse until rest,
    /// recording the run to one HDF5 file with XDMF sidecars for ParaView.
    Run {
        /// Scene file (TOML).
        scene: PathBuf,
        /// Recording (HDF5); default out/<scene name>.h5. Sidecars go beside it.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Start the collapse from the preparation recorded in this file
        /// (its `prepared` checkpoint, or --frame) instead of preparing anew.
        #[arg(long, value_name = "PREPARED.h5")]
        from: Option<PathBuf>,
        /// With --from: the preparation frame to start from (it must hold its contacts).
        #[arg(long, requires = "from")]
        frame: Option<usize>,
        /// Override a scene entry, e.g. --set contact.friction=0.3 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// Worker threads (0 = every core); same as --set run.threads=N.
        #[arg(long)]
        threads: Option<usize>,
        /// No progress display.
        #[arg(short, long)]
        quiet: bool,
    },
    /// Expand a sweep (a base scene over lists of values) into runs and execute them: each
    /// run its own scene, recording and log in one folder with an index of runs. Finished
    /// runs are skipped, so a sweep resumes; a failed run does not stop the others.
    Sweep {
        /// Sweep file (TOML): name, base, [set], [vary], [[grid]].
        sweep: PathBuf,
        /// Output folder; default out/<sweep name>.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Print the runs with their state (read from the folder, nothing written) and exit.
        #[arg(long)]
        list: bool,
        /// Execute run I only (for a job array: --index $SLURM_ARRAY_TASK_ID).
        #[arg(long, value_name = "I", conflicts_with = "list")]
        index: Option<usize>,
        /// Cores to use in all (0 = every core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Runs at a time (default: as many as cores, fewer when fewer runs are left; the
        /// cores are shared out between them).
        #[arg(long)]
        jobs: Option<usize>,
        /// Only the runs with this varied value, e.g. --only seed=1 (repeatable: all must hold).
        #[arg(long, value_name = "KEY=VALUE")]
        only: Vec<String>,
    },
}

/// Exit codes: 0 completed, 1 numerical failure or I/O error, 2 bad input,
/// 3 not at rest in time, 130 interrupted (SIGINT or SIGTERM).
fn main() -> ExitCode {
    // Like any Unix filter: a closed pipe (`| head`) ends the program quietly.
    // SAFETY: restoring the default disposition of SIGPIPE before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            scene,
            output,
            from,
            frame,
            mut overrides,
            threads,
            quiet,
        } => {
            if let Some(t) = threads {
                overrides.push(format!("run.threads={t}"));
            }
            run(RunArgs {
                path: scene,
                output,
                from,
                frame,
                overrides,
                quiet,
            })
        }
        Command::Sweep {
            sweep,
            output,
            list,
            index,
            threads,
            jobs,
            only,
        } => sweep_command(&sweep, output, list, index, threads, jobs, &only),
    }
}

fn sweep_command(
    path: &std::path::Path,
    output: Option<PathBuf>,
    list: bool,
    index: Option<usize>,
    threads: usize,
    jobs: Option<usize>,
    only: &[String],
) -> ExitCode {
    use sim::run::sweep::{Ended, RunState, Sweep, execute, state, write_shared};
    let sweep = match Sweep::load(path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let mut wanted = Vec::new();
    for o in only {
        match o.split_once('=') {
            Some((k, v)) if sweep.keys.iter().any(|key| key == k.trim()) => wanted.push((k.trim(), v.trim())),
            _ => {
                eprintln!(
                    "error: --only {o}: expected KEY=VALUE with KEY one of the varied keys ({})",
                    sweep.keys.join(", ")
                );
                return ExitCode::from(2);
            }
        }
    }
    let selected = |r: &sim::run::sweep::Run| {
        wanted
            .iter()
            .all(|(k, v)| r.values.iter().any(|(key, value)| key == k && value == v))
    };
    let dir = output.unwrap_or_else(|| PathBuf::from("out").join(&sweep.name));
    let states: Vec<RunState> = sweep.runs.iter().map(|r| state(r, &dir)).collect();
    if list {
        println!("{} runs of sweep {} in {}", sweep.runs.len(), sweep.name, dir.display());
        for (r, st) in sweep.runs.iter().zip(&states) {
            println!("{:>5}  {}  {:<10}  {}", r.index, r.stem(), st.describe(), r.describe());
        }
        return ExitCode::SUCCESS;
    }
    let prepared = std::fs::create_dir_all(&dir)
        .and_then(|_| write_shared(&dir.join("index.csv"), sweep.index_csv().as_bytes()))
        .and_then(|_| std::fs::read(path))
        .and_then(|text| write_shared(&dir.join("sweep.toml"), &text));
    if let Err(e) = prepared {
        eprintln!("error: cannot write the sweep folder {}: {e}", dir.display());
        return ExitCode::from(1);
    }
    let todo: Vec<usize> = match index {
        Some(i) if i >= sweep.runs.len() => {
            eprintln!(
                "error: --index {i} is out of range: sweep {} has runs 0..={}",
                sweep.name,
                sweep.runs.len().saturating_sub(1)
            );
            return ExitCode::from(2);
        }
        Some(i) if states[i] == RunState::Completed => {
            eprintln!(
                "run {i} ({}) is already completed in {}",
                sweep.runs[i].describe(),
                dir.display()
            );
            return ExitCode::SUCCESS;
        }
        Some(i) => vec![i],
        None => (0..sweep.runs.len())
            .filter(|&i| states[i] != RunState::Completed && selected(&sweep.runs[i]))
            .collect(),
    };
    let skipped = match index {
        Some(_) => 0,
        None => (0..sweep.runs.len())
            .filter(|&i| states[i] == RunState::Completed && selected(&sweep.runs[i]))
            .count(),
    };
    let cores = effective_threads(threads);
    let jobs = jobs.unwrap_or(cores).clamp(1, todo.len().max(1));
    let per_run = (cores / jobs).max(1);
    eprintln!(
        "sweep {}: {} runs in {}, {} to do, {skipped} already completed; {jobs} at a time, {per_run} thread(s) each",
        sweep.name,
        sweep.runs.len(),
        dir.display(),
        todo.len()
    );
    let program = match std::env::current_exe() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: cannot find this program to start runs: {e}");
            return ExitCode::from(1);
        }
    };
    let stop = stop_flag();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let total = todo.len();
    let report = |run: &sim::run::sweep::Run, ended: &Ended, seconds: f64| {
        let k = done.fetch_add(1, Ordering::Relaxed) + 1;
        let what = match ended {
            Ended::Completed => "completed".to_string(),
            Ended::Interrupted => "interrupted".to_string(),
            Ended::Failed(why) => format!("FAILED ({why})"),
        };
        eprintln!(
            "[{k}/{total}] {} {what} in {seconds:.1} s: {}",
            run.stem(),
            run.describe()
        );
    };
    let results = execute(&sweep, &dir, &todo, &program, (jobs, per_run), &stop, &report);
    let count = |f: fn(&Ended) -> bool| results.iter().filter(|r| f(&r.1)).count();
    let (completed, failed, interrupted) = (
        count(|e| *e == Ended::Completed),
        count(|e| matches!(e, Ended::Failed(_))),
        count(|e| *e == Ended::Interrupted),
    );
    let not_started = total - results.len();
    eprintln!(
        "sweep {}: {completed} completed, {skipped} skipped (already completed), {failed} failed, \
         {interrupted} interrupted, {not_started} not started; index {}",
        sweep.name,
        dir.join("index.csv").display()
    );
    if failed > 0 {
        ExitCode::from(1)
    } else if interrupted > 0 || not_started > 0 || stop.load(Ordering::Relaxed) {
        ExitCode::from(130)
    } else {
        ExitCode::SUCCESS
    }
}

struct RunArgs {
    path: PathBuf,
    output: Option<PathBuf>,
    from: Option<PathBuf>,
    frame: Option<usize>,
    overrides: Vec<String>,
    quiet: bool,
}

/// SIGINT and SIGTERM set the flag (the run stops at the next step and the
/// recording closes as "interrupted"); a second SIGINT exits at once.
fn stop_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    for signal in [SIGINT, SIGTERM] {
        let _ = signal_hook::flag::register_conditional_shutdown(signal, 130, flag.clone());
        let _ = signal_hook::flag::register(signal, flag.clone());
    }
    flag
}

fn run(args: RunArgs) -> ExitCode {
    let scene = match Scene::load(&args.path, &args.overrides) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let output = args.output.clone().unwrap_or_else(|| {
        let stem = args
            .path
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
        args.path.display(),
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

/// Progress bar on a terminal: phase, simulated time, an upper bound of the ETA.
struct Progress {
    bar: ProgressBar,
    last: Instant,
    max_time: f64,
    /// R0, for the aspect ratio printed when the walls are removed.
    half_width: f64,
}

impl Progress {
    fn new(quiet: bool, half_width: f64) -> Self {
        let target = if quiet || !std::io::stderr().is_terminal() {
            ProgressDrawTarget::hidden()
        } else {
            ProgressDrawTarget::stderr()
        };
        let bar = ProgressBar::with_draw_target(Some(1000), target);
        bar.set_style(
            ProgressStyle::with_template("{prefix:>12} [{bar:30}] {msg} (ETA ≤ {eta})")
                .expect("valid template")
                .progress_chars("=> "),
        );
        Progress {
            bar,
            last: Instant::now(),
            max_time: 1.0,
            half_width,
        }
    }
    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Observer for Progress {
    fn phase_started(&mut self, phase: Phase, settings: &PhaseSettings, world: &World) {
        if phase == Phase::Collapse {
            let h0 = sim::run::column::top(world);
            let a = h0 / self.half_width;
            self.bar
                .suspend(|| eprintln!("prepared: H0 = {h0:.4}, a = H0/R0 = {a:.4}; walls removed at t = 0"));
        }
        self.max_time = settings.duration.unwrap_or(settings.max_time);
        self.bar.reset();
        self.bar.set_prefix(phase.name());
    }
    fn stepped(&mut self, _phase: Phase, t: f64, world: &World) {
        if !world.steps.is_multiple_of(64) || self.last.elapsed() < Duration::from_millis(100) {
            return;
        }
        self.last = Instant::now();
        self.bar.set_position((1000.0 * t / self.max_time).min(1000.0) as u64);
        self.bar
            .set_message(format!("t = {t:.3}, KE = {:.3e}", world.last.kinetic()));
    }
}
