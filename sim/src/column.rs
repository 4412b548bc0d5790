//! The column scene of MODEL.md §5: place N grains between two walls,
//! settle them under gravity until at rest (preparation), remove the side
//! walls at t = 0 and follow the collapse until rest.

use std::time::Instant;

use crate::failure::NumericalFailure;
use crate::grains::{Body, GrainSpec};
use crate::placement;
use crate::rest::{CriterionKind, RestDetector};
use crate::rng::Rng;
use crate::scene::{PhaseSettings, Scene};
use crate::timestep::{self, LoadEstimate, TimeStepChoice};
use crate::walls::Wall;
use crate::world::{PhaseTimes, World, WorldSettings};

/// The two phases of a column run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Preparation,
    Collapse,
}

impl Phase {
    pub fn name(self) -> &'static str {
        match self {
            Phase::Preparation => "preparation",
            Phase::Collapse => "collapse",
        }
    }
}

/// Why a phase ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// The rest criterion fired.
    Rest(CriterionKind),
    /// The preparation's fixed duration elapsed.
    Duration,
}

impl StopReason {
    pub fn describe(self) -> &'static str {
        match self {
            StopReason::Rest(CriterionKind::Robust) => "at rest (robust criterion)",
            StopReason::Rest(CriterionKind::Study) => "at rest (study criterion: relative change of kinetic energy)",
            StopReason::Duration => "fixed preparation duration elapsed",
        }
    }
}

/// How one phase went.
#[derive(Clone, Copy, Debug)]
pub struct PhaseOutcome {
    pub reason: StopReason,
    /// Simulated duration (time).
    pub duration: f64,
    pub steps: u64,
}

/// A run that did not complete.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{phase}: {failure}")]
    Numerical {
        phase: &'static str,
        failure: NumericalFailure,
    },
    #[error("{phase} not at rest after max_time = {max_time} (set {phase}.max_time higher, or loosen rest.*)")]
    TimeLimit { phase: &'static str, max_time: f64 },
    #[error("scene cannot be set up: {0}")]
    Setup(String),
}

/// Called as a run goes on (progress display, later the recorder).
pub trait Observer {
    fn phase_started(&mut self, _phase: Phase, _settings: &PhaseSettings, _world: &World) {}
    /// After every step; `t` is the phase time.
    fn stepped(&mut self, _phase: Phase, _t: f64, _world: &World) {}
}

/// An observer that does nothing.
pub struct Silent;
impl Observer for Silent {}

/// Everything a run measured.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub grains: usize,
    pub discs: usize,
    pub discs_per_grain: usize,
    /// R0 (length).
    pub half_width: f64,
    /// H0, top of the highest disc after preparation (length).
    pub initial_height: f64,
    /// a = H0/R0.
    pub aspect_ratio: f64,
    /// R∞: largest |x_k| + r_k over discs at rest, from the column centre x = 0 (length).
    pub runout: f64,
    /// H∞: top of the highest disc at rest (length).
    pub final_height: f64,
    pub preparation: PhaseOutcome,
    pub collapse: PhaseOutcome,
    pub dt: f64,
    pub steps: u64,
    pub wall_seconds: f64,
    /// Disc-steps per second of wall time.
    pub particle_steps_per_second: f64,
    pub times: PhaseTimes,
    pub neighbour_builds: u64,
}

/// A prepared scene ready to run.
pub struct Column {
    pub scene: Scene,
    pub world: World,
    /// The chosen time step, when the scene did not fix one.
    pub dt_choice: Option<TimeStepChoice>,
    /// Height of the placement region (length).
    pub placement_height: f64,
}

/// Draws the diameters of every disc, grain by grain.
pub fn draw_radii(rng: &mut Rng, scene: &Scene) -> Vec<Vec<f64>> {
    let m = &scene.material;
    (0..scene.column.grains)
        .map(|_| {
            (0..scene.column.discs_per_grain)
                .map(|_| 0.5 * rng.truncated_normal(m.diameter_mean, m.diameter_sd, m.diameter_min, m.diameter_max))
                .collect()
        })
        .collect()
}

impl Column {
    /// Draws and places the grains, chooses dt and builds the world with
    /// its floor and side walls.
    pub fn new(scene: Scene) -> Result<Column, RunError> {
        let mut rng = Rng::new(scene.seed);
        let radii = draw_radii(&mut rng, &scene);
        let r0 = scene.column.half_width;
        let m = &scene.material;
        let placed = placement::place(&mut rng, &radii, r0, scene.column.placement_fraction(), m.density);
        let (dt, choice) = match scene.integration.dt {
            Some(dt) => (dt, None),
            None => {
                let choice = timestep::choose(
                    &scene.contact.law(),
                    &load_estimate(&scene, &placed.grains, placed.region_height),
                    scene.integration.steps_per_period,
                )
                .map_err(RunError::Setup)?;
                (choice.dt, Some(choice))
            }
        };
        let settings = WorldSettings {
            gravity: [0.0, -m.gravity],
            law: scene.contact.law(),
            contact: scene.contact.params(),
            density: m.density,
            drag: m.drag,
            rotational_drag: scene.rotational_drag(),
            dt,
            skin: scene.integration.skin,
            threads: effective_threads(scene.run.threads),
        };
        let walls = vec![Wall::floor(), Wall::left(r0), Wall::right(r0)];
        let world = World::new(&placed.grains, walls, settings);
        Ok(Column {
            scene,
            world,
            dt_choice: choice,
            placement_height: placed.region_height,
        })
    }

