//! Sleeping grains: a grain whose speed |V| and spin |ω|·reach stay below
//! thresholds for a window of steps falls asleep. A sleeper is not moved
//! (its velocities are zero and the kicks leave them so), and a pair of
//! sleepers is not computed: its springs are held, and with both grains
//! still its force would be the held one anyway (δ̇ = 0, v_t = 0, ω_r = 0).
//!
//! Which pairs are computed follows from who is awake. A grain *needs its
//! force* when it is awake or has a disc listed with a disc of an awake
//! grain; a disc's own pairs (d, j) are computed when its grain or j's needs
//! its force. So every pair of a grain that needs its force is computed and
//! its force is whole; a sleeper whose force departs from the one it held
//! when it fell asleep by more than a fraction of its weight wakes (a new
//! contact, a neighbour that pushes or leaves). A sleeper with no awake
//! neighbour has nothing to wake it and costs the passes' visit only.
//!
//! The kinetic energy a grain holds when it falls asleep is taken out of the
//! budget as its own dissipated term ([`super::world::DissipatedEnergy::sleep`]).

use std::ops::Range;

use crate::engine::neighbour::{DISCS_PER_BLOCK, NeighbourList};
use crate::model::grains::permute;

/// When grains fall asleep and wake, in physical units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SleepParams {
    /// |V| at or below which a grain is quiet (length/time).
    pub speed: f64,
    /// |ω|·reach at or below which a grain is quiet (length/time).
    pub spin: f64,
    /// How long a grain must stay quiet to fall asleep (time).
    pub window: f64,
    /// A sleeper wakes when its force departs from the held one by more than
    /// this times its weight M·|g| (or its torque by this times M·|g|·reach).
    pub wake_fraction: f64,
}

/// How many of a block's discs have their pairs computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Coverage {
    All,
    None,
    Some,
}

/// What one chunk's sleep update did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct SleepSums {
    /// Kinetic energy of the grains that fell asleep (energy).
    pub energy: f64,
    pub fell: u32,
    pub woke: u32,
    pub asleep: u32,
}

impl SleepSums {
    pub fn merge(self, o: Self) -> Self {
        SleepSums {
            energy: self.energy + o.energy,
            fell: self.fell + o.fell,
            woke: self.woke + o.woke,
            asleep: self.asleep + o.asleep,
        }
    }
}

/// Counts since the world was built.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SleepCounts {
    /// Grains asleep after the last step.
    pub asleep: usize,
    /// Grains that fell asleep, and sleepers that woke (walls removed
    /// included: one wake per sleeper).
    pub fell: u64,
    pub woke: u64,
    /// Σ over steps of the grains asleep after it (grain-steps not moved).
    pub asleep_grain_steps: u64,
}

/// Per-grain sleep state and the per-disc choice of computed pairs.
#[derive(Clone, Debug)]
pub(crate) struct Sleep {
    pub params: SleepParams,
    /// Steps of `params.window` at the world's dt (at least 1).
    pub window_steps: u32,
    /// 1 for an awake grain, 0 for a sleeper (not kicked: its velocities
    /// stay +0).
    pub awake: Vec<f64>,
    /// Steps each awake grain has been quiet.
    pub quiet: Vec<u32>,
    /// (F_x, F_y, T) of each sleeper when it fell asleep.
    pub held: Vec<[f64; 3]>,
    /// Who needs a whole force and which pairs are computed.
    pub flags: Flags,
    pub counts: SleepCounts,
    /// The awake set changed since the flags were last derived.
    pub stale: bool,
    scratch_f64: Vec<f64>,
    scratch_u32: Vec<u32>,
    scratch_held: Vec<[f64; 3]>,
}

impl Sleep {
    pub fn new(params: SleepParams, grains: usize, discs: usize, dt: f64) -> Self {
        let mut s = Sleep {
            params,
            window_steps: 1,
            awake: vec![1.0; grains],
            quiet: vec![0; grains],
            held: vec![[0.0; 3]; grains],
            flags: Flags {
                needs: vec![true; grains],
                computed: vec![true; discs],
                blocks: vec![Coverage::All; discs.div_ceil(DISCS_PER_BLOCK)],
            },
            counts: SleepCounts::default(),
            stale: false,
            scratch_f64: Vec::new(),
            scratch_u32: Vec::new(),
            scratch_held: Vec::new(),
        };
        s.set_dt(dt);
        s
    }

