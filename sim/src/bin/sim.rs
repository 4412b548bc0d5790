//! `sim`: runs column scenes.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use sim::column::{Column, Observer, Outcome, Phase, RunError, effective_threads};
use sim::scene::{PhaseSettings, Scene};
use sim::world::World;

/// Two-dimensional DEM simulator of granular column collapse.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Prepare a column, remove its walls and follow the collapse until rest.
    Run {
        /// Scene file (TOML).
        scene: PathBuf,
        /// Output file (final-state CSV); default out/<scene name>.csv.
        #[arg(short, long)]
        output: Option<PathBuf>,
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
}

/// Exit codes: 0 completed, 1 numerical failure or I/O error, 2 bad input, 3 not at rest in time.
fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            scene,
            output,
            mut overrides,
            threads,
            quiet,
        } => {
            if let Some(t) = threads {
                overrides.push(format!("run.threads={t}"));
            }
            run(scene, output, &overrides, quiet)
        }
    }
}

fn run(path: PathBuf, output: Option<PathBuf>, overrides: &[String], quiet: bool) -> ExitCode {
    let scene = match Scene::load(&path, overrides) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let output = output.unwrap_or_else(|| {
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or("run".into());
        PathBuf::from("out").join(format!("{stem}.csv"))
    });
    let threads = effective_threads(scene.run.threads);
    let pool = match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: cannot start {threads} worker threads: {e}");
            return ExitCode::from(1);
        }
    };
    let scene_text = scene.to_toml();
    pool.install(|| {
        let mut column = match Column::new(scene) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        };
        let w = &column.world;
        eprintln!(
            "scene {}: {} grains of {} disc(s) ({} discs), R0 = {}, law {}, {} thread(s)",
            path.display(),
            w.grains.len(),
            column.scene.column.discs_per_grain,
            w.discs.len(),
            column.scene.column.half_width,
            column.scene.contact.law.name(),
            threads
        );
        match &column.dt_choice {
            Some(choice) => eprintln!("time step chosen: {choice}"),
            None => eprintln!("time step fixed by the scene: dt = {:.4e}", w.settings().dt),
        }
        let mut progress = Progress::new(quiet, column.scene.column.half_width);
        let result = column.run(&mut progress);
        progress.finish();
        match result {
            Ok(outcome) => {
                print_summary(&outcome);
                if column.scene.output.final_csv {
                    let summary = output.with_extension("summary.toml");
                    let written = sim::output::write_final_state(&output, &column.world).and_then(|_| {
                        sim::output::write_atomically(&summary, |f| {
                            f.write_all(sim::output::summary_toml(&outcome, &scene_text).as_bytes())
                        })
                    });
                    if let Err(e) = written {
                        eprintln!("error: cannot write {}: {e}", output.display());
                        return ExitCode::from(1);
                    }
                    eprintln!("wrote {} and {}", output.display(), summary.display());
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                eprintln!("nothing was written: the run did not complete");
                match e {
                    RunError::TimeLimit { .. } => ExitCode::from(3),
                    RunError::Setup(_) => ExitCode::from(2),
                    RunError::Numerical { .. } => ExitCode::from(1),
                }
            }
        }
    })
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
    println!(
        "prepared   {:.3} time units, {}",
        o.preparation.duration,
        o.preparation.reason.describe()
    );
    println!(
        "collapsed  {:.3} time units, {}",
        o.collapse.duration,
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
            let h0 = sim::column::top(world);
            let a = h0 / self.half_width;
            self.bar
                .suspend(|| eprintln!("prepared: H0 = {h0:.4}, a = H0/R0 = {a:.4}; walls removed at t = 0"));
        }
        self.max_time = settings.duration.unwrap_or(settings.max_time);
        self.bar.reset();
        self.bar.set_prefix(phase.name());
    }
    fn stepped(&mut self, _phase: Phase, t: f64, world: &World) {
        if world.steps % 64 != 0 || self.last.elapsed() < Duration::from_millis(100) {
            return;
        }
        self.last = Instant::now();
        self.bar.set_position((1000.0 * t / self.max_time).min(1000.0) as u64);
        self.bar
            .set_message(format!("t = {t:.3}, KE = {:.3e}", world.last.kinetic()));
    }
}
