//! The progress bar of `sim run`.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use sim::engine::world::World;
use sim::run::column::{Observer, Phase};
use sim::run::scene::PhaseSettings;

/// The bar of `sim sweep` on a terminal (hidden otherwise): runs ended of
/// `total`, the message saying how many run and how many failed, an ETA
/// from the pace so far.
pub fn sweep_bar(total: u64) -> ProgressBar {
    let target = if std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let bar = ProgressBar::with_draw_target(Some(total), target);
    bar.set_style(
        ProgressStyle::with_template("runs [{bar:30}] {pos}/{len} ended, {msg} (ETA {eta})")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.enable_steady_tick(Duration::from_secs(1));
    bar
}

/// Progress bar on a terminal: phase, simulated time, an upper bound of the ETA.
pub struct Progress {
    bar: ProgressBar,
    last: Instant,
    max_time: f64,
    /// R0, for the aspect ratio printed when the walls are removed.
    half_width: f64,
}

impl Progress {
    pub fn new(quiet: bool, half_width: f64) -> Self {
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
    pub fn finish(&self) {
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
        let asleep = match world.sleep_counts().asleep {
            0 => String::new(),
            n => format!(", {n} of {} asleep", world.grains.len()),
        };
        self.bar
            .set_message(format!("t = {t:.3}, KE = {:.3e}{asleep}", world.last.kinetic()));
    }
}
