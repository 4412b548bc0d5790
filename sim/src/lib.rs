//! `sim`: a two-dimensional discrete-element engine for the collapse of
//! granular columns of discs and rods (see `MODEL.md` of the project for
//! the physics each module implements).

pub mod alloc;
pub mod batch;
pub mod checksum;
pub mod model;
/// The contact model and the elastic laws, by their short paths.
pub use model::contact;
pub use model::contact::law;
pub mod failure;
pub mod forces;
pub mod grains;
pub mod impact;
pub mod integrator;
pub mod neighbour;
pub mod numbering;
pub mod origin;

pub mod par;
pub mod team;

pub mod rng;

pub mod walls;
pub mod world;

pub use failure::NumericalFailure;
pub use grains::GrainSpec;
pub use world::{World, WorldSettings};
pub mod column;
pub mod output;
pub mod placement;
pub mod recorder;
pub mod rest;
pub mod scene;
pub mod snapshot;
pub mod sweep;
pub mod timestep;