    /// The window in steps of `dt`.
    pub fn set_dt(&mut self, dt: f64) {
        self.window_steps = ((self.params.window / dt).ceil() as u32).max(1);
    }

    /// Wakes every sleeper (their velocities are zero already); returns how
    /// many woke.
    pub fn wake_all(&mut self) -> usize {
        let woke = self.counts.asleep;
        self.awake.fill(1.0);
        self.quiet.fill(0);
        self.counts.asleep = 0;
        self.counts.woke += woke as u64;
        self.stale = true;
        woke
    }

    /// Reorders the per-grain state so that grain k is the old `order[k]`.
    pub fn permute(&mut self, order: &[u32]) {
        permute(&mut self.awake, order, &mut self.scratch_f64);
        permute(&mut self.quiet, order, &mut self.scratch_u32);
        permute(&mut self.held, order, &mut self.scratch_held);
        self.stale = true;
    }

    /// Derives the flags from `awake` and the list (`grain` maps discs to grains).
    pub fn refresh(&mut self, list: &NeighbourList, grain: &[u32]) {
        self.stale = false;
        let f = &mut self.flags;
        if self.counts.asleep == 0 {
            f.needs.fill(true);
            f.computed.fill(true);
            f.blocks.fill(Coverage::All);
            return;
        }
        let awake = &self.awake;
        for (n, &a) in f.needs.iter_mut().zip(awake) {
            *n = a > 0.0;
        }
        for p in &list.pairs {
            let (gi, gj) = (grain[p[0] as usize] as usize, grain[p[1] as usize] as usize);
            if awake[gj] > 0.0 {
                f.needs[gi] = true;
            }
            if awake[gi] > 0.0 {
                f.needs[gj] = true;
            }
        }
        for (d, c) in f.computed.iter_mut().enumerate() {
            *c = f.needs[grain[d] as usize]
                || list.pairs[list.own_pairs(d)]
                    .iter()
                    .any(|p| f.needs[grain[p[1] as usize] as usize]);
        }
        for (b, coverage) in f.blocks.iter_mut().enumerate() {
            let discs = &f.computed[b * DISCS_PER_BLOCK..((b + 1) * DISCS_PER_BLOCK).min(grain.len())];
            let on = discs.iter().filter(|&&c| c).count();
            *coverage = if on == discs.len() {
                Coverage::All
            } else if on == 0 {
                Coverage::None
            } else {
                Coverage::Some
            };
        }
    }
}

/// Who needs a whole force and which pairs are computed, derived from the
/// awake set by [`Sleep::refresh`].
#[derive(Clone, Debug)]
pub(crate) struct Flags {
    /// Per grain: awake, or listed with an awake grain (see the module).
    pub needs: Vec<bool>,
    /// Per disc: its own pairs are computed this step.
    pub computed: Vec<bool>,
    /// Per block of discs: how many of its discs are computed.
    pub blocks: Vec<Coverage>,
}

impl Flags {
    /// How much of block `block` of discs is computed.
    #[inline(always)]
    pub fn coverage(&self, block: usize) -> Coverage {
        self.blocks[block]
    }
}

/// The maximal runs of equal `key` over 0..len, in order: (run, key).
#[inline(always)]
pub(crate) fn runs(len: usize, key: impl Fn(usize) -> bool) -> impl Iterator<Item = (Range<usize>, bool)> {
    let mut start = 0;
    std::iter::from_fn(move || {
        (start < len).then(|| {
            let on = key(start);
            let end = (start + 1..len).find(|&e| key(e) != on).unwrap_or(len);
            let run = start..end;
            start = end;
            (run, on)
        })
    })
}

