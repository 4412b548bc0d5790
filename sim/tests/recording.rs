//! The recorder end to end: a recorded run read back exactly, its energy
//! budget, a collapse restarted from a recorded preparation, a killed and
//! an interrupted run, and the file opened by h5py and ParaView.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use schemas::{Frame, Recording, Status};
use sim::World;
use sim::engine::snapshot::frame_of;
use sim::run::column::{Column, Observer, Phase, PhaseOutcome};
use sim::run::scene::{PhaseSettings, Scene};

/// 60 discs, fixed 2-unit preparation, frames every 0.5 (preparation) and
/// 0.25 (collapse), contacts in both phases.
const SCENE: &str = "seed = 2\n[column]\ngrains = 60\nhalf_width = 2.5\n[preparation]\nduration = 2.0\n\
    [record.preparation]\ninterval = 0.5\ncontacts = true\n[record.collapse]\ninterval = 0.25\ncontacts = true\n";
const LINEAR: &str = "contact.law=\"linear\"";

fn workdir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sim-recording-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn scene_file(dir: &Path) -> PathBuf {
    let path = dir.join("scene.toml");
    std::fs::write(&path, SCENE).unwrap();
    path
}

fn sim(scene: &Path, out: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sim"));
    c.args(["run"])
        .arg(scene)
        .arg("-o")
        .arg(out)
        .args(["--quiet", "--threads", "1"]);
    for e in extra {
        c.args(["--set", e]);
    }
    c
}

