//! The state of a world as recorded data, and back: frames for the
//! recorder ([`frame_of`]), and a world restored from a recorded frame so
//! that a run continues exactly ([`World::restore`]).

use schemas::{Contacts, Frame, Observables, WallContacts};

use crate::engine::numbering::{by_id, interleaved_by_id, invert};
use crate::engine::world::{DissipatedEnergy, World};
use crate::model::contact::law::Law;
use crate::model::contact::rolling::{RollingModel, rolling_inertia, rolling_radius, wall_rolling_inertia};
use crate::model::contact::{Approach, ContactParams, ContactStep, Springs};
use crate::model::walls::{MAX_WALLS, Wall};

/// Relative margin under which a spring counts as sitting at the Coulomb
/// cap: frames evaluate F_n at v(n+1), the step capped it with F_n at v½.
const SLIDING_MARGIN: f64 = 1e-6;

/// What a world's contact records are computed with besides its state: the
/// law, the contact constants, the disc radii and (for the rolling torque)
/// each disc's grain. The recorder's writer
/// thread keeps one, so that frames' contact records are built there
/// ([`complete_frame`]) and not on the simulation's thread.
#[derive(Clone, Debug)]
pub struct ContactModel {
    law: Law,
    contact: ContactParams,
    radius: Vec<f64>,
    /// The grain id of each disc, by disc id.
    grain: Vec<u32>,
}

impl ContactModel {
    pub fn of(world: &World) -> Self {
        let s = world.settings();
        let n = world.numbering();
        let mut radius = Vec::new();
        by_id(&n.disc_id, &world.discs.radius, &mut radius);
        let mut grain = vec![0; radius.len()];
        for (k, &id) in n.disc_id.iter().enumerate() {
            grain[id as usize] = n.grain_id[world.discs.grain[k] as usize];
        }
        ContactModel {
            law: s.law,
            contact: s.contact,
            radius,
            grain,
        }
    }
}

/// The rolling motion and history of one contact, for [`evaluate`].
#[derive(Clone, Copy)]
struct Rolling {
    /// ω_r (rad/time), R_r (length), I_r (mass·length²), θ_r (rad).
    rate: f64,
    radius: f64,
    inertia: f64,
    spring: f64,
}

/// One contact resolved at the current state without advancing its springs:
/// (F_n, F_t, sliding, M_r) for overlap δ, rate δ̇ and tangential velocity
/// v_t (which the tangential dashpot reads), the rolling torque zero
/// without rolling resistance.
fn evaluate(
    (law, contact): (&Law, &ContactParams),
    (overlap, approach_rate, tangential_velocity): (f64, f64, f64),
    spring: f64,
    rolling: Rolling,
) -> (f64, f64, u8, f64) {
    let a = Approach {
        touching: true,
        overlap,
        approach_rate,
        tangential_velocity,
        spring,
        rolling_rate: rolling.rate,
        rolling_radius: rolling.radius,
        rolling_inertia: rolling.inertia,
        rolling_spring: rolling.spring,
    };
    let step = ContactStep::new(*law, *contact, Springs::Hold);
    let f = if contact.rolling.on() {
        step.resolve::<true, true, false>(a)
    } else {
        step.resolve::<true, false, false>(a)
    };
    let cap = contact.friction * f.normal.abs();
    let sliding = contact.friction > 0.0 && f.tangential.abs() >= cap * (1.0 - SLIDING_MARGIN);
    (f.normal, f.tangential, u8::from(sliding), f.rolling_torque)
}

/// The pairs, springs and walls of a world at a frame, in the discs' ids:
/// with the frame's disc positions and velocities and the [`ContactModel`],
/// all its contact records are computed from them (copies, so that the
/// writer thread can).
#[derive(Clone, Debug, Default)]
pub struct ContactInputs {
    pairs: Vec<[u32; 2]>,
    springs: Vec<f64>,
    /// θ_r of each pair, with rolling resistance (else empty).
    rolls: Vec<f64>,
    walls: Vec<Wall>,
    wall_springs: Vec<[f64; MAX_WALLS]>,
    wall_rolls: Vec<[f64; MAX_WALLS]>,
}

