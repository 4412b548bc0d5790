//! The world: grains, walls, the contact model and the time step, advanced
//! one step at a time. The step order is fixed (as in LAMMPS): first kick
//! and drift → derive disc states (rods) → rebuild the neighbour list if
//! needed → pair forces → gather per disc with walls and gravity → second
//! kick, with kinetic energy and failure checks.

use std::ops::Range;
use std::time::{Duration, Instant};

use crate::failure::{FailureKind, NumericalFailure};
use crate::forces::{
    ContactTotals, DiscState, ForceScratch, NearWall, PendingSum, block_pass, boundary_pass, disc_forces, near_walls,
};
use crate::grains::{self, Discs, GrainSpec, Grains};
use crate::integrator::{Coefficients, KickArrays, first_kick, second_kick};
use crate::model::contact::law::{ElasticLaw, Law, WithLaw};
use crate::model::contact::{ContactParams, ContactStep, Springs};
use crate::neighbour::{DISCS_PER_BLOCK, NeighbourList, max_displacement_squared};
use crate::numbering::{Numbering, invert, spatial_order};
use crate::par::{Alone, Share, Shared, SharedTriple, Shares, chunk_count, for_each_share};
use crate::team::MAX_THREADS;
use crate::walls::{MAX_WALLS, Wall};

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
    /// ρ, for the disc masses (as spheres).
    pub density: f64,
    /// α (translation) and α_r (rotation), per disc.
    pub drag: f64,
    pub rotational_drag: f64,
    /// Time step (time).
    pub dt: f64,
    /// Neighbour-list skin (length).
    pub skin: f64,
    /// 1 runs every pass serially; more uses the current rayon pool.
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
        }
    }
    fn merge(self, o: Self) -> Self {
        GrainTotals {
            kinetic_translation: self.kinetic_translation + o.kinetic_translation,
            kinetic_rotation: self.kinetic_rotation + o.kinetic_rotation,
            max_speed_squared: self.max_speed_squared.max(o.max_speed_squared),
            max_spin_squared: self.max_spin_squared.max(o.max_spin_squared),
            check: self.check.merge(o.check),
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
    /// Elastic energy of the wall contacts when their walls were removed.
    pub wall_removal: f64,
}

impl DissipatedEnergy {
    pub fn total(&self) -> f64 {
        self.normal_damping + self.friction + self.drag + self.wall_removal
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
    pub fn new(specs: &[GrainSpec], walls: Vec<Wall>, settings: WorldSettings) -> Self {
        assert!(walls.len() <= MAX_WALLS, "at most {MAX_WALLS} walls");
        let (grains, discs) = grains::build(specs, settings.density, settings.drag, settings.rotational_drag);
        let rod_path = discs.len() != grains.len();
        let n_discs = discs.len();
        let alone = Alone::default();
        let mut world = World {
            kick: KickArrays::default(),
            list: NeighbourList::new(settings.skin),
            force_scratch: vec![ForceScratch::default(); settings.threads.clamp(1, MAX_THREADS)],
            state: vec![DiscState::default(); n_discs],
            pending: vec![PendingSum::default(); n_discs],
            pair_checks: vec![ContactTotals::default(); chunk_count(n_discs, DISCS_PER_BLOCK)],
            block_totals: vec![Default::default(); chunk_count(n_discs, DISCS_PER_BLOCK)],
            disc_checks: vec![ContactTotals::default(); chunk_count(n_discs, DISC_CHUNK)],
            grain_totals: vec![GrainTotals::default(); chunk_count(grains.len(), GRAIN_CHUNK)],
            wall_xi: vec![[0.0; MAX_WALLS]; n_discs],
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
    }

    /// Deactivates the wall called `name`; it exerts no force from the next
    /// force evaluation on.
    pub fn remove_wall(&mut self, name: &str) {
        let released = self.wall_elastic_energy(Some(name));
        self.dissipated.wall_removal += released;
        for (k, w) in self.walls.iter_mut().enumerate() {
            if w.name == name {
                w.active = false;
                for s in &mut self.wall_xi {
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
        grains::permute(grain_id, &b.grain_order, &mut b.ids);
        grains::permute(disc_id, &b.disc_order, &mut b.ids);
        invert(&b.disc_order, &mut b.inverse);
        self.list.renumber(&b.inverse);
        self.refresh_state();
        self.rebuild_list(self.friction());
        self.numbering.steps_at_last = self.steps;
    }

    /// The step with the work tracking, friction and drag the world has,
    /// each chosen at compile time (a step without friction or drag pays
    /// nothing for them).
    fn step_with_law<L: ElasticLaw>(&mut self, law: L) -> Result<(), NumericalFailure> {
        let step = ContactStep::new(law, self.settings.contact, Springs::Advance { dt: self.settings.dt });
        match (self.track_work, self.friction(), self.drag()) {
            (true, true, true) => self.step_impl::<L, true, true, true>(step),
            (true, true, false) => self.step_impl::<L, true, false, true>(step),
            (true, false, true) => self.step_impl::<L, false, true, true>(step),
            (true, false, false) => self.step_impl::<L, false, false, true>(step),
            (false, true, true) => self.step_impl::<L, true, true, false>(step),
            (false, true, false) => self.step_impl::<L, true, false, false>(step),
            (false, false, true) => self.step_impl::<L, false, true, false>(step),
            (false, false, false) => self.step_impl::<L, false, false, false>(step),
        }
    }

    /// The forces of the current state, springs held (not advanced).
    fn initial_forces(&mut self) {
        self.refresh_state();
        let law = self.settings.law;
        law.with(InitialForces(self));
        self.last = self.measure_kinetic();
    }

    fn step_impl<L: ElasticLaw, const FRICTION: bool, const DRAG: bool, const WORK: bool>(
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
            self.rebuild_list(FRICTION);
        }
        let t2 = Instant::now();
        let totals = self.forces_impl::<L, FRICTION, DRAG, true, WORK>(step);
        if WORK {
            let d = &mut self.dissipated;
            d.normal_damping += totals.check.work.normal_damping;
            d.friction += totals.check.work.friction;
            d.drag += drag_work;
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
    }

    /// First kick and drift of every grain (MODEL.md §4); single-disc
    /// grains also refresh the packed disc state the pair loop reads, and
    /// the pass returns the largest squared displacement of a disc since
    /// the list's build (rods: see [`Self::derive_discs`]).
    fn kick_drift<const DRAG: bool, const WORK: bool>(&mut self) -> (f64, f64) {
        let dt = self.settings.dt;
        let pack = !self.rod_path;
        let g = &mut self.grains;
        let n = g.len();
        let position = SharedTriple::new(&mut g.x, &mut g.y, &mut g.theta);
        let velocity = SharedTriple::new(&mut g.vx, &mut g.vy, &mut g.omega);
        let sstate = Shared::new(&mut self.state);
        let (fx, fy, tq) = (&g.fx, &g.fy, &g.torque);
        let radius = &self.discs.radius;
        let kick = &self.kick;
        let (ref_x, ref_y) = self.list.reference_positions();
        let measure = pack && ref_x.len() == n;
        // Per chunk: (largest displacement², energy drag dissipated).
        let mut moved = [(0.0, 0.0); 64];
        let chunk = n.div_ceil(moved.len()).max(GRAIN_CHUNK);
        for_each_share(&mut self.grain_shares, n, chunk, &mut moved, |r, _| {
            // SAFETY: chunks are disjoint ranges of 0..n.
            let ((x, y, th), (vx, vy, w)) = unsafe { (position.range(r.clone()), velocity.range(r.clone())) };
            // Every slice cut to the chunk, indexed by k < len: no bounds checks.
            let len = r.len();
            let (fx, fy, tq) = (&fx[r.clone()][..len], &fy[r.clone()][..len], &tq[r.clone()][..len]);
            let (hm, db) = (
                &kick.half_dt_over_mass[r.clone()][..len],
                &kick.drag_before[r.clone()][..len],
            );
            let (hi, rb) = (
                &kick.half_dt_over_inertia[r.clone()][..len],
                &kick.rot_drag_before[r.clone()][..len],
            );
            let (x, y, th, vx, vy, w) = (
                &mut x[..len],
                &mut y[..len],
                &mut th[..len],
                &mut vx[..len],
                &mut vy[..len],
                &mut w[..len],
            );
            for k in 0..len {
                vx[k] = first_kick::<DRAG>(vx[k], fx[k], hm[k], db[k]);
                vy[k] = first_kick::<DRAG>(vy[k], fy[k], hm[k], db[k]);
                w[k] = first_kick::<DRAG>(w[k], tq[k], hi[k], rb[k]);
                x[k] += dt * vx[k];
                y[k] += dt * vy[k];
                th[k] += dt * w[k];
            }
            let drag_work = if DRAG && WORK {
                let (ddt, rdt) = (&kick.drag_dt[r.clone()][..len], &kick.rot_drag_dt[r.clone()][..len]);
                drag_work_lanes(vx, vy, w, ddt, rdt)
            } else {
                0.0
            };
            if pack {
                // SAFETY: as above (grain i is disc i here).
                let state = unsafe { sstate.range(r.clone()) };
                let (state, radius) = (&mut state[..len], &radius[r.clone()][..len]);
                pack_states(state, (x, y), (vx, vy, w), radius);
            }
            let displacement = if measure {
                max_displacement_squared(x, y, &ref_x[r.clone()], &ref_y[r])
            } else {
                f64::INFINITY
            };
            (displacement, drag_work)
        });
        moved.iter().fold((0.0, 0.0), |(m, d), &(a, b)| (f64::max(m, a), d + b))
    }

    /// The packed disc state from the grains' current state (derived for rods).
    fn refresh_state(&mut self) {
        if self.rod_path {
            self.derive_discs();
        } else {
            let g = &self.grains;
            pack_states(
                &mut self.state,
                (&g.x, &g.y),
                (&g.vx, &g.vy, &g.omega),
                &self.discs.radius,
            );
        }
    }

    /// Disc states from grain states: x_k = X + b_k·u, v_k = V + ω × (b_k·u).
    /// Returns the largest squared displacement of a disc since the list's
    /// build (infinite before the first build).
    pub(crate) fn derive_discs(&mut self) -> f64 {
        let g = &self.grains;
        let d = &mut self.discs;
        let n = g.len();
        let (sx, sy, sstate) = (
            Shared::new(&mut d.x),
            Shared::new(&mut d.y),
            Shared::new(&mut self.state),
        );
        let (offset, radius) = (&d.offset, &d.radius);
        let (ref_x, ref_y) = self.list.reference_positions();
        let measure = ref_x.len() == d.radius.len();
        let mut moved = [0.0; 64];
        let chunk = n.div_ceil(moved.len()).max(GRAIN_CHUNK);
        for_each_share(&mut self.grain_shares, n, chunk, &mut moved, |r, _| {
            let discs = g.first_disc[r.start] as usize..g.first_disc[r.end] as usize;
            let base = discs.start;
            // SAFETY: grain chunks own disjoint, contiguous disc ranges.
            let (x, y, state) = unsafe {
                (
                    sx.range(discs.clone()),
                    sy.range(discs.clone()),
                    sstate.range(discs.clone()),
                )
            };
            for gi in r {
                let (s, c) = g.theta[gi].sin_cos();
                for k in g.discs_of(gi) {
                    let b = offset[k];
                    let (bx, by) = (b * c, b * s);
                    let l = k - base;
                    x[l] = g.x[gi] + bx;
                    y[l] = g.y[gi] + by;
                    state[l] = DiscState {
                        x: x[l],
                        y: y[l],
                        vx: g.vx[gi] - g.omega[gi] * by,
                        vy: g.vy[gi] + g.omega[gi] * bx,
                        omega: g.omega[gi],
                        radius: radius[k],
                    };
                }
            }
            if measure {
                max_displacement_squared(x, y, &ref_x[discs.clone()], &ref_y[discs])
            } else {
                f64::INFINITY
            }
        });
        moved.iter().copied().fold(0.0, f64::max)
    }

    /// Evaluates all forces at the current state; with KICK also applies
    /// the second kick. Returns kinetic energy and overlap checks.
    fn forces_impl<L: ElasticLaw, const FRICTION: bool, const DRAG: bool, const KICK: bool, const WORK: bool>(
        &mut self,
        step: ContactStep<L>,
    ) -> GrainTotals {
        if self.list.builds == 0 {
            self.rebuild_list(FRICTION);
        }
        if !self.rod_path {
            return self.pairs_and_kick_single::<L, FRICTION, DRAG, KICK, WORK>(step);
        }
        let n_discs = self.state.len();
        let state = &self.state[..];
        let sums = (
            Shared::new(&mut self.list.xi_next),
            Shared::new(&mut self.pending),
            Shared::new(&mut self.force_scratch),
        );
        let list = &self.list;
        for_each_share(
            &mut self.disc_shares,
            n_discs,
            DISCS_PER_BLOCK,
            &mut self.pair_checks,
            |discs, share| pair_block::<L, FRICTION, WORK>(&step, (state, list), &sums, discs, share),
        );
        if FRICTION {
            self.list.advance_springs();
        }
        let pair_check = self
            .pair_checks
            .iter()
            .fold(ContactTotals::default(), |a, b| a.merge(*b));
        self.gather_discs::<L, FRICTION, WORK>(step);
        let mut totals = self.reduce_and_kick::<DRAG, KICK, WORK>();
        totals.check = totals.check.merge(pair_check);
        totals
    }

    /// Single-disc grains, one pass: per block of discs its pairs (see
    /// [`pair_block`]), then, every pair of the block's discs being summed
    /// (pairs (i, j > i) are taken by i's block, and those from an earlier
    /// share come first), its walls, gravity and second kick. One pass
    /// instead of two: a team pass and its wait fewer per step, and the
    /// block's sums still in cache.
    fn pairs_and_kick_single<
        L: ElasticLaw,
        const FRICTION: bool,
        const DRAG: bool,
        const KICK: bool,
        const WORK: bool,
    >(
        &mut self,
        step: ContactStep<L>,
    ) -> GrainTotals {
        let [gx, gy] = self.settings.gravity;
        let state = &self.state[..];
        let walls = (&self.walls[..], &self.near_walls[..], state);
        let sums = (
            Shared::new(&mut self.list.xi_next),
            Shared::new(&mut self.pending),
            Shared::new(&mut self.force_scratch),
        );
        let list = &self.list;
        let g = &mut self.grains;
        let n = g.len();
        let force = SharedTriple::new(&mut g.fx, &mut g.fy, &mut g.torque);
        let velocity = SharedTriple::new(&mut g.vx, &mut g.vy, &mut g.omega);
        let swall = Shared::new(&mut self.wall_xi);
        let (mass, inertia, reach) = (&g.mass, &g.inertia, &g.reach);
        let kick = &self.kick;
        let spending = &sums.1;
        for_each_share(
            &mut self.grain_shares,
            n,
            GRAIN_CHUNK,
            &mut self.block_totals,
            |r, share| {
                let pair_check = pair_block::<L, FRICTION, WORK>(&step, (state, list), &sums, r.clone(), share);
                // SAFETY: chunks are disjoint ranges of 0..n (grain = disc here),
                // and the block pass's sums are no longer borrowed.
                let ((fx, fy, tq), (vx, vy, w), wall_xi, pending) = unsafe {
                    (
                        force.range(r.clone()),
                        velocity.range(r.clone()),
                        swall.range(r.clone()),
                        spending.range(r.clone()),
                    )
                };
                let mut t = GrainTotals {
                    check: disc_forces::<L, FRICTION, WORK>(
                        &step,
                        walls,
                        (r.clone(), pending),
                        wall_xi,
                        (&mut *fx, &mut *fy, &mut *tq),
                    ),
                    ..GrainTotals::default()
                };
                let len = r.len();
                let (mass, inertia, reach) = (
                    &mass[r.clone()][..len],
                    &inertia[r.clone()][..len],
                    &reach[r.clone()][..len],
                );
                let (fx, fy, tq, vx, vy, w) = (
                    &mut fx[..len],
                    &mut fy[..len],
                    &tq[..len],
                    &mut vx[..len],
                    &mut vy[..len],
                    &mut w[..len],
                );
                let (hm, da) = (
                    &kick.half_dt_over_mass[r.clone()][..len],
                    &kick.drag_after[r.clone()][..len],
                );
                let (hi, ra) = (
                    &kick.half_dt_over_inertia[r.clone()][..len],
                    &kick.rot_drag_after[r][..len],
                );
                // Gravity and the second kick (a vectorized loop), then the
                // kinetic sums.
                for k in 0..len {
                    fx[k] += mass[k] * gx;
                    fy[k] += mass[k] * gy;
                    if KICK {
                        vx[k] = second_kick::<DRAG>(vx[k], fx[k], hm[k], da[k]);
                        vy[k] = second_kick::<DRAG>(vy[k], fy[k], hm[k], da[k]);
                        w[k] = second_kick::<DRAG>(w[k], tq[k], hi[k], ra[k]);
                    }
                }
                if KICK {
                    t.add_kinetic(kinetic_sums((mass, inertia, reach), (vx, vy, w)));
                }
                (pair_check, t)
            },
        );
        if FRICTION {
            self.list.advance_springs();
        }
        // The checks and sums in block order, as two passes summed them.
        let blocks = &self.block_totals;
        let pair_check = blocks.iter().fold(ContactTotals::default(), |a, b| a.merge(b.0));
        let mut totals = blocks.iter().fold(GrainTotals::default(), |a, b| a.merge(b.1));
        totals.check = totals.check.merge(pair_check);
        totals
    }

    /// Rods: per-disc pair sums (pending from the force pass) and walls into the disc force arrays.
    fn gather_discs<L: ElasticLaw, const FRICTION: bool, const WORK: bool>(&mut self, step: ContactStep<L>) {
        let walls = (&self.walls[..], &self.near_walls[..], &self.state[..]);
        let d = &mut self.discs;
        let n = d.radius.len();
        let force = SharedTriple::new(&mut d.fx, &mut d.fy, &mut d.torque);
        let swall = Shared::new(&mut self.wall_xi);
        let spending = Shared::new(&mut self.pending);
        for_each_share(&mut self.disc_shares, n, DISC_CHUNK, &mut self.disc_checks, |r, _| {
            // SAFETY: chunks are disjoint ranges of 0..n discs.
            let ((fx, fy, tq), wall_xi, pending) = unsafe {
                (
                    force.range(r.clone()),
                    swall.range(r.clone()),
                    spending.range(r.clone()),
                )
            };
            disc_forces::<L, FRICTION, WORK>(&step, walls, (r, pending), wall_xi, (fx, fy, tq))
        });
    }

    /// Rod path: F = Σ F_k + M·g, T = Σ (τ_k + b_k·u × F_k), then the second kick.
    fn reduce_and_kick<const DRAG: bool, const KICK: bool, const WORK: bool>(&mut self) -> GrainTotals {
        let [gx, gy] = self.settings.gravity;
        let d = &self.discs;
        let g = &mut self.grains;
        let n = g.len();
        let force = SharedTriple::new(&mut g.fx, &mut g.fy, &mut g.torque);
        let velocity = SharedTriple::new(&mut g.vx, &mut g.vy, &mut g.omega);
        let (theta, mass, inertia, reach, first) = (&g.theta, &g.mass, &g.inertia, &g.reach, &g.first_disc);
        let kick = &self.kick;
        for_each_share(
            &mut self.grain_shares,
            n,
            GRAIN_CHUNK,
            &mut self.grain_totals,
            |r, _| {
                // SAFETY: chunks are disjoint ranges of 0..n grains.
                let ((fx, fy, tq), (vx, vy, w)) = unsafe { (force.range(r.clone()), velocity.range(r.clone())) };
                let mut t = GrainTotals::default();
                for (k, gi) in r.clone().enumerate() {
                    let (s, c) = theta[gi].sin_cos();
                    let (mut sx, mut sy, mut st) = (0.0, 0.0, 0.0);
                    for disc in first[gi] as usize..first[gi + 1] as usize {
                        let b = d.offset[disc];
                        let (bx, by) = (b * c, b * s);
                        sx += d.fx[disc];
                        sy += d.fy[disc];
                        st += d.torque[disc] + (bx * d.fy[disc] - by * d.fx[disc]);
                    }
                    fx[k] = sx + mass[gi] * gx;
                    fy[k] = sy + mass[gi] * gy;
                    tq[k] = st;
                    if KICK {
                        let (hm, da) = (kick.half_dt_over_mass[gi], kick.drag_after[gi]);
                        let (hi, ra) = (kick.half_dt_over_inertia[gi], kick.rot_drag_after[gi]);
                        vx[k] = second_kick::<DRAG>(vx[k], fx[k], hm, da);
                        vy[k] = second_kick::<DRAG>(vy[k], fy[k], hm, da);
                        w[k] = second_kick::<DRAG>(w[k], tq[k], hi, ra);
                    }
                }
                if KICK {
                    let body = (&mass[r.clone()], &inertia[r.clone()], &reach[r.clone()]);
                    t.add_kinetic(kinetic_sums(body, (vx, vy, w)));
                }
                t
            },
        );
        let mut totals = self
            .grain_totals
            .iter()
            .fold(GrainTotals::default(), |a, b| a.merge(*b));
        for c in &self.disc_checks {
            totals.check = totals.check.merge(*c);
        }
        totals
    }

    /// Kinetic energy and largest speed of the current state.
    pub fn measure_kinetic(&self) -> StepSummary {
        let g = &self.grains;
        let mut t = GrainTotals::default();
        t.add_kinetic(kinetic_sums((&g.mass, &g.inertia, &g.reach), (&g.vx, &g.vy, &g.omega)));
        t.summary()
    }

    fn check(&self, totals: GrainTotals) -> Result<(), NumericalFailure> {
        // The grains named by their ids.
        let fail = |kind, grains: Vec<u32>| NumericalFailure {
            step: self.steps,
            time: self.time,
            dt: self.settings.dt,
            kind,
            grains: grains.iter().map(|&k| self.numbering.grain_id[k as usize]).collect(),
        };
        let ke = totals.kinetic_translation + totals.kinetic_rotation;
        if !ke.is_finite() {
            return Err(fail(FailureKind::NonFinite, self.non_finite_grains()));
        }
        if totals.check.exceeded {
            let (overlap, limit, with, grains) = self.worst_overlap();
            return Err(fail(FailureKind::Overlap { overlap, limit, with }, grains));
        }
        if ke > self.energy_bound {
            return Err(fail(
                FailureKind::EnergyBlowUp {
                    kinetic: ke,
                    bound: self.energy_bound,
                },
                self.fastest_grains(8),
            ));
        }
        Ok(())
    }

    fn non_finite_grains(&self) -> Vec<u32> {
        let g = &self.grains;
        (0..g.len())
            .filter(|&i| {
                ![
                    g.x[i],
                    g.y[i],
                    g.theta[i],
                    g.vx[i],
                    g.vy[i],
                    g.omega[i],
                    g.fx[i],
                    g.fy[i],
                    g.torque[i],
                ]
                .iter()
                .all(|v| v.is_finite())
            })
            .map(|i| i as u32)
            .collect()
    }

    fn fastest_grains(&self, count: usize) -> Vec<u32> {
        let g = &self.grains;
        let mut idx: Vec<u32> = (0..g.len() as u32).collect();
        let speed = |i: u32| {
            let i = i as usize;
            g.vx[i].hypot(g.vy[i]) + g.omega[i].abs() * g.reach[i]
        };
        idx.sort_by(|a, b| speed(*b).total_cmp(&speed(*a)));
        idx.truncate(count);
        idx
    }

    /// The deepest overlap relative to its limit: (δ, limit, description
    /// naming the discs by id, grains by internal number).
    fn worst_overlap(&self) -> (f64, f64, String, Vec<u32>) {
        let id = &self.numbering.disc_id;
        let law = self.settings.law;
        let (x, y) = self.disc_positions();
        let r = &self.discs.radius;
        let grain = &self.discs.grain;
        let mut best = (0.0, 0.0, 0.0, String::new(), Vec::new());
        for p in &self.list.pairs {
            let (i, j) = (p[0] as usize, p[1] as usize);
            let overlap = r[i] + r[j] - centre_distance(x, y, i, j);
            let limit = law.overlap_limit(r[i], r[j]);
            if overlap / limit > best.0 {
                best = (
                    overlap / limit,
                    overlap,
                    limit,
                    format!("discs {} and {}", id[i], id[j]),
                    vec![grain[i], grain[j]],
                );
            }
        }
        for w in self.walls.iter().filter(|w| w.active) {
            for i in 0..r.len() {
                let overlap = w.overlap(x[i], y[i], r[i]);
                let limit = law.overlap_limit(r[i], r[i]);
                if overlap / limit > best.0 {
                    best = (
                        overlap / limit,
                        overlap,
                        limit,
                        format!("disc {} and the {}", id[i], w.name),
                        vec![grain[i]],
                    );
                }
            }
        }
        (best.1, best.2, best.3, best.4)
    }

    /// Gravitational potential energy −Σ M·(g·X).
    pub fn gravitational_energy(&self) -> f64 {
        let g = &self.grains;
        let [gx, gy] = self.settings.gravity;
        (0..g.len()).map(|i| -g.mass[i] * (gx * g.x[i] + gy * g.y[i])).sum()
    }

    /// Elastic energy stored in contacts: Σ u(δ) + ½·κ_t·ξ², pairs and walls.
    pub fn elastic_energy(&self) -> f64 {
        let law = self.settings.law;
        let kt = self.settings.contact.tangential_stiffness;
        let (x, y) = self.disc_positions();
        let r = &self.discs.radius;
        let mut e = 0.0;
        for (p, xi) in self.list.pairs.iter().zip(&self.list.xi) {
            let (i, j) = (p[0] as usize, p[1] as usize);
            let overlap = r[i] + r[j] - centre_distance(x, y, i, j);
            if overlap > 0.0 {
                e += law.energy(overlap) + 0.5 * kt * xi * xi;
            }
        }
        e + self.wall_elastic_energy(None)
    }

    /// Elastic energy of the contacts with the active walls (only the one
    /// called `name` when given).
    fn wall_elastic_energy(&self, name: Option<&str>) -> f64 {
        let law = self.settings.law;
        let kt = self.settings.contact.tangential_stiffness;
        let (x, y) = self.disc_positions();
        let r = &self.discs.radius;
        let mut e = 0.0;
        for (k, w) in self
            .walls
            .iter()
            .enumerate()
            .filter(|(_, w)| w.active && name.is_none_or(|n| w.name == n))
        {
            for i in 0..r.len() {
                let overlap = w.overlap(x[i], y[i], r[i]);
                if overlap > 0.0 {
                    e += law.energy(overlap) + 0.5 * kt * self.wall_xi[i][k] * self.wall_xi[i][k];
                }
            }
        }
        e
    }

    /// Total linear momentum Σ M·V.
    pub fn momentum(&self) -> [f64; 2] {
        let g = &self.grains;
        let mut p = [0.0; 2];
        for i in 0..g.len() {
            p[0] += g.mass[i] * g.vx[i];
            p[1] += g.mass[i] * g.vy[i];
        }
        p
    }

    /// Angular momentum about the origin: Σ (X × M·V + J·ω).
    pub fn angular_momentum(&self) -> f64 {
        let g = &self.grains;
        (0..g.len())
            .map(|i| g.mass[i] * (g.x[i] * g.vy[i] - g.y[i] * g.vx[i]) + g.inertia[i] * g.omega[i])
            .sum()
    }

    /// Number of contacts (pairs and wall contacts with δ > 0).
    pub fn contact_count(&self) -> usize {
        let (x, y) = self.disc_positions();
        let r = &self.discs.radius;
        let pairs = self
            .list
            .pairs
            .iter()
            .filter(|p| {
                let (i, j) = (p[0] as usize, p[1] as usize);
                centre_distance(x, y, i, j) < r[i] + r[j]
            })
            .count();
        let walls: usize = self
            .walls
            .iter()
            .filter(|w| w.active)
            .map(|w| (0..r.len()).filter(|&i| w.overlap(x[i], y[i], r[i]) > 0.0).count())
            .sum();
        pairs + walls
    }
}

/// |x_i − x_j| of discs i and j, as √(dx² + dy²), the force kernel's form
/// (`hypot` is several times slower and differs in the last bit).
#[inline]
pub(crate) fn centre_distance(x: &[f64], y: &[f64], i: usize, j: usize) -> f64 {
    let (dx, dy) = (x[i] - x[j], y[i] - y[j]);
    (dx * dx + dy * dy).sqrt()
}

/// The pair pass of block `discs` of thread share `share` (first block of a
/// later share: the pairs reaching into the share from an earlier one
/// first, see [`boundary_pass`]): forces summed into `pending`, new springs
/// into the list's second buffer. `sums` are (new springs, per-disc sums,
/// per-thread force scratch).
#[inline(always)]
fn pair_block<L: ElasticLaw, const FRICTION: bool, const WORK: bool>(
    step: &ContactStep<L>,
    (state, list): (&[DiscState], &NeighbourList),
    (sxi_next, spending, sscratch): &(Shared<f64>, Shared<PendingSum>, Shared<ForceScratch>),
    discs: Range<usize>,
    share: &Share,
) -> ContactTotals {
    let (k, share) = (share.index, share.items.clone());
    let pairs = list.pairs_of(discs.clone());
    // SAFETY: the blocks of a share run in order on one thread, each taking
    // the sums from its first disc to the share's end (so two live ranges
    // never overlap); shares, the blocks' pair ranges and the threads'
    // scratch are disjoint.
    let pending = unsafe { spending.range(discs.start..share.end) };
    let scratch = unsafe { &mut sscratch.range(k..k + 1)[0] };
    if k > 0 && discs.start == share.start {
        boundary_pass::<L, FRICTION>(step, state, list, share, scratch, pending);
    }
    let xi_next = unsafe { sxi_next.range(pairs.clone()) };
    let pairs = (&list.pairs[pairs.clone()], &list.xi[pairs], xi_next);
    block_pass::<L, FRICTION, WORK>(step, state, pairs, (discs.start, pending), &mut scratch.batch)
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
/// friction and drag passes on (with μ or α zero they add nothing), no
/// kick, no work.
struct InitialForces<'a>(&'a mut World);

impl WithLaw for InitialForces<'_> {
    type Output = ();
    fn run<L: ElasticLaw>(self, law: L) {
        let step = ContactStep::new(law, self.0.settings.contact, Springs::Hold);
        self.0.forces_impl::<L, true, true, false, false>(step);
    }
}

/// The packed states of a chunk of discs from the arrays of their grains
/// (grain i is disc i). A plain loop over the discs is vectorized into
/// scatter stores, one per field, which took half the time of the
/// kick-drift pass; with AVX2, four discs are transposed in registers and
/// each disc's state is written as two stores.
#[inline(always)]
fn pack_states(
    state: &mut [DiscState],
    (x, y): (&[f64], &[f64]),
    (vx, vy, w): (&[f64], &[f64], &[f64]),
    radius: &[f64],
) {
    let len = state.len();
    let (x, y, vx, vy, w, radius) = (&x[..len], &y[..len], &vx[..len], &vy[..len], &w[..len], &radius[..len]);
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    let start = {
        let whole = len - len % 4;
        for k in (0..whole).step_by(4) {
            // SAFETY: k + 4 ≤ len for every slice (all cut to len above).
            unsafe {
                pack_four_avx2(
                    &mut state[k..k + 4],
                    [&x[k..], &y[k..], &vx[k..], &vy[k..], &w[k..], &radius[k..]],
                )
            };
        }
        whole
    };
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
    let start = 0;
    for k in start..len {
        state[k] = DiscState {
            x: x[k],
            y: y[k],
            vx: vx[k],
            vy: vy[k],
            omega: w[k],
            radius: radius[k],
        };
    }
}

/// Four disc states from four values of each field (x, y, vx, vy, ω, r):
/// (x, y, vx, vy) of each disc as one 32-byte store, (ω, r) as one 16-byte
/// store. Each field slice holds at least four values.
// The aligned 32- and 16-byte stores of `pack_four_avx2` need it.
const _: () = assert!(std::mem::align_of::<DiscState>() >= 32 && std::mem::size_of::<DiscState>().is_multiple_of(32));

#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
#[inline(always)]
unsafe fn pack_four_avx2(states: &mut [DiscState], fields: [&[f64]; 6]) {
    use std::arch::x86_64::*;
    debug_assert!(states.len() == 4 && fields.iter().all(|f| f.len() >= 4));
    // SAFETY: four values are read from each field and four states written;
    // a DiscState is 64-byte aligned, so the stores below are aligned.
    unsafe {
        let [x, y, vx, vy, w, r] = fields.map(|f| _mm256_loadu_pd(f.as_ptr()));
        let (xy02, xy13) = (_mm256_unpacklo_pd(x, y), _mm256_unpackhi_pd(x, y));
        let (v02, v13) = (_mm256_unpacklo_pd(vx, vy), _mm256_unpackhi_pd(vx, vy));
        let (wr02, wr13) = (_mm256_unpacklo_pd(w, r), _mm256_unpackhi_pd(w, r));
        let p = states.as_mut_ptr() as *mut f64;
        let stride = std::mem::size_of::<DiscState>() / std::mem::size_of::<f64>();
        let head = [
            _mm256_permute2f128_pd(xy02, v02, 0x20),
            _mm256_permute2f128_pd(xy13, v13, 0x20),
            _mm256_permute2f128_pd(xy02, v02, 0x31),
            _mm256_permute2f128_pd(xy13, v13, 0x31),
        ];
        let tail = [
            _mm256_castpd256_pd128(wr02),
            _mm256_castpd256_pd128(wr13),
            _mm256_extractf128_pd(wr02, 1),
            _mm256_extractf128_pd(wr13, 1),
        ];
        for l in 0..4 {
            _mm256_store_pd(p.add(l * stride), head[l]);
            _mm_store_pd(p.add(l * stride + 4), tail[l]);
        }
    }
}

/// Σ α_g·|V½|²·dt + α_g,r·ω½²·dt over a chunk of grains at their half-step
/// velocities: the energy drag dissipates in the step. Summed in
/// [`DRAG_LANES`] lanes (grain k into lane k mod DRAG_LANES), the lanes then
/// added in order: independent sums the vector unit adds at once, in a
/// fixed order.
#[inline(always)]
fn drag_work_lanes(vx: &[f64], vy: &[f64], w: &[f64], drag_dt: &[f64], rot_drag_dt: &[f64]) -> f64 {
    let mut lanes = [0.0; DRAG_LANES];
    let add = |lane: &mut f64, (vx, vy, w, a, ar): (f64, f64, f64, f64, f64)| {
        *lane += a * (vx * vx + vy * vy) + ar * w * w;
    };
    let whole = vx.len() - vx.len() % DRAG_LANES;
    let (vxc, vyc, wc) = (
        vx.chunks_exact(DRAG_LANES),
        vy.chunks_exact(DRAG_LANES),
        w.chunks_exact(DRAG_LANES),
    );
    let (ac, arc) = (drag_dt.chunks_exact(DRAG_LANES), rot_drag_dt.chunks_exact(DRAG_LANES));
    for ((((vx, vy), w), a), ar) in vxc.zip(vyc).zip(wc).zip(ac).zip(arc) {
        for l in 0..DRAG_LANES {
            add(&mut lanes[l], (vx[l], vy[l], w[l], a[l], ar[l]));
        }
    }
    for k in whole..vx.len() {
        add(&mut lanes[k - whole], (vx[k], vy[k], w[k], drag_dt[k], rot_drag_dt[k]));
    }
    lanes.iter().fold(0.0, |s, l| s + l)
}

/// Lanes of [`drag_work_lanes`].
const DRAG_LANES: usize = 16;

/// Σ ½·M·|V|², Σ ½·J·ω², max |V|² and max (|ω|·reach)² over grains
/// (M, J, reach) at velocities (vx, vy, ω), summed in grain order. (Four
/// lane-wise sums were tried: no faster, measured, and other bits.)
#[inline(always)]
fn kinetic_sums((mass, inertia, reach): (&[f64], &[f64], &[f64]), (vx, vy, w): (&[f64], &[f64], &[f64])) -> [f64; 4] {
    let len = vx.len();
    let (mass, inertia, reach, vy, w) = (&mass[..len], &inertia[..len], &reach[..len], &vy[..len], &w[..len]);
    let (mut kt, mut kr, mut v2max, mut spin2max) = (0.0, 0.0, 0.0f64, 0.0f64);
    for k in 0..len {
        let v2 = vx[k] * vx[k] + vy[k] * vy[k];
        kt += 0.5 * mass[k] * v2;
        kr += 0.5 * inertia[k] * w[k] * w[k];
        v2max = v2max.max(v2);
        spin2max = spin2max.max(w[k] * w[k] * reach[k] * reach[k]);
    }
    [kt, kr, v2max, spin2max]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The packed states equal the fields they come from, for chunk lengths
    /// with and without a tail of fewer than four discs (the AVX2 path packs
    /// groups of four, the plain loop the rest), and the disc after the chunk
    /// is untouched.
    #[test]
    fn packed_states_hold_each_discs_own_fields() {
        for len in [0, 1, 3, 4, 5, 8, 11, 128] {
            let field = |f: usize| (0..len).map(|k| (10 * k + f) as f64 + 0.25).collect::<Vec<_>>();
            let (x, y, vx, vy, w, r) = (field(0), field(1), field(2), field(3), field(4), field(5));
            let marker = DiscState {
                x: -1.0,
                y: -1.0,
                vx: -1.0,
                vy: -1.0,
                omega: -1.0,
                radius: -1.0,
            };
            let mut state = vec![marker; len + 1];
            pack_states(&mut state[..len], (&x, &y), (&vx, &vy, &w), &r);
            for k in 0..len {
                let expected = DiscState {
                    x: x[k],
                    y: y[k],
                    vx: vx[k],
                    vy: vy[k],
                    omega: w[k],
                    radius: r[k],
                };
                assert_eq!(state[k], expected, "disc {k} of {len}");
            }
            assert_eq!(state[len], marker, "the disc after the chunk of {len}");
        }
    }
}
