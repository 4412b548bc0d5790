//! The state of a world as recorded data, and back: frames for the
//! recorder ([`frame_of`]), and a world restored from a recorded frame so
//! that a run continues exactly ([`World::restore`]).

use schemas::{Contacts, Frame, Observables, WallContacts};

use crate::contact::{ContactParams, Dissipation, resolve};
use crate::law::{ElasticLaw, Law};
use crate::walls::{MAX_WALLS, Wall};
use crate::world::{DissipatedEnergy, World};

/// Relative margin under which a spring counts as sitting at the Coulomb
/// cap: frames evaluate F_n at v(n+1), the step capped it with F_n at v½.
const SLIDING_MARGIN: f64 = 1e-6;

impl ElasticLaw for Law {
    fn force(&self, overlap: f64) -> f64 {
        Law::force(self, overlap)
    }
    fn energy(&self, overlap: f64) -> f64 {
        Law::energy(self, overlap)
    }
    fn stiffness(&self, overlap: f64) -> f64 {
        Law::stiffness(self, overlap)
    }
    fn overlap_limit(&self, rk: f64, rl: f64) -> f64 {
        Law::overlap_limit(self, rk, rl)
    }
}

/// What a world's contact records are computed with besides its state: the
/// law, the contact constants and the disc radii. The recorder's writer
/// thread keeps one, so that frames' contact records are built there
/// ([`complete_frame`]) and not on the simulation's thread.
#[derive(Clone, Debug)]
pub struct ContactModel {
    law: Law,
    contact: ContactParams,
    radius: Vec<f64>,
}

impl ContactModel {
    pub fn of(world: &World) -> Self {
        let s = world.settings();
        ContactModel {
            law: s.law,
            contact: s.contact,
            radius: world.discs.radius.clone(),
        }
    }
}

/// One contact resolved at the current state without advancing its spring:
/// (F_n, F_t, sliding).
fn evaluate((law, contact): (&Law, &ContactParams), overlap: f64, approach: f64, spring: f64) -> (f64, f64, u8) {
    let mut xi = spring;
    let mut work = Dissipation::default();
    let (f, _) = resolve::<Law, true, false>(law, contact, overlap, approach, 0.0, &mut xi, 0.0, &mut work);
    let cap = contact.friction * f.normal.abs();
    let sliding = contact.friction > 0.0 && contact.tangential_stiffness * spring.abs() >= cap * (1.0 - SLIDING_MARGIN);
    (f.normal, f.tangential, u8::from(sliding))
}

/// The pairs, springs and walls of a world at a frame: with the frame's disc
/// positions and velocities and the [`ContactModel`], all its contact
/// records are computed from them (copies, so that the writer thread can).
#[derive(Clone, Debug, Default)]
pub struct ContactInputs {
    pairs: Vec<[u32; 2]>,
    springs: Vec<f64>,
    walls: Vec<Wall>,
    wall_springs: Vec<[f64; MAX_WALLS]>,
}

/// The borrowed form of [`ContactInputs`]: a world's own, or a copy's.
#[derive(Clone, Copy)]
struct ContactSources<'a> {
    pairs: &'a [[u32; 2]],
    springs: &'a [f64],
    walls: &'a [Wall],
    wall_springs: &'a [[f64; MAX_WALLS]],
}

impl ContactInputs {
    /// Bytes held (for sizing the recorder's queue).
    pub fn bytes(&self) -> usize {
        16 * self.pairs.len() + 8 * MAX_WALLS * self.wall_springs.len()
    }

    fn sources(&self) -> ContactSources<'_> {
        ContactSources {
            pairs: &self.pairs,
            springs: &self.springs,
            walls: &self.walls,
            wall_springs: &self.wall_springs,
        }
    }
}

impl World {
    fn contact_sources(&self) -> ContactSources<'_> {
        ContactSources {
            pairs: &self.list().pairs,
            springs: &self.list().xi,
            walls: &self.walls,
            wall_springs: &self.wall_xi,
        }
    }
}

