//! What a world's state measures, off the step's hot path: kinetic,
//! gravitational and elastic energy, momentum, angular momentum and the
//! contact count (MODEL.md §4's energy budget takes them with the
//! dissipated terms).

use super::passes::kinetic_sums;
use super::*;

impl World {
    /// Kinetic energy and largest speed of the current state.
    pub fn measure_kinetic(&self) -> StepSummary {
        let g = &self.grains;
        let mut t = GrainTotals::default();
        t.add_kinetic(kinetic_sums((&g.mass, &g.inertia, &g.reach), (&g.vx, &g.vy, &g.omega)));
        t.summary()
    }

    /// Gravitational potential energy −Σ M·(g·X).
    pub fn gravitational_energy(&self) -> f64 {
        let g = &self.grains;
        let [gx, gy] = self.settings.gravity;
        (0..g.len()).map(|i| -g.mass[i] * (gx * g.x[i] + gy * g.y[i])).sum()
    }

    /// Elastic energy stored in contacts: Σ u(δ) + ½·κ_t·ξ² + ½·k_r·θ_r²
    /// (k_r = K_r·R_r², EPSD rolling), pairs and walls.
    pub fn elastic_energy(&self) -> f64 {
        let law = self.settings.law;
        let kt = self.settings.contact.tangential_stiffness;
        let kr = self.settings.contact.rolling.stiffness;
        let (x, y) = self.disc_positions();
        let r = &self.discs.radius;
        let mut e = 0.0;
        for (k, (p, xi)) in self.list.pairs.iter().zip(&self.list.xi).enumerate() {
            let (i, j) = (p[0] as usize, p[1] as usize);
            let overlap = r[i] + r[j] - centre_distance(x, y, i, j);
            if overlap > 0.0 {
                e += law.energy(overlap) + 0.5 * kt * xi * xi;
                if let Some(&theta) = self.list.roll.get(k) {
                    let radius = rolling_radius(r[i], r[j]);
                    e += 0.5 * kr * radius * radius * theta * theta;
                }
            }
        }
        e + self.wall_elastic_energy(None)
    }

    /// Elastic energy of the contacts with the active walls (only the one
    /// called `name` when given).
    pub(super) fn wall_elastic_energy(&self, name: Option<&str>) -> f64 {
        let law = self.settings.law;
        let kt = self.settings.contact.tangential_stiffness;
        let kr = self.settings.contact.rolling.stiffness;
        let (x, y) = self.disc_positions();
        let r = &self.discs.radius;
        let mut e = 0.0;
        for (k, w) in self
            .walls
            .iter()
            .enumerate()
            .filter(|(_, w)| w.active && name.is_none_or(|n| w.name == n))
        {
            for i in 0..r.len() {
                let overlap = w.overlap(x[i], y[i], r[i]);
                if overlap > 0.0 {
                    let (xi, theta) = (self.wall_xi[i][k], self.wall_roll[i][k]);
                    e += law.energy(overlap) + 0.5 * kt * xi * xi + 0.5 * kr * r[i] * r[i] * theta * theta;
                }
            }
        }
        e
    }

    /// Total linear momentum Σ M·V.
    pub fn momentum(&self) -> [f64; 2] {
        let g = &self.grains;
        let mut p = [0.0; 2];
        for i in 0..g.len() {
            p[0] += g.mass[i] * g.vx[i];
            p[1] += g.mass[i] * g.vy[i];
        }
        p
    }

    /// Angular momentum about the origin: Σ (X × M·V + J·ω).
    pub fn angular_momentum(&self) -> f64 {
        let g = &self.grains;
        (0..g.len())
            .map(|i| g.mass[i] * (g.x[i] * g.vy[i] - g.y[i] * g.vx[i]) + g.inertia[i] * g.omega[i])
            .sum()
    }

    /// Number of contacts (pairs and wall contacts with δ > 0).
    pub fn contact_count(&self) -> usize {
        let (x, y) = self.disc_positions();
        let r = &self.discs.radius;
        let pairs = self
            .list
            .pairs
            .iter()
            .filter(|p| {
                let (i, j) = (p[0] as usize, p[1] as usize);
                centre_distance(x, y, i, j) < r[i] + r[j]
            })
            .count();
        let walls: usize = self
            .walls
            .iter()
            .filter(|w| w.active)
            .map(|w| (0..r.len()).filter(|&i| w.overlap(x[i], y[i], r[i]) > 0.0).count())
            .sum();
        pairs + walls
    }
}
