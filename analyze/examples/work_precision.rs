//! Tabulates `bench/work_precision.sh`: for each law and column, the error
//! of every time-step multiple m against the reference run of the same
//! packing (the smallest m), over seeds, beside the chaos floor (the twin
//! at 1.001·dt0 against dt0) and the wall time. Writes DIR/table.md and the
//! work–precision figures DIR/work-precision.svg/.png (runout error against
//! wall time) and DIR/work-precision-closure.svg/.png (energy closure
//! against wall time), and prints the table and the time-step rule's verdict.
//!
//! cargo run --release -p analyze --example work_precision -- DIR [LAW=LARGEST_STABLE_MULTIPLE…]

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use analyze::plot::{Series, log_log_chart};

/// The multiple of the chaos twin (its partner is m = 1).
const TWIN: f64 = 1.001;
/// The accuracy asked of the default step: runout error below 1 %.
const RUNOUT_TOLERANCE: f64 = 0.01;
/// The energy budget must close to 1 % in every run.
const CLOSURE_TOLERANCE: f64 = 0.01;

/// One run of the script: its settings and, when it completed, its summary.
#[derive(Clone, Debug)]
struct Run {
    kind: String,
    law: String,
    column: String,
    seed: String,
    m: f64,
    dt: f64,
    exit: i32,
    wall: f64,
    values: HashMap<String, f64>,
}

/// The compared quantities: (label, summary column, kind of run).
const QUANTITIES: [(&str, &str, &str); 5] = [
    ("R∞/R0", "R_inf/R0", "collapse"),
    ("front/R0", "front/R0", "collapse"),
    ("H∞/R0", "H_inf/R0", "collapse"),
    ("time to rest", "rest_time [T]", "collapse"),
    ("H0", "H0 [L]", "prep"),
];

fn split_csv(line: &str) -> Vec<String> {
    let mut out = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                chars.next();
                out.last_mut().unwrap().push('"');
            }
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(String::new()),
            c => out.last_mut().unwrap().push(c),
        }
    }
    out
}

