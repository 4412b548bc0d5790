//! `sim sweep`: the miniature sweep runs, resumes without re-running
//! finished runs, reports a failed run without stopping the others, and
//! `--list` / `--index` cover exactly the runs of a local sweep.

use std::path::{Path, PathBuf};
use std::process::Command;

fn sim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sim"))
}

fn mini() -> String {
    format!("{}/../data/sweeps/mini.toml", env!("CARGO_MANIFEST_DIR"))
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sim-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn sweep(args: &[&str], dir: &Path) -> (i32, String, String) {
    let out = sim().arg("sweep").args(args).arg("-o").arg(dir).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Final disc positions of a recording, bit for bit.
fn final_positions(path: &Path) -> Vec<u64> {
    let rec = schemas::Recording::open(path).unwrap();
    let last = rec.frames() - 1;
    rec.disc_values("position", last)
        .unwrap()
        .iter()
        .map(|v| v.to_bits())
        .collect()
}

#[test]
fn the_miniature_sweep_runs_resumes_and_splits_into_indices() {
    let local = temp("local");
    let (code, _, err) = sweep(&[&mini(), "--threads", "2"], &local);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("4 completed, 0 skipped"), "{err}");
    // The closing table: a row per run ended, in index order, with its state
    // and wall time; no progress bar off a terminal.
    let table: Vec<&str> = err
        .lines()
        .skip_while(|l| !l.starts_with("index"))
        .skip(1)
        .take(4)
        .collect();
    assert_eq!(table.len(), 4, "{err}");
    for (k, row) in table.iter().enumerate() {
        let cells: Vec<&str> = row.split_whitespace().collect();
        assert_eq!(
            cells[..3],
            [k.to_string().as_str(), format!("run-{k:04}").as_str(), "completed"],
            "{row}"
        );
        assert!(cells[3].parse::<f64>().unwrap() > 0.0, "{row}");
    }
    assert!(!err.contains("ETA"), "{err}");
    let index = std::fs::read_to_string(local.join("index.csv")).unwrap();
    assert_eq!(index.lines().count(), 5, "header and four runs: {index}");
    assert!(
        index.starts_with("index,file,column.half_width,seed\n0,run-0000.h5,1.5,1\n"),
        "{index}"
    );
    let modified = |k: usize| {
        std::fs::metadata(local.join(format!("run-{k:04}.h5")))
            .unwrap()
            .modified()
            .unwrap()
    };
    let before: Vec<_> = (0..4).map(modified).collect();

    // Resumes: nothing to do, no file touched.
    let (code, _, err) = sweep(&[&mini()], &local);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("0 to do, 4 already completed"), "{err}");
    assert_eq!((0..4).map(modified).collect::<Vec<_>>(), before);

    // A longer time limit keeps the completed runs (they came to rest within
    // the shorter one); a shorter limit does not.
    let with_set = |line: &str| {
        let text = std::fs::read_to_string(mini())
            .unwrap()
            .replace("[set]\n", &format!("[set]\n{line}\n"))
            .replace(
                "\"../scenes/",
                &format!("\"{}/../data/scenes/", env!("CARGO_MANIFEST_DIR")),
            );
        let tag = line
            .bytes()
            .fold(0u64, |h, b| h.wrapping_mul(31).wrapping_add(b as u64));
        let path = std::env::temp_dir().join(format!("sim-sweep-{}-{tag:x}.toml", std::process::id()));
        std::fs::write(&path, text).unwrap();
        path.to_str().unwrap().to_string()
    };
    let limited = |limit: f64| with_set(&format!("\"collapse.max_time\" = {limit:?}"));
    let (_, list, _) = sweep(&[&limited(1000.0), "--list"], &local);
    assert_eq!(list.matches("  completed").count(), 4, "{list}");
    let (_, list, _) = sweep(&[&limited(0.5), "--list"], &local);
    assert_eq!(list.matches("completed with another scene").count(), 4, "{list}");
    // The default steps per period written out is the same scene; another is not.
    let (_, list, _) = sweep(
        &[
            &with_set(&format!(
                "\"integration.steps_per_period\" = {:?}",
                sim::model::timestep::default_steps_per_period(sim::model::contact::law::LawKind::Wca)
            )),
            "--list",
        ],
        &local,
    );
    assert_eq!(list.matches("  completed").count(), 4, "{list}");
    let (_, list, _) = sweep(
        &[&with_set("\"integration.steps_per_period\" = 30.0"), "--list"],
        &local,
    );
    assert_eq!(list.matches("completed with another scene").count(), 4, "{list}");

    // A run whose recording is not completed is run again.
    std::fs::write(local.join("run-0002.h5"), "damaged").unwrap();
    let (_, list, _) = sweep(&[&mini(), "--list"], &local);
    assert!(list.contains("run-0002  unreadable"), "{list}");
    let (code, _, err) = sweep(&[&mini(), "--threads", "1"], &local);
    assert!(code == 0 && err.contains("1 completed, 3 skipped"), "{err}");

    // --list shows the same runs as the index; --index i runs exactly run i.
    let (code, list, _) = sweep(&[&mini(), "--list"], &local);
    assert_eq!(code, 0);
    let listed: Vec<&str> = list.lines().skip(1).collect();
    assert_eq!(listed.len(), 4);
    for (k, line) in listed.iter().enumerate() {
        assert!(line.contains(&format!("run-{k:04}  completed")), "{line}");
    }
    // --list --only shows the selected runs alone (seed 2: runs 1 and 3).
    let (code, list, _) = sweep(&[&mini(), "--list", "--only", "seed=2"], &local);
    assert_eq!(code, 0);
    assert!(list.starts_with("2 of the 4 runs of sweep mini"), "{list}");
    let listed: Vec<&str> = list.lines().skip(1).collect();
    assert!(
        listed.len() == 2 && listed[0].contains("run-0001") && listed[1].contains("run-0003"),
        "{list}"
    );
    let array = temp("array");
    for k in 0..4 {
        let (code, _, err) = sweep(&[&mini(), "--index", &k.to_string(), "--threads", "1"], &array);
        assert_eq!(code, 0, "{err}");
        assert!(err.contains("1 completed"), "{err}");
        let name = format!("run-{k:04}.h5");
        assert_eq!(
            final_positions(&array.join(&name)),
            final_positions(&local.join(&name)),
            "{name}: the same run, the same result"
        );
    }
    assert_eq!(std::fs::read_to_string(array.join("index.csv")).unwrap(), index);
    let (code, _, err) = sweep(&[&mini(), "--index", "4"], &array);
    assert!(
        code == 2 && err.contains("--index 4 is out of range") && err.contains("0..=3"),
        "{err}"
    );
    std::fs::remove_dir_all(local).ok();
    std::fs::remove_dir_all(array).ok();
}

#[test]
fn a_failed_run_is_reported_and_the_others_finish() {
    let dir = temp("failing");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("failing.toml");
    std::fs::write(
        &file,
        format!(
            "base = \"{}/../data/scenes/small.toml\"\n[set]\n\"column.grains\" = 30\n\"column.half_width\" = 2.0\n\
             \"rest.speed\" = 0.1\n\"rest.kinetic_energy\" = 1e-4\n[vary]\n\"collapse.max_time\" = [0.2, 100.0, 50.0]\n",
            env!("CARGO_MANIFEST_DIR")
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let (code, _, err) = sweep(&[file.to_str().unwrap(), "--jobs", "1"], &out);
    assert_eq!(code, 1, "a failure makes the sweep fail: {err}");
    assert!(
        err.contains("run-0000 FAILED (exit 3") && err.contains("max_time"),
        "{err}"
    );
    assert!(
        err.contains("2 completed, 0 skipped (already completed), 1 failed"),
        "{err}"
    );
    let rec = schemas::Recording::open(&out.join("run-0000.h5")).unwrap();
    assert!(matches!(rec.status, schemas::Status::Failed(_)), "{:?}", rec.status);
    std::fs::remove_dir_all(dir).ok();
}
