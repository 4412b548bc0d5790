//! The particle-impact benchmark of Chung & Ooi (2011, Granular Matter 13,
//! 643–656, "Benchmark tests for verifying discrete element modelling codes
//! at particle impact level"), the tests that apply to discs in a plane with
//! sphere inertia (J = 2/5·m·r², as this engine's discs have):
//!
//! - normal impacts of equal and of unequal discs, and of a disc on the
//!   floor: contact duration, largest overlap and largest force against the
//!   closed forms of the linear and Hertz laws and, for every law (wca
//!   included), against the energy integral of the law itself;
//! - oblique impacts on the floor at constant normal speed over incidence
//!   angles from sticking to sliding, undamped and damped: the rebound
//!   tangential velocity, angular velocity and rebound angle against the
//!   linear-spring–Coulomb model of MODEL.md §3 integrated on its own, at a
//!   step 200 times finer (the reference), and, undamped, against the closed
//!   form of the sliding limit (Δv_t = −2μ·v_n, Δω = −5μ·v_n/r times the
//!   lever arm's mean ⟨r − δ/2⟩/r);
//! - impacts with an initial spin and no tangential velocity.
//!
//! What 2D changes: the discs are the study's, circles in a plane with the
//! mass and inertia of spheres (MODEL.md §1), so the sphere's closed forms
//! hold unchanged; Chung & Ooi's Hertz–Mindlin tangential law is replaced
//! by the model's linear spring with its Coulomb cap (their tests 6–8 with
//! the linear-spring reference of Di Renzo & Di Maio 2004).

mod common;
use common::*;

use sim::model::contact::law::{Hertz, Law};
use sim::model::grains::disc_mass;
use sim::model::walls::Wall;
use sim::run::impact::{Impact, Rebound};
use std::f64::consts::PI;

const KAPPA: f64 = 5714.644;

/// Duration and largest overlap of an undamped impact at speed `v0` of
/// reduced mass `m` under the law's potential u(δ), from the energy
/// integral: ½·m·v0² = u(δ_max), t_c = 2·∫₀^δ_max dδ / √(v0² − 2u(δ)/m).
/// The turning point is made regular by δ = δ_max − w².
fn energy_integral(law: &Law, m: f64, v0: f64) -> (f64, f64) {
    let target = 0.5 * m * v0 * v0;
    let (mut lo, mut hi) = (0.0, 1e-6f64);
    while law.energy(hi) < target {
        lo = hi;
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if law.energy(mid) < target { lo = mid } else { hi = mid }
    }
    let delta_max = 0.5 * (lo + hi);
    let n = 200_000;
    let w_max = delta_max.sqrt();
    let h = w_max / n as f64;
    let mut t = 0.0;
    for k in 0..n {
        let w = (k as f64 + 0.5) * h;
        let speed = (v0 * v0 - 2.0 * law.energy(delta_max - w * w) / m).max(0.0).sqrt();
        t += 2.0 * w / speed * h;
    }
    (2.0 * t, delta_max)
}

/// A head-on, undamped impact in the engine until the contact opens:
/// (duration, largest overlap).
fn engine_impact(mut w: sim::World, overlap: impl Fn(&sim::World) -> f64) -> (f64, f64) {
    let (mut start, mut deepest) = (None, 0.0f64);
    for _ in 0..10_000_000 {
        w.step().unwrap();
        let d = overlap(&w);
        if d > 0.0 && start.is_none() {
            start = Some(w.time - 0.5 * w.settings().dt);
        }
        deepest = deepest.max(d);
        if let (true, Some(s)) = (d <= 0.0, start) {
            return (w.time - 0.5 * w.settings().dt - s, deepest);
        }
    }
    panic!("the contact never ended");
}

fn hertz() -> Law {
    Law::Hertz(Hertz {
        stiffness: KAPPA / 0.1f64.sqrt(),
    })
}

