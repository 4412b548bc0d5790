//! The typed reader: opens a recording, checks its schema version and
//! layout, and returns frames one at a time (memory of one frame, not the
//! run). Every failure names the file, the dataset, and where it matters the
//! scene setting that records it.

use std::path::{Path, PathBuf};

use hdf5::types::VarLenUnicode;
use hdf5::{Dataset, File, H5Type, Location};
use ndarray::s;

use crate::frame::{
    Contacts, Frame, Observables, Origin, Provenance, RunSummary, StaticData, Status, WallContacts, WallInfo,
};
use crate::layout;
use crate::xdmf::{FrameIndex, SidecarInfo};

#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("{path}: cannot open as a recording: {message}")]
    Open { path: String, message: String },
    #[error(
        "{path}: schema version {found}, this program reads version {expected} (re-record it, or use the program version that wrote it: {writer})"
    )]
    Version {
        path: String,
        found: u32,
        expected: u32,
        writer: String,
    },
    #[error("{path}: dataset {dataset} is missing ({hint})")]
    Missing {
        path: String,
        dataset: String,
        hint: String,
    },
    #[error("{path}: dataset {dataset} is truncated: {found} entries where {expected} are needed")]
    Truncated {
        path: String,
        dataset: String,
        expected: usize,
        found: usize,
    },
    #[error(
        "{path}: {what} not recorded in frame {frame} (t = {time}); set {setting} = true in the scene to record it"
    )]
    NotRecorded {
        path: String,
        what: String,
        frame: usize,
        time: f64,
        setting: String,
    },
    #[error("{path}: frame {frame} does not exist (the file has {frames} frames)")]
    NoFrame { path: String, frame: usize, frames: usize },
    #[error("{path}: {message}")]
    Invalid { path: String, message: String },
}

type Result<T> = std::result::Result<T, ReadError>;

/// An open recording.
pub struct Recording {
    path: PathBuf,
    file: File,
    pub statics: StaticData,
    pub provenance: Provenance,
    pub status: Status,
    pub summary: RunSummary,
    /// Per frame: step, time (origin at wall removal once the preparation
    /// ended, see [`Recording::time_origin`]) and phase code.
    pub steps: Vec<u64>,
    pub times: Vec<f64>,
    pub phases: Vec<u8>,
    /// "wall removal", or "preparation start" in a run stopped during preparation.
    pub time_origin: String,
    contacts_index: RaggedIndex,
    wall_contacts_index: RaggedIndex,
}

struct RaggedIndex {
    first: Vec<u64>,
    count: Vec<u64>,
    recorded: Vec<u8>,
    rows: usize,
}

fn attr_str(loc: &Location, name: &str) -> Option<String> {
    let a = loc.attr(name).ok()?;
    let v: VarLenUnicode = a.read_scalar().ok()?;
    Some(v.as_str().to_string())
}

fn attr<T: H5Type>(loc: &Location, name: &str) -> Option<T> {
    loc.attr(name).ok()?.read_scalar().ok()
}

/// Why HDF5 could not open a file, in the reader's words: a lock held by
/// another process (a `sim` still writing it) is not damage; a file shorter
/// than its superblock says was cut short; one without the signature is not
/// HDF5 at all.
fn open_failure(hdf5_message: &str) -> String {
    let number_after = |key: &str| -> Option<u64> {
        let rest = &hdf5_message[hdf5_message.find(key)? + key.len()..];
        let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
        digits.parse().ok()
    };
    if hdf5_message.contains("unable to lock file") {
        "being written by another process (sim still running?); wait for it, or read it live with \
         HDF5_USE_FILE_LOCKING=FALSE"
            .into()
    } else if hdf5_message.contains("file signature not found") {
        format!("not an HDF5 file (no HDF5 signature): {hdf5_message}")
    } else if let (true, Some(size), Some(expected)) = (
        hdf5_message.contains("truncated file"),
        number_after("eof = "),
        number_after("stored_eof = "),
    ) {
        format!(
            "truncated: {size} bytes of the {expected} it should hold (an incomplete copy or download?): \
             {hdf5_message}"
        )
    } else {
        format!("not a readable HDF5 file (truncated or damaged?): {hdf5_message}")
    }
}

impl Recording {
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn err_missing(&self, dataset: &str, hint: &str) -> ReadError {
        ReadError::Missing {
            path: self.path.display().to_string(),
            dataset: dataset.to_string(),
            hint: hint.to_string(),
        }
    }

