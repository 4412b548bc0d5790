//! The world: grains, walls, the contact model and the time step, advanced
//! one step at a time. The step order is fixed (as in LAMMPS): first kick
//! and drift → derive disc states (rods) → rebuild the neighbour list if
//! needed → pair forces → gather per disc with walls and gravity → second
//! kick, with kinetic energy and failure checks.

use std::ops::Range;
use std::time::{Duration, Instant};

use crate::engine::batch::PairSprings;
use crate::engine::forces::{
    ContactTotals, DiscState, ForceScratch, NearWall, PendingSum, block_pass, boundary_pass, disc_forces, near_walls,
};
use crate::engine::neighbour::{DISCS_PER_BLOCK, NeighbourList, max_displacement_squared};
use crate::engine::numbering::{Numbering, invert, spatial_order};
use crate::engine::sleep::{Sleep, SleepCounts, SleepParams, SleepSums};
use crate::model::contact::law::{ElasticLaw, Law, WithLaw};
use crate::model::contact::rolling::{DiscInertia, RollingModel, rolling_radius};
use crate::model::contact::{ContactParams, ContactStep, Springs};
use crate::model::failure::{FailureKind, NumericalFailure};
use crate::model::grains::{self, Discs, GrainSpec, Grains, MassShape};
use crate::model::integrator::{Coefficients, KickArrays, first_kick, second_kick};
use crate::model::walls::{MAX_WALLS, Wall};
use crate::par::team::MAX_THREADS;
use crate::par::{Alone, Share, Shared, SharedTriple, Shares, chunk_count, for_each_share};

mod diagnosis;
mod observables;
mod passes;

/// Grains per chunk of a per-grain pass (fixed: results never depend on the
/// thread count).
const GRAIN_CHUNK: usize = DISCS_PER_BLOCK;
/// Discs per chunk of a per-disc pass.
const DISC_CHUNK: usize = DISCS_PER_BLOCK;

/// Everything the step needs besides the state.
#[derive(Clone, Copy, Debug)]
pub struct WorldSettings {
    /// Gravity vector (length/time²).
    pub gravity: [f64; 2],
    pub law: Law,
    pub contact: ContactParams,
    /// ρ, and whether the disc masses are those of spheres or of flat discs.
    pub density: f64,
    pub mass_shape: MassShape,
    /// α (translation) and α_r (rotation), per disc.
    pub drag: f64,
    pub rotational_drag: f64,
    /// Time step (time).
    pub dt: f64,
    /// Neighbour-list skin (length).
    pub skin: f64,
    /// Threads of the world's team: 1 runs every pass on the calling thread.
    pub threads: usize,
}

/// Sums of a per-grain pass.
#[derive(Clone, Copy, Debug, Default)]
struct GrainTotals {
    kinetic_translation: f64,
    kinetic_rotation: f64,
    /// max |V|² and max (|ω|·reach)²
    max_speed_squared: f64,
    max_spin_squared: f64,
    check: ContactTotals,
    sleep: SleepSums,
}

impl GrainTotals {
    /// Adds a chunk's [`kinetic_sums`].
    fn add_kinetic(&mut self, [kt, kr, v2, spin2]: [f64; 4]) {
        self.kinetic_translation += kt;
        self.kinetic_rotation += kr;
        self.max_speed_squared = self.max_speed_squared.max(v2);
        self.max_spin_squared = self.max_spin_squared.max(spin2);
    }
    fn summary(&self) -> StepSummary {
        StepSummary {
            kinetic_translation: self.kinetic_translation,
            kinetic_rotation: self.kinetic_rotation,
            max_speed: self.max_speed_squared.sqrt() + self.max_spin_squared.sqrt(),
            asleep: self.sleep.asleep as usize,
        }
    }
    fn merge(self, o: Self) -> Self {
        GrainTotals {
            kinetic_translation: self.kinetic_translation + o.kinetic_translation,
            kinetic_rotation: self.kinetic_rotation + o.kinetic_rotation,
            max_speed_squared: self.max_speed_squared.max(o.max_speed_squared),
            max_spin_squared: self.max_spin_squared.max(o.max_spin_squared),
            check: self.check.merge(o.check),
            sleep: self.sleep.merge(o.sleep),
        }
    }
}

