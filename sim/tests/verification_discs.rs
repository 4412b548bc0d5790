//! The verification table of the disc engine (MODEL.md §3–4), each test
//! with its analytic value and tolerance.

mod common;
use common::*;

use sim::model::grains::{disc_inertia, disc_mass};
use sim::model::walls::Wall;
use std::f64::consts::PI;

/// Linear law, damping β_n: ζ = β_n/(2√(κ_n·m_eff)), restitution
/// e = exp(−πζ/√(1−ζ²)), contact duration π/(ω0·√(1−ζ²)), ω0 = √(κ_n/m_eff).
fn damped_oscillator(m_eff: f64, beta: f64) -> (f64, f64) {
    let k = 5714.644;
    let zeta = beta / (2.0 * (k * m_eff).sqrt());
    let root = (1.0 - zeta * zeta).sqrt();
    ((-PI * zeta / root).exp(), PI / ((k / m_eff).sqrt() * root))
}

/// Runs a head-on impact until the contact opens; returns (rebound speed
/// ratio, contact duration).
fn impact(
    mut w: sim::World,
    speed_of: impl Fn(&sim::World) -> f64,
    in_contact: impl Fn(&sim::World) -> bool,
) -> (f64, f64) {
    let v0 = speed_of(&w);
    let mut t_start = None;
    for _ in 0..1_000_000 {
        w.step().unwrap();
        let touching = in_contact(&w);
        if touching && t_start.is_none() {
            t_start = Some(w.time - 0.5 * w.settings().dt);
        }
        if let (false, Some(start)) = (touching, t_start) {
            let duration = w.time - 0.5 * w.settings().dt - start;
            return (-speed_of(&w) / v0, duration);
        }
    }
    panic!("contact never ended");
}

#[test]
fn restitution_and_duration_disc_floor_within_one_percent() {
    let r = 0.3;
    let m = disc_mass(r, DENSITY);
    let beta = 5.0;
    let (e, tc) = damped_oscillator(m, beta);
    let dt = tc / 200.0;
    let w = world(
        &[disc(0.0, r + 0.01, r, 0.0, -1.0)],
        vec![Wall::floor()],
        settings(linear(), beta, 0.0, dt),
    );
    let (e_sim, tc_sim) = impact(w, |w| w.grains.vy[0], |w| w.grains.y[0] < r);
    let test = "restitution_and_duration_disc_floor_within_one_percent";
    measured(test, "restitution e", (e_sim / e - 1.0).abs(), 0.01);
    measured(test, "contact duration", (tc_sim / tc - 1.0).abs(), 0.01);
    assert!((e_sim / e - 1.0).abs() < 0.01, "e = {e_sim}, expected {e}");
    assert!((tc_sim / tc - 1.0).abs() < 0.01, "duration {tc_sim}, expected {tc}");
}

#[test]
fn restitution_and_duration_disc_disc_within_one_percent_at_fifty_steps() {
    let (r1, r2) = (0.3, 0.25);
    let (m1, m2) = (disc_mass(r1, DENSITY), disc_mass(r2, DENSITY));
    let m_eff = m1 * m2 / (m1 + m2);
    let beta = 3.0;
    let (e, tc) = damped_oscillator(m_eff, beta);
    let dt = tc / 50.0;
    let specs = [disc(-0.3, 1.0, r1, 0.5, 0.0), disc(0.26, 1.0, r2, -0.5, 0.0)];
    let w = world(&specs, vec![], settings(linear(), beta, 0.0, dt));
    let (e_sim, tc_sim) = impact(
        w,
        |w| w.grains.vx[1] - w.grains.vx[0],
        |w| (w.grains.x[1] - w.grains.x[0]).abs() < r1 + r2,
    );
    let test = "restitution_and_duration_disc_disc_within_one_percent_at_fifty_steps";
    measured(test, "restitution e", (e_sim / e - 1.0).abs(), 0.01);
    measured(test, "contact duration", (tc_sim / tc - 1.0).abs(), 0.01);
    assert!((e_sim / e - 1.0).abs() < 0.01, "e = {e_sim}, expected {e}");
    assert!((tc_sim / tc - 1.0).abs() < 0.01, "duration {tc_sim}, expected {tc}");
}