/// The borrowed form of [`ContactInputs`]: a world's own, or a copy's.
#[derive(Clone, Copy)]
struct ContactSources<'a> {
    pairs: &'a [[u32; 2]],
    springs: &'a [f64],
    rolls: &'a [f64],
    walls: &'a [Wall],
    wall_springs: &'a [[f64; MAX_WALLS]],
    wall_rolls: &'a [[f64; MAX_WALLS]],
}

impl ContactInputs {
    /// Bytes held (for sizing the recorder's queue).
    pub fn bytes(&self) -> usize {
        16 * self.pairs.len() + 8 * self.rolls.len() + 8 * MAX_WALLS * (self.wall_springs.len() + self.wall_rolls.len())
    }

    fn sources(&self) -> ContactSources<'_> {
        ContactSources {
            pairs: &self.pairs,
            springs: &self.springs,
            rolls: &self.rolls,
            walls: &self.walls,
            wall_springs: &self.wall_springs,
            wall_rolls: &self.wall_rolls,
        }
    }
}

/// The contacts (δ > 0) of `sources` at disc positions and velocities `p`
/// and `v` (interleaved) and grain angular velocities `omega` with their
/// forces as the next force evaluation would give them, their tangential
/// springs and, with rolling resistance, their rolling torques (and with
/// EPSD their rolling springs), into `c` and `w` (their buffers reused).
fn records_into(
    model: &ContactModel,
    (p, v, omega): (&[f64], &[f64], &[f64]),
    sources: ContactSources,
    c: &mut Contacts,
    w: &mut WallContacts,
) {
    let (law, contact, r) = (&model.law, &model.contact, &model.radius[..]);
    let rolling = contact.rolling.on();
    let epsd = contact.rolling.model == RollingModel::Epsd;
    let inertia = &contact.rolling.inertia;
    let spin = |i: usize| omega[model.grain[i] as usize];
    c.clear();
    for (k, (pair, &spring)) in sources.pairs.iter().zip(sources.springs).enumerate() {
        let (i, j) = (pair[0] as usize, pair[1] as usize);
        let (dx, dy) = (p[2 * i] - p[2 * j], p[2 * i + 1] - p[2 * j + 1]);
        let dist = (dx * dx + dy * dy).sqrt();
        let overlap = r[i] + r[j] - dist;
        if overlap <= 0.0 {
            continue;
        }
        let (nx, ny) = (dx / dist, dy / dist);
        let (dvx, dvy) = (v[2 * i] - v[2 * j], v[2 * i + 1] - v[2 * j + 1]);
        let approach = -(dvx * nx + dvy * ny);
        let (ai, aj) = (r[i] - 0.5 * overlap, r[j] - 0.5 * overlap);
        let slip = dvy * nx - dvx * ny - (ai * spin(i) + aj * spin(j));
        let roll = Rolling {
            rate: spin(i) - spin(j),
            radius: rolling_radius(r[i], r[j]),
            inertia: rolling_inertia(r[i], r[j], inertia),
            spring: sources.rolls.get(k).copied().unwrap_or(0.0),
        };
        let (fnorm, ftan, sliding, torque) = evaluate((law, contact), (overlap, approach, slip), spring, roll);
        c.pair.push([i as u32, j as u32]);
        c.normal_force.push(fnorm);
        c.tangential_force.push(ftan);
        c.overlap.push(overlap);
        c.tangential_spring.push(spring);
        c.sliding.push(sliding);
        if rolling {
            c.rolling_torque.push(torque);
        }
        if epsd {
            c.rolling_spring.push(roll.spring);
        }
    }
    w.clear();
    for (k, wall) in sources.walls.iter().enumerate().filter(|(_, w)| w.active) {
        for i in 0..r.len() {
            let overlap = wall.overlap(p[2 * i], p[2 * i + 1], r[i]);
            if overlap <= 0.0 {
                continue;
            }
            let [nx, ny] = wall.normal;
            let approach = -(v[2 * i] * nx + v[2 * i + 1] * ny);
            let slip = v[2 * i + 1] * nx - v[2 * i] * ny - (r[i] - 0.5 * overlap) * spin(i);
            let spring = sources.wall_springs[i][k];
            let roll = Rolling {
                rate: spin(i),
                radius: r[i],
                inertia: wall_rolling_inertia(r[i], inertia),
                spring: sources.wall_rolls.get(i).map_or(0.0, |s| s[k]),
            };
            let (fnorm, ftan, sliding, torque) = evaluate((law, contact), (overlap, approach, slip), spring, roll);
            w.disc.push(i as u32);
            w.wall.push(k as u8);
            w.normal_force.push(fnorm);
            w.tangential_force.push(ftan);
            w.overlap.push(overlap);
            w.tangential_spring.push(spring);
            w.sliding.push(sliding);
            if rolling {
                w.rolling_torque.push(torque);
            }
            if epsd {
                w.rolling_spring.push(roll.spring);
            }
        }
    }
}

