//! Results as a table: printed aligned, or written as CSV or JSON.

use std::io::Write;
use std::path::Path;

/// A value of a cell: numbers keep full precision in CSV and JSON.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    Number(f64),
    Integer(i64),
    Text(String),
}

impl Cell {
    fn shown(&self) -> String {
        match self {
            Cell::Number(v) => format!("{v:.6}"),
            Cell::Integer(v) => v.to_string(),
            Cell::Text(t) => t.clone(),
        }
    }
    /// The cell as CSV writes it: numbers as `{:e}`, every digit of the f64.
    pub(crate) fn csv(&self) -> String {
        match self {
            Cell::Number(v) => format!("{v:e}"),
            Cell::Integer(v) => v.to_string(),
            Cell::Text(t) if t.contains([',', '"', '\n']) => format!("\"{}\"", t.replace('"', "\"\"")),
            Cell::Text(t) => t.clone(),
        }
    }
    fn json(&self) -> serde_json::Value {
        match self {
            Cell::Number(v) if v.is_finite() => serde_json::json!(v),
            Cell::Number(_) => serde_json::Value::Null,
            Cell::Integer(v) => serde_json::json!(v),
            Cell::Text(t) => serde_json::json!(t),
        }
    }
}

/// Named columns with their units, and rows.
#[derive(Clone, Debug, Default)]
pub struct Table {
    /// (name, unit) of each column; the unit may be empty.
    pub columns: Vec<(String, String)>,
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    pub fn new(columns: &[(&str, &str)]) -> Table {
        Table {
            columns: columns.iter().map(|(n, u)| (n.to_string(), u.to_string())).collect(),
            rows: Vec::new(),
        }
    }

    /// The table as aligned text, one row per line, header first.
    pub fn text(&self) -> String {
        let header: Vec<String> = self
            .columns
            .iter()
            .map(|(n, u)| if u.is_empty() { n.clone() } else { format!("{n} [{u}]") })
            .collect();
        let cells: Vec<Vec<String>> = self.rows.iter().map(|r| r.iter().map(Cell::shown).collect()).collect();
        let width: Vec<usize> = (0..header.len())
            .map(|c| {
                cells
                    .iter()
                    .map(|r| r[c].chars().count())
                    .chain([header[c].chars().count()])
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let line = |r: &[String]| {
            r.iter()
                .zip(&width)
                .map(|(c, w)| format!("{c:>w$}"))
                .collect::<Vec<_>>()
                .join("  ")
        };
        let mut out = line(&header);
        for r in &cells {
            out.push('\n');
            out.push_str(&line(r));
        }
        out
    }

    /// The table as Markdown, numbers with `digits` significant figures
    /// (NaN shown as –, "not applicable").
    pub fn markdown(&self, digits: usize) -> String {
        let head: Vec<String> = self
            .columns
            .iter()
            .map(|(n, u)| if u.is_empty() { n.clone() } else { format!("{n} [{u}]") })
            .collect();
        let mut out = format!("| {} |\n|{}\n", head.join(" | "), "---|".repeat(head.len()));
        for r in &self.rows {
            let cells: Vec<String> = r
                .iter()
                .map(|c| match c {
                    Cell::Number(v) if !v.is_finite() => "–".into(),
                    Cell::Number(v) => significant(*v, digits),
                    Cell::Integer(v) => v.to_string(),
                    Cell::Text(t) => t.replace('|', "\\|"),
                })
                .collect();
            out += &format!("| {} |\n", cells.join(" | "));
        }
        out
    }

    /// The table as CSV (header: column names; units in a second header line
    /// would break readers, so they are in the names, `name [unit]`).
    pub fn csv(&self) -> String {
        let mut out = self
            .columns
            .iter()
            .map(|(n, u)| if u.is_empty() { n.clone() } else { format!("{n} [{u}]") })
            .collect::<Vec<_>>()
            .join(",");
        for r in &self.rows {
            out.push('\n');
            out.push_str(&r.iter().map(Cell::csv).collect::<Vec<_>>().join(","));
        }
        out.push('\n');
        out
    }

    /// The table as JSON: {"units": {...}, "rows": [{column: value}]}.
    pub fn json(&self) -> serde_json::Value {
        let units: serde_json::Map<String, serde_json::Value> = self
            .columns
            .iter()
            .map(|(n, u)| (n.clone(), serde_json::json!(u)))
            .collect();
        let rows: Vec<serde_json::Value> = self
            .rows
            .iter()
            .map(|r| {
                serde_json::Value::Object(
                    self.columns
                        .iter()
                        .zip(r)
                        .map(|((n, _), c)| (n.clone(), c.json()))
                        .collect(),
                )
            })
            .collect();
        serde_json::json!({ "units": units, "rows": rows })
    }

    /// Writes CSV or JSON to `path` (temporary name, then renamed).
    pub fn write(&self, path: &Path, json: bool) -> std::io::Result<()> {
        let text = if json {
            serde_json::to_string_pretty(&self.json()).expect("tables serialise") + "\n"
        } else {
            self.csv()
        };
        write_atomically(path, text.as_bytes())
    }
}

/// `v` to `digits` significant figures, without exponent for ordinary sizes.
pub fn significant(v: f64, digits: usize) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let magnitude = v.abs().log10().floor() as i32;
    if !(-4..6).contains(&magnitude) {
        return format!("{v:.prec$e}", prec = digits.saturating_sub(1));
    }
    let decimals = (digits as i32 - 1 - magnitude).max(0) as usize;
    format!("{v:.decimals$}")
}

/// Writes `bytes` to `path` through a temporary file, so that a file under
/// its final name is complete. A path that exists and is not a regular
/// file (`/dev/null`, `/dev/stdout`, a pipe) is written to directly: a
/// rename would replace the device or pipe itself with a file.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
        return std::fs::OpenOptions::new().write(true).open(path)?.write_all(bytes);
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = path.with_extension("partial");
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A table written to a pipe goes into the pipe, which stays a pipe (a
    /// rename over `/dev/null` once turned it into a regular file, and every
    /// later reader of `/dev/null` read the text written to it).
    #[test]
    fn a_pipe_or_device_is_written_to_not_replaced() {
        use std::os::unix::fs::FileTypeExt;
        let dir = std::env::temp_dir().join(format!("analyze-pipe-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fifo = dir.join("out.csv");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status().unwrap();
        assert!(made.success());
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read(&fifo).unwrap())
        };
        write_atomically(&fifo, b"a,b\n1,2\n").unwrap();
        // Before joining: a replaced pipe would leave the reader waiting.
        assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
        assert_eq!(reader.join().unwrap(), b"a,b\n1,2\n");
        std::fs::remove_dir_all(dir).ok();
    }

    #[test]
    fn csv_json_and_text_hold_the_same_values() {
        let mut t = Table::new(&[("file", ""), ("runout", "L"), ("frames", "")]);
        t.rows.push(vec![
            Cell::Text("a,b.h5".into()),
            Cell::Number(0.1 + 0.2),
            Cell::Integer(7),
        ]);
        assert_eq!(t.csv(), "file,runout [L],frames\n\"a,b.h5\",3.0000000000000004e-1,7\n");
        let j = t.json();
        assert_eq!(j["rows"][0]["runout"].as_f64().unwrap(), 0.1 + 0.2);
        assert_eq!(j["units"]["runout"], "L");
        assert!(t.text().contains("runout [L]"));
    }
}
