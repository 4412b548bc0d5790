//! Random non-overlapping placement of grains between the side walls
//! (MODEL.md §5.1): random sequential insertion, each grain at a uniform
//! random position (and, for rods, a uniform random orientation) inside the
//! region −R0 < x < R0, 0 < y < H_place, retried until it overlaps no grain
//! placed before. H_place is chosen for a target area fraction and grows
//! when the region is too crowded to take the next grain.

use std::f64::consts::PI;

use crate::model::grains::{Body, GrainSpec, MassShape};
use crate::model::rng::Rng;

/// Attempts per grain before the region is made taller.
const ATTEMPTS: usize = 2000;

/// Most grid columns across the region (bounds the grid's memory when the
/// discs are tiny against R0).
const MAX_COLUMNS: usize = 4096;

/// The placed grains and the height of the region they were placed in.
#[derive(Clone, Debug)]
pub struct Placement {
    pub grains: Vec<GrainSpec>,
    pub region_height: f64,
}

/// Places grains of the given disc radii (one list per grain) between
/// x = ±half_width above y = 0, at area fraction `fraction` of the region.
/// Grains are returned ordered by height (rows of one diameter), then x, so
/// that neighbours in space are near in memory.
/// `matter` is ρ and the mass shape, which place a rod's centre of mass.
pub fn place(
    rng: &mut Rng,
    radii: &[Vec<f64>],
    half_width: f64,
    fraction: f64,
    (density, shape): (f64, MassShape),
) -> Placement {
    let area: f64 = radii.iter().flatten().map(|r| PI * r * r).sum();
    let r_max = radii.iter().flatten().copied().fold(0.0, f64::max);
    let mut height = (area / (2.0 * half_width * fraction)).max(2.0 * r_max);
    // Cells at least one largest diameter wide (the overlap test looks one
    // cell around), and at most MAX_COLUMNS across however small the discs.
    let cell = (2.0 * r_max).max(2.0 * half_width / MAX_COLUMNS as f64);
    let nx = ((2.0 * half_width) / cell) as usize + 1;
    let mut grid = Grid::new(nx, cell, -half_width);
    let mut specs = Vec::with_capacity(radii.len());
    // Placed disc centres and radii, indexed by the grid.
    let mut placed: Vec<(f64, f64, f64)> = Vec::new();
    let mut candidate: Vec<(f64, f64, f64)> = Vec::new();
    for grain_radii in radii {
        let body = Body::shaped(grain_radii, density, shape);
        let rod = grain_radii.len() > 1;
        loop {
            let mut ok = false;
            for _ in 0..ATTEMPTS {
                let theta = if rod { rng.range(0.0, PI) } else { 0.0 };
                let (s, c) = theta.sin_cos();
                // Extent of the grain about its centre of mass along x and y.
                let ext_x = body
                    .offsets
                    .iter()
                    .zip(grain_radii)
                    .map(|(b, r)| (b * c).abs() + r)
                    .fold(0.0, f64::max);
                let ext_y = body
                    .offsets
                    .iter()
                    .zip(grain_radii)
                    .map(|(b, r)| (b * s).abs() + r)
                    .fold(0.0, f64::max);
                if 2.0 * ext_x >= 2.0 * half_width || 2.0 * ext_y >= height {
                    continue;
                }
                let x = rng.range(-half_width + ext_x, half_width - ext_x);
                let y = rng.range(ext_y, height - ext_y);
                candidate.clear();
                candidate.extend(
                    body.offsets
                        .iter()
                        .zip(grain_radii)
                        .map(|(b, &r)| (x + b * c, y + b * s, r)),
                );
                if candidate.iter().all(|&(cx, cy, cr)| grid.free(&placed, cx, cy, cr)) {
                    for &disc in &candidate {
                        grid.insert(placed.len(), disc.0, disc.1);
                        placed.push(disc);
                    }
                    specs.push(GrainSpec {
                        x,
                        y,
                        theta,
                        vx: 0.0,
                        vy: 0.0,
                        omega: 0.0,
                        radii: grain_radii.clone(),
                    });
                    ok = true;
                    break;
                }
            }
            if ok {
                break;
            }
            height *= 1.05;
        }
    }
    let row = 2.0 * r_max;
    specs.sort_by(|a, b| {
        let (ra, rb) = ((a.y / row) as i64, (b.y / row) as i64);
        ra.cmp(&rb).then(a.x.total_cmp(&b.x))
    });
    Placement {
        grains: specs,
        region_height: height,
    }
}