impl World {
    /// Velocity of disc `k` at the current state, V + ω × (b_k·u).
    pub fn disc_velocity(&self, k: usize) -> (f64, f64) {
        let g = &self.grains;
        let gi = self.discs.grain[k] as usize;
        let b = self.discs.offset[k];
        let (s, c) = g.theta[gi].sin_cos();
        (g.vx[gi] - g.omega[gi] * b * s, g.vy[gi] + g.omega[gi] * b * c)
    }

    /// Velocities of every disc at the current state, interleaved (vx, vy),
    /// in id order.
    pub fn disc_velocities_now(&self) -> Vec<f64> {
        let mut v = Vec::new();
        self.disc_velocities_by_id(&mut v);
        v
    }

    /// Disc positions interleaved (x, y), in id order.
    pub fn disc_positions_by_id(&self) -> Vec<f64> {
        let (x, y) = self.disc_positions();
        let mut p = Vec::new();
        interleaved_by_id(&self.numbering().disc_id, x, y, &mut p);
        p
    }

    /// Velocities of every disc at the current state, interleaved (vx, vy)
    /// and in id order, into `v` (its buffer reused).
    fn disc_velocities_by_id(&self, v: &mut Vec<f64>) {
        let id = &self.numbering().disc_id;
        if self.rod_path() {
            v.clear();
            v.resize(2 * self.discs.len(), 0.0);
            for (k, &i) in id.iter().enumerate() {
                let (vx, vy) = self.disc_velocity(k);
                v[2 * i as usize] = vx;
                v[2 * i as usize + 1] = vy;
            }
        } else {
            interleaved_by_id(id, &self.grains.vx, &self.grains.vy, v);
        }
    }

    /// The contacts (δ > 0) at the current state with their forces as the
    /// next force evaluation would give them at the current velocities, and
    /// their tangential springs.
    /// Discs by id, as in a frame.
    pub fn contact_records(&self) -> (Contacts, WallContacts) {
        let (mut c, mut w) = (Contacts::default(), WallContacts::default());
        let model = ContactModel::of(self);
        let mut inputs = ContactInputs::default();
        contact_inputs_into(self, &mut inputs);
        let mut omega = Vec::new();
        by_id(&self.numbering().grain_id, &self.grains.omega, &mut omega);
        records_into(
            &model,
            (&self.disc_positions_by_id(), &self.disc_velocities_now(), &omega),
            inputs.sources(),
            &mut c,
            &mut w,
        );
        (c, w)
    }

