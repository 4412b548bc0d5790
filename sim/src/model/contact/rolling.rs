//! Rolling resistance (not in the study's model; issue "rolling
//! resistance"): a torque M_r on the first body of a contact (−M_r on the
//! second) that resists their relative rolling rate ω_r = ω_i − ω_j (a
//! wall's ω is zero), capped at μ_r·R_r·|F_n| with the rolling radius
//! R_r = r_i·r_j/(r_i + r_j) (r_i against a wall). Two models of Ai, Chen,
//! Rotter & Ooi (2011, Powder Technol. 206, 269), written once here:
//!
//! - [`epsd`], their "type C" elastic–plastic spring–dashpot (LAMMPS's
//!   `rolling sds`): a rolling spring θ_r (rad) accumulates ω_r·dt, the
//!   trial torque is −k_r·θ_r − C_r·ω_r, and where it exceeds the cap the
//!   torque is the cap and θ_r is cut back so that spring and dashpot give
//!   it (as LAMMPS cuts its rolling spring). k_r = 2.25·k_n·μ_r²·R_r²
//!   (Iwashita & Oda 1998, the choice of Ai et al.); C_r a fraction η_r of
//!   the critical 2·sqrt(I_r·k_r) (Ai et al. take η_r = 0.3).
//! - [`constant`], their "type A": M_r = −μ_r·R_r·|F_n|·sign(ω_r), full
//!   strength whatever the rate; it reverses every step once a grain is
//!   nearly at rest (the known chatter), and never holds a grain still
//!   against a steady torque.
//!
//! The capped spring–dashpot is [`super::capped`]'s, shared with the
//! damped tangential spring.

pub use super::capped::{CappedSpring, capped_dissipated, capped_spring};
use crate::model::grains::MassShape;

/// Which rolling resistance the contacts have.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RollingModel {
    /// None (the study's model): a step pays nothing for rolling.
    #[default]
    None,
    /// The constant torque of [`constant`].
    Constant,
    /// The elastic–plastic spring–dashpot of [`epsd`], with a rolling
    /// spring θ_r per contact.
    Epsd,
}

/// Constants of the rolling resistance.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RollingParams {
    pub model: RollingModel,
    /// μ_r, dimensionless: |M_r| ≤ μ_r·R_r·|F_n|.
    pub friction: f64,
    /// EPSD: K_r, the rolling stiffness per R_r² (force/length), k_r =
    /// K_r·R_r²; by default 2.25·κ_n·μ_r² ([`default_stiffness`]).
    pub stiffness: f64,
    /// EPSD: η_r, the dashpot as a fraction of critical ([`damping_of`]).
    pub damping: f64,
    /// J + m·r² of one disc, for the rolling inertia I_r of
    /// [`rolling_inertia`]; set by the world from its density and mass shape.
    pub inertia: DiscInertia,
}

/// J + m·r² of a disc of radius r (mass·length²), the inertia of its
/// rotation about a point of its rim: `coefficient`·r⁵ for sphere masses
/// ((7/5)·(4/3)·π·ρ), `coefficient`·r⁴ for flat discs ((3/2)·π·ρ).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DiscInertia {
    pub coefficient: f64,
    pub flat: bool,
}

impl DiscInertia {
    pub fn new(shape: MassShape, density: f64) -> Self {
        DiscInertia {
            coefficient: shape.mass(1.0, density) * (1.0 + shape.inertia(1.0, 1.0)),
            flat: shape == MassShape::Disc,
        }
    }

    /// J + m·r² of a disc of radius `r`.
    #[inline(always)]
    pub fn about_rim(&self, r: f64) -> f64 {
        let r4 = r * r * r * r;
        self.coefficient * if self.flat { r4 } else { r4 * r }
    }
}

impl RollingParams {
    /// Whether a step computes rolling torques at all.
    pub fn on(&self) -> bool {
        self.model != RollingModel::None
    }
}