/// Uniform grid over placed discs for overlap tests (rows grow on demand).
struct Grid {
    nx: usize,
    cell: f64,
    x0: f64,
    rows: Vec<Vec<Vec<usize>>>,
}

impl Grid {
    fn new(nx: usize, cell: f64, x0: f64) -> Self {
        Grid {
            nx,
            cell,
            x0,
            rows: Vec::new(),
        }
    }
    fn index(&self, x: f64, y: f64) -> (usize, usize) {
        let cx = (((x - self.x0) / self.cell).max(0.0) as usize).min(self.nx - 1);
        (cx, (y / self.cell).max(0.0) as usize)
    }
    fn insert(&mut self, k: usize, x: f64, y: f64) {
        let (cx, cy) = self.index(x, y);
        while self.rows.len() <= cy {
            self.rows.push(vec![Vec::new(); self.nx]);
        }
        self.rows[cy][cx].push(k);
    }
    fn free(&self, placed: &[(f64, f64, f64)], x: f64, y: f64, r: f64) -> bool {
        let (cx, cy) = self.index(x, y);
        for row in self.rows.iter().take(cy + 2).skip(cy.saturating_sub(1)) {
            for cell in row.iter().take(cx + 2).skip(cx.saturating_sub(1)) {
                for &k in cell {
                    let (px, py, pr) = placed[k];
                    let reach = pr + r;
                    if (px - x) * (px - x) + (py - y) * (py - y) < reach * reach {
                        return false;
                    }
                }
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Discs a billion times smaller than the region (found by fuzzing: the
    /// placement grid once tried to allocate exabytes) are placed as usual.
    #[test]
    fn tiny_discs_in_a_wide_region_are_placed() {
        let mut rng = Rng::new(2);
        let radii = vec![vec![1e-9]; 20];
        let p = place(&mut rng, &radii, 2.0, 0.4, (8.0, MassShape::Sphere));
        assert_eq!(p.grains.len(), 20);
        assert!(p.grains.iter().all(|g| g.x.abs() < 2.0 && g.y > 0.0));
    }

    #[test]
    fn placed_rods_overlap_nothing_and_stay_inside() {
        let mut rng = Rng::new(5);
        let radii: Vec<Vec<f64>> = (0..300)
            .map(|_| (0..5).map(|_| rng.truncated_normal(0.6, 0.1, 0.5, 0.7) / 2.0).collect())
            .collect();
        let p = place(&mut rng, &radii, 6.0, 0.25, (8.0, MassShape::Sphere));
        assert_eq!(p.grains.len(), 300);
        let mut discs = Vec::new();
        for (g, s) in p.grains.iter().enumerate() {
            let body = Body::new(&s.radii, 8.0);
            let (sn, cs) = s.theta.sin_cos();
            for (b, r) in body.offsets.iter().zip(&s.radii) {
                let (x, y) = (s.x + b * cs, s.y + b * sn);
                assert!(x - r >= -6.0 && x + r <= 6.0 && y - r >= 0.0 && y + r <= p.region_height);
                discs.push((g, x, y, *r));
            }
        }
        for a in 0..discs.len() {
            for b in a + 1..discs.len() {
                let (ga, xa, ya, ra) = discs[a];
                let (gb, xb, yb, rb) = discs[b];
                if ga != gb {
                    assert!((xa - xb).hypot(ya - yb) >= ra + rb, "discs {a} and {b} overlap");
                }
            }
        }
    }
}
