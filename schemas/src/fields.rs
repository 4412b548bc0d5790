//! Field files (`analyze fields`): continuum fields on a regular grid, one
//! frame per chosen time, beside the recording they were made from. The
//! layout (also in `LAYOUT.md`):
//!
//! - root attributes: `source` (the recording), `kernel`, `kernel_width`
//!   and `kernel_cutoff` (L), `made_by`, and `complete` = 1 once written;
//! - `/grid`: attributes `x0`, `y0`, `cell` (L), `nx`, `ny`; cell (i, j) is
//!   centred at (x0 + (i + ½)·cell, y0 + (j + ½)·cell);
//! - `/time` (frames), T;
//! - `/fields/<name>`: (frames, ny, nx) for scalars, (frames, ny, nx, c)
//!   for vectors (c = 2: x, y) and symmetric tensors (c = 3: xx, xy, yy),
//!   each with its `unit` attribute.
//!
//! The file is written under its `.partial` name and renamed when finished,
//! so a file of the final name is always complete.

use std::path::{Path, PathBuf};

use hdf5::types::VarLenUnicode;
use hdf5::{Dataset, File};
use ndarray::{ArrayView3, ArrayView4, s};

use crate::writer::{partial_path, set_scalar, set_str};

/// The grid of a field file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldGrid {
    pub x0: f64,
    pub y0: f64,
    pub cell: f64,
    pub nx: usize,
    pub ny: usize,
}

/// One field of a frame: its name, unit, components per cell (1, 2 or 3)
/// and values (cell-major: cell k = j·nx + i, components innermost).
pub struct FieldValues<'a> {
    pub name: &'a str,
    pub unit: &'a str,
    pub components: usize,
    pub values: &'a [f64],
}

/// A root attribute of a field file.
#[derive(Clone, Debug, PartialEq)]
pub enum Attribute {
    Text(String),
    Number(f64),
}

/// Writes a field file frame by frame (memory: one frame).
pub struct FieldWriter {
    file: File,
    path: PathBuf,
    partial: PathBuf,
    grid: FieldGrid,
    frames: usize,
    time: Dataset,
    datasets: Vec<(String, usize, Dataset)>,
}

type Result<T> = std::result::Result<T, hdf5::Error>;

impl FieldWriter {
    /// Starts the file (its `.partial` name) with the grid and the root
    /// attributes.
    pub fn create(path: &Path, grid: FieldGrid, attributes: &[(&str, Attribute)]) -> Result<FieldWriter> {
        let partial = partial_path(path);
        let file = File::create(&partial)?;
        let g = file.create_group("grid")?;
        for (name, v) in [("x0", grid.x0), ("y0", grid.y0), ("cell", grid.cell)] {
            set_scalar(&g, name, v)?;
        }
        set_scalar(&g, "nx", grid.nx as u64)?;
        set_scalar(&g, "ny", grid.ny as u64)?;
        set_str(&g, "unit", "L")?;
        for (name, value) in attributes {
            match value {
                Attribute::Text(t) => set_str(&file, name, t)?,
                Attribute::Number(v) => set_scalar(&file, name, *v)?,
            }
        }
        set_scalar(&file, "complete", 0u8)?;
        let time = file.new_dataset::<f64>().chunk(64).shape(0..).create("time")?;
        set_str(&time, "unit", "T")?;
        file.create_group("fields")?;
        Ok(FieldWriter {
            file,
            path: path.to_path_buf(),
            partial,
            grid,
            frames: 0,
            time,
            datasets: Vec::new(),
        })
    }

