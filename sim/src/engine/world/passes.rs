//! The passes of a step over the world's arrays: the first kick and drift,
//! the rods' disc states, the force pass (pairs by block of discs, then
//! walls, gravity and the second kick) and their kernels. Each runs on the
//! thread team in chunks of fixed size (`crate::par`).

use super::*;
use crate::engine::sleep::{Coverage, Flags, runs, update_chunk};

impl World {
    /// First kick and drift of every grain (MODEL.md §4); single-disc
    /// grains also refresh the packed disc state the pair loop reads, and
    /// the pass returns the largest squared displacement of a disc since
    /// the list's build (rods: see [`Self::derive_discs`]).
    pub(super) fn kick_drift<const DRAG: bool, const WORK: bool>(&mut self) -> (f64, f64) {
        let dt = self.settings.dt;
        let pack = !self.rod_path;
        let g = &mut self.grains;
        let n = g.len();
        let position = SharedTriple::new(&mut g.x, &mut g.y, &mut g.theta);
        let velocity = SharedTriple::new(&mut g.vx, &mut g.vy, &mut g.omega);
        let sstate = Shared::new(&mut self.state);
        let (fx, fy, tq) = (&g.fx, &g.fy, &g.torque);
        let radius = &self.discs.radius;
        let kick = &self.kick;
        let (ref_x, ref_y) = self.list.reference_positions();
        let measure = pack && ref_x.len() == n;
        // With sleepers: who is awake, and the marks of the grains that fell
        // asleep in the last step (see below).
        let sleepers = self
            .sleep
            .as_mut()
            .filter(|s| s.counts.asleep > 0)
            .map(|s| (&s.awake[..], Shared::new(&mut s.quiet)));
        // Per chunk: (largest displacement², energy drag dissipated).
        let mut moved = [(0.0, 0.0); 64];
        let chunk = n.div_ceil(moved.len()).max(GRAIN_CHUNK);
        for_each_share(&mut self.grain_shares, n, chunk, &mut moved, |r, _| {
            // SAFETY: chunks are disjoint ranges of 0..n.
            let ((x, y, th), (vx, vy, w)) = unsafe { (position.range(r.clone()), velocity.range(r.clone())) };
            // Every slice cut to the chunk, indexed by k < len: no bounds checks.
            let len = r.len();
            let mut c = ChunkMotion {
                position: (&mut x[..len], &mut y[..len], &mut th[..len]),
                velocity: (&mut vx[..len], &mut vy[..len], &mut w[..len]),
                force: (&fx[r.clone()][..len], &fy[r.clone()][..len], &tq[r.clone()][..len]),
                half_dt_over: (
                    &kick.half_dt_over_mass[r.clone()][..len],
                    &kick.half_dt_over_inertia[r.clone()][..len],
                ),
                drag_before: (
                    &kick.drag_before[r.clone()][..len],
                    &kick.rot_drag_before[r.clone()][..len],
                ),
                // SAFETY: as above (grain i is disc i when packing).
                state: pack.then(|| unsafe { &mut sstate.range(r.clone())[..len] }),
                radius: &radius[r.clone()][..len],
            };
            match &sleepers {
                None => {
                    c.kick_drift::<DRAG>(dt, 0..len);
                    c.pack(0..len);
                }
                Some((awake, quiet)) => {
                    // Sleepers are at rest (velocities +0, which the kick and
                    // drift would keep): only the awake runs move. A grain that
                    // fell asleep in the last step is marked by its quiet count
                    // (nonzero only then, see `update_chunk`): its packed state
                    // still has the velocity it had, and is packed once more.
                    let a = &awake[r.clone()][..len];
                    // SAFETY: as above.
                    let q = unsafe { &mut quiet.range(r.clone())[..len] };
                    for (run, on) in runs(len, |k| a[k] > 0.0) {
                        if on {
                            c.kick_drift::<DRAG>(dt, run.clone());
                            c.pack(run);
                        } else if pack {
                            for k in run {
                                if q[k] != 0 {
                                    c.pack(k..k + 1);
                                    q[k] = 0;
                                }
                            }
                        }
                    }
                }
            }
            let ((x, y, _), (vx, vy, w)) = (c.position, c.velocity);
            let drag_work = if DRAG && WORK {
                let (ddt, rdt) = (&kick.drag_dt[r.clone()][..len], &kick.rot_drag_dt[r.clone()][..len]);
                drag_work_lanes(vx, vy, w, ddt, rdt)
            } else {
                0.0
            };
            let displacement = if measure {
                max_displacement_squared(x, y, &ref_x[r.clone()], &ref_y[r])
            } else {
                f64::INFINITY
            };
            (displacement, drag_work)
        });
        moved.iter().fold((0.0, 0.0), |(m, d), &(a, b)| (f64::max(m, a), d + b))
    }

