//! The study report of a sweep folder: every completed recording in it
//! measured (geometry, runout, final height, failure plane, detachment,
//! rod order, energy closure), power-law fits per (N_l, μ, law) with their
//! errors from the fit and from the scatter between seeds, the published
//! 2D laws beside them, and the figures; written as Markdown with PNG and
//! SVG figures and CSV tables.

use std::path::{Path, PathBuf};

use schemas::{Recording, Status};

use crate::fit::{self, Point, Runout};
use crate::motion::{RunScale, Thresholds};
use crate::plot::{self, PowerLawGroup, Series};
use crate::table::{Cell, Table, significant};

/// One run's measurements.
#[derive(Clone, Debug)]
pub struct RunRow {
    pub file: String,
    pub seed: u64,
    pub summary: crate::summary::Summary,
    /// Σ π r² / (2 R0 · H0) of the column at t = 0.
    pub packing: f64,
    /// Mean of the two failure-plane angles of the final frame (deg), and the static fraction.
    pub failure_angle: f64,
    pub static_fraction: f64,
    /// Fraction of grains that detached at least once.
    pub detached: f64,
    /// Nematic order S of the final frame (rods only).
    pub order: Option<f64>,
    /// Final profile h(x) (x, h in L).
    pub profile: (Vec<f64>, Vec<f64>),
    /// The recorded scene and time step.
    pub scene: sim::run::scene::Scene,
    pub dt: f64,
}

/// Which runout a report fits and draws, and how far its final profiles
/// reach: the farthest grain (R∞, the study's measure) or the robust front
/// (for runs whose farthest grains are lone ones far out, as without drag).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum ReportRunout {
    #[default]
    Farthest,
    Front,
}

impl ReportRunout {
    /// The fits' runout: (R∞ − R0)/R0 or (front − R0)/R0.
    pub fn fit(self) -> Runout {
        match self {
            ReportRunout::Farthest => Runout::Excess,
            ReportRunout::Front => Runout::FrontExcess,
        }
    }

    /// The runout's symbol in the report's text.
    fn symbol(self) -> &'static str {
        match self {
            ReportRunout::Farthest => "R∞",
            ReportRunout::Front => "front",
        }
    }

    /// The runout of one run (L).
    fn of(self, s: &crate::summary::Summary) -> f64 {
        match self {
            ReportRunout::Farthest => s.runout,
            ReportRunout::Front => s.front_left.max(s.front_right),
        }
    }
}

/// Measures one recording; its final profile spans ± `runout`'s measure.
pub fn measure(rec: &Recording, runout: ReportRunout) -> anyhow::Result<RunRow> {
    let summary = crate::summary::summarize(rec, crate::summary::FrontOptions::default())?;
    let scene = crate::scene_of(rec)?;
    let scale = RunScale::of(rec)?;
    let th = Thresholds::default();
    crate::motion::collapse_start(rec)?;
    let last = rec.frames() - 1;
    let area: f64 = rec.statics.radius.iter().map(|r| std::f64::consts::PI * r * r).sum();
    let packing = area / (2.0 * summary.half_width * summary.initial_height);
    let zone = crate::failure::static_zone(rec, last, scale, th, scale.mean_diameter)?;
    let angles: Vec<f64> = [&zone.left, &zone.right]
        .iter()
        .filter_map(|p| p.as_ref().map(|p| p.angle))
        .collect();
    let failure_angle = if angles.is_empty() {
        f64::NAN
    } else {
        angles.iter().sum::<f64>() / angles.len() as f64
    };
    let det = crate::detachment::detachment(rec)?;
    let order = if rec.statics.discs_per_grain > 1 {
        Some(crate::orientation::frame_order(rec, last, scale, th)?.all.s)
    } else {
        None
    };
    let p = rec.disc_values("position", last)?;
    let x: Vec<f64> = p.iter().step_by(2).copied().collect();
    let y: Vec<f64> = p.iter().skip(1).step_by(2).copied().collect();
    let span = runout.of(&summary);
    let profile = crate::profile::profile_of(&x, &y, &rec.statics.radius, scale.mean_diameter, span, 0);
    Ok(RunRow {
        file: rec
            .path()
            .file_name()
            .map_or(String::new(), |f| f.to_string_lossy().into_owned()),
        seed: rec.provenance.seed,
        static_fraction: zone.static_grains() as f64 / zone.is_static.len().max(1) as f64,
        detached: det.falls.len() as f64 / det.grains.max(1) as f64,
        summary,
        packing,
        failure_angle,
        order,
        profile,
        scene,
        dt: rec.provenance.dt,
    })
}