    /// Whether the file holds energy observable `name`: all do but
    /// [`layout::OPTIONAL_ENERGIES`], which files written before them lack
    /// (read as zero).
    fn has_energy(&self, name: &str) -> bool {
        !layout::OPTIONAL_ENERGIES.contains(&name)
            || self.file.link_exists(&format!("{}/{name}/value", layout::OBSERVABLES))
    }

    /// Whether the file holds count observable `name` of
    /// [`layout::SLEEP_COUNTS`] (files before sleeping grains do not).
    fn has_count(&self, name: &str) -> bool {
        self.file.link_exists(&format!("{}/{name}/value", layout::OBSERVABLES))
    }

    fn dataset(&self, name: &str) -> Result<Dataset> {
        self.file
            .dataset(name)
            .map_err(|_| self.err_missing(name, "the file is damaged or was not written by sim"))
    }

    fn read_all<T: H5Type>(&self, name: &str, expected: Option<usize>) -> Result<Vec<T>> {
        let ds = self.dataset(name)?;
        let v: Vec<T> = ds.read_raw().map_err(|e| self.invalid(format!("{name}: {e}")))?;
        if let Some(n) = expected
            && v.len() < n
        {
            return Err(ReadError::Truncated {
                path: self.path.display().to_string(),
                dataset: name.to_string(),
                expected: n,
                found: v.len(),
            });
        }
        Ok(v)
    }

    /// An HDF5 error with its dataset, and the repair when one is known.
    fn invalid(&self, mut message: String) -> ReadError {
        if message.contains("addr overflow") {
            // Data written past the end-of-allocation mark the superblock
            // holds: a run killed inside a flush (HDF5 writes the superblock last).
            message.push_str(&format!(
                " — the run was killed during a flush; `h5clear --increment=0 {}` (Debian's hdf5-tools) \
                 moves the file's end-of-allocation mark to its end, after which the frames flushed before read back",
                self.path.display()
            ));
        }
        ReadError::Invalid {
            path: self.path.display().to_string(),
            message,
        }
    }

    /// Opens `path`, checks the schema version and reads the static data
    /// and the frame index.
    pub fn open(path: &Path) -> Result<Recording> {
        let shown = path.display().to_string();
        if !path.exists() {
            return Err(ReadError::Open {
                path: shown,
                message: "no such file".into(),
            });
        }
        let file = File::open(path).map_err(|e| ReadError::Open {
            path: shown.clone(),
            message: open_failure(&e.to_string()),
        })?;
        let Some(version) = attr::<u32>(&file, "schema_version") else {
            return Err(ReadError::Open {
                path: shown,
                message: "no schema_version attribute: not a file written by sim".into(),
            });
        };
        let writer = file
            .group(layout::RUN)
            .ok()
            .and_then(|r| attr_str(&r, "program_version"))
            .unwrap_or_else(|| "unknown".into());
        if version != layout::SCHEMA_VERSION {
            return Err(ReadError::Version {
                path: shown,
                found: version,
                expected: layout::SCHEMA_VERSION,
                writer,
            });
        }
        let mut rec = Recording {
            path: path.to_path_buf(),
            file,
            statics: StaticData {
                discs_per_grain: 1,
                radius: vec![],
                disc_mass: vec![],
                grain: vec![],
                body_offset: vec![],
                grain_mass: vec![],
                grain_inertia: vec![],
                walls: vec![],
            },
            provenance: Provenance::default(),
            status: Status::Running,
            summary: RunSummary::default(),
            steps: vec![],
            times: vec![],
            phases: vec![],
            time_origin: String::new(),
            contacts_index: RaggedIndex {
                first: vec![],
                count: vec![],
                recorded: vec![],
                rows: 0,
            },
            wall_contacts_index: RaggedIndex {
                first: vec![],
                count: vec![],
                recorded: vec![],
                rows: 0,
            },
        };
        rec.read_header()?;
        Ok(rec)
    }