/// Wall time spent in each phase of the step.
#[derive(Clone, Copy, Debug, Default)]
pub struct PhaseTimes {
    pub integration: Duration,
    pub neighbour: Duration,
    pub forces: Duration,
}

/// What the last step left: energies and speeds at t(n+1).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepSummary {
    /// Σ ½·M·|V|²
    pub kinetic_translation: f64,
    /// Σ ½·J·ω²
    pub kinetic_rotation: f64,
    /// Largest |V| of a grain plus largest |ω|·reach of a grain (a bound
    /// on the fastest material point).
    pub max_speed: f64,
    /// Grains asleep (zero without sleeping grains).
    pub asleep: usize,
}

impl StepSummary {
    pub fn kinetic(&self) -> f64 {
        self.kinetic_translation + self.kinetic_rotation
    }
}

/// Energy dissipated since the world was built (energy), summed step by
/// step when [`World::set_work_tracking`] is on: with it, kinetic +
/// gravitational + elastic energy + these terms stays at its initial value
/// up to the integrator's O(dt²) error.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DissipatedEnergy {
    /// By the normal viscous term β_n·δ̇.
    pub normal_damping: f64,
    /// By the Coulomb cap and the tangential springs of opening contacts.
    pub friction: f64,
    /// By the drag of the medium, α and α_r.
    pub drag: f64,
    /// By the rolling resistance, −Σ M_r·ω_r·dt (less the change of the
    /// rolling springs' energy, EPSD).
    pub rolling: f64,
    /// By the tangential dashpot while contacts stick, Σ γ_t·v_t²·dt.
    pub tangential_damping: f64,
    /// Elastic energy of the wall contacts when their walls were removed.
    pub wall_removal: f64,
    /// Kinetic energy of grains when they fell asleep (see
    /// [`crate::engine::sleep`]).
    pub sleep: f64,
}

impl DissipatedEnergy {
    pub fn total(&self) -> f64 {
        self.normal_damping
            + self.friction
            + self.drag
            + self.rolling
            + self.wall_removal
            + self.tangential_damping
            + self.sleep
    }
}

/// Grains, walls and the contact model, advanced by [`World::step`].
#[derive(Clone)]
pub struct World {
    pub grains: Grains,
    pub discs: Discs,
    pub walls: Vec<Wall>,
    /// Tangential spring of each disc against each wall.
    pub(crate) wall_xi: Vec<[f64; MAX_WALLS]>,
    /// Rolling spring θ_r of each disc against each wall (rad); zero
    /// without EPSD rolling resistance.
    pub(crate) wall_roll: Vec<[f64; MAX_WALLS]>,
    /// Discs within a skin of a wall at the last list build.
    near_walls: Vec<NearWall>,
    /// The threads' shares of the grains and of the discs (the same for
    /// single-disc grains): every pass over them keeps to these.
    grain_shares: Shares,
    disc_shares: Shares,
    settings: WorldSettings,
    /// The kicks' coefficients, as arrays (see [`KickArrays`]).
    kick: KickArrays,
    pub(crate) list: NeighbourList,
    /// The new tangential spring of each listed pair, written by the force
    /// pass while it reads the list's springs (length; see
    /// [`NeighbourList::advance_springs`]). One per pair after each build.
    next_springs: Vec<f64>,
    /// The same for the rolling springs, with rolling resistance (rad).
    next_rolls: Vec<f64>,
    /// Each thread's scratch of the force pass: its batch lanes and the
    /// pairs reaching into its share.
    force_scratch: Vec<ForceScratch>,
    /// Packed disc state the pair loop reads (v½ during a step).
    state: Vec<DiscState>,
    /// Per-disc sums of the force pass (see [`block_pass`]).
    pending: Vec<PendingSum>,
    pair_checks: Vec<ContactTotals>,
    /// Per block of single-disc grains: its pairs' checks and its grains' sums.
    block_totals: Vec<(ContactTotals, GrainTotals)>,
    disc_checks: Vec<ContactTotals>,
    grain_totals: Vec<GrainTotals>,
    /// The ids of the grains and discs, by internal number.
    numbering: Numbering,
    /// While set, every pass runs on the calling thread (see [`Alone`]).
    alone: Alone,
    /// True when discs are derived from grains (some N_l > 1, or forced).
    rod_path: bool,
    /// Sum the dissipated energy every step.
    track_work: bool,
    /// Sleeping grains, when the world lets grains sleep.
    pub(crate) sleep: Option<Sleep>,
    pub dissipated: DissipatedEnergy,
    /// Simulated time (time) and steps taken.
    pub time: f64,
    pub steps: u64,
    /// Kinetic energy above which the step reports a blow-up.
    pub energy_bound: f64,
    pub last: StepSummary,
    pub times: PhaseTimes,
}

