//! The `analyze` command on bad input: a message naming the problem and
//! exit status 2, never a panic.

use std::process::Command;

fn analyze(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_analyze")).args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!err.contains("panicked"), "{err}");
    (out.status.code().unwrap_or(-1), err)
}

#[test]
fn bad_files_and_options_are_named() {
    let d = std::env::temp_dir().join(format!("analyze-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let text = d.join("notes.h5");
    std::fs::write(&text, "not a recording").unwrap();
    let text = text.to_str().unwrap();
    let picture = d.join("p.png");
    let picture = picture.to_str().unwrap();
    let commands: [&[&str]; 9] = [
        &["summary"],
        &["profile"],
        &["failure"],
        &["detachment"],
        &["orientation"],
        &["energy"],
        &["snapshot", "-o", picture],
        &["movie", "-o", picture],
        &["fields", "--times", "1"],
    ];
    for cmd in commands {
        let (code, err) = analyze(&[cmd, &[text]].concat());
        assert_eq!(code, 2, "{cmd:?}: {err}");
        assert!(
            err.contains("notes.h5") && err.contains("not an HDF5 file"),
            "{cmd:?}: {err}"
        );
    }
    // A sweep folder with nothing readable: each file and its reason.
    let sweep = d.join("sweep");
    std::fs::create_dir_all(&sweep).unwrap();
    std::fs::copy(text, sweep.join("run-0000.h5")).unwrap();
    let (code, err) = analyze(&["report", sweep.to_str().unwrap()]);
    assert!(
        code == 2
            && err.contains("no completed recording")
            && err.contains("run-0000.h5: ")
            && err.contains("not an HDF5 file"),
        "{err}"
    );
    let missing = d.join("missing.h5");
    let (code, err) = analyze(&["failure", missing.to_str().unwrap()]);
    assert!(
        code == 2 && err.contains("missing.h5") && err.contains("no such file"),
        "{err}"
    );
    let (code, err) = analyze(&["failure", text, "--every", "0"]);
    assert!(code == 2 && err.contains("--every must be > 0"), "{err}");
    let (code, err) = analyze(&["fit", d.join("runs.csv").to_str().unwrap()]);
    assert!(
        code == 2 && err.contains("cannot read") && err.contains("runs.csv"),
        "{err}"
    );
    std::fs::remove_dir_all(d).ok();
}
