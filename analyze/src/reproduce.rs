//! Does a rerun reproduce a committed report? Each recording's H0 and
//! R∞/R0 against the row of the same file name in a report's `runs.csv`,
//! digit for digit (as the CSV writes them: every digit of the f64), with
//! the engine that made each side.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use schemas::Recording;

use crate::table::{Cell, Table};

/// One side of a comparison: H0 and R∞/R0 as `runs.csv` writes them, and
/// the engine that recorded the run.
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    pub initial_height: String,
    pub runout_ratio: String,
    pub engine: String,
}

/// One recording against its committed row (None: no row of that name).
#[derive(Clone, Debug)]
pub struct Comparison {
    pub file: String,
    pub committed: Option<Measured>,
    pub now: Measured,
}

impl Comparison {
    /// H0 and R∞/R0 agree to every digit.
    pub fn identical(&self) -> bool {
        self.committed
            .as_ref()
            .is_some_and(|c| c.initial_height == self.now.initial_height && c.runout_ratio == self.now.runout_ratio)
    }
}

/// The rows of a report's `runs.csv` by file name.
pub fn committed_rows(text: &str, origin: &str) -> anyhow::Result<HashMap<String, Measured>> {
    let mut lines = text.lines();
    let header = crate::fit::csv_fields(lines.next().ok_or_else(|| anyhow::anyhow!("{origin}: empty table"))?);
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| anyhow::anyhow!("{origin}: no column {name:?} (not a runs.csv of `analyze report`)"))
    };
    let (file, h0, ratio) = (col("file")?, col("H0 [L]")?, col("R_inf/R0")?);
    // Reports written before provenance was recorded have no engine column.
    let engine = header.iter().position(|h| h == "engine");
    let mut rows = HashMap::new();
    for line in lines.filter(|l| !l.trim().is_empty()) {
        let f = crate::fit::csv_fields(line);
        let get = |k: usize| f.get(k).cloned().unwrap_or_default();
        rows.insert(
            get(file),
            Measured {
                initial_height: get(h0),
                runout_ratio: get(ratio),
                engine: engine.map_or_else(|| "unrecorded".into(), get),
            },
        );
    }
    Ok(rows)
}

/// Each recording against the committed `runs_csv`.
pub fn compare(runs_csv: &Path, recordings: &[PathBuf]) -> anyhow::Result<Vec<Comparison>> {
    let text =
        std::fs::read_to_string(runs_csv).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", runs_csv.display()))?;
    let committed = committed_rows(&text, &runs_csv.display().to_string())?;
    let mut out = Vec::new();
    for path in recordings {
        let rec = Recording::open(path)?;
        let s = crate::summary::summarize(&rec, crate::summary::FrontOptions::default())?;
        let file = path
            .file_name()
            .map_or(String::new(), |f| f.to_string_lossy().into_owned());
        out.push(Comparison {
            committed: committed.get(&file).cloned(),
            now: Measured {
                initial_height: Cell::Number(s.initial_height).csv(),
                runout_ratio: Cell::Number(s.runout / s.half_width).csv(),
                engine: s.origin.engine(),
            },
            file,
        });
    }
    Ok(out)
}

/// The comparisons as a table: both sides' H0, R∞/R0 and engines, and
/// whether they agree.
pub fn table(comparisons: &[Comparison]) -> Table {
    let mut t = Table::new(&[
        ("file", ""),
        ("same", ""),
        ("H0 committed", "L"),
        ("H0 now", "L"),
        ("R_inf/R0 committed", ""),
        ("R_inf/R0 now", ""),
        ("engine committed", ""),
        ("engine now", ""),
    ]);
    for c in comparisons {
        let missing = Measured {
            initial_height: "–".into(),
            runout_ratio: "–".into(),
            engine: "not in runs.csv".into(),
        };
        let old = c.committed.as_ref().unwrap_or(&missing);
        t.rows.push(vec![
            Cell::Text(c.file.clone()),
            Cell::Text(if c.identical() { "yes" } else { "NO" }.into()),
            Cell::Text(old.initial_height.clone()),
            Cell::Text(c.now.initial_height.clone()),
            Cell::Text(old.runout_ratio.clone()),
            Cell::Text(c.now.runout_ratio.clone()),
            Cell::Text(old.engine.clone()),
            Cell::Text(c.now.engine.clone()),
        ]);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_read_by_file_name_with_or_without_an_engine_column() {
        let with = "file,N_l,H0 [L],a,R_inf/R0,engine,host_cpu\n\
                    run-0001.h5,1,1.754e1,8.77e-1,2.61e0,ce90474,\"CPU, 2 GHz\"\n";
        let rows = committed_rows(with, "t").unwrap();
        let r = &rows["run-0001.h5"];
        assert_eq!(
            (r.initial_height.as_str(), r.runout_ratio.as_str(), r.engine.as_str()),
            ("1.754e1", "2.61e0", "ce90474")
        );
        let without = "file,H0 [L],R_inf/R0\nrun-0002.h5,3e0,4e0\n";
        assert_eq!(
            committed_rows(without, "t").unwrap()["run-0002.h5"].engine,
            "unrecorded"
        );
        assert!(
            committed_rows("file,a\n", "t")
                .unwrap_err()
                .to_string()
                .contains("H0 [L]")
        );
    }

    #[test]
    fn one_digit_of_difference_is_not_identical() {
        let m = |h: &str| Measured {
            initial_height: h.into(),
            runout_ratio: "2.9e0".into(),
            engine: "x".into(),
        };
        let c = |committed: Option<Measured>| Comparison {
            file: "f".into(),
            committed,
            now: m("1.7540000000000001e1"),
        };
        assert!(c(Some(m("1.7540000000000001e1"))).identical());
        assert!(!c(Some(m("1.754e1"))).identical());
        assert!(!c(None).identical());
    }
}