fn run_ok(mut c: Command) -> Output {
    let o = c.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// H0 as `sim` printed it.
fn printed_h0(o: &Output) -> f64 {
    let err = String::from_utf8_lossy(&o.stderr);
    let line = err
        .lines()
        .find(|l| l.starts_with("prepared: H0 = "))
        .expect("H0 printed");
    line["prepared: H0 = ".len()..]
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

/// Frames of the engine state at given (step, phase), taken in process.
struct Capture {
    wanted: HashMap<(u64, u8), ()>,
    contacts: bool,
    frames: HashMap<(u64, u8), Frame>,
    phase: u8,
}

impl Capture {
    fn take(&mut self, t: f64, world: &World) {
        if self.wanted.contains_key(&(world.steps, self.phase)) {
            let f = frame_of(world, self.phase, t, self.contacts);
            self.frames.insert((world.steps, self.phase), f);
        }
    }
}

impl Observer for Capture {
    fn phase_started(&mut self, phase: Phase, _: &PhaseSettings, world: &World) {
        self.phase = u8::from(phase == Phase::Collapse);
        self.take(0.0, world);
    }
    fn stepped(&mut self, _: Phase, t: f64, world: &World) {
        self.take(t, world);
    }
    fn phase_ended(&mut self, _: Phase, outcome: &PhaseOutcome, world: &World) {
        self.take(outcome.duration, world);
    }
}

#[test]
fn recorded_frames_equal_the_engine_state_exactly() {
    let out = recorded_frames_equal_the_engine_state("exact", &[LINEAR]);
    std::fs::remove_dir_all(out.parent().unwrap()).ok();
}

/// With a flush interval far below a step's time the simulation hands the
/// queue over to the writer (waits until it is written and flushed)
/// whenever a frame is queued: 160 hand-overs in this run when counted on
/// 2026-12-16 (the test cannot see them). No frame is lost, doubled or
/// reordered, and the frames the writer hands back are refilled exactly.
#[test]
fn frames_with_a_flush_interval_below_a_step_equal_the_engine_state_exactly() {
    let out = recorded_frames_equal_the_engine_state("handed-over", &[LINEAR, "record.flush_seconds=1e-6"]);
    std::fs::remove_dir_all(out.parent().unwrap()).ok();
}

/// With rolling resistance the contacts carry their rolling torques, read
/// back exactly with the rest of the frame; each is the constant model's
/// cap μ_r·R_r·|F_n| (or zero at ω_r = 0 exactly), against ω_r. A run
/// without rolling resistance has no such dataset and reads none.
#[test]
fn rolling_torques_are_recorded_with_the_contacts() {
    let rolling = ["contact.rolling.model=\"constant\"", "contact.rolling.friction=0.1"];
    let out = recorded_frames_equal_the_engine_state("rolling", &[&[LINEAR][..], &rolling[..]].concat());
    let rec = Recording::open(&out).unwrap();
    let k = rec.frames() - 1;
    let f = rec.frame(k, true).unwrap();
    let (c, w) = (f.contacts.unwrap(), f.wall_contacts.unwrap());
    assert!(c.len() > 20 && c.rolling_torque.len() == c.len() && w.rolling_torque.len() == w.len());
    let r = &rec.statics.radius;
    let spin = |i: u32| f.grain_angular_velocity[rec.statics.grain[i as usize] as usize];
    for (n, p) in c.pair.iter().enumerate() {
        let (i, j) = (p[0] as usize, p[1] as usize);
        let cap = 0.1 * r[i] * r[j] / (r[i] + r[j]) * c.normal_force[n].abs();
        let rate = spin(p[0]) - spin(p[1]);
        let expected = if rate == 0.0 { 0.0 } else { -cap * rate.signum() };
        assert!((c.rolling_torque[n] - expected).abs() <= 1e-12 * cap, "pair {n}");
    }
    for (n, &d) in w.disc.iter().enumerate() {
        let cap = 0.1 * r[d as usize] * w.normal_force[n].abs();
        let expected = if spin(d) == 0.0 { 0.0 } else { -cap * spin(d).signum() };
        assert!(
            (w.rolling_torque[n] - expected).abs() <= 1e-12 * cap,
            "wall contact {n}"
        );
    }
    let plain = workdir("no-rolling").join("run.h5");
    run_ok(sim(&scene_file(plain.parent().unwrap()), &plain, &[LINEAR]));
    let f = Recording::open(&plain).unwrap().frame(k.min(5), true).unwrap();
    assert!(f.contacts.unwrap().rolling_torque.is_empty());
    std::fs::remove_dir_all(out.parent().unwrap()).ok();
    std::fs::remove_dir_all(plain.parent().unwrap()).ok();
}

/// With EPSD rolling resistance the contacts carry their rolling springs
/// too, read back exactly with the rest of the frame; each recorded torque
/// is the spring–dashpot −k_r·θ_r − C_r·ω_r (k_r = 2.25·κ_n·μ_r²·R_r², C_r =
/// 0.3·2·sqrt(I_r·k_r)) or, beyond it, the cap μ_r·R_r·|F_n|, to 1e-12 of
/// the cap; and the collapse continued from the recorded preparation
/// (`--from`) equals the one-go run frame by frame: the checkpoint holds
/// the rolling springs.
#[test]
fn epsd_rolling_springs_are_recorded_and_restart_exactly() {
    let rolling = ["contact.rolling.model=\"epsd\"", "contact.rolling.friction=0.1"];
    let settings = [&[LINEAR][..], &rolling[..]].concat();
    let one_go = recorded_frames_equal_the_engine_state("epsd", &settings);
    let rec = Recording::open(&one_go).unwrap();
    let k = rec.frames() - 1;
    let f = rec.frame(k, true).unwrap();
    let (c, w) = (f.contacts.unwrap(), f.wall_contacts.unwrap());
    assert!(c.len() > 20 && c.rolling_spring.len() == c.len() && w.rolling_spring.len() == w.len());
    let r = &rec.statics.radius;
    let spin = |i: u32| f.grain_angular_velocity[rec.statics.grain[i as usize] as usize];
    // J + m·r² of a disc of sphere mass, ρ = 8 (the scene's default).
    let about_rim = |r: f64| 1.4 * 4.0 / 3.0 * std::f64::consts::PI * 8.0 * r.powi(5);
    let kappa = 36.0 * 2f64.powf(2.0 / 3.0) * 1.0 / (0.1 * 0.1);
    let expected = |theta: f64, rate: f64, radius: f64, inertia: f64, normal: f64| {
        let k = 2.25 * kappa * 0.01 * radius * radius;
        let trial = -k * theta - 0.3 * 2.0 * (inertia * k).sqrt() * rate;
        let cap = 0.1 * radius * normal.abs();
        (
            if trial.abs() > cap { cap * trial.signum() } else { trial },
            cap,
            trial.abs() > cap,
        )
    };
    let (mut held, mut capped) = (0, 0);
    for (n, p) in c.pair.iter().enumerate() {
        let (ri, rj) = (r[p[0] as usize], r[p[1] as usize]);
        let (a, b) = (about_rim(ri), about_rim(rj));
        let rate = spin(p[0]) - spin(p[1]);
        let (torque, cap, at_cap) = expected(
            c.rolling_spring[n],
            rate,
            ri * rj / (ri + rj),
            a * b / (a + b),
            c.normal_force[n],
        );
        assert!((c.rolling_torque[n] - torque).abs() <= 1e-12 * cap, "pair {n}");
        (held, capped) = (held + usize::from(!at_cap), capped + usize::from(at_cap));
    }
    for (n, &d) in w.disc.iter().enumerate() {
        let radius = r[d as usize];
        let (torque, cap, _) = expected(
            w.rolling_spring[n],
            spin(d),
            radius,
            about_rim(radius),
            w.normal_force[n],
        );
        assert!((w.rolling_torque[n] - torque).abs() <= 1e-12 * cap, "wall contact {n}");
    }
    eprintln!("last frame: {held} pair springs below the cap, {capped} at it");
    assert!(held > 10, "most springs of a deposit hold");
    let dir = one_go.parent().unwrap();
    let restarted = dir.join("restarted.h5");
    let mut cmd = sim(&scene_file(dir), &restarted, &settings);
    cmd.arg("--from").arg(&one_go);
    run_ok(cmd);
    let b = Recording::open(&restarted).unwrap();
    let collapse: Vec<usize> = (0..rec.frames()).filter(|&k| rec.phases[k] == 1).collect();
    assert_eq!(b.frames(), collapse.len());
    for (kb, &ka) in collapse.iter().enumerate() {
        assert_eq!(
            b.frame(kb, true).unwrap(),
            rec.frame(ka, true).unwrap(),
            "collapse frame {kb}"
        );
    }
    std::fs::remove_dir_all(dir).ok();
}

/// Records the scene with `settings`, checks that every frame read back is
/// the engine's state at that step, and returns the file (left in place).
fn recorded_frames_equal_the_engine_state(name: &str, settings: &[&str]) -> PathBuf {
    let dir = workdir(name);
    let scene = scene_file(&dir);
    let out = dir.join("run.h5");
    let o = run_ok(sim(&scene, &out, settings));
    let rec = Recording::open(&out).unwrap();
    assert_eq!(rec.status, Status::Completed);
    assert!((rec.summary.initial_height.unwrap() - printed_h0(&o)).abs() < 1e-4);

    // The same run in process (the engine is deterministic), capturing frames at the recorded steps.
    let overrides: Vec<String> = settings
        .iter()
        .map(|s| s.to_string())
        .chain(["run.threads=1".into()])
        .collect();
    let mut column = Column::new(Scene::load(&scene, &overrides).unwrap()).unwrap();
    column.world.set_work_tracking(true);
    let mut capture = Capture {
        wanted: (0..rec.frames()).map(|k| ((rec.steps[k], rec.phases[k]), ())).collect(),
        contacts: true,
        frames: HashMap::new(),
        phase: 0,
    };
    let outcome = column.run(&mut capture).unwrap();
    let preparation = outcome.preparation.unwrap().duration;
    let mut compared = 0;
    for k in 0..rec.frames() {
        let mut expected = capture.frames[&(rec.steps[k], rec.phases[k])].clone();
        if expected.phase == 0 {
            expected.time -= preparation; // the file's origin is at wall removal
        }
        assert_eq!(rec.frame(k, true).unwrap(), expected, "frame {k}");
        compared += 1;
    }
    assert!(compared > 40, "{compared} frames");
    let last = rec.frame(rec.frames() - 1, false).unwrap();
    assert!((rec.summary.runout.unwrap() - sim::run::column::runout(&column.world)).abs() == 0.0);
    assert_eq!(last.disc_position[0], column.world.disc_positions_by_id()[0]);
    out
}

#[test]
fn energy_budget_closes_in_the_recorded_file() {
    let dir = workdir("budget");
    let scene = scene_file(&dir);
    let out = dir.join("run.h5");
    // The study's law (wca) at its default time step.
    run_ok(sim(&scene, &out, &[]));
    let rec = Recording::open(&out).unwrap();
    let obs = rec.observables().unwrap();
    let e0 = obs[0].budget();
    let worst = obs.iter().map(|o| (o.budget() - e0).abs()).fold(0.0, f64::max);
    let last = obs.last().unwrap();
    let dissipated = last.dissipated();
    eprintln!(
        "budget: worst closure {worst:.3e} = {:.3} % of the {dissipated:.3e} dissipated over {} frames",
        100.0 * worst / dissipated,
        obs.len()
    );
    assert!(
        dissipated > 0.5 * (e0 - last.potential_gravity),
        "most energy is dissipated"
    );
    // 1 %: the bound the default-step rule imposes (the closure is first
    // order in dt; the wca default step is 4× the former one, which closed
    // this budget to 0.13 %).
    assert!(worst < 1e-2 * dissipated);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn collapse_from_a_recorded_preparation_equals_the_one_go_run() {
    let dir = workdir("restart");
    let scene = scene_file(&dir);
    let (one_go, restarted) = (dir.join("one-go.h5"), dir.join("restarted.h5"));
    run_ok(sim(&scene, &one_go, &[LINEAR]));
    let mut c = sim(&scene, &restarted, &[LINEAR]);
    c.arg("--from").arg(&one_go);
    run_ok(c);
    let (a, b) = (Recording::open(&one_go).unwrap(), Recording::open(&restarted).unwrap());
    // Provenance: the engine that made the run, its path, threads and command.
    let origin = &b.provenance.origin;
    assert_eq!(origin.commit, sim::run::origin::COMMIT);
    assert_eq!(origin.tree, sim::run::origin::TREE);
    assert_eq!(origin.vector_path, sim::run::origin::VECTOR_PATH);
    assert_eq!(origin.threads, 1);
    assert!(!origin.host_cpu.is_empty() && !origin.profile.is_empty());
    assert!(origin.command_line.contains(" run ") && origin.command_line.contains("--from"));
    assert!(origin.command_line.contains("restarted.h5"), "{}", origin.command_line);
    assert!(
        b.provenance
            .prepared_from
            .as_deref()
            .unwrap()
            .contains("one-go.h5 (checkpoint prepared)")
    );
    let collapse: Vec<usize> = (0..a.frames()).filter(|&k| a.phases[k] == 1).collect();
    assert_eq!(b.frames(), collapse.len());
    for (kb, &ka) in collapse.iter().enumerate() {
        assert_eq!(
            b.frame(kb, true).unwrap(),
            a.frame(ka, true).unwrap(),
            "collapse frame {kb}"
        );
    }
    assert_eq!(a.summary.runout, b.summary.runout);
    assert_eq!(a.summary.initial_height, b.summary.initial_height);

    // From a chosen preparation frame (recorded with contacts): the run goes on from there.
    let k = (0..a.frames())
        .find(|&k| a.phases[k] == 0 && a.times[k] < -1.0)
        .unwrap();
    let mut c = sim(&scene, &dir.join("from-frame.h5"), &[LINEAR]);
    c.arg("--from").arg(&one_go).args(["--frame", &k.to_string()]);
    run_ok(c);
    // A collapse frame is refused, with a message.
    let last = a.frames() - 1;
    let mut c = sim(&scene, &dir.join("bad.h5"), &[LINEAR]);
    c.arg("--from").arg(&one_go).args(["--frame", &last.to_string()]);
    let o = c.output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("is a collapse frame"));
    // Other grains are refused, naming the key.
    let mut c = sim(&scene, &dir.join("bad.h5"), &[LINEAR, "column.grains=61"]);
    c.arg("--from").arg(&one_go);
    let o = c.output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("column.grains = 61"));
    // Masses of another rule are refused, naming the key.
    let mut c = sim(&scene, &dir.join("bad.h5"), &[LINEAR, "material.mass_shape=\"disc\""]);
    c.arg("--from").arg(&one_go);
    let o = c.output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("material.mass_shape = \"disc\""));
    // The output may not be the file the run starts from: it would be replaced.
    let before = std::fs::read(&one_go).unwrap();
    let mut c = sim(&scene, &one_go, &[LINEAR]);
    c.arg("--from").arg(&one_go);
    let o = c.output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("is the --from file"));
    assert_eq!(std::fs::read(&one_go).unwrap(), before, "the --from file is untouched");
    std::fs::remove_dir_all(dir).ok();
}

