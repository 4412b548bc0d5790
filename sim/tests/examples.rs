//! The user-facing examples run on a recorded run: `examples/python`
//! (h5py reader and matplotlib picture) and `examples/paraview/render.py`
//! (pvpython under a virtual X server). Their numbers are checked against
//! the project's own reader, their pictures for size and content.
//!
//! In a binary of its own, its tests serialised: the child processes must
//! not inherit HDF5 files that other tests hold open.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::{Mutex, OnceLock};

use schemas::Recording;

/// 60 discs, frames every 0.25 of the collapse with contacts, none recorded
/// during the preparation.
const SCENE: &str = "seed = 3\n[column]\ngrains = 60\nhalf_width = 2.5\n[preparation]\nduration = 2.0\n\
    [record.preparation]\ninterval = 0.5\ncontacts = false\n[record.collapse]\ninterval = 0.25\ncontacts = true\n";

static SERIAL: Mutex<()> = Mutex::new(());

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The recorded run shared by the tests (made once).
fn recorded() -> &'static Path {
    static RUN: OnceLock<PathBuf> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("sim-examples-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let scene = dir.join("scene.toml");
        std::fs::write(&scene, SCENE).unwrap();
        let out = dir.join("run.h5");
        let o = Command::new(env!("CARGO_BIN_EXE_sim"))
            .arg("run")
            .arg(&scene)
            .arg("-o")
            .arg(&out)
            .args(["--quiet", "--threads", "1", "--set", "contact.law=\"linear\""])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    })
}

fn python() -> PathBuf {
    let p = root().join("target/venv/bin/python");
    assert!(
        p.exists(),
        "{} missing: run `bash tests/setup.sh` (it installs h5py and matplotlib)",
        p.display()
    );
    p
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// The value after `key` on the line that starts with `line`.
fn value_after(out: &str, line: &str, key: &str) -> f64 {
    let l = out
        .lines()
        .find(|l| l.starts_with(line))
        .unwrap_or_else(|| panic!("no line `{line}` in:\n{out}"));
    let rest = &l[l.find(key).unwrap_or_else(|| panic!("no `{key}` in `{l}`")) + key.len()..];
    rest.split([' ', ',']).find(|s| !s.is_empty()).unwrap().parse().unwrap()
}

/// Width, height of a PNG from its IHDR chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{} is not a PNG", path.display());
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

/// Fraction of the picture's pixels that differ from its corner pixel (the
/// background), read with Pillow (a dependency of matplotlib).
fn drawn_fraction(path: &Path) -> f64 {
    let o = Command::new(python())
        .args([
            "-c",
            "import sys; from PIL import Image; im = Image.open(sys.argv[1]).convert('RGB'); \
             bg = im.getpixel((0, 0)); px = list(im.getdata()); \
             print(sum(p != bg for p in px) / len(px))",
        ])
        .arg(path)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    String::from_utf8_lossy(&o.stdout).trim().parse().unwrap()
}

#[test]
fn python_reader_gives_the_recorded_frame_and_contacts_exactly() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let run = recorded();
    let rec = Recording::open(run).unwrap();
    let k = rec.frames() - 3;
    let f = rec.frame(k, true).unwrap();
    let contacts = f.contacts.as_ref().unwrap();
    let walls = f.wall_contacts.as_ref().unwrap();
    let o = Command::new(python())
        .arg(root().join("examples/python/recording.py"))
        .arg(run)
        .args(["--frame", &k.to_string()])
        .output()
        .unwrap();
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    // Shortest round-trip decimal (Python's repr) parses to the same f64.
    assert_eq!(value_after(&out, "frame ", "t = "), rec.times[k], "{out}");
    assert_eq!(value_after(&out, "disc 0 ", "x = "), f.disc_position[0], "{out}");
    assert_eq!(value_after(&out, "disc 0 ", "y = "), f.disc_position[1], "{out}");
    assert_eq!(
        value_after(&out, "contacts ", "contacts "),
        contacts.len() as f64,
        "{out}"
    );
    assert_eq!(value_after(&out, "contacts ", "pair, "), walls.len() as f64, "{out}");
    // numpy sums pairwise, Rust in order: equal to rounding.
    let sum: f64 = contacts.normal_force.iter().sum();
    let py_sum = value_after(&out, "sum of pair normal forces", "forces ");
    assert!((py_sum - sum).abs() <= 1e-12 * sum.abs(), "{py_sum} against {sum}");
    assert!(out.contains(&format!(
        "{} discs in {} grains",
        rec.statics.discs(),
        rec.statics.grains()
    )));

    // A frame of the preparation has no contacts: said, not a crash.
    let o = Command::new(python())
        .arg(root().join("examples/python/recording.py"))
        .arg(run)
        .args(["--frame", "0"])
        .output()
        .unwrap();
    assert!(
        o.status.success() && text(&o).contains("has no contacts recorded"),
        "{}",
        text(&o)
    );
    // A frame past the end: non-zero exit, the file and the count named.
    let o = Command::new(python())
        .arg(root().join("examples/python/recording.py"))
        .arg(run)
        .args(["--frame", "100000"])
        .output()
        .unwrap();
    assert!(!o.status.success() && text(&o).contains(&format!("frame 100000 of {}", rec.frames())));
}

#[test]
fn matplotlib_example_draws_a_frame_with_its_force_chains() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let run = recorded();
    let png = run.with_file_name("python-frame.png");
    let o = Command::new(python())
        .arg(root().join("examples/python/plot_frame.py"))
        .arg(run)
        .args(["--time", "0.5", "--width", "8", "-o"])
        .arg(&png)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let (w, _) = png_size(&png);
    assert_eq!(w, 8 * 150, "8 inches at 150 dpi");
    let drawn = drawn_fraction(&png);
    assert!(drawn > 0.05, "only {drawn} of the picture drawn");

    // Without contacts (a preparation frame): the discs alone, and said so.
    let o = Command::new(python())
        .arg(root().join("examples/python/plot_frame.py"))
        .arg(run)
        .args(["--frame", "0", "-o"])
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        o.status.success() && text(&o).contains("drawing the discs alone"),
        "{}",
        text(&o)
    );
}

#[test]
fn paraview_example_renders_discs_and_chains_headless() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let run = recorded();
    let rec = Recording::open(run).unwrap();
    let k = rec.frames() - 1;
    let contacts = rec.frame(k, true).unwrap().contacts.unwrap();
    let mean = contacts.normal_force.iter().sum::<f64>() / contacts.len() as f64;
    let png = run.with_file_name("paraview.png");
    let o = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1280x1024x24", "pvpython"])
        .arg(root().join("examples/paraview/render.py"))
        .arg(run.with_extension("xdmf"))
        .args(["--size", "800x400", "-o"])
        .arg(&png)
        .output()
        .expect("xvfb-run (Debian's xvfb, installed by tests/setup.sh)");
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    assert_eq!(png_size(&png), (800, 400));
    // The colour scale is read from the last frame's own contacts.
    let cap = value_after(&out, "render.py: normal-force colours", "0 to ");
    assert!((cap - 3.0 * mean).abs() <= 1e-5 * cap, "{cap} against {}", 3.0 * mean);
    let drawn = drawn_fraction(&png);
    assert!(drawn > 0.05, "only {drawn} of the picture drawn:\n{out}");
}