impl World {
    /// Builds a world from grain specs and walls, and evaluates the forces
    /// of the initial state (without advancing any tangential spring).
    pub fn new(specs: &[GrainSpec], walls: Vec<Wall>, mut settings: WorldSettings) -> Self {
        assert!(walls.len() <= MAX_WALLS, "at most {MAX_WALLS} walls");
        settings.contact.rolling.inertia = DiscInertia::new(settings.mass_shape, settings.density);
        let (grains, discs) = grains::build(
            specs,
            (settings.density, settings.mass_shape),
            settings.drag,
            settings.rotational_drag,
        );
        let rod_path = discs.len() != grains.len();
        let n_discs = discs.len();
        let alone = Alone::default();
        let mut world = World {
            kick: KickArrays::default(),
            list: NeighbourList::new(settings.skin).with_rolling(settings.contact.rolling.model == RollingModel::Epsd),
            next_springs: Vec::new(),
            next_rolls: Vec::new(),
            force_scratch: vec![ForceScratch::default(); settings.threads.clamp(1, MAX_THREADS)],
            state: vec![DiscState::default(); n_discs],
            pending: vec![PendingSum::default(); n_discs],
            pair_checks: vec![ContactTotals::default(); chunk_count(n_discs, DISCS_PER_BLOCK)],
            block_totals: vec![Default::default(); chunk_count(n_discs, DISCS_PER_BLOCK)],
            disc_checks: vec![ContactTotals::default(); chunk_count(n_discs, DISC_CHUNK)],
            grain_totals: vec![GrainTotals::default(); chunk_count(grains.len(), GRAIN_CHUNK)],
            wall_xi: vec![[0.0; MAX_WALLS]; n_discs],
            wall_roll: vec![[0.0; MAX_WALLS]; n_discs],
            near_walls: Vec::new(),
            numbering: Numbering::identity(grains.len(), n_discs),
            grain_shares: Shares::new(settings.threads, grains.len(), GRAIN_CHUNK).with_alone(alone.clone()),
            disc_shares: Shares::new(settings.threads, n_discs, DISC_CHUNK).with_alone(alone.clone()),
            alone,
            grains,
            discs,
            walls,
            settings,
            rod_path: false,
            track_work: false,
            sleep: None,
            dissipated: DissipatedEnergy::default(),
            time: 0.0,
            steps: 0,
            energy_bound: f64::INFINITY,
            last: StepSummary::default(),
            times: PhaseTimes::default(),
        };
        world.set_rod_path(rod_path);
        world.set_dt(settings.dt);
        world.initial_forces();
        world
    }

    /// Routes even single-disc grains through the rod path (derived disc
    /// states, force reduction to grains); results are identical.
    pub fn set_rod_path(&mut self, on: bool) {
        let on = on || self.discs.len() != self.grains.len();
        self.rod_path = on;
        let n = if on { self.discs.len() } else { 0 };
        for v in [
            &mut self.discs.x,
            &mut self.discs.y,
            &mut self.discs.fx,
            &mut self.discs.fy,
            &mut self.discs.torque,
        ] {
            v.clear();
            v.resize(n, 0.0);
        }
        self.refresh_state();
    }

    pub fn rod_path(&self) -> bool {
        self.rod_path
    }

    /// Sums the energy dissipated by damping, friction and drag every step
    /// (into [`World::dissipated`]); off, the force loop skips that work.
    pub fn set_work_tracking(&mut self, on: bool) {
        self.track_work = on;
    }

    pub fn settings(&self) -> &WorldSettings {
        &self.settings
    }