/// Starts a wca run of 150 discs at 50 steps per contact period that
/// records often, flushes every 0.2 s and does not end on its own within
/// the test (a fixed collapse of 1000 time units: a fast host finished the
/// run to rest before the kill), waits for its first flush (the
/// sidecar appears; the writer runs in the idle class, so on a loaded machine
/// this can take seconds) and then `at_least` more (the writer holds HDF5's
/// file lock: the file cannot be opened while the run goes on).
fn start_long_run(dir: &Path, at_least: Duration) -> (std::process::Child, PathBuf) {
    start_long_run_recording(dir, at_least, &["record.flush_seconds=0.2"])
}

fn start_long_run_recording(dir: &Path, at_least: Duration, record: &[&str]) -> (std::process::Child, PathBuf) {
    let scene = scene_file(dir);
    let out = dir.join("run.h5");
    let child = sim(
        &scene,
        &out,
        &[
            record,
            &[
                "record.collapse.interval=0.05",
                "column.grains=150",
                "column.half_width=4.0",
                // The former, 4× smaller step, and no end at rest: the run must outlast the wait.
                "integration.steps_per_period=50",
                "collapse.duration=1000",
                "collapse.max_time=2000",
            ],
        ]
        .concat(),
    )
    .stdout(std::process::Stdio::null())
    .stderr(std::process::Stdio::null())
    .spawn()
    .unwrap();
    let start = Instant::now();
    let sidecar = out.with_extension("xdmf");
    while !sidecar.exists() {
        assert!(start.elapsed() < Duration::from_secs(120), "no flush after two minutes");
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(out.exists(), "a sidecar without its file");
    std::thread::sleep(at_least);
    (child, out)
}

#[test]
fn after_sigkill_every_flushed_frame_reads_back() {
    let dir = workdir("kill");
    let (mut child, out) = start_long_run(&dir, Duration::from_millis(2000));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the run ended before it could be killed"
    );
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let frames = read_back_killed(&out).unwrap();
    assert!(frames >= 1, "the first flush was seen, yet no frame reads back");
    eprintln!("killed run: {frames} frames read back");
    std::fs::remove_dir_all(dir).ok();
}

