//! Power-law fits of runout against the aspect ratio, y = c·a^p, by least
//! squares on log y = log c + p·log a (linregress): the exponent and the
//! prefactor with their standard errors, R², the spread of the residuals.

use linregress::{FormulaRegressionBuilder, RegressionDataBuilder};
use sim::model::contact::law::LawKind;

/// A fitted power law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PowerLaw {
    /// p and its standard error.
    pub exponent: f64,
    pub exponent_se: f64,
    /// c = exp(intercept) and its standard error, c·se(intercept) (delta method).
    pub prefactor: f64,
    pub prefactor_se: f64,
    pub r_squared: f64,
    /// Standard deviation of the residuals of log y.
    pub residual_sd: f64,
    pub runs: usize,
}

#[derive(Debug, thiserror::Error)]
pub enum FitError {
    #[error("a power-law fit needs at least 3 runs, {0} given")]
    TooFew(usize),
    #[error("run {index}: a = {a} and runout {y} must both be > 0 for a log–log fit")]
    NotPositive { index: usize, a: f64, y: f64 },
    #[error("all runs share one aspect ratio a = {0}: no exponent can be fitted")]
    Degenerate(f64),
    #[error("a two-regime fit needs at least 6 runs (3 in each regime), {0} given")]
    TooFewForTwo(usize),
    #[error(
        "no split of a = {0} … {1} leaves both regimes 3 runs spanning a factor of {MIN_REGIME_SPAN} in a: no two exponents can be told apart"
    )]
    NarrowRegimes(f64, f64),
    #[error("regression failed: {0}")]
    Regression(String),
}

/// Fits y = c·a^p to the points (a_i, y_i).
pub fn power_law(a: &[f64], y: &[f64]) -> Result<PowerLaw, FitError> {
    let n = a.len().min(y.len());
    if n < 3 {
        return Err(FitError::TooFew(n));
    }
    for (index, (&a, &y)) in a.iter().zip(y).enumerate() {
        if !(a > 0.0 && y > 0.0) {
            return Err(FitError::NotPositive { index, a, y });
        }
    }
    if a.iter().all(|&v| v == a[0]) {
        return Err(FitError::Degenerate(a[0]));
    }
    let lx: Vec<f64> = a[..n].iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y[..n].iter().map(|v| v.ln()).collect();
    let data = RegressionDataBuilder::new()
        .build_from(vec![("Y", ly.clone()), ("X", lx.clone())])
        .map_err(|e| FitError::Regression(e.to_string()))?;
    let model = FormulaRegressionBuilder::new()
        .data(&data)
        .formula("Y ~ X")
        .fit()
        .map_err(|e| FitError::Regression(e.to_string()))?;
    let (b0, p) = (model.parameters()[0], model.parameters()[1]);
    let (se0, sep) = (model.se()[0], model.se()[1]);
    let residuals: Vec<f64> = lx.iter().zip(&ly).map(|(x, y)| y - (b0 + p * x)).collect();
    let mean = residuals.iter().sum::<f64>() / n as f64;
    let sd = (residuals.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n as f64 - 1.0)).sqrt();
    let c = b0.exp();
    Ok(PowerLaw {
        exponent: p,
        exponent_se: sep,
        prefactor: c,
        prefactor_se: c * se0,
        r_squared: model.rsquared(),
        residual_sd: sd,
        runs: n,
    })
}

/// Two power laws, one below and one above a break point, the split of the
/// runs (sorted by a) chosen to minimise the total squared residual of log y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoRegime {
    pub low: PowerLaw,
    pub high: PowerLaw,
    /// Where the two fitted lines cross, if that lies between the last run
    /// of the low regime and the first of the high one; otherwise the
    /// geometric mean of those two a.
    pub break_a: f64,
    /// The largest a of the low regime and the smallest of the high one.
    pub split: (f64, f64),
    /// Σ (log y − fit)² over both regimes.
    pub ssr: f64,
}

fn ssr(law: &PowerLaw, a: &[f64], y: &[f64]) -> f64 {
    a.iter()
        .zip(y)
        .map(|(a, y)| (y.ln() - law.prefactor.ln() - law.exponent * a.ln()).powi(2))
        .sum()
}

