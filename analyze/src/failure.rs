//! The failure surface between the static zone and the flowing layer.
//! Grains are classified by [`crate::motion`]; on each side the boundary of
//! the static zone is, on rows of height `row` (L) by disc centre, the
//! outermost static disc edge |x| + r (and that disc's height y). A straight
//! line x = x_floor + s·y fitted to those points by least squares is the
//! failure plane; its angle from the floor is atan2(1, −s) (90° vertical,
//! below 90° when the static zone widens downward).

use schemas::Recording;

use crate::motion::{self, RunScale, Thresholds};
use crate::table::{Cell, Table};

/// The fitted failure plane of one side, in distances from x = 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Plane {
    /// Boundary points (|x| + r of the outermost static disc, its y), one per row.
    pub points: Vec<(f64, f64)>,
    /// Where the plane meets the floor, |x| at y = 0 (L).
    pub x_floor: f64,
    /// dx/dy of the plane.
    pub slope: f64,
    /// Angle from the floor (degrees).
    pub angle: f64,
    /// Root-mean-square distance along x of the points from the line (L).
    pub rms: f64,
}

/// The static zone of one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct StaticZone {
    pub frame: usize,
    pub time: f64,
    /// Per grain: static (true) or flowing.
    pub is_static: Vec<bool>,
    /// Σ π r² over the discs of static grains (L²).
    pub static_area: f64,
    /// Left and right planes; None where fewer than [`MIN_ROWS`] rows hold
    /// static discs of distinct grains.
    pub left: Option<Plane>,
    pub right: Option<Plane>,
}

impl StaticZone {
    pub fn static_grains(&self) -> usize {
        self.is_static.iter().filter(|&&s| s).count()
    }
}

