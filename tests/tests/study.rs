//! The study pipeline end to end on the miniature sweep: `sim sweep`
//! records the runs, `analyze report` measures them and writes the report.

use std::path::PathBuf;
use std::process::Command;

/// A workspace binary, built beside this test (`cargo test --workspace` builds them).
fn binary(name: &str) -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().and_then(|d| d.parent()).unwrap();
    let path = dir.join(name);
    assert!(
        path.exists(),
        "{} is not built: run the tests with `cargo test --workspace --release`",
        path.display()
    );
    path
}

#[test]
fn a_miniature_sweep_is_recorded_and_reported() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let dir = std::env::temp_dir().join(format!("study-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(binary("sim"))
        .args(["sweep"])
        .arg(root.join("data/sweeps/mini.toml"))
        .arg("-o")
        .arg(&dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("4 completed"), "{err}");

    let out = Command::new(binary("analyze"))
        .arg("report")
        .arg(&dir)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("report of 4 runs (0 left out)"), "{text}");
    let report = dir.join("report");
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    for section in [
        "## Geometry",
        "## Runout against a",
        "## Published 2D laws",
        "## Final height",
        "## Every run",
    ] {
        assert!(md.contains(section), "report lacks {section}");
    }
    for figure in ["runout", "final_height", "profiles", "failure_angle", "detached"] {
        for ext in ["png", "svg"] {
            let f = report.join(format!("{figure}.{ext}"));
            assert!(
                std::fs::metadata(&f).map(|m| m.len() > 1000).unwrap_or(false),
                "{}",
                f.display()
            );
            assert!(md.contains(&format!("({figure}.{ext})")), "report links {figure}.{ext}");
        }
    }
    // The report names the engine that recorded the runs and the analyzer that wrote it.
    let engine = match (sim::run::origin::COMMIT, sim::run::origin::TREE) {
        ("unknown", _) => "unknown".to_string(),
        (c, "dirty") => format!("{}-dirty", &c[..7]),
        (c, _) => c[..7].to_string(),
    };
    assert!(
        md.contains(&format!("Recorded by the engine of commit {engine} (4 runs)")),
        "report lacks its provenance ({engine})"
    );
    assert!(md.contains(&format!("Report written by the analyzer of commit {engine}")));
    // The runs table: the sweep's widths, physical values, the engine of each run.
    let runs = std::fs::read_to_string(report.join("runs.csv")).unwrap();
    assert_eq!(
        runs.lines()
            .skip(1)
            .filter(|l| l.contains(&format!(",{engine},")))
            .count(),
        4,
        "runs.csv names the engine of every run"
    );
    let mut lines = runs.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("{name}"))
    };
    let (r0, a, excess, closure) = (col("R0 [L]"), col("a"), col("(R_inf-R0)/R0"), col("energy_closure"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').skip(1).map(|v| v.parse().unwrap_or(f64::NAN)).collect())
        .collect();
    assert_eq!(rows.len(), 4);
    let mut widths: Vec<f64> = rows.iter().map(|r| r[r0 - 1]).collect();
    widths.sort_by(f64::total_cmp);
    assert_eq!(widths, [1.5, 1.5, 3.0, 3.0]);
    for r in &rows {
        assert!(r[excess - 1] > 0.0, "the column spread: {r:?}");
        assert!(r[closure - 1] < 0.02, "energy budget closes: {r:?}");
    }
    // The recordings reproduce their own report to every digit, and a report that
    // differs in one digit of one run is caught, naming that run.
    let recordings: Vec<PathBuf> = (0..4).map(|k| dir.join(format!("run-{k:04}.h5"))).collect();
    let check = |csv: &std::path::Path| {
        Command::new(binary("analyze"))
            .arg("check")
            .arg(csv)
            .args(&recordings)
            .output()
            .unwrap()
    };
    let same = check(&report.join("runs.csv"));
    assert!(same.status.success(), "{}", String::from_utf8_lossy(&same.stderr));
    assert!(String::from_utf8_lossy(&same.stdout).contains("all 4 runs reproduce"));
    // H0 of the first run moved to the next representable f64: its last digit changes.
    let first = runs.lines().nth(1).unwrap();
    let h0 = first.split(',').nth(col("H0 [L]")).unwrap();
    let next = f64::from_bits(h0.parse::<f64>().unwrap().to_bits() + 1);
    let altered = runs.replacen(&format!(",{h0},"), &format!(",{next:e},"), 1);
    assert_ne!(altered, runs, "the altered table differs");
    let altered_csv = dir.join("altered-runs.csv");
    std::fs::write(&altered_csv, altered).unwrap();
    let differ = check(&altered_csv);
    let err = String::from_utf8_lossy(&differ.stderr);
    assert_eq!(differ.status.code(), Some(1), "{err}");
    assert!(
        err.contains("1 of 4 runs differ") && err.contains(first.split(',').next().unwrap()),
        "{err}"
    );
    // Narrower columns of the same grains stand taller and run out farther (in R0).
    let (tall, short): (Vec<&Vec<f64>>, Vec<&Vec<f64>>) = rows.iter().partition(|r| r[r0 - 1] == 1.5);
    assert!(tall.iter().all(|t| {
        short
            .iter()
            .all(|s| t[a - 1] > s[a - 1] && t[excess - 1] > s[excess - 1])
    }));
    // With --runout front the fit is of (front − R0)/R0: the least-squares
    // line through (ln a, ln(front/R0 − 1)) of runs.csv, to rounding.
    let fronted = dir.join("report-front");
    let out = Command::new(binary("analyze"))
        .arg("report")
        .arg(&dir)
        .args(["--runout", "front", "-o"])
        .arg(&fronted)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let front = col("front/R0");
    let (lx, ly): (Vec<f64>, Vec<f64>) = rows.iter().map(|r| (r[a - 1].ln(), (r[front - 1] - 1.0).ln())).unzip();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (mx, my) = (mean(&lx), mean(&ly));
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx).powi(2)).sum();
    let fits = std::fs::read_to_string(fronted.join("fits.csv")).unwrap();
    let head: Vec<&str> = fits.lines().next().unwrap().split(',').collect();
    let all = fits.lines().find(|l| l.contains(",all,")).expect("a fit over all runs");
    let cell = |name: &str| -> String {
        all.split(',')
            .nth(head.iter().position(|h| *h == name).unwrap())
            .unwrap()
            .into()
    };
    assert_eq!(cell("runout"), "(front-R0)/R0");
    let p: f64 = cell("p").parse().unwrap();
    assert!((p - sxy / sxx).abs() < 1e-9, "fitted p {p} against {}", sxy / sxx);
    let md = std::fs::read_to_string(fronted.join("report.md")).unwrap();
    assert!(
        md.contains("--runout front") && md.contains("(front−R0)/R0 against a"),
        "{md}"
    );
    // A partial sweep (the two seeds of one R0) is reported all the same:
    // its group measured and drawn, but not fitted, and the report says so.
    let partial = dir.join("partial");
    std::fs::create_dir_all(&partial).unwrap();
    for k in 0..2 {
        let name = format!("run-{k:04}.h5");
        std::fs::copy(dir.join(&name), partial.join(&name)).unwrap();
    }
    let out = Command::new(binary("analyze"))
        .arg("report")
        .arg(&partial)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let md = std::fs::read_to_string(partial.join("report/report.md")).unwrap();
    assert!(
        md.contains("Not fitted (fewer than 3 runs, or a single R0): N_l = 1, μ = 0.5, wca (2 runs)"),
        "{md}"
    );
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn the_report_compares_time_steps_and_sizes() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let dir = std::env::temp_dir().join(format!("study-conv-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let sweep = dir.join("conv.toml");
    std::fs::write(
        &sweep,
        format!(
            "base = \"{}\"\n[set]\n\"column.grains\" = 40\n\"rest.speed\" = 0.1\n\"rest.kinetic_energy\" = 1e-4\n\
             [[grid]]\n\"integration.steps_per_period\" = [{n:?}, {n2:?}]\n\"column.half_width\" = [3.0]\n\
             [[grid]]\n\"column.grains\" = [80]\n\"column.half_width\" = [4.24]\n",
            root.join("data/scenes/small.toml").display(),
            // The study law's default step and half of it.
            n = sim::model::timestep::default_steps_per_period(sim::model::contact::law::LawKind::Wca),
            n2 = 2.0 * sim::model::timestep::default_steps_per_period(sim::model::contact::law::LawKind::Wca),
        ),
    )
    .unwrap();
    let runs = dir.join("runs");
    let out = Command::new(binary("sim"))
        .arg("sweep")
        .arg(&sweep)
        .arg("-o")
        .arg(&runs)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out = Command::new(binary("analyze"))
        .arg("report")
        .arg(&runs)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let md = std::fs::read_to_string(runs.join("report/report.md")).unwrap();
    let section = md.split("## Convergence").nth(1).expect("a convergence section");
    let section = section.split("## Every run").next().unwrap();
    // One time-step pair (dt halved) and one size pair (40 → 80 grains).
    let rows: Vec<&str> = section.lines().filter(|l| l.starts_with("| run-")).collect();
    assert_eq!(rows.len(), 2, "{section}");
    assert!(rows[0].starts_with("| run-0000.h5 | run-0001.h5 |"), "{}", rows[0]);
    assert!(
        rows[1].starts_with("| run-0000.h5 | run-0002.h5 | 40 → 80 |"),
        "{}",
        rows[1]
    );
    let dt: Vec<f64> = rows[0]
        .split('|')
        .nth(4)
        .unwrap()
        .split('→')
        .map(|v| v.trim().parse().unwrap())
        .collect();
    assert!(
        (dt[1] / dt[0] - 0.5).abs() < 0.01,
        "the finer run has half the step: {dt:?}"
    );
    // The pooled line restates the one pair's signed difference (the row
    // rounds to two significant digits, the line to 0.1 %).
    let row_diff: f64 = rows[0].split('|').nth(5).unwrap().trim().parse().unwrap();
    let pooled = section
        .split("ΔR∞/R∞ of the coarser step: ")
        .nth(1)
        .and_then(|s| s.split(" %").next())
        .expect("a pooled line for the time step");
    let pooled: f64 = pooled.trim().parse().unwrap();
    assert!(
        (pooled / 100.0 - row_diff).abs() <= 0.0005 + 0.05 * row_diff.abs(),
        "{pooled} % against {row_diff}"
    );
    std::fs::remove_dir_all(dir).ok();
}
