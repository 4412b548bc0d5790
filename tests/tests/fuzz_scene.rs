//! Scene parsing and validation, fuzzed (proptest): random overrides of
//! every scene key (and of keys that do not exist) with values of every
//! kind — numbers of any size and sign, NaN and infinities, integers where
//! floats belong and the reverse, booleans, strings, arrays — and random
//! text as a scene file. Parsing never panics; a rejection names the key
//! (or the `--set` text) it is about; an accepted scene holds only finite
//! numbers and builds a column (when small) without panicking.

mod common;

use proptest::prelude::*;
use sim::run::column::Column;
use sim::run::scene::{Scene, SceneError};

const BASE: &str = "name = \"fuzz\"\nseed = 3\n[column]\ngrains = 20\nhalf_width = 2.0\n";

/// Every key of a scene: those the default scene writes out, plus the
/// optional ones it leaves out.
fn scene_keys() -> Vec<String> {
    let scene = Scene::parse(BASE, "base", &[]).unwrap();
    let table: toml::Table = toml::from_str(&scene.to_toml()).unwrap();
    let mut flat = Vec::new();
    sim::run::sweep::flatten("", &table, &mut flat);
    let mut keys: Vec<String> = flat.into_iter().map(|(k, _)| k).collect();
    for optional in [
        "material.rotational_drag",
        "contact.normal_stiffness",
        "contact.tangential_stiffness",
        "contact.hertz_stiffness",
        "column.placement_fraction",
        "integration.dt",
        "preparation.duration",
        "collapse.duration",
    ] {
        if !keys.iter().any(|k| k == optional) {
            keys.push(optional.to_string());
        }
    }
    // Keys that do not exist, in existing and made-up tables.
    keys.extend(["material.colour", "column.grain", "bogus", "record.collapse.every"].map(String::from));
    keys
}

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        // Plausible values, so that many scenes pass and go on to build a column.
        6 => (0.01f64..10.0).prop_map(|v| format!("{v:?}")),
        4 => (1i64..60).prop_map(|v| v.to_string()),
        1 => any::<f64>().prop_map(|v| format!("{v:?}")),
        1 => (-1e3f64..1e3).prop_map(|v| format!("{v:?}")),
        1 => any::<i64>().prop_map(|v| v.to_string()),
        1 => (-5i64..5000).prop_map(|v| v.to_string()),
        1 => Just("nan".to_string()),
        1 => Just("inf".to_string()),
        1 => Just("-inf".to_string()),
        1 => Just("-0.0".to_string()),
        1 => Just("0".to_string()),
        1 => any::<bool>().prop_map(|v| v.to_string()),
        1 => "[a-z]{0,8}".prop_map(|s| format!("\"{s}\"")),
        1 => "[a-z]{1,8}",
        1 => Just("[1, 2]".to_string()),
        1 => Just("\"wca\"".to_string()),
        1 => Just("\"linear\"".to_string()),
        1 => Just("\"study\"".to_string()),
        1 => Just(String::new()),
    ]
}

fn overrides() -> impl Strategy<Value = Vec<String>> {
    let keys = scene_keys();
    prop::collection::vec((prop::sample::select(keys), value()), 1..5)
        .prop_map(|kv| kv.into_iter().map(|(k, v)| format!("{k}={v}")).collect())
}

proptest! {
    // A fixed seed: CI runs the same cases every time (explore others with PROPTEST_RNG_SEED=random).
    #![proptest_config(ProptestConfig {
        cases: 400,
        rng_seed: common::seed(),
        ..ProptestConfig::default()
    })]

    #[test]
    fn random_overrides_never_panic_and_rejections_name_the_key(sets in overrides()) {
        match Scene::parse(BASE, "fuzz", &sets) {
            Ok(scene) => {
                let text = scene.to_toml();
                prop_assert!(
                    !text.contains("nan") && !text.contains("inf"),
                    "accepted a non-finite number: {sets:?}\n{text}"
                );
                if scene.column.grains <= 60 && scene.column.discs_per_grain <= 5 {
                    // Building the column (drawing diameters, placing grains, choosing dt)
                    // either works or says why; it never panics.
                    if let Err(e) = Column::new(scene) {
                        prop_assert!(!e.to_string().is_empty());
                    }
                }
            }
            Err(SceneError::Invalid { key, message, .. }) => {
                prop_assert!(!message.is_empty() && !key.is_empty(), "{key}: {message} ({sets:?})");
                // The key named is one that was set, or one whose allowed range depends on
                // one that was set (and the message then names that one).
                let set_keys: Vec<&str> = sets.iter().map(|s| s.split('=').next().unwrap()).collect();
                let related = set_keys.iter().any(|s| {
                    *s == key
                        || key.starts_with(&format!("{s}."))
                        || s.starts_with(&format!("{key}."))
                        || s.split('.').next() == key.split('.').next()
                        || message.contains(s.rsplit('.').next().unwrap())
                });
                prop_assert!(related, "rejection of {key} ({message}) after setting {sets:?}");
            }
            Err(SceneError::Override { text, message }) => {
                prop_assert!(sets.contains(&text), "--set {text} is not one of {sets:?}");
                prop_assert!(!message.is_empty());
            }
            Err(e) => prop_assert!(false, "unexpected error kind for overrides {sets:?}: {e}"),
        }
    }

    #[test]
    fn random_scene_text_never_panics(text in "(\\PC|\n){0,200}") {
        if let Err(e) = Scene::parse(&text, "fuzz.toml", &[]) {
            prop_assert!(e.to_string().contains("fuzz.toml"), "{e}");
        }
    }

    #[test]
    fn random_tables_of_real_keys_never_panic(body in prop::collection::vec(
        (prop::sample::select(vec!["[material]", "[contact]", "[column]", "[integration]", "[rest]", "[record]", "[run]"]),
         "[a-z_]{1,12}", value()), 0..6)) {
        let text: String = body.iter().map(|(t, k, v)| format!("{t}\n{k} = {v}\n")).collect();
        let _ = Scene::parse(&format!("{BASE}{text}"), "fuzz.toml", &[]);
    }
}
