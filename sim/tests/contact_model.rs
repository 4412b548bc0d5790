//! The contact model is written once: the pair pass (lanes of a batch),
//! the walls (one contact at a time) and [`ContactStep::resolve_lanes`] at
//! widths 1, 4 and 8 give the same bits for the same contacts, under every
//! law, with friction, rolling resistance and work on and off. Fails when any caller computes a
//! force, a spring or a work term in its own way.

use sim::engine::batch::{BATCH, LaneForces, Lanes, compute};
use sim::engine::forces::{ContactTotals, DiscState, wall_force};
use sim::model::contact::law::{ElasticLaw, Hertz, Linear, Wca};
use sim::model::contact::rolling::{self, DiscInertia, rolling_inertia, wall_rolling_inertia};
use sim::model::contact::{Approach, ContactParams, ContactStep, Response, RollingModel, RollingParams, Springs};
use sim::model::grains::MassShape;
use sim::model::rng::Rng;
use sim::model::walls::Wall;

/// Random pair contacts of the study's scale: radii 0.25–0.35, centres
/// 0.9–1.03 reach apart in any direction (some 15 % not touching), relative
/// velocities and spins of order one, springs around the Coulomb cap.
fn random_lanes(rng: &mut Rng) -> Lanes {
    let mut lanes = Lanes::default();
    for k in 0..BATCH {
        let (ri, rj) = (rng.range(0.25, 0.35), rng.range(0.25, 0.35));
        let dist = (ri + rj) * rng.range(0.9, 1.03);
        let angle = rng.range(0.0, std::f64::consts::TAU);
        lanes.dx[k] = dist * angle.cos();
        lanes.dy[k] = dist * angle.sin();
        lanes.ri[k] = ri;
        lanes.rj[k] = rj;
        lanes.dvx[k] = rng.range(-1.0, 1.0);
        lanes.dvy[k] = rng.range(-1.0, 1.0);
        lanes.wi[k] = rng.range(-3.0, 3.0);
        lanes.wj[k] = rng.range(-3.0, 3.0);
        lanes.xi[k] = rng.range(-0.02, 0.02);
        // Rolling springs up to about twice the EPSD cap's.
        lanes.roll[k] = rng.range(-1.0, 1.0);
    }
    lanes
}

/// The relative motion of lane k as the pair pass defines it (MODEL.md §3),
/// for discs of J + m·r² given by `inertia`.
fn pair_approach(l: &Lanes, k: usize, inertia: &DiscInertia) -> (Approach, [f64; 2], [f64; 2]) {
    let (dx, dy) = (l.dx[k], l.dy[k]);
    let reach = l.ri[k] + l.rj[k];
    let dist2 = dx * dx + dy * dy;
    let touching = dist2 < reach * reach;
    let dist = dist2.sqrt();
    let inv = 1.0 / dist;
    let n = [dx * inv, dy * inv];
    let overlap = if touching { reach - dist } else { 0.0 };
    let arms = [l.ri[k] - 0.5 * overlap, l.rj[k] - 0.5 * overlap];
    let a = Approach {
        touching,
        overlap,
        approach_rate: -(l.dvx[k] * n[0] + l.dvy[k] * n[1]),
        tangential_velocity: l.dvy[k] * n[0] - l.dvx[k] * n[1] - (arms[0] * l.wi[k] + arms[1] * l.wj[k]),
        spring: l.xi[k],
        rolling_rate: l.wi[k] - l.wj[k],
        rolling_radius: l.ri[k] * l.rj[k] / (l.ri[k] + l.rj[k]),
        rolling_inertia: rolling_inertia(l.ri[k], l.rj[k], inertia),
        rolling_spring: l.roll[k],
    };
    (a, n, arms)
}

fn bits(r: &Response) -> [u64; 10] {
    [
        r.normal,
        r.tangential,
        r.spring,
        f64::from(u8::from(r.sliding)),
        r.damping_power,
        r.friction_work,
        r.tangential_damping_work,
        r.rolling_torque,
        r.rolling_spring,
        r.rolling_work,
    ]
    .map(f64::to_bits)
}

