//! The study's measurements of one run (MODEL.md §5.4), from its final
//! frame: runout R∞ as the study defines it (farthest disc edge from the
//! column centre x = 0), raw and normalised, a robust front on each side,
//! the final height H∞, the time to rest and the energy budget's closure.

use schemas::{ReadError, Recording, Status};

use crate::energy;
use crate::table::{Cell, Table};
use sim::run::scene::RollingKind;

/// How the robust front is found: discs are binned by centre on bins of
/// width `bin` from x = 0 outward; the deposit ends where `gap` or more of
/// empty width follows its last occupied bin, so a lone grain thrown off
/// beyond such a gap does not count.
#[derive(Clone, Copy, Debug, Default)]
pub struct FrontOptions {
    /// Bin width (L); the run's mean diameter d̄ when None.
    pub bin: Option<f64>,
    /// Empty width that ends the deposit (L); 2·d̄ when None (one empty bin
    /// happens inside a loose single layer).
    pub gap: Option<f64>,
}

impl FrontOptions {
    /// (bin, gap) for a run of mean diameter d̄.
    pub fn resolve(self, mean_diameter: f64) -> (f64, f64) {
        (
            self.bin.unwrap_or(mean_diameter),
            self.gap.unwrap_or(2.0 * mean_diameter),
        )
    }
}

/// One run's numbers (lengths in L, times in T).
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub file: String,
    pub status: String,
    pub grains: usize,
    pub discs_per_grain: u32,
    /// Contact law and μ of the recorded scene.
    pub law: sim::model::contact::law::LawKind,
    pub friction: f64,
    /// μ_r of the rolling resistance (0 without) and its model's name.
    pub rolling_friction: f64,
    pub rolling_model: String,
    /// α of the collapse (force per unit speed): `collapse.drag`, else `material.drag`.
    pub collapse_drag: f64,
    pub half_width: f64,
    pub initial_height: f64,
    pub aspect_ratio: f64,
    /// R∞: max |x_k| + r_k of the final frame.
    pub runout: f64,
    /// The study's own measure of the runout: max |X_g| over the grains'
    /// centres (of mass) in the final frame.
    pub runout_centre: f64,
    /// Robust fronts, as distances from x = 0, left and right.
    pub front_left: f64,
    pub front_right: f64,
    /// H∞: max y_k + r_k of the final frame.
    pub final_height: f64,
    /// Collapse time of the final frame.
    pub rest_time: f64,
    /// Collapse time of the frame the lengths are measured at (the final
    /// frame, or the one nearest the time asked for).
    pub time: f64,
    pub collapse_stop: String,
    /// Budget closure relative to the energy dissipated.
    pub energy_closure: f64,
    /// Which engine made the run, where and how (empty for older files).
    pub origin: schemas::Origin,
    /// When the run started (RFC 3339, UTC).
    pub created: String,
    /// Wall-clock time of the whole run, preparation included (s; NaN
    /// when the file does not say).
    pub wall_seconds: f64,
}

/// The outer edge of the deposit on one side (`sign` = +1 right, −1 left):
/// see [`FrontOptions`]. Inputs are disc centres (x, y) and radii.
pub fn front(x: &[f64], r: &[f64], sign: f64, (bin, gap): (f64, f64)) -> f64 {
    let side: Vec<(f64, f64)> = x
        .iter()
        .zip(r)
        .map(|(&x, &r)| (sign * x, r))
        .filter(|&(d, _)| d >= 0.0)
        .collect();
    if side.is_empty() {
        return 0.0;
    }
    let far = side.iter().map(|p| p.0).fold(0.0, f64::max);
    let bins = (far / bin) as usize + 1;
    let mut occupied = vec![false; bins];
    for &(d, _) in &side {
        occupied[((d / bin) as usize).min(bins - 1)] = true;
    }
    let gap_bins = (gap / bin).ceil().max(1.0) as usize;
    let (mut last, mut empty) = (0, 0);
    for (k, &o) in occupied.iter().enumerate() {
        if o {
            last = k;
            empty = 0;
        } else {
            empty += 1;
            if empty >= gap_bins {
                break;
            }
        }
    }
    let limit = (last + 1) as f64 * bin;
    side.iter()
        .filter(|&&(d, _)| d < limit)
        .map(|&(d, r)| d + r)
        .fold(0.0, f64::max)
}

/// The summary of a recording, from its final frame.
pub fn summarize(rec: &Recording, opts: FrontOptions) -> anyhow::Result<Summary> {
    summarize_at(rec, opts, None)
}

