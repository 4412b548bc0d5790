//! The world and its step: state, step order and passes ([`world`]), the
//! pair and wall passes ([`forces`], [`batch`]), neighbour lists, the
//! spatial numbering, rest criteria, the world as recorded frames and back
//! ([`snapshot`]), and the state's checksum.

pub mod batch;
pub mod checksum;
pub mod forces;
pub mod neighbour;
pub mod numbering;
pub mod rest;
pub mod sleep;
pub mod snapshot;
pub mod world;