/// Widths 1, 4 and 8 of `resolve_lanes` against `resolve`, one by one.
fn widths_agree<L: ElasticLaw, const FRICTION: bool, const ROLLING: bool, const WORK: bool>(
    step: &ContactStep<L>,
    a: &[Approach],
) {
    fn width<L: ElasticLaw, const W: usize, const F: bool, const R: bool, const K: bool>(
        step: &ContactStep<L>,
        a: &[Approach],
    ) -> Vec<Response> {
        let (damped, epsd) = (F && step.damped(), R && step.epsd());
        a.chunks_exact(W)
            .flat_map(|c| {
                let c = c.try_into().unwrap();
                match (damped, epsd) {
                    (true, true) => step.resolve_lanes::<W, F, true, R, true, K>(c),
                    (true, false) => step.resolve_lanes::<W, F, true, R, false, K>(c),
                    (false, true) => step.resolve_lanes::<W, F, false, R, true, K>(c),
                    (false, false) => step.resolve_lanes::<W, F, false, R, false, K>(c),
                }
            })
            .collect()
    }
    let one: Vec<Response> = a.iter().map(|&c| step.resolve::<FRICTION, ROLLING, WORK>(c)).collect();
    for (w, lanes) in [
        (1, width::<L, 1, FRICTION, ROLLING, WORK>(step, a)),
        (4, width::<L, 4, FRICTION, ROLLING, WORK>(step, a)),
        (8, width::<L, 8, FRICTION, ROLLING, WORK>(step, a)),
    ] {
        for (k, (x, y)) in one.iter().zip(&lanes).enumerate() {
            assert_eq!(bits(x), bits(y), "contact {k} at width {w}");
        }
    }
}

/// The pair pass's forces, torques, springs and work sums are those of the
/// model on each lane's relative motion.
fn pair_pass_agrees<L: ElasticLaw, const FRICTION: bool, const ROLLING: bool, const WORK: bool>(
    step: &ContactStep<L>,
    seed: u64,
) -> usize {
    let mut rng = Rng::new(seed);
    let mut sliding = 0;
    for _ in 0..8 {
        let mut lanes = random_lanes(&mut rng);
        let before = lanes;
        let mut out = LaneForces::default();
        compute::<L, FRICTION, ROLLING, WORK>(step, &mut lanes, &mut out);
        let inertia = &step.params.rolling.inertia;
        let contacts: Vec<(Approach, [f64; 2], [f64; 2])> =
            (0..BATCH).map(|k| pair_approach(&before, k, inertia)).collect();
        let approaches: Vec<Approach> = contacts.iter().map(|c| c.0).collect();
        widths_agree::<L, FRICTION, ROLLING, WORK>(step, &approaches);
        let mut work = [[0.0; 8]; 4];
        for (k, (a, n, arms)) in contacts.iter().enumerate() {
            let r = step.resolve::<FRICTION, ROLLING, WORK>(*a);
            sliding += usize::from(a.touching && r.sliding);
            let mut expected = [
                r.normal * n[0] - r.tangential * n[1],
                r.normal * n[1] + r.tangential * n[0],
                -arms[0] * r.tangential,
                -arms[1] * r.tangential,
            ];
            if ROLLING {
                expected[2] += r.rolling_torque;
                expected[3] -= r.rolling_torque;
                work[2][k % 8] += r.rolling_work;
                if step.epsd() {
                    assert_eq!(
                        lanes.roll[k].to_bits(),
                        r.rolling_spring.to_bits(),
                        "rolling spring of lane {k}"
                    );
                }
            }
            let got = [out.fx[k], out.fy[k], out.torque_i[k], out.torque_j[k]];
            assert_eq!(got.map(f64::to_bits), expected.map(f64::to_bits), "pair lane {k}");
            if FRICTION {
                assert_eq!(lanes.xi[k].to_bits(), r.spring.to_bits(), "spring of lane {k}");
            }
            work[0][k % 8] += r.damping_power;
            work[1][k % 8] += r.friction_work;
            work[3][k % 8] += r.tangential_damping_work;
        }
        if WORK {
            assert_eq!(out.damping_work.map(f64::to_bits), work[0].map(f64::to_bits));
            assert_eq!(out.friction_work.map(f64::to_bits), work[1].map(f64::to_bits));
            if FRICTION && step.damped() {
                let dashpot = out.tangential_damping_work.map(f64::to_bits);
                assert_eq!(dashpot, work[3].map(f64::to_bits));
            }
            if ROLLING {
                assert_eq!(out.rolling_work.map(f64::to_bits), work[2].map(f64::to_bits));
            }
        }
    }
    sliding
}