    fn read_header(&mut self) -> Result<()> {
        let d = layout::DISCS;
        let g = layout::GRAINS;
        let params = self
            .file
            .group(layout::PARAMETERS)
            .map_err(|_| self.err_missing(layout::PARAMETERS, "not a file written by sim"))?;
        let n = attr::<u64>(&params, "discs").unwrap_or(0) as usize;
        let grains = attr::<u64>(&params, "grains").unwrap_or(0) as usize;
        let nl = attr::<u64>(&params, "discs_per_grain").unwrap_or(1) as u32;
        let radius = self.read_all::<f64>(&format!("{d}/radius"), Some(n))?;
        let disc_mass = self.read_all::<f64>(&format!("{d}/mass"), Some(n))?;
        let grain = self.read_all::<u32>(&format!("{d}/grain"), Some(n))?;
        let body_offset = self.read_all::<f64>(&format!("{d}/body_offset"), Some(n))?;
        let grain_mass = self.read_all::<f64>(&format!("{g}/mass"), Some(grains))?;
        let grain_inertia = self.read_all::<f64>(&format!("{g}/inertia"), Some(grains))?;
        let wall_names = self.read_all::<VarLenUnicode>(&format!("{}/walls/name", layout::PARAMETERS), None)?;
        let normals = self.read_all::<f64>(&format!("{}/walls/normal", layout::PARAMETERS), None)?;
        let offsets = self.read_all::<f64>(&format!("{}/walls/offset", layout::PARAMETERS), None)?;
        let walls = wall_names
            .iter()
            .enumerate()
            .map(|(k, name)| WallInfo {
                name: name.as_str().to_string(),
                normal: [
                    normals.get(2 * k).copied().unwrap_or(f64::NAN),
                    normals.get(2 * k + 1).copied().unwrap_or(f64::NAN),
                ],
                offset: offsets.get(k).copied().unwrap_or(f64::NAN),
            })
            .collect();
        self.statics = StaticData {
            discs_per_grain: nl,
            radius,
            disc_mass,
            grain,
            body_offset,
            grain_mass,
            grain_inertia,
            walls,
        };
        let scene: VarLenUnicode = self
            .dataset(&format!("{}/scene", layout::PARAMETERS))?
            .read_scalar()
            .map_err(|e| self.invalid(format!("parameters/scene: {e}")))?;
        let run = self
            .file
            .group(layout::RUN)
            .map_err(|_| self.err_missing(layout::RUN, "not a file written by sim"))?;
        let prepared_from = attr_str(&run, "prepared_from").filter(|s| !s.is_empty());
        self.provenance = Provenance {
            scene_toml: scene.as_str().to_string(),
            scene_name: attr_str(&params, "scene_name").unwrap_or_default(),
            seed: attr::<u64>(&params, "seed").unwrap_or(0),
            program: attr_str(&run, "program").unwrap_or_default(),
            program_version: attr_str(&run, "program_version").unwrap_or_default(),
            created: attr_str(&run, "created").unwrap_or_default(),
            law: attr_str(&params, "law").unwrap_or_default(),
            half_width: attr::<f64>(&params, "half_width").unwrap_or(f64::NAN),
            dt: attr::<f64>(&params, "dt").unwrap_or(f64::NAN),
            placement_height: attr::<f64>(&params, "placement_height").unwrap_or(f64::NAN),
            prepared_from,
            origin: Origin {
                commit: attr_str(&run, "engine_commit").unwrap_or_default(),
                tree: attr_str(&run, "engine_tree").unwrap_or_default(),
                profile: attr_str(&run, "build_profile").unwrap_or_default(),
                vector_path: attr_str(&run, "vector_path").unwrap_or_default(),
                target_features: attr_str(&run, "target_features").unwrap_or_default(),
                host_cpu: attr_str(&run, "host_cpu").unwrap_or_default(),
                threads: attr::<u64>(&run, "threads").unwrap_or(0),
                command_line: attr_str(&run, "command_line").unwrap_or_default(),
            },
        };
        self.status = Status::parse(&attr_str(&run, "status").unwrap_or_else(|| "running".into()));
        self.summary = RunSummary {
            initial_height: attr(&run, "initial_height"),
            aspect_ratio: attr(&run, "aspect_ratio"),
            preparation_stop: attr_str(&run, "preparation_stop"),
            collapse_stop: attr_str(&run, "collapse_stop"),
            runout: attr(&run, "runout"),
            final_height: attr(&run, "final_height"),
            wall_seconds: attr(&run, "wall_seconds"),
        };
        let flushed = attr::<u64>(&run, "frames").unwrap_or(0) as usize;

        // The frame index: complete frames are those every series holds.
        let mut series: Vec<String> = vec![
            layout::STEP.to_string(),
            layout::TIME.to_string(),
            format!("{d}/position/value"),
            format!("{d}/velocity/value"),
            format!("{}/phase/value", layout::OBSERVABLES),
            format!("{}/walls_active/value", layout::OBSERVABLES),
            format!("{}/contact_count/value", layout::OBSERVABLES),
        ];
        series.extend(
            layout::GRAIN_SERIES
                .iter()
                .map(|(name, _, _)| format!("{g}/{name}/value")),
        );
        series.extend(
            layout::ENERGY_OBSERVABLES
                .iter()
                .filter(|(name, _)| self.has_energy(name))
                .map(|(name, _)| format!("{}/{name}/value", layout::OBSERVABLES)),
        );
        for group in [layout::CONTACTS, layout::WALL_CONTACTS] {
            for name in ["first", "count", "recorded"] {
                series.push(format!("{group}/{name}/value"));
            }
        }
        let mut frames = usize::MAX;
        for name in &series {
            let len = self.dataset(name)?.shape().first().copied().unwrap_or(0);
            if len < flushed {
                return Err(ReadError::Truncated {
                    path: self.path.display().to_string(),
                    dataset: name.clone(),
                    expected: flushed,
                    found: len,
                });
            }
            frames = frames.min(len);
        }
        fn cut<T>(mut v: Vec<T>, frames: usize) -> Vec<T> {
            v.truncate(frames);
            v
        }
        self.steps = cut(self.read_all::<u64>(layout::STEP, None)?, frames);
        self.times = cut(self.read_all::<f64>(layout::TIME, None)?, frames);
        self.phases = cut(
            self.read_all::<u8>(&format!("{}/phase/value", layout::OBSERVABLES), None)?,
            frames,
        );
        let time = self.dataset(layout::TIME)?;
        self.time_origin = attr_str(&time, "origin").unwrap_or_default();
        for (group, wall) in [(layout::CONTACTS, false), (layout::WALL_CONTACTS, true)] {
            let index = RaggedIndex {
                first: cut(self.read_all::<u64>(&format!("{group}/first/value"), None)?, frames),
                count: cut(self.read_all::<u64>(&format!("{group}/count/value"), None)?, frames),
                recorded: cut(self.read_all::<u8>(&format!("{group}/recorded/value"), None)?, frames),
                rows: self
                    .dataset(&format!("{group}/sliding"))?
                    .shape()
                    .first()
                    .copied()
                    .unwrap_or(0),
            };
            if wall {
                self.wall_contacts_index = index;
            } else {
                self.contacts_index = index;
            }
        }
        // A killed run may have indexed contact rows it did not write: its
        // complete frames end before the first such frame.
        let complete = [&self.contacts_index, &self.wall_contacts_index]
            .iter()
            .map(|ix| {
                (0..ix.first.len())
                    .find(|&k| (ix.first[k] + ix.count[k]) as usize > ix.rows)
                    .unwrap_or(ix.first.len())
            })
            .min()
            .unwrap_or(0);
        // Steps never decrease; a row of a run killed inside a flush can be
        // indexed but unwritten (the fill value, 0): frames end before it.
        let ordered = (1..self.steps.len())
            .find(|&k| self.steps[k] < self.steps[k - 1])
            .unwrap_or(self.steps.len());
        for (found, dataset) in [
            (complete, format!("{}/pair", layout::CONTACTS)),
            (ordered, layout::STEP.to_string()),
        ] {
            if found < flushed {
                return Err(ReadError::Truncated {
                    path: self.path.display().to_string(),
                    dataset,
                    expected: flushed,
                    found,
                });
            }
        }
        let complete = complete.min(ordered);
        self.times.truncate(complete);
        self.steps.truncate(complete);
        self.phases.truncate(complete);
        for ix in [&mut self.contacts_index, &mut self.wall_contacts_index] {
            ix.first.truncate(complete);
            ix.count.truncate(complete);
            ix.recorded.truncate(complete);
        }
        Ok(())
    }

