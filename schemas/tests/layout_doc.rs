//! LAYOUT.md describes the file: every dataset the writer writes is in its
//! tables with its unit, and every dataset in its tables is written.

mod support;

use std::collections::BTreeMap;

use hdf5::types::VarLenUnicode;
use schemas::*;

/// Every dataset path reachable from `group` (hard links followed), with its unit.
fn walk(file: &hdf5::File, group: &str, out: &mut BTreeMap<String, String>) {
    let g = if group.is_empty() {
        file.group("/").unwrap()
    } else {
        file.group(group).unwrap()
    };
    for name in g.member_names().unwrap() {
        let path = if group.is_empty() {
            name.clone()
        } else {
            format!("{group}/{name}")
        };
        if file.group(&path).is_ok() {
            walk(file, &path, out);
        } else {
            let ds = file.dataset(&path).unwrap();
            let unit = ds
                .attr("unit")
                .ok()
                .and_then(|a| a.read_scalar::<VarLenUnicode>().ok())
                .map(|u| u.as_str().to_string())
                .unwrap_or_default();
            out.insert(path, unit);
        }
    }
}

/// Rows of LAYOUT.md's tables of the recording (those before its section
/// on field files): first column `path`, fourth the unit.
fn documented() -> BTreeMap<String, String> {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/LAYOUT.md")).unwrap();
    let text = &text[..text.find("## Field files").unwrap_or(text.len())];
    let mut rows = BTreeMap::new();
    for line in text.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<&str> = line.split('|').skip(1).map(str::trim).collect();
        let path = cells[0].trim_matches('`').to_string();
        let unit = cells.get(3).copied().unwrap_or("").to_string();
        assert!(rows.insert(path.clone(), unit).is_none(), "{path} listed twice");
    }
    rows
}

fn written(grains: usize, nl: usize) -> BTreeMap<String, String> {
    let dir = std::env::temp_dir().join(format!("schemas-doc-{}-{nl}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("doc.h5");
    let st = support::statics(grains, nl);
    // With EPSD rolling resistance: its per-contact datasets are written too.
    let opts = WriteOptions {
        rolling_torque: true,
        rolling_spring: true,
        ..WriteOptions::default()
    };
    let mut w = Writer::create(&path, &st, &support::provenance(), opts).unwrap();
    let mut f = support::frame(&st, 0, true);
    for c in f.contacts.iter_mut() {
        c.rolling_torque = vec![0.01; c.len()];
        c.rolling_spring = vec![0.001; c.len()];
    }
    for c in f.wall_contacts.iter_mut() {
        c.rolling_torque = vec![-0.01; c.len()];
        c.rolling_spring = vec![-0.001; c.len()];
    }
    if nl == 1 {
        f.grain_position = f.disc_position.clone();
        f.grain_velocity = f.disc_velocity.clone();
    }
    w.append(&f).unwrap();
    w.write_checkpoint("prepared", &f).unwrap();
    w.finish(&Status::Completed).unwrap();
    let file = hdf5::File::open(&path).unwrap();
    let mut out = BTreeMap::new();
    walk(&file, "", &mut out);
    std::fs::remove_dir_all(&dir).unwrap();
    out
}

#[test]
fn layout_md_lists_exactly_what_is_written_with_units() {
    let doc = documented();
    for (grains, nl) in [(5, 1), (3, 3)] {
        let file = written(grains, nl);
        let missing: Vec<_> = file.keys().filter(|p| !doc.contains_key(*p)).collect();
        let extra: Vec<_> = doc.keys().filter(|p| !file.contains_key(*p)).collect();
        assert!(
            missing.is_empty(),
            "written but not in LAYOUT.md (N_l = {nl}): {missing:?}"
        );
        assert!(extra.is_empty(), "in LAYOUT.md but not written (N_l = {nl}): {extra:?}");
        for (path, unit) in &file {
            assert_eq!(unit, &doc[path], "unit of {path}");
        }
    }
}

/// The `run` group's attributes are each named in LAYOUT.md's section on
/// run status and provenance, and the provenance it lists is written.
#[test]
fn layout_md_names_every_run_attribute() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/LAYOUT.md")).unwrap();
    let start = text.find("## Run status and provenance").expect("the section");
    let section = &text[start..start + text[start..].find("\n## Checkpoints").expect("the next section")];
    let dir = std::env::temp_dir().join(format!("schemas-doc-run-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.h5");
    let st = support::statics(3, 1);
    let mut w = Writer::create(&path, &st, &support::provenance(), WriteOptions::default()).unwrap();
    w.append(&support::frame(&st, 0, false)).unwrap();
    w.finish(&Status::Completed).unwrap();
    let file = hdf5::File::open(&path).unwrap();
    let names = file.group(layout::RUN).unwrap().attr_names().unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    for name in &names {
        assert!(
            section.contains(&format!("`{name}`")),
            "run attribute {name} is not in LAYOUT.md"
        );
    }
    let provenance = [
        "engine_commit",
        "engine_tree",
        "build_profile",
        "vector_path",
        "target_features",
        "host_cpu",
        "threads",
        "command_line",
    ];
    for name in provenance {
        assert!(names.iter().any(|n| n == name), "{name} is not written");
    }
}
