//! `sim sweep`: a base scene over lists of values, run as separate
//! processes in one folder with an index of runs.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::Ordering;

use clap::Args;
use sim::run::column::effective_threads;

use crate::stop_flag;

/// The arguments of `sim sweep`.
#[derive(Args)]
pub struct SweepArgs {
    /// Sweep file (TOML): name, base, [set], [vary], [[grid]].
    pub sweep: PathBuf,
    /// Output folder; default out/<sweep name>.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Print the runs with their state (read from the folder, nothing written) and exit.
    #[arg(long)]
    pub list: bool,
    /// Execute run I only (for a job array: --index $SLURM_ARRAY_TASK_ID).
    #[arg(long, value_name = "I", conflicts_with = "list")]
    pub index: Option<usize>,
    /// Cores to use in all (0 = every core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Runs at a time (default: as many as cores, fewer when fewer runs are left; the
    /// cores are shared out between them).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Only the runs with this varied value, e.g. --only seed=1 (repeatable: all must hold).
    #[arg(long, value_name = "KEY=VALUE")]
    pub only: Vec<String>,
}

/// Runs the sweep's selected runs that are not completed yet (or lists them).
pub fn sweep(args: SweepArgs) -> ExitCode {
    let SweepArgs {
        sweep: path,
        output,
        list,
        index,
        threads,
        jobs,
        only,
    } = args;
    use sim::run::sweep::{Ended, RunState, Sweep, execute, state, write_shared};
    let sweep = match Sweep::load(&path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let mut wanted = Vec::new();
    for o in &only {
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
        let shown = sweep.runs.iter().filter(|r| selected(r)).count();
        if wanted.is_empty() {
            println!("{} runs of sweep {} in {}", sweep.runs.len(), sweep.name, dir.display());
        } else {
            println!(
                "{shown} of the {} runs of sweep {} in {} (--only {})",
                sweep.runs.len(),
                sweep.name,
                dir.display(),
                only.join(", --only ")
            );
        }
        for (r, st) in sweep.runs.iter().zip(&states).filter(|(r, _)| selected(r)) {
            println!("{:>5}  {}  {:<10}  {}", r.index, r.stem(), st.describe(), r.describe());
        }
        return ExitCode::SUCCESS;
    }
    let prepared = std::fs::create_dir_all(&dir)
        .and_then(|_| write_shared(&dir.join("index.csv"), sweep.index_csv().as_bytes()))
        .and_then(|_| std::fs::read(&path))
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
    let failures = std::sync::atomic::AtomicUsize::new(0);
    let total = todo.len();
    // On a terminal, a bar of runs done / running / failed with an ETA from
    // the pace so far; hidden otherwise (logs keep the lines below).
    let bar = crate::progress::sweep_bar(total as u64);
    let running = |k: usize| jobs.min(total - k);
    bar.set_message(format!("{} running, 0 failed", running(0)));
    let ended = std::sync::Mutex::new(Vec::new());
    let report = |run: &sim::run::sweep::Run, ended_as: &Ended, seconds: f64| {
        let k = done.fetch_add(1, Ordering::Relaxed) + 1;
        let what = match ended_as {
            Ended::Completed => "completed".to_string(),
            Ended::Interrupted => "interrupted".to_string(),
            Ended::Failed(why) => {
                failures.fetch_add(1, Ordering::Relaxed);
                format!("FAILED ({why})")
            }
        };
        bar.suspend(|| {
            eprintln!(
                "[{k}/{total}] {} {what} in {seconds:.1} s: {}",
                run.stem(),
                run.describe()
            )
        });
        bar.set_position(k as u64);
        bar.set_message(format!(
            "{} running, {} failed",
            running(k),
            failures.load(Ordering::Relaxed)
        ));
        let state = match ended_as {
            Ended::Completed => "completed",
            Ended::Interrupted => "interrupted",
            Ended::Failed(_) => "failed",
        };
        ended
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push((run.index, run.stem(), state, seconds, run.describe()));
    };
    let results = execute(&sweep, &dir, &todo, &program, (jobs, per_run), &stop, &report);
    bar.finish_and_clear();
    let mut ended = ended.into_inner().unwrap_or_else(|e| e.into_inner());
    ended.sort_by_key(|e| e.0);
    if !ended.is_empty() {
        eprintln!(
            "{:>5}  {:<10}  {:<11}  {:>10}  values",
            "index", "run", "state", "wall [s]"
        );
        for (index, stem, state, seconds, values) in &ended {
            eprintln!("{index:>5}  {stem:<10}  {state:<11}  {seconds:>10.1}  {values}");
        }
    }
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
