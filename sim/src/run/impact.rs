//! Single impacts of one disc on the floor, the particle-level benchmark of
//! contact models (Chung & Ooi 2011): the engine's rebound, and the
//! reference it is verified against — the linear-spring–Coulomb model of
//! MODEL.md §3 for one disc–floor contact, integrated on its own at a fine
//! step. Used by the verification tests (`sim/tests/verification_impacts.rs`)
//! and the benchmark figure (`bench/impacts.sh`).

use crate::engine::world::{World, WorldSettings};
use crate::model::contact::ContactParams;
use crate::model::contact::law::{Hertz, Law, Linear};
use crate::model::grains::{GrainSpec, disc_inertia, disc_mass};
use crate::model::walls::Wall;
use std::f64::consts::PI;

/// One disc meeting the floor, no gravity, no drag: the `linear` law, or
/// `hertz` for the normal force, and the tangential spring of κ_t = κ_n.
#[derive(Clone, Copy, Debug)]
pub struct Impact {
    /// r (L) and ρ (M L⁻³; the disc has the mass and inertia of a sphere).
    pub radius: f64,
    pub density: f64,
    /// κ_n = κ_t (force per length), β_n (force per speed), μ.
    pub stiffness: f64,
    /// k_h of a Hertz normal force f = k_h·δ^(3/2) instead of κ_n·δ (the
    /// tangential spring keeps κ_t = `stiffness`).
    pub hertz: Option<f64>,
    pub damping: f64,
    pub friction: f64,
    /// Before the contact: tangential velocity v_t (along +x), spin ω
    /// (counter-clockwise), normal speed v_n > 0 towards the floor.
    pub tangential: f64,
    pub spin: f64,
    pub normal: f64,
}

/// A normal impact's contact duration (T), largest overlap (L) and normal
/// restitution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalImpact {
    pub duration: f64,
    pub largest_overlap: f64,
    pub restitution: f64,
}

/// A head-on impact of two discs of radii `r1`, `r2` (density ρ, the mass
/// of spheres) at relative speed `v0`, undamped and frictionless, under
/// `law` at step `dt`, in the centre-of-mass frame: the duration (whole
/// steps with an overlap), largest overlap and restitution of the relative
/// velocity.
pub fn pair_impact(law: Law, (r1, r2): (f64, f64), density: f64, v0: f64, dt: f64) -> NormalImpact {
    let (m1, m2) = (disc_mass(r1, density), disc_mass(r2, density));
    let disc = |x: f64, r: f64, vx: f64| GrainSpec {
        vx,
        ..GrainSpec::disc(x, 1.0, r)
    };
    let specs = [
        disc(-r1 - 1e-3, r1, v0 * m2 / (m1 + m2)),
        disc(r2, r2, -v0 * m1 / (m1 + m2)),
    ];
    let contact = ContactParams {
        normal_damping: 0.0,
        friction: 0.0,
        tangential_stiffness: 1.0,
        tangential_damping: 0.0,
        clamp_attractive: false,
        rolling: Default::default(),
    };
    let w = World::new(&specs, vec![], settings(law, contact, density, dt));
    follow(
        w,
        |w| r1 + r2 - (w.grains.x[1] - w.grains.x[0]),
        |w| (w.grains.vx[1] - w.grains.vx[0]) / v0,
    )
}

/// Single-contact settings: no gravity, no drag, one thread.
fn settings(law: Law, contact: ContactParams, density: f64, dt: f64) -> WorldSettings {
    WorldSettings {
        gravity: [0.0, 0.0],
        law,
        contact,
        density,
        mass_shape: crate::model::grains::MassShape::Sphere,
        drag: 0.0,
        rotational_drag: 0.0,
        dt,
        skin: 0.1,
        threads: 1,
    }
}

/// Steps `w` through one contact: the duration (whole steps with
/// `overlap` > 0), the largest overlap, and `restitution` once it opens.
fn follow(mut w: World, overlap: impl Fn(&World) -> f64, restitution: impl Fn(&World) -> f64) -> NormalImpact {
    let dt = w.settings().dt;
    let (mut steps, mut deepest) = (0u64, 0.0f64);
    loop {
        w.step().expect("a single impact stays finite");
        let d = overlap(&w);
        if d > 0.0 {
            steps += 1;
            deepest = deepest.max(d);
        } else if steps > 0 {
            return NormalImpact {
                duration: steps as f64 * dt,
                largest_overlap: deepest,
                restitution: restitution(&w),
            };
        }
    }
}

/// After the contact: v_t, ω and the normal speed v_n > 0 away from the floor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rebound {
    pub tangential: f64,
    pub spin: f64,
    pub normal: f64,
}

impl Rebound {
    /// The rebound angle of the contact point, atan((v_t + ω·r)/v_n), in degrees.
    pub fn angle(&self, radius: f64) -> f64 {
        (self.tangential + self.spin * radius).atan2(self.normal).to_degrees()
    }
}

impl Impact {
    pub fn mass(&self) -> f64 {
        disc_mass(self.radius, self.density)
    }

    /// The normal law.
    pub fn law(&self) -> Law {
        match self.hertz {
            None => Law::Linear(Linear {
                stiffness: self.stiffness,
            }),
            Some(stiffness) => Law::Hertz(Hertz { stiffness }),
        }
    }