    /// The packed disc state from the grains' current state (derived for rods).
    pub(super) fn refresh_state(&mut self) {
        if self.rod_path {
            self.derive_discs();
        } else {
            let g = &self.grains;
            pack_states(
                &mut self.state,
                (&g.x, &g.y),
                (&g.vx, &g.vy, &g.omega),
                &self.discs.radius,
            );
        }
    }

    /// Disc states from grain states: x_k = X + b_k·u, v_k = V + ω × (b_k·u).
    /// Returns the largest squared displacement of a disc since the list's
    /// build (infinite before the first build).
    pub(crate) fn derive_discs(&mut self) -> f64 {
        let g = &self.grains;
        let d = &mut self.discs;
        let n = g.len();
        let (sx, sy, sstate) = (
            Shared::new(&mut d.x),
            Shared::new(&mut d.y),
            Shared::new(&mut self.state),
        );
        let (offset, radius) = (&d.offset, &d.radius);
        let (ref_x, ref_y) = self.list.reference_positions();
        let measure = ref_x.len() == d.radius.len();
        let mut moved = [0.0; 64];
        let chunk = n.div_ceil(moved.len()).max(GRAIN_CHUNK);
        for_each_share(&mut self.grain_shares, n, chunk, &mut moved, |r, _| {
            let discs = g.first_disc[r.start] as usize..g.first_disc[r.end] as usize;
            let base = discs.start;
            // SAFETY: grain chunks own disjoint, contiguous disc ranges.
            let (x, y, state) = unsafe {
                (
                    sx.range(discs.clone()),
                    sy.range(discs.clone()),
                    sstate.range(discs.clone()),
                )
            };
            for gi in r {
                let (s, c) = g.theta[gi].sin_cos();
                for k in g.discs_of(gi) {
                    let b = offset[k];
                    let (bx, by) = (b * c, b * s);
                    let l = k - base;
                    x[l] = g.x[gi] + bx;
                    y[l] = g.y[gi] + by;
                    state[l] = DiscState {
                        x: x[l],
                        y: y[l],
                        vx: g.vx[gi] - g.omega[gi] * by,
                        vy: g.vy[gi] + g.omega[gi] * bx,
                        omega: g.omega[gi],
                        radius: radius[k],
                    };
                }
            }
            if measure {
                max_displacement_squared(x, y, &ref_x[discs.clone()], &ref_y[discs])
            } else {
                f64::INFINITY
            }
        });
        moved.iter().copied().fold(0.0, f64::max)
    }

    /// Evaluates all forces at the current state; with KICK also applies
    /// the second kick. Returns kinetic energy and overlap checks.
    pub(super) fn forces_impl<
        L: ElasticLaw,
        const FRICTION: bool,
        const ROLLING: bool,
        const DRAG: bool,
        const KICK: bool,
        const WORK: bool,
    >(
        &mut self,
        step: ContactStep<L>,
    ) -> GrainTotals {
        if self.list.builds == 0 {
            self.rebuild_list(FRICTION || ROLLING);
        }
        if !self.rod_path {
            return self.pairs_and_kick_single::<L, FRICTION, ROLLING, DRAG, KICK, WORK>(step);
        }
        let n_discs = self.state.len();
        let state = &self.state[..];
        let sums = (
            (Shared::new(&mut self.next_springs), Shared::new(&mut self.next_rolls)),
            Shared::new(&mut self.pending),
            Shared::new(&mut self.force_scratch),
        );
        let list = &self.list;
        let sleep = self.sleep.as_ref().map(|s| &s.flags);
        for_each_share(
            &mut self.disc_shares,
            n_discs,
            DISCS_PER_BLOCK,
            &mut self.pair_checks,
            |discs, share| pair_block::<L, FRICTION, ROLLING, WORK>(&step, (state, list, sleep), &sums, discs, share),
        );
        if FRICTION {
            self.list.advance_springs(&mut self.next_springs);
        }
        if ROLLING && self.list.rolling {
            self.list.advance_rolling(&mut self.next_rolls);
        }
        let pair_check = self
            .pair_checks
            .iter()
            .fold(ContactTotals::default(), |a, b| a.merge(*b));
        self.gather_discs::<L, FRICTION, ROLLING, WORK>(step);
        let mut totals = self.reduce_and_kick::<DRAG, KICK, WORK>();
        totals.check = totals.check.merge(pair_check);
        totals
    }