    /// Frames in the file.
    pub fn frames(&self) -> usize {
        self.times.len()
    }

    fn check_frame(&self, k: usize) -> Result<()> {
        if k >= self.frames() {
            return Err(ReadError::NoFrame {
                path: self.path.display().to_string(),
                frame: k,
                frames: self.frames(),
            });
        }
        Ok(())
    }

    /// Row `k` of a time series of `width` values per frame.
    fn row<T: H5Type + Clone>(&self, name: &str, k: usize, width: usize) -> Result<Vec<T>> {
        let ds = self.dataset(name)?;
        let shape = ds.shape();
        // Freshly read arrays are in standard layout: their buffers are the rows.
        let values: Vec<T> = match shape.len() {
            1 => ds.read_slice_1d::<T, _>(s![k..k + 1]).map(|a| a.to_vec()),
            2 => ds
                .read_slice_2d::<T, _>(s![k..k + 1, ..])
                .map(|a| a.into_raw_vec_and_offset().0),
            3 => ds
                .read_slice::<T, _, ndarray::Ix3>(s![k..k + 1, .., ..])
                .map(|a| a.into_raw_vec_and_offset().0),
            _ => return Err(self.invalid(format!("{name} has rank {}", shape.len()))),
        }
        .map_err(|e| self.invalid(format!("{name}, frame {k}: {e}")))?;
        if values.len() != width {
            return Err(ReadError::Truncated {
                path: self.path.display().to_string(),
                dataset: name.to_string(),
                expected: width,
                found: values.len(),
            });
        }
        Ok(values)
    }