/// The convergence comparisons among `runs`: pairs identical but for the
/// steps per contact period (time step), and pairs identical but for N
/// (and R0), matched by nearest a. None when the runs hold no such pair.
pub fn convergence(runs: &[RunRow]) -> Option<String> {
    let key = |r: &RunRow| {
        let mut s = r.scene.clone();
        s.integration.steps_per_period = None;
        s.column.grains = 0;
        s.column.half_width = 0.0;
        s.run.threads = 0;
        s.to_toml()
    };
    let keys: Vec<String> = runs.iter().map(key).collect();
    // Signed: the coarser (or smaller) run against the finer (or larger) one.
    let rel = |a: f64, b: f64| (a - b) / b.abs();
    let mut dt_rows = String::new();
    let mut n_rows = String::new();
    let (mut dt_diffs, mut n_diffs) = (Vec::new(), Vec::new());
    for i in 0..runs.len() {
        for j in 0..runs.len() {
            let (a, b) = (&runs[i], &runs[j]);
            if i == j || keys[i] != keys[j] {
                continue;
            }
            let (sa, sb) = (&a.summary, &b.summary);
            let same_column = a.scene.column.grains == b.scene.column.grains && sa.half_width == sb.half_width;
            if same_column && a.scene.steps_per_period() < b.scene.steps_per_period() {
                dt_diffs.push(rel(sa.runout, sb.runout));
                dt_rows += &format!(
                    "| {} | {} | {} | {} → {} | {} | {} | {} |\n",
                    a.file,
                    b.file,
                    significant(sa.aspect_ratio, 3),
                    significant(a.dt, 3),
                    significant(b.dt, 3),
                    significant(rel(sa.runout, sb.runout), 2),
                    significant(rel(sa.final_height, sb.final_height), 2),
                    significant(rel(sa.rest_time, sb.rest_time), 2),
                );
            }
            let same_step = a.scene.steps_per_period() == b.scene.steps_per_period();
            if same_step && a.scene.column.grains < b.scene.column.grains {
                // b's partner: the run of a's N nearest in a to b.
                let nearest = runs
                    .iter()
                    .zip(&keys)
                    .filter(|(r, k)| {
                        **k == keys[i]
                            && r.scene.column.grains == a.scene.column.grains
                            && r.scene.steps_per_period() == a.scene.steps_per_period()
                    })
                    .min_by(|x, y| {
                        (x.0.summary.aspect_ratio - sb.aspect_ratio)
                            .abs()
                            .total_cmp(&(y.0.summary.aspect_ratio - sb.aspect_ratio).abs())
                    })
                    .map(|x| x.0.file.clone());
                if nearest.as_deref() != Some(a.file.as_str()) {
                    continue;
                }
                let excess = |s: &crate::summary::Summary| (s.runout - s.half_width) / s.half_width;
                n_diffs.push(rel(excess(sa), excess(sb)));
                n_rows += &format!(
                    "| {} | {} | {} → {} | {} → {} | {} → {} | {} |\n",
                    a.file,
                    b.file,
                    a.scene.column.grains,
                    b.scene.column.grains,
                    significant(sa.aspect_ratio, 3),
                    significant(sb.aspect_ratio, 3),
                    significant(excess(sa), 3),
                    significant(excess(sb), 3),
                    significant(rel(excess(sa), excess(sb)), 2),
                );
            }
        }
    }
    if dt_rows.is_empty() && n_rows.is_empty() {
        return None;
    }
    // Mean ± standard error and spread of the signed differences.
    let pooled = |d: &[f64], what: &str| {
        let (m, sd) = mean_sd(d);
        if d.len() < 2 {
            return format!("\n{what}: {} (one pair).\n", percent(m));
        }
        format!(
            "\n{what}, over {} pairs: mean {} ± {} (standard error), spread (sd) {}.\n",
            d.len(),
            percent(m),
            percent(sd / (d.len() as f64).sqrt()).trim_start_matches('+'),
            percent(sd).trim_start_matches('+')
        )
    };
    let mut md = String::from("\n## Convergence\n\n");
    if !dt_rows.is_empty() {
        md += "Runs identical but for the time step (steps per contact period): relative differences of R∞, H∞ and \
               the time to rest, the coarser step's run against the finer one's (coarse − fine)/fine.\n\n\
               | run | finer step | a | dt | ΔR∞/R∞ | ΔH∞/H∞ | Δt_rest/t_rest |\n|---|---|---|---|---|---|---|\n";
        md += &dt_rows;
        md += &pooled(&dt_diffs, "ΔR∞/R∞ of the coarser step");
    }
    if !n_rows.is_empty() {
        md += "\nRuns identical but for the number of grains N (R0 chosen for equal a): the normalised runout and its \
               relative difference, the smaller N against the larger (small − large)/large.\n\n\
               | run | larger N | N | a | (R∞−R0)/R0 | relative difference |\n|---|---|---|---|---|---|\n";
        md += &n_rows;
        md += &pooled(&n_diffs, "Δ((R∞−R0)/R0) of the smaller N");
    }
    Some(md)
}

