//! The drag-aware velocity Verlet of MODEL.md §4, for translation and
//! rotation alike (m, α, f for one; J, α_r, τ for the other):
//!
//! ```text
//! v½      = (1 − α·dt/2m)·v(n) + dt/(2m)·f(n)          (first kick)
//! x(n+1)  = x(n) + dt·v½                                (drift)
//! v(n+1)  = [v½ + dt/(2m)·f(n+1)] / (1 + α·dt/2m)       (second kick)
//! ```
//!
//! which is the scheme of MODEL.md §4 written in two halves. Velocity-
//! dependent forces at step n+1 (normal damping, the tangential spring
//! increment) use the predicted velocity v½, as LAMMPS and other velocity-
//! Verlet DEM codes do.

/// Per-grain constants of one time step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Coefficients {
    /// dt/(2M)
    pub half_dt_over_mass: f64,
    /// 1 − α_g·dt/(2M)
    pub drag_before: f64,
    /// 1 / (1 + α_g·dt/(2M))
    pub drag_after: f64,
    /// dt/(2J)
    pub half_dt_over_inertia: f64,
    /// 1 − α_g,r·dt/(2J)
    pub rot_drag_before: f64,
    /// 1 / (1 + α_g,r·dt/(2J))
    pub rot_drag_after: f64,
    /// α_g·dt and α_g,r·dt, for the energy drag dissipates in a step,
    /// α_g·|V½|²·dt + α_g,r·ω½²·dt.
    pub drag_dt: f64,
    pub rot_drag_dt: f64,
}

impl Coefficients {
    pub fn new(mass: f64, inertia: f64, drag: f64, rotational_drag: f64, dt: f64) -> Self {
        let ct = drag * dt / (2.0 * mass);
        let cr = rotational_drag * dt / (2.0 * inertia);
        Coefficients {
            half_dt_over_mass: dt / (2.0 * mass),
            drag_before: 1.0 - ct,
            drag_after: 1.0 / (1.0 + ct),
            half_dt_over_inertia: dt / (2.0 * inertia),
            rot_drag_before: 1.0 - cr,
            rot_drag_after: 1.0 / (1.0 + cr),
            drag_dt: drag * dt,
            rot_drag_dt: rotational_drag * dt,
        }
    }
}

/// The kicks' coefficients of every grain as separate arrays (structure
/// of arrays), so that the kick loops read them with contiguous vector
/// loads: from the array of [`Coefficients`] (64 bytes a
/// grain) the compiler gathers them with strided loads, which cost the
/// drag-free loop 1.6× the time of the loop with drag.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct KickArrays {
    /// dt/(2M)
    pub half_dt_over_mass: Vec<f64>,
    /// 1 − α_g·dt/(2M)
    pub drag_before: Vec<f64>,
    /// dt/(2J)
    pub half_dt_over_inertia: Vec<f64>,
    /// 1 − α_g,r·dt/(2J)
    pub rot_drag_before: Vec<f64>,
    /// 1 / (1 + α_g·dt/(2M)) and 1 / (1 + α_g,r·dt/(2J)), for the second kick
    pub drag_after: Vec<f64>,
    pub rot_drag_after: Vec<f64>,
    /// α_g·dt and α_g,r·dt (see [`Coefficients::drag_dt`])
    pub drag_dt: Vec<f64>,
    pub rot_drag_dt: Vec<f64>,
}

impl KickArrays {
    /// Reordered so that grain k's coefficients are those of old grain `order[k]`.
    pub(crate) fn permute(&mut self, order: &[u32], scratch: &mut Vec<f64>) {
        let KickArrays {
            half_dt_over_mass,
            drag_before,
            half_dt_over_inertia,
            rot_drag_before,
            drag_after,
            rot_drag_after,
            drag_dt,
            rot_drag_dt,
        } = self;
        for v in [
            half_dt_over_mass,
            drag_before,
            half_dt_over_inertia,
            rot_drag_before,
            drag_after,
            rot_drag_after,
            drag_dt,
            rot_drag_dt,
        ] {
            crate::model::grains::permute(v, order, scratch);
        }
    }

    pub fn new(coefficients: &[Coefficients]) -> Self {
        let field = |f: fn(&Coefficients) -> f64| coefficients.iter().map(f).collect();
        KickArrays {
            half_dt_over_mass: field(|c| c.half_dt_over_mass),
            drag_before: field(|c| c.drag_before),
            half_dt_over_inertia: field(|c| c.half_dt_over_inertia),
            rot_drag_before: field(|c| c.rot_drag_before),
            drag_after: field(|c| c.drag_after),
            rot_drag_after: field(|c| c.rot_drag_after),
            drag_dt: field(|c| c.drag_dt),
            rot_drag_dt: field(|c| c.rot_drag_dt),
        }
    }
}

/// First kick: v ← (1 − α·dt/2m)·v + dt/(2m)·f (plain Verlet when !DRAG).
#[inline(always)]
pub fn first_kick<const DRAG: bool>(v: f64, force: f64, half_dt_over_mass: f64, drag_before: f64) -> f64 {
    if DRAG {
        drag_before * v + half_dt_over_mass * force
    } else {
        v + half_dt_over_mass * force
    }
}

/// Second kick: v ← [v + dt/(2m)·f] / (1 + α·dt/2m) (plain Verlet when !DRAG).
#[inline(always)]
pub fn second_kick<const DRAG: bool>(v: f64, force: f64, half_dt_over_mass: f64, drag_after: f64) -> f64 {
    if DRAG {
        drag_after * (v + half_dt_over_mass * force)
    } else {
        v + half_dt_over_mass * force
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With no force the scheme maps v to v·(1 − c)/(1 + c), c = α·dt/2m:
    /// the (1,1) Padé approximant of exp(−α·dt/m), exact to O(dt³) per step.
    #[test]
    fn drag_only_decay_per_step_is_the_pade_factor() {
        let (m, alpha, dt) = (0.9, 1.0, 1e-3);
        let c = Coefficients::new(m, 1.0, alpha, 0.0, dt);
        let v = second_kick::<true>(
            first_kick::<true>(2.0, 0.0, c.half_dt_over_mass, c.drag_before),
            0.0,
            c.half_dt_over_mass,
            c.drag_after,
        );
        let k = alpha * dt / (2.0 * m);
        assert!((v - 2.0 * (1.0 - k) / (1.0 + k)).abs() < 1e-15);
        assert!((v / (2.0 * (-alpha * dt / m).exp()) - 1.0).abs() < 1e-9);
    }
}
