//! The `sim` command: exit codes and messages.

use std::process::Command;

fn sim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sim"))
}

fn scene(name: &str) -> String {
    format!("{}/../data/scenes/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn completed_run_exits_zero_and_writes_the_final_state() {
    let dir = std::env::temp_dir().join(format!("sim-cli-{}", std::process::id()));
    let out = dir.join("tiny.h5");
    let status = sim()
        .args(["run", &scene("small.toml"), "-o"])
        .arg(&out)
        .args([
            "--quiet",
            "--threads",
            "1",
            "--set",
            "column.grains=60",
            "--set",
            "column.half_width=2.5",
            "--set",
            "contact.law=linear",
            "--set",
            "output.final_csv=true",
        ])
        .output()
        .unwrap();
    assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
    let stdout = String::from_utf8_lossy(&status.stdout);
    for field in ["H0", "a = H0/R0", "R∞/R0", "H∞/R0", "steps", "particle-steps/s"] {
        assert!(stdout.contains(field), "summary lacks {field}: {stdout}");
    }
    let csv = std::fs::read_to_string(out.with_extension("csv")).unwrap();
    assert_eq!(csv.lines().count(), 61, "header plus one row per disc");
    assert!(out.with_extension("summary.toml").exists());
    let recording = schemas::Recording::open(&out).unwrap();
    assert_eq!(recording.status, schemas::Status::Completed);
    assert!(out.with_extension("xdmf").exists() && out.with_extension("xdmf2").exists());
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn bad_input_exits_two_naming_the_key() {
    let o = sim()
        .args(["run", &scene("small.toml"), "--quiet", "--set", "contact.friction=-0.5"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("contact.friction: -0.5 must be ≥ 0"), "{err}");
    let o = sim().args(["run", "no-such-scene.toml", "--quiet"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot read scene no-such-scene.toml"));
}

#[test]
fn numerical_failure_exits_one_and_closes_the_recording_as_failed() {
    let dir = std::env::temp_dir().join(format!("sim-cli-fail-{}", std::process::id()));
    let out = dir.join("fail.h5");
    let o = sim()
        .args(["run", &scene("small.toml"), "-o"])
        .arg(&out)
        .args([
            "--quiet",
            "--threads",
            "1",
            "--set",
            "column.grains=60",
            "--set",
            "column.half_width=2.5",
            "--set",
            "integration.dt=0.05",
            "--set",
            "output.final_csv=true",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("numerical failure at step") && err.contains("status failed"),
        "{err}"
    );
    // The recording is closed with the failure and the failing state; no final-state CSV.
    let recording = schemas::Recording::open(&out).unwrap();
    match &recording.status {
        schemas::Status::Failed(why) => assert!(why.contains("numerical failure at step 4"), "{why}"),
        other => panic!("status {other:?}"),
    }
    assert!(recording.frames() >= 2);
    assert!(!out.with_extension("csv").exists());
    std::fs::remove_dir_all(dir).ok();
}