    pub fn list(&self) -> &NeighbourList {
        &self.list
    }

    /// Changes the time step (recomputes the per-grain coefficients).
    pub fn set_dt(&mut self, dt: f64) {
        self.settings.dt = dt;
        let g = &self.grains;
        let coefficients: Vec<Coefficients> = (0..g.len())
            .map(|i| Coefficients::new(g.mass[i], g.inertia[i], g.drag[i], g.rotational_drag[i], dt))
            .collect();
        self.kick = KickArrays::new(&coefficients);
        if let Some(s) = &mut self.sleep {
            s.set_dt(dt);
        }
    }

    /// Lets grains sleep with `params` (see [`crate::engine::sleep`]), or
    /// not (`None`: every grain awake, the step as without sleep). Grains
    /// start awake.
    pub fn set_sleep(&mut self, params: Option<SleepParams>) {
        self.sleep = params.map(|p| Sleep::new(p, self.grains.len(), self.discs.len(), self.settings.dt));
    }

    /// Sleepers after the last step, falls and wakes so far (zero without sleep).
    pub fn sleep_counts(&self) -> SleepCounts {
        self.sleep.as_ref().map(|s| s.counts).unwrap_or_default()
    }

    /// Whether grain `g` (internal number) is asleep.
    pub fn is_asleep(&self, g: usize) -> bool {
        self.sleep.as_ref().is_some_and(|s| s.awake[g] == 0.0)
    }

    /// Changes α and α_r per disc (recomputes the grains' drag and the
    /// kicks' coefficients); with both zero the step takes its drag-free path.
    pub fn set_drag(&mut self, drag: f64, rotational_drag: f64) {
        self.settings.drag = drag;
        self.settings.rotational_drag = rotational_drag;
        self.grains.set_drag(&self.discs, drag, rotational_drag);
        self.set_dt(self.settings.dt);
    }

    /// Deactivates the wall called `name`; it exerts no force from the next
    /// force evaluation on.
    /// Every sleeper wakes.
    pub fn remove_wall(&mut self, name: &str) {
        if let Some(s) = &mut self.sleep {
            s.wake_all();
        }
        let released = self.wall_elastic_energy(Some(name));
        self.dissipated.wall_removal += released;
        for (k, w) in self.walls.iter_mut().enumerate() {
            if w.name == name {
                w.active = false;
                for s in self.wall_xi.iter_mut().chain(&mut self.wall_roll) {
                    s[k] = 0.0;
                }
            }
        }
    }

    /// Disc positions (derived for rods, the grains' own for discs).
    pub fn disc_positions(&self) -> (&[f64], &[f64]) {
        if self.rod_path {
            (&self.discs.x, &self.discs.y)
        } else {
            (&self.grains.x, &self.grains.y)
        }
    }

    fn friction(&self) -> bool {
        self.settings.contact.friction > 0.0
    }

    fn rolling(&self) -> bool {
        self.settings.contact.rolling.on()
    }

    /// Whether a list build carries springs over: ξ with friction, θ_r with
    /// rolling resistance.
    fn keeps_history(&self) -> bool {
        self.friction() || self.rolling()
    }

    fn drag(&self) -> bool {
        self.settings.drag > 0.0 || self.settings.rotational_drag > 0.0
    }

    /// Advances one step of dt (and renumbers the grains after it when
    /// [`World::set_renumbering`] asks).
    pub fn step(&mut self) -> Result<(), NumericalFailure> {
        let law = self.settings.law;
        law.with(Step(self))?;
        let n = &self.numbering;
        if n.every > 0 && self.steps >= n.steps_at_last + n.every {
            self.renumber();
        }
        Ok(())
    }

    /// Renumber the grains by position every `steps` steps after the last
    /// [`World::renumber`] (0: only then). A schedule in steps, not in list
    /// builds, keeps the trajectory independent of the skin.
    pub fn set_renumbering(&mut self, steps: u64) {
        self.numbering.every = steps;
    }

    /// The handle that makes every pass run on the calling thread while it
    /// is set (the same results; see [`Alone`]). Shared by clones of the world.
    pub fn alone(&self) -> Alone {
        self.alone.clone()
    }