/// The smallest ratio of largest to smallest a a regime of the two-regime
/// fit may span: the seeds of one sweep point (a few per cent apart in a)
/// or two neighbouring points are no regime.
pub const MIN_REGIME_SPAN: f64 = 1.5;

/// Fits [`TwoRegime`] to the points (a_i, y_i): the split with the least
/// squared residual among those that leave each regime at least 3 runs
/// spanning [`MIN_REGIME_SPAN`] in a.
pub fn two_regime(a: &[f64], y: &[f64]) -> Result<TwoRegime, FitError> {
    let n = a.len().min(y.len());
    if n < 6 {
        return Err(FitError::TooFewForTwo(n));
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| a[i].total_cmp(&a[j]));
    let (a, y): (Vec<f64>, Vec<f64>) = order.iter().map(|&i| (a[i], y[i])).unzip();
    let mut best: Option<TwoRegime> = None;
    for s in 3..=n - 3 {
        if a[s - 1] == a[s] || a[s - 1] < MIN_REGIME_SPAN * a[0] || a[n - 1] < MIN_REGIME_SPAN * a[s] {
            continue;
        }
        let (Ok(low), Ok(high)) = (power_law(&a[..s], &y[..s]), power_law(&a[s..], &y[s..])) else {
            continue;
        };
        let total = ssr(&low, &a[..s], &y[..s]) + ssr(&high, &a[s..], &y[s..]);
        if best.is_some_and(|b| b.ssr <= total) {
            continue;
        }
        let split = (a[s - 1], a[s]);
        let cross = ((high.prefactor.ln() - low.prefactor.ln()) / (low.exponent - high.exponent)).exp();
        let break_a = if cross.is_finite() && cross >= split.0 && cross <= split.1 {
            cross
        } else {
            (split.0 * split.1).sqrt()
        };
        best = Some(TwoRegime {
            low,
            high,
            break_a,
            split,
            ssr: total,
        });
    }
    best.ok_or(FitError::NarrowRegimes(a[0], a[n - 1]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_power_law_gives_its_exponent_back() {
        let a: Vec<f64> = (1..=8).map(|k| 0.3 * k as f64).collect();
        let y: Vec<f64> = a.iter().map(|a| 2.5 * a.powf(0.9)).collect();
        let f = power_law(&a, &y).unwrap();
        assert!((f.exponent - 0.9).abs() < 1e-9, "{}", f.exponent);
        assert!((f.prefactor - 2.5).abs() < 1e-9, "{}", f.prefactor);
        assert!(f.exponent_se < 1e-9 && f.residual_sd < 1e-9);
        assert!((f.r_squared - 1.0).abs() < 1e-12);
    }

    #[test]
    fn noisy_data_gives_the_textbook_standard_error() {
        // log y = 0.5 + 0.7·log a + e with fixed "noise" e: the standard
        // error of the slope is s/sqrt(Σ(x − x̄)²), s² = Σ r²/(n − 2).
        let a: Vec<f64> = (1..=10).map(|k| k as f64).collect();
        let e = [0.05, -0.03, 0.02, -0.06, 0.04, 0.01, -0.02, 0.03, -0.05, 0.01];
        let y: Vec<f64> = a.iter().zip(e).map(|(a, e)| (0.5 + 0.7 * a.ln() + e).exp()).collect();
        let f = power_law(&a, &y).unwrap();
        let x: Vec<f64> = a.iter().map(|a| a.ln()).collect();
        let ly: Vec<f64> = y.iter().map(|y| y.ln()).collect();
        let (xm, ym) = (x.iter().sum::<f64>() / 10.0, ly.iter().sum::<f64>() / 10.0);
        let sxx: f64 = x.iter().map(|x| (x - xm).powi(2)).sum();
        let slope = x.iter().zip(&ly).map(|(x, y)| (x - xm) * (y - ym)).sum::<f64>() / sxx;
        let icpt = ym - slope * xm;
        let s2 = x
            .iter()
            .zip(&ly)
            .map(|(x, y)| (y - icpt - slope * x).powi(2))
            .sum::<f64>()
            / 8.0;
        assert!((f.exponent - slope).abs() < 1e-12);
        assert!(
            (f.exponent_se - (s2 / sxx).sqrt()).abs() < 1e-12,
            "{} vs {}",
            f.exponent_se,
            (s2 / sxx).sqrt()
        );
        assert!(f.exponent_se > 0.0);
    }

    #[test]
    fn two_exact_regimes_are_found_with_their_break() {
        // y = 1.2·a below a = 2.5 and 1.2·2.5^(1/3)·a^(2/3) above: continuous.
        let a: Vec<f64> = (0..16).map(|k| 0.3 * 1.25f64.powi(k)).collect();
        let y: Vec<f64> = a
            .iter()
            .map(|&a| {
                if a < 2.5 {
                    1.2 * a
                } else {
                    1.2 * 2.5f64.powf(1.0 / 3.0) * a.powf(2.0 / 3.0)
                }
            })
            .collect();
        let f = two_regime(&a, &y).unwrap();
        assert!((f.low.exponent - 1.0).abs() < 1e-9, "{}", f.low.exponent);
        assert!((f.high.exponent - 2.0 / 3.0).abs() < 1e-9, "{}", f.high.exponent);
        assert!((f.break_a - 2.5).abs() < 1e-9, "{}", f.break_a);
        assert!(f.ssr < 1e-18);
        assert_eq!((f.low.runs, f.high.runs), (10, 6));
        assert!(matches!(two_regime(&a[..5], &y[..5]), Err(FitError::TooFewForTwo(5))));
        // Three seeds at each of two a values: no regime spans 1.5× in a.
        let a2 = [0.53, 0.54, 0.55, 2.35, 2.38, 2.39];
        let y2 = [1.05, 0.93, 1.0, 3.3, 3.6, 3.1];
        assert!(matches!(two_regime(&a2, &y2), Err(FitError::NarrowRegimes(..))));
        // Six runs 1.2× apart: three-run regimes span 1.2² = 1.44 < 1.5, refused too.
        let a3: Vec<f64> = (0..6).map(|k| 0.3 * 1.2f64.powi(k)).collect();
        assert!(matches!(two_regime(&a3, &a3), Err(FitError::NarrowRegimes(..))));
    }

    #[test]
    fn bad_input_is_named() {
        assert!(matches!(power_law(&[1.0, 2.0], &[1.0, 2.0]), Err(FitError::TooFew(2))));
        let e = power_law(&[1.0, 2.0, 0.0], &[1.0, 2.0, 3.0]).unwrap_err().to_string();
        assert!(e.contains("run 2") && e.contains("must both be > 0"), "{e}");
        assert!(matches!(
            power_law(&[2.0; 3], &[1.0, 2.0, 3.0]),
            Err(FitError::Degenerate(_))
        ));
    }
}

/// Which runout a fit uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Runout {
    /// R∞/R0.
    Ratio,
    /// (R∞ − R0)/R0, the study's normalised runout.
    Excess,
    /// The robust front over R0 (the larger side).
    Front,
    /// (front − R0)/R0: the robust front in the study's normalised form
    /// (for runs whose farthest grain is a lone one far out).
    FrontExcess,
    /// The study's own measure: the farthest grain centre over R0.
    Centre,
}

impl Runout {
    /// The column of `analyze summary --csv` that holds it.
    pub fn column(self) -> &'static str {
        match self {
            Runout::Ratio => "R_inf/R0",
            Runout::Excess => "(R_inf-R0)/R0",
            Runout::Front => "front/R0",
            Runout::FrontExcess => "(front-R0)/R0",
            Runout::Centre => "R_centre/R0",
        }
    }

    /// The column of `analyze summary --csv` it is read from, and the
    /// offset added to that column's value.
    fn source(self) -> (&'static str, f64) {
        match self {
            Runout::FrontExcess => (Runout::Front.column(), -1.0),
            other => (other.column(), 0.0),
        }
    }
}

