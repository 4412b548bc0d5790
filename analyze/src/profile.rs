//! Free-surface profiles h(x, t): on bins of width w along x, the top of
//! the highest disc whose centre falls in the bin, max (y_k + r_k); 0 where
//! the bin holds no disc. Optional smoothing averages each occupied bin with
//! its occupied neighbours only, so the front does not move.

use schemas::{ReadError, Recording};

use crate::plot::Series;
use crate::table::{Cell, Table};

/// One profile: bin centres (L) and heights (L) at time `time` (T).
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    pub frame: usize,
    pub time: f64,
    pub x: Vec<f64>,
    pub h: Vec<f64>,
}

/// The profile of discs at centres `x`, `y` with radii `r` on bins of
/// width `bin` covering [−half_span, half_span], smoothed over `smooth`
/// bins on each side (0: none).
pub fn profile_of(x: &[f64], y: &[f64], r: &[f64], bin: f64, half_span: f64, smooth: usize) -> (Vec<f64>, Vec<f64>) {
    let bins = ((2.0 * half_span / bin).ceil() as usize).max(1);
    let start = -(bins as f64) * bin / 2.0;
    let mut h = vec![0.0f64; bins];
    for ((&x, &y), &r) in x.iter().zip(y).zip(r) {
        let k = ((x - start) / bin).floor();
        if k >= 0.0 && (k as usize) < bins {
            let k = k as usize;
            h[k] = h[k].max(y + r);
        }
    }
    let h = if smooth > 0 {
        (0..bins)
            .map(|k| {
                if h[k] == 0.0 {
                    return 0.0;
                }
                let lo = k.saturating_sub(smooth);
                let hi = (k + smooth).min(bins - 1);
                let occupied: Vec<f64> = h[lo..=hi].iter().copied().filter(|&v| v > 0.0).collect();
                occupied.iter().sum::<f64>() / occupied.len() as f64
            })
            .collect()
    } else {
        h
    };
    let centres = (0..bins).map(|k| start + (k as f64 + 0.5) * bin).collect();
    (centres, h)
}

/// Frames of the collapse to profile: those nearest the given times, or
/// every `every` of collapse time; the first and last collapse frames always.
pub fn choose_frames(rec: &Recording, times: &[f64], every: Option<f64>) -> Vec<usize> {
    choose_phase_frames(rec, 1, times, every)
}

/// As [`choose_frames`], among the frames of `phase` (0 the preparation,
/// whose times are negative, 1 the collapse): its first and last, the
/// nearest to each of `times`, and one every `every` from its first.
pub fn choose_phase_frames(rec: &Recording, phase: u8, times: &[f64], every: Option<f64>) -> Vec<usize> {
    let of_phase = phase_frames(rec, phase);
    let (Some(&first), Some(&last)) = (of_phase.first(), of_phase.last()) else {
        return Vec::new();
    };
    let mut chosen = vec![first, last];
    chosen.extend(nearest_of(rec, &of_phase, times));
    if let Some(dt) = every.filter(|d| *d > 0.0) {
        let end = rec.times[last];
        let mut t = rec.times[first];
        let mut grid = Vec::new();
        while t <= end {
            grid.push(t);
            t += dt;
        }
        chosen.extend(nearest_of(rec, &of_phase, &grid));
    }
    chosen.sort_unstable();
    chosen.dedup();
    chosen
}

/// The frames of `phase` nearest each of `times`, in frame order, each once.
pub fn nearest_phase_frames(rec: &Recording, phase: u8, times: &[f64]) -> Vec<usize> {
    let mut chosen = nearest_of(rec, &phase_frames(rec, phase), times);
    chosen.sort_unstable();
    chosen.dedup();
    chosen
}

fn phase_frames(rec: &Recording, phase: u8) -> Vec<usize> {
    (0..rec.frames()).filter(|&k| rec.phases[k] == phase).collect()
}

/// Among `frames`, the nearest to each of `times` (none when `frames` is empty).
fn nearest_of(rec: &Recording, frames: &[usize], times: &[f64]) -> Vec<usize> {
    times
        .iter()
        .filter_map(|&t| {
            frames
                .iter()
                .min_by(|&&a, &&b| (rec.times[a] - t).abs().total_cmp(&(rec.times[b] - t).abs()))
                .copied()
        })
        .collect()
}

/// Profiles of `frames` on a common span (the farthest disc edge of any).
pub fn profiles(rec: &Recording, frames: &[usize], bin: f64, smooth: usize) -> Result<Vec<Profile>, ReadError> {
    let r = &rec.statics.radius;
    let mut states = Vec::new();
    let mut span: f64 = 0.0;
    for &k in frames {
        let f = rec.frame(k, false)?;
        let x: Vec<f64> = f.disc_position.iter().step_by(2).copied().collect();
        let y: Vec<f64> = f.disc_position.iter().skip(1).step_by(2).copied().collect();
        span = x.iter().zip(r).map(|(x, r)| x.abs() + r).fold(span, f64::max);
        states.push((k, f.time, x, y));
    }
    Ok(states
        .into_iter()
        .map(|(frame, time, x, y)| {
            let (x, h) = profile_of(&x, &y, r, bin, span, smooth);
            Profile { frame, time, x, h }
        })
        .collect())
}

pub fn table(profiles: &[Profile]) -> Table {
    let mut t = Table::new(&[("frame", ""), ("time", "T"), ("x", "L"), ("h", "L")]);
    for p in profiles {
        for (x, h) in p.x.iter().zip(&p.h) {
            t.rows.push(vec![
                Cell::Integer(p.frame as i64),
                Cell::Number(p.time),
                Cell::Number(*x),
                Cell::Number(*h),
            ]);
        }
    }
    t
}

pub fn curves(profiles: &[Profile]) -> Vec<Series> {
    profiles
        .iter()
        .map(|p| Series {
            name: format!("t = {:.2}", p.time),
            points: p.x.iter().copied().zip(p.h.iter().copied()).collect(),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_constructed_surface_gives_its_profile_exactly() {
        // Discs of r = 0.25 stacked to a staircase: column k of bin width 0.5
        // centred at x = −1.75 + 0.5k holds k + 1 discs (tops 0.5, 1.0, …).
        let (mut x, mut y) = (vec![], vec![]);
        for k in 0..8 {
            for layer in 0..=k {
                x.push(-1.75 + 0.5 * k as f64);
                y.push(0.25 + 0.5 * layer as f64);
            }
        }
        let r = vec![0.25; x.len()];
        let (centres, h) = profile_of(&x, &y, &r, 0.5, 2.0, 0);
        assert_eq!(centres.len(), 8);
        for k in 0..8 {
            assert!((centres[k] - (-1.75 + 0.5 * k as f64)).abs() < 1e-12);
            assert_eq!(h[k], 0.5 * (k + 1) as f64, "bin {k}");
        }
        // Smoothing keeps empty bins empty and the front in place.
        let (_, hs) = profile_of(&x[..3], &y[..3], &r[..3], 0.5, 2.0, 1);
        assert_eq!(hs[2..], [0.0; 6]);
        assert_eq!(hs[0], 0.75);
    }
}
