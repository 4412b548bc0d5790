//! Tabulates `bench/drift.sh`: for each law's long preparation of a pile
//! held between its walls (DIR/LAW.h5), from the first frame at which the
//! pile, having fallen, meets the robust rest thresholds (kinetic energy per grain below
//! rest.kinetic_energy·M̄·g·d̄ and every grain slower than
//! rest.speed·sqrt(g·d̄)) to the end: how far grains creep, the kinetic
//! energy and speed the pile keeps, how often it leaves rest again, and how
//! the energy budget, the elastic energy and the dissipation drift. Writes
//! DIR/table.md and prints it.
//!
//! cargo run --release -p analyze --example resting_drift -- DIR LAW…

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result, bail};
use schemas::Recording;

/// Times after the rest frame at which the creep is reported (time units).
const CREEP_AFTER: [f64; 3] = [10.0, 100.0, 1000.0];

struct Drift {
    law: String,
    steps: u64,
    dt: f64,
    rest_time: f64,
    span: f64,
    /// Largest grain displacement from the rest frame (d̄) at each of
    /// [`CREEP_AFTER`] and at the end.
    creep: Vec<f64>,
    /// Largest grain displacement from 10 time units after rest to the end (d̄).
    late_creep: f64,
    /// Largest kinetic energy per grain after rest (M̄·g·d̄) and at the end.
    kinetic_max: f64,
    kinetic_end: f64,
    /// Largest grain speed after rest (sqrt(g·d̄)).
    speed_max: f64,
    /// Time of the first frame at rest after the fall, and the frames
    /// between it and `rest_time` that miss the thresholds again.
    first_rest_time: f64,
    awake: usize,
    /// Budget change from the rest frame to the end (M̄·g·d̄ per grain), and
    /// relative to the energy dissipated before rest.
    budget_drift: f64,
    budget_relative: f64,
    /// Relative change of the elastic energy from the rest frame to the end.
    elastic_relative: f64,
    /// Work dissipated after rest (M̄·g·d̄ per grain).
    dissipated_after: f64,
    contacts: (u64, u64),
}