/// One chunk's sleep state: awake, quiet steps and held force (written),
/// and whether each grain's force is whole.
pub(crate) type ChunkState<'a> = (&'a mut [f64], &'a mut [u32], &'a mut [[f64; 3]], &'a [bool]);

/// One chunk of grains after the second kick: awake grains count their
/// quiet steps and fall asleep after the window (their kinetic energy into
/// the sums, their velocities zero, their force held, their quiet count
/// left nonzero as the mark of a grain whose packed state still moves); a
/// sleeper whose force is whole (`needs`) wakes when it departs from the
/// held one by more than the fraction of its weight, keeping the velocity
/// the kick gave it from rest, or else has its velocities set back to zero;
/// every other sleeper gets its held force back and zero velocities (which
/// single-disc grains, not kicked, have already). `weight_unit` is
/// |g|·wake_fraction. Slices are the chunk's own.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn update_chunk(
    params: &SleepParams,
    window_steps: u32,
    weight_unit: f64,
    (mass, inertia, reach): (&[f64], &[f64], &[f64]),
    (fx, fy, tq): (&mut [f64], &mut [f64], &mut [f64]),
    (vx, vy, w): (&mut [f64], &mut [f64], &mut [f64]),
    (awake, quiet, held, needs): ChunkState,
) -> SleepSums {
    let (speed2, spin2) = (params.speed * params.speed, params.spin * params.spin);
    let mut s = SleepSums::default();
    for (run, on) in runs(vx.len(), |k| needs[k]) {
        if !on {
            for k in run.clone() {
                [fx[k], fy[k], tq[k]] = held[k];
                (vx[k], vy[k], w[k]) = (0.0, 0.0, 0.0);
            }
            s.asleep += run.len() as u32;
            continue;
        }
        for k in run {
            if awake[k] > 0.0 {
                let v2 = vx[k] * vx[k] + vy[k] * vy[k];
                let spin = w[k] * reach[k];
                if v2 <= speed2 && spin * spin <= spin2 {
                    quiet[k] += 1;
                } else {
                    quiet[k] = 0;
                }
                if quiet[k] >= window_steps {
                    s.energy += 0.5 * mass[k] * v2 + 0.5 * inertia[k] * w[k] * w[k];
                    (vx[k], vy[k], w[k]) = (0.0, 0.0, 0.0);
                    awake[k] = 0.0;
                    held[k] = [fx[k], fy[k], tq[k]];
                    s.fell += 1;
                    s.asleep += 1;
                }
                continue;
            }
            let limit = weight_unit * mass[k];
            let (dx, dy, dt) = (fx[k] - held[k][0], fy[k] - held[k][1], tq[k] - held[k][2]);
            if dx * dx + dy * dy > limit * limit || dt.abs() > limit * reach[k] {
                awake[k] = 1.0;
                quiet[k] = 0;
                s.woke += 1;
                continue;
            }
            (vx[k], vy[k], w[k]) = (0.0, 0.0, 0.0);
            s.asleep += 1;
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The runs cover 0..len in order, each maximal (its key differs from
    /// the next run's) and of one key throughout.
    #[test]
    fn runs_are_maximal_and_cover_the_range() {
        let keys = [true, true, false, true, false, false, false, true];
        for len in 0..=keys.len() {
            let found: Vec<_> = runs(len, |k| keys[k]).collect();
            let mut next = 0;
            for (i, (run, on)) in found.iter().enumerate() {
                assert_eq!(run.start, next, "run {i} of {len} starts where the last ended");
                assert!(
                    !run.is_empty() && run.clone().all(|k| keys[k] == *on),
                    "run {i} of {len}"
                );
                if let Some((_, following)) = found.get(i + 1) {
                    assert_ne!(on, following, "runs {i} and {} of {len} are maximal", i + 1);
                }
                next = run.end;
            }
            assert_eq!(next, len, "the runs of {len} cover it");
        }
        let lengths: Vec<_> = runs(keys.len(), |k| keys[k]).map(|(r, on)| (r.len(), on)).collect();
        assert_eq!(lengths, [(2, true), (1, false), (1, true), (3, false), (1, true)]);
    }
}