    /// Appends one frame at time `t`; the first frame fixes the fields.
    pub fn append(&mut self, t: f64, fields: &[FieldValues]) -> Result<()> {
        let (ny, nx) = (self.grid.ny, self.grid.nx);
        if self.frames == 0 {
            let group = self.file.group("fields")?;
            for f in fields {
                let mut shape: Vec<hdf5::Extent> = vec![(0..).into(), ny.into(), nx.into()];
                let mut chunk = vec![1, ny, nx];
                if f.components > 1 {
                    shape.push(f.components.into());
                    chunk.push(f.components);
                }
                let ds = group.new_dataset::<f64>().chunk(chunk).shape(shape).create(f.name)?;
                set_str(&ds, "unit", f.unit)?;
                self.datasets.push((f.name.to_string(), f.components, ds));
            }
        }
        let k = self.frames;
        for ((name, components, ds), f) in self.datasets.iter().zip(fields) {
            if *name != f.name || *components != f.components || f.values.len() != ny * nx * components {
                return Err(hdf5::Error::from(format!(
                    "field {} of frame {k}: {} values of {} components, the file's {name} takes {} of {components}",
                    f.name,
                    f.values.len(),
                    f.components,
                    ny * nx * components
                )));
            }
            if *components == 1 {
                ds.resize([k + 1, ny, nx])?;
                ds.write_slice(ArrayView3::from_shape((1, ny, nx), f.values)?, s![k..k + 1, .., ..])?;
            } else {
                ds.resize([k + 1, ny, nx, *components])?;
                ds.write_slice(
                    ArrayView4::from_shape((1, ny, nx, *components), f.values)?,
                    s![k..k + 1, .., .., ..],
                )?;
            }
        }
        self.time.resize([k + 1])?;
        self.time.write_slice(&[t], s![k..k + 1])?;
        self.frames += 1;
        Ok(())
    }

    /// Marks the file complete, closes it and gives it its final name.
    pub fn finish(self) -> Result<PathBuf> {
        let FieldWriter {
            file,
            path,
            partial,
            time,
            datasets,
            ..
        } = self;
        set_scalar(&file, "complete", 1u8)?;
        file.flush()?;
        drop((time, datasets, file));
        crate::rename_into_place(&partial, &path)
            .map_err(|e| hdf5::Error::from(format!("cannot rename {} to it: {e}", partial.display())))?;
        Ok(path)
    }
}

/// A field file opened for reading.
pub struct FieldFile {
    file: File,
    pub grid: FieldGrid,
    pub times: Vec<f64>,
}

impl FieldFile {
    /// Opens a complete field file; a file whose `complete` is not 1 (a
    /// writer that died) is refused.
    pub fn open(path: &Path) -> Result<FieldFile> {
        let file = File::open(path)?;
        if file.attr("complete")?.read_scalar::<u8>()? != 1 {
            return Err(hdf5::Error::from(format!(
                "{}: not a complete field file",
                path.display()
            )));
        }
        let g = file.group("grid")?;
        let f = |name: &str| g.attr(name).and_then(|a| a.read_scalar::<f64>());
        let u = |name: &str| g.attr(name).and_then(|a| a.read_scalar::<u64>());
        let grid = FieldGrid {
            x0: f("x0")?,
            y0: f("y0")?,
            cell: f("cell")?,
            nx: u("nx")? as usize,
            ny: u("ny")? as usize,
        };
        let times = file.dataset("time")?.read_raw::<f64>()?;
        Ok(FieldFile { file, grid, times })
    }

    /// The values of field `name` in frame `k` (cell-major, components innermost).
    pub fn field(&self, name: &str, k: usize) -> Result<Vec<f64>> {
        let ds = self.file.dataset(&format!("fields/{name}"))?;
        let shape = ds.shape();
        if k >= shape.first().copied().unwrap_or(0) {
            return Err(hdf5::Error::from(format!(
                "field {name}: no frame {k} (the file holds {})",
                self.times.len()
            )));
        }
        let values = match shape.len() {
            3 => {
                ds.read_slice::<f64, _, ndarray::Ix3>(s![k..k + 1, .., ..])?
                    .into_raw_vec_and_offset()
                    .0
            }
            4 => {
                ds.read_slice::<f64, _, ndarray::Ix4>(s![k..k + 1, .., .., ..])?
                    .into_raw_vec_and_offset()
                    .0
            }
            n => {
                return Err(hdf5::Error::from(format!(
                    "field {name} has {n} dimensions, not 3 or 4"
                )));
            }
        };
        Ok(values)
    }

    /// The names of the file's fields.
    pub fn names(&self) -> Result<Vec<String>> {
        self.file.group("fields")?.member_names()
    }