    /// Puts the dynamic state of `f` into this world (built from the same
    /// grains): grain positions, orientations, velocities, the forces of the
    /// last evaluation, active walls, every tangential spring, step count and
    /// dissipated energy. The next step is then the step the recorded run took.
    pub fn restore(&mut self, f: &Frame) -> Result<(), String> {
        let n = self.grains.len();
        let nd = self.discs.len();
        let lengths = [
            ("grain position", f.grain_position.len(), 2 * n),
            ("grain velocity", f.grain_velocity.len(), 2 * n),
            ("grain orientation", f.grain_orientation.len(), n),
            ("grain angular velocity", f.grain_angular_velocity.len(), n),
            ("grain force", f.grain_force.len(), 2 * n),
            ("grain torque", f.grain_torque.len(), n),
            ("walls", f.walls_active.len(), self.walls.len()),
        ];
        for (what, got, want) in lengths {
            if got != want {
                return Err(format!(
                    "the frame holds {got} values of {what}, the scene needs {want}"
                ));
            }
        }
        let (Some(contacts), Some(wall_contacts)) = (&f.contacts, &f.wall_contacts) else {
            return Err("the frame holds no contacts (their tangential springs are needed to continue exactly)".into());
        };
        // The frame is in id order; internal grain k is grain id[k].
        let id = self.numbering().grain_id.clone();
        let mut internal_of = Vec::new();
        invert(&self.numbering().disc_id, &mut internal_of);
        let g = &mut self.grains;
        for (k, &i) in id.iter().enumerate() {
            let i = i as usize;
            g.x[k] = f.grain_position[2 * i];
            g.y[k] = f.grain_position[2 * i + 1];
            g.vx[k] = f.grain_velocity[2 * i];
            g.vy[k] = f.grain_velocity[2 * i + 1];
            g.theta[k] = f.grain_orientation[i];
            g.omega[k] = f.grain_angular_velocity[i];
            g.fx[k] = f.grain_force[2 * i];
            g.fy[k] = f.grain_force[2 * i + 1];
            g.torque[k] = f.grain_torque[i];
        }
        for (w, &on) in self.walls.iter_mut().zip(&f.walls_active) {
            w.active = on != 0;
        }
        if self.rod_path() {
            self.derive_discs();
        }
        let friction = self.settings().contact.friction > 0.0;
        let epsd = self.settings().contact.rolling.model == RollingModel::Epsd;
        if epsd
            && (contacts.rolling_spring.len() != contacts.len()
                || wall_contacts.rolling_spring.len() != wall_contacts.len())
        {
            return Err(
                "the frame holds no rolling springs (a run with EPSD rolling resistance needs them to continue exactly)"
                    .into(),
            );
        }
        self.rebuild_list(false);
        for (n, (p, &spring)) in contacts.pair.iter().zip(&contacts.tangential_spring).enumerate() {
            let (i, j) = (p[0] as usize, p[1] as usize);
            if i >= nd || j >= nd {
                return Err(format!("contact ({i}, {j}) names a disc beyond the {nd} discs"));
            }
            let (a, b) = (internal_of[i] as usize, internal_of[j] as usize);
            match self.list.find(a.min(b), a.max(b)) {
                Some(k) => {
                    self.list.xi[k] = if friction { spring } else { 0.0 };
                    if epsd {
                        // θ_r turns over with the pair (see NeighbourList::renumber).
                        let theta = contacts.rolling_spring[n];
                        self.list.roll[k] = if a < b { theta } else { -theta };
                    }
                }
                None => {
                    return Err(format!(
                        "contact ({i}, {j}) is not a neighbour pair at the frame's positions"
                    ));
                }
            }
        }
        for s in self.wall_xi.iter_mut().chain(&mut self.wall_roll) {
            *s = [0.0; MAX_WALLS];
        }
        for (n, ((&d, &k), &spring)) in wall_contacts
            .disc
            .iter()
            .zip(&wall_contacts.wall)
            .zip(&wall_contacts.tangential_spring)
            .enumerate()
        {
            let (d, k) = (d as usize, k as usize);
            if d >= nd || k >= self.walls.len() {
                return Err(format!("wall contact ({d}, wall {k}) is out of range"));
            }
            self.wall_xi[internal_of[d] as usize][k] = if friction { spring } else { 0.0 };
            if epsd {
                self.wall_roll[internal_of[d] as usize][k] = wall_contacts.rolling_spring[n];
            }
        }
        self.steps = f.step;
        let o = &f.observables;
        self.dissipated = DissipatedEnergy {
            normal_damping: o.dissipated_damping,
            friction: o.dissipated_friction,
            drag: o.dissipated_drag,
            rolling: o.dissipated_rolling,
            tangential_damping: o.dissipated_tangential_damping,
            wall_removal: o.dissipated_wall_removal,
            sleep: o.dissipated_sleep,
        };
        self.last = self.measure_kinetic();
        Ok(())
    }
}

