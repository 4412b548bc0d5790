//! The grains' numbering inside the engine. Grains are renumbered by
//! position ([`spatial_order`]) so that neighbours get nearby numbers: the
//! pair pass then reads nearby memory, and the threads' shares (contiguous
//! ranges of numbers) meet along one short line instead of across several
//! rows. Everything a run records or reports is in the scene's numbering
//! (the grains' ids), so the renumbering never shows outside the engine.

use crate::model::grains::RenumberScratch;
use crate::model::walls::MAX_WALLS;

/// The id (the scene's number) of each grain and disc, by internal number,
/// and when to renumber.
#[derive(Clone, Debug)]
pub struct Numbering {
    /// `grain_id[k]`: the id of internal grain k.
    pub grain_id: Vec<u32>,
    /// `disc_id[k]`: the id of internal disc k.
    pub disc_id: Vec<u32>,
    /// Renumber after every this many steps (0: only when asked).
    pub every: u64,
    /// The step count at the last renumbering.
    pub steps_at_last: u64,
    pub(crate) buffers: Buffers,
}

/// Scratch of a renumbering, kept so that it allocates nothing once warm.
#[derive(Clone, Debug, Default)]
pub(crate) struct Buffers {
    pub keys: OrderKeys,
    pub grain_order: Vec<u32>,
    pub disc_order: Vec<u32>,
    pub inverse: Vec<u32>,
    pub ids: Vec<u32>,
    pub walls: Vec<[f64; MAX_WALLS]>,
    pub arrays: RenumberScratch,
}

impl Numbering {
    pub fn identity(grains: usize, discs: usize) -> Self {
        Numbering {
            grain_id: (0..grains as u32).collect(),
            disc_id: (0..discs as u32).collect(),
            every: 0,
            steps_at_last: 0,
            buffers: Buffers::default(),
        }
    }
}

/// Scratch of [`spatial_order`]: (cell and id, internal number) per grain.
pub type OrderKeys = Vec<(u64, u32)>;

/// The order of grains at (`x`, `y`) with ids `id` by cell of side `cell`:
/// rows of cells from the bottom up, each from left to right, when the
/// grains span at least as high as wide; columns of cells from left to
/// right, each from the bottom up, otherwise; grains of one cell by id. The
/// order depends on positions and ids only (not on the current numbering),
/// so runs that reach one state by different paths renumber alike.
/// `order[k]` is the internal number of the grain to become grain k.
pub fn spatial_order(x: &[f64], y: &[f64], id: &[u32], cell: f64, keys: &mut OrderKeys, order: &mut Vec<u32>) {
    let (mut x_min, mut x_max, mut y_min, mut y_max) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (&xi, &yi) in x.iter().zip(y) {
        if xi.is_finite() && yi.is_finite() {
            x_min = x_min.min(xi);
            x_max = x_max.max(xi);
            y_min = y_min.min(yi);
            y_max = y_max.max(yi);
        }
    }
    if x_min > x_max {
        (x_min, x_max, y_min, y_max) = (0.0, 0.0, 0.0, 0.0);
    }
    let rows = y_max - y_min >= x_max - x_min;
    // At most 2^16 cells along each axis (far-flung grains share the last),
    // so that the cell's number fits the key's high 32 bits.
    const LAST_CELL: f64 = 65535.0;
    let inv = 1.0 / cell;
    let minor_span = if rows { x_max - x_min } else { y_max - y_min };
    let minor_cells = ((minor_span * inv).min(LAST_CELL) as u64) + 1;
    let cell_of = |along: f64, lo: f64| -> u64 {
        let c = (along - lo) * inv;
        // NaN and negative map to 0, huge values saturate.
        if c > 0.0 { c.min(LAST_CELL) as u64 } else { 0 }
    };
    keys.clear();
    for (k, ((&xi, &yi), &idk)) in x.iter().zip(y).zip(id).enumerate() {
        let (cx, cy) = (cell_of(xi, x_min), cell_of(yi, y_min));
        let (major, minor) = if rows {
            (cy, cx.min(minor_cells - 1))
        } else {
            (cx, cy.min(minor_cells - 1))
        };
        keys.push((((major * minor_cells + minor) << 32) | u64::from(idk), k as u32));
    }
    keys.sort_unstable_by_key(|&(key, _)| key);
    order.clear();
    order.extend(keys.iter().map(|&(_, k)| k));
}

/// Values by internal number put in id order: `out[id[k]] = internal[k]`.
pub fn by_id<T: Copy + Default>(id: &[u32], internal: &[T], out: &mut Vec<T>) {
    out.clear();
    out.resize(internal.len(), T::default());
    for (&i, &v) in id.iter().zip(internal) {
        out[i as usize] = v;
    }
}

/// Two columns by internal number interleaved in id order:
/// `out[2·id[k]] = a[k]`, `out[2·id[k] + 1] = b[k]`.
pub fn interleaved_by_id(id: &[u32], a: &[f64], b: &[f64], out: &mut Vec<f64>) {
    out.clear();
    out.resize(2 * a.len(), 0.0);
    for ((&i, &x), &y) in id.iter().zip(a).zip(b) {
        out[2 * i as usize] = x;
        out[2 * i as usize + 1] = y;
    }
}

/// `inverse[order[k]] = k`.
pub fn invert(order: &[u32], inverse: &mut Vec<u32>) {
    inverse.clear();
    inverse.resize(order.len(), 0);
    for (k, &o) in order.iter().enumerate() {
        inverse[o as usize] = k as u32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tall_pile_is_ordered_by_rows_and_a_wide_one_by_columns() {
        // Four grains on a 2 × 2 grid of unit cells, numbered 3, 2, 1, 0.
        let (x, y) = (vec![1.5, 0.5, 1.5, 0.5], vec![1.5, 1.5, 0.5, 0.5]);
        let id = vec![3, 2, 1, 0];
        let (mut keys, mut order) = (Vec::new(), Vec::new());
        spatial_order(&x, &y, &id, 1.0, &mut keys, &mut order);
        // Square: rows, bottom row first, left to right.
        assert_eq!(order, vec![3, 2, 1, 0]);
        // Wider than tall: columns, left column first, bottom up.
        let (x, y) = (vec![3.0, 0.5, 3.0, 0.5], vec![1.5, 1.5, 0.5, 0.5]);
        spatial_order(&x, &y, &id, 1.0, &mut keys, &mut order);
        assert_eq!(order, vec![3, 1, 2, 0]);
        // Grains of one cell go by id, whatever their internal numbers.
        let (x, y) = (vec![0.2, 0.4, 0.6], vec![0.5; 3]);
        spatial_order(&x, &y, &[7, 5, 6], 10.0, &mut keys, &mut order);
        assert_eq!(order, vec![1, 2, 0]);
        let mut inverse = Vec::new();
        invert(&order, &mut inverse);
        assert_eq!(inverse, vec![2, 0, 1]);
        // A grain flung far off comes last: its cell's number must not
        // overflow the key's high bits (here row 411 848 of 20 857 cells
        // would be 0 modulo 2^32 and sort first).
        let (x, y) = (vec![20856.5, 0.5, 1.5], vec![411848.5, 0.5, 0.5]);
        spatial_order(&x, &y, &[0, 1, 2], 1.0, &mut keys, &mut order);
        assert_eq!(order, vec![1, 2, 0]);
    }
}
