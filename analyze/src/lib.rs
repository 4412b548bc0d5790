//! The analyzer of recorded runs: the study's measurements (runout, final
//! height, robust fronts), the energy budget, tables (text, CSV, JSON) and
//! figures. It reads files only through the `schemas` reader.

pub mod energy;
pub mod fit;
pub mod plot;
pub mod profile;
pub mod snapshot;
pub mod summary;
pub mod table;

/// Mean disc diameter of the study (L), the unit of the default bin width
/// and gap of the robust front.
pub const MEAN_DIAMETER: f64 = 0.6;
