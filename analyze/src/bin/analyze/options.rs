//! Options shared by several commands, and where their tables go.

use std::path::{Path, PathBuf};

use schemas::Recording;

use analyze::table::Table;

/// Where a table goes besides the terminal.
#[derive(clap::Args, Clone)]
pub struct TableOutput {
    /// Also write the table as CSV.
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// Also write the table as JSON.
    #[arg(long, value_name = "FILE.json")]
    pub json: Option<PathBuf>,
}

/// Thresholds of the static/flowing classification.
#[derive(clap::Args, Clone)]
pub struct MotionArgs {
    /// A static grain has moved less than this since t = 0 (units of the mean diameter d̄).
    #[arg(long, default_value_t = analyze::motion::Thresholds::default().displacement)]
    displacement: f64,
    /// A static grain is slower than this (units of sqrt(g·d̄)).
    #[arg(long, default_value_t = analyze::motion::Thresholds::default().speed)]
    speed: f64,
}

impl MotionArgs {
    pub fn thresholds(&self) -> anyhow::Result<analyze::motion::Thresholds> {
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
pub struct FrameChoice {
    /// The frames nearest these times (comma-separated; only these unless --every is given too).
    #[arg(long, value_delimiter = ',')]
    times: Vec<f64>,
    /// A frame every this much time (T), the phase's first and last frames always; the default
    /// (0.5) when --times is not given.
    #[arg(long)]
    every: Option<f64>,
}

impl FrameChoice {
    /// The spacing of the frames' grid: --every, or 0.5 when neither option is given.
    fn every(&self) -> Option<f64> {
        self.every.or(self.times.is_empty().then_some(0.5))
    }

    /// Checks the options, before any file is opened.
    pub fn check(&self) -> anyhow::Result<()> {
        if let Some(every) = self.every {
            anyhow::ensure!(every > 0.0, "--every must be > 0, not {every}");
        }
        Ok(())
    }

    pub fn frames(&self, rec: &Recording) -> anyhow::Result<Vec<usize>> {
        self.frames_of(rec, 1)
    }

    /// The frames chosen among those of `phase` (0 the preparation, its
    /// times negative; 1 the collapse): nearest --times, or every --every
    /// with the first and last, or both.
    pub fn frames_of(&self, rec: &Recording, phase: u8) -> anyhow::Result<Vec<usize>> {
        self.check()?;
        let frames = match self.every() {
            Some(every) => analyze::profile::choose_phase_frames(rec, phase, &self.times, Some(every)),
            None => analyze::profile::nearest_phase_frames(rec, phase, &self.times),
        };
        anyhow::ensure!(
            !frames.is_empty(),
            "{}: {}",
            rec.path().display(),
            if phase == 1 {
                "no collapse frame recorded (the run ended during its preparation)"
            } else {
                "no preparation frame recorded (the run was restarted from a prepared column)"
            }
        );
        Ok(frames)
    }
}

impl TableOutput {
    /// The same outputs with `-<stem of run>` added to each file name.
    pub fn for_run(&self, run: &Path) -> TableOutput {
        TableOutput {
            csv: suffixed(&self.csv, run),
            json: suffixed(&self.json, run),
        }
    }
}

/// A command that measures one run: given several files, it runs once per
/// file, its output files named after the run.
pub trait PerRun: Sized {
    fn files(&self) -> &[PathBuf];
    /// The command for file `f` alone, its outputs suffixed by `f`'s stem.
    fn for_file(&self, f: &Path) -> Self;
    fn run_one(self) -> anyhow::Result<()>;

    /// Runs the command on its one file, or on each in turn under a
    /// `== file` heading.
    fn run(self) -> anyhow::Result<()> {
        if self.files().len() < 2 {
            return self.run_one();
        }
        for f in self.files().to_vec() {
            println!("== {}", f.display());
            self.for_file(&f).run_one()?;
        }
        Ok(())
    }
}

pub fn emit(table: &Table, out: &TableOutput, print: bool) -> anyhow::Result<()> {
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
pub fn write_csv(table: &Table, path: &Option<PathBuf>) -> anyhow::Result<()> {
    if let Some(p) = path {
        table
            .write(p, false)
            .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", p.display()))?;
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}

/// The one file of a per-run command (clap requires it; [`per_run`] splits several).
pub fn one(files: Vec<PathBuf>) -> PathBuf {
    files.into_iter().next().unwrap_or_default()
}

/// `path` with `-<stem of run>` added before its extension.
pub fn suffixed(path: &Option<PathBuf>, run: &Path) -> Option<PathBuf> {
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