    /// Single-disc grains, one pass: per block of discs its pairs (see
    /// [`pair_block`]), then, every pair of the block's discs being summed
    /// (pairs (i, j > i) are taken by i's block, and those from an earlier
    /// share come first), its walls, gravity and second kick. One pass
    /// instead of two: a team pass and its wait fewer per step, and the
    /// block's sums still in cache.
    pub(super) fn pairs_and_kick_single<
        L: ElasticLaw,
        const FRICTION: bool,
        const ROLLING: bool,
        const DRAG: bool,
        const KICK: bool,
        const WORK: bool,
    >(
        &mut self,
        step: ContactStep<L>,
    ) -> GrainTotals {
        let [gx, gy] = self.settings.gravity;
        let state = &self.state[..];
        let walls = (&self.walls[..], &self.near_walls[..], state);
        let sums = (
            (Shared::new(&mut self.next_springs), Shared::new(&mut self.next_rolls)),
            Shared::new(&mut self.pending),
            Shared::new(&mut self.force_scratch),
        );
        let list = &self.list;
        let g = &mut self.grains;
        let n = g.len();
        // With sleep: the flags, and each grain's sleep state (written per chunk).
        let (sleep, sleepers) = match &mut self.sleep {
            Some(s) => (
                Some(&s.flags),
                Some((
                    (s.params, s.window_steps, s.params.wake_fraction * gx.hypot(gy)),
                    (
                        Shared::new(&mut s.awake),
                        Shared::new(&mut s.quiet),
                        Shared::new(&mut s.held),
                    ),
                )),
            ),
            None => (None, None),
        };
        let force = SharedTriple::new(&mut g.fx, &mut g.fy, &mut g.torque);
        let velocity = SharedTriple::new(&mut g.vx, &mut g.vy, &mut g.omega);
        let swall = (Shared::new(&mut self.wall_xi), Shared::new(&mut self.wall_roll));
        let (mass, inertia, reach) = (&g.mass, &g.inertia, &g.reach);
        let kick = &self.kick;
        let spending = &sums.1;
        for_each_share(
            &mut self.grain_shares,
            n,
            GRAIN_CHUNK,
            &mut self.block_totals,
            |r, share| {
                let pair_check =
                    pair_block::<L, FRICTION, ROLLING, WORK>(&step, (state, list, sleep), &sums, r.clone(), share);
                if let Some(flags) = sleep
                    && flags.coverage(r.start / DISCS_PER_BLOCK) == Coverage::None
                {
                    // Sleepers with no awake neighbour: nothing to move or
                    // to wake; the sums some of their pairs left are dropped.
                    // SAFETY: as below.
                    for p in unsafe { spending.range(r.clone()) } {
                        *p = PendingSum::default();
                    }
                    let asleep = r.len() as u32;
                    let t = GrainTotals {
                        sleep: SleepSums {
                            asleep,
                            ..SleepSums::default()
                        },
                        ..GrainTotals::default()
                    };
                    return (pair_check, t);
                }
                // SAFETY: chunks are disjoint ranges of 0..n (grain = disc here),
                // and the block pass's sums are no longer borrowed.
                let ((fx, fy, tq), (vx, vy, w), wall_xi, pending) = unsafe {
                    (
                        force.range(r.clone()),
                        velocity.range(r.clone()),
                        (swall.0.range(r.clone()), swall.1.range(r.clone())),
                        spending.range(r.clone()),
                    )
                };
                let len = r.len();
                let (mass, inertia, reach) = (
                    &mass[r.clone()][..len],
                    &inertia[r.clone()][..len],
                    &reach[r.clone()][..len],
                );
                let (fx, fy, tq, vx, vy, w) = (
                    &mut fx[..len],
                    &mut fy[..len],
                    &mut tq[..len],
                    &mut vx[..len],
                    &mut vy[..len],
                    &mut w[..len],
                );
                let (hm, da) = (
                    &kick.half_dt_over_mass[r.clone()][..len],
                    &kick.drag_after[r.clone()][..len],
                );
                let (hi, ra) = (
                    &kick.half_dt_over_inertia[r.clone()][..len],
                    &kick.rot_drag_after[r.clone()][..len],
                );
                let mut t = GrainTotals::default();
                // Walls, gravity and the second kick (a vectorized loop) of
                // the grains `run` of the chunk.
                let mut forces_and_kick = |run: Range<usize>, pending: &mut [PendingSum]| {
                    let (fx, fy, tq) = (&mut fx[run.clone()], &mut fy[run.clone()], &mut tq[run.clone()]);
                    let check = disc_forces::<L, FRICTION, ROLLING, WORK>(
                        &step,
                        walls,
                        (r.start + run.start..r.start + run.end, pending),
                        (&mut wall_xi.0[run.clone()], &mut wall_xi.1[run.clone()]),
                        (&mut *fx, &mut *fy, &mut *tq),
                    );
                    let m = &mass[run.clone()];
                    let (vx, vy, w) = (&mut vx[run.clone()], &mut vy[run.clone()], &mut w[run.clone()]);
                    let (hm, da, hi, ra) = (&hm[run.clone()], &da[run.clone()], &hi[run.clone()], &ra[run]);
                    for k in 0..fx.len() {
                        fx[k] += m[k] * gx;
                        fy[k] += m[k] * gy;
                        if KICK {
                            vx[k] = second_kick::<DRAG>(vx[k], fx[k], hm[k], da[k]);
                            vy[k] = second_kick::<DRAG>(vy[k], fy[k], hm[k], da[k]);
                            w[k] = second_kick::<DRAG>(w[k], tq[k], hi[k], ra[k]);
                        }
                    }
                    check
                };
                match sleep.filter(|_| KICK) {
                    None => t.check = forces_and_kick(0..len, pending),
                    Some(flags) => {
                        // Sleepers that do not need their force (no awake
                        // neighbour) are not moved, their wall springs are
                        // held and the sums some of their pairs left are
                        // dropped: `update_chunk` gives them their held force.
                        let needs = &flags.needs[r.clone()];
                        for (run, on) in runs(len, |k| needs[k]) {
                            if on {
                                let check = forces_and_kick(run.clone(), &mut pending[run]);
                                t.check = t.check.merge(check);
                            } else {
                                pending[run].fill(PendingSum::default());
                            }
                        }
                    }
                }
                if KICK && let (Some(flags), Some(((params, window, unit), (sa, sq, sh)))) = (sleep, &sleepers) {
                    // SAFETY: as above.
                    let (awake, quiet, held) =
                        unsafe { (sa.range(r.clone()), sq.range(r.clone()), sh.range(r.clone())) };
                    t.sleep = update_chunk(
                        params,
                        *window,
                        *unit,
                        (mass, inertia, reach),
                        (fx, fy, tq),
                        (vx, vy, w),
                        (awake, quiet, held, &flags.needs[r.clone()]),
                    );
                }
                if KICK {
                    t.add_kinetic(kinetic_sums((mass, inertia, reach), (vx, vy, w)));
                }
                (pair_check, t)
            },
        );
        if FRICTION {
            self.list.advance_springs(&mut self.next_springs);
        }
        if ROLLING && self.list.rolling {
            self.list.advance_rolling(&mut self.next_rolls);
        }
        // The checks and sums in block order, as two passes summed them.
        let blocks = &self.block_totals;
        let pair_check = blocks.iter().fold(ContactTotals::default(), |a, b| a.merge(b.0));
        let mut totals = blocks.iter().fold(GrainTotals::default(), |a, b| a.merge(b.1));
        totals.check = totals.check.merge(pair_check);
        totals
    }