/// What [`report`] found and wrote.
#[derive(Debug)]
pub struct Report {
    pub runs: Vec<RunRow>,
    /// Files left out, with the reason.
    pub left_out: Vec<(String, String)>,
    pub markdown: PathBuf,
}

/// The recordings (`*.h5`) of `dir`, sorted.
pub fn recordings(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| anyhow::anyhow!("cannot read the sweep folder {}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "h5"))
        .collect();
    files.sort();
    Ok(files)
}

fn runs_table(rows: &[RunRow]) -> Table {
    let mut t = Table::new(&[
        ("file", ""),
        ("N_l", ""),
        ("mu", ""),
        ("law", ""),
        ("rolling", ""),
        ("mu_r", ""),
        ("drag", "M T-1"),
        ("seed", ""),
        ("R0", "L"),
        ("H0", "L"),
        ("a", ""),
        ("packing", ""),
        ("R_inf/R0", ""),
        ("(R_inf-R0)/R0", ""),
        ("R_centre/R0", ""),
        ("front/R0", ""),
        ("H_inf/R0", ""),
        ("H_inf/H0", ""),
        ("rest_time", "T"),
        ("failure_angle", "deg"),
        ("static_fraction", ""),
        ("detached", ""),
        ("S_final", ""),
        ("energy_closure", ""),
        ("wall_time", "s"),
        ("engine", ""),
        ("vector_path", ""),
        ("threads", ""),
        ("host_cpu", ""),
        ("created", ""),
    ]);
    for r in rows {
        let s = &r.summary;
        let r0 = s.half_width;
        t.rows.push(vec![
            Cell::Text(r.file.clone()),
            Cell::Integer(s.discs_per_grain as i64),
            Cell::Number(s.friction),
            Cell::Text(s.law.name().into()),
            Cell::Text(s.rolling_model.clone()),
            Cell::Number(s.rolling_friction),
            Cell::Number(s.collapse_drag),
            Cell::Integer(r.seed as i64),
            Cell::Number(r0),
            Cell::Number(s.initial_height),
            Cell::Number(s.aspect_ratio),
            Cell::Number(r.packing),
            Cell::Number(s.runout / r0),
            Cell::Number((s.runout - r0) / r0),
            Cell::Number(s.runout_centre / r0),
            Cell::Number(s.front_left.max(s.front_right) / r0),
            Cell::Number(s.final_height / r0),
            Cell::Number(s.final_height / s.initial_height),
            Cell::Number(s.rest_time),
            Cell::Number(r.failure_angle),
            Cell::Number(r.static_fraction),
            Cell::Number(r.detached),
            Cell::Number(r.order.unwrap_or(f64::NAN)),
            Cell::Number(s.energy_closure),
            Cell::Number(s.wall_seconds),
            Cell::Text(s.origin.engine()),
            Cell::Text(s.origin.vector_path.clone()),
            Cell::Integer(s.origin.threads as i64),
            Cell::Text(s.origin.host_cpu.clone()),
            Cell::Text(s.created.clone()),
        ]);
    }
    t
}

/// Which engines made the runs, on which hosts and paths, and when; and
/// which analyzer wrote the report.
fn provenance_paragraph(rows: &[RunRow]) -> String {
    /// Distinct values with their counts, most frequent first.
    fn tally(values: impl Iterator<Item = String>) -> String {
        let mut counts: Vec<(String, usize)> = Vec::new();
        for v in values {
            let v = if v.is_empty() { "unrecorded".to_string() } else { v };
            match counts.iter_mut().find(|(k, _)| *k == v) {
                Some((_, n)) => *n += 1,
                None => counts.push((v, 1)),
            }
        }
        counts.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
        counts
            .iter()
            .map(|(v, n)| format!("{v} ({n} run{})", if *n == 1 { "" } else { "s" }))
            .collect::<Vec<_>>()
            .join(", ")
    }
    let origins = || rows.iter().map(|r| &r.summary.origin);
    let mut created: Vec<&str> = rows
        .iter()
        .map(|r| r.summary.created.as_str())
        .filter(|c| !c.is_empty())
        .collect();
    created.sort_unstable();
    let span = match (created.first(), created.last()) {
        (Some(a), Some(b)) if a == b => format!(", started {a}"),
        (Some(a), Some(b)) => format!(", started between {a} and {b}"),
        _ => String::new(),
    };
    let analyzer = schemas::Origin {
        commit: sim::run::origin::COMMIT.into(),
        tree: sim::run::origin::TREE.into(),
        ..Default::default()
    };
    format!(
        "**Provenance.** Recorded by the engine of commit {}; build {}; vector path {}; threads per run {}; \
         host {}{span}. Report written by the analyzer of commit {} (full commits and command lines: \
         `analyze summary --provenance`).\n\n",
        tally(origins().map(|o| o.engine())),
        tally(origins().map(|o| o.profile.clone())),
        tally(origins().map(|o| o.vector_path.clone())),
        tally(origins().map(|o| if o.threads == 0 {
            String::new()
        } else {
            o.threads.to_string()
        })),
        tally(origins().map(|o| o.host_cpu.clone())),
        analyzer.engine(),
    )
}

/// A fraction as a signed percentage with one decimal.
fn percent(v: f64) -> String {
    format!("{:+.1} %", 100.0 * v)
}

/// Mean and sample standard deviation.
fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let sd = if v.len() > 1 {
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        f64::NAN
    };
    (m, sd)
}

