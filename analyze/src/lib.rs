//! The analyzer of recorded runs: the study's measurements (runout, final
//! height, robust fronts), the energy budget, tables (text, CSV, JSON) and
//! figures. It reads files only through the `schemas` reader.

pub mod detachment;
pub mod energy;
pub mod failure;
pub mod fields;
pub mod fit;
pub mod motion;
pub mod orientation;
pub mod plot;
pub mod profile;
pub mod report;
pub mod reproduce;
pub mod snapshot;
pub mod summary;
pub mod table;

/// The scene a run was recorded with (`/parameters/scene`), parsed by the
/// engine's own scene reader, so that every default is the engine's.
pub fn scene_of(rec: &schemas::Recording) -> anyhow::Result<sim::run::scene::Scene> {
    let origin = format!("{} (recorded scene)", rec.path().display());
    sim::run::scene::Scene::parse(&rec.provenance.scene_toml, &origin, &[])
        .map_err(|e| anyhow::anyhow!("the recorded scene cannot be read: {e}"))
}
