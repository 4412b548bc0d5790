//! `sim`: runs column scenes.

mod progress;
mod run;
mod sweep;

use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use clap::{Parser, Subcommand};
use signal_hook::consts::{SIGINT, SIGTERM};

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
    Run(run::RunArgs),
    /// Expand a sweep (a base scene over lists of values) into runs and execute them: each
    /// run its own scene, recording and log in one folder with an index of runs. Finished
    /// runs are skipped, so a sweep resumes; a failed run does not stop the others.
    Sweep(sweep::SweepArgs),
}

/// Exit codes: 0 completed, 1 numerical failure or I/O error, 2 bad input,
/// 3 not at rest in time, 130 interrupted (SIGINT or SIGTERM).
fn main() -> ExitCode {
    // Like any Unix filter: a closed pipe (`| head`) ends the program quietly.
    // SAFETY: restoring the default disposition of SIGPIPE before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    match Cli::parse().command {
        Command::Run(args) => run::run(args),
        Command::Sweep(args) => sweep::sweep(args),
    }
}

/// SIGINT and SIGTERM set the flag (the run stops at the next step and the
/// recording closes as "interrupted"); a second SIGINT exits at once.
pub(crate) fn stop_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    for signal in [SIGINT, SIGTERM] {
        let _ = signal_hook::flag::register_conditional_shutdown(signal, 130, flag.clone());
        let _ = signal_hook::flag::register(signal, flag.clone());
    }
    flag
}
