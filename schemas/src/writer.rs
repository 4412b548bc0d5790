//! The writer: creates a recording, appends frames, writes checkpoints and
//! closes the file with its status. Every call happens on the thread that
//! owns the [`Writer`] (HDF5 serialises on a global lock; `sim` gives the
//! writer a thread of its own).

use std::path::{Path, PathBuf};

use hdf5::types::VarLenUnicode;
use hdf5::{Dataset, File, Group, H5Type, Location};
use ndarray::{ArrayView1, ArrayView2, ArrayView3, s};

use crate::frame::{Contacts, Frame, Provenance, RunSummary, StaticData, Status, WallContacts};
use crate::layout::{self, unit};
use crate::xdmf::{FrameIndex, SidecarInfo};

/// How the file is written (no effect on its content).
#[derive(Clone, Debug)]
pub struct WriteOptions {
    /// gzip (deflate) level with the shuffle filter for the integer
    /// datasets (indices, flags: 20–50× smaller, cheaply), 0 for none.
    pub compression: u8,
    /// Compress the floating-point datasets too (10–30 % smaller, at a
    /// cost in writer CPU that a run on every core pays in wall time).
    pub compress_floats: bool,
    /// Chunk cache per dataset (bytes): small, so that finished frame chunks
    /// are compressed and written as the run goes, not all at the next flush.
    pub chunk_cache_bytes: usize,
    /// Write the XDMF sidecars beside the file at every flush.
    pub sidecars: bool,
    /// The run has rolling resistance: each contact's rolling torque is
    /// recorded ([`layout::ROLLING_TORQUE`]), and every recorded frame's
    /// contacts must carry it.
    pub rolling_torque: bool,
    /// The run has EPSD rolling resistance: each contact's rolling spring
    /// is recorded too ([`layout::ROLLING_SPRING`]), and every recorded
    /// frame's contacts must carry it.
    pub rolling_spring: bool,
}

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions {
            compression: 1,
            compress_floats: false,
            chunk_cache_bytes: 256 << 10,
            sidecars: true,
            rolling_torque: false,
            rolling_spring: false,
        }
    }
}

/// Any failure of the writer names the file.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}: {message}")]
pub struct WriteError {
    pub path: String,
    pub message: String,
}

type Result<T> = std::result::Result<T, hdf5::Error>;

/// A time series: a dataset of shape (frames, tail…). Rows are kept in
/// memory until a chunk's worth (one frame for per-particle data, up to 256
/// for scalars) is ready or the file is flushed, so that a frame costs one
/// HDF5 write per per-particle element, not one per scalar.
struct Series<T> {
    ds: Dataset,
    tail: Vec<usize>,
    /// Values per row.
    row: usize,
    /// Rows written to the dataset.
    written: usize,
    /// Rows held before a write.
    batch: usize,
    pending: Vec<T>,
}

impl<T: H5Type + Copy> Series<T> {
    /// An H5MD element `name` (a group with `value`) under `group`.
    fn create(group: &Group, name: &str, tail: &[usize], unit: Option<&str>, opts: &WriteOptions) -> Result<Self> {
        let element = group.create_group(name)?;
        let s = Series::new(&element, "value", tail, opts)?;
        if let Some(u) = unit {
            set_str(&s.ds, "unit", u)?;
        }
        Ok(s)
    }

    /// A growing dataset `name` directly under `group`.
    fn new(group: &Group, name: &str, tail: &[usize], opts: &WriteOptions) -> Result<Self> {
        let row = tail.iter().product::<usize>().max(1);
        let chunk = frames_per_chunk::<T>(tail);
        Ok(Series {
            ds: create_chunked::<T>(group, name, tail, chunk, opts)?,
            tail: tail.to_vec(),
            row,
            written: 0,
            batch: chunk.max(FRAMES_HELD),
            pending: Vec::new(),
        })
    }

    /// Appends one row of `row` values.
    fn push(&mut self, data: &[T]) -> Result<()> {
        if data.len() != self.row {
            return Err(format!("a row of {} values where {} are expected", data.len(), self.row).into());
        }
        self.pending.extend_from_slice(data);
        if self.pending.len() >= self.batch * self.row {
            self.drain()?;
        }
        Ok(())
    }

    /// Writes the pending rows.
    fn drain(&mut self) -> Result<()> {
        let rows = self.pending.len() / self.row;
        if rows == 0 {
            return Ok(());
        }
        let (at, end) = (self.written, self.written + rows);
        let mut shape = vec![end];
        shape.extend(&self.tail);
        self.ds.resize(shape)?;
        let data = &self.pending[..];
        match self.tail[..] {
            [] => self.ds.write_slice(ArrayView1::from(data), s![at..end])?,
            [a] => self
                .ds
                .write_slice(ArrayView2::from_shape((rows, a), data)?, s![at..end, ..])?,
            [a, b] => self
                .ds
                .write_slice(ArrayView3::from_shape((rows, a, b), data)?, s![at..end, .., ..])?,
            _ => unreachable!("rows have at most two trailing dimensions"),
        }
        self.written = end;
        self.pending.clear();
        Ok(())
    }
}