/// The geometry of each group ([`fit::Group`]) and R0: H0, a and packing,
/// mean ± sd over seeds.
fn geometry_table(rows: &[RunRow]) -> Table {
    let mut t = Table::new(&[
        ("N_l", ""),
        ("mu", ""),
        ("law", ""),
        ("mu_r", ""),
        ("drag", "M T-1"),
        ("R0", "L"),
        ("seeds", ""),
        ("H0", "L"),
        ("H0_sd", "L"),
        ("a", ""),
        ("a_sd", ""),
        ("packing", ""),
        ("packing_sd", ""),
    ]);
    let point = |r: &RunRow| Runout::Excess.point(&r.summary);
    let mut keys: Vec<(fit::Group, f64)> = rows
        .iter()
        .map(|r| {
            let p = point(r);
            let g = fit::groups(std::slice::from_ref(&p))[0];
            (g, p.half_width)
        })
        .collect();
    let order = fit::groups(&rows.iter().map(point).collect::<Vec<_>>());
    let rank = |g: &fit::Group| order.iter().position(|o| o == g).unwrap_or(usize::MAX);
    keys.sort_by(|a, b| rank(&a.0).cmp(&rank(&b.0)).then(b.1.total_cmp(&a.1)));
    keys.dedup();
    for (g, r0) in keys {
        let same: Vec<&RunRow> = rows
            .iter()
            .filter(|r| {
                let p = point(r);
                g.holds(&p) && p.half_width == r0
            })
            .collect();
        let col = |f: fn(&RunRow) -> f64| mean_sd(&same.iter().map(|r| f(r)).collect::<Vec<_>>());
        let (h, hsd) = col(|r| r.summary.initial_height);
        let (a, asd) = col(|r| r.summary.aspect_ratio);
        let (p, psd) = col(|r| r.packing);
        t.rows.push(vec![
            Cell::Integer(g.discs_per_grain as i64),
            Cell::Number(g.friction),
            Cell::Text(g.law.name().into()),
            Cell::Number(g.rolling_friction),
            Cell::Number(g.drag),
            Cell::Number(r0),
            Cell::Integer(same.len() as i64),
            Cell::Number(h),
            Cell::Number(hsd),
            Cell::Number(a),
            Cell::Number(asd),
            Cell::Number(p),
            Cell::Number(psd),
        ]);
    }
    t
}

