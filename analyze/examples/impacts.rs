//! Oblique impacts of a disc on the floor (Chung & Ooi 2011, tests 6–7 at
//! constant normal speed; the linear-spring–Coulomb model of MODEL.md §3):
//! the rebound tangential velocity, angular velocity and rebound angle of
//! the contact point against the angle of incidence, for the model
//! integrated on its own (`sim::run::impact`, 20 000 steps per contact; also
//! with the lever arm r instead of r − δ/2, as LAMMPS's walls take it), the
//! engine (100 steps per contact, and 25: the `linear` default of 50 per
//! period), the closed form of the sliding limit and, when given, LAMMPS
//! (`bench/impacts.sh` writes its CSV). Prints each code's largest
//! deviation from the model and draws three figures.
//!
//! ```text
//! cargo run --release -p analyze --example impacts -- [--lammps FILE.csv] [-o DIR]
//! ```
//!
//! The LAMMPS CSV has the columns angle (deg), v_t, ω, v_n after the contact.

use std::path::PathBuf;

use analyze::plot::{Series, line_chart};
use sim::model::contact::law::{Hertz, Law, Linear};
use sim::run::impact::{Impact, NormalImpact, Rebound};

/// Incidence angles of the sweep (deg).
const ANGLES: std::ops::RangeInclusive<u32> = 1..=89;

fn impact(angle_deg: f64) -> Impact {
    Impact {
        radius: 0.3,
        density: 8.0,
        stiffness: 5714.644,
        hertz: None,
        damping: 0.0,
        friction: 0.3,
        tangential: angle_deg.to_radians().tan(),
        spin: 0.0,
        normal: 1.0,
    }
}

fn lammps(path: &PathBuf) -> anyhow::Result<Vec<(f64, Rebound)>> {
    let text = std::fs::read_to_string(path).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    let mut rows = Vec::new();
    for (k, line) in text.lines().enumerate().skip(1).filter(|(_, l)| !l.trim().is_empty()) {
        let v: Vec<f64> = line
            .split(',')
            .map(|f| f.trim().parse())
            .collect::<Result<_, _>>()
            .map_err(|e| anyhow::anyhow!("{} line {}: {e}", path.display(), k + 1))?;
        anyhow::ensure!(
            v.len() == 4,
            "{} line {}: expected angle,v_t,omega,v_n",
            path.display(),
            k + 1
        );
        rows.push((
            v[0],
            Rebound {
                tangential: v[1],
                spin: v[2],
                normal: v[3],
            },
        ));
    }
    Ok(rows)
}

/// LAMMPS's normal impacts: ((case, law), duration, largest overlap, restitution).
fn lammps_normal(path: &PathBuf) -> anyhow::Result<Vec<((String, String), NormalImpact)>> {
    let text = std::fs::read_to_string(path).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    let mut rows = Vec::new();
    for (k, line) in text.lines().enumerate().skip(1).filter(|(_, l)| !l.trim().is_empty()) {
        let f: Vec<&str> = line.split(',').collect();
        let num = |i: usize| -> anyhow::Result<f64> {
            f.get(i).and_then(|v| v.trim().parse().ok()).ok_or_else(|| {
                anyhow::anyhow!(
                    "{} line {}: expected case,law,duration,largest_overlap,restitution",
                    path.display(),
                    k + 1
                )
            })
        };
        rows.push((
            (f[0].to_string(), f.get(1).unwrap_or(&"").to_string()),
            NormalImpact {
                duration: num(2)?,
                largest_overlap: num(3)?,
                restitution: num(4)?,
            },
        ));
    }
    Ok(rows)
}