    /// Each thread's time in its shares of the passes so far: over grains
    /// (kick and drift, the rods' derivation and reduction, the discs' pairs
    /// and second kick) and over the rods' discs (their pairs and walls);
    /// none when the world runs on one thread. For reports, not the step.
    pub fn share_busy(&self) -> Vec<Duration> {
        // Both shares are made for the same thread count.
        let discs = self.disc_shares.busy_total();
        self.grain_shares
            .busy_total()
            .iter()
            .zip(discs)
            .map(|(g, d)| *g + *d)
            .collect()
    }

    /// The ids of the grains and discs by internal number: every array of
    /// [`World::grains`] and [`World::discs`] is by internal number.
    pub fn numbering(&self) -> &Numbering {
        &self.numbering
    }

    /// Renumbers the grains by position ([`spatial_order`]) and rebuilds
    /// the neighbour list keeping every spring: the same state under other
    /// internal numbers. The order depends only on positions and ids, so a
    /// run restored from a recorded frame renumbers as the recorded run did.
    pub fn renumber(&mut self) {
        // Cells of the largest diameter (not of the list's range: the
        // order, and so the summation order, must not depend on the skin).
        let cell = 2.0 * self.discs.radius.iter().copied().fold(0.0, f64::max);
        let Numbering {
            grain_id,
            disc_id,
            buffers: b,
            ..
        } = &mut self.numbering;
        spatial_order(
            &self.grains.x,
            &self.grains.y,
            grain_id,
            cell,
            &mut b.keys,
            &mut b.grain_order,
        );
        grains::renumber(
            &mut self.grains,
            &mut self.discs,
            &b.grain_order,
            &mut b.disc_order,
            &mut b.arrays,
        );
        self.kick.permute(&b.grain_order, &mut b.arrays.f64s);
        grains::permute(&mut self.wall_xi, &b.disc_order, &mut b.walls);
        grains::permute(&mut self.wall_roll, &b.disc_order, &mut b.walls);
        grains::permute(grain_id, &b.grain_order, &mut b.ids);
        grains::permute(disc_id, &b.disc_order, &mut b.ids);
        if let Some(s) = &mut self.sleep {
            s.permute(&b.grain_order);
        }
        invert(&b.disc_order, &mut b.inverse);
        self.list.renumber(&b.inverse);
        self.refresh_state();
        self.rebuild_list(self.keeps_history());
        self.numbering.steps_at_last = self.steps;
    }

    /// The step with the work tracking, friction, rolling resistance and
    /// drag the world has, each chosen at compile time (a step without
    /// friction, rolling resistance or drag pays nothing for them).
    fn step_with_law<L: ElasticLaw>(&mut self, law: L) -> Result<(), NumericalFailure> {
        let step = ContactStep::new(law, self.settings.contact, Springs::Advance { dt: self.settings.dt });
        if self.rolling() {
            self.step_with_rolling::<L, true>(step)
        } else {
            self.step_with_rolling::<L, false>(step)
        }
    }

    fn step_with_rolling<L: ElasticLaw, const ROLLING: bool>(
        &mut self,
        step: ContactStep<L>,
    ) -> Result<(), NumericalFailure> {
        match (self.track_work, self.friction(), self.drag()) {
            (true, true, true) => self.step_impl::<L, true, ROLLING, true, true>(step),
            (true, true, false) => self.step_impl::<L, true, ROLLING, false, true>(step),
            (true, false, true) => self.step_impl::<L, false, ROLLING, true, true>(step),
            (true, false, false) => self.step_impl::<L, false, ROLLING, false, true>(step),
            (false, true, true) => self.step_impl::<L, true, ROLLING, true, false>(step),
            (false, true, false) => self.step_impl::<L, true, ROLLING, false, false>(step),
            (false, false, true) => self.step_impl::<L, false, ROLLING, true, false>(step),
            (false, false, false) => self.step_impl::<L, false, ROLLING, false, false>(step),
        }
    }

    /// The forces of the current state, springs held (not advanced).
    fn initial_forces(&mut self) {
        self.refresh_state();
        let law = self.settings.law;
        law.with(InitialForces(self));
        self.last = self.measure_kinetic();
    }