/// One run as a fit sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    pub discs_per_grain: u32,
    /// μ of the run.
    pub friction: f64,
    /// Contact law of the run.
    pub law: LawKind,
    /// μ_r of the run's rolling resistance (0 without) and α of its collapse.
    pub rolling_friction: f64,
    pub drag: f64,
    /// R0 (L): runs of one sweep point (seeds) share it.
    pub half_width: f64,
    pub aspect_ratio: f64,
    pub runout: f64,
}

/// The runs of one group that share R0 (seeds of one sweep point):
/// (mean a, mean runout, standard deviation of the runout, runs), by a.
pub fn seed_means(points: &[&Point]) -> Vec<(f64, f64, f64, usize)> {
    let mut r0: Vec<f64> = points.iter().map(|p| p.half_width).collect();
    r0.sort_by(f64::total_cmp);
    r0.dedup();
    let mut means: Vec<(f64, f64, f64, usize)> = r0
        .iter()
        .map(|&r| {
            let same: Vec<&&Point> = points.iter().filter(|p| p.half_width == r).collect();
            let n = same.len() as f64;
            let a = same.iter().map(|p| p.aspect_ratio).sum::<f64>() / n;
            let y = same.iter().map(|p| p.runout).sum::<f64>() / n;
            let sd = if same.len() > 1 {
                (same.iter().map(|p| (p.runout - y).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
            } else {
                0.0
            };
            (a, y, sd, same.len())
        })
        .collect();
    means.sort_by(|p, q| p.0.total_cmp(&q.0));
    means
}

/// Splits one CSV line (fields may be quoted with "").
pub(crate) fn csv_fields(line: &str) -> Vec<String> {
    let (mut fields, mut field, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(std::mem::take(&mut field)),
            _ => field.push(c),
        }
    }
    fields.push(field);
    fields
}

/// Points from a table written by `analyze summary --csv`.
pub fn points_from_csv(text: &str, runout: Runout) -> Result<Vec<Point>, String> {
    let mut lines = text.lines();
    let header = csv_fields(lines.next().ok_or("empty table")?);
    let find = |name: &str| {
        header
            .iter()
            .position(|h| h == name || h.starts_with(&format!("{name} [")))
            .ok_or(format!(
                "no column {name:?} (write the table with `analyze summary --csv`)"
            ))
    };
    let (source, offset) = runout.source();
    let (nl, a, y) = (find("N_l")?, find("a")?, find(source)?);
    let (mu, r0, law) = (find("mu")?, find("R0")?, find("law")?);
    // Tables written before these columns: no rolling resistance, MODEL.md's α = 1.
    let (mu_r, drag) = (find("mu_r").ok(), find("drag").ok());
    lines
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(k, l)| {
            let f = csv_fields(l);
            let get = |c: usize| -> Result<f64, String> {
                f.get(c)
                    .ok_or(format!("row {}: missing column {}", k + 1, header[c]))?
                    .parse::<f64>()
                    .map_err(|e| format!("row {}: {}: {e}", k + 1, header[c]))
            };
            let name = f.get(law).map_or("", |v| v.as_str());
            Ok(Point {
                discs_per_grain: get(nl)? as u32,
                friction: get(mu)?,
                rolling_friction: mu_r.map_or(Ok(0.0), get)?,
                drag: drag.map_or(Ok(DEFAULT_DRAG), get)?,
                law: LawKind::from_name(name)
                    .ok_or(format!("row {}: law {name:?} is none of wca, linear, hertz", k + 1))?,
                half_width: get(r0)?,
                aspect_ratio: get(a)?,
                runout: get(y)? + offset,
            })
        })
        .collect()
}