/// The contacts (δ > 0) of `sources` at disc positions and velocities `p`
/// and `v` (interleaved) with their forces as the next force evaluation would
/// give them, and their tangential springs, into `c` and `w` (their buffers
/// reused).
fn records_into(
    model: (&Law, &ContactParams, &[f64]),
    (p, v): (&[f64], &[f64]),
    sources: ContactSources,
    c: &mut Contacts,
    w: &mut WallContacts,
) {
    let (law, contact, r) = model;
    c.clear();
    for (pair, &spring) in sources.pairs.iter().zip(sources.springs) {
        let (i, j) = (pair[0] as usize, pair[1] as usize);
        let (dx, dy) = (p[2 * i] - p[2 * j], p[2 * i + 1] - p[2 * j + 1]);
        let dist = (dx * dx + dy * dy).sqrt();
        let overlap = r[i] + r[j] - dist;
        if overlap <= 0.0 {
            continue;
        }
        let (nx, ny) = (dx / dist, dy / dist);
        let approach = -((v[2 * i] - v[2 * j]) * nx + (v[2 * i + 1] - v[2 * j + 1]) * ny);
        let (fnorm, ftan, sliding) = evaluate((law, contact), overlap, approach, spring);
        c.pair.push([i as u32, j as u32]);
        c.normal_force.push(fnorm);
        c.tangential_force.push(ftan);
        c.overlap.push(overlap);
        c.tangential_spring.push(spring);
        c.sliding.push(sliding);
    }
    w.clear();
    for (k, wall) in sources.walls.iter().enumerate().filter(|(_, w)| w.active) {
        for i in 0..r.len() {
            let overlap = wall.overlap(p[2 * i], p[2 * i + 1], r[i]);
            if overlap <= 0.0 {
                continue;
            }
            let approach = -(v[2 * i] * wall.normal[0] + v[2 * i + 1] * wall.normal[1]);
            let spring = sources.wall_springs[i][k];
            let (fnorm, ftan, sliding) = evaluate((law, contact), overlap, approach, spring);
            w.disc.push(i as u32);
            w.wall.push(k as u8);
            w.normal_force.push(fnorm);
            w.tangential_force.push(ftan);
            w.overlap.push(overlap);
            w.tangential_spring.push(spring);
            w.sliding.push(sliding);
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

    /// Velocities of every disc at the current state, interleaved (vx, vy).
    pub fn disc_velocities_now(&self) -> Vec<f64> {
        let mut v = Vec::new();
        self.disc_velocities_into(&mut v);
        v
    }

    /// [`World::disc_velocities_now`] into `v` (its buffer reused).
    fn disc_velocities_into(&self, v: &mut Vec<f64>) {
        if self.rod_path() {
            v.clear();
            for k in 0..self.discs.len() {
                let (vx, vy) = self.disc_velocity(k);
                v.extend([vx, vy]);
            }
        } else {
            interleave_into(&self.grains.vx, &self.grains.vy, v);
        }
    }

    /// The contacts (δ > 0) at the current state with their forces as the
    /// next force evaluation would give them at the current velocities, and
    /// their tangential springs.
    pub fn contact_records(&self) -> (Contacts, WallContacts) {
        let (mut c, mut w) = (Contacts::default(), WallContacts::default());
        let (x, y) = self.disc_positions();
        let mut p = Vec::new();
        interleave_into(x, y, &mut p);
        let s = self.settings();
        let model = (&s.law, &s.contact, &self.discs.radius[..]);
        records_into(
            model,
            (&p, &self.disc_velocities_now()),
            self.contact_sources(),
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
        let g = &mut self.grains;
        for i in 0..n {
            g.x[i] = f.grain_position[2 * i];
            g.y[i] = f.grain_position[2 * i + 1];
            g.vx[i] = f.grain_velocity[2 * i];
            g.vy[i] = f.grain_velocity[2 * i + 1];
            g.theta[i] = f.grain_orientation[i];
            g.omega[i] = f.grain_angular_velocity[i];
            g.fx[i] = f.grain_force[2 * i];
            g.fy[i] = f.grain_force[2 * i + 1];
            g.torque[i] = f.grain_torque[i];
        }
        for (w, &on) in self.walls.iter_mut().zip(&f.walls_active) {
            w.active = on != 0;
        }
        if self.rod_path() {
            self.derive_discs();
        }
        let friction = self.settings().contact.friction > 0.0;
        self.rebuild_list(false);
        for (p, &spring) in contacts.pair.iter().zip(&contacts.tangential_spring) {
            let (i, j) = (p[0] as usize, p[1] as usize);
            if i >= nd || j >= nd {
                return Err(format!("contact ({i}, {j}) names a disc beyond the {nd} discs"));
            }
            match self.list.find(i, j) {
                Some(k) => self.list.xi[k] = if friction { spring } else { 0.0 },
                None => {
                    return Err(format!(
                        "contact ({i}, {j}) is not a neighbour pair at the frame's positions"
                    ));
                }
            }
        }
        for s in &mut self.wall_xi {
            *s = [0.0; crate::walls::MAX_WALLS];
        }
        for ((&d, &k), &spring) in wall_contacts
            .disc
            .iter()
            .zip(&wall_contacts.wall)
            .zip(&wall_contacts.tangential_spring)
        {
            let (d, k) = (d as usize, k as usize);
            if d >= nd || k >= self.walls.len() {
                return Err(format!("wall contact ({d}, wall {k}) is out of range"));
            }
            self.wall_xi[d][k] = if friction { spring } else { 0.0 };
        }
        self.steps = f.step;
        let o = &f.observables;
        self.dissipated = DissipatedEnergy {
            normal_damping: o.dissipated_damping,
            friction: o.dissipated_friction,
            drag: o.dissipated_drag,
            wall_removal: o.dissipated_wall_removal,
        };
        self.last = self.measure_kinetic();
        Ok(())
    }
}

/// (x0, y0, x1, y1, …) from the columns `a` and `b`, into `out`.
fn interleave_into(a: &[f64], b: &[f64], out: &mut Vec<f64>) {
    out.clear();
    out.resize(2 * a.len(), 0.0);
    for ((xy, &x), &y) in out.chunks_exact_mut(2).zip(a).zip(b) {
        xy[0] = x;
        xy[1] = y;
    }
}

/// `src` into `out` (its buffer reused).
fn copy_into<T: Copy>(src: &[T], out: &mut Vec<T>) {
    out.clear();
    out.extend_from_slice(src);
}

/// The world's state as a frame at `time` of phase `phase` (contacts and
/// wall contacts when `contacts`).
pub fn frame_of(world: &World, phase: u8, time: f64, contacts: bool) -> Frame {
    let mut frame = Frame::default();
    fill_frame(world, phase, time, contacts, &mut frame);
    frame
}

/// [`frame_of`] into `f`, reusing its buffers (a recycled frame: no
/// allocation once the buffers have grown to the run's sizes).
pub fn fill_frame(world: &World, phase: u8, time: f64, contacts: bool, f: &mut Frame) {
    fill_state(world, phase, time, f);
    if contacts {
        let s = world.settings();
        let model = (&s.law, &s.contact, &world.discs.radius[..]);
        add_contacts(model, world.contact_sources(), f);
    } else {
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
    let sources = world.contact_sources();
    let ContactInputs {
        pairs,
        springs,
        walls,
        wall_springs,
    } = inputs;
    copy_into(sources.pairs, pairs);
    copy_into(sources.springs, springs);
    walls.clone_from(&world.walls);
    copy_into(sources.wall_springs, wall_springs);
}

/// The contact records, elastic energy and contact count of a frame filled
/// by [`fill_frame_deferred`] with `inputs`: the frame is then the one
/// [`fill_frame`] gives, to the bit.
pub fn complete_frame(model: &ContactModel, inputs: &ContactInputs, f: &mut Frame) {
    add_contacts((&model.law, &model.contact, &model.radius), inputs.sources(), f);
}

/// Everything of a frame but the contact records, the elastic energy and the
/// contact count.
fn fill_state(world: &World, phase: u8, time: f64, f: &mut Frame) {
    let g = &world.grains;
    let (x, y) = world.disc_positions();
    interleave_into(x, y, &mut f.disc_position);
    world.disc_velocities_into(&mut f.disc_velocity);
    let kinetic = world.measure_kinetic();
    let d = world.dissipated;
    f.step = world.steps;
    f.time = time;
    f.phase = phase;
    interleave_into(&g.x, &g.y, &mut f.grain_position);
    interleave_into(&g.vx, &g.vy, &mut f.grain_velocity);
    copy_into(&g.theta, &mut f.grain_orientation);
    copy_into(&g.omega, &mut f.grain_angular_velocity);
    interleave_into(&g.fx, &g.fy, &mut f.grain_force);
    copy_into(&g.torque, &mut f.grain_torque);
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
        dissipated_wall_removal: d.wall_removal,
        contacts: 0,
    };
}

/// The contact records of `sources` at the frame's disc positions and
/// velocities into the frame, with the elastic energy and the contact count
/// they give (one pass over the records).
fn add_contacts(model: (&Law, &ContactParams, &[f64]), sources: ContactSources, f: &mut Frame) {
    let c = f.contacts.get_or_insert_with(Contacts::default);
    let w = f.wall_contacts.get_or_insert_with(WallContacts::default);
    records_into(model, (&f.disc_position, &f.disc_velocity), sources, c, w);
    let (law, contact, _) = model;
    let kt = contact.tangential_stiffness;
    let energy = |overlap: &[f64], spring: &[f64]| -> f64 {
        overlap
            .iter()
            .zip(spring)
            .map(|(&o, &x)| law.energy(o) + 0.5 * kt * x * x)
            .sum()
    };
    f.observables.potential_elastic =
        energy(&c.overlap, &c.tangential_spring) + energy(&w.overlap, &w.tangential_spring);
    f.observables.contacts = (c.len() + w.len()) as u64;
}
