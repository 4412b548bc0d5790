//! The commands over a set of runs: summary, fit, report, check.

use std::path::PathBuf;

use schemas::Recording;

use analyze::summary::{self, FrontOptions};

use crate::options::{TableOutput, emit};

/// The arguments of `analyze summary`.
#[derive(clap::Args, Clone)]
pub struct SummaryArgs {
    /// Recorded runs (HDF5).
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Bin width of the robust front (length; each run's mean disc diameter by default).
    #[arg(long)]
    front_bin: Option<f64>,
    /// Empty width that ends the deposit for the robust front (length; two of each run's mean
    /// disc diameters by default).
    #[arg(long)]
    front_gap: Option<f64>,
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
}

impl SummaryArgs {
    pub fn run(self) -> anyhow::Result<()> {
        let SummaryArgs {
            files,
            front_bin,
            front_gap,
            at,
            provenance,
            out,
        } = self;
        for (name, value) in [("--front-bin", front_bin), ("--front-gap", front_gap)] {
            if let Some(v) = value {
                anyhow::ensure!(v > 0.0 && v.is_finite(), "{name} must be a length > 0, not {v}");
            }
        }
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
}

/// The arguments of `analyze fit`.
#[derive(clap::Args, Clone)]
pub struct FitArgs {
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
}

impl FitArgs {
    pub fn run(self) -> anyhow::Result<()> {
        let FitArgs {
            inputs,
            runout,
            two_regime,
            plot,
            out,
        } = self;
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
}

/// The arguments of `analyze report`.
#[derive(clap::Args, Clone)]
pub struct ReportArgs {
    /// Sweep folder (its *.h5 recordings are measured).
    dir: PathBuf,
    /// Report folder; default DIR/report.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// The runout the fits and figures use, and the reach of the final
    /// profiles: the farthest grain (R∞) or the robust front (for runs
    /// whose farthest grains are lone ones far out, as without drag).
    #[arg(long, value_enum, default_value_t = analyze::report::ReportRunout::Farthest)]
    runout: analyze::report::ReportRunout,
}

impl ReportArgs {
    pub fn run(self) -> anyhow::Result<()> {
        let ReportArgs { dir, output, runout } = self;
        let out = output.unwrap_or_else(|| dir.join("report"));
        let r = analyze::report::report(&dir, &out, runout)?;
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
}

/// The arguments of `analyze check`.
#[derive(clap::Args, Clone)]
pub struct CheckArgs {
    /// The committed table (runs.csv of `analyze report`).
    runs_csv: PathBuf,
    /// The rerun's recordings (HDF5), matched by file name.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    #[command(flatten)]
    out: TableOutput,
}

impl CheckArgs {
    pub fn run(self) -> anyhow::Result<()> {
        let CheckArgs { runs_csv, files, out } = self;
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
}