    /// Rows `first..first+count` of a flat dataset.
    fn rows<T: H5Type + Clone>(
        &self,
        name: &str,
        first: usize,
        count: usize,
        width: usize,
        total: usize,
    ) -> Result<Vec<T>> {
        if first + count > total {
            return Err(ReadError::Truncated {
                path: self.path.display().to_string(),
                dataset: name.to_string(),
                expected: first + count,
                found: total,
            });
        }
        if count == 0 {
            return Ok(Vec::new());
        }
        let ds = self.dataset(name)?;
        let v: Vec<T> = if width == 1 {
            ds.read_slice_1d::<T, _>(s![first..first + count]).map(|a| a.to_vec())
        } else {
            ds.read_slice_2d::<T, _>(s![first..first + count, ..])
                .map(|a| a.into_raw_vec_and_offset().0)
        }
        .map_err(|e| self.invalid(format!("{name}: {e}")))?;
        Ok(v)
    }

    /// Frame `k` of one per-disc series (`"position"` or `"velocity"`: 2N
    /// values, interleaved), without reading the rest of the frame.
    pub fn disc_values(&self, element: &str, k: usize) -> Result<Vec<f64>> {
        self.check_frame(k)?;
        let n = self.statics.discs();
        self.row(&format!("{}/{element}/value", layout::DISCS), k, 2 * n)
    }

    /// Frame `k` of one per-grain series of [`layout::GRAIN_SERIES`]
    /// (`"orientation"`: G values; `"position"`: 2G, interleaved).
    pub fn grain_values(&self, element: &str, k: usize) -> Result<Vec<f64>> {
        self.check_frame(k)?;
        let comps = layout::GRAIN_SERIES
            .iter()
            .find(|s| s.0 == element)
            .map(|s| s.1)
            .ok_or_else(|| self.err_missing(&format!("{}/{element}", layout::GRAINS), "no such per-grain series"))?;
        self.row(
            &format!("{}/{element}/value", layout::GRAINS),
            k,
            comps * self.statics.grains(),
        )
    }

    /// Which walls exert force in frame `k` (one flag per wall of
    /// [`StaticData::walls`]).
    pub fn walls_active(&self, k: usize) -> Result<Vec<u8>> {
        self.check_frame(k)?;
        let nw = self.statics.walls.len();
        self.row(&format!("{}/walls_active/value", layout::OBSERVABLES), k, nw)
    }

    /// Whether frame `k` holds its wall contacts.
    pub fn has_wall_contacts(&self, k: usize) -> bool {
        self.wall_contacts_index.recorded.get(k) == Some(&1)
    }

    /// Whether frame `k` holds its contacts.
    pub fn has_contacts(&self, k: usize) -> bool {
        self.contacts_index.recorded.get(k) == Some(&1)
    }

