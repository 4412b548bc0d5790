//! Scene validation: every file in `fixtures/bad/` is rejected with the
//! message its first line (`# expect: …`) gives; every scene in
//! `data/scenes/` is accepted.

use std::path::Path;

use sim::run::scene::Scene;

#[test]
fn bad_scenes_are_rejected_with_their_expected_message() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/bad");
    let mut checked = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let expected = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .unwrap_or_else(|| panic!("{} lacks an `# expect:` line", path.display()));
        let err = Scene::load(&path, &[]).expect_err(&format!("{} must be rejected", path.display()));
        let message = err.to_string();
        assert!(
            message.contains(expected),
            "{}:\n  got      {message}\n  expected …{expected}…",
            path.display()
        );
        assert!(
            message.contains(&path.display().to_string()),
            "message names the file: {message}"
        );
        checked += 1;
    }
    assert!(checked >= 10, "only {checked} fixtures");
}

#[test]
fn shipped_scenes_are_valid() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            Scene::load(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
            n += 1;
        }
    }
    assert!(n >= 2);
}

#[test]
fn overrides_of_unknown_keys_are_rejected_by_name() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/small.toml");
    let err = Scene::load(&path, &["contact.frition=0.2".into()])
        .unwrap_err()
        .to_string();
    assert!(err.contains("contact.frition: unknown field `frition`"), "{err}");
    let err = Scene::load(&path, &["contact.friction".into()])
        .unwrap_err()
        .to_string();
    assert!(err.contains("expected key=value"), "{err}");
    let err = Scene::load(&path, &["contact.friction=-1".into()])
        .unwrap_err()
        .to_string();
    assert!(err.contains("contact.friction: -1 must be ≥ 0"), "{err}");
}
