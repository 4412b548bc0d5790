//! The reader refuses what it cannot read with a message naming the file,
//! the dataset and, where it helps, the scene setting.

mod support;

use schemas::*;

fn recorded(name: &str) -> std::path::PathBuf {
    support::recorded(&format!("err-{name}"))
}

fn open_err(path: &std::path::Path) -> String {
    match Recording::open(path) {
        Ok(_) => panic!("{} opened", path.display()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn truncated_file_is_refused() {
    let path = recorded("truncated");
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let e = open_err(&path);
    let said = format!(
        "truncated: {} bytes of the {} it should hold",
        bytes.len() / 2,
        bytes.len()
    );
    assert!(e.contains("run.h5") && e.contains(&said), "{e}");
}

#[test]
fn other_schema_version_is_refused() {
    let path = recorded("version");
    {
        let f = hdf5::File::open_rw(&path).unwrap();
        f.delete_attr("schema_version").unwrap();
        f.new_attr::<u32>()
            .shape(())
            .create("schema_version")
            .unwrap()
            .write_scalar(&7u32)
            .unwrap();
    }
    let e = open_err(&path);
    assert!(e.contains("schema version 7") && e.contains("reads version 1"), "{e}");
}

#[test]
fn missing_dataset_is_named() {
    let path = recorded("missing");
    {
        let f = hdf5::File::open_rw(&path).unwrap();
        f.unlink("particles/grains/torque").unwrap();
    }
    let e = open_err(&path);
    assert!(e.contains("particles/grains/torque/value is missing"), "{e}");
}

#[test]
fn shortened_series_is_truncated_data() {
    let path = recorded("short");
    {
        let f = hdf5::File::open_rw(&path).unwrap();
        f.dataset("observables/dissipated_drag/value")
            .unwrap()
            .resize([1])
            .unwrap();
    }
    let e = open_err(&path);
    assert!(
        e.contains("observables/dissipated_drag/value is truncated: 1 entries where 3"),
        "{e}"
    );
}

#[test]
fn contacts_not_recorded_name_the_setting_and_other_files_are_refused() {
    let path = recorded("contacts");
    let r = Recording::open(&path).unwrap();
    assert!(r.contacts(2).is_ok());
    let e = r.contacts(0).unwrap_err().to_string();
    assert!(
        e.contains("contacts not recorded in frame 0") && e.contains("record.preparation.contacts = true"),
        "{e}"
    );
    assert!(
        r.checkpoint("prepared")
            .unwrap_err()
            .to_string()
            .contains("checkpoints/prepared is missing")
    );
    let text = path.with_extension("txt");
    std::fs::write(&text, "not hdf5").unwrap();
    assert!(open_err(&text).contains("not an HDF5 file (no HDF5 signature)"));
    assert!(open_err(&path.with_extension("nothing")).contains("no such file"));
}

#[test]
fn steps_that_go_back_are_unwritten_rows_and_refused() {
    // A run killed inside a flush can index a row it never wrote: its step
    // reads as the fill value 0, after frames at steps 0, 100, 200.
    let path = recorded("steps");
    {
        let f = hdf5::File::open_rw(&path).unwrap();
        let step = f.dataset("particles/discs/position/step").unwrap();
        step.write_slice(&[0u64][..], ndarray::s![2..3]).unwrap();
    }
    let e = open_err(&path);
    assert!(
        e.contains("particles/discs/position/step is truncated: 2 entries where 3"),
        "{e}"
    );
}

/// A recording is never written over a device or pipe: the writer refuses a
/// path that exists and is not a regular file (renaming its partial file
/// there would replace `/dev/null` itself), and the pipe stays a pipe.
#[test]
fn a_recording_is_not_written_over_a_pipe() {
    use std::os::unix::fs::FileTypeExt;
    let dir = std::env::temp_dir().join(format!("schemas-pipe-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fifo = dir.join("run.h5");
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let st = support::statics(4, 1);
    let e = match Writer::create(&fifo, &st, &support::provenance(), WriteOptions::default()) {
        Ok(_) => panic!("a recording was written over a pipe"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains("not a regular file"), "{e}");
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    std::fs::remove_dir_all(dir).ok();
}