/// Frames a series holds before writing them in one call (at least; a
/// flush writes what it holds): HDF5's cost per call (extending the dataset,
/// selecting the rows) was most of the time of writing a frame of
/// per-particle rows, one chunk per frame.
const FRAMES_HELD: usize = 8;

/// Frames per chunk of a series with rows of shape `tail`: rows of at most
/// 16 KiB together, one at least, 256 at most (per-particle data: one frame
/// per chunk).
fn frames_per_chunk<T>(tail: &[usize]) -> usize {
    let row: usize = tail.iter().product::<usize>().max(1) * std::mem::size_of::<T>();
    ((16 << 10) / row).clamp(1, 256)
}

/// A resizable dataset of contact rows (width 1 or 2), chunks of
/// [`CONTACT_CHUNK_ROWS`] rows (written a chunk at a time, see [`Ragged`]).
fn create_rows<T: H5Type>(group: &Group, name: &str, width: usize, opts: &WriteOptions) -> Result<Dataset> {
    let tail: &[usize] = if width == 1 { &[] } else { &[width] };
    create_chunked::<T>(group, name, tail, CONTACT_CHUNK_ROWS, opts)
}

fn create_chunked<T: H5Type>(
    group: &Group,
    name: &str,
    tail: &[usize],
    rows_per_chunk: usize,
    opts: &WriteOptions,
) -> Result<Dataset> {
    let mut chunk = vec![rows_per_chunk];
    chunk.extend(tail.iter().map(|&t| t.max(1)));
    let mut shape: Vec<hdf5::Extent> = vec![(0..).into()];
    shape.extend(tail.iter().map(|&t| hdf5::Extent::from(t)));
    let mut b = group.new_dataset::<T>();
    b = b.chunk(chunk);
    let float = matches!(T::type_descriptor(), hdf5::types::TypeDescriptor::Float(_));
    if opts.compression > 0 && (opts.compress_floats || !float) {
        b = b.shuffle().deflate(opts.compression);
    }
    b.shape(shape).create(name)
}

/// Appends `data` (rows of `width` values) to a ragged dataset at row `at`.
fn append_rows<T: H5Type>(ds: &Dataset, at: usize, width: usize, data: &[T]) -> Result<()> {
    let rows = data.len() / width.max(1);
    if width == 1 {
        ds.resize([at + rows])?;
        if rows > 0 {
            ds.write_slice(ArrayView1::from(data), s![at..at + rows])?;
        }
    } else {
        ds.resize([at + rows, width])?;
        if rows > 0 {
            ds.write_slice(ArrayView2::from_shape((rows, width), data)?, s![at..at + rows, ..])?;
        }
    }
    Ok(())
}

pub(crate) fn set_str(loc: &Location, name: &str, value: &str) -> Result<()> {
    let v: VarLenUnicode = value.parse().map_err(|e| hdf5::Error::from(format!("{e:?}")))?;
    if loc.attr_names()?.iter().any(|n| n == name) {
        loc.delete_attr(name)?;
    }
    loc.new_attr::<VarLenUnicode>().shape(()).create(name)?.write_scalar(&v)
}

pub(crate) fn set_scalar<T: H5Type>(loc: &Location, name: &str, value: T) -> Result<()> {
    if loc.attr_names()?.iter().any(|n| n == name) {
        loc.delete_attr(name)?;
    }
    loc.new_attr::<T>().shape(()).create(name)?.write_scalar(&value)
}

fn set_array<T: H5Type>(loc: &Location, name: &str, value: &[T]) -> Result<()> {
    loc.new_attr::<T>()
        .shape(value.len())
        .create(name)?
        .write(ArrayView1::from(value))
}

fn static_1d<T: H5Type>(group: &Group, name: &str, data: &[T], unit: Option<&str>) -> Result<Dataset> {
    let ds = group
        .new_dataset_builder()
        .with_data(ArrayView1::from(data))
        .create(name)?;
    if let Some(u) = unit {
        set_str(&ds, "unit", u)?;
    }
    Ok(ds)
}

/// Rows per chunk of every contact dataset (64 KiB of pairs or of f64
/// values). Rows are kept in memory and written a whole chunk at a time, so
/// that each chunk is compressed and written once: appending a frame's few
/// thousand rows to a partly filled compressed chunk would decompress and
/// recompress it at every frame.
const CONTACT_CHUNK_ROWS: usize = 8192;

/// The ragged layout of one kind of contact.
struct Ragged {
    /// The row datasets, open for the whole run (so that the chunk cache
    /// keeps a partly written chunk between flushes): the index datasets
    /// (`pair`, or `disc` and `wall`), the [`layout::CONTACT_FIELDS`], `sliding`.
    index_ds: Dataset,
    wall_ds: Option<Dataset>,
    value_ds: [Dataset; 4],
    sliding_ds: Dataset,
    /// [`layout::ROLLING_TORQUE`], in runs with rolling resistance.
    rolling_ds: Option<Dataset>,
    roll_spring_ds: Option<Dataset>,
    first: Series<u64>,
    count: Series<u64>,
    recorded: Series<u8>,
    /// Rows indexed so far, and rows on disk (the rest are pending).
    rows: usize,
    written: usize,
    /// Pending rows: pair (flattened) or disc indices, wall indices, the
    /// [`layout::CONTACT_FIELDS`] and sliding.
    index: Vec<u32>,
    wall_index: Vec<u8>,
    values: [Vec<f64>; 4],
    sliding: Vec<u8>,
    rolling: Vec<f64>,
    roll_springs: Vec<f64>,
}