/// Opens a killed run's file and reads every frame it counts; the number of frames.
fn read_back_killed(out: &Path) -> Result<usize, String> {
    let rec = Recording::open(out).map_err(|e| e.to_string())?;
    if rec.status != Status::Running {
        return Err(format!("a killed run has status {:?}, not 'running'", rec.status));
    }
    for k in 0..rec.frames() {
        let f = rec.frame(k, true).map_err(|e| format!("frame {k}: {e}"))?;
        if !f.disc_position.iter().all(|v| v.is_finite()) {
            return Err(format!("frame {k}: a position is not finite"));
        }
    }
    Ok(rec.frames())
}

/// A file killed inside a flush can hold data past the end-of-allocation
/// mark of its superblock (written last); the reader's message names the
/// repair, `h5clear --increment=0`: applied, every flushed frame must read back.
fn repaired(out: &Path, error: String) -> Result<usize, String> {
    let Some(repair) = error.split('`').nth(1).filter(|r| r.starts_with("h5clear")) else {
        return Err(error);
    };
    let words: Vec<&str> = repair.split_whitespace().collect();
    let done = Command::new(words[0])
        .args(&words[1..])
        .status()
        .map_err(|e| e.to_string())?;
    if !done.success() {
        return Err(format!("{error}; the repair failed"));
    }
    let n = read_back_killed(out).map_err(|e| format!("{e} (after the repair)"))?;
    eprintln!("repaired with `{repair}`: {n} frames read back");
    Ok(n)
}