/// A wall's force, torque, spring and work are those of the model on the
/// disc's relative motion against it.
fn walls_agree<L: ElasticLaw, const FRICTION: bool, const ROLLING: bool, const WORK: bool>(
    step: &ContactStep<L>,
    seed: u64,
) {
    let mut rng = Rng::new(seed);
    for k in 0..512 {
        let angle = rng.range(0.0, std::f64::consts::TAU);
        let wall = Wall {
            name: "tilted",
            normal: [angle.cos(), angle.sin()],
            offset: rng.range(-1.0, 1.0),
            active: true,
        };
        let radius = rng.range(0.25, 0.35);
        // The centre at 0.9–1.03 radii from the wall line.
        let gap = radius * rng.range(0.9, 1.03);
        let along = rng.range(-2.0, 2.0);
        let (n, t) = (wall.normal, [-wall.normal[1], wall.normal[0]]);
        let disc = DiscState {
            x: n[0] * (wall.offset + gap) + t[0] * along,
            y: n[1] * (wall.offset + gap) + t[1] * along,
            vx: rng.range(-1.0, 1.0),
            vy: rng.range(-1.0, 1.0),
            omega: rng.range(-3.0, 3.0),
            radius,
        };
        let old = rng.range(-0.02, 0.02);
        let old_roll = rng.range(-1.0, 1.0);
        let (mut spring, mut sum, mut totals) = (old, (0.0, 0.0, 0.0), ContactTotals::default());
        let mut roll = old_roll;
        wall_force::<L, FRICTION, ROLLING, WORK>(
            step,
            (&wall, &disc),
            (&mut spring, &mut roll),
            (&mut sum.0, &mut sum.1, &mut sum.2),
            &mut totals,
        );
        let overlap = wall.overlap(disc.x, disc.y, radius);
        if overlap <= 0.0 {
            assert_eq!(sum, (0.0, 0.0, 0.0), "open wall contact {k}");
            if FRICTION {
                assert_eq!(spring, 0.0);
            }
            if ROLLING {
                // Forgotten: with EPSD, ½·k_r·θ_r² given back to the
                // rolling term (the other models hold no rolling spring).
                assert_eq!(roll, 0.0);
                let stiffness = step.params.rolling.stiffness * radius * radius;
                let forgotten = 0.0 + 0.5 * stiffness * old_roll * old_roll;
                let epsd = step.params.rolling.model == RollingModel::Epsd;
                let expected = if WORK && epsd { forgotten } else { 0.0 };
                assert_eq!(
                    totals.work.rolling.to_bits(),
                    expected.to_bits(),
                    "open wall contact {k}"
                );
            }
            continue;
        }
        let arm = radius - 0.5 * overlap;
        let r = step.resolve::<FRICTION, ROLLING, WORK>(Approach {
            touching: true,
            overlap,
            approach_rate: -(disc.vx * n[0] + disc.vy * n[1]),
            tangential_velocity: disc.vy * n[0] - disc.vx * n[1] - arm * disc.omega,
            spring: old,
            rolling_rate: disc.omega,
            rolling_radius: radius,
            rolling_inertia: wall_rolling_inertia(radius, &step.params.rolling.inertia),
            rolling_spring: old_roll,
        });
        let mut expected = [
            0.0 + (r.normal * n[0] - r.tangential * n[1]),
            0.0 + (r.normal * n[1] + r.tangential * n[0]),
            0.0 + -arm * r.tangential,
        ];
        if ROLLING {
            expected[2] += r.rolling_torque;
        }
        let got = [sum.0, sum.1, sum.2];
        assert_eq!(got.map(f64::to_bits), expected.map(f64::to_bits), "wall contact {k}");
        assert_eq!(spring.to_bits(), r.spring.to_bits(), "wall spring {k}");
        if ROLLING {
            assert_eq!(roll.to_bits(), r.rolling_spring.to_bits(), "wall rolling spring {k}");
        }
        if WORK {
            let damping = 0.0 + r.damping_power * step.dt;
            let friction = 0.0 + step.friction_energy(r.friction_work);
            let dashpot = 0.0 + r.tangential_damping_work;
            assert_eq!(
                totals.work.tangential_damping.to_bits(),
                dashpot.to_bits(),
                "wall dashpot work {k}"
            );
            assert_eq!(
                totals.work.normal_damping.to_bits(),
                damping.to_bits(),
                "wall damping work {k}"
            );
            assert_eq!(
                totals.work.friction.to_bits(),
                friction.to_bits(),
                "wall friction work {k}"
            );
            if ROLLING {
                let rolling = 0.0 + r.rolling_work;
                assert_eq!(
                    totals.work.rolling.to_bits(),
                    rolling.to_bits(),
                    "wall rolling work {k}"
                );
            }
        }
    }
}

