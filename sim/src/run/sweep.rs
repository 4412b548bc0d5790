//! Sweeps: a base scene expanded over lists of values into runs, each its
//! own scene and recording in one output folder.
//!
//! ```toml
//! name = "discs"                    # names the output folder out/<name> by default
//! base = "../scenes/study-discs.toml"   # relative to the sweep file
//! [set]                             # overrides applied to every run
//! "record.collapse.interval" = 0.2
//! [vary]                            # lists crossed with each other and with every grid
//! seed = [1, 2, 3]
//! [[grid]]                          # alternatives: the runs are the union of the grids
//! "column.discs_per_grain" = [1]
//! "column.half_width" = [40.0, 20.0, 10.0]
//! ```
//!
//! Keys are scene key paths as `--set` takes them (quoted when dotted, or
//! written as nested tables). Runs are numbered in expansion order: grid
//! by grid, the keys of a grid in sorted order with the last varying
//! fastest, then `[vary]` fastest of all (the seeds of a point adjacent).

use std::path::{Path, PathBuf};

use crate::run::scene::{Scene, SceneError};

#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error("cannot read {path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("{path}: {message}")]
    Invalid { path: String, message: String },
    #[error("{path}: run {index} ({overrides}): {source}")]
    Scene {
        path: String,
        index: usize,
        overrides: String,
        source: Box<SceneError>,
    },
}

/// One run of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    pub index: usize,
    /// The varied (key, value) pairs, in TOML syntax.
    pub values: Vec<(String, String)>,
    /// The complete scene of the run.
    pub scene: Scene,
}

impl Run {
    /// `run-0007`: the stem of the run's files.
    pub fn stem(&self) -> String {
        format!("run-{:04}", self.index)
    }
    pub fn recording(&self, dir: &Path) -> PathBuf {
        dir.join(format!("{}.h5", self.stem()))
    }
    pub fn scene_file(&self, dir: &Path) -> PathBuf {
        dir.join(format!("{}.toml", self.stem()))
    }
    pub fn log(&self, dir: &Path) -> PathBuf {
        dir.join(format!("{}.log", self.stem()))
    }
    /// The varied values as `key=value, …`.
    pub fn describe(&self) -> String {
        self.values
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// A sweep file, expanded.
#[derive(Clone, Debug)]
pub struct Sweep {
    pub name: String,
    pub path: PathBuf,
    /// The varied keys, in column order of the index.
    pub keys: Vec<String>,
    pub runs: Vec<Run>,
}

/// Flattens nested tables into (dotted key, value).
pub fn flatten(prefix: &str, table: &toml::Table, out: &mut Vec<(String, toml::Value)>) {
    for (k, v) in table {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(t) => flatten(&key, t, out),
            other => out.push((key, other.clone())),
        }
    }
}

/// The cartesian product of `lists` (last fastest).
fn product(lists: &[(String, Vec<toml::Value>)]) -> Vec<Vec<(String, String)>> {
    let mut combos = vec![Vec::new()];
    for (key, values) in lists {
        combos = combos
            .into_iter()
            .flat_map(|c| {
                values.iter().map(move |v| {
                    let mut c = c.clone();
                    c.push((key.clone(), v.to_string()));
                    c
                })
            })
            .collect();
    }
    combos
}

impl Sweep {
    pub fn load(path: &Path) -> Result<Sweep, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|source| SweepError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Sweep::parse(&text, path)
    }