impl Ragged {
    fn create(parent: &File, name: &str, opts: &WriteOptions, wall: bool) -> Result<Ragged> {
        let group = parent.create_group(name)?;
        let (index_ds, wall_ds) = if wall {
            (
                create_rows::<u32>(&group, "disc", 1, opts)?,
                Some(create_rows::<u8>(&group, "wall", 1, opts)?),
            )
        } else {
            (create_rows::<u32>(&group, "pair", 2, opts)?, None)
        };
        let mut fields = Vec::new();
        for (field, u) in layout::CONTACT_FIELDS {
            let ds = create_rows::<f64>(&group, field, 1, opts)?;
            set_str(&ds, "unit", u)?;
            fields.push(ds);
        }
        let value_ds: [Dataset; 4] = fields
            .try_into()
            .map_err(|_| hdf5::Error::from("four contact fields expected"))?;
        let sliding_ds = create_rows::<u8>(&group, "sliding", 1, opts)?;
        let optional = |on: bool, (field, u): (&str, &str)| -> Result<Option<Dataset>> {
            if !on {
                return Ok(None);
            }
            let ds = create_rows::<f64>(&group, field, 1, opts)?;
            set_str(&ds, "unit", u)?;
            Ok(Some(ds))
        };
        let rolling_ds = optional(opts.rolling_torque, layout::ROLLING_TORQUE)?;
        let roll_spring_ds = optional(opts.rolling_spring, layout::ROLLING_SPRING)?;
        let first = Series::create(&group, "first", &[], None, opts)?;
        let count = Series::create(&group, "count", &[], None, opts)?;
        let recorded = Series::create(&group, "recorded", &[], None, opts)?;
        for s in ["first", "count", "recorded"] {
            let g = group.group(s)?;
            g.link_hard(&format!("/{}", layout::STEP), "step")?;
            g.link_hard(&format!("/{}", layout::TIME), "time")?;
        }
        Ok(Ragged {
            index_ds,
            wall_ds,
            value_ds,
            sliding_ds,
            rolling_ds,
            roll_spring_ds,
            first,
            count,
            recorded,
            rows: 0,
            written: 0,
            index: Vec::new(),
            wall_index: Vec::new(),
            values: Default::default(),
            sliding: Vec::new(),
            rolling: Vec::new(),
            roll_springs: Vec::new(),
        })
    }

    fn width(&self) -> usize {
        if self.wall_ds.is_some() { 1 } else { 2 }
    }

    /// Indexes the contacts of `frame` (`None`: not recorded in it) and
    /// queues their rows.
    fn write(&mut self, rows: Option<ContactRows>) -> Result<Option<(u64, u64)>> {
        let first = self.rows as u64;
        let count = match &rows {
            Some(r) => {
                self.index.extend_from_slice(r.index);
                self.wall_index.extend_from_slice(r.wall_index);
                for (buffer, data) in self.values.iter_mut().zip(r.values) {
                    buffer.extend_from_slice(data);
                }
                self.sliding.extend_from_slice(r.sliding);
                let contacts = r.sliding.len();
                // The optional columns: one value per contact when the run has them.
                let optional = [
                    (
                        self.rolling_ds.is_some(),
                        &mut self.rolling,
                        r.rolling_torque,
                        "rolling torques",
                        "",
                    ),
                    (
                        self.roll_spring_ds.is_some(),
                        &mut self.roll_springs,
                        r.rolling_spring,
                        "rolling springs",
                        "EPSD ",
                    ),
                ];
                for (on, buffer, data, what, model) in optional {
                    if !on {
                        continue;
                    }
                    if data.len() != contacts {
                        return Err(hdf5::Error::from(format!(
                            "{} {what} for {contacts} contacts in a run with {model}rolling resistance",
                            data.len()
                        )));
                    }
                    buffer.extend_from_slice(data);
                }
                self.rows += r.sliding.len();
                r.sliding.len() as u64
            }
            None => 0,
        };
        self.first.push(&[first])?;
        self.count.push(&[count])?;
        self.recorded.push(&[u8::from(rows.is_some())])?;
        // Whole chunks only: up to the last chunk boundary reached.
        let boundary = self.rows / CONTACT_CHUNK_ROWS * CONTACT_CHUNK_ROWS;
        if boundary > self.written {
            self.drain(boundary - self.written)?;
        }
        Ok(rows.map(|_| (first, count)))
    }

    /// Writes every pending row and index entry.
    fn drain_all(&mut self) -> Result<()> {
        self.drain(self.rows - self.written)?;
        self.first.drain()?;
        self.count.drain()?;
        self.recorded.drain()
    }

