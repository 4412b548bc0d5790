//! Writes the first frame of a recording (the column as placed, before
//! settling) as a LAMMPS data file for `atom_style sphere` in 2D, so that
//! LAMMPS starts from the very discs `sim` started from (bench/peer.sh):
//!
//! ```text
//! cargo run --release -p sim --example lammps_data -- RUN.h5 OUT.data [DENSITY]
//! ```
//!
//! Each line is `id type diameter density x y z`; the density (8 by
//! default, as the scenes) makes LAMMPS give each disc the mass of a sphere,
//! (4/3)·π·r³·ρ, like `sim`. The box spans ±200 in x and −1…100 in y
//! (fixed boundaries, wide enough for the runout of the bench column).

use std::io::Write;
use std::path::Path;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    anyhow::ensure!(args.len() >= 2, "usage: lammps_data RUN.h5 OUT.data [DENSITY]");
    let density: f64 = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(8.0);
    let rec = schemas::Recording::open(Path::new(&args[0]))?;
    anyhow::ensure!(
        rec.statics.discs_per_grain == 1,
        "{}: the peer comparison is for discs (N_l = 1)",
        args[0]
    );
    let frame = rec.frame(0, false)?;
    let radius = &rec.statics.radius;
    let mut out = std::io::BufWriter::new(std::fs::File::create(&args[1])?);
    writeln!(out, "LAMMPS data file: first frame of {}\n", args[0])?;
    writeln!(out, "{} atoms\n1 atom types\n", radius.len())?;
    writeln!(out, "-200 200 xlo xhi\n-1 100 ylo yhi\n-0.5 0.5 zlo zhi\n")?;
    writeln!(out, "Atoms # sphere\n")?;
    for (k, r) in radius.iter().enumerate() {
        let (x, y) = (frame.disc_position[2 * k], frame.disc_position[2 * k + 1]);
        writeln!(out, "{} 1 {:.17e} {density} {:.17e} {:.17e} 0", k + 1, 2.0 * r, x, y)?;
    }
    out.flush()?;
    Ok(())
}
