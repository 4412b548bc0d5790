//! The energy budget of a recording: kinetic, potential and dissipated
//! energy against time, and how well kinetic + potential + dissipated stays
//! at its initial value.

use schemas::{Observables, ReadError, Recording};

use crate::plot::Series;
use crate::table::{Cell, Table};

/// The budget's closure: largest |E(t) + W(t) − E(0)| over the frames, and
/// that relative to the energy dissipated by the end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Closure {
    pub worst: f64,
    pub dissipated: f64,
    pub relative: f64,
}

pub fn closure(observables: &[Observables]) -> Closure {
    let Some(first) = observables.first() else {
        return Closure {
            worst: f64::NAN,
            dissipated: f64::NAN,
            relative: f64::NAN,
        };
    };
    let e0 = first.budget();
    let worst = observables.iter().map(|o| (o.budget() - e0).abs()).fold(0.0, f64::max);
    let dissipated = observables.last().map_or(0.0, |o| o.dissipated() - first.dissipated());
    Closure {
        worst,
        dissipated,
        relative: worst / dissipated.abs().max(f64::MIN_POSITIVE),
    }
}

/// Every frame's energies as a table (energy unit M L2 T-2).
pub fn table(rec: &Recording) -> Result<(Table, Closure), ReadError> {
    let obs = rec.observables()?;
    let e = "M L2 T-2";
    let mut t = Table::new(&[
        ("time", "T"),
        ("phase", ""),
        ("kinetic_translation", e),
        ("kinetic_rotation", e),
        ("potential_gravity", e),
        ("potential_elastic", e),
        ("dissipated_normal_damping", e),
        ("dissipated_friction", e),
        ("dissipated_drag", e),
        ("dissipated_wall_removal", e),
        ("dissipated_rolling", e),
        ("dissipated_tangential_damping", e),
        ("dissipated_sleep", e),
        ("budget_error", e),
    ]);
    let e0 = obs.first().map_or(0.0, |o| o.budget());
    for (k, o) in obs.iter().enumerate() {
        let mut row = vec![Cell::Number(rec.times[k]), Cell::Integer(rec.phases[k] as i64)];
        row.extend(o.energies().iter().map(|&v| Cell::Number(v)));
        row.push(Cell::Number(o.budget() - e0));
        t.rows.push(row);
    }
    Ok((t, closure(&obs)))
}

/// Curves for the energy figure: kinetic, potential (shifted to 0 at the
/// first frame), dissipated, and their sum minus the initial energy.
pub fn curves(rec: &Recording) -> Result<Vec<Series>, ReadError> {
    let obs = rec.observables()?;
    let t = &rec.times;
    let p0 = obs.first().map_or(0.0, |o| o.potential_gravity + o.potential_elastic);
    let e0 = obs.first().map_or(0.0, |o| o.budget());
    let series = |name: &str, f: &dyn Fn(&Observables) -> f64| Series {
        name: name.to_string(),
        points: t.iter().zip(&obs).map(|(&t, o)| (t, f(o))).collect(),
    };
    Ok(vec![
        series("kinetic", &|o| o.kinetic_translation + o.kinetic_rotation),
        series("potential − initial", &|o| {
            o.potential_gravity + o.potential_elastic - p0
        }),
        series("dissipated", &|o| o.dissipated()),
        series("budget error", &|o| o.budget() - e0),
    ])
}