/// What a world's contact records are computed from, in the discs' ids,
/// into `inputs` (its buffers reused): each pair (i, j) named by its discs'
/// ids, i < j (its spring unchanged: see [`crate::engine::neighbour::NeighbourList::renumber`]),
/// and the wall springs in id order.
fn contact_inputs_into(world: &World, inputs: &mut ContactInputs) {
    let id = &world.numbering().disc_id;
    let list = world.list();
    let ContactInputs {
        pairs,
        springs,
        rolls,
        walls,
        wall_springs,
        wall_rolls,
    } = inputs;
    pairs.clear();
    pairs.extend(list.pairs.iter().map(|p| {
        let (a, b) = (id[p[0] as usize], id[p[1] as usize]);
        [a.min(b), a.max(b)]
    }));
    springs.clear();
    springs.extend_from_slice(&list.xi);
    // θ_r turns over with a pair whose ids run the other way.
    rolls.clear();
    rolls.extend(list.roll.iter().zip(&list.pairs).map(|(&theta, p)| {
        if id[p[0] as usize] < id[p[1] as usize] {
            theta
        } else {
            -theta
        }
    }));
    walls.clone_from(&world.walls);
    by_id(id, &world.wall_xi, wall_springs);
    if list.rolling {
        by_id(id, &world.wall_roll, wall_rolls);
    } else {
        wall_rolls.clear();
    }
}

/// The world's state as a frame at `time` of phase `phase` (contacts and
/// wall contacts when `contacts`).
pub fn frame_of(world: &World, phase: u8, time: f64, contacts: bool) -> Frame {
    let mut frame = Frame::default();
    fill_frame(world, phase, time, contacts, &mut frame);
    frame
}

/// [`frame_of`] into `f`, reusing its buffers (a recycled frame: no
/// allocation once the buffers have grown to the run's sizes, except, with
/// `contacts`, the contact inputs and radii in id order built for the
/// records; the recorder builds those frames with [`fill_frame_deferred`]).
pub fn fill_frame(world: &World, phase: u8, time: f64, contacts: bool, f: &mut Frame) {
    if contacts {
        let mut inputs = ContactInputs::default();
        fill_frame_deferred(world, phase, time, f, &mut inputs);
        complete_frame(&ContactModel::of(world), &inputs, f);
    } else {
        fill_state(world, phase, time, f);
        f.contacts = None;
        f.wall_contacts = None;
        f.observables.potential_elastic = world.elastic_energy();
        f.observables.contacts = world.contact_count() as u64;
    }
}

/// [`fill_frame`] with contacts in two halves: everything but the contact
/// records now, and a copy of what they are computed from into `inputs`
/// (copying the pairs and springs costs a tenth of computing the records),
/// for [`complete_frame`] to finish on another thread.
pub fn fill_frame_deferred(world: &World, phase: u8, time: f64, f: &mut Frame, inputs: &mut ContactInputs) {
    fill_state(world, phase, time, f);
    contact_inputs_into(world, inputs);
}

/// The contact records, elastic energy and contact count of a frame filled
/// by [`fill_frame_deferred`] with `inputs`: the frame is then the one
/// [`fill_frame`] gives, to the bit.
pub fn complete_frame(model: &ContactModel, inputs: &ContactInputs, f: &mut Frame) {
    add_contacts(model, inputs.sources(), f);
}

