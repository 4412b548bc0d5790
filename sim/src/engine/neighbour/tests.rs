use super::search::*;
use super::*;
use crate::model::rng::Rng;

/// The lane-wise extents equal a plain running min and max over the
/// finite positions, for every count from 0 to 20 (whole lanes and
/// remainders), with non-finite positions mixed in; none finite gives
/// the zero box.
#[test]
fn extents_equal_the_plain_fold() {
    let mut rng = Rng::new(5);
    for n in 0..=20usize {
        let mut x: Vec<f64> = (0..n).map(|_| rng.range(-3.0, 3.0)).collect();
        let mut y: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 5.0)).collect();
        let r: Vec<f64> = (0..n).map(|_| rng.range(0.1, 0.6)).collect();
        for i in (0..n).step_by(7) {
            x[i] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][i % 3];
        }
        if n > 4 {
            y[4] = f64::NAN;
        }
        let finite: Vec<usize> = (0..n).filter(|&i| x[i].is_finite() && y[i].is_finite()).collect();
        let fold = |v: &[f64], pick: fn(f64, f64) -> f64, from: f64| finite.iter().map(|&i| v[i]).fold(from, pick);
        let want = if finite.is_empty() {
            [0.0; 4]
        } else {
            [
                fold(&x, f64::min, f64::MAX),
                fold(&x, f64::max, f64::MIN),
                fold(&y, f64::min, f64::MAX),
                fold(&y, f64::max, f64::MIN),
            ]
        };
        let e = extents(&x, &y, &r);
        assert_eq!([e.x_min, e.x_max, e.y_min, e.y_max], want, "{n} discs");
        assert_eq!(e.r_max, r.iter().copied().fold(0.0, f64::max), "{n} discs");
    }
}

/// The search of a run of slots (eight at a time with AVX-512) keeps
/// the indices the plain loop keeps, in its order, for runs of every
/// length from every start, whatever the found buffer held before; the
/// candidates sit around the reach, so that both sides of it are tried.
#[test]
fn run_search_keeps_what_the_plain_loop_keeps() {
    let mut rng = Rng::new(9);
    let n = 40;
    let mut sorted = SortedDiscs::default();
    let order: Vec<u32> = (0..n as u32).rev().collect();
    let x: Vec<f64> = (0..n).map(|_| rng.range(0.3, 1.3)).collect();
    let y: Vec<f64> = (0..n).map(|_| rng.range(-0.2, 0.2)).collect();
    let r: Vec<f64> = (0..n).map(|_| rng.range(0.25, 0.35)).collect();
    let grain: Vec<u32> = (0..n as u32).map(|i| i / 3).collect();
    sorted.fill(&order, &x, &y, &r, &grain, 1);
    let mut total = 0;
    for (ai, start) in [(0u32, 0usize), (17, 3), (26, 9)] {
        let a = Probe {
            x: 0.0,
            y: 0.0,
            reach: 0.3 + 0.2,
            index: ai,
            grain: ai / 3,
        };
        for end in start..=n {
            let (mut vector, mut plain) = (vec![7u32; n + FOUND_SLACK + 2], vec![9u32; n + FOUND_SLACK + 2]);
            let kept = within_reach(&sorted, start..end, &a, &mut vector, 2);
            assert_eq!(
                kept,
                within_reach_plain(&sorted, start..end, &a, &mut plain, 2),
                "run {start}..{end}"
            );
            assert_eq!(vector[2..kept], plain[2..kept], "run {start}..{end}");
            total += kept - 2;
        }
    }
    assert!(total > 0, "some candidates are kept");
}