fn every_mode<L: ElasticLaw>(step: &ContactStep<L>, seed: u64) {
    let sliding = pair_pass_agrees::<L, true, false, true>(step, seed);
    assert!(sliding > 10, "some pair contacts slide ({sliding})");
    pair_pass_agrees::<L, true, false, false>(step, seed);
    pair_pass_agrees::<L, false, false, true>(step, seed);
    pair_pass_agrees::<L, false, false, false>(step, seed);
    walls_agree::<L, true, false, true>(step, seed);
    walls_agree::<L, true, false, false>(step, seed);
    walls_agree::<L, false, false, false>(step, seed);
    // With rolling resistance (the step's own rolling constants, none
    // included: the torque is then zero, and must add nothing).
    pair_pass_agrees::<L, true, true, true>(step, seed);
    pair_pass_agrees::<L, false, true, false>(step, seed);
    walls_agree::<L, true, true, true>(step, seed);
    walls_agree::<L, false, true, false>(step, seed);
}

/// The share of touching lanes whose EPSD rolling spring ended at its cap
/// (|M_r| = μ_r·R_r·|F_n|), so that both branches are exercised.
fn capped_share<L: ElasticLaw>(step: &ContactStep<L>, seed: u64) -> f64 {
    let mut rng = Rng::new(seed);
    let (mut capped, mut touching) = (0, 0);
    for _ in 0..8 {
        let lanes = random_lanes(&mut rng);
        for k in 0..BATCH {
            let (a, _, _) = pair_approach(&lanes, k, &step.params.rolling.inertia);
            if !a.touching {
                continue;
            }
            let r = step.resolve::<true, true, false>(a);
            let cap = step.params.rolling.friction * a.rolling_radius * r.normal.abs();
            touching += 1;
            capped += usize::from((r.rolling_torque.abs() - cap).abs() <= 1e-12 * cap);
        }
    }
    capped as f64 / touching as f64
}

fn params() -> ContactParams {
    ContactParams {
        normal_damping: 0.5,
        friction: 0.5,
        tangential_stiffness: 5715.0,
        tangential_damping: 0.0,
        clamp_attractive: false,
        rolling: Default::default(),
    }
}

#[test]
fn pair_wall_and_lane_widths_give_the_same_bits_for_every_law() {
    let dt = Springs::Advance { dt: 2e-4 };
    every_mode(&ContactStep::new(Wca::new(1.0, 0.1), params(), dt), 1);
    every_mode(&ContactStep::new(Linear { stiffness: 5715.0 }, params(), dt), 2);
    every_mode(&ContactStep::new(Hertz { stiffness: 18072.0 }, params(), dt), 3);
    let mut clamped = params();
    clamped.clamp_attractive = true;
    every_mode(&ContactStep::new(Linear { stiffness: 5715.0 }, clamped, dt), 4);
    for (model, seed) in [(RollingModel::Constant, 6), (RollingModel::Epsd, 8)] {
        let mut rolling = params();
        rolling.rolling = RollingParams {
            model,
            friction: 0.1,
            stiffness: rolling::default_stiffness(5715.0, 0.1),
            damping: rolling::DEFAULT_DAMPING_RATIO,
            inertia: DiscInertia::new(MassShape::Sphere, 8.0),
        };
        every_mode(&ContactStep::new(Wca::new(1.0, 0.1), rolling, dt), seed);
        every_mode(&ContactStep::new(Linear { stiffness: 5715.0 }, rolling, dt), seed + 1);
        let capped = capped_share(&ContactStep::new(Linear { stiffness: 5715.0 }, rolling, dt), seed);
        if model == RollingModel::Epsd {
            assert!(
                capped > 0.05 && capped < 0.95,
                "{capped} of the EPSD springs at their cap"
            );
        }
    }
    every_mode(
        &ContactStep::new(Linear { stiffness: 5715.0 }, params(), Springs::Hold),
        5,
    );
    // A tangential dashpot (a quarter of critical for m = 0.9).
    let mut damped = params();
    damped.tangential_damping = 20.0;
    every_mode(&ContactStep::new(Wca::new(1.0, 0.1), damped, dt), 10);
    every_mode(&ContactStep::new(Linear { stiffness: 5715.0 }, damped, dt), 11);
}