    /// Parses sweep text; `path` names it and anchors `base`.
    pub fn parse(text: &str, path: &Path) -> Result<Sweep, SweepError> {
        let invalid = |message: String| SweepError::Invalid {
            path: path.display().to_string(),
            message,
        };
        let mut table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| invalid(e.message().to_string()))?;
        let name = match table.remove("name") {
            Some(toml::Value::String(s)) => s,
            None => path
                .file_stem()
                .map_or("sweep".into(), |s| s.to_string_lossy().into_owned()),
            Some(v) => return Err(invalid(format!("`name` must be a string, not {v}"))),
        };
        let base = match table.remove("base") {
            Some(toml::Value::String(s)) => path.parent().unwrap_or(Path::new("")).join(s),
            Some(v) => return Err(invalid(format!("`base` must be a path (string), not {v}"))),
            None => return Err(invalid("`base` (the scene file the runs start from) is missing".into())),
        };
        let base_text = std::fs::read_to_string(&base).map_err(|source| SweepError::Io {
            path: base.display().to_string(),
            source,
        })?;
        let section = |table: &mut toml::Table, name: &str| -> Result<Vec<(String, toml::Value)>, SweepError> {
            let mut out = Vec::new();
            match table.remove(name) {
                Some(toml::Value::Table(t)) => flatten("", &t, &mut out),
                Some(v) => return Err(invalid(format!("`{name}` must be a table, not {v}"))),
                None => {}
            }
            Ok(out)
        };
        let lists =
            |entries: Vec<(String, toml::Value)>, what: &str| -> Result<Vec<(String, Vec<toml::Value>)>, SweepError> {
                entries
                    .into_iter()
                    .map(|(k, v)| match v {
                        toml::Value::Array(a) if !a.is_empty() => Ok((k, a)),
                        toml::Value::Array(_) => Err(invalid(format!("{what} `{k}` is an empty list"))),
                        other => Err(invalid(format!("{what} `{k}` must be a list of values, not {other}"))),
                    })
                    .collect()
            };
        let set = section(&mut table, "set")?;
        let vary = lists(section(&mut table, "vary")?, "[vary]")?;
        let mut grids = Vec::new();
        match table.remove("grid") {
            Some(toml::Value::Array(a)) => {
                for (g, item) in a.into_iter().enumerate() {
                    let toml::Value::Table(t) = item else {
                        return Err(invalid(format!("[[grid]] {g} must be a table")));
                    };
                    let mut out = Vec::new();
                    flatten("", &t, &mut out);
                    grids.push(lists(out, &format!("[[grid]] {g}:"))?);
                }
            }
            Some(v) => {
                return Err(invalid(format!(
                    "`grid` must be an array of tables ([[grid]]), not {v}"
                )));
            }
            None => {}
        }
        if let Some(k) = table.keys().next() {
            return Err(invalid(format!(
                "unknown key `{k}` (a sweep has name, base, [set], [vary] and [[grid]])"
            )));
        }
        if grids.is_empty() {
            grids.push(Vec::new());
        }
        let mut keys: Vec<String> = Vec::new();
        for (k, _) in grids.iter().flatten().chain(&vary) {
            if !keys.contains(k) {
                keys.push(k.clone());
            }
        }
        let fixed: Vec<String> = set.iter().map(|(k, v)| format!("{k}={v}")).collect();
        let mut runs = Vec::new();
        for grid in &grids {
            for point in product(grid) {
                for seeds in product(&vary) {
                    let values: Vec<(String, String)> = point.iter().chain(&seeds).cloned().collect();
                    let mut overrides = fixed.clone();
                    overrides.extend(values.iter().map(|(k, v)| format!("{k}={v}")));
                    let index = runs.len();
                    let scene =
                        Scene::parse(&base_text, &base.display().to_string(), &overrides).map_err(|source| {
                            SweepError::Scene {
                                path: path.display().to_string(),
                                index,
                                overrides: overrides.join(" "),
                                source: Box::new(source),
                            }
                        })?;
                    runs.push(Run { index, values, scene });
                }
            }
        }
        Ok(Sweep {
            name,
            path: path.to_path_buf(),
            keys,
            runs,
        })
    }

    /// The index of runs as CSV: index, file, then each varied key.
    pub fn index_csv(&self) -> String {
        let mut s = String::from("index,file");
        for k in &self.keys {
            s.push(',');
            s.push_str(&csv_field(k));
        }
        s.push('\n');
        for r in &self.runs {
            s += &format!("{},{}.h5", r.index, r.stem());
            for k in &self.keys {
                let v = r
                    .values
                    .iter()
                    .find(|(key, _)| key == k)
                    .map_or("", |(_, v)| v.as_str());
                s.push(',');
                s.push_str(&csv_field(v));
            }
            s.push('\n');
        }
        s
    }
}

fn csv_field(t: &str) -> String {
    if t.contains([',', '"', '\n']) {
        format!("\"{}\"", t.replace('"', "\"\""))
    } else {
        t.to_string()
    }
}

/// Where a run stands, from its recording.
#[derive(Clone, Debug, PartialEq)]
pub enum RunState {
    /// No recording yet.
    Pending,
    /// Completed with this run's scene: skipped on restart.
    Completed,
    /// A recording that did not complete (status given), or of another scene.
    Stale(String),
}

