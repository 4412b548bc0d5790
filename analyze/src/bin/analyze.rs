//! `analyze`: measurements and figures from recorded runs.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use schemas::Recording;

use analyze::summary::{self, FrontOptions};
use analyze::table::Table;

/// Measurements of recorded granular column collapses.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Where a table goes besides the terminal.
#[derive(clap::Args, Clone)]
struct TableOutput {
    /// Also write the table as CSV.
    #[arg(long, value_name = "FILE.csv")]
    csv: Option<PathBuf>,
    /// Also write the table as JSON.
    #[arg(long, value_name = "FILE.json")]
    json: Option<PathBuf>,
}

/// Thresholds of the static/flowing classification.
#[derive(clap::Args, Clone)]
struct MotionArgs {
    /// A static grain has moved less than this since t = 0 (units of the mean diameter d̄).
    #[arg(long, default_value_t = analyze::motion::Thresholds::default().displacement)]
    displacement: f64,
    /// A static grain is slower than this (units of sqrt(g·d̄)).
    #[arg(long, default_value_t = analyze::motion::Thresholds::default().speed)]
    speed: f64,
}

impl MotionArgs {
    fn thresholds(&self) -> anyhow::Result<analyze::motion::Thresholds> {
        anyhow::ensure!(
            self.displacement > 0.0 && self.speed > 0.0,
            "--displacement and --speed must be > 0 (given {} and {})",
            self.displacement,
            self.speed
        );
        Ok(analyze::motion::Thresholds {
            displacement: self.displacement,
            speed: self.speed,
        })
    }
}

/// Which collapse frames a time-resolved command uses.
#[derive(clap::Args, Clone)]
struct FrameChoice {
    /// The frames nearest these collapse times (comma-separated).
    #[arg(long, value_delimiter = ',')]
    times: Vec<f64>,
    /// A frame every this much collapse time (T); first and last frames always.
    #[arg(long, default_value_t = 0.5)]
    every: f64,
}

impl FrameChoice {
    /// Checks the options, before any file is opened.
    fn check(&self) -> anyhow::Result<()> {
        anyhow::ensure!(self.every > 0.0, "--every must be > 0, not {}", self.every);
        Ok(())
    }

    fn frames(&self, rec: &Recording) -> anyhow::Result<Vec<usize>> {
        self.check()?;
        let frames = analyze::profile::choose_frames(rec, &self.times, Some(self.every));
        anyhow::ensure!(
            !frames.is_empty(),
            "{}: no collapse frame recorded (the run ended during its preparation)",
            rec.path().display()
        );
        Ok(frames)
    }
}