    /// Prepares and collapses the column.
    pub fn run(&mut self, observer: &mut dyn Observer) -> Result<Outcome, RunError> {
        let start = Instant::now();
        let steps0 = self.world.steps;
        let preparation = self.run_phase(Phase::Preparation, observer)?;
        let initial_height = top(&self.world);
        self.world.remove_wall("left wall");
        self.world.remove_wall("right wall");
        self.world.time = 0.0;
        let collapse = self.run_phase(Phase::Collapse, observer)?;
        let wall_seconds = start.elapsed().as_secs_f64();
        let steps = self.world.steps - steps0;
        let r0 = self.scene.column.half_width;
        Ok(Outcome {
            grains: self.world.grains.len(),
            discs: self.world.discs.len(),
            discs_per_grain: self.scene.column.discs_per_grain,
            half_width: r0,
            initial_height,
            aspect_ratio: initial_height / r0,
            runout: runout(&self.world),
            final_height: top(&self.world),
            preparation,
            collapse,
            dt: self.world.settings().dt,
            steps,
            wall_seconds,
            particle_steps_per_second: steps as f64 * self.world.discs.len() as f64 / wall_seconds,
            times: self.world.times,
            neighbour_builds: self.world.list().builds,
        })
    }

    fn run_phase(&mut self, phase: Phase, observer: &mut dyn Observer) -> Result<PhaseOutcome, RunError> {
        let settings = match phase {
            Phase::Preparation => self.scene.preparation.clone(),
            Phase::Collapse => self.scene.collapse.clone(),
        };
        let m = &self.scene.material;
        let mean_mass = self.world.grains.mass.iter().sum::<f64>() / self.world.grains.len() as f64;
        let criterion = self.scene.rest.criterion(mean_mass, m.gravity, m.diameter_mean);
        let mut rest = RestDetector::new(criterion, settings.min_time, self.world.grains.len());
        let fixed = if phase == Phase::Preparation {
            settings.duration
        } else {
            None
        };
        // Energy can only be dissipated: twice what the phase starts with is a blow-up.
        let energy = self.world.last.kinetic() + self.world.gravitational_energy() + self.world.elastic_energy();
        self.world.energy_bound = 2.0 * energy.max(0.0) + 1e-12;
        let t0 = self.world.time;
        let steps0 = self.world.steps;
        observer.phase_started(phase, &settings, &self.world);
        loop {
            self.world.step().map_err(|failure| RunError::Numerical {
                phase: phase.name(),
                failure,
            })?;
            let t = self.world.time - t0;
            observer.stepped(phase, t, &self.world);
            let reason = match fixed {
                Some(d) if t >= d => Some(StopReason::Duration),
                Some(_) => None,
                None => rest
                    .update(t, &self.world.last)
                    .then_some(StopReason::Rest(self.scene.rest.criterion)),
            };
            if let Some(reason) = reason {
                return Ok(PhaseOutcome {
                    reason,
                    duration: t,
                    steps: self.world.steps - steps0,
                });
            }
            if t >= settings.max_time {
                return Err(RunError::TimeLimit {
                    phase: phase.name(),
                    max_time: settings.max_time,
                });
            }
        }
    }
}

/// The load a scene implies for the time-step choice.
fn load_estimate(scene: &Scene, grains: &[GrainSpec], region_height: f64) -> LoadEstimate {
    let m = &scene.material;
    let bodies: Vec<Body> = grains.iter().map(|g| Body::new(&g.radii, m.density)).collect();
    let mean_grain = bodies.iter().map(|b| b.mass).sum::<f64>() / bodies.len() as f64;
    let lightest_disc = bodies
        .iter()
        .flat_map(|b| b.disc_masses.iter().copied())
        .fold(f64::MAX, f64::min);
    let smallest_radius = grains
        .iter()
        .flat_map(|g| g.radii.iter().copied())
        .fold(f64::MAX, f64::min);
    let free_fall = (2.0 * m.gravity * region_height).sqrt();
    let drag = scene.column.discs_per_grain as f64 * m.drag;
    let terminal = if drag > 0.0 {
        mean_grain * m.gravity / drag
    } else {
        f64::INFINITY
    };
    LoadEstimate {
        lightest_disc,
        mean_grain,
        smallest_radius,
        grains: grains.len(),
        gravity: m.gravity,
        half_width: scene.column.half_width,
        mean_diameter: m.diameter_mean,
        impact_speed: free_fall.min(terminal),
    }
}

/// Top of the highest disc, max (y_k + r_k) (length).
pub fn top(world: &World) -> f64 {
    let (_, y) = world.disc_positions();
    y.iter()
        .zip(&world.discs.radius)
        .map(|(y, r)| y + r)
        .fold(f64::MIN, f64::max)
}

/// Farthest disc edge from the column centre x = 0, max (|x_k| + r_k) (length).
pub fn runout(world: &World) -> f64 {
    let (x, _) = world.disc_positions();
    x.iter()
        .zip(&world.discs.radius)
        .map(|(x, r)| x.abs() + r)
        .fold(f64::MIN, f64::max)
}

/// Threads to use: `0` means every core.
pub fn effective_threads(requested: usize) -> usize {
    if requested == 0 {
        std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
    } else {
        requested
    }
}