    /// A text root attribute (`source`, `kernel`, …).
    pub fn text(&self, name: &str) -> Result<String> {
        Ok(self.file.attr(name)?.read_scalar::<VarLenUnicode>()?.to_string())
    }

    /// A numeric root attribute (`kernel_width`, `kernel_cutoff`, …).
    pub fn number(&self, name: &str) -> Result<f64> {
        self.file.attr(name)?.read_scalar::<f64>()
    }
}

/// The two ParaView sidecars of a field file (`.xdmf` for the Xdmf3
/// reader, `.xdmf2` for the legacy one, as for recordings): a temporal
/// collection of grids (one node thick along z, so that ParaView puts them
/// in the x–y plane) whose nodes are the cell centres, every field a
/// node attribute, vectors and tensors as one scalar per component
/// (`velocity_x`, `stress_xy`, …).
pub fn write_sidecars(h5: &Path, grid: FieldGrid, times: &[f64], fields: &[(&str, usize)]) -> std::io::Result<()> {
    let (xdmf3, xdmf2) = crate::xdmf::sidecar_paths(h5);
    let name = h5.file_name().unwrap_or_default().to_string_lossy().into_owned();
    for (path, pipe) in [(xdmf3, true), (xdmf2, false)] {
        let text = sidecar_text(&name, grid, times, fields, pipe);
        let partial = partial_path(&path);
        std::fs::write(&partial, text)?;
        crate::rename_into_place(&partial, &path)?;
    }
    Ok(())
}

fn component_names(components: usize) -> &'static [&'static str] {
    match components {
        1 => &[""],
        2 => &["_x", "_y"],
        _ => &["_xx", "_xy", "_yy"],
    }
}

fn sidecar_text(file: &str, grid: FieldGrid, times: &[f64], fields: &[(&str, usize)], pipe: bool) -> String {
    use std::fmt::Write as _;
    let (nx, ny, frames) = (grid.nx, grid.ny, times.len());
    let mut out = String::from(
        "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n\
         <Grid Name=\"fields\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
    );
    for (k, t) in times.iter().enumerate() {
        let _ = writeln!(
            out,
            "<Grid Name=\"frame {k}\" GridType=\"Uniform\">\n<Time Value=\"{t:e}\"/>\n\
             <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"1 {ny} {nx}\"/>\n\
             <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\
             <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">0 {:e} {:e}</DataItem>\
             <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">1 {:e} {:e}</DataItem>\
             </Geometry>",
            grid.y0 + 0.5 * grid.cell,
            grid.x0 + 0.5 * grid.cell,
            grid.cell,
            grid.cell
        );
        for &(field, components) in fields {
            for (c, suffix) in component_names(components).iter().enumerate() {
                let (start, shape) = if components == 1 {
                    (format!("{k} 0 0"), format!("{frames} {ny} {nx}"))
                } else {
                    (format!("{k} 0 0 {c}"), format!("{frames} {ny} {nx} {components}"))
                };
                let rank = if components == 1 { 3 } else { 4 };
                let ones = vec!["1"; rank].join(" ");
                let count = if components == 1 {
                    format!("1 {ny} {nx}")
                } else {
                    format!("1 {ny} {nx} 1")
                };
                let _ = write!(
                    out,
                    "<Attribute Name=\"{field}{suffix}\" AttributeType=\"Scalar\" Center=\"Node\">"
                );
                if pipe {
                    let _ = write!(
                        out,
                        "<DataItem Dimensions=\"1 {ny} {nx}\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">\
                         {file}:/fields/{field}|{start}:{ones}:{count}:{shape}</DataItem>"
                    );
                } else {
                    let _ = write!(
                        out,
                        "<DataItem ItemType=\"HyperSlab\" Dimensions=\"1 {ny} {nx}\" Type=\"HyperSlab\">\
                         <DataItem Dimensions=\"3 {rank}\" Format=\"XML\">{start} {ones} {count}</DataItem>\
                         <DataItem Dimensions=\"{shape}\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">\
                         {file}:/fields/{field}</DataItem></DataItem>"
                    );
                }
                out += "</Attribute>\n";
            }
        }
        out += "</Grid>\n";
    }
    out += "</Grid>\n</Domain>\n</Xdmf>\n";
    out
}