    /// Rods: per-disc pair sums (pending from the force pass) and walls into the disc force arrays.
    pub(super) fn gather_discs<L: ElasticLaw, const FRICTION: bool, const ROLLING: bool, const WORK: bool>(
        &mut self,
        step: ContactStep<L>,
    ) {
        let walls = (&self.walls[..], &self.near_walls[..], &self.state[..]);
        let d = &mut self.discs;
        let n = d.radius.len();
        let force = SharedTriple::new(&mut d.fx, &mut d.fy, &mut d.torque);
        let swall = (Shared::new(&mut self.wall_xi), Shared::new(&mut self.wall_roll));
        let spending = Shared::new(&mut self.pending);
        for_each_share(&mut self.disc_shares, n, DISC_CHUNK, &mut self.disc_checks, |r, _| {
            // SAFETY: chunks are disjoint ranges of 0..n discs.
            let ((fx, fy, tq), wall_xi, pending) = unsafe {
                (
                    force.range(r.clone()),
                    (swall.0.range(r.clone()), swall.1.range(r.clone())),
                    spending.range(r.clone()),
                )
            };
            disc_forces::<L, FRICTION, ROLLING, WORK>(&step, walls, (r, pending), wall_xi, (fx, fy, tq))
        });
    }

    /// Rod path: F = Σ F_k + M·g, T = Σ (τ_k + b_k·u × F_k), then the second kick.
    pub(super) fn reduce_and_kick<const DRAG: bool, const KICK: bool, const WORK: bool>(&mut self) -> GrainTotals {
        let [gx, gy] = self.settings.gravity;
        let d = &self.discs;
        let g = &mut self.grains;
        let n = g.len();
        let force = SharedTriple::new(&mut g.fx, &mut g.fy, &mut g.torque);
        let velocity = SharedTriple::new(&mut g.vx, &mut g.vy, &mut g.omega);
        let (theta, mass, inertia, reach, first) = (&g.theta, &g.mass, &g.inertia, &g.reach, &g.first_disc);
        let kick = &self.kick;
        let sleepers = self.sleep.as_mut().map(|s| {
            (
                (s.params, s.window_steps, s.params.wake_fraction * gx.hypot(gy)),
                (
                    Shared::new(&mut s.awake),
                    Shared::new(&mut s.quiet),
                    Shared::new(&mut s.held),
                ),
                &s.flags.needs,
            )
        });
        for_each_share(
            &mut self.grain_shares,
            n,
            GRAIN_CHUNK,
            &mut self.grain_totals,
            |r, _| {
                // SAFETY: chunks are disjoint ranges of 0..n grains.
                let ((fx, fy, tq), (vx, vy, w)) = unsafe { (force.range(r.clone()), velocity.range(r.clone())) };
                let mut t = GrainTotals::default();
                for (k, gi) in r.clone().enumerate() {
                    let (s, c) = theta[gi].sin_cos();
                    let (mut sx, mut sy, mut st) = (0.0, 0.0, 0.0);
                    for disc in first[gi] as usize..first[gi + 1] as usize {
                        let b = d.offset[disc];
                        let (bx, by) = (b * c, b * s);
                        sx += d.fx[disc];
                        sy += d.fy[disc];
                        st += d.torque[disc] + (bx * d.fy[disc] - by * d.fx[disc]);
                    }
                    fx[k] = sx + mass[gi] * gx;
                    fy[k] = sy + mass[gi] * gy;
                    tq[k] = st;
                    if KICK {
                        let (hm, da) = (kick.half_dt_over_mass[gi], kick.drag_after[gi]);
                        let (hi, ra) = (kick.half_dt_over_inertia[gi], kick.rot_drag_after[gi]);
                        vx[k] = second_kick::<DRAG>(vx[k], fx[k], hm, da);
                        vy[k] = second_kick::<DRAG>(vy[k], fy[k], hm, da);
                        w[k] = second_kick::<DRAG>(w[k], tq[k], hi, ra);
                    }
                }
                let body = (&mass[r.clone()], &inertia[r.clone()], &reach[r.clone()]);
                if KICK && let Some(((params, window, unit), (sa, sq, sh), needs)) = &sleepers {
                    // SAFETY: as above.
                    let (awake, quiet, held) =
                        unsafe { (sa.range(r.clone()), sq.range(r.clone()), sh.range(r.clone())) };
                    t.sleep = update_chunk(
                        params,
                        *window,
                        *unit,
                        body,
                        (fx, fy, tq),
                        (vx, vy, w),
                        (awake, quiet, held, &needs[r.clone()]),
                    );
                }
                if KICK {
                    t.add_kinetic(kinetic_sums(body, (vx, vy, w)));
                }
                t
            },
        );
        let mut totals = self
            .grain_totals
            .iter()
            .fold(GrainTotals::default(), |a, b| a.merge(*b));
        for c in &self.disc_checks {
            totals.check = totals.check.merge(*c);
        }
        totals
    }
}