/// Stress (run with `--ignored`; about a tenth of a second per trial): SIGKILL
/// at spread moments of a run that records a frame with contacts every 0.01
/// time units and flushes after every one, so that many kills land inside a
/// flush. `KILL_TRIALS` trials (default 400). HDF5 without SWMR writes a
/// flush's metadata in no guaranteed order, so a kill inside one can leave a
/// file unreadable: measured 1 in 1500 and 2 in 1500 (one repaired by the
/// `h5clear` the reader names); with freed space reused (HDF5's default) it
/// was 4.5 % and 3.5 % (9 and 7 in 200). More than 1 % fails.
#[test]
#[ignore]
fn sigkill_at_spread_moments_at_most_one_file_in_a_hundred_is_unreadable() {
    let trials: u64 = std::env::var("KILL_TRIALS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(400);
    let mut failures = Vec::new();
    let mut frames = Vec::new();
    for trial in 0..trials {
        let dir = workdir(&format!("kill-stress-{trial}"));
        // Spread over 0 … 91 ms after the first flush, in steps of 7 ms (co-prime with the frame cadence).
        let wait = Duration::from_millis(7 * (trial % 14));
        let (mut child, out) = start_long_run_recording(
            &dir,
            wait,
            &["record.flush_seconds=0.001", "record.preparation.interval=0.01"],
        );
        child.kill().unwrap();
        child.wait().unwrap();
        match read_back_killed(&out).or_else(|e| repaired(&out, e)) {
            Ok(n) => frames.push(n),
            Err(e) => {
                // The file is kept for a look.
                failures.push(format!("trial {trial} (killed {wait:?} after the first flush): {e}"));
                continue;
            }
        }
        std::fs::remove_dir_all(dir).ok();
    }
    let read: usize = frames.iter().sum();
    eprintln!(
        "{trials} kills: {} files read back ({read} frames in all), {} unreadable",
        frames.len(),
        failures.len()
    );
    for f in &failures {
        eprintln!("{f}");
    }
    assert!(
        failures.len() as f64 <= 0.01 * trials as f64,
        "{} of {trials} killed files unreadable",
        failures.len()
    );
}

#[test]
fn sigint_closes_the_file_as_interrupted() {
    let dir = workdir("int");
    let (mut child, out) = start_long_run(&dir, Duration::from_millis(1500));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the run ended before it could be interrupted"
    );
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    let rec = Recording::open(&out).unwrap();
    assert_eq!(rec.status, Status::Interrupted);
    let last = rec.frame(rec.frames() - 1, true).unwrap();
    assert!(last.disc_position.iter().all(|v| v.is_finite()));
    std::fs::remove_dir_all(dir).ok();
}

