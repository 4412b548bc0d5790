//! The state of a world as recorded data, and back: frames for the
//! recorder ([`frame_of`]), and a world restored from a recorded frame so
//! that a run continues exactly ([`World::restore`]).

use schemas::{Contacts, Frame, Observables, WallContacts};

use crate::contact::{Dissipation, resolve};
use crate::law::{ElasticLaw, Law};
use crate::world::{DissipatedEnergy, World, centre_distance};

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

/// One contact resolved at the current state without advancing its spring:
/// (F_n, F_t, sliding).
fn evaluate(world: &World, overlap: f64, approach: f64, spring: f64) -> (f64, f64, u8) {
    let s = world.settings();
    let mut xi = spring;
    let mut work = Dissipation::default();
    let (f, _) = resolve::<Law, true, false>(&s.law, &s.contact, overlap, approach, 0.0, &mut xi, 0.0, &mut work);
    let cap = s.contact.friction * f.normal.abs();
    let sliding =
        s.contact.friction > 0.0 && s.contact.tangential_stiffness * spring.abs() >= cap * (1.0 - SLIDING_MARGIN);
    (f.normal, f.tangential, u8::from(sliding))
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
        self.contact_records_into(&self.disc_velocities_now(), &mut c, &mut w);
        (c, w)
    }

    /// [`World::contact_records`] with the disc velocities given
    /// (interleaved), into `c` and `w` (their buffers reused).
    fn contact_records_into(&self, v: &[f64], c: &mut Contacts, w: &mut WallContacts) {
        let (x, y) = self.disc_positions();
        let r = &self.discs.radius;
        c.clear();
        for (p, &spring) in self.list.pairs.iter().zip(&self.list.xi) {
            let (i, j) = (p[0] as usize, p[1] as usize);
            let (dx, dy) = (x[i] - x[j], y[i] - y[j]);
            let dist = centre_distance(x, y, i, j);
            let overlap = r[i] + r[j] - dist;
            if overlap <= 0.0 {
                continue;
            }
            let (nx, ny) = (dx / dist, dy / dist);
            let approach = -((v[2 * i] - v[2 * j]) * nx + (v[2 * i + 1] - v[2 * j + 1]) * ny);
            let (fnorm, ftan, sliding) = evaluate(self, overlap, approach, spring);
            c.pair.push([i as u32, j as u32]);
            c.normal_force.push(fnorm);
            c.tangential_force.push(ftan);
            c.overlap.push(overlap);
            c.tangential_spring.push(spring);
            c.sliding.push(sliding);
        }
        w.clear();
        for (k, wall) in self.walls.iter().enumerate().filter(|(_, w)| w.active) {
            for i in 0..r.len() {
                let overlap = wall.overlap(x[i], y[i], r[i]);
                if overlap <= 0.0 {
                    continue;
                }
                let approach = -(v[2 * i] * wall.normal[0] + v[2 * i + 1] * wall.normal[1]);
                let spring = self.wall_xi[i][k];
                let (fnorm, ftan, sliding) = evaluate(self, overlap, approach, spring);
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
    let g = &world.grains;
    let (x, y) = world.disc_positions();
    interleave_into(x, y, &mut f.disc_position);
    world.disc_velocities_into(&mut f.disc_velocity);
    let kinetic = world.measure_kinetic();
    let d = world.dissipated;
    let (elastic, count) = if contacts {
        let c = f.contacts.get_or_insert_with(Contacts::default);
        let w = f.wall_contacts.get_or_insert_with(WallContacts::default);
        world.contact_records_into(&f.disc_velocity, c, w);
        // Elastic energy and contact count from the records, in one pass.
        let s = world.settings();
        let kt = s.contact.tangential_stiffness;
        let energy = |overlap: &[f64], spring: &[f64]| -> f64 {
            overlap
                .iter()
                .zip(spring)
                .map(|(&o, &x)| s.law.energy(o) + 0.5 * kt * x * x)
                .sum()
        };
        let elastic = energy(&c.overlap, &c.tangential_spring) + energy(&w.overlap, &w.tangential_spring);
        (elastic, (c.len() + w.len()) as u64)
    } else {
        f.contacts = None;
        f.wall_contacts = None;
        (world.elastic_energy(), world.contact_count() as u64)
    };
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
        potential_elastic: elastic,
        dissipated_damping: d.normal_damping,
        dissipated_friction: d.friction,
        dissipated_drag: d.drag,
        dissipated_wall_removal: d.wall_removal,
        contacts: count,
    };
}
