//! XDMF sidecars: XML beside the HDF5 file that points ParaView at its
//! datasets without copying them. Discs are points (radius, grain, velocity,
//! orientation for N_l = 1), contacts line segments between disc centres with
//! their forces (force chains), rods polylines through their discs; each a
//! temporal collection. Two dialects, because ParaView 5.11's two readers
//! need different files:
//!
//! - `<file>.xdmf2`, for the legacy "XDMF Reader": frames selected with
//!   `ItemType="HyperSlab"` data items;
//! - `<file>.xdmf`, for the "Xdmf3 Reader": frames selected with the
//!   `path|start:stride:count:shape` syntax and an explicit point list for
//!   the Polyvertex topology (Xdmf3 crashes on HyperSlab geometry).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::layout;

/// One written frame, as the sidecars see it.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameIndex {
    pub time: f64,
    /// (first row, rows) of its disc–disc contacts, when recorded.
    pub contacts: Option<(u64, u64)>,
}

/// What the sidecars reference.
#[derive(Clone, Debug, PartialEq)]
pub struct SidecarInfo {
    pub discs: usize,
    pub grains: usize,
    pub discs_per_grain: usize,
    /// Rows of the flat contact datasets.
    pub contact_rows: usize,
    /// The contacts carry [`layout::ROLLING_TORQUE`] (runs with rolling resistance).
    pub rolling_torque: bool,
    pub frames: Vec<FrameIndex>,
}

#[derive(Clone, Copy, PartialEq)]
enum Dialect {
    /// Legacy reader: HyperSlab data items.
    HyperSlab,
    /// Xdmf3: `path|start:stride:count:shape`.
    Pipe,
}

/// The two sidecar paths of a recording: (`.xdmf` for Xdmf3, `.xdmf2` legacy).
pub fn sidecar_paths(h5: &Path) -> (PathBuf, PathBuf) {
    (h5.with_extension("xdmf"), h5.with_extension("xdmf2"))
}

/// Writes both sidecars (each to a temporary name, then renamed), every
/// frame rendered anew (see [`Sidecars`] for a recording that grows).
pub fn write_sidecars(h5: &Path, info: &SidecarInfo) -> std::io::Result<()> {
    Sidecars::default().write(h5, info)
}

/// A dimension of a dataset's shape as the text gives it: fixed, or one
/// that grows as frames are written, left as a marker in the text kept
/// between flushes and filled in when the sidecar is written ([`fill`]).
#[derive(Clone, Copy)]
enum Extent {
    Fixed(u64),
    Frames,
    ContactRows,
}

/// Starts a marker in kept text; the next character says which extent.
const MARK: char = '\u{1}';

/// A selection of a dataset: `count` elements from `start` along each
/// axis (stride 1) of a dataset of shape `shape`.
struct Slab<'a> {
    start: &'a [u64],
    count: &'a [u64],
    shape: &'a [Extent],
}

/// The selection `slab` of the dataset `path` (of number type `number`) in `file`.
fn selected(out: &mut String, file: &str, path: &str, number: &str, slab: Slab, dialect: Dialect) {
    let Slab { start, count, shape } = slab;
    let join = |v: &[u64]| v.iter().map(u64::to_string).collect::<Vec<_>>().join(" ");
    let rank = shape.len();
    let ones = vec![1u64; rank];
    let shape = shape
        .iter()
        .map(|e| match e {
            Extent::Fixed(v) => v.to_string(),
            Extent::Frames => format!("{MARK}F"),
            Extent::ContactRows => format!("{MARK}R"),
        })
        .collect::<Vec<_>>()
        .join(" ");
    let (nt, precision) = number_type(number);
    match dialect {
        Dialect::HyperSlab => {
            let _ = writeln!(
                out,
                "<DataItem ItemType=\"HyperSlab\" Dimensions=\"{}\" Type=\"HyperSlab\">\
                 <DataItem Dimensions=\"3 {rank}\" Format=\"XML\">{} {} {}</DataItem>\
                 <DataItem Dimensions=\"{}\" NumberType=\"{nt}\" Precision=\"{precision}\" Format=\"HDF\">{file}:/{path}</DataItem>\
                 </DataItem>",
                join(count),
                join(start),
                join(&ones),
                join(count),
                shape
            );
        }
        Dialect::Pipe => {
            let _ = writeln!(
                out,
                "<DataItem Dimensions=\"{}\" NumberType=\"{nt}\" Precision=\"{precision}\" Format=\"HDF\">{file}:/{path}|{}:{}:{}:{}</DataItem>",
                join(count),
                join(start),
                join(&ones),
                join(count),
                shape
            );
        }
    }
}