/// Exponent from the scatter between seeds: one fit per seed, then the
/// mean and its standard error over seeds. None with fewer than 2 seeds
/// of 3 or more runs.
fn seed_scatter(points: &[Point], seeds: &[u64], group: fit::Group) -> Option<(f64, f64, usize)> {
    let mut distinct: Vec<u64> = seeds.to_vec();
    distinct.sort_unstable();
    distinct.dedup();
    let exps: Vec<f64> = distinct
        .iter()
        .filter_map(|&s| {
            let (a, y): (Vec<f64>, Vec<f64>) = points
                .iter()
                .zip(seeds)
                .filter(|(p, seed)| **seed == s && group.holds(p))
                .map(|(p, _)| (p.aspect_ratio, p.runout))
                .unzip();
            fit::power_law(&a, &y).ok().map(|f| f.exponent)
        })
        .collect();
    if exps.len() < 2 {
        return None;
    }
    let (m, sd) = mean_sd(&exps);
    Some((m, sd / (exps.len() as f64).sqrt(), exps.len()))
}

/// The published 2D laws with our prefactors: λ1 = mean of y/a over runs
/// with a < 2, λ2 = mean of y/a^(2/3) over runs with a > 3 (the published
/// transition lies between).
fn published_prefactors(a: &[f64], y: &[f64]) -> (Option<f64>, Option<f64>) {
    let mean = |v: Vec<f64>| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
    (
        mean(a.iter().zip(y).filter(|p| *p.0 < 2.0).map(|(a, y)| y / a).collect()),
        mean(
            a.iter()
                .zip(y)
                .filter(|p| *p.0 > 3.0)
                .map(|(a, y)| y / a.powf(2.0 / 3.0))
                .collect(),
        ),
    )
}

fn figure(out: &Path, name: &str, draw: impl Fn(&Path) -> anyhow::Result<()>) -> anyhow::Result<String> {
    for ext in ["png", "svg"] {
        draw(&out.join(format!("{name}.{ext}")))?;
    }
    Ok(format!("![{name}]({name}.png) ([SVG]({name}.svg))\n"))
}