    /// The undamped contact duration: π·√(m/κ), or for Hertz 2.9432·δ_max/v_n
    /// with δ_max = (5·m·v_n²/(4·k_h))^(2/5) (Johnson 1985).
    pub fn duration(&self) -> f64 {
        match self.hertz {
            None => PI * (self.mass() / self.stiffness).sqrt(),
            Some(k) => 2.9432 * (5.0 * self.mass() * self.normal * self.normal / (4.0 * k)).powf(0.4) / self.normal,
        }
    }

    /// The engine's rebound at `steps` per undamped contact duration.
    pub fn simulated(&self, steps: f64) -> Rebound {
        let mut w = self.world(self.law(), self.duration() / steps);
        let mut touched = false;
        loop {
            w.step().expect("a single impact stays finite");
            let touching = w.grains.y[0] < self.radius;
            touched |= touching;
            if touched && !touching {
                return Rebound {
                    tangential: w.grains.vx[0],
                    spin: w.grains.omega[0],
                    normal: w.grains.vy[0],
                };
            }
        }
    }

    /// The engine's normal impact under `law` at time step `dt`: the
    /// contact's duration (whole steps with an overlap), largest overlap,
    /// and the normal restitution.
    pub fn simulated_normal(&self, law: Law, dt: f64) -> NormalImpact {
        follow(
            self.world(law, dt),
            |w| self.radius - w.grains.y[0],
            |w| w.grains.vy[0] / self.normal,
        )
    }

    /// The disc above the floor, about to meet it, under `law` at step `dt`.
    fn world(&self, law: Law, dt: f64) -> World {
        let contact = ContactParams {
            normal_damping: self.damping,
            friction: self.friction,
            tangential_stiffness: self.stiffness,
            tangential_damping: 0.0,
            clamp_attractive: false,
            rolling: Default::default(),
        };
        let settings = settings(law, contact, self.density, dt);
        let disc = GrainSpec {
            vx: self.tangential,
            vy: -self.normal,
            omega: self.spin,
            ..GrainSpec::disc(0.0, self.radius + 1e-3, self.radius)
        };
        World::new(&[disc], vec![Wall::floor()], settings)
    }

    /// The model's rebound, integrated on its own by semi-implicit Euler at
    /// `steps` per undamped contact duration: F_n = f_el(δ) + β·δ̇; the contact
    /// point, in the middle of the overlap at a = r − δ/2 from the centre,
    /// slips at u = v_t + ω·a; the spring ξ grows by u·dt and its force
    /// −κ·ξ is capped at μ·|F_n|, ξ cut back to the cap when sliding.
    pub fn model(&self, steps: f64) -> Rebound {
        self.integrate(steps, 0.5)
    }

    /// [`Self::model`] with the lever arm r, the contact point on the
    /// disc's undeformed surface (as LAMMPS's `fix wall/gran` places it),
    /// instead of in the middle of the overlap.
    pub fn model_with_surface_arm(&self, steps: f64) -> Rebound {
        self.integrate(steps, 0.0)
    }

    /// The model with the lever arm a = r − `inset`·δ.
    fn integrate(&self, steps: f64, inset: f64) -> Rebound {
        let (m, r, k, law) = (self.mass(), self.radius, self.stiffness, self.law());
        let j = disc_inertia(m, r);
        let dt = self.duration() / steps;
        let (mut overlap, mut vn, mut vt, mut omega, mut xi) =
            (0.0f64, self.normal, self.tangential, self.spin, 0.0f64);
        loop {
            let normal = law.force(overlap.max(0.0)) + self.damping * vn;
            let arm = r - inset * overlap.max(0.0);
            xi += (vt + omega * arm) * dt;
            let mut tangential = -k * xi;
            let cap = self.friction * normal.abs();
            if tangential.abs() > cap {
                tangential = -cap * xi.signum();
                xi = xi.signum() * cap / k;
            }
            vn -= normal / m * dt;
            vt += tangential / m * dt;
            omega += tangential * arm / j * dt;
            overlap += vn * dt;
            if overlap <= 0.0 && vn < 0.0 {
                return Rebound {
                    tangential: vt,
                    spin: omega,
                    normal: -vn,
                };
            }
        }
    }

    /// Whether an undamped impact slides throughout: the slip u = v_t + ω·r
    /// exceeds what the friction impulse 2μ·m·v_n can remove, (7/2)·2μ·v_n,
    /// with a margin of 5 %.
    pub fn slides_throughout(&self) -> bool {
        (self.tangential + self.spin * self.radius).abs() > 1.05 * 3.5 * 2.0 * self.friction * self.normal
    }

    /// The closed form of an undamped impact that slides throughout, for
    /// the `linear` law:
    /// v_t − 2μ·v_n·s and ω − 5μ·v_n·s/r·⟨a⟩/r with s the sign of the slip,
    /// e = 1. The lever arm a = r − δ/2 has the mean ⟨a⟩/r = 1 − π·δ_max/(8r)
    /// over the contact (δ weighted by F_n ∝ δ = δ_max·sin(ω0·t)), with
    /// δ_max = v_n·√(m/κ).
    pub fn sliding_limit(&self) -> Rebound {
        let s = (self.tangential + self.spin * self.radius).signum();
        let delta_max = self.normal * (self.mass() / self.stiffness).sqrt();
        let arm = 1.0 - PI * delta_max / (8.0 * self.radius);
        Rebound {
            tangential: self.tangential - 2.0 * self.friction * self.normal * s,
            spin: self.spin - 5.0 * self.friction * self.normal / self.radius * arm * s,
            normal: self.normal,
        }
    }
}
