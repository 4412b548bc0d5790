//! Golden trajectories: small disc and rod columns, prepared and collapsed
//! for a few thousand steps with each contact law, end in a state whose
//! checksum (`sim::engine::checksum::state`) is pinned here, at one and at two
//! threads. `bash tests/vector_paths.sh` runs this file again in builds for
//! each vector path this machine has (AVX-512, AVX2, scalar); the pinned
//! values are the same for all of them.
//!
//! A change that alters trajectories fails here. It must update the values
//! in the same commit, and its message must say why (and regenerate, or
//! mark stale, the reports in docs/study/ that it invalidates).

use std::path::Path;

use sim::run::column::{Column, Silent};
use sim::run::scene::Scene;

/// A small column of `scene` (under data/scenes) with `overrides`, prepared
/// for 2 time units and collapsed for 1, on `threads` threads: its final
/// state's checksum and its step count.
fn golden(scene: &str, overrides: &[&str], threads: usize) -> (u64, u64) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes").join(scene);
    let mut all: Vec<String> = vec![
        "preparation.duration=2.0".into(),
        "collapse.duration=1.0".into(),
        "record.enabled=false".into(),
        format!("run.threads={threads}"),
    ];
    all.extend(overrides.iter().map(|s| s.to_string()));
    let scene = Scene::load(&path, &all).unwrap();
    let mut column = Column::new(scene).unwrap();
    let outcome = column.run(&mut Silent).unwrap();
    (sim::engine::checksum::state(&column.world), outcome.steps)
}

/// The case at one and two threads against its pinned checksum and steps.
fn check(name: &str, scene: &str, overrides: &[&str], pinned: (u64, u64)) {
    let one = golden(scene, overrides, 1);
    let two = golden(scene, overrides, 2);
    println!(
        "{name} ({}): {:#018x}, {} steps at one thread; {:#018x} at two",
        sim::run::origin::VECTOR_PATH,
        one.0,
        one.1,
        two.0
    );
    assert_eq!(one, two, "{name}: one and two threads differ");
    assert_eq!(
        one,
        pinned,
        "{name}: the trajectory changed (vector path {}): pin the new value only with a commit that says why",
        sim::run::origin::VECTOR_PATH
    );
}

const DISCS: &[&str] = &["column.grains=120", "column.half_width=3.0"];
const RODS: &[&str] = &["column.grains=40", "column.half_width=3.0"];

fn with<'a>(base: &[&'a str], more: &[&'a str]) -> Vec<&'a str> {
    base.iter().chain(more).copied().collect()
}

#[test]
fn golden_discs_wca() {
    check("discs, wca", "small.toml", DISCS, (0x43ee_7cd5_70e8_ae5d, 8480));
}

#[test]
fn golden_discs_linear() {
    check(
        "discs, linear",
        "small.toml",
        &with(DISCS, &["contact.law=linear"]),
        (0x1452_9e38_f59e_8631, 3527),
    );
}

#[test]
fn golden_discs_hertz() {
    check(
        "discs, hertz",
        "small.toml",
        &with(DISCS, &["contact.law=hertz"]),
        (0xe368_e9f4_057d_adfd, 4215),
    );
}

#[test]
fn golden_rods_wca() {
    check(
        "rods of 5, wca",
        "small-rods.toml",
        RODS,
        (0x1dd1_a517_ee44_51b5, 19244),
    );
}

#[test]
fn golden_rods_linear() {
    check(
        "rods of 5, linear",
        "small-rods.toml",
        &with(RODS, &["contact.law=linear"]),
        (0x9035_8acb_7685_91bb, 3527),
    );
}

#[test]
fn golden_rods_hertz() {
    check(
        "rods of 5, hertz",
        "small-rods.toml",
        &with(RODS, &["contact.law=hertz"]),
        (0xc8d7_c8a3_8b98_d0cd, 4935),
    );
}
