//! What a scene records and how it runs: the recorder's phases, the
//! optional CSV output, the thread count (no effect on results).

use serde::{Deserialize, Serialize};

/// What the HDF5 recording holds and how it is written.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RecordSettings {
    /// Write the recording (`<output>.h5` and its XDMF sidecars).
    pub enabled: bool,
    /// Longest wall time before a recorded frame is flushed to disk
    /// (seconds): what a killed run can lose.
    pub flush_seconds: f64,
    /// gzip level 0–9 (with shuffle) of the integer datasets (contact pairs,
    /// flags); 0 stores everything uncompressed.
    pub compression: u8,
    /// Compress the floating-point datasets too: 10–30 % smaller files, at
    /// the writer's CPU cost (see README, "Recording").
    pub compress_floats: bool,
    pub preparation: PhaseRecordSettings<PreparationDefaults>,
    pub collapse: PhaseRecordSettings<CollapseDefaults>,
}

impl Default for RecordSettings {
    fn default() -> Self {
        RecordSettings {
            enabled: true,
            flush_seconds: 5.0,
            compression: 1,
            compress_floats: false,
            preparation: PhaseRecordSettings::default(),
            collapse: PhaseRecordSettings::default(),
        }
    }
}

impl RecordSettings {
    /// What `phase` records.
    pub fn phase(&self, collapse: bool) -> PhaseRecord {
        if collapse {
            self.collapse.record()
        } else {
            self.preparation.record()
        }
    }
}

/// What one phase records: a frame at t = 0, every `interval` of phase
/// time, and at the phase's end; its contacts when `contacts`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseRecord {
    pub interval: f64,
    pub contacts: bool,
}

/// `[record.preparation]` and `[record.collapse]`: one table, two defaults
/// ([`RecordDefaults`]). The preparation records a frame every unit of time
/// without contacts (the prepared state is always stored whole, as the
/// `prepared` checkpoint); the collapse a frame every 0.1 with its contacts.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default, bound = "")]
pub struct PhaseRecordSettings<P: RecordDefaults> {
    /// Time between frames (time); 0 records only the first and last.
    pub interval: f64,
    /// Record every contact (pairs, forces, overlaps, springs) in each frame.
    pub contacts: bool,
    #[serde(skip)]
    phase: std::marker::PhantomData<P>,
}

/// The defaults of one phase's `[record.…]` table.
pub trait RecordDefaults: Clone + std::fmt::Debug + PartialEq {
    const INTERVAL: f64;
    const CONTACTS: bool;
}

/// `[record.preparation]`'s defaults: a frame every unit of time, no contacts.
#[derive(Clone, Debug, PartialEq)]
pub struct PreparationDefaults;
impl RecordDefaults for PreparationDefaults {
    const INTERVAL: f64 = 1.0;
    const CONTACTS: bool = false;
}

/// `[record.collapse]`'s defaults: a frame every 0.1, contacts included.
#[derive(Clone, Debug, PartialEq)]
pub struct CollapseDefaults;
impl RecordDefaults for CollapseDefaults {
    const INTERVAL: f64 = 0.1;
    const CONTACTS: bool = true;
}

impl<P: RecordDefaults> Default for PhaseRecordSettings<P> {
    fn default() -> Self {
        PhaseRecordSettings {
            interval: P::INTERVAL,
            contacts: P::CONTACTS,
            phase: std::marker::PhantomData,
        }
    }
}

impl<P: RecordDefaults> PhaseRecordSettings<P> {
    fn record(&self) -> PhaseRecord {
        PhaseRecord {
            interval: self.interval,
            contacts: self.contacts,
        }
    }
}

/// Other files a run writes.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSettings {
    /// Also write the final state of every disc as CSV (and a summary TOML).
    pub final_csv: bool,
}

/// How a run executes (no effect on results).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields, default)]
pub struct RunSettings {
    /// Worker threads; 0 uses every core.
    pub threads: usize,
}