/// The Python of the project's virtual environment (tests/setup.sh makes it).
fn python() -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/venv/bin/python");
    assert!(
        p.exists(),
        "{} missing: run `bash tests/setup.sh` (it installs h5py)",
        p.display()
    );
    p
}

fn script(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/python").join(name)
}

#[test]
fn h5py_and_paraview_read_the_recording() {
    let dir = workdir("interop");
    let scene = scene_file(&dir);
    let out = dir.join("run.h5");
    let o = run_ok(sim(&scene, &out, &[LINEAR]));
    let h0 = printed_h0(&o);
    let rec = Recording::open(&out).unwrap();
    let (n, g) = (rec.statics.discs(), rec.statics.grains());

    let py = Command::new(python())
        .arg(script("check_h5py.py"))
        .arg(&out)
        .args([n.to_string(), g.to_string(), h0.to_string()])
        .output()
        .unwrap();
    assert!(
        py.status.success(),
        "{}{}",
        String::from_utf8_lossy(&py.stdout),
        String::from_utf8_lossy(&py.stderr)
    );

    // ParaView merges the two frames at t = 0 (end of preparation, start of collapse).
    let mut times = rec.times.clone();
    times.dedup();
    let k = rec.frames() - 1;
    let f = rec.frame(k, true).unwrap();
    let contacts = f.contacts.unwrap().len();
    let absolute = std::fs::canonicalize(&out).unwrap();
    let pv = Command::new("pvpython")
        .arg("--force-offscreen-rendering")
        .arg(script("check_paraview.py"))
        .arg(&absolute)
        .args([
            n.to_string(),
            times.len().to_string(),
            format!("{:e}", rec.statics.radius[0]),
            (times.len() - 1).to_string(),
            contacts.to_string(),
            format!("{:e}", f.disc_position[0]),
        ])
        .output()
        .expect("pvpython (Debian's python3-paraview, installed by tests/setup.sh)");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&pv.stdout),
        String::from_utf8_lossy(&pv.stderr)
    );
    assert!(
        pv.status.success() && text.matches("check_paraview: ").count() == 2,
        "{text}"
    );
    std::fs::remove_dir_all(dir).ok();
}