/// Header and first data row of a two-line CSV file, as a map.
fn read_row(path: &Path) -> anyhow::Result<HashMap<String, String>> {
    let text = std::fs::read_to_string(path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    let (Some(head), Some(row)) = (lines.next(), lines.next()) else {
        anyhow::bail!("{}: expected a header and a row", path.display());
    };
    Ok(split_csv(head).into_iter().zip(split_csv(row)).collect())
}

fn read_runs(dir: &Path) -> anyhow::Result<Vec<Run>> {
    let runs_dir = dir.join("runs");
    let mut runs = Vec::new();
    let entries = std::fs::read_dir(&runs_dir).map_err(|e| anyhow::anyhow!("{}: {e}", runs_dir.display()))?;
    for entry in entries {
        let path = entry?.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if !name.ends_with(".csv") || name.ends_with(".summary.csv") {
            continue;
        }
        let row = read_row(&path)?;
        let get = |k: &str| {
            row.get(k)
                .cloned()
                .ok_or_else(|| anyhow::anyhow!("{}: no column {k:?}", path.display()))
        };
        let number = |k: &str| -> anyhow::Result<f64> { Ok(get(k)?.parse::<f64>().unwrap_or(f64::NAN)) };
        let exit: i32 = get("exit")?.parse().unwrap_or(-1);
        let mut values = HashMap::new();
        if exit == 0 {
            let summary = read_row(&runs_dir.join(get("summary")?))?;
            for (k, v) in summary {
                if let Ok(x) = v.parse::<f64>() {
                    values.insert(k, x);
                }
            }
        }
        runs.push(Run {
            kind: get("kind")?,
            law: get("law")?,
            column: get("column")?,
            seed: get("seed")?,
            m: number("m")?,
            dt: number("dt")?,
            exit,
            wall: number("wall [s]")?,
            values,
        });
    }
    Ok(runs)
}

/// Relative differences of `quantity` between runs at `m` and at `base`,
/// one per seed where both completed.
fn differences(
    runs: &[Run],
    law: &str,
    column: &str,
    (column_name, kind): (&str, &str),
    m: f64,
    base: f64,
) -> Vec<f64> {
    let find = |seed: &str, m: f64| {
        runs.iter()
            .find(|r| r.kind == kind && r.law == law && r.column == column && r.seed == seed && r.m == m && r.exit == 0)
    };
    let mut seeds: Vec<&str> = runs.iter().map(|r| r.seed.as_str()).collect();
    seeds.sort();
    seeds.dedup();
    seeds
        .into_iter()
        .filter_map(|s| {
            let (a, b) = (find(s, m)?, find(s, base)?);
            let (x, y) = (*a.values.get(column_name)?, *b.values.get(column_name)?);
            Some((x - y) / y)
        })
        .collect()
}

/// The runout differences of every seed of every column at one multiple,
/// whether every run completed, and the largest energy closure.
type Pooled = (Vec<f64>, bool, f64);

/// Mean of |d|, largest |d|, mean of d and its standard error.
#[derive(Clone, Copy, Debug)]
struct Spread {
    mean_abs: f64,
    max_abs: f64,
    mean: f64,
    standard_error: f64,
}

fn spread(d: &[f64]) -> Option<Spread> {
    if d.is_empty() {
        return None;
    }
    let n = d.len() as f64;
    let mean = d.iter().sum::<f64>() / n;
    let var = if d.len() > 1 {
        d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        f64::NAN
    };
    Some(Spread {
        mean_abs: d.iter().map(|x| x.abs()).sum::<f64>() / n,
        max_abs: d.iter().fold(0.0, |a: f64, x| a.max(x.abs())),
        mean,
        standard_error: (var / n).sqrt(),
    })
}

fn percent(s: Option<Spread>) -> String {
    match s {
        Some(s) => format!("{:.2} ({:.2})", 100.0 * s.mean_abs, 100.0 * s.max_abs),
        None => "–".into(),
    }
}

fn signed(s: Option<Spread>) -> String {
    match s {
        Some(s) if s.standard_error.is_finite() => {
            format!("{:+.2} ± {:.2}", 100.0 * s.mean, 100.0 * s.standard_error)
        }
        Some(s) => format!("{:+.2}", 100.0 * s.mean),
        None => "–".into(),
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn main() -> anyhow::Result<()> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .ok_or_else(|| anyhow::anyhow!("usage: work_precision DIR"))?,
    );
    // LAW=MULTIPLE: the largest stable multiple of each law's default step.
    let stable_multiples: HashMap<String, f64> = std::env::args()
        .skip(2)
        .filter_map(|a| {
            let (law, m) = a.split_once('=')?;
            Some((law.to_string(), m.parse().ok()?))
        })
        .collect();
    let runs = read_runs(&dir)?;
    anyhow::ensure!(!runs.is_empty(), "{}: no runs", dir.join("runs").display());
    let mut groups: BTreeMap<(String, String), Vec<f64>> = BTreeMap::new();
    for r in &runs {
        let ms = groups.entry((r.law.clone(), r.column.clone())).or_default();
        if !ms.contains(&r.m) {
            ms.push(r.m);
        }
    }
    let mut md = String::new();
    md.push_str(
        "Errors are relative differences from the reference run of the same packing (the smallest m), \
         in per cent: mean over seeds of |Δ| (largest in brackets), and the signed mean ± its standard \
         error. `chaos` is the twin at 1.001·dt0 against dt0. Wall times are medians over seeds (one \
         thread).\n\n",
    );
    md.push_str("| law | column | m | dt | collapse wall [s] | R∞/R0 error % | R∞/R0 signed % | front/R0 % | H∞/R0 % | time to rest % | energy closure (largest) | H0 % (preparation) | preparation wall [s] | completed |\n");
    md.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    let mut figure = Vec::new();
    let mut closure_figure = Vec::new();
    // Per law: m → (the runout differences of every seed of every column, all completed?),
    // and the chaos twins' differences.
    let mut verdict: BTreeMap<String, BTreeMap<u64, Pooled>> = BTreeMap::new();
    let mut chaos_of: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for ((law, column), ms) in &mut groups {
        ms.sort_by(f64::total_cmp);
        let base = ms[0];
        let mut curve = Vec::new();
        let mut closure_curve = Vec::new();
        let twins = differences(&runs, law, column, ("R_inf/R0", "collapse"), TWIN, 1.0);
        chaos_of.entry(law.clone()).or_default().extend(&twins);
        let chaos = spread(&twins);
        for &m in ms.iter() {
            let of = |kind: &str| -> Vec<&Run> {
                runs.iter()
                    .filter(|r| r.kind == kind && &r.law == law && &r.column == column && r.m == m)
                    .collect()
            };
            let collapses = of("collapse");
            let preps = of("prep");
            let dt = collapses.first().map_or(f64::NAN, |r| r.dt);
            let wall = median(collapses.iter().filter(|r| r.exit == 0).map(|r| r.wall).collect());
            // Cost per simulated time unit: the time to rest itself is chaotic.
            let cost = median(
                collapses
                    .iter()
                    .filter(|r| r.exit == 0)
                    .filter_map(|r| Some(r.wall / r.values.get("rest_time [T]")?))
                    .collect(),
            );
            let prep_wall = median(preps.iter().filter(|r| r.exit == 0).map(|r| r.wall).collect());
            let other = if m == TWIN { 1.0 } else { base };
            let s: Vec<Option<Spread>> = QUANTITIES
                .iter()
                .map(|&(_, name, kind)| spread(&differences(&runs, law, column, (name, kind), m, other)))
                .collect();
            let closure = collapses
                .iter()
                .filter_map(|r| r.values.get("energy_closure"))
                .fold(f64::NAN, |a: f64, &c| a.max(c.abs()));
            let done = collapses.iter().filter(|r| r.exit == 0).count();
            let mut outcome = format!("{done}/{}", collapses.len());
            for code in [1, 3] {
                let k = collapses.iter().filter(|r| r.exit == code).count();
                if k > 0 {
                    let why = if code == 1 { "caught failure" } else { "not at rest" };
                    outcome.push_str(&format!(", {k} {why}"));
                }
            }
            let label = if m == base {
                format!("{m} (reference)")
            } else if m == TWIN {
                "1.001 (chaos)".to_string()
            } else {
                format!("{m}")
            };
            let show = |x: Option<Spread>| if m == base { "–".to_string() } else { percent(x) };
            md.push_str(&format!(
                "| {law} | {column} | {label} | {dt:.3e} | {wall:.1} | {} | {} | {} | {} | {} | {closure:.1e} | {} | {prep_wall:.1} | {outcome} |\n",
                show(s[0]),
                if m == base { "–".to_string() } else { signed(s[0]) },
                show(s[1]),
                show(s[2]),
                show(s[3]),
                show(s[4]),
            ));
            if m != base && m != TWIN {
                if let Some(e) = s[0] {
                    curve.push((cost, 100.0 * e.mean_abs));
                }
                closure_curve.push((cost, 100.0 * closure));
                let entry =
                    verdict
                        .entry(law.clone())
                        .or_default()
                        .entry(m.to_bits())
                        .or_insert((Vec::new(), true, 0.0));
                entry
                    .0
                    .extend(differences(&runs, law, column, ("R_inf/R0", "collapse"), m, base));
                entry.1 &= done == collapses.len() && !collapses.is_empty();
                entry.2 = entry.2.max(closure);
            }
        }
        figure.push(Series {
            name: format!("{law}, {column}"),
            points: curve,
        });
        closure_figure.push(Series {
            name: format!("{law}, {column}"),
            points: closure_curve,
        });
        if let Some(c) = chaos {
            let walls: Vec<f64> = figure.last().unwrap().points.iter().map(|p| p.0).collect();
            let (lo, hi) = walls
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &w| (a.min(w), b.max(w)));
            if lo < hi {
                figure.push(Series {
                    name: format!("{law}, {column}: chaos floor"),
                    points: vec![(lo, 100.0 * c.mean_abs), (hi, 100.0 * c.mean_abs)],
                });
            }
        }
    }
    md.push_str(&format!(
        "\nRule (pooled over the columns and seeds of a law): a multiple m is accurate enough when every \
         run completes, the runout's bias (signed mean of ΔR∞/R0) is below {tol:.0} % within one standard \
         error, its scatter (mean |ΔR∞/R0|) exceeds the chaos floor's by less than {tol:.0} %, and the \
         energy budget of every run closes to {tol:.0} %; the default is the largest such m ≥ 1 that is \
         also at most half the largest stable multiple of the stability test (`bench/stability.sh`, its \
         tall column), given as LAW=MULTIPLE arguments; m = 1 when none passes.\n\n",
        tol = 100.0 * RUNOUT_TOLERANCE
    ));
    for (law, by_m) in &verdict {
        let chaos = spread(&chaos_of[law]);
        let stable = stable_multiples.get(law.as_str()).copied();
        let mut best = None;
        let mut lines = Vec::new();
        for (&bits, (d, done, closure)) in by_m {
            let m = f64::from_bits(bits);
            let Some(e) = spread(d) else { continue };
            let floor = chaos.map_or(0.0, |c| c.mean_abs);
            let biased = e.mean.abs() - e.standard_error.max(0.0) >= RUNOUT_TOLERANCE;
            let scattered = e.mean_abs - floor >= RUNOUT_TOLERANCE;
            let unstable = stable.is_some_and(|s| m > 0.5 * s);
            // NaN (no completed run) counts as open.
            let open_budget = closure.is_nan() || *closure >= CLOSURE_TOLERANCE;
            let ok = *done && !biased && !scattered && !unstable && !open_budget;
            let why: Vec<&str> = [
                (!*done, "not every run completed"),
                (biased, "biased"),
                (scattered, "scattered beyond the chaos floor"),
                (open_budget, "energy budget open beyond 1 %"),
                (unstable, "within a factor 2 of the stability limit"),
            ]
            .iter()
            .filter(|c| c.0)
            .map(|c| c.1)
            .collect();
            lines.push(format!(
                "m = {m}: bias {:+.2} ± {:.2} %, mean |ΔR∞/R0| {:.2} % (chaos floor {:.2} %), {} runs{}",
                100.0 * e.mean,
                100.0 * e.standard_error,
                100.0 * e.mean_abs,
                100.0 * floor,
                d.len(),
                if ok {
                    " — passes".to_string()
                } else {
                    format!(" — fails: {}", why.join(", "))
                }
            ));
            if ok && m >= 1.0 && best.is_none_or(|b| m > b) {
                best = Some(m);
            }
        }
        md.push_str(&format!(
            "- {law} (largest stable multiple {}): {}\n",
            stable.map_or("not given".to_string(), |s| format!("{s}")),
            match best {
                Some(m) => format!("default m = {m}"),
                None => "no multiple ≥ 1 passes: m = 1".into(),
            }
        ));
        for l in lines {
            md.push_str(&format!("  - {l}\n"));
        }
    }
    let table = dir.join("table.md");
    std::fs::write(&table, &md)?;
    for ext in ["svg", "png"] {
        log_log_chart(
            &dir.join(format!("work-precision.{ext}")),
            "Runout error against run time (collapse from one packing)",
            (
                "wall time per simulated time unit [s], one thread",
                "mean |ΔR∞/R0| over seeds [%]",
            ),
            &figure,
        )?;
        log_log_chart(
            &dir.join(format!("work-precision-closure.{ext}")),
            "Energy-budget closure against run time",
            (
                "wall time per simulated time unit [s], one thread",
                "largest closure error [%]",
            ),
            &closure_figure,
        )?;
    }
    print!("{md}");
    println!(
        "wrote {} and work-precision(-closure).svg/.png in {}",
        table.display(),
        dir.display()
    );
    Ok(())
}
