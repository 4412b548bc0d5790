//! `sim`: a two-dimensional discrete-element engine for the collapse of
//! granular columns of discs and rods (see `MODEL.md` of the project for
//! the physics, and `docs/ARCHITECTURE.md` for where things live).
//!
//! Layers, imports running one way (`run → engine → {model, par}`):
//! - [`model`]: the physics — contact model and its sub-models, grains,
//!   walls, integrator, time step, failures;
//! - [`par`]: the thread team and the shares of a pass;
//! - [`engine`]: the world, its step and passes, neighbour lists,
//!   numbering, rest, snapshots;
//! - [`run`]: scenes, the column run, placement, recording, sweeps.

pub mod engine;
pub mod model;
pub mod par;
pub mod run;

pub use engine::world::{World, WorldSettings};
pub use model::failure::NumericalFailure;
pub use model::grains::GrainSpec;