    /// Frame `k`; contacts read only when `with_contacts` (None where not recorded).
    pub fn frame(&self, k: usize, with_contacts: bool) -> Result<Frame> {
        self.check_frame(k)?;
        let (n, g) = (self.statics.discs(), self.statics.grains());
        let d = layout::DISCS;
        let gr = layout::GRAINS;
        let gs = |name: &str, comps: usize| self.row::<f64>(&format!("{gr}/{name}/value"), k, g * comps);
        let mut energies = [0.0; crate::frame::ENERGIES];
        for (e, (name, _)) in energies.iter_mut().zip(layout::ENERGY_OBSERVABLES) {
            if self.has_energy(name) {
                *e = self.row::<f64>(&format!("{}/{name}/value", layout::OBSERVABLES), k, 1)?[0];
            }
        }
        let contacts = self.row::<u64>(&format!("{}/contact_count/value", layout::OBSERVABLES), k, 1)?[0];
        let mut observables = Observables::from_energies(energies, contacts);
        let mut counts = [0; 2];
        for (c, name) in counts.iter_mut().zip(layout::SLEEP_COUNTS) {
            if self.has_count(name) {
                *c = self.row::<u64>(&format!("{}/{name}/value", layout::OBSERVABLES), k, 1)?[0];
            }
        }
        [observables.sleeping, observables.wake_events] = counts;
        Ok(Frame {
            step: self.steps[k],
            time: self.times[k],
            phase: self.phases[k],
            disc_position: self.row(&format!("{d}/position/value"), k, 2 * n)?,
            disc_velocity: self.row(&format!("{d}/velocity/value"), k, 2 * n)?,
            grain_position: gs("position", 2)?,
            grain_velocity: gs("velocity", 2)?,
            grain_orientation: gs("orientation", 1)?,
            grain_angular_velocity: gs("angular_velocity", 1)?,
            grain_force: gs("force", 2)?,
            grain_torque: gs("torque", 1)?,
            walls_active: self.walls_active(k)?,
            observables,
            contacts: if with_contacts && self.has_contacts(k) {
                Some(self.contacts(k)?)
            } else {
                None
            },
            wall_contacts: if with_contacts && self.has_wall_contacts(k) {
                Some(self.wall_contacts(k)?)
            } else {
                None
            },
        })
    }

    fn not_recorded(&self, what: &str, k: usize) -> ReadError {
        let phase = crate::frame::Phase::from_code(self.phases[k]).map_or("collapse", |p| p.name());
        ReadError::NotRecorded {
            path: self.path.display().to_string(),
            what: what.to_string(),
            frame: k,
            time: self.times[k],
            setting: layout::RECORD_CONTACTS_SETTING.replace("<phase>", phase),
        }
    }

    /// Rows (first, count, total) of frame `k` in a ragged contact layout.
    fn ragged(&self, ix: &RaggedIndex, what: &str, k: usize) -> Result<(usize, usize, usize)> {
        self.check_frame(k)?;
        if ix.recorded[k] != 1 {
            return Err(self.not_recorded(what, k));
        }
        Ok((ix.first[k] as usize, ix.count[k] as usize, ix.rows))
    }

    /// The disc pairs (i < j) in contact in frame `k`, without their forces.
    pub fn contact_pairs(&self, k: usize) -> Result<Vec<[u32; 2]>> {
        let (first, count, total) = self.ragged(&self.contacts_index, "contacts", k)?;
        let flat: Vec<u32> = self.rows(&format!("{}/pair", layout::CONTACTS), first, count, 2, total)?;
        Ok(flat.chunks_exact(2).map(|p| [p[0], p[1]]).collect())
    }

    /// The discs touching a wall in frame `k`, without their forces.
    pub fn wall_contact_discs(&self, k: usize) -> Result<Vec<u32>> {
        let (first, count, total) = self.ragged(&self.wall_contacts_index, "wall contacts", k)?;
        self.rows(&format!("{}/disc", layout::WALL_CONTACTS), first, count, 1, total)
    }

    /// The disc–disc contacts of frame `k`.
    pub fn contacts(&self, k: usize) -> Result<Contacts> {
        let (first, count, total) = self.ragged(&self.contacts_index, "contacts", k)?;
        let c = layout::CONTACTS;
        let f = |name: &str| self.rows::<f64>(&format!("{c}/{name}"), first, count, 1, total);
        Ok(Contacts {
            pair: self.contact_pairs(k)?,
            normal_force: f("normal_force")?,
            tangential_force: f("tangential_force")?,
            overlap: f("overlap")?,
            tangential_spring: f("tangential_spring")?,
            sliding: self.rows(&format!("{c}/sliding"), first, count, 1, total)?,
            rolling_torque: self.optional_rows(c, layout::ROLLING_TORQUE.0, (first, count, total))?,
            rolling_spring: self.optional_rows(c, layout::ROLLING_SPRING.0, (first, count, total))?,
        })
    }