/// Without damping, drag or friction a gas of discs conserves energy
/// (relative drift below 1e-6 over 10^5 steps) and momentum (round-off).
fn conservation(law: sim::model::contact::law::Law) {
    let mut specs = Vec::new();
    let mut rng = sim::model::rng::Rng::new(11);
    for i in 0..8 {
        for j in 0..8 {
            let r = rng.range(0.25, 0.35);
            specs.push(disc(
                i as f64 * 0.9,
                j as f64 * 0.9,
                r,
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            ));
        }
    }
    // A disc-disc contact period at κ_n is ≈ 0.04; dt resolves the WCA law at
    // the overlaps these speeds reach with ≥ 100 steps per period.
    let mut w = world(&specs, vec![], settings(law, 0.0, 0.0, 2e-5));
    let e0 = total_energy(&w);
    let p0 = w.momentum();
    let mut contacts = 0;
    for step in 0..100_000 {
        w.step().unwrap();
        if step % 1000 == 0 {
            contacts += w.contact_count();
        }
    }
    let e1 = total_energy(&w);
    let p1 = w.momentum();
    assert!(contacts > 10, "the gas must collide ({contacts} contacts sampled)");
    let test = format!("{}_collisions_conserve_energy_and_momentum", law.kind().name());
    measured(&test, "energy drift over 10^5 steps", ((e1 - e0) / e0).abs(), 1e-6);
    assert!(((e1 - e0) / e0).abs() < 1e-6, "energy drift {}", (e1 - e0) / e0);
    let scale = w.grains.mass.iter().sum::<f64>();
    for k in 0..2 {
        assert!(
            (p1[k] - p0[k]).abs() < 1e-12 * scale,
            "momentum {k}: {} → {}",
            p0[k],
            p1[k]
        );
    }
}

#[test]
fn linear_collisions_conserve_energy_and_momentum() {
    conservation(linear());
}

#[test]
fn wca_collisions_conserve_energy_and_momentum() {
    conservation(wca());
}

/// Mean of `f(world)` over `steps` further steps.
fn mean_over(w: &mut sim::World, steps: usize, f: impl Fn(&sim::World) -> f64) -> f64 {
    let mut sum = 0.0;
    for _ in 0..steps {
        w.step().unwrap();
        sum += f(w);
    }
    sum / steps as f64
}

/// A disc thrown sliding (v0, ω = 0) on the floor ends rolling at (5/7)·v0
/// (J = (2/5)·m·r²), within 1 %. The model has no tangential damping, so
/// the tangential spring keeps oscillating (period ≈ 0.04) about the rolling
/// state: speeds are averaged over one time unit (about 25 periods).
#[test]
fn sliding_disc_ends_rolling_at_five_sevenths() {
    let r = 0.3;
    let mut s = settings(linear(), 0.5, 0.5, 1e-4);
    s.gravity = [0.0, -9.81];
    let m = disc_mass(r, DENSITY);
    let rest = m * 9.81 / 5714.644;
    let mut w = world(&[disc(0.0, r - rest, r, 2.0, 0.0)], vec![Wall::floor()], s);
    for _ in 0..20_000 {
        w.step().unwrap();
    }
    let v = mean_over(&mut w, 10_000, |w| w.grains.vx[0]);
    measured(
        "sliding_disc_ends_rolling_at_five_sevenths",
        "final speed / (5/7)·v0",
        (v / (2.0 * 5.0 / 7.0) - 1.0).abs(),
        0.01,
    );
    assert!((v / (2.0 * 5.0 / 7.0) - 1.0).abs() < 0.01, "final speed {v}");
    // Rolling without slip: v = −ω·(r − δ/2) to 1 %.
    let rolling = mean_over(&mut w, 10_000, |w| -w.grains.omega[0] * (r - 0.5 * rest));
    assert!((rolling / v - 1.0).abs() < 0.01, "v = {v}, −ω·a = {rolling}");
}