impl RunState {
    pub fn describe(&self) -> String {
        match self {
            RunState::Pending => "pending".into(),
            RunState::Completed => "completed".into(),
            RunState::Stale(why) => why.clone(),
        }
    }
}

/// The state of `run` in `dir`: completed only when its recording says
/// so and holds this very scene — thread counts aside, and time limits
/// (`preparation.max_time`, `collapse.max_time`) at least as long as the
/// recorded ones: a run that came to rest within its limit would have
/// ended the same way under a longer one (runs are deterministic).
pub fn state(run: &Run, dir: &Path) -> RunState {
    let path = run.recording(dir);
    if !path.exists() {
        return RunState::Pending;
    }
    let rec = match schemas::Recording::open(&path) {
        Ok(r) => r,
        Err(e) => return RunState::Stale(format!("unreadable ({e})")),
    };
    if rec.status != schemas::Status::Completed {
        return RunState::Stale(rec.status.text());
    }
    let same = Scene::parse(&rec.provenance.scene_toml, "recorded", &[]).is_ok_and(|mut recorded| {
        let mut wanted = run.scene.clone();
        recorded.run.threads = 0;
        wanted.run.threads = 0;
        let longer = |recorded: &mut f64, wanted: f64| {
            if wanted >= *recorded {
                *recorded = wanted;
            }
        };
        longer(&mut recorded.preparation.max_time, wanted.preparation.max_time);
        longer(&mut recorded.collapse.max_time, wanted.collapse.max_time);
        // The default step written out is the default step.
        for s in [&mut recorded, &mut wanted] {
            s.integration.steps_per_period = Some(s.steps_per_period());
        }
        recorded == wanted
    });
    if same {
        RunState::Completed
    } else {
        RunState::Stale("completed with another scene".into())
    }
}

/// Writes `bytes` to `path` through a temporary file of this process, so
/// that tasks of a job array writing the same index never tear it.
pub fn write_shared(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension(format!("partial-{}", std::process::id()));
    std::fs::write(&tmp, bytes)?;
    schemas::rename_into_place(&tmp, path)
}

/// How one run of a sweep ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Ended {
    Completed,
    /// Exit status and the last line of its log.
    Failed(String),
    Interrupted,
}