    /// The rows `first..first + count` of the optional per-contact dataset
    /// `field` of contact group `group` ([`layout::ROLLING_TORQUE`],
    /// [`layout::ROLLING_SPRING`]), or none in a run without it.
    fn optional_rows(
        &self,
        group: &str,
        field: &str,
        (first, count, total): (usize, usize, usize),
    ) -> Result<Vec<f64>> {
        let name = format!("{group}/{field}");
        if self.file.link_exists(&name) {
            self.rows::<f64>(&name, first, count, 1, total)
        } else {
            Ok(Vec::new())
        }
    }

    /// The disc–wall contacts of frame `k`.
    pub fn wall_contacts(&self, k: usize) -> Result<WallContacts> {
        let (first, count, total) = self.ragged(&self.wall_contacts_index, "wall contacts", k)?;
        let c = layout::WALL_CONTACTS;
        let f = |name: &str| self.rows::<f64>(&format!("{c}/{name}"), first, count, 1, total);
        Ok(WallContacts {
            disc: self.wall_contact_discs(k)?,
            wall: self.rows(&format!("{c}/wall"), first, count, 1, total)?,
            normal_force: f("normal_force")?,
            tangential_force: f("tangential_force")?,
            overlap: f("overlap")?,
            tangential_spring: f("tangential_spring")?,
            sliding: self.rows(&format!("{c}/sliding"), first, count, 1, total)?,
            rolling_torque: self.optional_rows(c, layout::ROLLING_TORQUE.0, (first, count, total))?,
            rolling_spring: self.optional_rows(c, layout::ROLLING_SPRING.0, (first, count, total))?,
        })
    }

    /// The observables of every frame.
    pub fn observables(&self) -> Result<Vec<Observables>> {
        let f = self.frames();
        let mut columns = Vec::new();
        for (name, _) in layout::ENERGY_OBSERVABLES {
            columns.push(if self.has_energy(name) {
                self.read_all::<f64>(&format!("{}/{name}/value", layout::OBSERVABLES), Some(f))?
            } else {
                vec![0.0; f]
            });
        }
        let counts = self.read_all::<u64>(&format!("{}/contact_count/value", layout::OBSERVABLES), Some(f))?;
        let mut sleep = Vec::new();
        for name in layout::SLEEP_COUNTS {
            sleep.push(if self.has_count(name) {
                self.read_all::<u64>(&format!("{}/{name}/value", layout::OBSERVABLES), Some(f))?
            } else {
                vec![0; f]
            });
        }
        Ok((0..f)
            .map(|k| {
                let mut e = [0.0; crate::frame::ENERGIES];
                for (v, c) in e.iter_mut().zip(&columns) {
                    *v = c[k];
                }
                let mut o = Observables::from_energies(e, counts[k]);
                (o.sleeping, o.wake_events) = (sleep[0][k], sleep[1][k]);
                o
            })
            .collect())
    }

    /// Names of the checkpoints in the file (`prepared` after a preparation).
    pub fn checkpoints(&self) -> Vec<String> {
        self.file
            .group(layout::CHECKPOINTS)
            .and_then(|g| g.member_names())
            .unwrap_or_default()
    }