/// The pair pass of block `discs` of thread share `share` (first block of a
/// later share: the pairs reaching into the share from an earlier one
/// first, see [`boundary_pass`]): forces summed into `pending`, new springs
/// into the list's second buffers. `sums` are ((new springs, new rolling
/// springs), per-disc sums, per-thread force scratch). With sleepers, only
/// the pairs of the discs [`Flags::computed`] marks are computed, run by
/// run of such discs; the others' springs are held (copied to the second
/// buffers).
#[inline(always)]
fn pair_block<L: ElasticLaw, const FRICTION: bool, const ROLLING: bool, const WORK: bool>(
    step: &ContactStep<L>,
    (state, list, sleep): (&[DiscState], &NeighbourList, Option<&Flags>),
    ((sxi_next, sroll_next), spending, sscratch): &NextSprings,
    discs: Range<usize>,
    share: &Share,
) -> ContactTotals {
    let (k, share) = (share.index, share.items.clone());
    // SAFETY: the blocks of a share run in order on one thread, each taking
    // the sums from its first disc to the share's end (so two live ranges
    // never overlap); shares, the blocks' pair ranges and the threads'
    // scratch are disjoint.
    let pending = unsafe { spending.range(discs.start..share.end) };
    let scratch = unsafe { &mut sscratch.range(k..k + 1)[0] };
    if k > 0 && discs.start == share.start {
        boundary_pass::<L, FRICTION, ROLLING>(step, state, list, share, scratch, pending);
    }
    let rolls = ROLLING && list.rolling;
    let mut run = |run: Range<usize>, pending: &mut [PendingSum]| {
        let pairs = list.pairs_of(run.clone());
        let springs = PairSprings {
            pairs: &list.pairs[pairs.clone()],
            xi: &list.xi[pairs.clone()],
            // SAFETY: as above (the runs of a block are disjoint).
            xi_next: unsafe { sxi_next.range(pairs.clone()) },
            roll: if rolls { &list.roll[pairs.clone()] } else { &[] },
            roll_next: if rolls {
                unsafe { sroll_next.range(pairs) }
            } else {
                &mut []
            },
        };
        block_pass::<L, FRICTION, ROLLING, WORK>(step, state, springs, (run.start, pending), &mut scratch.batch)
    };
    let coverage = sleep.map_or(Coverage::All, |s| s.coverage(discs.start / DISCS_PER_BLOCK));
    let Some(sleep) = sleep.filter(|_| coverage != Coverage::All) else {
        return run(discs, pending);
    };
    let mut totals = ContactTotals::default();
    let first = discs.start;
    for (r, on) in runs(discs.len(), |k| sleep.computed[first + k]) {
        let (d, end) = (first + r.start, first + r.end);
        if on {
            totals = totals.merge(run(d..end, &mut pending[r.start..]));
        } else {
            let pairs = list.pairs_of(d..end);
            // SAFETY: as above.
            unsafe { sxi_next.range(pairs.clone()) }.copy_from_slice(&list.xi[pairs.clone()]);
            if rolls {
                unsafe { sroll_next.range(pairs.clone()) }.copy_from_slice(&list.roll[pairs]);
            }
        }
    }
    totals
}

