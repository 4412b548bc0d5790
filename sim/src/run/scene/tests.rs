use super::validate::normal_cdf;
use super::*;
use crate::model::contact::law::LawKind;

const MINIMAL: &str = "[column]\ngrains = 100\nhalf_width = 4.0\n";

#[test]
fn normal_cdf_matches_known_values() {
    for (z, phi) in [
        (0.0, 0.5),
        (1.0, 0.841_344_746),
        (-1.96, 0.024_997_895),
        (3.0, 0.998_650_102),
    ] {
        assert!((normal_cdf(z) - phi).abs() < 2e-7, "Φ({z}) = {}", normal_cdf(z));
    }
}

/// Settings that would make preparation never end (found by fuzzing) are
/// rejected, naming the key: a diameter window holding almost none of the
/// normal law (the rejection draw would run forever) and a vanishing
/// placement fraction (an endless placement region).
#[test]
fn settings_that_would_never_finish_preparing_are_rejected() {
    for set in ["material.diameter_sd=1e300", "material.diameter_min=0.6"] {
        let overrides = [set.to_string(), "material.diameter_max=0.6".to_string()];
        let overrides = if set.contains("sd") {
            &overrides[..1]
        } else {
            &overrides[..]
        };
        let e = Scene::parse(MINIMAL, "t", overrides).unwrap_err().to_string();
        assert!(e.contains("material.diameter_sd") && e.contains("too little"), "{e}");
    }
    // A vanishing placement fraction would ask for an endless placement region.
    let e = Scene::parse(MINIMAL, "t", &["column.placement_fraction=1e-127".into()]).unwrap_err();
    assert!(e.to_string().contains("column.placement_fraction"), "{e}");
    // The model's own window, [0.5, 0.7] at sd 0.1, holds 68 %: accepted.
    assert!(Scene::parse(MINIMAL, "t", &[]).is_ok());
}

#[test]
fn defaults_are_the_model_table() {
    let s = Scene::parse(MINIMAL, "t", &[]).unwrap();
    assert_eq!(s.material.density, 8.0);
    assert_eq!(s.contact.friction, 0.5);
    assert_eq!(s.contact.law, LawKind::Wca);
    let kn = s.contact.normal_stiffness();
    assert!((kn - 5714.644).abs() < 1e-3, "κ_n = {kn}");
    let printed = Scene::parse(MINIMAL, "t", &["contact.stiffness_convention=printed".into()]).unwrap();
    assert!((printed.contact.normal_stiffness() * 6.0 / kn - 1.0).abs() < 1e-12);
}

#[test]
fn overrides_apply_and_round_trip_through_toml() {
    let s = Scene::parse(
        MINIMAL,
        "t",
        &[
            "contact.law=linear".into(),
            "contact.friction=0.3".into(),
            "seed=9".into(),
        ],
    )
    .unwrap();
    assert_eq!(s.contact.law, LawKind::Linear);
    assert_eq!(s.contact.friction, 0.3);
    assert_eq!(s.seed, 9);
    let again = Scene::parse(&s.to_toml(), "t", &[]).unwrap();
    assert_eq!(again, s);
}

/// A phase's drag: its own α where set, its α_r following its α unless set
/// too; the material's otherwise. Negative values are rejected by key.
#[test]
fn phase_drag_follows_the_phase_then_the_material() {
    let drag = |sets: &[&str]| {
        let overrides: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let s = Scene::parse(MINIMAL, "t", &overrides).unwrap();
        (s.phase_drag(&s.preparation), s.phase_drag(&s.collapse))
    };
    assert_eq!(drag(&[]), ((1.0, 1.0), (1.0, 1.0)));
    assert_eq!(drag(&["material.rotational_drag=0.5"]), ((1.0, 0.5), (1.0, 0.5)));
    assert_eq!(
        drag(&["material.rotational_drag=0.5", "collapse.drag=0.0"]),
        ((1.0, 0.5), (0.0, 0.0))
    );
    assert_eq!(
        drag(&["collapse.drag=0.0", "collapse.rotational_drag=2.0"]),
        ((1.0, 1.0), (0.0, 2.0))
    );
    assert_eq!(drag(&["preparation.rotational_drag=3.0"]), ((1.0, 3.0), (1.0, 1.0)));
    for key in ["collapse.drag", "preparation.rotational_drag"] {
        let e = Scene::parse(MINIMAL, "t", &[format!("{key}=-1.0")])
            .unwrap_err()
            .to_string();
        assert!(e.contains(key) && e.contains("-1"), "{e}");
    }
}

/// `material.mass_shape = "disc"` gives the column's grains the masses and
/// inertias of flat discs, m = π·r²·ρ and J = m·r²/2; spheres by default.
#[test]
fn mass_shape_sets_the_grains_masses() {
    let column = |sets: &[&str]| {
        let overrides: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let scene = Scene::parse(MINIMAL, "t", &overrides).unwrap();
        crate::run::column::Column::new(scene).unwrap()
    };
    let sphere = column(&[]);
    let disc = column(&["material.mass_shape=\"disc\""]);
    let pi = std::f64::consts::PI;
    for (c, mass, power, inertia) in [(&sphere, 4.0 / 3.0 * pi, 3, 0.4), (&disc, pi, 2, 0.5)] {
        let (g, d) = (&c.world.grains, &c.world.discs);
        for k in 0..g.len() {
            let r = d.radius[k];
            let m = mass * r.powi(power) * 8.0;
            assert!(
                (g.mass[k] / m - 1.0).abs() < 1e-14,
                "grain {k}: {} against {m}",
                g.mass[k]
            );
            assert!((g.inertia[k] / (inertia * m * r * r) - 1.0).abs() < 1e-14);
        }
    }
    let e = Scene::parse(MINIMAL, "t", &["material.mass_shape=\"cube\"".into()]).unwrap_err();
    assert!(e.to_string().contains("mass_shape"), "{e}");
}
