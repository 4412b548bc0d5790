//! Numerical failure: a state that is no longer physics (MODEL.md §3: an
//! overlap at the law's limit; a non-finite value; kinetic energy beyond
//! what the scene can hold). The step reports it instead of carrying it on.

use std::fmt;

/// What went wrong.
#[derive(Clone, Debug, PartialEq)]
pub enum FailureKind {
    /// A position, velocity or force became NaN or infinite.
    NonFinite,
    /// An overlap reached the elastic law's limit.
    Overlap { overlap: f64, limit: f64, with: String },
    /// Kinetic energy grew beyond the energy the scene started with.
    EnergyBlowUp { kinetic: f64, bound: f64 },
}

/// A numerical failure at a given step.
#[derive(Clone, Debug, PartialEq)]
pub struct NumericalFailure {
    pub step: u64,
    pub time: f64,
    pub dt: f64,
    pub kind: FailureKind,
    /// Grains involved (indices).
    pub grains: Vec<u32>,
}

impl fmt::Display for NumericalFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let grains: Vec<String> = self.grains.iter().take(8).map(|g| g.to_string()).collect();
        let more = if self.grains.len() > 8 {
            format!(" and {} more", self.grains.len() - 8)
        } else {
            String::new()
        };
        write!(f, "numerical failure at step {} (t = {:.6}): ", self.step, self.time)?;
        match &self.kind {
            FailureKind::NonFinite => write!(f, "a non-finite position, velocity or force")?,
            FailureKind::Overlap { overlap, limit, with } => {
                write!(f, "overlap {overlap:.4e} reached the law's limit {limit:.4e} ({with})")?
            }
            FailureKind::EnergyBlowUp { kinetic, bound } => write!(
                f,
                "kinetic energy {kinetic:.4e} exceeds the bound {bound:.4e} set by the scene's initial energy"
            )?,
        }
        write!(
            f,
            "; grains involved: {}{more}. Likely cause: the time step dt = {:.3e} is too large for the stiffest contact; lower integration.dt or raise integration.steps_per_period",
            grains.join(", "),
            self.dt
        )?;
        if matches!(self.kind, FailureKind::Overlap { .. }) {
            write!(
                f,
                ". If the time step chosen came with a warning that the law is soft for this load, the law is the cause, not the step: stiffen it or lower the load"
            )?;
        }
        Ok(())
    }
}

impl std::error::Error for NumericalFailure {}