/// Normal impacts at speed 1, undamped, 200 steps per contact, of a disc
/// (r = 0.3) on the floor and of equal (0.3, 0.3) and unequal (0.3, 0.2)
/// discs: duration, largest overlap and restitution of sim (and LAMMPS)
/// against the closed forms with the reduced mass m*: linear
/// t_c = π·√(m*/κ), δ_max = √(m*/κ); Hertz δ_max = (5m*/4k_h)^(2/5),
/// t_c = 2.9432·δ_max (Johnson 1985); e = 1.
fn normal_impacts(peer: Option<&[((String, String), NormalImpact)]>) {
    let base = Impact {
        friction: 0.0,
        ..impact(0.0)
    };
    let (r, rho, kappa) = (base.radius, base.density, base.stiffness);
    let kh = kappa / 0.1f64.sqrt();
    println!("normal impacts at speed 1, undamped, 200 steps per contact (relative errors against the closed form):");
    println!(
        "  {:<8} {:<7} {:<16} {:>12} {:>10} {:>10}",
        "case", "law", "quantity", "closed form", "sim", "LAMMPS"
    );
    for (case, r2) in [("floor", None), ("equal", Some(r)), ("unequal", Some(0.2))] {
        let m1 = sim::model::grains::disc_mass(r, rho);
        let m = r2.map_or(m1, |r2| {
            let m2 = sim::model::grains::disc_mass(r2, rho);
            m1 * m2 / (m1 + m2)
        });
        let laws = [
            (
                "linear",
                Law::Linear(Linear { stiffness: kappa }),
                (m / kappa).sqrt(),
                std::f64::consts::PI * (m / kappa).sqrt(),
            ),
            (
                "hertz",
                Law::Hertz(Hertz { stiffness: kh }),
                (5.0 * m / (4.0 * kh)).powf(0.4),
                2.9432 * (5.0 * m / (4.0 * kh)).powf(0.4),
            ),
        ];
        for (name, law, delta_max, tc) in laws {
            let dt = tc / 200.0;
            let sim = match r2 {
                None => base.simulated_normal(law, dt),
                Some(r2) => sim::run::impact::pair_impact(law, (r, r2), rho, 1.0, dt),
            };
            let lammps = peer.and_then(|rows| rows.iter().find(|((c, l), _)| c == case && l == name).map(|r| r.1));
            type Row = (&'static str, f64, fn(&NormalImpact) -> f64);
            let rows: [Row; 3] = [
                ("duration", tc, |n| n.duration),
                ("largest overlap", delta_max, |n| n.largest_overlap),
                ("restitution", 1.0, |n| n.restitution),
            ];
            for (quantity, expected, of) in rows {
                let err = |n: &NormalImpact| format!("{:+.2e}", of(n) / expected - 1.0);
                println!(
                    "  {case:<8} {name:<7} {quantity:<16} {expected:>12.6} {:>10} {:>10}",
                    err(&sim),
                    lammps.as_ref().map_or("–".into(), err)
                );
            }
        }
    }
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|k| args.get(k + 1))
            .map(PathBuf::from)
    };
    let out = value("-o").unwrap_or_else(|| PathBuf::from("docs/verification"));
    let peer = value("--lammps").map(|p| lammps(&p)).transpose()?;
    let peer_normal = value("--lammps-normal").map(|p| lammps_normal(&p)).transpose()?;
    normal_impacts(peer_normal.as_deref());

    // (name, [(angle, rebound)]) per code.
    let sweep = |f: &dyn Fn(&Impact) -> Rebound| -> Vec<(f64, Rebound)> {
        ANGLES.map(|a| (a as f64, f(&impact(a as f64)))).collect()
    };
    let model = sweep(&|i| i.model(20_000.0));
    let surface_arm = sweep(&|i| i.model_with_surface_arm(20_000.0));
    let mut codes: Vec<(String, Vec<(f64, Rebound)>)> = vec![
        ("sim, 100 steps per contact".into(), sweep(&|i| i.simulated(100.0))),
        (
            "sim, 25 steps per contact (linear default)".into(),
            sweep(&|i| i.simulated(25.0)),
        ),
    ];
    if let Some(rows) = peer {
        codes.push(("LAMMPS, 100 steps per contact".into(), rows));
    }
    let limit: Vec<(f64, Rebound)> = ANGLES
        .map(|a| (a as f64, impact(a as f64)))
        .filter(|(_, i)| i.slides_throughout())
        .map(|(a, i)| (a, i.sliding_limit()))
        .collect();

    let r = 0.3;
    // Each quantity of a rebound at an angle of incidence (deg), v_n0 = 1.
    type Quantity = (&'static str, &'static str, fn(f64, &Rebound) -> f64);
    let quantities: [Quantity; 3] = [
        ("tangential", "tangential restitution v_t / v_t0 (centre)", |a, b| {
            b.tangential / a.to_radians().tan()
        }),
        ("spin", "rebound angular velocity r·ω / v_n0", |_, b| b.spin * 0.3),
        ("angle", "rebound angle of the contact point (deg)", |_, b| b.angle(0.3)),
    ];
    println!("largest deviation from the model (the model integrated on its own, 20 000 steps per contact):");
    for (name, label, of) in quantities {
        let curve = |rows: &[(f64, Rebound)]| rows.iter().map(|(a, b)| (*a, of(*a, b))).collect::<Vec<_>>();
        let mut series = vec![Series {
            name: "model (MODEL.md §3, integrated on its own)".into(),
            points: curve(&model),
        }];
        for (code, rows) in &codes {
            // Largest |code − reference| over the angles both hold.
            let worst = |reference: &[(f64, Rebound)]| {
                rows.iter()
                    .filter_map(|(a, b)| {
                        let m = reference.iter().find(|(am, _)| (am - a).abs() < 1e-9)?;
                        Some((of(*a, b) - of(*a, &m.1)).abs())
                    })
                    .fold(0.0f64, f64::max)
            };
            let (worst, worst_surface) = (worst(&model), worst(&surface_arm));
            println!("  {name:<10} {code:<45} {worst:.4}   (from the model with lever arm r: {worst_surface:.4})");
            series.push(Series {
                name: code.clone(),
                points: curve(rows),
            });
        }
        series.push(Series {
            name: "model with lever arm r (contact point on the surface)".into(),
            points: curve(&surface_arm),
        });
        series.push(Series {
            name: "sliding limit (closed form)".into(),
            points: curve(&limit),
        });
        for ext in ["png", "svg"] {
            let path = out.join(format!("oblique-{name}.{ext}"));
            line_chart(
                &path,
                &format!("Oblique impact on the floor, μ = 0.3, r = {r}, v_n0 = 1, undamped"),
                "angle of incidence atan(v_t0 / v_n0) (deg)",
                label,
                &series,
            )?;
        }
        println!("wrote {}", out.join(format!("oblique-{name}.png")).display());
    }
    Ok(())
}