/// α of MODEL.md §1, taken for tables without a drag column.
pub const DEFAULT_DRAG: f64 = 1.0;

/// A group of runs fitted together: one grain shape N_l, one μ, one law,
/// one rolling resistance μ_r and one collapse drag α.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Group {
    pub discs_per_grain: u32,
    pub friction: f64,
    pub law: LawKind,
    pub rolling_friction: f64,
    pub drag: f64,
}

impl Group {
    /// "N_l = 1, μ = 0.5, wca", with μ_r when there is rolling resistance
    /// and α when it is not MODEL.md's.
    pub fn label(&self) -> String {
        let mut label = format!(
            "N_l = {}, μ = {}, {}",
            self.discs_per_grain,
            self.friction,
            self.law.name()
        );
        if self.rolling_friction != 0.0 {
            label += &format!(", μ_r = {}", self.rolling_friction);
        }
        if self.drag != DEFAULT_DRAG {
            label += &format!(", α = {}", self.drag);
        }
        label
    }
    pub fn holds(&self, p: &Point) -> bool {
        p.discs_per_grain == self.discs_per_grain
            && p.friction == self.friction
            && p.law == self.law
            && p.rolling_friction == self.rolling_friction
            && p.drag == self.drag
    }
}

/// The groups (N_l, μ, law) present in `points`, sorted.
pub fn groups(points: &[Point]) -> Vec<Group> {
    let mut g: Vec<Group> = points
        .iter()
        .map(|p| Group {
            discs_per_grain: p.discs_per_grain,
            friction: p.friction,
            law: p.law,
            rolling_friction: p.rolling_friction,
            drag: p.drag,
        })
        .collect();
    g.sort_by(|a, b| {
        a.discs_per_grain
            .cmp(&b.discs_per_grain)
            .then(a.friction.total_cmp(&b.friction))
            .then((a.law as u8).cmp(&(b.law as u8)))
            .then(b.drag.total_cmp(&a.drag))
            .then(a.rolling_friction.total_cmp(&b.rolling_friction))
    });
    g.dedup();
    g
}