/// Normal impacts of two discs of radii r1, r2 at relative speed v0, and of
/// a disc of radius r1 on the floor: duration, largest overlap and largest
/// force within 1 % of the energy integral at 200 steps per contact.
fn normal_impacts(law: Law, r1: f64, r2: f64, v0: f64) {
    let (m1, m2) = (disc_mass(r1, DENSITY), disc_mass(r2, DENSITY));
    for (m_eff, pair) in [(m1 * m2 / (m1 + m2), true), (m1, false)] {
        let (tc, dmax) = energy_integral(&law, m_eff, v0);
        let dt = tc / 200.0;
        let (t_sim, d_sim) = if pair {
            let specs = [
                disc(-r1 - 0.01, 1.0, r1, v0 * m2 / (m1 + m2), 0.0),
                disc(r2, 1.0, r2, -v0 * m1 / (m1 + m2), 0.0),
            ];
            let w = world(&specs, vec![], settings(law, 0.0, 0.0, dt));
            engine_impact(w, |w| r1 + r2 - (w.grains.x[1] - w.grains.x[0]).abs())
        } else {
            let w = world(
                &[disc(0.0, r1 + 0.01, r1, 0.0, -v0)],
                vec![Wall::floor()],
                settings(law, 0.0, 0.0, dt),
            );
            engine_impact(w, |w| r1 - w.grains.y[0])
        };
        let what = format!(
            "{} {}",
            law.kind().name(),
            if pair { "disc–disc" } else { "disc–floor" }
        );
        let unequal = if r1 == r2 { "equal" } else { "unequal" };
        let which = if pair {
            format!("{what}, {unequal} discs")
        } else {
            what.clone()
        };
        let test = format!("normal_impact_{}", law.kind().name());
        measured(&test, &format!("{which}: duration"), (t_sim / tc - 1.0).abs(), 0.01);
        measured(
            &test,
            &format!("{which}: largest overlap"),
            (d_sim / dmax - 1.0).abs(),
            0.01,
        );
        assert!(
            (t_sim / tc - 1.0).abs() < 0.01,
            "{what}: duration {t_sim}, expected {tc}"
        );
        assert!(
            (d_sim / dmax - 1.0).abs() < 0.01,
            "{what}: largest overlap {d_sim}, expected {dmax}"
        );
        let (f_sim, f_ref) = (law.force(d_sim), law.force(dmax));
        assert!(
            (f_sim / f_ref - 1.0).abs() < 0.01,
            "{what}: largest force {f_sim}, expected {f_ref}"
        );
    }
}

#[test]
fn normal_impact_linear_matches_its_closed_form_within_one_percent() {
    // The energy integral reproduces the closed forms t_c = π·√(m/κ),
    // δ_max = v0·√(m/κ) to 1e-6, then the engine is held to 1 %.
    let m = disc_mass(0.3, DENSITY);
    let (tc, dmax) = energy_integral(&linear(), m, 1.0);
    assert!((tc / (PI * (m / KAPPA).sqrt()) - 1.0).abs() < 1e-6, "{tc}");
    assert!((dmax / (m / KAPPA).sqrt() - 1.0).abs() < 1e-6, "{dmax}");
    normal_impacts(linear(), 0.3, 0.3, 1.0);
    normal_impacts(linear(), 0.3, 0.2, 1.0);
}

#[test]
fn normal_impact_hertz_matches_its_closed_form_within_one_percent() {
    // Closed forms (Johnson 1985): δ_max = (5·m·v0²/(4·k))^(2/5),
    // t_c = 2.9432·δ_max/v0 (2·∫₀¹ (1 − x^(5/2))^(−1/2) dx = 2.9432).
    let m = disc_mass(0.3, DENSITY);
    let k = KAPPA / 0.1f64.sqrt();
    let v0 = 0.5;
    let (tc, dmax) = energy_integral(&hertz(), m, v0);
    let dmax_closed = (5.0 * m * v0 * v0 / (4.0 * k)).powf(0.4);
    assert!((dmax / dmax_closed - 1.0).abs() < 1e-6, "{dmax} against {dmax_closed}");
    assert!((tc / (2.9432 * dmax_closed / v0) - 1.0).abs() < 1e-4, "{tc}");
    normal_impacts(hertz(), 0.3, 0.3, v0);
    normal_impacts(hertz(), 0.3, 0.2, v0);
}

#[test]
fn normal_impact_wca_matches_the_energy_integral_within_one_percent() {
    normal_impacts(wca(), 0.3, 0.3, 1.0);
    normal_impacts(wca(), 0.3, 0.2, 1.0);
}

fn impact(damping: f64, tangential: f64, spin: f64) -> Impact {
    Impact {
        radius: 0.3,
        density: DENSITY,
        stiffness: KAPPA,
        hertz: None,
        damping,
        friction: 0.3,
        tangential,
        spin,
        normal: 1.0,
    }
}

