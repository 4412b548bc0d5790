//! Final-state CSV (until the HDF5 recorder lands): one row per disc, and
//! a summary file beside it. Both are written to a temporary name and
//! renamed, so a file under the final name is always complete.

use std::io::Write;
use std::path::Path;

use crate::engine::world::World;
use crate::run::column::Outcome;

/// Writes `path` atomically (temporary file, then rename).
pub fn write_atomically(path: &Path, body: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> std::io::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = path.with_extension("partial");
    {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        body(&mut f)?;
        f.flush()?;
    }
    schemas::rename_into_place(&tmp, path)
}

/// Final state of every disc: disc, grain, x, y, radius, vx, vy, theta, omega.
pub fn write_final_state(path: &Path, world: &World) -> std::io::Result<()> {
    write_atomically(path, |f| {
        let header: Vec<&str> = schemas::FINAL_STATE_COLUMNS.iter().map(|(name, _)| *name).collect();
        writeln!(f, "{}", header.join(","))?;
        // Rows in id order: row i is the disc of id i.
        let p = world.disc_positions_by_id();
        let v = world.disc_velocities_now();
        let d = &world.discs;
        let ids = world.numbering();
        let mut internal_of = Vec::new();
        crate::engine::numbering::invert(&ids.disc_id, &mut internal_of);
        for (i, &k) in internal_of.iter().enumerate() {
            let k = k as usize;
            let g = d.grain[k] as usize;
            writeln!(
                f,
                "{i},{},{:.17e},{:.17e},{:.17e},{:.17e},{:.17e},{:.17e},{:.17e}",
                ids.grain_id[g],
                p[2 * i],
                p[2 * i + 1],
                d.radius[k],
                v[2 * i],
                v[2 * i + 1],
                world.grains.theta[g],
                world.grains.omega[g]
            )?;
        }
        Ok(())
    })
}

/// The closing summary as TOML.
pub fn summary_toml(o: &Outcome, scene_text: &str) -> String {
    format!(
        "# Summary of a completed column run (lengths in the scene's unit, times in its time unit)\n\
         grains = {}\ndiscs = {}\ndiscs_per_grain = {}\nhalf_width = {}\ninitial_height = {}\naspect_ratio = {}\n\
         runout = {}\nrunout_over_r0 = {}\nfinal_height = {}\nfinal_height_over_r0 = {}\n\
         preparation_time = {}\npreparation_stop = \"{}\"\ncollapse_time = {}\ncollapse_stop = \"{}\"\n\
         dt = {}\nsteps = {}\nwall_seconds = {}\nparticle_steps_per_second = {}\n\n[scene]\n{}",
        o.grains,
        o.discs,
        o.discs_per_grain,
        o.half_width,
        o.initial_height,
        o.aspect_ratio,
        o.runout,
        o.runout / o.half_width,
        o.final_height,
        o.final_height / o.half_width,
        o.preparation.map_or(0.0, |p| p.duration),
        o.preparation
            .map_or("prepared in an earlier run", |p| p.reason.describe()),
        o.collapse.duration,
        o.collapse.reason.describe(),
        o.dt,
        o.steps,
        o.wall_seconds,
        o.particle_steps_per_second,
        scene_text.lines().map(|l| format!("# {l}\n")).collect::<String>()
    )
}