/// The cell-grid list holds exactly the pairs an O(N²) search finds.
#[test]
fn list_equals_brute_force_and_keeps_history() {
    let mut rng = Rng::new(3);
    let n = 600;
    let x: Vec<f64> = (0..n).map(|_| rng.range(-10.0, 10.0)).collect();
    let y: Vec<f64> = (0..n).map(|_| rng.range(0.0, 12.0)).collect();
    let r: Vec<f64> = (0..n).map(|_| rng.range(0.25, 0.35)).collect();
    let grain: Vec<u32> = (0..n as u32).map(|i| i / 2).collect();
    let mut list = NeighbourList::new(0.2);
    list.build(&x, &y, &r, &grain, true, 1);
    let mut brute = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            let range = r[i] + r[j] + 0.2;
            if grain[i] != grain[j] && (x[i] - x[j]).powi(2) + (y[i] - y[j]).powi(2) < range * range {
                brute.push([i as u32, j as u32]);
            }
        }
    }
    assert_eq!(list.pairs, brute);
    assert_eq!(list.reference_positions(), (&x[..], &y[..]));
    // The pile is wider than tall, so its cells ran along y; swapped, it
    // is taller than wide and searched as it is: the same pairs, on two
    // threads, with the positions kept unswapped.
    let mut tall = NeighbourList::new(0.2);
    tall.build(&y, &x, &r, &grain, true, 2);
    assert_eq!(tall.pairs, brute);
    assert_eq!(tall.reference_positions(), (&y[..], &x[..]));
    for (k, xi) in list.xi.iter_mut().enumerate() {
        *xi = k as f64 + 0.5;
    }
    let before: Vec<([u32; 2], f64)> = list.pairs.iter().copied().zip(list.xi.iter().copied()).collect();
    // Move a few discs a little and rebuild: common pairs keep ξ.
    let mut x2 = x.clone();
    for v in x2.iter_mut().step_by(7) {
        *v += 0.15;
    }
    let mut on_two = list.clone();
    list.build(&x2, &y, &r, &grain, true, 1);
    on_two.build(&x2, &y, &r, &grain, true, 2);
    assert_eq!((&on_two.pairs, &on_two.xi), (&list.pairs, &list.xi));
    let mut kept = 0;
    for (p, xi) in before {
        if let Some(k) = list.find(p[0] as usize, p[1] as usize) {
            assert_eq!(list.xi[k], xi);
            kept += 1;
        }
    }
    assert!(kept > 0);
    // Every pair is its first disc's own; a pair across blocks is
    // also in its second disc's cross list, once, in pair order.
    let mut own = vec![0u8; list.pairs.len()];
    let mut crossed = vec![0u8; list.pairs.len()];
    for d in 0..n {
        let cross = list.cross_pairs(d);
        assert!(cross.windows(2).all(|w| w[0] < w[1]));
        for &p in cross {
            let [i, j] = list.pairs[p as usize];
            assert_eq!(j as usize, d);
            assert!((i as usize) / DISCS_PER_BLOCK < d / DISCS_PER_BLOCK);
            crossed[p as usize] += 1;
        }
        for p in list.own_pairs(d) {
            assert_eq!(list.pairs[p][0] as usize, d);
            own[p] += 1;
        }
    }
    assert!(own.iter().all(|&s| s == 1));
    for (k, p) in list.pairs.iter().enumerate() {
        assert_eq!(crossed[k], u8::from(is_cross(p)), "pair {p:?}");
    }
    let blocks = n.div_ceil(DISCS_PER_BLOCK);
    let ranges: Vec<_> = (0..blocks)
        .map(|b| list.pairs_of(b * DISCS_PER_BLOCK..((b + 1) * DISCS_PER_BLOCK).min(n)))
        .collect();
    assert_eq!(ranges.first().map(|r| r.start), Some(0));
    assert_eq!(ranges.last().map(|r| r.end), Some(list.pairs.len()));
    assert!(ranges.windows(2).all(|w| w[0].end == w[1].start));
}

/// With rolling springs kept, a rebuild carries each common pair's θ_r over
/// with its ξ (on one thread and two alike), and renumbering keeps both,
/// θ_r turned over where the new numbers swap a pair's discs (ξ not).
#[test]
fn rolling_springs_are_carried_over_and_turned_over() {
    let mut rng = Rng::new(5);
    let n = 400;
    let x: Vec<f64> = (0..n).map(|_| rng.range(-8.0, 8.0)).collect();
    let y: Vec<f64> = (0..n).map(|_| rng.range(0.0, 8.0)).collect();
    let r: Vec<f64> = (0..n).map(|_| rng.range(0.25, 0.35)).collect();
    let grain: Vec<u32> = (0..n as u32).collect();
    let mut list = NeighbourList::new(0.2).with_rolling(true);
    list.build(&x, &y, &r, &grain, true, 1);
    assert_eq!(list.roll.len(), list.pairs.len());
    for k in 0..list.pairs.len() {
        (list.xi[k], list.roll[k]) = (k as f64 + 0.5, -(k as f64) - 0.25);
    }
    let before: Vec<([u32; 2], f64, f64)> = (0..list.pairs.len())
        .map(|k| (list.pairs[k], list.xi[k], list.roll[k]))
        .collect();
    let mut x2 = x.clone();
    for v in x2.iter_mut().step_by(5) {
        *v += 0.12;
    }
    let mut on_two = list.clone();
    list.build(&x2, &y, &r, &grain, true, 1);
    on_two.build(&x2, &y, &r, &grain, true, 2);
    assert_eq!((&on_two.pairs, &on_two.roll), (&list.pairs, &list.roll));
    let mut kept = 0;
    for &(p, xi, roll) in &before {
        if let Some(k) = list.find(p[0] as usize, p[1] as usize) {
            assert_eq!((list.xi[k], list.roll[k]), (xi, roll));
            kept += 1;
        }
    }
    assert!(kept > 100, "{kept} pairs kept");
    // Reverse the numbering: every pair's discs swap order.
    let reversed: Vec<u32> = (0..n as u32).rev().collect();
    let (pairs, xi, roll) = (list.pairs.clone(), list.xi.clone(), list.roll.clone());
    list.renumber(&reversed);
    for (k, p) in pairs.iter().enumerate() {
        let (a, b) = (reversed[p[0] as usize], reversed[p[1] as usize]);
        let m = list
            .find(a.min(b) as usize, a.max(b) as usize)
            .expect("the pair, renamed");
        assert_eq!((list.xi[m], list.roll[m]), (xi[k], -roll[k]), "pair {p:?}");
    }
    // Without rolling springs the list keeps none.
    let mut plain = NeighbourList::new(0.2);
    plain.build(&x, &y, &r, &grain, true, 1);
    assert!(plain.roll.is_empty());
}