/// Incidence angles 2.5°, 5°, …, 87.5° at normal speed 1 and at speed 1 (μ = 0.3): the
/// engine at 100 steps per contact against the model integrated on its own
/// at 20 000 (`sim::run::impact`), within 1 % of v_n for v_t and r·ω and 1° for
/// the rebound angle of the contact point; undamped, where the impact
/// slides throughout, against the closed form within 0.5 % of v_n (`linear`
/// only: the closed form's lever-arm factor is the linear law's).
fn oblique_impacts(test: &str, damping: f64, hertz: Option<f64>) {
    let mut sliding_checked = 0;
    let (mut worst_vt, mut worst_spin, mut worst_angle, mut worst_limit) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    // Constant normal speed 1 (Chung & Ooi's test 7), then constant speed 1 (test 6).
    let incidences = (1..=35).map(|k| (2.5 * k as f64).to_radians());
    let constant_normal = incidences.clone().map(|a| (a.tan(), 1.0));
    let constant_speed = incidences.map(|a| (a.sin(), a.cos()));
    for (tangential, normal) in constant_normal.chain(constant_speed) {
        let angle = tangential.atan2(normal);
        let i = Impact {
            normal,
            hertz,
            ..impact(damping, tangential, 0.0)
        };
        let (reference, engine) = (i.model(20_000.0), i.simulated(100.0));
        let at = format!("β = {damping}, incidence {:.1}°", angle.to_degrees());
        compare(&at, &i, &engine, &reference, 0.01);
        worst_vt = worst_vt.max((engine.tangential - reference.tangential).abs() / i.normal);
        worst_spin = worst_spin.max((engine.spin - reference.spin).abs() * i.radius / i.normal);
        worst_angle = worst_angle.max((engine.angle(i.radius) - reference.angle(i.radius)).abs());
        assert!(
            (engine.angle(i.radius) - reference.angle(i.radius)).abs() < 1.0,
            "{at}: rebound angle {} against {}",
            engine.angle(i.radius),
            reference.angle(i.radius)
        );
        // With damping F_n turns attractive at the end of the contact, the
        // cap μ·|F_n| still brakes, and the damping force shifts the mean
        // lever arm: there the model alone is the check.
        let linear_undamped = damping == 0.0 && hertz.is_none();
        if linear_undamped && i.slides_throughout() {
            let limit = i.sliding_limit();
            compare(&format!("{at}, sliding limit"), &i, &engine, &limit, 0.005);
            worst_limit = worst_limit
                .max((engine.tangential - limit.tangential).abs() / i.normal)
                .max((engine.spin - limit.spin).abs() * i.radius / i.normal);
            sliding_checked += 1;
        }
    }
    measured(test, "v_t against the model (of v_n)", worst_vt, 0.01);
    measured(test, "r·ω against the model (of v_n)", worst_spin, 0.01);
    measured(test, "rebound angle against the model (deg)", worst_angle, 1.0);
    let linear_undamped = damping == 0.0 && hertz.is_none();
    if linear_undamped {
        measured(
            test,
            "v_t and r·ω against the sliding limit (of v_n)",
            worst_limit,
            0.005,
        );
    }
    assert!(
        !linear_undamped || sliding_checked >= 10,
        "the sweep reaches the sliding limit ({sliding_checked} angles)"
    );
}

/// v_t and r·ω of `engine` against `expected` within `tolerance`·v_n.
fn compare(at: &str, i: &Impact, engine: &Rebound, expected: &Rebound, tolerance: f64) {
    let scale = tolerance * i.normal;
    assert!(
        (engine.tangential - expected.tangential).abs() < scale,
        "{at}: v_t {engine:?} against {expected:?}"
    );
    assert!(
        (engine.spin - expected.spin).abs() * i.radius < scale,
        "{at}: ω {engine:?} against {expected:?}"
    );
}

#[test]
fn oblique_impacts_undamped_follow_the_linear_spring_coulomb_model() {
    oblique_impacts(
        "oblique_impacts_undamped_follow_the_linear_spring_coulomb_model",
        0.0,
        None,
    );
}

#[test]
fn oblique_impacts_damped_follow_the_linear_spring_coulomb_model() {
    // β = 10 gives a normal restitution of about 0.82 for r = 0.3.
    oblique_impacts(
        "oblique_impacts_damped_follow_the_linear_spring_coulomb_model",
        10.0,
        None,
    );
}

#[test]
fn oblique_impacts_with_the_hertz_law_follow_the_model() {
    // The Hertz normal force (k_h = κ_n/√σ, the engine's default) with the
    // linear tangential spring, undamped.
    oblique_impacts(
        "oblique_impacts_with_the_hertz_law_follow_the_model",
        0.0,
        Some(KAPPA / 0.1f64.sqrt()),
    );
}

#[test]
fn impacts_with_initial_spin_follow_the_model() {
    // Normal speed 1, no tangential velocity, surface speed ω0·r from 0.1 to
    // 3 v_n: the floor brakes the spin and throws the disc back; beyond
    // (7/2)·2μ·v_n it slides throughout and the closed form holds.
    for surface_speed in [0.1, 0.3, 1.0, 2.0, 3.0] {
        let i = impact(0.0, 0.0, surface_speed / 0.3);
        let (reference, engine) = (i.model(20_000.0), i.simulated(100.0));
        let at = format!("spin ω0·r = {surface_speed}");
        compare(&at, &i, &engine, &reference, 0.01);
        assert!(engine.spin < i.spin && engine.tangential < 0.0, "{at}: {engine:?}");
        if i.slides_throughout() {
            compare(&format!("{at}, sliding limit"), &i, &engine, &i.sliding_limit(), 0.005);
        }
    }
}