/// What [`pair_block`]s share: the new springs and rolling springs of the
/// list's pairs, the discs' pending sums and each thread's scratch.
type NextSprings<'a> = (
    (Shared<'a, f64>, Shared<'a, f64>),
    Shared<'a, PendingSum>,
    Shared<'a, ForceScratch>,
);

/// One chunk of grains in the first kick and drift: its positions and
/// velocities (written), forces, kick coefficients (Δt/2 over M and J, drag
/// factors before the kick) and, for single-disc grains, its packed states.
struct ChunkMotion<'a> {
    position: (&'a mut [f64], &'a mut [f64], &'a mut [f64]),
    velocity: (&'a mut [f64], &'a mut [f64], &'a mut [f64]),
    force: (&'a [f64], &'a [f64], &'a [f64]),
    half_dt_over: (&'a [f64], &'a [f64]),
    drag_before: (&'a [f64], &'a [f64]),
    state: Option<&'a mut [DiscState]>,
    radius: &'a [f64],
}

impl ChunkMotion<'_> {
    /// First kick and drift of the grains `run` (MODEL.md §4):
    /// V ← V½, X ← X + Δt·V½.
    #[inline(always)]
    fn kick_drift<const DRAG: bool>(&mut self, dt: f64, run: Range<usize>) {
        let len = run.len();
        let ((x, y, th), (vx, vy, w)) = (&mut self.position, &mut self.velocity);
        let (x, y, th) = (&mut x[run.clone()], &mut y[run.clone()], &mut th[run.clone()]);
        let (vx, vy, w) = (
            &mut vx[run.clone()][..len],
            &mut vy[run.clone()][..len],
            &mut w[run.clone()][..len],
        );
        let (fx, fy, tq) = self.force;
        let (fx, fy, tq) = (
            &fx[run.clone()][..len],
            &fy[run.clone()][..len],
            &tq[run.clone()][..len],
        );
        let (hm, hi) = (
            &self.half_dt_over.0[run.clone()][..len],
            &self.half_dt_over.1[run.clone()][..len],
        );
        let (db, rb) = (&self.drag_before.0[run.clone()][..len], &self.drag_before.1[run][..len]);
        let (x, y, th) = (&mut x[..len], &mut y[..len], &mut th[..len]);
        for k in 0..len {
            vx[k] = first_kick::<DRAG>(vx[k], fx[k], hm[k], db[k]);
            vy[k] = first_kick::<DRAG>(vy[k], fy[k], hm[k], db[k]);
            w[k] = first_kick::<DRAG>(w[k], tq[k], hi[k], rb[k]);
            x[k] += dt * vx[k];
            y[k] += dt * vy[k];
            th[k] += dt * w[k];
        }
    }

    /// The packed states of the grains `run` from their fields (single-disc grains only).
    #[inline(always)]
    fn pack(&mut self, run: Range<usize>) {
        if let Some(state) = &mut self.state {
            let ((x, y, _), (vx, vy, w)) = (&self.position, &self.velocity);
            let r = run;
            pack_states(
                &mut state[r.clone()],
                (&x[r.clone()], &y[r.clone()]),
                (&vx[r.clone()], &vy[r.clone()], &w[r.clone()]),
                &self.radius[r],
            );
        }
    }
}

/// The packed states of a chunk of discs from the arrays of their grains
/// (grain i is disc i): with AVX2, four discs are transposed in registers and
/// each disc's state is written as two stores, not one scatter store per
/// field (docs/PERFORMANCE.md, "Disc states packed four at a time").
#[inline(always)]
fn pack_states(
    state: &mut [DiscState],
    (x, y): (&[f64], &[f64]),
    (vx, vy, w): (&[f64], &[f64], &[f64]),
    radius: &[f64],
) {
    let len = state.len();
    let (x, y, vx, vy, w, radius) = (&x[..len], &y[..len], &vx[..len], &vy[..len], &w[..len], &radius[..len]);
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    let start = {
        let whole = len - len % 4;
        for k in (0..whole).step_by(4) {
            // SAFETY: k + 4 ≤ len for every slice (all cut to len above).
            unsafe {
                pack_four_avx2(
                    &mut state[k..k + 4],
                    [&x[k..], &y[k..], &vx[k..], &vy[k..], &w[k..], &radius[k..]],
                )
            };
        }
        whole
    };
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
    let start = 0;
    for k in start..len {
        state[k] = DiscState {
            x: x[k],
            y: y[k],
            vx: vx[k],
            vy: vy[k],
            omega: w[k],
            radius: radius[k],
        };
    }
}

/// Four disc states from four values of each field (x, y, vx, vy, ω, r):
/// (x, y, vx, vy) of each disc as one 32-byte store, (ω, r) as one 16-byte
/// store. Each field slice holds at least four values.
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
#[inline(always)]
unsafe fn pack_four_avx2(states: &mut [DiscState], fields: [&[f64]; 6]) {
    use std::arch::x86_64::*;
    debug_assert!(states.len() == 4 && fields.iter().all(|f| f.len() >= 4));
    // SAFETY: four values are read from each field and four states written;
    // a DiscState is 64-byte aligned, so the stores below are aligned.
    unsafe {
        let [x, y, vx, vy, w, r] = fields.map(|f| _mm256_loadu_pd(f.as_ptr()));
        let (xy02, xy13) = (_mm256_unpacklo_pd(x, y), _mm256_unpackhi_pd(x, y));
        let (v02, v13) = (_mm256_unpacklo_pd(vx, vy), _mm256_unpackhi_pd(vx, vy));
        let (wr02, wr13) = (_mm256_unpacklo_pd(w, r), _mm256_unpackhi_pd(w, r));
        let p = states.as_mut_ptr() as *mut f64;
        let stride = std::mem::size_of::<DiscState>() / std::mem::size_of::<f64>();
        let head = [
            _mm256_permute2f128_pd(xy02, v02, 0x20),
            _mm256_permute2f128_pd(xy13, v13, 0x20),
            _mm256_permute2f128_pd(xy02, v02, 0x31),
            _mm256_permute2f128_pd(xy13, v13, 0x31),
        ];
        let tail = [
            _mm256_castpd256_pd128(wr02),
            _mm256_castpd256_pd128(wr13),
            _mm256_extractf128_pd(wr02, 1),
            _mm256_extractf128_pd(wr13, 1),
        ];
        for l in 0..4 {
            _mm256_store_pd(p.add(l * stride), head[l]);
            _mm_store_pd(p.add(l * stride + 4), tail[l]);
        }
    }
}

/// Σ α_g·|V½|²·dt + α_g,r·ω½²·dt over a chunk of grains at their half-step
/// velocities: the energy drag dissipates in the step. Summed in
/// [`DRAG_LANES`] lanes (grain k into lane k mod DRAG_LANES), the lanes then
/// added in order: independent sums the vector unit adds at once, in a
/// fixed order.
#[inline(always)]
fn drag_work_lanes(vx: &[f64], vy: &[f64], w: &[f64], drag_dt: &[f64], rot_drag_dt: &[f64]) -> f64 {
    let mut lanes = [0.0; DRAG_LANES];
    let add = |lane: &mut f64, (vx, vy, w, a, ar): (f64, f64, f64, f64, f64)| {
        *lane += a * (vx * vx + vy * vy) + ar * w * w;
    };
    let whole = vx.len() - vx.len() % DRAG_LANES;
    let (vxc, vyc, wc) = (
        vx.chunks_exact(DRAG_LANES),
        vy.chunks_exact(DRAG_LANES),
        w.chunks_exact(DRAG_LANES),
    );
    let (ac, arc) = (drag_dt.chunks_exact(DRAG_LANES), rot_drag_dt.chunks_exact(DRAG_LANES));
    for ((((vx, vy), w), a), ar) in vxc.zip(vyc).zip(wc).zip(ac).zip(arc) {
        for l in 0..DRAG_LANES {
            add(&mut lanes[l], (vx[l], vy[l], w[l], a[l], ar[l]));
        }
    }
    for k in whole..vx.len() {
        add(&mut lanes[k - whole], (vx[k], vy[k], w[k], drag_dt[k], rot_drag_dt[k]));
    }
    lanes.iter().fold(0.0, |s, l| s + l)
}

/// Σ ½·M·|V|², Σ ½·J·ω², max |V|² and max (|ω|·reach)² over grains
/// (M, J, reach) at velocities (vx, vy, ω), summed in grain order (the
/// order the bits of the kinetic energy depend on).
#[inline(always)]
pub(super) fn kinetic_sums(
    (mass, inertia, reach): (&[f64], &[f64], &[f64]),
    (vx, vy, w): (&[f64], &[f64], &[f64]),
) -> [f64; 4] {
    let len = vx.len();
    let (mass, inertia, reach, vy, w) = (&mass[..len], &inertia[..len], &reach[..len], &vy[..len], &w[..len]);
    let (mut kt, mut kr, mut v2max, mut spin2max) = (0.0, 0.0, 0.0f64, 0.0f64);
    for k in 0..len {
        let v2 = vx[k] * vx[k] + vy[k] * vy[k];
        kt += 0.5 * mass[k] * v2;
        kr += 0.5 * inertia[k] * w[k] * w[k];
        v2max = v2max.max(v2);
        spin2max = spin2max.max(w[k] * w[k] * reach[k] * reach[k]);
    }
    [kt, kr, v2max, spin2max]
}

// The aligned 32- and 16-byte stores of `pack_four_avx2` need it.
const _: () = assert!(std::mem::align_of::<DiscState>() >= 32 && std::mem::size_of::<DiscState>().is_multiple_of(32));

/// Lanes of [`drag_work_lanes`].
const DRAG_LANES: usize = 16;

#[cfg(test)]
mod tests {
    use super::*;

    /// The packed states equal the fields they come from, for chunk lengths
    /// with and without a tail of fewer than four discs (the AVX2 path packs
    /// groups of four, the plain loop the rest), and the disc after the chunk
    /// is untouched.
    #[test]
    pub(super) fn packed_states_hold_each_discs_own_fields() {
        for len in [0, 1, 3, 4, 5, 8, 11, 128] {
            let field = |f: usize| (0..len).map(|k| (10 * k + f) as f64 + 0.25).collect::<Vec<_>>();
            let (x, y, vx, vy, w, r) = (field(0), field(1), field(2), field(3), field(4), field(5));
            let marker = DiscState {
                x: -1.0,
                y: -1.0,
                vx: -1.0,
                vy: -1.0,
                omega: -1.0,
                radius: -1.0,
            };
            let mut state = vec![marker; len + 1];
            pack_states(&mut state[..len], (&x, &y), (&vx, &vy, &w), &r);
            for k in 0..len {
                let expected = DiscState {
                    x: x[k],
                    y: y[k],
                    vx: vx[k],
                    vy: vy[k],
                    omega: w[k],
                    radius: r[k],
                };
                assert_eq!(state[k], expected, "disc {k} of {len}");
            }
            assert_eq!(state[len], marker, "the disc after the chunk of {len}");
        }
    }
}
