//! Grains (MODEL.md §2): rigid bodies of N_l collinear, mutually tangent
//! discs, stored as structures of arrays. A grain's discs follow from its
//! centre of mass X, orientation θ and each disc's fixed body offset b_k
//! along the grain's axis u = (cos θ, sin θ): x_k = X + b_k·u.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

/// Mass of a disc of radius r computed as a sphere: m = (4/3)·π·r³·ρ.
pub fn disc_mass(radius: f64, density: f64) -> f64 {
    MassShape::Sphere.mass(radius, density)
}

/// Moment of inertia of a disc as a sphere: J = (2/5)·m·r².
pub fn disc_inertia(mass: f64, radius: f64) -> f64 {
    MassShape::Sphere.inertia(mass, radius)
}

/// How a disc's mass and moment of inertia follow from its radius r and
/// the density ρ.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MassShape {
    /// As a sphere (MODEL.md §1, the study's): m = (4/3)·π·r³·ρ, J = (2/5)·m·r².
    #[default]
    Sphere,
    /// As a flat disc, ρ per unit area: m = π·r²·ρ, J = (1/2)·m·r².
    Disc,
}

impl MassShape {
    /// The name a scene gives it (`material.mass_shape`).
    pub fn name(self) -> &'static str {
        match self {
            MassShape::Sphere => "sphere",
            MassShape::Disc => "disc",
        }
    }

    pub fn mass(self, radius: f64, density: f64) -> f64 {
        match self {
            MassShape::Sphere => 4.0 / 3.0 * PI * radius * radius * radius * density,
            MassShape::Disc => PI * radius * radius * density,
        }
    }

    pub fn inertia(self, mass: f64, radius: f64) -> f64 {
        match self {
            MassShape::Sphere => 0.4 * mass * radius * radius,
            MassShape::Disc => 0.5 * mass * radius * radius,
        }
    }
}

/// One grain as given by a scene or a test: its state and the radii of its
/// discs, in order along its axis.
#[derive(Clone, Debug, PartialEq)]
pub struct GrainSpec {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub vx: f64,
    pub vy: f64,
    pub omega: f64,
    pub radii: Vec<f64>,
}

impl GrainSpec {
    /// A disc at rest.
    pub fn disc(x: f64, y: f64, radius: f64) -> Self {
        GrainSpec {
            x,
            y,
            theta: 0.0,
            vx: 0.0,
            vy: 0.0,
            omega: 0.0,
            radii: vec![radius],
        }
    }
}

/// Body-frame geometry of one grain: offsets b_k of its discs from the
/// centre of mass along the axis, the composite mass M = Σ m_k and moment
/// of inertia J = Σ (J_k + m_k·b_k²).
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    pub offsets: Vec<f64>,
    pub mass: f64,
    pub inertia: f64,
    pub disc_masses: Vec<f64>,
    pub disc_inertias: Vec<f64>,
}

impl Body {
    /// The body of discs of these radii with masses as spheres (MODEL.md §1).
    pub fn new(radii: &[f64], density: f64) -> Self {
        Body::shaped(radii, density, MassShape::Sphere)
    }

    /// The body of discs of these radii with masses and inertias by `shape`.
    pub fn shaped(radii: &[f64], density: f64, shape: MassShape) -> Self {
        let disc_masses: Vec<f64> = radii.iter().map(|&r| shape.mass(r, density)).collect();
        let disc_inertias: Vec<f64> = radii
            .iter()
            .zip(&disc_masses)
            .map(|(&r, &m)| shape.inertia(m, r))
            .collect();
        // Centres along the axis, each disc tangent to the next.
        let mut centres = Vec::with_capacity(radii.len());
        let mut c = 0.0;
        for (k, &r) in radii.iter().enumerate() {
            if k > 0 {
                c += radii[k - 1] + r;
            }
            centres.push(c);
        }
        let mass: f64 = disc_masses.iter().sum();
        let offsets: Vec<f64> = if radii.len() == 1 {
            vec![0.0]
        } else {
            let com = centres.iter().zip(&disc_masses).map(|(c, m)| c * m).sum::<f64>() / mass;
            centres.iter().map(|c| c - com).collect()
        };
        let inertia = if radii.len() == 1 {
            disc_inertias[0]
        } else {
            disc_inertias
                .iter()
                .zip(&disc_masses)
                .zip(&offsets)
                .map(|((j, m), b)| j + m * b * b)
                .sum()
        };
        Body {
            offsets,
            mass,
            inertia,
            disc_masses,
            disc_inertias,
        }
    }

    /// Distance from the centre of mass to the farthest disc edge.
    pub fn reach(&self, radii: &[f64]) -> f64 {
        self.offsets
            .iter()
            .zip(radii)
            .map(|(b, r)| b.abs() + r)
            .fold(0.0, f64::max)
    }
}

