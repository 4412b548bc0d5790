//! Trajectory divergence between recordings of the same run at different
//! time steps: for each FILE, the RMS and largest distance of its discs
//! from those of REFERENCE at the last frame of each, and the two frames'
//! times (bench work–precision probes):
//!
//! ```text
//! cargo run --release -p sim --example divergence -- REFERENCE.h5 FILE.h5...
//! ```

use std::path::Path;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    anyhow::ensure!(args.len() >= 2, "usage: divergence REFERENCE.h5 FILE.h5...");
    let last = |p: &str| -> anyhow::Result<schemas::Frame> {
        let rec = schemas::Recording::open(Path::new(p))?;
        let k = rec
            .frames()
            .checked_sub(1)
            .ok_or_else(|| anyhow::anyhow!("{p}: no frame"))?;
        Ok(rec.frame(k, false)?)
    };
    let reference = last(&args[0])?;
    println!("file\ttime\treference_time\trms_distance\tmax_distance");
    for p in &args[1..] {
        let f = last(p)?;
        anyhow::ensure!(
            f.disc_position.len() == reference.disc_position.len(),
            "{p}: another number of discs than {}",
            args[0]
        );
        let d2: Vec<f64> = f
            .disc_position
            .chunks(2)
            .zip(reference.disc_position.chunks(2))
            .map(|(a, b)| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2))
            .collect();
        let rms = (d2.iter().sum::<f64>() / d2.len() as f64).sqrt();
        let max = d2.iter().copied().fold(0.0, f64::max).sqrt();
        println!("{p}\t{}\t{}\t{rms:.3e}\t{max:.3e}", f.time, reference.time);
    }
    Ok(())
}