/// The same thrown disc with a tangential dashpot γ_t = 20, a quarter of
/// the critical 2·sqrt(κ_t·m_t) of the spring's oscillation about rolling
/// (m_t = (2/7)·m, the mass that slip moves): the oscillation the undamped
/// spring keeps (v_x swings by ±3.3e-2 of v0 over the last time unit)
/// dies out (below 1e-9 of v0: seen none), the disc ends rolling at
/// (5/7)·v0 all the same (1 %), and the budget closes with the dashpot's
/// work in its own term (to 1e-3 of the energy dissipated; seen 2.9e-6).
#[test]
fn tangential_damping_ends_the_oscillation_about_rolling() {
    let r = 0.3;
    let m = disc_mass(r, DENSITY);
    let rest = m * 9.81 / 5714.644;
    let run = |damping: f64| {
        let mut s = settings(linear(), 0.5, 0.5, 1e-4);
        s.gravity = [0.0, -9.81];
        s.contact.tangential_damping = damping;
        let mut w = world(&[disc(0.0, r - rest, r, 2.0, 0.0)], vec![Wall::floor()], s);
        w.set_work_tracking(true);
        let budget = |w: &sim::World| {
            w.measure_kinetic().kinetic() + w.gravitational_energy() + w.elastic_energy() + w.dissipated.total()
        };
        let e0 = budget(&w);
        let mut closure = 0.0f64;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for n in 0..40_000 {
            w.step().unwrap();
            closure = closure.max((budget(&w) - e0).abs());
            if n >= 30_000 {
                lo = lo.min(w.grains.vx[0]);
                hi = hi.max(w.grains.vx[0]);
            }
        }
        (hi - lo, 0.5 * (hi + lo), closure, w.dissipated)
    };
    let (swing_free, _, _, _) = run(0.0);
    let (swing, v, closure, d) = run(20.0);
    eprintln!(
        "v_x swings by ±{:.3e} of v0 undamped, ±{:.3e} damped; final speed {v:.6} ((5/7)·v0 = {:.6}); closure \
         {closure:.3e} of {:.4e} dissipated, the dashpot's {:.4e}",
        swing_free / 4.0,
        swing / 4.0,
        2.0 * 5.0 / 7.0,
        d.total(),
        d.tangential_damping
    );
    assert!(
        swing_free > 1e-4 * 2.0,
        "the undamped spring keeps oscillating ({swing_free})"
    );
    assert!(swing < 1e-9 * 2.0, "the damped one does not ({swing})");
    assert!((v / (2.0 * 5.0 / 7.0) - 1.0).abs() < 0.01, "final speed {v}");
    assert!(d.tangential_damping > 0.0 && d.tangential_damping < d.friction);
    measured(
        "tangential_damping_ends_the_oscillation_about_rolling",
        "budget closure (of the energy dissipated)",
        closure / d.total(),
        1e-3,
    );
    assert!(closure < 1e-3 * d.total(), "closure {closure} of {}", d.total());
}

/// On an incline of angle θ (gravity tilted), a disc rolls without slip for
/// tan θ ≤ (7/2)·μ with acceleration (5/7)·g·sin θ (1 %), and slips above,
/// accelerating at g·(sin θ − μ·cos θ).
#[test]
fn disc_on_incline_rolls_below_the_limit_and_slips_above() {
    let r = 0.3;
    let mu = 0.2; // rolling limit tan θ = 0.7
    for (theta, rolls) in [(0.5f64.atan(), true), (1.2f64.atan(), false)] {
        let g = 9.81;
        let mut s = settings(linear(), 0.5, mu, 1e-4);
        s.gravity = [g * theta.sin(), -g * theta.cos()];
        let m = disc_mass(r, DENSITY);
        let rest = m * g * theta.cos() / 5714.644;
        let mut w = world(&[disc(0.0, r - rest, r, 0.0, 0.0)], vec![Wall::floor()], s);
        // Least-squares slope of v(t) over one time unit (the undamped
        // tangential spring oscillates about the mean motion).
        let (mut st, mut sv, mut stt, mut stv, mut slip) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let n = 10_000;
        for _ in 0..n {
            w.step().unwrap();
            let (t, v) = (w.time, w.grains.vx[0]);
            st += t;
            sv += v;
            stt += t * t;
            stv += t * v;
            slip += v + w.grains.omega[0] * (r - 0.5 * rest);
        }
        let nf = n as f64;
        let a = (nf * stv - st * sv) / (nf * stt - st * st);
        let (slip, v_mean) = (slip / nf, sv / nf);
        let expected = if rolls {
            5.0 / 7.0 * g * theta.sin()
        } else {
            g * (theta.sin() - mu * theta.cos())
        };
        measured(
            "disc_on_incline_rolls_below_the_limit_and_slips_above",
            if rolls {
                "acceleration (5/7)·g·sin θ, rolling"
            } else {
                "acceleration g·(sin θ − μ·cos θ), slipping"
            },
            (a / expected - 1.0).abs(),
            0.01,
        );
        assert!(
            (a / expected - 1.0).abs() < 0.01,
            "θ = {theta}: a = {a}, expected {expected}"
        );
        if rolls {
            assert!(
                slip.abs() < 1e-2 * v_mean,
                "mean slip velocity {slip} at mean speed {v_mean}"
            );
        } else {
            assert!(
                slip > 0.1 * v_mean,
                "should slip, mean slip velocity {slip} at mean speed {v_mean}"
            );
        }
    }
}