/// Least squares x = c + s·y over `points` (x, y); None for fewer than
/// 3 points or a single row height.
pub fn fit_plane(points: Vec<(f64, f64)>) -> Option<Plane> {
    let n = points.len() as f64;
    if points.len() < 3 {
        return None;
    }
    let (xm, ym) = (
        points.iter().map(|p| p.0).sum::<f64>() / n,
        points.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let syy: f64 = points.iter().map(|p| (p.1 - ym).powi(2)).sum();
    if syy <= 0.0 {
        return None;
    }
    let slope = points.iter().map(|p| (p.0 - xm) * (p.1 - ym)).sum::<f64>() / syy;
    let x_floor = xm - slope * ym;
    let rms = (points
        .iter()
        .map(|p| (p.0 - x_floor - slope * p.1).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    Some(Plane {
        points,
        x_floor,
        slope,
        angle: 1.0f64.atan2(-slope).to_degrees(),
        rms,
    })
}

/// The boundary points of the static discs on one side (`sign` +1 right,
/// −1 left): per row of height `row`, the largest sign·x + r, its y and the
/// disc it comes from.
pub fn boundary_discs(
    x: &[f64],
    y: &[f64],
    r: &[f64],
    is_static: &[bool],
    sign: f64,
    row: f64,
) -> Vec<(f64, f64, usize)> {
    let mut rows: Vec<Option<(f64, f64, usize)>> = Vec::new();
    for i in 0..x.len() {
        let d = sign * x[i];
        if !is_static[i] || d < 0.0 || y[i] < 0.0 {
            continue;
        }
        let j = (y[i] / row) as usize;
        if rows.len() <= j {
            rows.resize(j + 1, None);
        }
        let edge = d + r[i];
        if rows[j].is_none_or(|(e, _, _)| edge > e) {
            rows[j] = Some((edge, y[i], i));
        }
    }
    rows.into_iter().flatten().collect()
}

/// Rows of static discs a side needs for its failure plane, each row's
/// boundary disc from a different grain: a line through the edges of a
/// static zone a few grains high (tall columns leave little of one), or
/// through the discs of a few static rods standing on end, gives an angle
/// that says nothing.
pub const MIN_ROWS: usize = 5;

/// The boundary points of one side, or None when they come from fewer than
/// [`MIN_ROWS`] distinct grains (`grain` maps discs to grains).
pub fn plane_points(points: Vec<(f64, f64, usize)>, grain: &[u32]) -> Option<Vec<(f64, f64)>> {
    let mut grains: Vec<u32> = points.iter().map(|p| grain[p.2]).collect();
    grains.sort_unstable();
    grains.dedup();
    (grains.len() >= MIN_ROWS).then(|| points.into_iter().map(|(edge, y, _)| (edge, y)).collect())
}

/// The static zone of frame `k`.
pub fn static_zone(rec: &Recording, k: usize, scale: RunScale, th: Thresholds, row: f64) -> anyhow::Result<StaticZone> {
    let grains = motion::classify(rec, k, scale, th)?;
    let st = &rec.statics;
    let disc_static: Vec<bool> = st.grain.iter().map(|&g| grains[g as usize]).collect();
    let p = rec.disc_values("position", k)?;
    let x: Vec<f64> = p.iter().step_by(2).copied().collect();
    let y: Vec<f64> = p.iter().skip(1).step_by(2).copied().collect();
    let static_area = st
        .radius
        .iter()
        .zip(&disc_static)
        .filter(|(_, s)| **s)
        .map(|(r, _)| std::f64::consts::PI * r * r)
        .sum();
    let plane = |sign| {
        let points = boundary_discs(&x, &y, &st.radius, &disc_static, sign, row);
        plane_points(points, &st.grain).and_then(fit_plane)
    };
    Ok(StaticZone {
        frame: k,
        time: rec.times[k],
        is_static: grains,
        static_area,
        left: plane(-1.0),
        right: plane(1.0),
    })
}

/// The columns of two fitted planes in a table: angle, floor point and rms, left and right.
pub const PLANE_COLUMNS: [(&str, &str); 6] = [
    ("angle_left", "deg"),
    ("angle_right", "deg"),
    ("x_floor_left", "L"),
    ("x_floor_right", "L"),
    ("rms_left", "L"),
    ("rms_right", "L"),
];

/// The cells of [`PLANE_COLUMNS`] (NaN for a side without a plane).
pub fn plane_cells(left: &Option<Plane>, right: &Option<Plane>) -> [Cell; 6] {
    let num = |p: &Option<Plane>, f: fn(&Plane) -> f64| Cell::Number(p.as_ref().map_or(f64::NAN, f));
    [
        num(left, |p| p.angle),
        num(right, |p| p.angle),
        num(left, |p| p.x_floor),
        num(right, |p| p.x_floor),
        num(left, |p| p.rms),
        num(right, |p| p.rms),
    ]
}

pub fn table(zones: &[StaticZone]) -> Table {
    let mut columns = vec![
        ("frame", ""),
        ("time", "T"),
        ("static_grains", ""),
        ("static_fraction", ""),
        ("static_area", "L2"),
    ];
    columns.extend(PLANE_COLUMNS);
    let mut t = Table::new(&columns);
    for z in zones {
        t.rows.push(vec![
            Cell::Integer(z.frame as i64),
            Cell::Number(z.time),
            Cell::Integer(z.static_grains() as i64),
            Cell::Number(z.static_grains() as f64 / z.is_static.len().max(1) as f64),
            Cell::Number(z.static_area),
        ]);
        t.rows
            .last_mut()
            .expect("just pushed")
            .extend(plane_cells(&z.left, &z.right));
    }
    t
}

/// The fitted planes as line segments in (x, y), from the floor to the
/// highest boundary point, for drawing.
pub fn plane_segments(z: &StaticZone) -> Vec<crate::snapshot::Polyline> {
    [(-1.0, &z.left), (1.0, &z.right)]
        .into_iter()
        .filter_map(|(sign, p)| {
            let p = p.as_ref()?;
            let top = p.points.iter().map(|q| q.1).fold(0.0, f64::max);
            Some(vec![(sign * p.x_floor, 0.0), (sign * (p.x_floor + p.slope * top), top)])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_is_fitted_exactly() {
        let pts: Vec<(f64, f64)> = (0..10).map(|j| (5.0 - 0.8 * j as f64, j as f64)).collect();
        let p = fit_plane(pts).unwrap();
        assert!((p.slope + 0.8).abs() < 1e-12 && (p.x_floor - 5.0).abs() < 1e-12);
        assert!((p.angle - (1.0f64 / 0.8).atan().to_degrees()).abs() < 1e-9);
        assert!(p.rms < 1e-12);
        assert!(fit_plane(vec![(1.0, 0.0), (2.0, 0.0), (3.0, 0.0)]).is_none());
    }

    /// A static rod standing on end fills a boundary row per disc, but is
    /// one grain: its rows do not make a plane. Rows from as many grains as
    /// [`MIN_ROWS`] do; one grain fewer does not.
    #[test]
    fn boundary_rows_of_one_grain_make_no_plane() {
        let n = MIN_ROWS + 2;
        // Discs stacked one per row (row height 1), x = 1 … n, all static.
        let x: Vec<f64> = (0..n).map(|k| 1.0 + k as f64).collect();
        let y: Vec<f64> = (0..n).map(|k| k as f64 + 0.5).collect();
        let (r, is_static) = (vec![0.5; n], vec![true; n]);
        let points = boundary_discs(&x, &y, &r, &is_static, 1.0, 1.0);
        assert_eq!(points.len(), n);
        assert!(plane_points(points.clone(), &vec![0; n]).is_none(), "one rod");
        let grains: Vec<u32> = (0..n as u32).map(|k| k.min(MIN_ROWS as u32 - 2)).collect();
        assert!(
            plane_points(points.clone(), &grains).is_none(),
            "{} grains",
            MIN_ROWS - 1
        );
        let grains: Vec<u32> = (0..n as u32).map(|k| k.min(MIN_ROWS as u32 - 1)).collect();
        let kept = plane_points(points, &grains).expect("as many grains as MIN_ROWS");
        assert_eq!(kept, x.iter().zip(&y).map(|(x, y)| (x + 0.5, *y)).collect::<Vec<_>>());
    }
}
