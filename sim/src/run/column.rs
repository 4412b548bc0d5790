//! The column scene of MODEL.md §5: place N grains between two walls,
//! settle them under gravity until at rest (preparation), remove the side
//! walls at t = 0 and follow the collapse until rest.

use std::time::Instant;

use crate::engine::rest::{CriterionKind, RestDetector};
use crate::engine::world::{PhaseTimes, World, WorldSettings};
use crate::model::failure::NumericalFailure;
use crate::model::grains::{Body, GrainSpec};
use crate::model::rng::Rng;
use crate::model::timestep::{self, LoadEstimate, TimeStepChoice};
use crate::model::walls::Wall;
use crate::run::placement;
use crate::run::scene::{PhaseSettings, Scene};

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
    /// The phase's fixed duration (`preparation.duration`, `collapse.duration`) elapsed.
    Duration,
}

impl StopReason {
    pub fn describe(self) -> &'static str {
        match self {
            StopReason::Rest(CriterionKind::Robust) => "at rest (robust criterion)",
            StopReason::Rest(CriterionKind::Study) => "at rest (study criterion: relative change of kinetic energy)",
            StopReason::Rest(CriterionKind::Asleep) => "at rest (every grain asleep)",
            StopReason::Duration => "fixed duration elapsed",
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
    #[error("{phase} interrupted at t = {time:.4} (signal, or the recorder stopped)")]
    Interrupted { phase: &'static str, time: f64 },
}

/// Called as a run goes on (progress display, the recorder).
pub trait Observer {
    /// At the start of a phase (for the collapse: walls removed, t = 0).
    fn phase_started(&mut self, _phase: Phase, _settings: &PhaseSettings, _world: &World) {}
    /// After every step; `t` is the phase time.
    fn stepped(&mut self, _phase: Phase, _t: f64, _world: &World) {}
    /// When a phase has ended (for the preparation: walls still in place).
    fn phase_ended(&mut self, _phase: Phase, _outcome: &PhaseOutcome, _world: &World) {}
    /// Asked after every step: true ends the run with [`RunError::Interrupted`].
    fn should_stop(&self) -> bool {
        false
    }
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
    /// `None` for a collapse started from a recorded preparation.
    pub preparation: Option<PhaseOutcome>,
    pub collapse: PhaseOutcome,
    pub dt: f64,
    pub steps: u64,
    pub wall_seconds: f64,
    /// Disc-steps per second of wall time.
    pub particle_steps_per_second: f64,
    pub times: PhaseTimes,
    pub neighbour_builds: u64,
    /// Sleepers at the end, falls, wakes and grain-steps asleep over the run.
    pub sleep: crate::engine::sleep::SleepCounts,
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
        let placed = placement::place(
            &mut rng,
            &radii,
            r0,
            scene.column.placement_fraction(),
            (m.density, m.mass_shape),
        );
        let (world, dt_choice) = Column::build_world(&scene, &placed.grains, placed.region_height)?;
        Ok(Column {
            scene,
            world,
            dt_choice,
            placement_height: placed.region_height,
        })
    }

    /// Chooses dt (unless the scene fixes it) and builds the world of
    /// `grains` with its floor and side walls.
    fn build_world(
        scene: &Scene,
        grains: &[GrainSpec],
        region_height: f64,
    ) -> Result<(World, Option<TimeStepChoice>), RunError> {
        let r0 = scene.column.half_width;
        let m = &scene.material;
        let (dt, choice) = match scene.integration.dt {
            Some(dt) => (dt, None),
            None => {
                let choice = timestep::choose(
                    &scene.contact.law(),
                    &load_estimate(scene, grains, region_height),
                    scene.steps_per_period(),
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
            mass_shape: m.mass_shape,
            drag: m.drag,
            rotational_drag: scene.rotational_drag(),
            dt,
            skin: scene.integration.skin,
            threads: effective_threads(scene.run.threads),
        };
        let walls = vec![Wall::floor(), Wall::left(r0), Wall::right(r0)];
        let mut world = World::new(grains, walls, settings);
        world.set_sleep(scene.integration.sleep.params(m.gravity, m.diameter_mean));
        Ok((world, choice))
    }

    /// A column whose preparation was recorded in `recording`: its grains
    /// (radii from the file), and the state of its `prepared` checkpoint, or
    /// of preparation frame `frame` (which must hold its contacts). The
    /// scene must describe the same grains; its contact law, friction,
    /// damping and the rest may differ.
    pub fn from_recording(
        scene: Scene,
        recording: &schemas::Recording,
        frame: Option<usize>,
    ) -> Result<Column, RunError> {
        let setup = |m: String| RunError::Setup(m);
        let file = recording.path().display().to_string();
        let st = &recording.statics;
        let col = &scene.column;
        if st.grains() != col.grains || st.discs_per_grain as usize != col.discs_per_grain {
            return Err(setup(format!(
                "column.grains = {}, column.discs_per_grain = {}, but {file} holds {} grains of {} disc(s)",
                col.grains,
                col.discs_per_grain,
                st.grains(),
                st.discs_per_grain
            )));
        }
        if recording.provenance.half_width != col.half_width {
            return Err(setup(format!(
                "column.half_width = {}, but {file} was prepared between walls at R0 = {}",
                col.half_width, recording.provenance.half_width
            )));
        }
        let state = match frame {
            None => recording.checkpoint("prepared"),
            Some(k) => recording.frame(k, true),
        }
        .map_err(|e| setup(e.to_string()))?;
        if let Some(k) = frame {
            if state.phase != schemas::Phase::Preparation as u8 {
                return Err(setup(format!(
                    "frame {k} of {file} is a collapse frame; --from continues from a preparation frame"
                )));
            }
            if state.contacts.is_none() {
                return Err(setup(format!(
                    "frame {k} of {file} holds no contacts, whose springs a restart needs: record it with \
                     record.preparation.contacts = true, or start from the prepared checkpoint (no --frame)"
                )));
            }
        }
        let nl = col.discs_per_grain;
        let m = &scene.material;
        let mut specs = Vec::with_capacity(st.grains());
        for g in 0..st.grains() {
            let radii = st.radius[g * nl..(g + 1) * nl].to_vec();
            let mass = Body::shaped(&radii, m.density, m.mass_shape).mass;
            if (mass - st.grain_mass[g]).abs() > 1e-12 * mass {
                return Err(setup(format!(
                    "material.density = {} with material.mass_shape = \"{}\" gives grain {g} a mass of \
                     {mass}, {file} records {}: the packing was made with another density or mass shape",
                    m.density,
                    m.mass_shape.name(),
                    st.grain_mass[g]
                )));
            }
            specs.push(GrainSpec {
                x: state.grain_position[2 * g],
                y: state.grain_position[2 * g + 1],
                theta: state.grain_orientation[g],
                vx: state.grain_velocity[2 * g],
                vy: state.grain_velocity[2 * g + 1],
                omega: state.grain_angular_velocity[g],
                radii,
            });
        }
        let placement_height = recording.provenance.placement_height;
        let (world, dt_choice) = Column::build_world(&scene, &specs, placement_height)?;
        let mut column = Column {
            scene,
            world,
            dt_choice,
            placement_height,
        };
        column
            .world
            .restore(&state)
            .map_err(|e| setup(format!("{file}: {e}")))?;
        Ok(column)
    }

    /// Prepares and collapses the column.
    pub fn run(&mut self, observer: &mut dyn Observer) -> Result<Outcome, RunError> {
        let start = Instant::now();
        let steps0 = self.world.steps;
        self.renumber();
        let preparation = self.run_phase(Phase::Preparation, observer)?;
        self.collapse(Some(preparation), start, steps0, observer)
    }

    /// Collapses a column already prepared (see [`Column::from_recording`]).
    pub fn run_prepared(&mut self, observer: &mut dyn Observer) -> Result<Outcome, RunError> {
        let start = Instant::now();
        let steps0 = self.world.steps;
        self.collapse(None, start, steps0, observer)
    }

    fn collapse(
        &mut self,
        preparation: Option<PhaseOutcome>,
        start: Instant,
        steps0: u64,
        observer: &mut dyn Observer,
    ) -> Result<Outcome, RunError> {
        // Renumbered before anything is summed over the grains, so that a
        // collapse continued from a recorded preparation sums as this one.
        self.renumber();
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
            sleep: self.world.sleep_counts(),
        })
    }

    /// Renumbers the grains by position now and every
    /// [`RENUMBER_EVERY_STEPS`] steps (see [`crate::engine::numbering`]).
    fn renumber(&mut self) {
        self.world.renumber();
        self.world.set_renumbering(RENUMBER_EVERY_STEPS);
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
        let fixed = settings.duration;
        // Energy can only be dissipated: twice what the phase starts with is a blow-up.
        let energy = self.world.last.kinetic() + self.world.gravitational_energy() + self.world.elastic_energy();
        self.world.energy_bound = 2.0 * energy.max(0.0) + 1e-12;
        let (drag, rotational_drag) = self.scene.phase_drag(&settings);
        let now = self.world.settings();
        if (drag, rotational_drag) != (now.drag, now.rotational_drag) {
            self.world.set_drag(drag, rotational_drag);
        }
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
            if observer.should_stop() {
                return Err(RunError::Interrupted {
                    phase: phase.name(),
                    time: t,
                });
            }
            let reason = match fixed {
                Some(d) if t >= d => Some(StopReason::Duration),
                Some(_) => None,
                None => rest
                    .update(t, &self.world.last)
                    .then_some(StopReason::Rest(self.scene.rest.criterion)),
            };
            if let Some(reason) = reason {
                let outcome = PhaseOutcome {
                    reason,
                    duration: t,
                    steps: self.world.steps - steps0,
                };
                observer.phase_ended(phase, &outcome, &self.world);
                return Ok(outcome);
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

/// Steps between two renumberings of the grains by position: often enough
/// that flowing grains keep nearby numbers, rarely enough that its cost
/// (about that of a neighbour-list build) stays small.
pub const RENUMBER_EVERY_STEPS: u64 = 1000;

/// The load a scene implies for the time-step choice.
fn load_estimate(scene: &Scene, grains: &[GrainSpec], region_height: f64) -> LoadEstimate {
    let m = &scene.material;
    let bodies: Vec<Body> = grains
        .iter()
        .map(|g| Body::shaped(&g.radii, m.density, m.mass_shape))
        .collect();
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
    // Grains fall in the preparation, at its drag.
    let drag = scene.column.discs_per_grain as f64 * scene.phase_drag(&scene.preparation).0;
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