    /// Writes the first `rows` pending rows.
    fn drain(&mut self, rows: usize) -> Result<()> {
        let at = self.written;
        let width = self.width();
        append_rows(&self.index_ds, at, width, &self.index[..rows * width])?;
        self.index.drain(..rows * width);
        if let Some(ds) = &self.wall_ds {
            append_rows(ds, at, 1, &self.wall_index[..rows])?;
            self.wall_index.drain(..rows);
        }
        for (ds, data) in self.value_ds.iter().zip(&mut self.values) {
            append_rows(ds, at, 1, &data[..rows])?;
            data.drain(..rows);
        }
        append_rows(&self.sliding_ds, at, 1, &self.sliding[..rows])?;
        self.sliding.drain(..rows);
        if let Some(ds) = &self.rolling_ds {
            append_rows(ds, at, 1, &self.rolling[..rows])?;
            self.rolling.drain(..rows);
        }
        if let Some(ds) = &self.roll_spring_ds {
            append_rows(ds, at, 1, &self.roll_springs[..rows])?;
            self.roll_springs.drain(..rows);
        }
        self.written += rows;
        Ok(())
    }
}

/// One frame's contact rows.
struct ContactRows<'a> {
    index: &'a [u32],
    wall_index: &'a [u8],
    values: [&'a [f64]; 4],
    sliding: &'a [u8],
    rolling_torque: &'a [f64],
    rolling_spring: &'a [f64],
}

fn pair_rows(c: &Contacts) -> ContactRows<'_> {
    ContactRows {
        index: c.pair.as_flattened(),
        wall_index: &[],
        values: [&c.normal_force, &c.tangential_force, &c.overlap, &c.tangential_spring],
        sliding: &c.sliding,
        rolling_torque: &c.rolling_torque,
        rolling_spring: &c.rolling_spring,
    }
}

fn wall_rows(c: &WallContacts) -> ContactRows<'_> {
    ContactRows {
        index: &c.disc,
        wall_index: &c.wall,
        values: [&c.normal_force, &c.tangential_force, &c.overlap, &c.tangential_spring],
        sliding: &c.sliding,
        rolling_torque: &c.rolling_torque,
        rolling_spring: &c.rolling_spring,
    }
}

/// An open recording.
pub struct Writer {
    path: PathBuf,
    file: File,
    opts: WriteOptions,
    n_discs: usize,
    n_grains: usize,
    discs_per_grain: usize,
    n_walls: usize,
    frames: usize,
    step: Series<u64>,
    time: Series<f64>,
    disc_position: Series<f64>,
    disc_velocity: Series<f64>,
    /// In the order of [`layout::GRAIN_SERIES`]; position and velocity are
    /// `None` when they are hard links to the discs' (N_l = 1).
    grain_series: Vec<Option<Series<f64>>>,
    phase: Series<u8>,
    walls_active: Series<u8>,
    energies: Vec<Series<f64>>,
    contact_count: Series<u64>,
    /// [`layout::SLEEP_COUNTS`].
    sleep_counts: Vec<Series<u64>>,
    contacts: Ragged,
    wall_contacts: Ragged,
    /// Frames written, for the sidecars.
    index: Vec<FrameIndex>,
    /// The sidecars' text of the frames written, kept between flushes.
    sidecars: crate::xdmf::Sidecars,
}

/// HDF5's metadata cache with evictions off: metadata reaches the disk only
/// at a flush, never half-way between two (the adaptive resizing must be off
/// for that; the cache grows with the file's metadata, a small part of it).
fn metadata_held_until_flush() -> hdf5::file::MetadataCacheConfig {
    use hdf5::file::{CacheDecreaseMode, CacheIncreaseMode, FlashIncreaseMode, MetadataCacheConfig};
    MetadataCacheConfig {
        evictions_enabled: false,
        incr_mode: CacheIncreaseMode::Off,
        flash_incr_mode: FlashIncreaseMode::Off,
        decr_mode: CacheDecreaseMode::Off,
        ..MetadataCacheConfig::default()
    }
}

/// Where a file is built before it takes its name: `run.h5` → `run.h5.partial`.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    path.with_file_name(name)
}