/// A whole dataset.
fn whole(out: &mut String, file: &str, path: &str, number: &str, shape: &[u64]) {
    let (nt, precision) = number_type(number);
    let dims = shape.iter().map(u64::to_string).collect::<Vec<_>>().join(" ");
    let _ = writeln!(
        out,
        "<DataItem Dimensions=\"{dims}\" NumberType=\"{nt}\" Precision=\"{precision}\" Format=\"HDF\">{file}:/{path}</DataItem>"
    );
}

fn number_type(number: &str) -> (&'static str, u8) {
    match number {
        "f64" => ("Float", 8),
        "u32" => ("UInt", 4),
        "u8" => ("UChar", 1),
        other => unreachable!("no XDMF type for {other}"),
    }
}

/// The text of each collection's frames rendered so far, in one dialect.
#[derive(Clone, Debug, Default)]
struct Rendered {
    discs: String,
    contacts: String,
    rods: String,
}

/// Both sidecars of one recording, kept between flushes: each write
/// renders only the frames added since the last and fills in the extents
/// that grew (before, every flush rendered every frame: 25–35 ms for the
/// 1116 frames of the benchmark's collapse).
#[derive(Clone, Debug, Default)]
pub struct Sidecars {
    /// The frames rendered, as they were then: should one have changed
    /// since (the time origin moves to wall removal), all are rendered anew.
    frames: Vec<FrameIndex>,
    /// The text's file name, discs, grains and discs per grain.
    sizes: (String, usize, usize, usize),
    rendered: [Rendered; 2],
}

impl Sidecars {
    /// Writes both sidecars of `h5` for `info` (each to a temporary name,
    /// then renamed), rendering the frames not rendered before.
    pub fn write(&mut self, h5: &Path, info: &SidecarInfo) -> std::io::Result<()> {
        let name = h5
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let sizes = (name.clone(), info.discs, info.grains, info.discs_per_grain);
        let kept = self.frames.len();
        if sizes != self.sizes || info.frames.get(..kept) != Some(&self.frames[..]) {
            *self = Sidecars {
                sizes,
                ..Sidecars::default()
            };
        }
        let from = self.frames.len();
        let (xdmf3, xdmf2) = sidecar_paths(h5);
        for ((path, dialect), rendered) in [(xdmf3, Dialect::Pipe), (xdmf2, Dialect::HyperSlab)]
            .into_iter()
            .zip(&mut self.rendered)
        {
            for k in from..info.frames.len() {
                render_frame(rendered, &name, info, k, dialect);
            }
            let text = assemble(rendered, info, dialect);
            let tmp = path.with_extension("xdmf.partial");
            std::fs::write(&tmp, text)?;
            crate::rename_into_place(&tmp, &path)?;
        }
        self.frames.extend_from_slice(&info.frames[from..]);
        Ok(())
    }
}

/// `text` with its markers replaced by the extents of `info`.
fn fill(out: &mut String, text: &str, info: &SidecarInfo) {
    let mut pieces = text.split(MARK);
    out.push_str(pieces.next().unwrap_or_default());
    for piece in pieces {
        let mut chars = piece.chars();
        let value = match chars.next() {
            Some('F') => info.frames.len(),
            _ => info.contact_rows,
        };
        let _ = write!(out, "{value}");
        out.push_str(chars.as_str());
    }
}

