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

/// Writes both sidecars (each to a temporary name, then renamed).
pub fn write_sidecars(h5: &Path, info: &SidecarInfo) -> std::io::Result<()> {
    let name = h5
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let (xdmf3, xdmf2) = sidecar_paths(h5);
    for (path, dialect) in [(xdmf3, Dialect::Pipe), (xdmf2, Dialect::HyperSlab)] {
        let text = render(&name, info, dialect);
        let tmp = path.with_extension("xdmf.partial");
        std::fs::write(&tmp, text)?;
        std::fs::rename(&tmp, &path)?;
    }
    Ok(())
}

/// A selection `start`, `count` (stride 1) of a dataset of shape `shape`.
#[allow(clippy::too_many_arguments)]
fn selected(
    out: &mut String,
    file: &str,
    path: &str,
    number: &str,
    start: &[u64],
    count: &[u64],
    shape: &[u64],
    dialect: Dialect,
) {
    let join = |v: &[u64]| v.iter().map(u64::to_string).collect::<Vec<_>>().join(" ");
    let (nt, precision) = number_type(number);
    match dialect {
        Dialect::HyperSlab => {
            let rank = shape.len();
            let ones = vec![1u64; rank];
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
                join(shape)
            );
        }
        Dialect::Pipe => {
            let ones = vec![1u64; shape.len()];
            let _ = writeln!(
                out,
                "<DataItem Dimensions=\"{}\" NumberType=\"{nt}\" Precision=\"{precision}\" Format=\"HDF\">{file}:/{path}|{}:{}:{}:{}</DataItem>",
                join(count),
                join(start),
                join(&ones),
                join(count),
                join(shape)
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

fn render(file: &str, info: &SidecarInfo, dialect: Dialect) -> String {
    let n = info.discs as u64;
    let g = info.grains as u64;
    let nl = info.discs_per_grain as u64;
    let frames = info.frames.len() as u64;
    let mut out = String::new();
    out.push_str("<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n");
    let version = if dialect == Dialect::Pipe { "3.0" } else { "2.0" };
    let _ = writeln!(
        out,
        "<Xdmf Version=\"{version}\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n<Domain>"
    );
    let position = format!("{}/position/value", layout::DISCS);
    let geometry = |out: &mut String, k: u64| {
        out.push_str("<Geometry GeometryType=\"XY\">\n");
        selected(
            out,
            file,
            &position,
            "f64",
            &[k, 0, 0],
            &[1, n, 2],
            &[frames, n, 2],
            dialect,
        );
        out.push_str("</Geometry>\n");
    };

    // Discs as points.
    out.push_str("<Grid Name=\"discs\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
    for (k, f) in info.frames.iter().enumerate() {
        let k = k as u64;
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
                whole(&mut out, file, &format!("{}/id", layout::DISCS), "u32", &[n]);
                out.push_str("</Topology>\n");
            }
        }
        geometry(&mut out, k);
        for (name, path, number) in [
            ("radius", format!("{}/radius", layout::DISCS), "f64"),
            ("grain", format!("{}/grain", layout::DISCS), "u32"),
        ] {
            let _ = writeln!(
                out,
                "<Attribute Name=\"{name}\" AttributeType=\"Scalar\" Center=\"Node\">"
            );
            whole(&mut out, file, &path, number, &[n]);
            out.push_str("</Attribute>\n");
        }
        out.push_str("<Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n");
        let velocity = format!("{}/velocity/value", layout::DISCS);
        selected(
            &mut out,
            file,
            &velocity,
            "f64",
            &[k, 0, 0],
            &[1, n, 2],
            &[frames, n, 2],
            dialect,
        );
        out.push_str("</Attribute>\n");
        if nl == 1 {
            for name in ["orientation", "angular_velocity"] {
                let _ = writeln!(
                    out,
                    "<Attribute Name=\"{name}\" AttributeType=\"Scalar\" Center=\"Node\">"
                );
                let path = format!("{}/{name}/value", layout::GRAINS);
                selected(&mut out, file, &path, "f64", &[k, 0], &[1, g], &[frames, g], dialect);
                out.push_str("</Attribute>\n");
            }
        }
        out.push_str("</Grid>\n");
    }
    out.push_str("</Grid>\n");

    // Contacts as segments between disc centres.
    let recorded: Vec<(u64, &FrameIndex, u64, u64)> = info
        .frames
        .iter()
        .enumerate()
        .filter_map(|(k, f)| f.contacts.filter(|c| c.1 > 0).map(|(a, c)| (k as u64, f, a, c)))
        .collect();
    if !recorded.is_empty() {
        let rows = info.contact_rows as u64;
        out.push_str("<Grid Name=\"contacts\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
        for (k, f, first, count) in recorded {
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
                &mut out,
                file,
                &pair,
                "u32",
                &[first, 0],
                &[count, 2],
                &[rows, 2],
                dialect,
            );
            out.push_str("</Topology>\n");
            geometry(&mut out, k);
            for (name, _) in layout::CONTACT_FIELDS.iter().take(3) {
                let _ = writeln!(
                    out,
                    "<Attribute Name=\"{name}\" AttributeType=\"Scalar\" Center=\"Cell\">"
                );
                let path = format!("{}/{name}", layout::CONTACTS);
                selected(&mut out, file, &path, "f64", &[first], &[count], &[rows], dialect);
                out.push_str("</Attribute>\n");
            }
            out.push_str("<Attribute Name=\"sliding\" AttributeType=\"Scalar\" Center=\"Cell\">\n");
            let path = format!("{}/sliding", layout::CONTACTS);
            selected(&mut out, file, &path, "u8", &[first], &[count], &[rows], dialect);
            out.push_str("</Attribute>\n</Grid>\n");
        }
        out.push_str("</Grid>\n");
    }

    // Rods as polylines through their discs.
    if nl > 1 {
        out.push_str("<Grid Name=\"rods\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
        for (k, f) in info.frames.iter().enumerate() {
            let k = k as u64;
            let _ = writeln!(
                out,
                "<Grid Name=\"rods {k}\" GridType=\"Uniform\">\n<Time Value=\"{:e}\"/>",
                f.time
            );
            let _ = writeln!(
                out,
                "<Topology TopologyType=\"Polyline\" NumberOfElements=\"{g}\" NodesPerElement=\"{nl}\">"
            );
            whole(
                &mut out,
                file,
                &format!("{}/rod_polyline", layout::GRAINS),
                "u32",
                &[g, nl],
            );
            out.push_str("</Topology>\n");
            geometry(&mut out, k);
            for name in ["orientation", "angular_velocity"] {
                let _ = writeln!(
                    out,
                    "<Attribute Name=\"{name}\" AttributeType=\"Scalar\" Center=\"Cell\">"
                );
                let path = format!("{}/{name}/value", layout::GRAINS);
                selected(&mut out, file, &path, "f64", &[k, 0], &[1, g], &[frames, g], dialect);
                out.push_str("</Attribute>\n");
            }
            out.push_str("</Grid>\n");
        }
        out.push_str("</Grid>\n");
    }
    out.push_str("</Domain>\n</Xdmf>\n");
    out
}