/// (a, runout) of the runs of `group`.
pub fn columns(points: &[Point], group: Group) -> (Vec<f64>, Vec<f64>) {
    points
        .iter()
        .filter(|p| group.holds(p))
        .map(|p| (p.aspect_ratio, p.runout))
        .unzip()
}

/// Fits each (N_l, μ, law) group separately.
pub fn by_group(points: &[Point]) -> Vec<(Group, Result<PowerLaw, FitError>)> {
    groups(points)
        .into_iter()
        .map(|g| {
            let (a, y) = columns(points, g);
            (g, power_law(&a, &y))
        })
        .collect()
}

#[cfg(test)]
mod table_tests {
    use super::*;

    #[test]
    fn summary_csv_is_read_back_and_grouped() {
        let mut text = String::from("file,N_l,mu,law,R0 [L],a,R_inf/R0,(R_inf-R0)/R0,front/R0\n");
        let sets = [
            (1u32, 0.5, "wca", 2.0, 0.9),
            (5, 0.5, "wca", 1.5, 0.6),
            (1, 0.3, "wca", 2.2, 0.8),
            (1, 0.5, "linear", 2.1, 0.7),
        ];
        for (nl, mu, law, c, p) in sets {
            for k in 1..=5 {
                let a = 0.5 * k as f64;
                text += &format!(
                    "\"run,{nl},{k}.h5\",{nl},{mu},{law},{k},{a},0,{},0\n",
                    c * f64::powf(a, p)
                );
            }
        }
        let points = points_from_csv(&text, Runout::Excess).unwrap();
        assert_eq!(points.len(), 20);
        let fits = by_group(&points);
        let found: Vec<(u32, f64, LawKind, f64)> = fits
            .iter()
            .map(|(g, f)| (g.discs_per_grain, g.friction, g.law, f.as_ref().unwrap().exponent))
            .collect();
        assert_eq!(found.len(), 4);
        let want = [
            (1, 0.3, LawKind::Wca, 0.8),
            (1, 0.5, LawKind::Wca, 0.9),
            (1, 0.5, LawKind::Linear, 0.7),
            (5, 0.5, LawKind::Wca, 0.6),
        ];
        for ((nl, mu, law, p), want) in found.iter().zip(want) {
            assert_eq!((*nl, *mu, *law), (want.0, want.1, want.2));
            assert!((p - want.3).abs() < 1e-9, "{p}");
        }
        assert!(
            points_from_csv(&text.replace(",linear,", ",soft,"), Runout::Excess)
                .unwrap_err()
                .contains("law \"soft\" is none of")
        );
        assert!(
            points_from_csv("file,a\n", Runout::Front)
                .unwrap_err()
                .contains("no column \"N_l\"")
        );
    }

