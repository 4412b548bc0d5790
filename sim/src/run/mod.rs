//! What a user runs: the scene file, the column run (prepare, remove the
//! walls, collapse to rest), placement, the recorder and other outputs,
//! sweeps, the build's provenance, and single impacts for verification.

pub mod column;
pub mod impact;
pub mod origin;
pub mod output;
pub mod placement;
pub mod recorder;
pub mod scene;
pub mod sweep;