/// The whole sidecar from the frames rendered.
fn assemble(rendered: &Rendered, info: &SidecarInfo, dialect: Dialect) -> String {
    let mut out = String::with_capacity(rendered.discs.len() + rendered.contacts.len() + rendered.rods.len() + 512);
    out.push_str("<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n");
    let version = if dialect == Dialect::Pipe { "3.0" } else { "2.0" };
    let _ = writeln!(
        out,
        "<Xdmf Version=\"{version}\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n<Domain>"
    );
    out.push_str("<Grid Name=\"discs\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
    fill(&mut out, &rendered.discs, info);
    out.push_str("</Grid>\n");
    if !rendered.contacts.is_empty() {
        out.push_str("<Grid Name=\"contacts\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
        fill(&mut out, &rendered.contacts, info);
        out.push_str("</Grid>\n");
    }
    if info.discs_per_grain > 1 {
        out.push_str("<Grid Name=\"rods\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
        fill(&mut out, &rendered.rods, info);
        out.push_str("</Grid>\n");
    }
    out.push_str("</Domain>\n</Xdmf>\n");
    out
}

/// Frame `k`'s grids: discs as points, its contacts as segments between disc
/// centres (when it has any), rods as polylines through their discs.
fn render_frame(rendered: &mut Rendered, file: &str, info: &SidecarInfo, k: usize, dialect: Dialect) {
    let n = info.discs as u64;
    let g = info.grains as u64;
    let nl = info.discs_per_grain as u64;
    let f = &info.frames[k];
    let k = k as u64;
    // A frame's (x, y) per disc of a time-dependent disc dataset.
    let disc_pairs = |out: &mut String, path: &str| {
        selected(
            out,
            file,
            path,
            "f64",
            Slab {
                start: &[k, 0, 0],
                count: &[1, n, 2],
                shape: &[Extent::Frames, Extent::Fixed(n), Extent::Fixed(2)],
            },
            dialect,
        );
    };
    let position = format!("{}/position/value", layout::DISCS);
    let geometry = |out: &mut String| {
        out.push_str("<Geometry GeometryType=\"XY\">\n");
        disc_pairs(out, &position);
        out.push_str("</Geometry>\n");
    };

    // Discs as points.
    let out = &mut rendered.discs;
    let _ = writeln!(
        out,
        "<Grid Name=\"discs {k}\" GridType=\"Uniform\">\n<Time Value=\"{:e}\"/>",
        f.time
    );
    match dialect {
        Dialect::HyperSlab => {
            let _ = writeln!(
                out,
                "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{n}\" NodesPerElement=\"1\"/>"
            );
        }
        Dialect::Pipe => {
            let _ = writeln!(
                out,
                "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{n}\" NodesPerElement=\"1\">"
            );
            whole(out, file, &format!("{}/id", layout::DISCS), "u32", &[n]);
            out.push_str("</Topology>\n");
        }
    }
    geometry(out);
    for (name, path, number) in [
        ("radius", format!("{}/radius", layout::DISCS), "f64"),
        ("grain", format!("{}/grain", layout::DISCS), "u32"),
    ] {
        let _ = writeln!(
            out,
            "<Attribute Name=\"{name}\" AttributeType=\"Scalar\" Center=\"Node\">"
        );
        whole(out, file, &path, number, &[n]);
        out.push_str("</Attribute>\n");
    }
    out.push_str("<Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n");
    disc_pairs(out, &format!("{}/velocity/value", layout::DISCS));
    out.push_str("</Attribute>\n");
    let per_grain = [Extent::Frames, Extent::Fixed(g)];
    if nl == 1 {
        for name in ["orientation", "angular_velocity"] {
            let _ = writeln!(
                out,
                "<Attribute Name=\"{name}\" AttributeType=\"Scalar\" Center=\"Node\">"
            );
            let path = format!("{}/{name}/value", layout::GRAINS);
            selected(
                out,
                file,
                &path,
                "f64",
                Slab {
                    start: &[k, 0],
                    count: &[1, g],
                    shape: &per_grain,
                },
                dialect,
            );
            out.push_str("</Attribute>\n");
        }
    }
    out.push_str("</Grid>\n");

    // Contacts as segments between disc centres.
    if let Some((first, count)) = f.contacts.filter(|c| c.1 > 0) {
        let out = &mut rendered.contacts;
        let _ = writeln!(
            out,
            "<Grid Name=\"contacts {k}\" GridType=\"Uniform\">\n<Time Value=\"{:e}\"/>",
            f.time
        );
        let _ = writeln!(
            out,
            "<Topology TopologyType=\"Polyline\" NumberOfElements=\"{count}\" NodesPerElement=\"2\">"
        );
        let pair = format!("{}/pair", layout::CONTACTS);
        selected(
            out,
            file,
            &pair,
            "u32",
            Slab {
                start: &[first, 0],
                count: &[count, 2],
                shape: &[Extent::ContactRows, Extent::Fixed(2)],
            },
            dialect,
        );
        out.push_str("</Topology>\n");
        geometry(out);
        let rolling = info.rolling_torque.then_some(layout::ROLLING_TORQUE);
        for (name, _) in layout::CONTACT_FIELDS.iter().take(3).chain(rolling.as_ref()) {
            let _ = writeln!(
                out,
                "<Attribute Name=\"{name}\" AttributeType=\"Scalar\" Center=\"Cell\">"
            );
            let path = format!("{}/{name}", layout::CONTACTS);
            selected(
                out,
                file,
                &path,
                "f64",
                Slab {
                    start: &[first],
                    count: &[count],
                    shape: &[Extent::ContactRows],
                },
                dialect,
            );
            out.push_str("</Attribute>\n");
        }
        out.push_str("<Attribute Name=\"sliding\" AttributeType=\"Scalar\" Center=\"Cell\">\n");
        let path = format!("{}/sliding", layout::CONTACTS);
        selected(
            out,
            file,
            &path,
            "u8",
            Slab {
                start: &[first],
                count: &[count],
                shape: &[Extent::ContactRows],
            },
            dialect,
        );
        out.push_str("</Attribute>\n</Grid>\n");
    }

    // Rods as polylines through their discs.
    if nl > 1 {
        let out = &mut rendered.rods;
        let _ = writeln!(
            out,
            "<Grid Name=\"rods {k}\" GridType=\"Uniform\">\n<Time Value=\"{:e}\"/>",
            f.time
        );
        let _ = writeln!(
            out,
            "<Topology TopologyType=\"Polyline\" NumberOfElements=\"{g}\" NodesPerElement=\"{nl}\">"
        );
        whole(out, file, &format!("{}/rod_polyline", layout::GRAINS), "u32", &[g, nl]);
        out.push_str("</Topology>\n");
        geometry(out);
        for name in ["orientation", "angular_velocity"] {
            let _ = writeln!(
                out,
                "<Attribute Name=\"{name}\" AttributeType=\"Scalar\" Center=\"Cell\">"
            );
            let path = format!("{}/{name}/value", layout::GRAINS);
            selected(
                out,
                file,
                &path,
                "f64",
                Slab {
                    start: &[k, 0],
                    count: &[1, g],
                    shape: &per_grain,
                },
                dialect,
            );
            out.push_str("</Attribute>\n");
        }
        out.push_str("</Grid>\n");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info(frames: usize, discs_per_grain: usize, shift: f64) -> SidecarInfo {
        let frames: Vec<FrameIndex> = (0..frames)
            .map(|k| FrameIndex {
                time: 0.5 * k as f64 - shift,
                contacts: (k % 3 != 1).then_some((10 * k as u64, (k % 4) as u64)),
            })
            .collect();
        SidecarInfo {
            discs: 6,
            grains: 6 / discs_per_grain,
            discs_per_grain,
            contact_rows: 10 * frames.len(),
            rolling_torque: false,
            frames,
        }
    }

    fn read(h5: &Path) -> (String, String) {
        let (a, b) = sidecar_paths(h5);
        (std::fs::read_to_string(a).unwrap(), std::fs::read_to_string(b).unwrap())
    }

    /// Sidecars kept between writes, frames added in steps and the time
    /// origin moved once, give the text of sidecars rendered whole from the
    /// final index; and that text has the grown extents, no marker.
    #[test]
    fn kept_sidecars_equal_sidecars_rendered_whole() {
        let dir = std::env::temp_dir().join(format!("xdmf-kept-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for discs_per_grain in [1, 3] {
            let (kept, whole) = (dir.join("kept.h5"), dir.join("whole.h5"));
            let mut sidecars = Sidecars::default();
            for (frames, shift) in [(1, 0.0), (4, 0.0), (4, 2.0), (9, 2.0), (9, 2.0), (12, 2.0)] {
                sidecars.write(&kept, &info(frames, discs_per_grain, shift)).unwrap();
            }
            write_sidecars(&whole, &info(12, discs_per_grain, 2.0)).unwrap();
            let (a, b) = (read(&kept), read(&whole));
            assert_eq!(a.0.replace("kept.h5", "whole.h5"), b.0);
            assert_eq!(a.1.replace("kept.h5", "whole.h5"), b.1);
            assert!(!b.0.contains(MARK) && !b.1.contains(MARK));
            assert!(b.0.contains("|11 0 0:1 1 1:1 6 2:12 6 2<"), "the grown frame count");
            assert!(b.1.contains("<DataItem Dimensions=\"120\""), "the grown contact rows");
            assert!(b.0.contains("<Time Value=\"-2e0\"/>"), "the moved origin");
            // Kept text names its file: written for another, it is rendered anew.
            let other = dir.join("other.h5");
            sidecars.write(&other, &info(12, discs_per_grain, 2.0)).unwrap();
            assert_eq!(read(&other).0.replace("other.h5", "whole.h5"), b.0);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