    fn step_impl<L: ElasticLaw, const FRICTION: bool, const ROLLING: bool, const DRAG: bool, const WORK: bool>(
        &mut self,
        step: ContactStep<L>,
    ) -> Result<(), NumericalFailure> {
        let t0 = Instant::now();
        let (mut moved, drag_work) = self.kick_drift::<DRAG, WORK>();
        if self.rod_path {
            moved = self.derive_discs();
        }
        let t1 = Instant::now();
        let rebuilt = self.list.needs_rebuild_after(moved, self.state.len());
        if rebuilt {
            self.rebuild_list(FRICTION || ROLLING);
        }
        if let Some(s) = &mut self.sleep
            && s.stale
        {
            s.refresh(&self.list, &self.discs.grain);
        }
        let t2 = Instant::now();
        let totals = self.forces_impl::<L, FRICTION, ROLLING, DRAG, true, WORK>(step);
        if WORK {
            let d = &mut self.dissipated;
            d.normal_damping += totals.check.work.normal_damping;
            d.friction += totals.check.work.friction;
            d.rolling += totals.check.work.rolling;
            d.tangential_damping += totals.check.work.tangential_damping;
            d.drag += drag_work;
            d.sleep += totals.sleep.energy;
        }
        if let Some(s) = &mut self.sleep {
            let t = totals.sleep;
            s.counts.asleep = t.asleep as usize;
            s.counts.asleep_grain_steps += t.asleep as u64;
            s.counts.fell += t.fell as u64;
            s.counts.woke += t.woke as u64;
            s.stale |= t.fell > 0 || t.woke > 0;
        }
        let t3 = Instant::now();
        self.times.integration += t1 - t0;
        self.times.neighbour += t2 - t1;
        self.times.forces += t3 - t2;
        self.time += self.settings.dt;
        self.steps += 1;
        self.last = totals.summary();
        self.check(totals)
    }

    pub(crate) fn rebuild_list(&mut self, keep_history: bool) {
        let (x, y) = if self.rod_path {
            (&self.discs.x, &self.discs.y)
        } else {
            (&self.grains.x, &self.grains.y)
        };
        self.list.build(
            x,
            y,
            &self.discs.radius,
            &self.discs.grain,
            keep_history,
            if self.alone.is_set() { 1 } else { self.settings.threads },
        );
        // One new spring per pair; the values left in it are never read (the
        // force pass writes every pair's before `advance_springs`).
        self.next_springs.resize(self.list.pairs.len(), 0.0);
        self.next_rolls.resize(self.list.roll.len(), 0.0);
        near_walls(
            &self.walls,
            x,
            y,
            &self.discs.radius,
            self.list.skin,
            &mut self.near_walls,
        );
        let cross = self.list.cross_count();
        for b in &mut self.force_scratch {
            b.reserve(cross);
        }
        if let Some(s) = &mut self.sleep {
            s.refresh(&self.list, &self.discs.grain);
        }
    }
}

/// |x_i − x_j| of discs i and j, as √(dx² + dy²), the force kernel's form
/// (`hypot` is several times slower and differs in the last bit).
#[inline]
pub(crate) fn centre_distance(x: &[f64], y: &[f64], i: usize, j: usize) -> f64 {
    let (dx, dy) = (x[i] - x[j], y[i] - y[j]);
    (dx * dx + dy * dy).sqrt()
}

/// [`World::step`] with the world's law as its own type.
struct Step<'a>(&'a mut World);

impl WithLaw for Step<'_> {
    type Output = Result<(), NumericalFailure>;
    fn run<L: ElasticLaw>(self, law: L) -> Self::Output {
        self.0.step_with_law(law)
    }
}

/// [`World::initial_forces`] with the world's law as its own type: the
/// friction and drag passes on (with μ or α zero they add nothing), the
/// rolling torques when the contacts have them, no kick, no work.
struct InitialForces<'a>(&'a mut World);

impl WithLaw for InitialForces<'_> {
    type Output = ();
    fn run<L: ElasticLaw>(self, law: L) {
        let step = ContactStep::new(law, self.0.settings.contact, Springs::Hold);
        if self.0.rolling() {
            self.0.forces_impl::<L, true, true, true, false, false>(step);
        } else {
            self.0.forces_impl::<L, true, false, true, false, false>(step);
        }
    }
}