/// η_r of Ai et al. (2011), their choice for the rolling dashpot.
pub const DEFAULT_DAMPING_RATIO: f64 = 0.3;

/// R_r = r_i·r_j/(r_i + r_j), the rolling radius of two discs (length).
#[inline(always)]
pub fn rolling_radius(ri: f64, rj: f64) -> f64 {
    ri * rj / (ri + rj)
}

/// K_r = 2.25·k_n·μ_r² (force/length), so that k_r = K_r·R_r² (torque per
/// radian), for normal stiffness k_n (force/length): Iwashita & Oda
/// (1998), as Ai et al. (2011) choose it.
#[inline(always)]
pub fn default_stiffness(normal_stiffness: f64, friction: f64) -> f64 {
    2.25 * normal_stiffness * friction * friction
}

/// I_r = [1/(J_i + m_i·r_i²) + 1/(J_j + m_j·r_j²)]⁻¹, the inertia of the
/// relative rolling of two discs about their contact (Ai et al. 2011),
/// each disc's own J + m·r² (for the discs of a rod too).
#[inline(always)]
pub fn rolling_inertia(ri: f64, rj: f64, inertia: &DiscInertia) -> f64 {
    let (a, b) = (inertia.about_rim(ri), inertia.about_rim(rj));
    a * b / (a + b)
}

/// I_r of a disc against a wall (of infinite inertia): J + m·r².
#[inline(always)]
pub fn wall_rolling_inertia(ri: f64, inertia: &DiscInertia) -> f64 {
    inertia.about_rim(ri)
}

/// C_r = η_r·2·sqrt(I_r·k_r) (torque·time per radian), η_r of the critical
/// damping of the contact's rolling oscillator of inertia I_r.
#[inline(always)]
pub fn damping_of(ratio: f64, inertia: f64, stiffness: f64) -> f64 {
    ratio * 2.0 * (inertia * stiffness).sqrt()
}

/// The EPSD rolling torque of one contact after a step of `dt` at
/// relative rolling rate `rate` = ω_i − ω_j (rad/time), from rolling spring
/// `old` (rad) under normal force `normal`: cap μ_r·R_r·|F_n|.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn epsd(
    old: f64,
    rate: f64,
    dt: f64,
    normal: f64,
    friction: f64,
    radius: f64,
    (stiffness, damping): (f64, f64),
    touching: bool,
) -> CappedSpring {
    let cap = friction * radius * normal.abs();
    capped_spring(old, rate * dt, rate, cap, stiffness, damping, touching)
}