/// Everything of a frame but the contact records, the elastic energy and the
/// contact count.
fn fill_state(world: &World, phase: u8, time: f64, f: &mut Frame) {
    let g = &world.grains;
    let id = &world.numbering().grain_id;
    let (x, y) = world.disc_positions();
    interleaved_by_id(&world.numbering().disc_id, x, y, &mut f.disc_position);
    world.disc_velocities_by_id(&mut f.disc_velocity);
    let kinetic = world.measure_kinetic();
    let d = world.dissipated;
    let counts = world.sleep_counts();
    f.step = world.steps;
    f.time = time;
    f.phase = phase;
    interleaved_by_id(id, &g.x, &g.y, &mut f.grain_position);
    interleaved_by_id(id, &g.vx, &g.vy, &mut f.grain_velocity);
    by_id(id, &g.theta, &mut f.grain_orientation);
    by_id(id, &g.omega, &mut f.grain_angular_velocity);
    interleaved_by_id(id, &g.fx, &g.fy, &mut f.grain_force);
    by_id(id, &g.torque, &mut f.grain_torque);
    f.walls_active.clear();
    f.walls_active.extend(world.walls.iter().map(|w| u8::from(w.active)));
    f.observables = Observables {
        kinetic_translation: kinetic.kinetic_translation,
        kinetic_rotation: kinetic.kinetic_rotation,
        potential_gravity: world.gravitational_energy(),
        potential_elastic: 0.0,
        dissipated_damping: d.normal_damping,
        dissipated_friction: d.friction,
        dissipated_drag: d.drag,
        dissipated_rolling: d.rolling,
        dissipated_tangential_damping: d.tangential_damping,
        dissipated_wall_removal: d.wall_removal,
        dissipated_sleep: d.sleep,
        contacts: 0,
        sleeping: counts.asleep as u64,
        wake_events: counts.woke,
    };
}

/// The contact records of `sources` at the frame's disc positions and
/// velocities into the frame, with the elastic energy and the contact count
/// they give (one pass over the records).
fn add_contacts(model: &ContactModel, sources: ContactSources, f: &mut Frame) {
    let c = f.contacts.get_or_insert_with(Contacts::default);
    let w = f.wall_contacts.get_or_insert_with(WallContacts::default);
    let state = (
        &f.disc_position[..],
        &f.disc_velocity[..],
        &f.grain_angular_velocity[..],
    );
    records_into(model, state, sources, c, w);
    let (law, contact, r) = (&model.law, &model.contact, &model.radius);
    let (kt, kr) = (contact.tangential_stiffness, contact.rolling.stiffness);
    // u(δ) + ½·κ_t·ξ² + ½·k_r·θ_r², k_r = K_r·R_r² (θ_r zero without EPSD).
    let energy = |overlap: &[f64], spring: &[f64], roll: &dyn Fn(usize) -> (f64, f64)| -> f64 {
        // −0.0, the neutral element `Iterator::sum` starts from.
        let mut e = -0.0;
        for (n, (&o, &x)) in overlap.iter().zip(spring).enumerate() {
            let (radius, theta) = roll(n);
            e += law.energy(o) + 0.5 * kt * x * x + 0.5 * kr * radius * radius * theta * theta;
        }
        e
    };
    let pair_roll = |n: usize| match c.rolling_spring.get(n) {
        Some(&theta) => (
            rolling_radius(r[c.pair[n][0] as usize], r[c.pair[n][1] as usize]),
            theta,
        ),
        None => (0.0, 0.0),
    };
    let wall_roll = |n: usize| match w.rolling_spring.get(n) {
        Some(&theta) => (r[w.disc[n] as usize], theta),
        None => (0.0, 0.0),
    };
    f.observables.potential_elastic =
        energy(&c.overlap, &c.tangential_spring, &pair_roll) + energy(&w.overlap, &w.tangential_spring, &wall_roll);
    f.observables.contacts = (c.len() + w.len()) as u64;
}