/// Free fall with drag only: terminal velocity m·g/α and the exponential
/// approach v(t) = v_T·(1 − exp(−α·t/m)), to 1e-6 relative; spin decays as
/// exp(−α·t/J), checked at α·t/J ≈ 0.6 where the scheme's Padé factor per
/// step, (1 − c)/(1 + c) with c = α·dt/2J = 0.03, is within 2e-4 of it.
#[test]
fn free_fall_with_drag_reaches_m_g_over_alpha() {
    let r = 0.3;
    let m = disc_mass(r, DENSITY);
    let alpha = 2.0;
    let mut s = settings(linear(), 0.0, 0.0, 1e-3);
    s.gravity = [0.0, -9.81];
    s.drag = alpha;
    s.rotational_drag = alpha;
    let mut w = world(&[spinning_disc_high_up(r)], vec![], s);
    let vt = m * 9.81 / alpha;
    let j = disc_inertia(m, r);
    for _ in 0..10 {
        w.step().unwrap();
    }
    let spin = 3.0 * (-alpha * w.time / j).exp();
    assert!(
        (w.grains.omega[0] / spin - 1.0).abs() < 2e-4,
        "ω = {}, expected {spin}",
        w.grains.omega[0]
    );
    for _ in 10..1000 {
        w.step().unwrap();
    }
    let t = w.time;
    let expected = -vt * (1.0 - (-alpha * t / m).exp());
    measured(
        "free_fall_with_drag_reaches_m_g_over_alpha",
        "v(t) = v_T·(1 − exp(−α·t/m))",
        (w.grains.vy[0] / expected - 1.0).abs(),
        1e-6,
    );
    assert!(
        (w.grains.vy[0] / expected - 1.0).abs() < 1e-6,
        "v = {}, expected {expected}",
        w.grains.vy[0]
    );
    for _ in 0..20_000 {
        w.step().unwrap();
    }
    assert!((w.grains.vy[0] / -vt - 1.0).abs() < 1e-9);
}

fn spinning_disc_high_up(r: f64) -> sim::GrainSpec {
    sim::GrainSpec {
        omega: 3.0,
        ..sim::GrainSpec::disc(0.0, 100.0, r)
    }
}

/// A disc resting on the floor under gravity settles at the overlap where
/// the elastic force carries its weight, f_el(δ) = m·g: for `wca` the
/// bisection root of (24ε/s)·[2(σ/s)^12 − (σ/s)^6] = m·g, for `linear`
/// δ = m·g/κ_n; to 1e-9 relative. A stack of three discs carries 1, 2 and
/// 3 weights in its contacts.
#[test]
fn static_overlap_under_load_matches_the_law() {
    for law in [wca(), linear()] {
        let r = 0.3;
        let m = disc_mass(r, DENSITY);
        // Strong normal damping (ζ ≈ 0.2) lets the stack settle in a few periods.
        let mut s = settings(law, 30.0, 0.5, 2e-5);
        s.gravity = [0.0, -9.81];
        s.drag = 1.0;
        s.rotational_drag = 1.0;
        let specs = [
            disc(0.0, r, r, 0.0, 0.0),
            disc(0.0, 3.0 * r, r, 0.0, 0.0),
            disc(0.0, 5.0 * r, r, 0.0, 0.0),
        ];
        let mut w = world(&specs, vec![Wall::floor()], s);
        for _ in 0..1_000_000 {
            w.step().unwrap();
        }
        for (k, load) in [(0usize, 3.0), (1, 2.0), (2, 1.0)] {
            let expected = law.overlap_under_load(load * m * 9.81, r).unwrap();
            let below = if k == 0 { 0.0 } else { w.grains.y[k - 1] + r };
            let overlap = r - (w.grains.y[k] - below);
            measured(
                "static_overlap_under_load_matches_the_law",
                &format!("{} overlap under {load} weights", law.kind().name()),
                (overlap / expected - 1.0).abs(),
                1e-9,
            );
            assert!(
                (overlap / expected - 1.0).abs() < 1e-9,
                "{:?} contact {k}: δ = {overlap}, expected {expected}",
                law.kind()
            );
        }
    }
}