/// A run that fails numerically — each law at time steps 20 to 500 times
/// its default, frames recorded every step — leaves a file marked failed,
/// with the failure's message, in which every recorded value is finite:
/// the failing state itself is never written as physics.
#[test]
fn a_numerical_failure_never_reaches_the_file() {
    let dir = workdir("failure");
    let scene = scene_file(&dir);
    let mut cases = 0;
    for law in ["linear", "wca", "hertz"] {
        for dt in ["0.01", "0.02", "0.05"] {
            let out = dir.join(format!("{law}-{dt}.h5"));
            let o = sim(
                &scene,
                &out,
                &[
                    &format!("contact.law=\"{law}\""),
                    &format!("integration.dt={dt}"),
                    "record.preparation.interval=1e-9",
                ],
            )
            .output()
            .unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            if o.status.code() != Some(1) {
                // This step survived (or was not a numerical failure): nothing to check here.
                assert!(
                    o.status.success() || o.status.code() == Some(3),
                    "{law} at dt = {dt}: {err}"
                );
                continue;
            }
            assert!(err.contains("numerical failure at step"), "{err}");
            let rec = Recording::open(&out).unwrap();
            match &rec.status {
                Status::Failed(m) => assert!(m.contains("numerical failure"), "{m}"),
                s => panic!("{law} at dt = {dt}: status {s:?}"),
            }
            for k in 0..rec.frames() {
                let f = rec.frame(k, true).unwrap();
                let values = f
                    .disc_position
                    .iter()
                    .chain(&f.disc_velocity)
                    .chain(&f.grain_force)
                    .chain(&f.grain_angular_velocity);
                assert!(values.clone().all(|v| v.is_finite()), "{law} at dt = {dt}: frame {k}");
                let c = f.contacts.as_ref().unwrap();
                assert!(c.normal_force.iter().chain(&c.overlap).all(|v| v.is_finite()));
            }
            cases += 1;
        }
    }
    assert!(
        cases >= 5,
        "only {cases} of the 9 cases failed: the steps are not large enough to test this"
    );
    eprintln!("{cases} failing cases, every recorded frame finite");
    std::fs::remove_dir_all(dir).ok();
}
