//! The step's failure check and, when it fails, the diagnosis: which grains
//! are not finite, which are fastest, which contact is deepest
//! (`crate::model::failure` says what a failure reports).

use super::*;

impl World {
    pub(super) fn check(&self, totals: GrainTotals) -> Result<(), NumericalFailure> {
        // The grains named by their ids.
        let fail = |kind, grains: Vec<u32>| NumericalFailure {
            step: self.steps,
            time: self.time,
            dt: self.settings.dt,
            kind,
            grains: grains.iter().map(|&k| self.numbering.grain_id[k as usize]).collect(),
        };
        let ke = totals.kinetic_translation + totals.kinetic_rotation;
        if !ke.is_finite() {
            return Err(fail(FailureKind::NonFinite, self.non_finite_grains()));
        }
        if totals.check.exceeded {
            let (overlap, limit, with, grains) = self.worst_overlap();
            return Err(fail(FailureKind::Overlap { overlap, limit, with }, grains));
        }
        if ke > self.energy_bound {
            return Err(fail(
                FailureKind::EnergyBlowUp {
                    kinetic: ke,
                    bound: self.energy_bound,
                },
                self.fastest_grains(8),
            ));
        }
        Ok(())
    }

    pub(super) fn non_finite_grains(&self) -> Vec<u32> {
        let g = &self.grains;
        (0..g.len())
            .filter(|&i| {
                ![
                    g.x[i],
                    g.y[i],
                    g.theta[i],
                    g.vx[i],
                    g.vy[i],
                    g.omega[i],
                    g.fx[i],
                    g.fy[i],
                    g.torque[i],
                ]
                .iter()
                .all(|v| v.is_finite())
            })
            .map(|i| i as u32)
            .collect()
    }

    pub(super) fn fastest_grains(&self, count: usize) -> Vec<u32> {
        let g = &self.grains;
        let mut idx: Vec<u32> = (0..g.len() as u32).collect();
        let speed = |i: u32| {
            let i = i as usize;
            g.vx[i].hypot(g.vy[i]) + g.omega[i].abs() * g.reach[i]
        };
        idx.sort_by(|a, b| speed(*b).total_cmp(&speed(*a)));
        idx.truncate(count);
        idx
    }

    /// The deepest overlap relative to its limit: (δ, limit, description
    /// naming the discs by id, grains by internal number).
    pub(super) fn worst_overlap(&self) -> (f64, f64, String, Vec<u32>) {
        let id = &self.numbering.disc_id;
        let law = self.settings.law;
        let (x, y) = self.disc_positions();
        let r = &self.discs.radius;
        let grain = &self.discs.grain;
        let mut best = (0.0, 0.0, 0.0, String::new(), Vec::new());
        for p in &self.list.pairs {
            let (i, j) = (p[0] as usize, p[1] as usize);
            let overlap = r[i] + r[j] - centre_distance(x, y, i, j);
            let limit = law.overlap_limit(r[i], r[j]);
            if overlap / limit > best.0 {
                best = (
                    overlap / limit,
                    overlap,
                    limit,
                    format!("discs {} and {}", id[i], id[j]),
                    vec![grain[i], grain[j]],
                );
            }
        }
        for w in self.walls.iter().filter(|w| w.active) {
            for i in 0..r.len() {
                let overlap = w.overlap(x[i], y[i], r[i]);
                let limit = law.overlap_limit(r[i], r[i]);
                if overlap / limit > best.0 {
                    best = (
                        overlap / limit,
                        overlap,
                        limit,
                        format!("disc {} and the {}", id[i], w.name),
                        vec![grain[i]],
                    );
                }
            }
        }
        (best.1, best.2, best.3, best.4)
    }
}