    /// The restartable state stored as checkpoint `name`.
    pub fn checkpoint(&self, name: &str) -> Result<Frame> {
        let base = format!("{}/{name}", layout::CHECKPOINTS);
        let group = self.file.group(&base).map_err(|_| {
            self.err_missing(
                &base,
                "the preparation did not finish in this run, so no prepared state was stored",
            )
        })?;
        let (n, g) = (self.statics.discs(), self.statics.grains());
        let nw = self.statics.walls.len();
        let v = |name: &str, len: usize| self.read_all::<f64>(&format!("{base}/{name}"), Some(len));
        let mut energies = [0.0; crate::frame::ENERGIES];
        for (e, (name, _)) in energies.iter_mut().zip(layout::ENERGY_OBSERVABLES) {
            let absent = if layout::OPTIONAL_ENERGIES.contains(&name) {
                0.0
            } else {
                f64::NAN
            };
            *e = attr::<f64>(&group, name).unwrap_or(absent);
        }
        let cp = format!("{base}/contacts");
        let rows = self.dataset(&format!("{cp}/sliding"))?.shape()[0];
        let cf = |name: &str| self.read_all::<f64>(&format!("{cp}/{name}"), Some(rows));
        let flat: Vec<u32> = self.read_all(&format!("{cp}/pair"), Some(2 * rows))?;
        let contacts = Contacts {
            pair: flat.chunks_exact(2).map(|p| [p[0], p[1]]).collect(),
            normal_force: cf("normal_force")?,
            tangential_force: cf("tangential_force")?,
            overlap: cf("overlap")?,
            tangential_spring: cf("tangential_spring")?,
            sliding: self.read_all(&format!("{cp}/sliding"), Some(rows))?,
            // A checkpoint keeps what a restart needs; the rolling torque is
            // derived from the state.
            rolling_torque: Vec::new(),
            rolling_spring: self.checkpoint_rolling_springs(&cp, rows)?,
        };
        let wp = format!("{base}/wall_contacts");
        let wrows = self.dataset(&format!("{wp}/sliding"))?.shape()[0];
        let wf = |name: &str| self.read_all::<f64>(&format!("{wp}/{name}"), Some(wrows));
        let wall_contacts = WallContacts {
            disc: self.read_all(&format!("{wp}/disc"), Some(wrows))?,
            wall: self.read_all(&format!("{wp}/wall"), Some(wrows))?,
            normal_force: wf("normal_force")?,
            tangential_force: wf("tangential_force")?,
            overlap: wf("overlap")?,
            tangential_spring: wf("tangential_spring")?,
            sliding: self.read_all(&format!("{wp}/sliding"), Some(wrows))?,
            rolling_torque: Vec::new(),
            rolling_spring: self.checkpoint_rolling_springs(&wp, wrows)?,
        };
        Ok(Frame {
            step: attr(&group, "step").unwrap_or(0),
            time: attr(&group, "time").unwrap_or(f64::NAN),
            phase: attr(&group, "phase").unwrap_or(0),
            disc_position: v("disc_position", 2 * n)?,
            disc_velocity: v("disc_velocity", 2 * n)?,
            grain_position: v("grain_position", 2 * g)?,
            grain_velocity: v("grain_velocity", 2 * g)?,
            grain_orientation: v("grain_orientation", g)?,
            grain_angular_velocity: v("grain_angular_velocity", g)?,
            grain_force: v("grain_force", 2 * g)?,
            grain_torque: v("grain_torque", g)?,
            walls_active: self.read_all(&format!("{base}/walls_active"), Some(nw))?,
            observables: Observables {
                sleeping: attr(&group, layout::SLEEP_COUNTS[0]).unwrap_or(0),
                wake_events: attr(&group, layout::SLEEP_COUNTS[1]).unwrap_or(0),
                ..Observables::from_energies(energies, attr(&group, "contact_count").unwrap_or(0))
            },
            contacts: Some(contacts),
            wall_contacts: Some(wall_contacts),
        })
    }

    /// The rolling springs of a checkpoint's contact group `group` of
    /// `rows` contacts, or none when it has none (no EPSD rolling resistance).
    fn checkpoint_rolling_springs(&self, group: &str, rows: usize) -> Result<Vec<f64>> {
        let name = format!("{group}/{}", layout::ROLLING_SPRING.0);
        if self.file.link_exists(&name) {
            self.read_all(&name, Some(rows))
        } else {
            Ok(Vec::new())
        }
    }

    /// What the XDMF sidecars of this file reference (to write them again).
    pub fn sidecar_info(&self) -> SidecarInfo {
        let ix = &self.contacts_index;
        SidecarInfo {
            discs: self.statics.discs(),
            grains: self.statics.grains(),
            discs_per_grain: self.statics.discs_per_grain as usize,
            contact_rows: ix.rows,
            rolling_torque: self
                .file
                .link_exists(&format!("{}/{}", layout::CONTACTS, layout::ROLLING_TORQUE.0)),
            frames: (0..self.frames())
                .map(|k| FrameIndex {
                    time: self.times[k],
                    contacts: (ix.recorded[k] == 1).then(|| (ix.first[k], ix.count[k])),
                })
                .collect(),
        }
    }
}