/// Per-grain state and constants (structure of arrays).
#[derive(Clone, Debug, Default)]
pub struct Grains {
    /// Centre of mass X (length).
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Orientation θ of the axis (radians).
    pub theta: Vec<f64>,
    /// Velocity V of the centre of mass (length/time).
    pub vx: Vec<f64>,
    pub vy: Vec<f64>,
    /// Angular velocity ω (1/time).
    pub omega: Vec<f64>,
    /// Force F (contacts and gravity) and torque T about X at the last evaluation.
    pub fx: Vec<f64>,
    pub fy: Vec<f64>,
    pub torque: Vec<f64>,
    /// M and J about the centre of mass.
    pub mass: Vec<f64>,
    pub inertia: Vec<f64>,
    /// Translational drag α_g = N_l·α and rotational drag α_g,r = α_r·Σ_k (1 + b_k²).
    pub drag: Vec<f64>,
    pub rotational_drag: Vec<f64>,
    /// Discs of grain g are `first_disc[g]..first_disc[g + 1]`.
    pub first_disc: Vec<u32>,
    /// Largest |b_k| + r_k of the grain.
    pub reach: Vec<f64>,
}

impl Grains {
    /// Sets every grain's drag from α and α_r per disc, as [`build`] does;
    /// `discs` are the grains' discs.
    pub fn set_drag(&mut self, discs: &Discs, drag: f64, rotational_drag: f64) {
        for g in 0..self.len() {
            let range = self.first_disc[g] as usize..self.first_disc[g + 1] as usize;
            (self.drag[g], self.rotational_drag[g]) = grain_drag(&discs.offset[range], drag, rotational_drag);
        }
    }

    pub fn len(&self) -> usize {
        self.x.len()
    }
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
    pub fn discs_of(&self, g: usize) -> std::ops::Range<usize> {
        self.first_disc[g] as usize..self.first_disc[g + 1] as usize
    }
}

/// Per-disc constants and, for rods, the disc state derived from the
/// grains (structure of arrays).
#[derive(Clone, Debug, Default)]
pub struct Discs {
    pub radius: Vec<f64>,
    /// Own mass and moment of inertia (as a sphere).
    pub mass: Vec<f64>,
    pub inertia: Vec<f64>,
    /// The grain each disc belongs to.
    pub grain: Vec<u32>,
    /// Body offset b_k along the grain axis from its centre of mass.
    pub offset: Vec<f64>,
    /// Derived state (filled only when the scene holds rods).
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Contact force and torque about the disc centre (rods only).
    pub fx: Vec<f64>,
    pub fy: Vec<f64>,
    pub torque: Vec<f64>,
}

impl Discs {
    pub fn len(&self) -> usize {
        self.radius.len()
    }
    pub fn is_empty(&self) -> bool {
        self.radius.is_empty()
    }
}

/// `v` reordered so that entry k is the old entry `order[k]`; `scratch`
/// keeps the old buffer (no allocation once both have grown).
pub(crate) fn permute<T: Copy>(v: &mut Vec<T>, order: &[u32], scratch: &mut Vec<T>) {
    scratch.clear();
    scratch.extend(order.iter().map(|&o| v[o as usize]));
    std::mem::swap(v, scratch);
}

/// Buffers for [`renumber`], kept so that a renumbering allocates nothing
/// once warm.
#[derive(Clone, Debug, Default)]
pub(crate) struct RenumberScratch {
    pub f64s: Vec<f64>,
    u32s: Vec<u32>,
}

/// Renumbers grains so that grain k is the old grain `grain_order[k]`, and
/// their discs with them (each grain's discs stay contiguous, in their order
/// along its axis): disc k is then the old disc `disc_order[k]`, which this
/// fills.
pub(crate) fn renumber(
    g: &mut Grains,
    d: &mut Discs,
    grain_order: &[u32],
    disc_order: &mut Vec<u32>,
    s: &mut RenumberScratch,
) {
    disc_order.clear();
    for &o in grain_order {
        disc_order.extend(g.first_disc[o as usize]..g.first_disc[o as usize + 1]);
    }
    // Every field named, so that a new one cannot be forgotten here.
    let Grains {
        x,
        y,
        theta,
        vx,
        vy,
        omega,
        fx,
        fy,
        torque,
        mass,
        inertia,
        drag,
        rotational_drag,
        first_disc,
        reach,
    } = g;
    for v in [
        x,
        y,
        theta,
        vx,
        vy,
        omega,
        fx,
        fy,
        torque,
        mass,
        inertia,
        drag,
        rotational_drag,
        reach,
    ] {
        permute(v, grain_order, &mut s.f64s);
    }
    let Discs {
        radius,
        mass,
        inertia,
        grain,
        offset,
        x,
        y,
        fx,
        fy,
        torque,
    } = d;
    for v in [radius, mass, inertia, offset] {
        permute(v, disc_order, &mut s.f64s);
    }
    // Derived per-disc state: present only on the rod path.
    for v in [x, y, fx, fy, torque] {
        if !v.is_empty() {
            permute(v, disc_order, &mut s.f64s);
        }
    }
    // The new first discs, and the new grain of each disc.
    s.u32s.clear();
    s.u32s.extend_from_slice(first_disc);
    let old_first = &s.u32s;
    first_disc.clear();
    first_disc.push(0);
    grain.clear();
    for (k, &o) in grain_order.iter().enumerate() {
        let count = old_first[o as usize + 1] - old_first[o as usize];
        first_disc.push(first_disc[k] + count);
        grain.extend(std::iter::repeat_n(k as u32, count as usize));
    }
}