    /// (front − R0)/R0 is read from the table's front/R0 column less one:
    /// fronts of 1 + 2·a^0.7 give the exponent 0.7 and the prefactor 2.
    #[test]
    fn front_excess_is_the_front_less_one() {
        let mut text = String::from("file,N_l,mu,law,R0 [L],a,R_inf/R0,(R_inf-R0)/R0,front/R0\n");
        for k in 1..=5 {
            let a = 0.5 * k as f64;
            text += &format!("run-{k}.h5,1,0.5,wca,{k},{a},40,39,{}\n", 1.0 + 2.0 * a.powf(0.7));
        }
        let points = points_from_csv(&text, Runout::FrontExcess).unwrap();
        let fits = by_group(&points);
        let fit = fits[0].1.as_ref().unwrap();
        assert!(
            (fit.exponent - 0.7).abs() < 1e-9 && (fit.prefactor - 2.0).abs() < 1e-9,
            "{fit:?}"
        );
        assert_eq!(Runout::FrontExcess.column(), "(front-R0)/R0");
    }
}

#[cfg(test)]
mod seed_tests {
    use super::*;

    /// Runs that differ in rolling resistance or in the collapse's drag are
    /// fitted apart, and the label says how they differ; a table without
    /// those columns reads as none and MODEL.md's α.
    #[test]
    fn rolling_resistance_and_drag_make_their_own_groups() {
        let p = |mu_r: f64, drag: f64| Point {
            discs_per_grain: 1,
            friction: 0.5,
            law: LawKind::Wca,
            rolling_friction: mu_r,
            drag,
            half_width: 10.0,
            aspect_ratio: 1.0,
            runout: 2.0,
        };
        let g = groups(&[p(0.0, 1.0), p(0.1, 1.0), p(0.1, 0.0), p(0.0, 1.0)]);
        let labels: Vec<String> = g.iter().map(Group::label).collect();
        assert_eq!(
            labels,
            [
                "N_l = 1, μ = 0.5, wca",
                "N_l = 1, μ = 0.5, wca, μ_r = 0.1",
                "N_l = 1, μ = 0.5, wca, μ_r = 0.1, α = 0"
            ]
        );
        assert!(g[1].holds(&p(0.1, 1.0)) && !g[1].holds(&p(0.1, 0.0)) && !g[0].holds(&p(0.1, 1.0)));
        let old = "N_l,mu,law,R0,a,(R_inf-R0)/R0\n1,0.5,wca,10,1.0,2.0\n";
        let read = points_from_csv(old, Runout::Excess).unwrap();
        assert_eq!((read[0].rolling_friction, read[0].drag), (0.0, DEFAULT_DRAG));
    }

    #[test]
    fn seeds_of_one_point_give_mean_and_spread() {
        let p = |r0: f64, a: f64, y: f64| Point {
            discs_per_grain: 1,
            friction: 0.5,
            law: LawKind::Wca,
            rolling_friction: 0.0,
            drag: DEFAULT_DRAG,
            half_width: r0,
            aspect_ratio: a,
            runout: y,
        };
        let pts = [
            p(10.0, 1.0, 2.0),
            p(10.0, 1.2, 4.0),
            p(5.0, 3.0, 6.0),
            p(10.0, 1.1, 3.0),
        ];
        let refs: Vec<&Point> = pts.iter().collect();
        let m = seed_means(&refs);
        assert_eq!(m.len(), 2);
        assert!((m[0].0 - 1.1).abs() < 1e-12 && (m[0].1 - 3.0).abs() < 1e-12);
        assert!((m[0].2 - 1.0).abs() < 1e-12 && m[0].3 == 3, "sample sd of 2, 3, 4 is 1");
        assert_eq!((m[1].1, m[1].2, m[1].3), (6.0, 0.0, 1));
    }
}

/// Whether [`fit_groups`] adds the two-regime fit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TwoRegimes {
    Off,
    /// For every group; a group that cannot have it is an error.
    Required,
    /// For the groups that can have it (enough runs over a wide enough range of a).
    WherePossible,
}