/// The constant (type A) rolling torque: −μ_r·R_r·|F_n|·sign(ω_r), zero at
/// ω_r = 0 exactly; its work over a step is −M_r·ω_r·dt = μ_r·R_r·|F_n|·|ω_r|·dt.
#[inline(always)]
pub fn constant(rate: f64, normal: f64, friction: f64, radius: f64) -> f64 {
    let cap = friction * radius * normal.abs();
    if rate == 0.0 { 0.0 } else { -cap * rate.signum() }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Below the cap: −k·θ − C·ω with θ advanced by ω·dt; beyond it, the cap
    /// with the trial's sign and a spring that, with the dashpot, gives the
    /// cap (to rounding).
    #[test]
    fn epsd_is_a_spring_dashpot_under_its_cap() {
        let (k, c) = (200.0, 0.5);
        let (mu_r, radius, normal) = (0.1, 0.25, 40.0);
        let cap = mu_r * radius * normal; // 1.0
        let s = epsd(0.001, 0.5, 0.002, normal, mu_r, radius, (k, c), true);
        assert!(!s.capped);
        assert!((s.spring - 0.002).abs() < 1e-15);
        assert!((s.force - (-k * 0.002 - c * 0.5)).abs() < 1e-14);
        let s = epsd(0.004, 0.5, 0.002, -normal, mu_r, radius, (k, c), true);
        assert!(s.capped);
        assert_eq!(s.force, -cap, "|F_n| caps, whatever the sign of F_n");
        assert!((-k * s.spring - c * 0.5 - s.force).abs() < 1e-12);
        let open = epsd(0.004, 0.5, 0.002, normal, mu_r, radius, (k, c), false);
        assert_eq!(open.spring, 0.0);
    }

    /// Energy: a sticking undamped spring loaded and unloaded dissipates
    /// nothing; a dashpot dissipates C·ω²·dt a step; steady rolling at the
    /// cap dissipates cap·|ω|·dt a step; an opening contact gives back
    /// ½·k·θ².
    #[test]
    fn epsd_dissipation() {
        let (k, dt) = (200.0, 1e-3);
        let (mu_r, radius, normal) = (0.1, 0.25, 40.0);
        let mut theta = 0.0;
        let mut total = 0.0;
        for n in 0..200 {
            let rate = if n < 100 { 0.02 } else { -0.02 };
            let s = epsd(theta, rate, dt, normal, mu_r, radius, (k, 0.0), true);
            total += capped_dissipated(theta, &s, rate * dt, rate, k, 0.0, true);
            theta = s.spring;
        }
        assert!(theta.abs() < 1e-15 && total == 0.0, "{theta} {total}");
        let s = epsd(0.0, 0.5, dt, normal, mu_r, radius, (k, 0.5), true);
        assert!(!s.capped);
        assert!((capped_dissipated(0.0, &s, 0.5 * dt, 0.5, k, 0.5, true) - 0.5 * 0.25 * dt).abs() < 1e-15);
        // At the cap, rolling steadily: θ stays put, the torque does cap·|ω|·dt of work.
        let cap = mu_r * radius * normal;
        let theta = cap / k;
        let s = epsd(theta, 0.5, dt, normal, mu_r, radius, (k, 0.0), true);
        assert!(s.capped && (s.spring - theta).abs() < 1e-15);
        let d = capped_dissipated(theta, &s, 0.5 * dt, 0.5, k, 0.0, true);
        assert!((d - cap * 0.5 * dt).abs() < 1e-15, "{d}");
        let open = epsd(theta, -0.5, dt, 0.0, mu_r, radius, (k, 0.0), false);
        let d = capped_dissipated(theta, &open, -0.5 * dt, -0.5, k, 0.0, false);
        assert!((d - 0.5 * k * theta * theta).abs() < 1e-18);
    }

    /// The constant torque opposes the rolling rate at full strength and is
    /// zero only at rest.
    #[test]
    fn constant_torque_opposes_rolling() {
        assert_eq!(constant(2.0, 40.0, 0.1, 0.25), -1.0);
        assert_eq!(constant(-1e-12, -40.0, 0.1, 0.25), 1.0);
        assert_eq!(constant(0.0, 40.0, 0.1, 0.25), 0.0);
        assert_eq!(rolling_radius(0.3, 0.3), 0.15);
        let k = default_stiffness(1e4, 0.1) * 0.15 * 0.15;
        assert!((k - 2.25 * 1e4 * 0.01 * 0.0225).abs() < 1e-12);
        // J + m·r² = (7/5)·m·r² of a sphere; equal discs: half of one's; a
        // wall: the whole.
        let sphere = DiscInertia::new(MassShape::Sphere, 8.0);
        let m = MassShape::Sphere.mass(0.3, 8.0);
        assert!((sphere.about_rim(0.3) - 1.4 * m * 0.09).abs() < 1e-15);
        assert!((rolling_inertia(0.3, 0.3, &sphere) - 0.7 * m * 0.09).abs() < 1e-15);
        assert_eq!(wall_rolling_inertia(0.3, &sphere), sphere.about_rim(0.3));
        let flat = DiscInertia::new(MassShape::Disc, 8.0);
        assert!((flat.about_rim(0.3) - 1.5 * MassShape::Disc.mass(0.3, 8.0) * 0.09).abs() < 1e-15);
        assert!((damping_of(0.3, 2.0, 8.0) - 2.4).abs() < 1e-15);
    }
}
