//! Power-law fits of runout against the aspect ratio, y = c·a^p, by least
//! squares on log y = log c + p·log a (linregress): the exponent and the
//! prefactor with their standard errors, R², the spread of the residuals.

use linregress::{FormulaRegressionBuilder, RegressionDataBuilder};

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
}

impl Runout {
    /// The column of `analyze summary --csv` that holds it.
    pub fn column(self) -> &'static str {
        match self {
            Runout::Ratio => "R_inf/R0",
            Runout::Excess => "(R_inf-R0)/R0",
            Runout::Front => "front/R0",
        }
    }
}

/// One run as a fit sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    pub discs_per_grain: u32,
    pub aspect_ratio: f64,
    pub runout: f64,
}

/// Splits one CSV line (fields may be quoted with "").
fn csv_fields(line: &str) -> Vec<String> {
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
    let (nl, a, y) = (find("N_l")?, find("a")?, find(runout.column())?);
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
            Ok(Point {
                discs_per_grain: get(nl)? as u32,
                aspect_ratio: get(a)?,
                runout: get(y)?,
            })
        })
        .collect()
}

/// Fits each N_l group separately: (N_l, fit).
pub fn by_grain_shape(points: &[Point]) -> Vec<(u32, Result<PowerLaw, FitError>)> {
    let mut shapes: Vec<u32> = points.iter().map(|p| p.discs_per_grain).collect();
    shapes.sort_unstable();
    shapes.dedup();
    shapes
        .into_iter()
        .map(|nl| {
            let group: Vec<&Point> = points.iter().filter(|p| p.discs_per_grain == nl).collect();
            let a: Vec<f64> = group.iter().map(|p| p.aspect_ratio).collect();
            let y: Vec<f64> = group.iter().map(|p| p.runout).collect();
            (nl, power_law(&a, &y))
        })
        .collect()
}

#[cfg(test)]
mod table_tests {
    use super::*;

    #[test]
    fn summary_csv_is_read_back_and_grouped() {
        let mut text = String::from("file,N_l,a,R_inf/R0,(R_inf-R0)/R0,front/R0\n");
        for (nl, c, p) in [(1u32, 2.0, 0.9), (5, 1.5, 0.6)] {
            for k in 1..=5 {
                let a = 0.5 * k as f64;
                text += &format!("\"run,{nl},{k}.h5\",{nl},{a},0,{},0\n", c * f64::powf(a, p));
            }
        }
        let points = points_from_csv(&text, Runout::Excess).unwrap();
        assert_eq!(points.len(), 10);
        let fits = by_grain_shape(&points);
        assert_eq!(fits.len(), 2);
        assert!((fits[0].1.as_ref().unwrap().exponent - 0.9).abs() < 1e-9);
        assert!((fits[1].1.as_ref().unwrap().exponent - 0.6).abs() < 1e-9);
        assert!(
            points_from_csv("file,a\n", Runout::Front)
                .unwrap_err()
                .contains("no column \"N_l\"")
        );
    }
}