/// The summary of a recording with runout, fronts and height measured at
/// the collapse frame nearest collapse time `at` (the final frame when
/// `None`); the time to rest is always the final frame's.
pub fn summarize_at(rec: &Recording, opts: FrontOptions, at: Option<f64>) -> anyhow::Result<Summary> {
    let scene = crate::scene_of(rec)?;
    let path = rec.path().display().to_string();
    let last = rec.frames().checked_sub(1).ok_or_else(|| ReadError::Invalid {
        path: path.clone(),
        message: "the file holds no frame".into(),
    })?;
    let measured = match at {
        None => last,
        Some(t) => (0..rec.frames())
            .filter(|&k| rec.phases[k] == 1)
            .min_by(|&a, &b| (rec.times[a] - t).abs().total_cmp(&(rec.times[b] - t).abs()))
            .ok_or_else(|| anyhow::anyhow!("{path}: no collapse frame recorded, nothing to measure at t = {t}"))?,
    };
    let last_frame = rec.frame(last, false)?;
    let f = rec.frame(measured, false)?;
    let r = &rec.statics.radius;
    let x: Vec<f64> = f.disc_position.iter().step_by(2).copied().collect();
    let y: Vec<f64> = f.disc_position.iter().skip(1).step_by(2).copied().collect();
    let runout = x.iter().zip(r).map(|(x, r)| x.abs() + r).fold(f64::MIN, f64::max);
    let runout_centre = f
        .grain_position
        .iter()
        .step_by(2)
        .map(|x| x.abs())
        .fold(f64::MIN, f64::max);
    let final_height = y.iter().zip(r).map(|(y, r)| y + r).fold(f64::MIN, f64::max);
    let front_bins = opts.resolve(crate::motion::RunScale::of(rec)?.mean_diameter);
    let r0 = rec.provenance.half_width;
    let h0 = rec.summary.initial_height.unwrap_or(f64::NAN);
    let obs = rec.observables()?;
    let status = match &rec.status {
        Status::Running => "running (killed?)".to_string(),
        s => s.text(),
    };
    Ok(Summary {
        file: rec.path().display().to_string(),
        status,
        grains: rec.statics.grains(),
        discs_per_grain: rec.statics.discs_per_grain,
        law: scene.contact.law,
        friction: scene.contact.friction,
        rolling_friction: if scene.contact.rolling.model == RollingKind::None {
            0.0
        } else {
            scene.contact.rolling.friction
        },
        rolling_model: format!("{:?}", scene.contact.rolling.model).to_lowercase(),
        collapse_drag: scene.collapse.drag.unwrap_or(scene.material.drag),
        half_width: r0,
        initial_height: h0,
        aspect_ratio: h0 / r0,
        runout,
        runout_centre,
        front_left: front(&x, r, -1.0, front_bins),
        front_right: front(&x, r, 1.0, front_bins),
        final_height,
        rest_time: if last_frame.phase == 1 {
            last_frame.time
        } else {
            f64::NAN
        },
        time: if f.phase == 1 { f.time } else { f64::NAN },
        collapse_stop: rec.summary.collapse_stop.clone().unwrap_or_default(),
        energy_closure: energy::closure(&obs).relative,
        origin: rec.provenance.origin.clone(),
        created: rec.provenance.created.clone(),
        wall_seconds: rec.summary.wall_seconds.unwrap_or(f64::NAN),
    })
}