#[derive(Subcommand, Clone)]
enum Command {
    /// N, R0, H0, a, runout (raw, R∞/R0, (R∞−R0)/R0), robust fronts, H∞, time to rest, energy closure.
    Summary {
        /// Recorded runs (HDF5).
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Bin width of the robust front (length; one mean diameter by default).
        #[arg(long, default_value_t = analyze::MEAN_DIAMETER)]
        front_bin: f64,
        /// Empty width that ends the deposit for the robust front (length; two mean diameters by default).
        #[arg(long, default_value_t = 2.0 * analyze::MEAN_DIAMETER)]
        front_gap: f64,
        /// Measure runout, fronts and height at the collapse frame nearest this time (time; the
        /// final frame by default); the column `time` gives the frame's time.
        #[arg(long)]
        at: Option<f64>,
        /// Print where each run came from instead: the engine's commit (and whether its tree
        /// was dirty), build profile, vector path, host CPU, threads, start time, command line.
        #[arg(long)]
        provenance: bool,
        #[command(flatten)]
        out: TableOutput,
    },
    /// Free-surface profiles h(x, t) of the collapse (first and last frames always included).
    Profile {
        /// Recorded runs (HDF5); with several, each is analysed in turn and output files get `-<run>` added.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Profile the frames nearest these collapse times (comma-separated).
        #[arg(long, value_delimiter = ',')]
        times: Vec<f64>,
        /// Profile a frame every this much collapse time.
        #[arg(long)]
        every: Option<f64>,
        /// Bin width along x (length; one mean diameter by default).
        #[arg(long, default_value_t = analyze::MEAN_DIAMETER)]
        bin: f64,
        /// Average each occupied bin with this many occupied bins on each side (0: none).
        #[arg(long, default_value_t = 0)]
        smooth: usize,
        /// Figure overlaying the profiles (.png or .svg).
        #[arg(long, value_name = "FILE.png|FILE.svg")]
        plot: Option<PathBuf>,
        #[command(flatten)]
        out: TableOutput,
    },
    /// Runout against a on log–log axes: exponent p ± standard error, prefactor, R², residual
    /// spread and number of runs, per grain shape N_l, friction μ and contact law; seeds of one R0 shown
    /// as their mean with error bars.
    Fit {
        /// Recorded runs (HDF5), or one table written by `analyze summary --csv`.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// Which runout to fit.
        #[arg(long, value_enum, default_value_t = analyze::fit::Runout::Excess)]
        runout: analyze::fit::Runout,
        /// Also fit two power laws, below and above a break point chosen by least squares.
        #[arg(long)]
        two_regime: bool,
        /// Log–log figure of the runs and the fitted lines, exponents in the legend (.png or .svg).
        #[arg(long, value_name = "FILE.png|FILE.svg")]
        plot: Option<PathBuf>,
        #[command(flatten)]
        out: TableOutput,
    },
    /// A picture of the grains (discs to scale, rods as rods) at a time, or a numbered series.
    Snapshot {
        /// A recorded run (HDF5).
        file: PathBuf,
        /// The frame nearest this time (time since wall removal; preparation times are ≤ 0).
        #[arg(long, allow_hyphen_values = true)]
        time: Option<f64>,
        /// A numbered series: the collapse frames nearest every this much time.
        #[arg(long, conflicts_with = "time")]
        every: Option<f64>,
        /// Colour by speed, by grain, or static against flowing.
        #[arg(long, value_enum, default_value_t = analyze::snapshot::Colour::Speed)]
        colour: analyze::snapshot::Colour,
        /// Picture (.png or .svg); a series is numbered NAME-0000.png, NAME-0001.png, …
        #[arg(short, long)]
        output: PathBuf,
    },
    /// The failure plane: static and flowing grains, a straight-line fit of the static zone's
    /// boundary on each side, its angle and how it evolves, the static area.
    Failure {
        /// Recorded runs (HDF5); with several, each is analysed in turn and output files get `-<run>` added.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        #[command(flatten)]
        frames: FrameChoice,
        /// Row height of the boundary (length; the run's mean diameter by default).
        #[arg(long)]
        row: Option<f64>,
        #[command(flatten)]
        motion: MotionArgs,
        /// Picture of the last chosen frame, static and flowing grains coloured, planes drawn.
        #[arg(long, value_name = "FILE.png|FILE.svg")]
        plot: Option<PathBuf>,
        #[command(flatten)]
        out: TableOutput,
    },
    /// Free fall: for each grain the first time it loses all contacts above the deposit and for
    /// how long, where it left, and the detached fraction against time.
    Detachment {
        /// Recorded runs (HDF5); with several, each is analysed in turn and output files get `-<run>` added.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Also write the detached fraction against time as CSV.
        #[arg(long, value_name = "FILE.csv")]
        history_csv: Option<PathBuf>,
        /// Figure of the detached fraction against time.
        #[arg(long, value_name = "FILE.png|FILE.svg")]
        plot: Option<PathBuf>,
        /// Table of the grains that detached (all of them; the terminal shows the first 20).
        #[command(flatten)]
        out: TableOutput,
    },
    /// Rod orientation: nematic order S(t) with its director, overall and in the flowing layer,
    /// alignment with the floor, the distribution of axes.
    Orientation {
        /// Recorded runs of rods (HDF5); with several, each in turn, output files get `-<run>` added.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        #[command(flatten)]
        frames: FrameChoice,
        #[command(flatten)]
        motion: MotionArgs,
        /// Bins of the distribution over [0°, 180°).
        #[arg(long, default_value_t = 18)]
        bins: usize,
        /// Also write the distribution of axes (first and last frame) as CSV.
        #[arg(long, value_name = "FILE.csv")]
        distribution_csv: Option<PathBuf>,
        /// Figure of S, S of the flowing rods and the alignment against time.
        #[arg(long, value_name = "FILE.png|FILE.svg")]
        plot: Option<PathBuf>,
        #[command(flatten)]
        out: TableOutput,
    },
    /// The study report of a sweep folder: geometry, runout and final-height tables, fits per
    /// N_l, μ and law (from the fit and from the seeds' scatter), the published 2D laws beside them,
    /// figures (runout, H∞, profiles, failure angle, detachment, rod order), energy closure.
    Report {
        /// Sweep folder (its *.h5 recordings are measured).
        dir: PathBuf,
        /// Report folder; default DIR/report.
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// Does a rerun reproduce a committed report? Each recording's H0 and R∞/R0 against the
    /// row of the same file name in a report's runs.csv, to every digit, with the engine of
    /// each side. Exit code 1 when any differs or has no row.
    Check {
        /// The committed table (runs.csv of `analyze report`).
        runs_csv: PathBuf,
        /// The rerun's recordings (HDF5), matched by file name.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        #[command(flatten)]
        out: TableOutput,
    },
    /// Kinetic, potential and dissipated energy against time, and the budget's closure.
    Energy {
        /// Recorded runs (HDF5); with several, each is analysed in turn and output files get `-<run>` added.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Figure of the energies against time (.png or .svg).
        #[arg(long, value_name = "FILE.png|FILE.svg")]
        plot: Option<PathBuf>,
        #[command(flatten)]
        out: TableOutput,
    },
}

fn main() -> ExitCode {
    // Like any Unix filter: a closed pipe (`| head`) ends the program quietly.
    // SAFETY: restoring the default disposition of SIGPIPE before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    match run(Cli::parse().command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn emit(table: &Table, out: &TableOutput, print: bool) -> anyhow::Result<()> {
    if print {
        println!("{}", table.text());
    }
    for (path, json) in [(&out.csv, false), (&out.json, true)] {
        if let Some(p) = path {
            table
                .write(p, json)
                .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", p.display()))?;
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}

/// Writes `table` to a CSV file named on the command line.
fn write_csv(table: &Table, path: &Option<PathBuf>) -> anyhow::Result<()> {
    if let Some(p) = path {
        table
            .write(p, false)
            .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", p.display()))?;
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}

/// The one file of a per-run command (clap requires it; [`per_run`] splits several).
fn one(files: Vec<PathBuf>) -> PathBuf {
    files.into_iter().next().unwrap_or_default()
}

/// `path` with `-<stem of run>` added before its extension.
fn suffixed(path: &Option<PathBuf>, run: &std::path::Path) -> Option<PathBuf> {
    let p = path.as_ref()?;
    let stem = p
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let run = run
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = match p.extension() {
        Some(e) => format!("{stem}-{run}.{}", e.to_string_lossy()),
        None => format!("{stem}-{run}"),
    };
    Some(p.with_file_name(name))
}

/// A per-run command given several files, as one command per file with
/// its output files named after the run; None when there is one file.
fn per_run(command: &Command) -> Option<Vec<Command>> {
    let files = match command {
        Command::Profile { files, .. }
        | Command::Failure { files, .. }
        | Command::Detachment { files, .. }
        | Command::Orientation { files, .. }
        | Command::Energy { files, .. } => files,
        _ => return None,
    };
    if files.len() < 2 {
        return None;
    }
    let split = |f: &PathBuf| {
        let mut c = command.clone();
        let out_of = |out: &mut TableOutput| {
            out.csv = suffixed(&out.csv, f);
            out.json = suffixed(&out.json, f);
        };
        match &mut c {
            Command::Profile { files, plot, out, .. }
            | Command::Failure { files, plot, out, .. }
            | Command::Energy { files, plot, out } => {
                *files = vec![f.clone()];
                *plot = suffixed(plot, f);
                out_of(out);
            }
            Command::Detachment {
                files,
                plot,
                out,
                history_csv,
            } => {
                *files = vec![f.clone()];
                *plot = suffixed(plot, f);
                *history_csv = suffixed(history_csv, f);
                out_of(out);
            }
            Command::Orientation {
                files,
                plot,
                out,
                distribution_csv,
                ..
            } => {
                *files = vec![f.clone()];
                *plot = suffixed(plot, f);
                *distribution_csv = suffixed(distribution_csv, f);
                out_of(out);
            }
            _ => {}
        }
        c
    };
    Some(files.iter().map(split).collect())
}

fn run(command: Command) -> anyhow::Result<()> {
    if let Some(each) = per_run(&command) {
        for c in each {
            if let Command::Profile { files, .. }
            | Command::Failure { files, .. }
            | Command::Detachment { files, .. }
            | Command::Orientation { files, .. }
            | Command::Energy { files, .. } = &c
            {
                println!("== {}", files[0].display());
            }
            run(c)?;
        }
        return Ok(());
    }
    match command {
        Command::Check { runs_csv, files, out } => {
            let comparisons = analyze::reproduce::compare(&runs_csv, &files)?;
            emit(&analyze::reproduce::table(&comparisons), &out, true)?;
            let differ: Vec<&str> = comparisons
                .iter()
                .filter(|c| !c.identical())
                .map(|c| c.file.as_str())
                .collect();
            if differ.is_empty() {
                println!(
                    "all {} runs reproduce {} to every digit",
                    comparisons.len(),
                    runs_csv.display()
                );
                Ok(())
            } else {
                eprintln!(
                    "{} of {} runs differ from {}: {}",
                    differ.len(),
                    comparisons.len(),
                    runs_csv.display(),
                    differ.join(", ")
                );
                std::process::exit(1);
            }
        }
        Command::Report { dir, output } => {
            let out = output.unwrap_or_else(|| dir.join("report"));
            let r = analyze::report::report(&dir, &out)?;
            for (f, why) in &r.left_out {
                eprintln!("left out {f}: {why}");
            }
            println!(
                "report of {} runs ({} left out): {}",
                r.runs.len(),
                r.left_out.len(),
                r.markdown.display()
            );
            Ok(())
        }
        Command::Failure {
            files,
            frames,
            row,
            motion,
            plot,
            out,
        } => {
            let file = one(files);
            use analyze::failure;
            frames.check()?;
            let th = motion.thresholds()?;
            let rec = Recording::open(&file)?;
            let scale = analyze::motion::RunScale::of(&rec)?;
            let row = row.unwrap_or(scale.mean_diameter);
            anyhow::ensure!(row > 0.0, "--row must be > 0, not {row}");
            let zones = frames
                .frames(&rec)?
                .iter()
                .map(|&k| failure::static_zone(&rec, k, scale, th, row))
                .collect::<anyhow::Result<Vec<_>>>()?;
            emit(&failure::table(&zones), &out, true)?;
            let last = zones.last().expect("frames exist");
            println!(
                "static/flowing: moved < {} d̄ and slower than {} sqrt(g·d̄) (d̄ = {:.4}, sqrt(g·d̄) = {:.4}); \
                 boundary rows of {row:.4}",
                th.displacement,
                th.speed,
                scale.mean_diameter,
                scale.speed_unit()
            );
            if let Some(p) = plot {
                let colours = analyze::snapshot::motion_colours(&rec, &last.is_static);
                let (span, height) = analyze::snapshot::extent(&rec, &[last.frame])?;
                let lines = failure::plane_segments(last);
                analyze::snapshot::draw_with(&rec, last.frame, &p, &colours, &lines, span, height)?;
                eprintln!("wrote {} (t = {:.3})", p.display(), last.time);
            }
            Ok(())
        }
        Command::Detachment {
            files,
            history_csv,
            plot,
            out,
        } => {
            let file = one(files);
            use analyze::detachment;
            let rec = Recording::open(&file)?;
            let d = detachment::detachment(&rec)?;
            let falls = detachment::falls_table(&d);
            let mut shown = falls.clone();
            shown.rows.truncate(20);
            println!("{}", shown.text());
            if falls.rows.len() > shown.rows.len() {
                println!(
                    "… {} more rows (--csv writes them all)",
                    falls.rows.len() - shown.rows.len()
                );
            }
            emit(&falls, &out, false)?;
            let history = detachment::history_table(&d);
            write_csv(&history, &history_csv)?;
            let peak = d.history.iter().max_by_key(|h| h.2).copied().unwrap_or_default();
            println!(
                "{} of {} grains detached at least once; largest fraction detached {:.4} at t = {:.3}; from {}",
                d.falls.len(),
                d.grains,
                peak.2 as f64 / d.grains.max(1) as f64,
                peak.1,
                d.source.describe()
            );
            if let Some(p) = plot {
                let series = analyze::plot::Series {
                    name: "detached fraction".into(),
                    points: d
                        .history
                        .iter()
                        .map(|h| (h.1, h.2 as f64 / d.grains.max(1) as f64))
                        .collect(),
                };
                let title = format!("free fall in {}", file.display());
                analyze::plot::line_chart(&p, &title, "t (T)", "fraction of grains detached", &[series])?;
                eprintln!("wrote {}", p.display());
            }
            Ok(())
        }
        Command::Orientation {
            files,
            frames,
            motion,
            bins,
            distribution_csv,
            plot,
            out,
        } => {
            let file = one(files);
            use analyze::orientation;
            anyhow::ensure!(bins > 0, "--bins must be > 0");
            frames.check()?;
            let th = motion.thresholds()?;
            let rec = Recording::open(&file)?;
            orientation::require_rods(&rec)?;
            let scale = analyze::motion::RunScale::of(&rec)?;
            let orders = frames
                .frames(&rec)?
                .iter()
                .map(|&k| orientation::frame_order(&rec, k, scale, th))
                .collect::<anyhow::Result<Vec<_>>>()?;
            emit(&orientation::table(&orders), &out, true)?;
            let dist = orientation::distribution_table(&orders, bins);
            println!("{}", dist.text());
            write_csv(&dist, &distribution_csv)?;
            if let Some(p) = plot {
                use analyze::plot::Series;
                let curve = |name: &str, f: fn(&orientation::FrameOrder) -> f64| Series {
                    name: name.into(),
                    points: orders
                        .iter()
                        .map(|o| (o.time, f(o)))
                        .filter(|p| p.1.is_finite())
                        .collect(),
                };
                let series = [
                    curve("S, all rods", |o| o.all.s),
                    curve("S, flowing rods", |o| o.flowing.s),
                    curve("alignment with the floor <cos 2θ>", |o| o.all.alignment),
                ];
                let title = format!("rod order in {}", file.display());
                analyze::plot::line_chart(&p, &title, "t (T)", "order", &series)?;
                eprintln!("wrote {}", p.display());
            }
            Ok(())
        }
        Command::Summary {
            files,
            front_bin,
            front_gap,
            at,
            provenance,
            out,
        } => {
            anyhow::ensure!(
                front_bin > 0.0 && front_gap > 0.0,
                "--front-bin and --front-gap must be > 0"
            );
            if let Some(t) = at {
                anyhow::ensure!(t.is_finite() && t >= 0.0, "--at must be a collapse time ≥ 0, not {t}");
            }
            let opts = FrontOptions {
                bin: front_bin,
                gap: front_gap,
            };
            let mut rows = Vec::new();
            for f in &files {
                let rec = Recording::open(f)?;
                rows.push(summary::summarize_at(&rec, opts, at)?);
            }
            if provenance {
                return emit(&summary::provenance_table(&rows), &out, true);
            }
            emit(&summary::table(&rows), &out, true)
        }
        Command::Profile {
            files,
            times,
            every,
            bin,
            smooth,
            plot,
            out,
        } => {
            let file = one(files);
            anyhow::ensure!(bin > 0.0, "--bin must be > 0, not {bin}");
            let rec = Recording::open(&file)?;
            let frames = analyze::profile::choose_frames(&rec, &times, every);
            anyhow::ensure!(!frames.is_empty(), "{}: no collapse frame recorded", file.display());
            let profiles = analyze::profile::profiles(&rec, &frames, bin, smooth)?;
            emit(
                &analyze::profile::table(&profiles),
                &out,
                out.csv.is_none() && out.json.is_none(),
            )?;
            println!(
                "{} profiles on {} bins of {bin} (times {})",
                profiles.len(),
                profiles[0].x.len(),
                profiles
                    .iter()
                    .map(|p| format!("{:.3}", p.time))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            if let Some(p) = plot {
                let title = format!("free surface of {}", file.display());
                analyze::plot::line_chart(&p, &title, "x (L)", "h (L)", &analyze::profile::curves(&profiles))?;
                eprintln!("wrote {}", p.display());
            }
            Ok(())
        }
        Command::Fit {
            inputs,
            runout,
            two_regime,
            plot,
            out,
        } => {
            use analyze::fit::{Point, fit_groups, points_from_csv};
            let points: Vec<Point> = if inputs.len() == 1 && inputs[0].extension().is_some_and(|e| e == "csv") {
                let text = std::fs::read_to_string(&inputs[0])
                    .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", inputs[0].display()))?;
                points_from_csv(&text, runout).map_err(|e| anyhow::anyhow!("{}: {e}", inputs[0].display()))?
            } else {
                let mut points = Vec::new();
                for f in &inputs {
                    let s = summary::summarize(&Recording::open(f)?, FrontOptions::default())?;
                    points.push(runout.point(&s));
                }
                points
            };
            let two = if two_regime {
                analyze::fit::TwoRegimes::Required
            } else {
                analyze::fit::TwoRegimes::Off
            };
            let (t, groups) = fit_groups(&points, runout, two).map_err(|e| anyhow::anyhow!(e))?;
            emit(&t, &out, true)?;
            if let Some(p) = plot {
                analyze::plot::power_law_chart(&p, "runout against aspect ratio", runout.column(), &groups)?;
                eprintln!("wrote {}", p.display());
            }
            Ok(())
        }
        Command::Snapshot {
            file,
            time,
            every,
            colour,
            output,
        } => {
            let rec = Recording::open(&file)?;
            anyhow::ensure!(rec.frames() > 0, "{}: no frame recorded", file.display());
            let frames: Vec<usize> = match every {
                Some(dt) => {
                    anyhow::ensure!(dt > 0.0, "--every must be > 0, not {dt}");
                    analyze::profile::choose_frames(&rec, &[], Some(dt))
                }
                None => {
                    let t = time.unwrap_or(f64::INFINITY);
                    let k = (0..rec.frames())
                        .min_by(|&a, &b| {
                            let d = |k: usize| {
                                if t.is_finite() {
                                    (rec.times[k] - t).abs()
                                } else {
                                    -(k as f64)
                                }
                            };
                            d(a).total_cmp(&d(b))
                        })
                        .expect("frames exist");
                    vec![k]
                }
            };
            let (span, height) = analyze::snapshot::extent(&rec, &frames)?;
            for (n, &k) in frames.iter().enumerate() {
                let path = if every.is_some() {
                    let stem = output
                        .file_stem()
                        .map(|s| s.to_string_lossy().into_owned())
                        .unwrap_or_default();
                    let ext = output
                        .extension()
                        .map(|s| s.to_string_lossy().into_owned())
                        .unwrap_or_default();
                    output.with_file_name(format!("{stem}-{n:04}.{ext}"))
                } else {
                    output.clone()
                };
                analyze::snapshot::draw(&rec, k, &path, colour, span, height)?;
                eprintln!("wrote {} (frame {k}, t = {:.3})", path.display(), rec.times[k]);
            }
            Ok(())
        }
        Command::Energy { files, plot, out } => {
            let file = one(files);
            let rec = Recording::open(&file)?;
            let (table, closure) = analyze::energy::table(&rec)?;
            emit(&table, &out, out.csv.is_none() && out.json.is_none())?;
            println!(
                "budget closure: largest |E + W − E0| = {:.4e}, {:.4} % of the {:.4e} dissipated ({} frames)",
                closure.worst,
                100.0 * closure.relative,
                closure.dissipated,
                rec.frames()
            );
            if let Some(p) = plot {
                let title = format!("energy budget of {}", file.display());
                analyze::plot::line_chart(
                    &p,
                    &title,
                    "t (T)",
                    "energy (M L² T⁻²)",
                    &analyze::energy::curves(&rec)?,
                )?;
                eprintln!("wrote {}", p.display());
            }
            Ok(())
        }
    }
}