fn measure(path: &Path, law: &str) -> Result<Drift> {
    let rec = Recording::open(path)?;
    let scene = analyze::scene_of(&rec)?;
    let st = &rec.statics;
    let grains = st.grains();
    let mean_mass = st.grain_mass.iter().sum::<f64>() / grains as f64;
    let mean_diameter = 2.0 * st.radius.iter().sum::<f64>() / st.discs() as f64;
    let g = scene.material.gravity;
    let energy_unit = mean_mass * g * mean_diameter;
    let speed_unit = (g * mean_diameter).sqrt();
    let obs = rec.observables()?;
    // The preparation's frames only (the walls hold the pile); the run's
    // last frames belong to its collapse.
    let frames = rec.phases.iter().take_while(|&&p| p == 0).count();
    if frames < 3 {
        bail!(
            "{}: {frames} preparation frames, too few to measure a drift",
            path.display()
        );
    }
    let kinetic = |k: usize| (obs[k].kinetic_translation + obs[k].kinetic_rotation) / grains as f64 / energy_unit;
    let speed = |k: usize| -> Result<f64> {
        let v = rec.grain_values("velocity", k)?;
        Ok(v.chunks(2).map(|c| c[0].hypot(c[1])).fold(0.0, f64::max) / speed_unit)
    };
    let at_rest =
        |k: usize| -> Result<bool> { Ok(kinetic(k) < scene.rest.kinetic_energy && speed(k)? < scene.rest.speed) };
    // The placement starts at rest: look for rest after the fall began,
    // and for the frame from which the pile stays at rest for good.
    let mut still = Vec::with_capacity(frames);
    for k in 0..frames {
        still.push(at_rest(k)?);
    }
    let fall = still.iter().position(|&s| !s).unwrap_or(frames);
    let first_rest = (fall..frames)
        .find(|&k| still[k])
        .with_context(|| format!("{}: the pile never meets the rest thresholds", path.display()))?;
    let rest = (first_rest..frames)
        .rev()
        .take_while(|&k| still[k])
        .last()
        .with_context(|| format!("{}: the pile is not at rest in its last frame", path.display()))?;
    let between = |from: usize, k: usize| -> Result<f64> {
        let (x0, x) = (rec.grain_values("position", from)?, rec.grain_values("position", k)?);
        Ok(x.chunks(2)
            .zip(x0.chunks(2))
            .map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
            .fold(0.0, f64::max)
            / mean_diameter)
    };
    let t = &rec.times;
    let last = frames - 1;
    let mut creep = Vec::new();
    let after = |dt: f64| (rest..frames).find(|&k| t[k] - t[rest] >= dt).unwrap_or(last);
    for dt in CREEP_AFTER {
        creep.push(between(rest, after(dt))?);
    }
    creep.push(between(rest, last)?);
    let late_creep = between(after(CREEP_AFTER[0]), last)?;
    let (mut kinetic_max, mut speed_max) = (0.0f64, 0.0f64);
    for k in rest + 1..frames {
        kinetic_max = kinetic_max.max(kinetic(k));
        let s = speed(k)?;
        speed_max = speed_max.max(s);
    }
    let awake = (first_rest..rest).filter(|&k| !still[k]).count();
    let (o0, o1) = (&obs[rest], &obs[last]);
    let dissipated_before = o0.dissipated() - obs[0].dissipated();
    Ok(Drift {
        law: law.to_string(),
        steps: rec.steps[last] - rec.steps[0],
        dt: rec.provenance.dt,
        rest_time: t[rest] - t[0],
        span: t[last] - t[rest],
        creep,
        late_creep,
        kinetic_max,
        kinetic_end: kinetic(last),
        speed_max,
        first_rest_time: t[first_rest] - t[0],
        awake,
        budget_drift: (o1.budget() - o0.budget()) / grains as f64 / energy_unit,
        budget_relative: (o1.budget() - o0.budget()) / dissipated_before,
        elastic_relative: (o1.potential_elastic - o0.potential_elastic) / o0.potential_elastic,
        dissipated_after: (o1.dissipated() - o0.dissipated()) / grains as f64 / energy_unit,
        contacts: (o0.contacts, o1.contacts),
    })
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((dir, laws)) = args.split_first() else {
        bail!("usage: resting_drift DIR LAW…");
    };
    let dir = Path::new(dir);
    let mut md = String::from(
        "| law | steps | dt | first at rest | frames awake after | at rest for good after | span at rest | creep after 10 / 100 / 1000 / all (d̄) | creep from 10 to the end (d̄) | KE max / end (M̄gd̄ per grain) | speed max (√(gd̄)) | budget drift (M̄gd̄ per grain; of dissipated before rest) | elastic energy change | dissipated at rest (M̄gd̄ per grain) | contacts at rest → end |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for law in laws {
        let d = measure(&dir.join(format!("{law}.h5")), law)?;
        let creep: Vec<String> = d.creep.iter().map(|c| format!("{c:.1e}")).collect();
        writeln!(
            md,
            "| {} | {:.3e} | {:.4e} | {:.0} | {} | {:.0} | {:.0} | {} | {:.1e} | {:.1e} / {:.1e} | {:.1e} | {:+.1e}; {:+.1e} | {:+.1e} | {:.1e} | {} → {} |",
            d.law,
            d.steps as f64,
            d.dt,
            d.first_rest_time,
            d.awake,
            d.rest_time,
            d.span,
            creep.join(" / "),
            d.late_creep,
            d.kinetic_max,
            d.kinetic_end,
            d.speed_max,
            d.budget_drift,
            d.budget_relative,
            d.elastic_relative,
            d.dissipated_after,
            d.contacts.0,
            d.contacts.1
        )?;
    }
    std::fs::write(dir.join("table.md"), &md)?;
    print!("{md}");
    Ok(())
}
