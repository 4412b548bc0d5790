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
#[derive(clap::Args)]
struct TableOutput {
    /// Also write the table as CSV.
    #[arg(long, value_name = "FILE.csv")]
    csv: Option<PathBuf>,
    /// Also write the table as JSON.
    #[arg(long, value_name = "FILE.json")]
    json: Option<PathBuf>,
}

#[derive(Subcommand)]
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
        #[command(flatten)]
        out: TableOutput,
    },
    /// Free-surface profiles h(x, t) of the collapse (first and last frames always included).
    Profile {
        /// A recorded run (HDF5).
        file: PathBuf,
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
    /// spread and number of runs, per grain shape N_l.
    Fit {
        /// Recorded runs (HDF5), or one table written by `analyze summary --csv`.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// Which runout to fit.
        #[arg(long, value_enum, default_value_t = analyze::fit::Runout::Excess)]
        runout: analyze::fit::Runout,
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
        /// Colour by speed or by grain.
        #[arg(long, value_enum, default_value_t = analyze::snapshot::Colour::Speed)]
        colour: analyze::snapshot::Colour,
        /// Picture (.png or .svg); a series is numbered NAME-0000.png, NAME-0001.png, …
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Kinetic, potential and dissipated energy against time, and the budget's closure.
    Energy {
        /// A recorded run (HDF5).
        file: PathBuf,
        /// Figure of the energies against time (.png or .svg).
        #[arg(long, value_name = "FILE.png|FILE.svg")]
        plot: Option<PathBuf>,
        #[command(flatten)]
        out: TableOutput,
    },
}

fn main() -> ExitCode {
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

fn run(command: Command) -> anyhow::Result<()> {
    match command {
        Command::Summary {
            files,
            front_bin,
            front_gap,
            out,
        } => {
            anyhow::ensure!(
                front_bin > 0.0 && front_gap > 0.0,
                "--front-bin and --front-gap must be > 0"
            );
            let opts = FrontOptions {
                bin: front_bin,
                gap: front_gap,
            };
            let mut rows = Vec::new();
            for f in &files {
                let rec = Recording::open(f)?;
                rows.push(summary::summarize(&rec, opts)?);
            }
            emit(&summary::table(&rows), &out, true)
        }
        Command::Profile {
            file,
            times,
            every,
            bin,
            smooth,
            plot,
            out,
        } => {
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
            plot,
            out,
        } => {
            use analyze::fit::{Point, by_grain_shape, points_from_csv};
            use analyze::table::{Cell, Table};
            let points: Vec<Point> = if inputs.len() == 1 && inputs[0].extension().is_some_and(|e| e == "csv") {
                let text = std::fs::read_to_string(&inputs[0])
                    .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", inputs[0].display()))?;
                points_from_csv(&text, runout).map_err(|e| anyhow::anyhow!("{}: {e}", inputs[0].display()))?
            } else {
                let mut points = Vec::new();
                for f in &inputs {
                    let s = summary::summarize(&Recording::open(f)?, FrontOptions::default())?;
                    let r0 = s.half_width;
                    let y = match runout {
                        analyze::fit::Runout::Ratio => s.runout / r0,
                        analyze::fit::Runout::Excess => (s.runout - r0) / r0,
                        analyze::fit::Runout::Front => s.front_left.max(s.front_right) / r0,
                    };
                    points.push(Point {
                        discs_per_grain: s.discs_per_grain,
                        aspect_ratio: s.aspect_ratio,
                        runout: y,
                    });
                }
                points
            };
            let mut t = Table::new(&[
                ("N_l", ""),
                ("runout", ""),
                ("p", ""),
                ("p_se", ""),
                ("prefactor", ""),
                ("prefactor_se", ""),
                ("R2", ""),
                ("residual_sd", ""),
                ("runs", ""),
            ]);
            let mut groups = Vec::new();
            for (nl, fit) in by_grain_shape(&points) {
                let f = fit.map_err(|e| anyhow::anyhow!("N_l = {nl}: {e}"))?;
                let shown: Vec<(f64, f64)> = points
                    .iter()
                    .filter(|p| p.discs_per_grain == nl)
                    .map(|p| (p.aspect_ratio, p.runout))
                    .collect();
                groups.push((
                    format!("N_l = {nl}: p = {:.3} ± {:.3}", f.exponent, f.exponent_se),
                    shown,
                    Some((f.prefactor, f.exponent)),
                ));
                t.rows.push(vec![
                    Cell::Integer(nl as i64),
                    Cell::Text(runout.column().into()),
                    Cell::Number(f.exponent),
                    Cell::Number(f.exponent_se),
                    Cell::Number(f.prefactor),
                    Cell::Number(f.prefactor_se),
                    Cell::Number(f.r_squared),
                    Cell::Number(f.residual_sd),
                    Cell::Integer(f.runs as i64),
                ]);
            }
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
        Command::Energy { file, plot, out } => {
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