/// The fits of every (N_l, μ, law) group — one power law, and the two-regime
/// fit as `two` asks — as a table, and the groups for the log–log figure
/// (runs, seed means with their spread, fitted lines).
pub fn fit_groups(
    points: &[Point],
    runout: Runout,
    two: TwoRegimes,
) -> Result<(crate::table::Table, Vec<crate::plot::PowerLawGroup>), String> {
    use crate::table::{Cell, Table};
    let mut t = Table::new(&[
        ("N_l", ""),
        ("mu", ""),
        ("law", ""),
        ("mu_r", ""),
        ("drag", "M T-1"),
        ("runout", ""),
        ("regime", ""),
        ("a_from", ""),
        ("a_to", ""),
        ("p", ""),
        ("p_se", ""),
        ("prefactor", ""),
        ("prefactor_se", ""),
        ("R2", ""),
        ("residual_sd", ""),
        ("runs", ""),
        ("break_a", ""),
    ]);
    let mut figure = Vec::new();
    for g in groups(points) {
        let (a, y) = columns(points, g);
        let (lo, hi) = a.iter().fold((f64::MAX, f64::MIN), |(l, h), &v| (l.min(v), h.max(v)));
        let one = power_law(&a, &y).map_err(|e| format!("{}: {e}", g.label()))?;
        let mut fits = vec![("all", one, lo, hi, f64::NAN)];
        let mut label = format!("{}: p = {:.3} ± {:.3}", g.label(), one.exponent, one.exponent_se);
        let split = match two {
            TwoRegimes::Off => None,
            TwoRegimes::Required => Some(two_regime(&a, &y).map_err(|e| format!("{}: {e}", g.label()))?),
            TwoRegimes::WherePossible => two_regime(&a, &y).ok(),
        };
        if let Some(f) = split {
            fits.push(("low", f.low, lo, f.split.0, f.break_a));
            fits.push(("high", f.high, f.split.1, hi, f.break_a));
            label = format!(
                "{}: p = {:.3} ± {:.3} below a = {:.2}, {:.3} ± {:.3} above",
                g.label(),
                f.low.exponent,
                f.low.exponent_se,
                f.break_a,
                f.high.exponent,
                f.high.exponent_se
            );
        }
        let mut lines = Vec::new();
        for &(regime, f, from, to, brk) in &fits {
            t.rows.push(vec![
                Cell::Integer(g.discs_per_grain as i64),
                Cell::Number(g.friction),
                Cell::Text(g.law.name().into()),
                Cell::Number(g.rolling_friction),
                Cell::Number(g.drag),
                Cell::Text(runout.column().into()),
                Cell::Text(regime.into()),
                Cell::Number(from),
                Cell::Number(to),
                Cell::Number(f.exponent),
                Cell::Number(f.exponent_se),
                Cell::Number(f.prefactor),
                Cell::Number(f.prefactor_se),
                Cell::Number(f.r_squared),
                Cell::Number(f.residual_sd),
                Cell::Integer(f.runs as i64),
                Cell::Number(brk),
            ]);
            // With two regimes the figure shows them; the single law is in the table.
            if fits.len() == 1 || regime != "all" {
                let (from, to) = match regime {
                    "low" => (from, brk),
                    "high" => (brk, to),
                    _ => (from, to),
                };
                lines.push((f.prefactor, f.exponent, from, to, false));
            }
        }
        let members: Vec<&Point> = points.iter().filter(|p| g.holds(p)).collect();
        let means = seed_means(&members)
            .into_iter()
            .filter(|m| m.3 > 1)
            .map(|m| (m.0, m.1, m.2))
            .collect();
        figure.push(crate::plot::PowerLawGroup {
            label,
            points: a.iter().copied().zip(y.iter().copied()).collect(),
            means,
            lines,
        });
    }
    Ok((t, figure))
}

impl Runout {
    /// The run as a fit point, with this runout.
    pub fn point(self, s: &crate::summary::Summary) -> Point {
        let r0 = s.half_width;
        Point {
            discs_per_grain: s.discs_per_grain,
            friction: s.friction,
            law: s.law,
            rolling_friction: s.rolling_friction,
            drag: s.collapse_drag,
            half_width: r0,
            aspect_ratio: s.aspect_ratio,
            runout: match self {
                Runout::Ratio => s.runout / r0,
                Runout::Excess => (s.runout - r0) / r0,
                Runout::Front => s.front_left.max(s.front_right) / r0,
                Runout::FrontExcess => (s.front_left.max(s.front_right) - r0) / r0,
                Runout::Centre => s.runout_centre / r0,
            },
        }
    }
}