/// α_g = N_l·α and α_g,r = α_r·Σ_k (1 + |b_k|²) of a grain whose discs sit
/// at offsets b_k along its axis (MODEL.md §4).
fn grain_drag(offsets: &[f64], drag: f64, rotational_drag: f64) -> (f64, f64) {
    let rot: f64 = offsets.iter().map(|b| 1.0 + b * b).sum();
    (offsets.len() as f64 * drag, rotational_drag * rot)
}

/// Builds the grain and disc arrays from specs. Drag follows MODEL.md §4:
/// α_g = N_l·α, α_g,r = α_r·Σ (1 + |b_k|²).
pub fn build(
    specs: &[GrainSpec],
    (density, shape): (f64, MassShape),
    drag: f64,
    rotational_drag: f64,
) -> (Grains, Discs) {
    let mut g = Grains::default();
    let mut d = Discs::default();
    g.first_disc.push(0);
    for (index, spec) in specs.iter().enumerate() {
        let body = Body::shaped(&spec.radii, density, shape);
        g.x.push(spec.x);
        g.y.push(spec.y);
        g.theta.push(spec.theta);
        g.vx.push(spec.vx);
        g.vy.push(spec.vy);
        g.omega.push(spec.omega);
        g.mass.push(body.mass);
        g.inertia.push(body.inertia);
        let (grain_drag, grain_rotational_drag) = grain_drag(&body.offsets, drag, rotational_drag);
        g.drag.push(grain_drag);
        g.rotational_drag.push(grain_rotational_drag);
        g.reach.push(body.reach(&spec.radii));
        for k in 0..spec.radii.len() {
            d.radius.push(spec.radii[k]);
            d.mass.push(body.disc_masses[k]);
            d.inertia.push(body.disc_inertias[k]);
            d.grain.push(index as u32);
            d.offset.push(body.offsets[k]);
        }
        g.first_disc.push(d.radius.len() as u32);
    }
    let n = g.x.len();
    g.fx = vec![0.0; n];
    g.fy = vec![0.0; n];
    g.torque = vec![0.0; n];
    (g, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rod_body_is_centred_with_parallel_axis_inertia() {
        // Five equal discs of radius r: offsets −4r, −2r, 0, 2r, 4r;
        // J = 5·(2/5)m r² + m·r²·(16 + 4 + 0 + 4 + 16) = 42·m·r².
        let r = 0.3;
        let body = Body::new(&[r; 5], 8.0);
        let m = disc_mass(r, 8.0);
        for (b, expected) in body.offsets.iter().zip([-4.0, -2.0, 0.0, 2.0, 4.0]) {
            assert!((b - expected * r).abs() < 1e-15);
        }
        assert!((body.mass / (5.0 * m) - 1.0).abs() < 1e-15);
        assert!((body.inertia / (42.0 * m * r * r) - 1.0).abs() < 1e-14);
        assert!((body.reach(&[r; 5]) - 5.0 * r).abs() < 1e-15);
    }

    /// Masses as flat discs: m = π·r²·ρ, J = m·r²/2, and a rod's centre
    /// of mass weighted by r² instead of r³.
    #[test]
    fn disc_shaped_masses_follow_the_area() {
        let (r, rho) = (0.3, 8.0);
        let disc = Body::shaped(&[r], rho, MassShape::Disc);
        assert!((disc.mass / (PI * r * r * rho) - 1.0).abs() < 1e-15);
        assert!((disc.inertia / (0.5 * disc.mass * r * r) - 1.0).abs() < 1e-15);
        let rod = Body::shaped(&[0.35, 0.25], rho, MassShape::Disc);
        let (m0, m1) = (0.35f64 * 0.35, 0.25f64 * 0.25);
        // b_0 = −0.6·m1/(m0 + m1): the lighter end's share of the spacing.
        assert!((rod.offsets[0] + 0.6 * m1 / (m0 + m1)).abs() < 1e-15);
        assert_eq!(
            Body::new(&[0.35, 0.25], rho),
            Body::shaped(&[0.35, 0.25], rho, MassShape::Sphere)
        );
    }

    #[test]
    fn unequal_discs_put_the_centre_of_mass_towards_the_heavy_end() {
        let body = Body::new(&[0.35, 0.25], 8.0);
        let (m0, m1) = (body.disc_masses[0], body.disc_masses[1]);
        // Spacing r0 + r1 = 0.6, mass-weighted centre.
        assert!((body.offsets[1] - body.offsets[0] - 0.6).abs() < 1e-15);
        assert!((m0 * body.offsets[0] + m1 * body.offsets[1]).abs() < 1e-15);
        assert!(body.offsets[0].abs() < body.offsets[1].abs());
    }
}