/// Summaries as a table, one row per run.
pub fn table(summaries: &[Summary]) -> Table {
    let mut t = Table::new(&[
        ("file", ""),
        ("status", ""),
        ("N", ""),
        ("N_l", ""),
        ("law", ""),
        ("mu", ""),
        ("rolling", ""),
        ("mu_r", ""),
        ("drag", "M T-1"),
        ("R0", "L"),
        ("H0", "L"),
        ("a", ""),
        ("R_inf", "L"),
        ("R_inf/R0", ""),
        ("(R_inf-R0)/R0", ""),
        ("R_centre", "L"),
        ("R_centre/R0", ""),
        ("front_left", "L"),
        ("front_right", "L"),
        ("front/R0", ""),
        ("H_inf", "L"),
        ("H_inf/R0", ""),
        ("H_inf/H0", ""),
        ("rest_time", "T"),
        ("collapse_stop", ""),
        ("energy_closure", ""),
        ("time", "T"),
        ("wall_time", "s"),
        ("engine", ""),
    ]);
    for s in summaries {
        let front = s.front_left.max(s.front_right);
        t.rows.push(vec![
            Cell::Text(s.file.clone()),
            Cell::Text(s.status.clone()),
            Cell::Integer(s.grains as i64),
            Cell::Integer(s.discs_per_grain as i64),
            Cell::Text(s.law.name().into()),
            Cell::Number(s.friction),
            Cell::Text(s.rolling_model.clone()),
            Cell::Number(s.rolling_friction),
            Cell::Number(s.collapse_drag),
            Cell::Number(s.half_width),
            Cell::Number(s.initial_height),
            Cell::Number(s.aspect_ratio),
            Cell::Number(s.runout),
            Cell::Number(s.runout / s.half_width),
            Cell::Number((s.runout - s.half_width) / s.half_width),
            Cell::Number(s.runout_centre),
            Cell::Number(s.runout_centre / s.half_width),
            Cell::Number(s.front_left),
            Cell::Number(s.front_right),
            Cell::Number(front / s.half_width),
            Cell::Number(s.final_height),
            Cell::Number(s.final_height / s.half_width),
            Cell::Number(s.final_height / s.initial_height),
            Cell::Number(s.rest_time),
            Cell::Text(s.collapse_stop.clone()),
            Cell::Number(s.energy_closure),
            Cell::Number(s.time),
            Cell::Number(s.wall_seconds),
            Cell::Text(s.origin.engine()),
        ]);
    }
    t
}

/// Where each run came from: the engine's commit (short, "-dirty" when its
/// tree was), build profile, vector path, host CPU, threads, start time and
/// command line.
pub fn provenance_table(summaries: &[Summary]) -> Table {
    let mut t = Table::new(&[
        ("file", ""),
        ("engine", ""),
        ("engine_commit", ""),
        ("build_profile", ""),
        ("vector_path", ""),
        ("host_cpu", ""),
        ("threads", ""),
        ("created", ""),
        ("command_line", ""),
    ]);
    for s in summaries {
        let o = &s.origin;
        t.rows.push(vec![
            Cell::Text(s.file.clone()),
            Cell::Text(o.engine()),
            Cell::Text(o.commit.clone()),
            Cell::Text(o.profile.clone()),
            Cell::Text(o.vector_path.clone()),
            Cell::Text(o.host_cpu.clone()),
            Cell::Integer(o.threads as i64),
            Cell::Text(s.created.clone()),
            Cell::Text(o.command_line.clone()),
        ]);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn front_ignores_a_grain_beyond_a_gap() {
        // A contiguous deposit to x = 5.9 (+ r = 0.3), and one grain at 9.
        let mut x: Vec<f64> = (0..30).map(|k| 0.2 * k as f64).collect();
        let mut r = vec![0.3; 30];
        x.push(9.0);
        r.push(0.3);
        let bins = FrontOptions::default().resolve(0.6);
        let f = front(&x, &r, 1.0, bins);
        assert!((f - (5.8 + 0.3)).abs() < 1e-12, "{f}");
        // Nothing on the left but the disc at x = 0.
        assert!((front(&x, &r, -1.0, bins) - 0.3).abs() < 1e-12);
        // A gap narrower than the threshold does not end the deposit.
        let x2 = [0.0, 0.5, 1.0, 1.5, 1.9];
        let f = front(&x2, &[0.25; 5], 1.0, (0.6, 1.2));
        assert!((f - 2.15).abs() < 1e-12, "{f}");
    }

    /// With the default bins (one and two of the run's mean diameters) the
    /// front is scale-free: the same deposit with every length doubled has
    /// its front twice as far. Here a hole of 1.0 inside the deposit, which
    /// bins fixed at 0.6 and 1.2 would end the doubled deposit at.
    #[test]
    fn default_front_scales_with_the_grains() {
        let x: Vec<f64> = (0..30)
            .map(|k| 0.2 * k as f64)
            .filter(|x| !(3.05..3.95).contains(x))
            .collect();
        let r = vec![0.3; x.len()];
        let f = front(&x, &r, 1.0, FrontOptions::default().resolve(0.6));
        assert!((f - (5.8 + 0.3)).abs() < 1e-12, "{f}");
        let (x2, r2): (Vec<f64>, Vec<f64>) = x.iter().zip(&r).map(|(x, r)| (2.0 * x, 2.0 * r)).unzip();
        let f2 = front(&x2, &r2, 1.0, FrontOptions::default().resolve(1.2));
        assert!((f2 - 2.0 * f).abs() < 1e-12, "{f2} against {}", 2.0 * f);
        assert!(front(&x2, &r2, 1.0, (0.6, 1.2)) < f2, "fixed bins stop at the hole");
    }
}
