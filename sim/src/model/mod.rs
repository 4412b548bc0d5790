//! The physics of MODEL.md, independent of how a run is driven: the contact
//! model and its sub-models, grains, walls, the integrator, the time-step
//! choice, what a numerical failure reports, and the scene's random draws.
//! Imports nothing else of the crate.

pub mod contact;
pub mod failure;
pub mod grains;
pub mod integrator;
pub mod rng;
pub mod timestep;
pub mod walls;