/// Writes the report of the recordings in `dir` to the folder `out`, its
/// fits and figures of runout by `runout`.
pub fn report(dir: &Path, out: &Path, runout: ReportRunout) -> anyhow::Result<Report> {
    std::fs::create_dir_all(out).map_err(|e| anyhow::anyhow!("cannot create {}: {e}", out.display()))?;
    let mut runs = Vec::new();
    let mut left_out = Vec::new();
    for path in recordings(dir)? {
        let name = path
            .file_name()
            .map_or(String::new(), |f| f.to_string_lossy().into_owned());
        let measured = Recording::open(&path).map_err(anyhow::Error::from).and_then(|rec| {
            anyhow::ensure!(rec.status == Status::Completed, "status {}", rec.status.text());
            measure(&rec, runout)
        });
        match measured {
            Ok(r) => runs.push(r),
            Err(e) => left_out.push((name, format!("{e:#}"))),
        }
    }
    anyhow::ensure!(
        !runs.is_empty(),
        "{}: no completed recording to report on; left out:{}",
        dir.display(),
        left_out
            .iter()
            .map(|(f, why)| format!("\n  {f}: {why}"))
            .collect::<String>()
    );
    let mut md = format!("# Column collapse: report of `{}`\n\n", dir.display());
    let distinct = |value: fn(&RunRow) -> f64| {
        let mut v: Vec<String> = runs.iter().map(|r| format!("{}", value(r))).collect();
        v.sort();
        v.dedup();
        v.join(", ")
    };
    md += &format!(
        "{} completed runs measured{}. Lengths in the simulation's unit (grains of mean diameter {}), \
         times in its unit (g = {}). Made by `analyze report {}`.\n\n",
        runs.len(),
        if left_out.is_empty() {
            String::new()
        } else {
            format!(", {} left out (listed at the end)", left_out.len())
        },
        distinct(|r| r.scene.material.diameter_mean),
        distinct(|r| r.scene.material.gravity),
        match runout {
            ReportRunout::Farthest => dir.display().to_string(),
            ReportRunout::Front => format!("{} --runout front", dir.display()),
        }
    );

    md += &provenance_paragraph(&runs);

    // Tables of every run and of the geometry.
    let table = runs_table(&runs);
    table.write(&out.join("runs.csv"), false)?;
    md += "## Geometry\n\nPer grain shape and R0, over seeds: the initial height H0 (top of the highest disc), \
           a = H0/R0 and the packing fraction Σπr²/(2R0·H0) of the prepared column.\n\n";
    let geometry = geometry_table(&runs);
    geometry.write(&out.join("geometry.csv"), false)?;
    md += &geometry.markdown(4);

    // Fits.
    let points: Vec<Point> = runs.iter().map(|r| runout.fit().point(&r.summary)).collect();
    let quantity = format!("({}−R0)/R0", runout.symbol());
    let seeds: Vec<u64> = runs.iter().map(|r| r.seed).collect();
    // Fitted: the groups of at least 3 runs over two R0 or more (a partial
    // sweep may hold fewer); every group is drawn in the other figures.
    let all_groups = fit::groups(&points);
    let fittable = |g: &fit::Group| {
        let mut r0: Vec<f64> = points.iter().filter(|p| g.holds(p)).map(|p| p.half_width).collect();
        let runs = r0.len();
        r0.sort_by(f64::total_cmp);
        r0.dedup();
        runs >= 3 && r0.len() >= 2
    };
    let (groups, unfitted): (Vec<fit::Group>, Vec<fit::Group>) = all_groups.iter().partition(|g| fittable(g));
    let fit_points: Vec<Point> = points
        .iter()
        .filter(|p| groups.iter().any(|g| g.holds(p)))
        .cloned()
        .collect();
    let two_for = |g: fit::Group| {
        let (a, y) = fit::columns(&points, g);
        fit::two_regime(&a, &y).is_ok()
    };
    let (all_two, any_two) = (groups.iter().all(|&g| two_for(g)), groups.iter().any(|&g| two_for(g)));
    md += &format!(
        "\n## Runout against a\n\n{quantity} against a on log–log axes, fitted by least squares per grain shape \
         N_l, friction μ and contact law: exponent p ± its standard error from the fit, and from the scatter between seeds \
         (one fit per seed; mean ± standard error over seeds)."
    );
    if runout == ReportRunout::Front {
        md += " The runout here is the robust front (`--runout front`: where the deposit ends, at the first empty \
               width of 2·d̄ from the centre outward, on the larger side), not the farthest grain R∞; runs.csv has \
               both (front/R0, R_inf/R0).";
    }
    md += match (all_two, any_two) {
        (true, _) => " The two-regime fit chooses its break point by least squares.\n\n",
        (false, true) => {
            " The two-regime fit chooses its break point by least squares, for the groups that can have one (at \
             least 6 runs, and a split that leaves both regimes 3 runs spanning a factor of 1.5 in a).\n\n"
        }
        (false, false) => {
            " No two-regime fit: no group has 6 runs with a split that leaves both regimes 3 runs spanning a factor \
             of 1.5 in a.\n\n"
        }
    };
    let (fits, mut figure_groups) =
        fit::fit_groups(&fit_points, runout.fit(), fit::TwoRegimes::WherePossible).map_err(|e| anyhow::anyhow!(e))?;
    fits.write(&out.join("fits.csv"), false)?;
    md += &fits.markdown(4);
    if !unfitted.is_empty() {
        md += "\nNot fitted (fewer than 3 runs, or a single R0): ";
        let counted: Vec<String> = unfitted
            .iter()
            .map(|g| format!("{} ({} runs)", g.label(), points.iter().filter(|p| g.holds(p)).count()))
            .collect();
        md += &(counted.join("; ") + ".\n");
    }
    md += "\n| group | p from the scatter between seeds | seeds |\n|---|---|---|\n";
    for &g in &groups {
        match seed_scatter(&points, &seeds, g) {
            Some((m, se, n)) => {
                md += &format!(
                    "| {} | {} ± {} | {n} |\n",
                    g.label(),
                    significant(m, 4),
                    significant(se, 2)
                )
            }
            None => md += &format!("| {} | – (fewer than 2 seeds of 3 runs) | – |\n", g.label()),
        }
    }

    // Published context.
    md += "\n## Published 2D laws\n\nExperiments and simulations of 2D collapses (Lube et al. 2005; Lajeunesse et al. \
           2005; Staron & Hinch 2005) found (R∞−R0)/R0 ≈ λ1·a below a transition at a ≈ 2–3 and \
           ≈ λ2·a^(2/3) above it, with prefactors that depend on the material. Our prefactors with those exponents \
           fixed, of the runout drawn above, (λ1 from the runs with a < 2, λ2 from those with a > 3), and whether our exponents agree \
           (within two standard errors of the fit):\n\n| group | λ1 | λ2 | p below the break | p above | agreement |\n|---|---|---|---|---|---|\n";
    for (k, &g) in groups.iter().enumerate() {
        let (a, y) = fit::columns(&points, g);
        let (l1, l2) = published_prefactors(&a, &y);
        let shown = |v: Option<f64>| v.map_or("–".to_string(), |v| significant(v, 3));
        let (below, above, verdict) = match fit::two_regime(&a, &y) {
            Ok(t) => {
                let ok = |p: &fit::PowerLaw, want: f64| (p.exponent - want).abs() <= 2.0 * p.exponent_se;
                let verdict = match (ok(&t.low, 1.0), ok(&t.high, 2.0 / 3.0)) {
                    (true, true) => "both exponents agree".to_string(),
                    (true, false) => "below agrees (p = 1), above does not (p = 2/3)".to_string(),
                    (false, true) => "above agrees (p = 2/3), below does not (p = 1)".to_string(),
                    (false, false) => "neither exponent agrees".to_string(),
                };
                (
                    format!(
                        "{} ± {}",
                        significant(t.low.exponent, 3),
                        significant(t.low.exponent_se, 2)
                    ),
                    format!(
                        "{} ± {}",
                        significant(t.high.exponent, 3),
                        significant(t.high.exponent_se, 2)
                    ),
                    format!(
                        "{verdict}; break at a = {} ({} the published 2–3)",
                        significant(t.break_a, 3),
                        if (2.0..=3.0).contains(&t.break_a) {
                            "within"
                        } else {
                            "outside"
                        }
                    ),
                )
            }
            _ => (
                "–".into(),
                "–".into(),
                "no two-regime fit (too few runs or too narrow a range of a)".into(),
            ),
        };
        md += &format!(
            "| {} | {} | {} | {below} | {above} | {verdict} |\n",
            g.label(),
            shown(l1),
            shown(l2)
        );
        // The published forms with our prefactors, dashed.
        let (lo, hi) = a.iter().fold((f64::MAX, f64::MIN), |(l, h), &v| (l.min(v), h.max(v)));
        if let Some(l) = l1 {
            figure_groups[k].lines.push((l, 1.0, lo, hi.min(3.0).max(lo), true));
        }
        if let Some(l) = l2 {
            figure_groups[k]
                .lines
                .push((l, 2.0 / 3.0, lo.max(2.0).min(hi), hi, true));
        }
    }
    md += "\n";
    md += &figure(out, "runout", |p| {
        plot::power_law_chart(
            p,
            &format!("{quantity} against a (dashed: published forms)"),
            &quantity,
            &figure_groups,
        )
    })?;

    // Final height and the other measures against a.
    let by_group = |f: &dyn Fn(&RunRow) -> f64| -> Vec<Series> {
        all_groups
            .iter()
            .map(|g| Series {
                name: g.label(),
                points: runs
                    .iter()
                    .zip(&points)
                    .filter(|(_, p)| g.holds(p))
                    .map(|(r, p)| (p.aspect_ratio, f(r)))
                    .filter(|q| q.1.is_finite())
                    .collect(),
            })
            .collect()
    };
    let heights: Vec<PowerLawGroup> = by_group(&|r| r.summary.final_height / r.summary.half_width)
        .into_iter()
        .map(|s| PowerLawGroup {
            label: s.name,
            points: s.points,
            ..PowerLawGroup::default()
        })
        .collect();
    md += "\n## Final height\n\nH∞/R0 against a (H∞/H0 and every other number per run in [runs.csv](runs.csv)).\n\n";
    md += &figure(out, "final_height", |p| {
        plot::power_law_chart(p, "H∞/R0 against a", "H∞/R0", &heights)
    })?;

    md += "\n## Final profiles\n\nThe free surface of the deposit, h/R0 against x/R0, at the smallest, a middle and \
           the largest a of each grain shape (first seed).\n\n";
    let mut profiles = Vec::new();
    let first_seed = seeds.iter().copied().min().unwrap_or(0);
    for g in &all_groups {
        let mut members: Vec<&RunRow> = runs
            .iter()
            .zip(&points)
            .filter(|(r, p)| g.holds(p) && r.seed == first_seed)
            .map(|(r, _)| r)
            .collect();
        members.sort_by(|a, b| a.summary.aspect_ratio.total_cmp(&b.summary.aspect_ratio));
        let mut pick = vec![];
        if let (Some(first), Some(last)) = (members.first(), members.last()) {
            pick.push(*first);
            pick.push(members[members.len() / 2]);
            pick.push(*last);
        }
        pick.dedup_by(|a, b| a.file == b.file);
        for r in pick {
            let r0 = r.summary.half_width;
            profiles.push(Series {
                name: format!("{}, a = {:.2}", g.label(), r.summary.aspect_ratio),
                points: r
                    .profile
                    .0
                    .iter()
                    .zip(&r.profile.1)
                    .map(|(x, h)| (x / r0, h / r0))
                    .collect(),
            });
        }
    }
    md += &figure(out, "profiles", |p| {
        plot::line_chart(p, "final free surface", "x/R0", "h/R0", &profiles)
    })?;

    md += "\n## Failure plane, detachment, rod order\n\nThe mean angle of the two fitted failure planes of the final \
           state (`analyze failure`: static grains moved less than one mean diameter and are slower than \
           0.1·sqrt(g·d̄)); the fraction of grains that detached at least once (`analyze detachment`); the nematic \
           order S of the rods at rest (`analyze orientation`).\n\n";
    let angle = by_group(&|r| r.failure_angle);
    md += &figure(out, "failure_angle", |p| {
        plot::scatter_chart(p, "failure-plane angle against a", ("a", "angle (deg)"), true, &angle)
    })?;
    // The runs whose angle `keep` picks: file, a, angle (with `angle`) and static fraction.
    let listed = |keep: fn(f64) -> bool, angle: bool| -> String {
        let rows: Vec<String> = runs
            .iter()
            .filter(|r| keep(r.failure_angle))
            .map(|r| {
                format!(
                    "{} (a = {}{}, static fraction {})",
                    r.file,
                    significant(r.summary.aspect_ratio, 3),
                    if angle {
                        format!(", {}°", significant(r.failure_angle, 3))
                    } else {
                        String::new()
                    },
                    significant(r.static_fraction, 2)
                )
            })
            .collect();
        rows.join(", ")
    };
    let planeless = listed(f64::is_nan, false);
    if !planeless.is_empty() {
        md += &format!(
            "\nNo failure plane could be fitted, so no point is drawn, for {planeless}: too few static grains at rest.\n"
        );
    }
    let overhanging = listed(|angle| angle > 90.0, true);
    if !overhanging.is_empty() {
        md += &format!(
            "\nAbove 90° the fitted edge of the static zone overhangs, which a zone under a flowing layer does not: \
             those points come from a few static grains, not from a failure plane. They are drawn, and listed here: \
             {overhanging}.\n"
        );
    }
    let detached = by_group(&|r| r.detached);
    md += &figure(out, "detached", |p| {
        plot::scatter_chart(
            p,
            "grains that detached against a",
            ("a", "fraction of grains"),
            true,
            &detached,
        )
    })?;
    if runs.iter().any(|r| r.order.is_some()) {
        let order: Vec<Series> = by_group(&|r| r.order.unwrap_or(f64::NAN))
            .into_iter()
            .filter(|s| !s.points.is_empty())
            .collect();
        md += &figure(out, "order", |p| {
            plot::scatter_chart(p, "rod order S at rest against a", ("a", "S"), true, &order)
        })?;
    }

    if let Some(c) = convergence(&runs) {
        md += &c;
    }
    md += "\n## Every run\n\nThe energy-budget closure is the largest |E + W − E0| over the frames relative to the \
           energy dissipated.\n\n";
    md += &table.markdown(4);
    if !left_out.is_empty() {
        md += "\n## Left out\n\n| file | why |\n|---|---|\n";
        for (f, why) in &left_out {
            md += &format!("| {f} | {} |\n", why.replace('|', "\\|").replace('\n', " "));
        }
    }
    let markdown = out.join("report.md");
    crate::table::write_atomically(&markdown, md.as_bytes())?;
    Ok(Report {
        runs,
        left_out,
        markdown,
    })
}