/// Executes `todo` (indices into `sweep.runs`) in `dir`, `jobs` at a time,
/// each as its own process (`program run RUN.toml -o RUN.h5 --quiet`, the
/// scene with `threads` worker threads, output to RUN.log), so that a run
/// that fails cannot take the others with it. `report` is told of each
/// run as it ends. Stops starting runs, and asks running ones to stop
/// (SIGTERM: they close their files as interrupted), once `stop` is set.
pub fn execute(
    sweep: &Sweep,
    dir: &Path,
    todo: &[usize],
    program: &Path,
    (jobs, threads): (usize, usize),
    stop: &std::sync::atomic::AtomicBool,
    report: &(dyn Fn(&Run, &Ended, f64) + Sync),
) -> Vec<(usize, Ended)> {
    use std::sync::Mutex;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let next = AtomicUsize::new(0);
    let results = Mutex::new(Vec::new());
    let one = |run: &Run| -> Ended {
        let mut scene = run.scene.clone();
        scene.run.threads = threads;
        let scene_file = run.scene_file(dir);
        if let Err(e) = write_shared(&scene_file, scene.to_toml().as_bytes()) {
            return Ended::Failed(format!("cannot write {}: {e}", scene_file.display()));
        }
        let log = match std::fs::File::create(run.log(dir)) {
            Ok(f) => f,
            Err(e) => return Ended::Failed(format!("cannot write {}: {e}", run.log(dir).display())),
        };
        let err_log = match log.try_clone() {
            Ok(f) => f,
            Err(e) => return Ended::Failed(format!("cannot write {}: {e}", run.log(dir).display())),
        };
        let child = std::process::Command::new(program)
            .arg("run")
            .arg(&scene_file)
            .arg("-o")
            .arg(run.recording(dir))
            .arg("--quiet")
            .stdin(std::process::Stdio::null())
            .stdout(log)
            .stderr(err_log)
            .spawn();
        let mut child = match child {
            Ok(c) => c,
            Err(e) => return Ended::Failed(format!("cannot start {}: {e}", program.display())),
        };
        let mut asked = false;
        let status = loop {
            match child.try_wait() {
                Ok(Some(status)) => break status,
                Ok(None) => {}
                Err(e) => return Ended::Failed(format!("lost the run's process: {e}")),
            }
            if stop.load(Ordering::Relaxed) && !asked {
                // SAFETY: kill(2) on the pid of a child not yet reaped.
                unsafe {
                    libc::kill(child.id() as libc::pid_t, libc::SIGTERM);
                }
                asked = true;
            }
            std::thread::sleep(std::time::Duration::from_millis(50));
        };
        match status.code() {
            Some(0) => Ended::Completed,
            Some(130) => Ended::Interrupted,
            code => {
                let text = std::fs::read_to_string(run.log(dir)).unwrap_or_default();
                let last = text
                    .lines()
                    .rev()
                    .find(|l| l.starts_with("error"))
                    .or(text.lines().last())
                    .unwrap_or("")
                    .to_string();
                let code = code.map_or("a signal".to_string(), |c| format!("exit {c}"));
                Ended::Failed(format!("{code}: {last} (log {})", run.log(dir).display()))
            }
        }
    };
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1) {
            scope.spawn(|| {
                loop {
                    if stop.load(Ordering::Relaxed) {
                        break;
                    }
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&index) = todo.get(k) else { break };
                    let run = &sweep.runs[index];
                    let start = std::time::Instant::now();
                    let ended = one(run);
                    report(run, &ended, start.elapsed().as_secs_f64());
                    results.lock().unwrap_or_else(|e| e.into_inner()).push((index, ended));
                }
            });
        }
    });
    let mut results = results.into_inner().unwrap_or_else(|e| e.into_inner());
    results.sort_by_key(|r| r.0);
    results
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sweep(text: &str) -> Result<Sweep, SweepError> {
        // One folder per call: tests run in parallel.
        static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let d = std::env::temp_dir().join(format!("sweep-unit-{}-{n}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("base.toml"), "[column]\ngrains = 50\nhalf_width = 3.0\n").unwrap();
        Sweep::parse(text, &d.join("s.toml"))
    }

    #[test]
    fn grids_are_crossed_with_vary_in_order() {
        let s = sweep(
            "base = \"base.toml\"\n[set]\n\"contact.friction\" = 0.3\n[vary]\nseed = [1, 2]\n\
             [[grid]]\ncolumn.half_width = [2.0, 4.0]\n[[grid]]\ncolumn = { discs_per_grain = [3], half_width = [5.0] }\n",
        )
        .unwrap();
        assert_eq!(s.name, "s");
        assert_eq!(s.runs.len(), 6);
        let r0: Vec<(f64, u64, usize)> = s
            .runs
            .iter()
            .map(|r| (r.scene.column.half_width, r.scene.seed, r.scene.column.discs_per_grain))
            .collect();
        assert_eq!(
            r0,
            [
                (2.0, 1, 1),
                (2.0, 2, 1),
                (4.0, 1, 1),
                (4.0, 2, 1),
                (5.0, 1, 3),
                (5.0, 2, 3)
            ]
        );
        assert!(s.runs.iter().all(|r| r.scene.contact.friction == 0.3));
        assert_eq!(s.keys, ["column.half_width", "column.discs_per_grain", "seed"]);
        let index = s.index_csv();
        assert!(
            index.starts_with("index,file,column.half_width,column.discs_per_grain,seed\n0,run-0000.h5,2.0,,1\n"),
            "{index}"
        );
        assert!(index.contains("5,run-0005.h5,5.0,3,2\n"), "{index}");
    }

    #[test]
    fn bad_sweeps_are_named() {
        let e = sweep("[vary]\nseed = [1]\n").unwrap_err().to_string();
        assert!(e.contains("`base`"), "{e}");
        let e = sweep("base = \"base.toml\"\n[vary]\nseed = 3\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("[vary] `seed` must be a list"), "{e}");
        let e = sweep("base = \"base.toml\"\n[vary]\n\"column.grains\" = [10, 0]\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("run 1") && e.contains("column.grains"), "{e}");
        let e = sweep("base = \"base.toml\"\nseeds = [1]\n").unwrap_err().to_string();
        assert!(e.contains("unknown key `seeds`"), "{e}");
        let e = sweep("base = \"nothere.toml\"\n").unwrap_err().to_string();
        assert!(e.contains("nothere.toml"), "{e}");
    }
}