impl Writer {
    /// Creates the file (replacing one of that name) with its static data
    /// and provenance; its status is "running" until [`Writer::finish`].
    pub fn create(
        path: &Path,
        statics: &StaticData,
        provenance: &Provenance,
        opts: WriteOptions,
    ) -> std::result::Result<Writer, WriteError> {
        Writer::create_inner(path, statics, provenance, opts).map_err(|e| WriteError {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }

    /// The file is built under [`partial_path`] and renamed to `path` once its
    /// static data and provenance are on disk, so that a file of the wanted
    /// name always opens (a kill during creation leaves only the partial one).
    /// A file already at `path` and its sidecars are removed first.
    fn create_inner(path: &Path, st: &StaticData, prov: &Provenance, opts: WriteOptions) -> Result<Writer> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| hdf5::Error::from(e.to_string()))?;
        }
        crate::refuse_special(path).map_err(|e| hdf5::Error::from(e.to_string()))?;
        // A file of that name from an earlier run goes first, sidecars too, so
        // that it cannot pass for this run's if this one dies being created.
        let (xdmf3, xdmf2) = crate::xdmf::sidecar_paths(path);
        for old in [path, &xdmf3, &xdmf2] {
            match std::fs::remove_file(old) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(hdf5::Error::from(format!("cannot replace {}: {e}", old.display())));
                }
                _ => {}
            }
        }
        let partial = partial_path(path);
        let built = Writer::build(path, &partial, st, prov, opts).and_then(|w| {
            crate::rename_into_place(&partial, path)
                .map_err(|e| hdf5::Error::from(format!("cannot rename {} to it: {e}", partial.display())))?;
            Ok(w)
        });
        if built.is_err() {
            let _ = std::fs::remove_file(&partial);
        }
        built
    }

    /// Creates the file at `partial` with everything but the frames, flushed.
    fn build(path: &Path, partial: &Path, st: &StaticData, prov: &Provenance, opts: WriteOptions) -> Result<Writer> {
        let cache = opts.chunk_cache_bytes;
        let file = File::with_options()
            .with_fapl(|p| {
                p.libver_bounds(hdf5::file::LibraryVersion::Earliest, hdf5::file::LibraryVersion::V110)
                    .chunk_cache(1009, cache, 1.0)
                    .mdc_config(&metadata_held_until_flush())
            })
            // Space freed between flushes (a partly filled chunk written at a
            // flush, then rewritten larger) is never reused: the last flushed
            // index may still point at it, so a kill before the next flush
            // would leave it pointing at other data.
            .with_fcpl(|p| p.file_space_strategy(hdf5::file::FileSpaceStrategy::None))
            .create(partial)?;
        let (n, g, nl, nw) = (st.discs(), st.grains(), st.discs_per_grain as usize, st.walls.len());

        // H5MD root.
        let h5md = file.create_group("h5md")?;
        set_array(&h5md, "version", &layout::H5MD_VERSION)?;
        let author = h5md.create_group("author")?;
        set_str(&author, "name", "sim user")?;
        let creator = h5md.create_group("creator")?;
        set_str(&creator, "name", &prov.program)?;
        set_str(&creator, "version", &prov.program_version)?;
        let module = h5md.create_group("modules")?.create_group(layout::MODULE)?;
        set_array(&module, "version", &layout::MODULE_VERSION)?;
        set_scalar(&module, "schema_version", layout::SCHEMA_VERSION)?;
        set_scalar(&file, "schema_version", layout::SCHEMA_VERSION)?;

        // Particles: discs and grains.
        let discs = file.create_group(layout::DISCS)?;
        let grains = file.create_group(layout::GRAINS)?;
        for group in [&discs, &grains] {
            let b = group.create_group("box")?;
            set_scalar(&b, "dimension", 2i32)?;
            let none: VarLenUnicode = "none".parse().expect("plain text");
            b.new_attr::<VarLenUnicode>()
                .shape(2)
                .create("boundary")?
                .write(ArrayView1::from(&[none.clone(), none][..]))?;
        }
        let disc_position = Series::<f64>::create(&discs, "position", &[n, 2], Some(unit::LENGTH), &opts)?;
        let pos = discs.group("position")?;
        let step = Series::<u64>::new(&pos, "step", &[], &opts)?;
        let time = Series::<f64>::new(&pos, "time", &[], &opts)?;
        set_str(&time.ds, "unit", unit::TIME)?;
        set_str(&time.ds, "origin", "preparation start")?;
        let link_clock = |element: &Group| -> Result<()> {
            element.link_hard(&format!("/{}", layout::STEP), "step")?;
            element.link_hard(&format!("/{}", layout::TIME), "time")
        };
        let disc_velocity = Series::<f64>::create(&discs, "velocity", &[n, 2], Some(unit::VELOCITY), &opts)?;
        link_clock(&discs.group("velocity")?)?;
        let id: Vec<u32> = (0..n as u32).collect();
        static_1d(&discs, "id", &id, None)?;
        static_1d(&discs, "radius", &st.radius, Some(unit::LENGTH))?;
        static_1d(&discs, "mass", &st.disc_mass, Some(unit::MASS))?;
        static_1d(&discs, "grain", &st.grain, None)?;
        static_1d(&discs, "body_offset", &st.body_offset, Some(unit::LENGTH))?;
        static_1d(&grains, "mass", &st.grain_mass, Some(unit::MASS))?;
        static_1d(&grains, "inertia", &st.grain_inertia, Some(unit::INERTIA))?;
        let polyline: Vec<u32> = (0..(g * nl) as u32).collect();
        grains
            .new_dataset_builder()
            .with_data(ArrayView2::from_shape((g, nl), &polyline[..])?)
            .create("rod_polyline")?;
        let mut grain_series = Vec::new();
        for (name, comps, u) in layout::GRAIN_SERIES {
            if nl == 1 && (name == "position" || name == "velocity") {
                // One disc per grain: the grain is its disc, stored once.
                grains.link_hard(&format!("/{}/{name}", layout::DISCS), name)?;
                grain_series.push(None);
                continue;
            }
            let tail: Vec<usize> = if comps == 1 { vec![g] } else { vec![g, comps] };
            let s = Series::<f64>::create(&grains, name, &tail, Some(u), &opts)?;
            link_clock(&grains.group(name)?)?;
            grain_series.push(Some(s));
        }

        // Observables.
        let obs = file.create_group(layout::OBSERVABLES)?;
        let phase = Series::<u8>::create(&obs, "phase", &[], None, &opts)?;
        link_clock(&obs.group("phase")?)?;
        set_str(&phase.ds, "values", "0 = preparation, 1 = collapse")?;
        let walls_active = Series::<u8>::create(&obs, "walls_active", &[nw], None, &opts)?;
        link_clock(&obs.group("walls_active")?)?;
        let mut energies = Vec::new();
        for (name, u) in layout::ENERGY_OBSERVABLES {
            energies.push(Series::<f64>::create(&obs, name, &[], Some(u), &opts)?);
            link_clock(&obs.group(name)?)?;
        }
        let contact_count = Series::<u64>::create(&obs, "contact_count", &[], None, &opts)?;
        link_clock(&obs.group("contact_count")?)?;
        let mut sleep_counts = Vec::new();
        for name in layout::SLEEP_COUNTS {
            sleep_counts.push(Series::<u64>::create(&obs, name, &[], None, &opts)?);
            link_clock(&obs.group(name)?)?;
        }

        // Contacts (extension).
        let contacts = Ragged::create(&file, layout::CONTACTS, &opts, false)?;
        let wall_contacts = Ragged::create(&file, layout::WALL_CONTACTS, &opts, true)?;

        // Parameters and provenance.
        let params = file.create_group(layout::PARAMETERS)?;
        let scene: VarLenUnicode = prov
            .scene_toml
            .parse()
            .map_err(|e| hdf5::Error::from(format!("{e:?}")))?;
        params
            .new_dataset::<VarLenUnicode>()
            .shape(())
            .create("scene")?
            .write_scalar(&scene)?;
        set_str(&params, "scene_name", &prov.scene_name)?;
        set_scalar(&params, "seed", prov.seed)?;
        set_str(&params, "law", &prov.law)?;
        set_scalar(&params, "half_width", prov.half_width)?;
        set_scalar(&params, "dt", prov.dt)?;
        set_scalar(&params, "placement_height", prov.placement_height)?;
        set_scalar(&params, "grains", g as u64)?;
        set_scalar(&params, "discs", n as u64)?;
        set_scalar(&params, "discs_per_grain", nl as u64)?;
        let walls = params.create_group("walls")?;
        let names: Vec<VarLenUnicode> = st
            .walls
            .iter()
            .map(|w| w.name.parse().expect("wall names are plain text"))
            .collect();
        walls
            .new_dataset_builder()
            .with_data(ArrayView1::from(&names[..]))
            .create("name")?;
        let normals: Vec<f64> = st.walls.iter().flat_map(|w| w.normal).collect();
        walls
            .new_dataset_builder()
            .with_data(ArrayView2::from_shape((nw, 2), &normals[..])?)
            .create("normal")?;
        let offsets: Vec<f64> = st.walls.iter().map(|w| w.offset).collect();
        static_1d(&walls, "offset", &offsets, Some(unit::LENGTH))?;

        let run = file.create_group(layout::RUN)?;
        set_str(&run, "status", &Status::Running.text())?;
        set_str(&run, "program", &prov.program)?;
        set_str(&run, "program_version", &prov.program_version)?;
        set_str(&run, "created", &prov.created)?;
        set_str(&run, "prepared_from", prov.prepared_from.as_deref().unwrap_or(""))?;
        let origin = &prov.origin;
        set_str(&run, "engine_commit", &origin.commit)?;
        set_str(&run, "engine_tree", &origin.tree)?;
        set_str(&run, "build_profile", &origin.profile)?;
        set_str(&run, "vector_path", &origin.vector_path)?;
        set_str(&run, "target_features", &origin.target_features)?;
        set_str(&run, "host_cpu", &origin.host_cpu)?;
        set_scalar(&run, "threads", origin.threads)?;
        set_str(&run, "command_line", &origin.command_line)?;
        set_scalar(&run, "frames", 0u64)?;
        file.create_group(layout::CHECKPOINTS)?;
        file.flush()?;

        Ok(Writer {
            path: path.to_path_buf(),
            file,
            opts,
            n_discs: n,
            n_grains: g,
            discs_per_grain: nl,
            n_walls: nw,
            frames: 0,
            step,
            time,
            disc_position,
            disc_velocity,
            grain_series,
            phase,
            walls_active,
            energies,
            contact_count,
            sleep_counts,
            contacts,
            wall_contacts,
            index: Vec::new(),
            sidecars: crate::xdmf::Sidecars::default(),
        })
    }

    fn error(&self, e: hdf5::Error) -> WriteError {
        WriteError {
            path: self.path.display().to_string(),
            message: e.to_string(),
        }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Appends one frame.
    pub fn append(&mut self, frame: &Frame) -> std::result::Result<(), WriteError> {
        self.append_inner(frame).map_err(|e| self.error(e))
    }

    fn check_shapes(&self, f: &Frame) -> Result<()> {
        let (n, g) = (self.n_discs, self.n_grains);
        let expect = [
            ("disc_position", f.disc_position.len(), 2 * n),
            ("disc_velocity", f.disc_velocity.len(), 2 * n),
            ("grain_position", f.grain_position.len(), 2 * g),
            ("grain_velocity", f.grain_velocity.len(), 2 * g),
            ("grain_orientation", f.grain_orientation.len(), g),
            ("grain_angular_velocity", f.grain_angular_velocity.len(), g),
            ("grain_force", f.grain_force.len(), 2 * g),
            ("grain_torque", f.grain_torque.len(), g),
            ("walls_active", f.walls_active.len(), self.n_walls),
        ];
        for (name, got, want) in expect {
            if got != want {
                return Err(format!("frame field {name} has {got} values, the file holds {want}").into());
            }
        }
        Ok(())
    }

    fn append_inner(&mut self, f: &Frame) -> Result<()> {
        self.check_shapes(f)?;
        self.step.push(&[f.step])?;
        self.time.push(&[f.time])?;
        self.disc_position.push(&f.disc_position)?;
        self.disc_velocity.push(&f.disc_velocity)?;
        let grain_data: [&[f64]; 6] = [
            &f.grain_position,
            &f.grain_velocity,
            &f.grain_orientation,
            &f.grain_angular_velocity,
            &f.grain_force,
            &f.grain_torque,
        ];
        for (series, data) in self.grain_series.iter_mut().zip(grain_data) {
            if let Some(s) = series {
                s.push(data)?;
            }
        }
        self.phase.push(&[f.phase])?;
        self.walls_active.push(&f.walls_active)?;
        let o = &f.observables;
        for (s, v) in self.energies.iter_mut().zip(o.energies()) {
            s.push(&[v])?;
        }
        self.contact_count.push(&[o.contacts])?;
        for (s, v) in self.sleep_counts.iter_mut().zip([o.sleeping, o.wake_events]) {
            s.push(&[v])?;
        }
        let contacts = self.contacts.write(f.contacts.as_ref().map(pair_rows))?;
        self.wall_contacts.write(f.wall_contacts.as_ref().map(wall_rows))?;
        self.frames += 1;
        self.index.push(FrameIndex { time: f.time, contacts });
        Ok(())
    }

    /// Moves the time origin of the frames written so far to wall removal:
    /// t ← t − `preparation_duration`; later frames come with that origin.
    pub fn set_origin_at_wall_removal(&mut self, preparation_duration: f64) -> std::result::Result<(), WriteError> {
        (|| -> Result<()> {
            for fi in &mut self.index {
                fi.time -= preparation_duration;
            }
            self.time.drain()?;
            let times: Vec<f64> = self.index.iter().map(|f| f.time).collect();
            if !times.is_empty() {
                self.time
                    .ds
                    .write_slice(ArrayView1::from(&times[..]), s![0..times.len()])?;
            }
            set_str(&self.time.ds, "origin", "wall removal")
        })()
        .map_err(|e| self.error(e))
    }

    /// Writes a restartable state under `checkpoints/<name>` (contacts and
    /// wall contacts must be present: they hold the tangential springs).
    pub fn write_checkpoint(&mut self, name: &str, f: &Frame) -> std::result::Result<(), WriteError> {
        self.checkpoint_inner(name, f).map_err(|e| self.error(e))
    }

    fn checkpoint_inner(&mut self, name: &str, f: &Frame) -> Result<()> {
        self.check_shapes(f)?;
        let (Some(c), Some(w)) = (&f.contacts, &f.wall_contacts) else {
            return Err("a checkpoint needs the frame's contacts and wall contacts".into());
        };
        let parent = self.file.group(layout::CHECKPOINTS)?;
        if parent.member_names()?.iter().any(|m| m == name) {
            parent.unlink(name)?;
        }
        let g = parent.create_group(name)?;
        set_scalar(&g, "step", f.step)?;
        set_scalar(&g, "time", f.time)?;
        set_scalar(&g, "phase", f.phase)?;
        let (n, gr) = (self.n_discs, self.n_grains);
        let pairs2 = |name: &str, data: &[f64], rows: usize, u: &str| -> Result<()> {
            let ds = g
                .new_dataset_builder()
                .with_data(ArrayView2::from_shape((rows, 2), data)?)
                .create(name)?;
            set_str(&ds, "unit", u)
        };
        pairs2("disc_position", &f.disc_position, n, unit::LENGTH)?;
        pairs2("disc_velocity", &f.disc_velocity, n, unit::VELOCITY)?;
        pairs2("grain_position", &f.grain_position, gr, unit::LENGTH)?;
        pairs2("grain_velocity", &f.grain_velocity, gr, unit::VELOCITY)?;
        pairs2("grain_force", &f.grain_force, gr, unit::FORCE)?;
        static_1d(&g, "grain_orientation", &f.grain_orientation, Some(unit::ANGLE))?;
        static_1d(
            &g,
            "grain_angular_velocity",
            &f.grain_angular_velocity,
            Some(unit::ANGULAR_VELOCITY),
        )?;
        static_1d(&g, "grain_torque", &f.grain_torque, Some(unit::TORQUE))?;
        static_1d(&g, "walls_active", &f.walls_active, None)?;
        let o = &f.observables;
        for ((name, _), v) in layout::ENERGY_OBSERVABLES.iter().zip(o.energies()) {
            set_scalar(&g, name, v)?;
        }
        set_scalar(&g, "contact_count", o.contacts)?;
        for (name, v) in layout::SLEEP_COUNTS.iter().zip([o.sleeping, o.wake_events]) {
            set_scalar(&g, name, v)?;
        }
        let cg = g.create_group("contacts")?;
        g.new_dataset_builder()
            .with_data(ArrayView2::from_shape((c.len(), 2), c.pair.as_flattened())?)
            .create("contacts/pair")?;
        let values = [&c.normal_force, &c.tangential_force, &c.overlap, &c.tangential_spring];
        for ((field, u), data) in layout::CONTACT_FIELDS.iter().zip(values) {
            static_1d(&cg, field, data, Some(u))?;
        }
        static_1d(&cg, "sliding", &c.sliding, None)?;
        if !c.rolling_spring.is_empty() {
            let (field, u) = layout::ROLLING_SPRING;
            static_1d(&cg, field, &c.rolling_spring, Some(u))?;
        }
        let wg = g.create_group("wall_contacts")?;
        static_1d(&wg, "disc", &w.disc, None)?;
        static_1d(&wg, "wall", &w.wall, None)?;
        let values = [&w.normal_force, &w.tangential_force, &w.overlap, &w.tangential_spring];
        for ((field, u), data) in layout::CONTACT_FIELDS.iter().zip(values) {
            static_1d(&wg, field, data, Some(u))?;
        }
        static_1d(&wg, "sliding", &w.sliding, None)?;
        if !w.rolling_spring.is_empty() {
            let (field, u) = layout::ROLLING_SPRING;
            static_1d(&wg, field, &w.rolling_spring, Some(u))?;
        }
        Ok(())
    }

    /// Writes what the run measured so far (H0, a, stop reasons, …).
    pub fn write_summary(&mut self, summary: &RunSummary) -> std::result::Result<(), WriteError> {
        (|| -> Result<()> {
            let run = self.file.group(layout::RUN)?;
            let numbers = [
                ("initial_height", summary.initial_height),
                ("aspect_ratio", summary.aspect_ratio),
                ("runout", summary.runout),
                ("final_height", summary.final_height),
                ("wall_seconds", summary.wall_seconds),
            ];
            for (name, v) in numbers {
                if let Some(v) = v {
                    set_scalar(&run, name, v)?;
                }
            }
            for (name, v) in [
                ("preparation_stop", &summary.preparation_stop),
                ("collapse_stop", &summary.collapse_stop),
            ] {
                if let Some(v) = v {
                    set_str(&run, name, v)?;
                }
            }
            Ok(())
        })()
        .map_err(|e| self.error(e))
    }

    /// Pushes everything written so far to disk (and the sidecars beside it).
    pub fn flush(&mut self) -> std::result::Result<(), WriteError> {
        (|| -> Result<()> {
            self.drain_all()?;
            let run = self.file.group(layout::RUN)?;
            set_scalar(&run, "frames", self.frames as u64)?;
            self.file.flush()
        })()
        .map_err(|e| self.error(e))?;
        if self.opts.sidecars {
            let info = self.sidecar_info();
            self.sidecars.write(&self.path, &info).map_err(|e| WriteError {
                path: self.path.display().to_string(),
                message: format!("sidecar: {e}"),
            })?;
        }
        Ok(())
    }

    /// Writes every pending row of every series.
    fn drain_all(&mut self) -> Result<()> {
        self.step.drain()?;
        self.time.drain()?;
        self.disc_position.drain()?;
        self.disc_velocity.drain()?;
        for s in self.grain_series.iter_mut().flatten() {
            s.drain()?;
        }
        self.phase.drain()?;
        self.walls_active.drain()?;
        for s in &mut self.energies {
            s.drain()?;
        }
        self.contact_count.drain()?;
        for s in &mut self.sleep_counts {
            s.drain()?;
        }
        self.contacts.drain_all()?;
        self.wall_contacts.drain_all()
    }

    /// What the sidecars need to know about the frames written.
    pub fn sidecar_info(&self) -> SidecarInfo {
        SidecarInfo {
            discs: self.n_discs,
            grains: self.n_grains,
            discs_per_grain: self.discs_per_grain,
            contact_rows: self.contacts.rows,
            rolling_torque: self.opts.rolling_torque,
            frames: self.index.clone(),
        }
    }

    /// Records the final status and closes the file.
    pub fn finish(mut self, status: &Status) -> std::result::Result<(), WriteError> {
        (|| -> Result<()> {
            let run = self.file.group(layout::RUN)?;
            set_str(&run, "status", &status.text())?;
            set_str(&run, "finished", &crate::now_rfc3339())?;
            Ok(())
        })()
        .map_err(|e| self.error(e))?;
        self.flush()?;
        let path = self.path.clone();
        drop(self.file);
        // Closing errors surface as a failure to reopen.
        File::open(&path).map(|_| ()).map_err(|e| WriteError {
            path: path.display().to_string(),
            message: format!("file does not reopen after closing: {e}"),
        })
    }
}
