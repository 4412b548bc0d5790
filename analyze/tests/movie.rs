//! `analyze movie`: GIF frames, and MP4 through ffmpeg. In a binary of its
//! own: ffmpeg and the command-line runs are child processes, which must not
//! inherit HDF5 files that other tests hold open.

mod common;

use std::process::Command;

use common::{dir, synthetic};
use schemas::*;

/// The tests run one at a time (the child-process hazard above, within
/// this binary too).
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// A completed three-frame recording of the synthetic deposit, its first
/// disc moving 0.1 a frame.
fn three_frames(d: &std::path::Path) -> std::path::PathBuf {
    let (st, f) = synthetic();
    let path = d.join("run.h5");
    let opts = WriteOptions {
        sidecars: false,
        ..WriteOptions::default()
    };
    let mut w = Writer::create(&path, &st, &Provenance::default(), opts).unwrap();
    for k in 0..3 {
        let mut g = f.clone();
        g.step = 10 + k;
        g.time = 5.0 + k as f64;
        g.disc_position[0] += 0.1 * k as f64;
        w.append(&g).unwrap();
    }
    w.finish(&Status::Completed).unwrap();
    path
}

/// `movie` writes one GIF frame per chosen frame, at the requested width
/// and frame rate (delay in hundredths of a second), under a partial name
/// until complete; an unknown movie type is refused by name.
#[test]
fn a_movie_holds_one_frame_per_chosen_frame() {
    let _alone = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let d = dir("movie");
    let path = three_frames(&d);
    let rec = Recording::open(&path).unwrap();
    let gif = d.join("run.gif");
    analyze::snapshot::movie(
        &rec,
        &[0, 1, 2],
        &gif,
        (analyze::snapshot::Colour::Grain, false),
        4.0,
        400,
    )
    .unwrap();
    assert!(!schemas::partial_path(&gif).exists());
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options.read_info(std::fs::File::open(&gif).unwrap()).unwrap();
    assert_eq!(decoder.width(), 400);
    let mut frames = 0;
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        assert_eq!(frame.delay, 25, "1/4 s a frame");
        frames += 1;
    }
    assert_eq!(frames, 3);
    let e = analyze::snapshot::movie(
        &rec,
        &[0],
        &d.join("run.avi"),
        (analyze::snapshot::Colour::Grain, false),
        4.0,
        400,
    )
    .unwrap_err();
    assert!(e.to_string().contains("use .gif or .mp4"), "{e}");
    std::fs::remove_dir_all(d).ok();
}

/// An MP4 holds one video frame per chosen frame at the requested rate,
/// when ffmpeg is on the PATH (ffprobe counts them); without ffmpeg on the
/// PATH the command says so, names the way out and exits non-zero.
#[test]
fn an_mp4_is_encoded_by_ffmpeg_or_its_absence_said() {
    let _alone = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let d = dir("mp4");
    let path = three_frames(&d);
    let mp4 = d.join("run.mp4");
    let movie = |path_var: Option<&str>| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_analyze"));
        c.arg("movie")
            .arg(&path)
            .args(["--every", "1", "--fps", "4", "-o"])
            .arg(&mp4);
        if let Some(p) = path_var {
            c.env("PATH", p);
        }
        c.output().unwrap()
    };
    let o = movie(Some(""));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("needs ffmpeg on the PATH") && err.contains(".gif"),
        "{err}"
    );
    assert!(!mp4.exists());

    let on_path = |name: &str| {
        std::env::var_os("PATH").is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(name).is_file()))
    };
    if !(on_path("ffmpeg") && on_path("ffprobe")) {
        eprintln!("ffmpeg or ffprobe not on the PATH: the MP4 itself is not checked");
        return;
    }
    let o = movie(None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let probe = Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
        .args([
            "-show_entries",
            "stream=nb_read_frames,r_frame_rate,codec_name",
            "-of",
            "csv=p=0",
        ])
        .arg(&mp4)
        .output()
        .unwrap();
    let info = String::from_utf8_lossy(&probe.stdout).trim().to_string();
    assert_eq!(info, "h264,4/1,3", "codec, frame rate, frames");
    std::fs::remove_dir_all(d).ok();
}
