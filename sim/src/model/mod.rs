//! The physics of MODEL.md, independent of how a run is driven: the contact
//! model and its sub-models.

pub mod contact;
