//! The layout of recorded runs. The writer (used by `sim`) and the typed
//! reader (used by `analyze`) will both live here so that they cannot
//! drift; until the recorder lands, `sim` writes a final-state CSV whose
//! columns are named here.

/// Columns of the final-state CSV written by `sim run`, in order, with units.
pub const FINAL_STATE_COLUMNS: [(&str, &str); 9] = [
    ("disc", "index"),
    ("grain", "index"),
    ("x", "length"),
    ("y", "length"),
    ("radius", "length"),
    ("vx", "length/time"),
    ("vy", "length/time"),
    ("theta", "radian"),
    ("omega", "1/time"),
];
