//! Property tests of the simple temporal network against a naive model, and its cost at capacity.
//!
//! The model keeps the constraints as a list of directed edges and answers with Bellman-Ford: from each
//! source for the distances, from a virtual source for negative cycles. Random networks (seeded xorshift,
//! so every run checks the same cases) are either built around a random schedule (consistent, possibly
//! broken by one extra constraint) or drawn freely with narrow bounds (often inconsistent).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use gotcha_core::limits::MAX_TIME_POINTS;
use gotcha_core::stn::{Constraint, INFINITY, NEG_INFINITY, Point, Stn, StnError};
use gotcha_core::time::Duration;
use std::time::Instant;

/// Marsaglia's xorshift64: deterministic, no dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    /// Uniform enough in `lo..=hi`.
    fn range(&mut self, lo: i64, hi: i64) -> i64 {
        lo + (self.next() % (hi - lo + 1) as u64) as i64
    }

    fn chance(&mut self, percent: u64) -> bool {
        self.next() % 100 < percent
    }
}

fn boxed() -> Box<Stn> {
    // SAFETY: `Stn` is `gotcha_core::Zeroable`: all-zero memory is `Stn::new()`.
    unsafe { Box::<Stn>::new_zeroed().assume_init() }
}

/// A constraint as given to the network: `lo <= t(to) - t(from) <= hi`.
#[derive(Clone, Copy, Debug)]
struct Bound {
    from: usize,
    to: usize,
    lo: Duration,
    hi: Duration,
}

/// The directed edges `(u, v, w)`: `t(v) - t(u) <= w`.
fn edges(bounds: &[Bound]) -> Vec<(usize, usize, i64)> {
    let mut out = Vec::new();
    for b in bounds {
        if b.hi != INFINITY {
            out.push((b.from, b.to, b.hi.0));
        }
        if b.lo != NEG_INFINITY {
            out.push((b.to, b.from, -b.lo.0));
        }
    }
    out
}

/// Whether the edges close a negative cycle: Bellman-Ford from a virtual source, n + 1 rounds.
fn has_negative_cycle(n: usize, edges: &[(usize, usize, i64)]) -> bool {
    let mut d = vec![0i128; n];
    for _ in 0..=n {
        let mut changed = false;
        for &(u, v, w) in edges {
            if d[u] + i128::from(w) < d[v] {
                d[v] = d[u] + i128::from(w);
                changed = true;
            }
        }
        if !changed {
            return false;
        }
    }
    true
}

/// Shortest walks from `source` of at most `max_edges` edges (rounds computed from the previous
/// round only), `None` for unreachable.
fn shortest(n: usize, edges: &[(usize, usize, i64)], source: usize, max_edges: usize) -> Vec<Option<i64>> {
    let mut d = vec![None; n];
    d[source] = Some(0);
    for _ in 0..max_edges {
        let prev = d.clone();
        for &(u, v, w) in edges {
            if let Some(du) = prev[u]
                && d[v].is_none_or(|dv| du + w < dv)
            {
                d[v] = Some(du + w);
            }
        }
    }
    d
}

/// Every entry of the network's matrix.
fn matrix(stn: &Stn) -> Vec<Duration> {
    let n = stn.points();
    (0..n).flat_map(|i| (0..n).map(move |j| (i, j))).map(|(i, j)| stn.distance(p(i), p(j)).unwrap()).collect()
}

fn p(i: usize) -> Point {
    Point(i as u16)
}

/// The network must hold exactly the model's shortest distances.
fn assert_matches_model(stn: &Stn, n: usize, bounds: &[Bound], case: usize) {
    let edges = edges(bounds);
    for a in 0..n {
        let dist = shortest(n, &edges, a, n - 1);
        for (b, want) in dist.iter().enumerate() {
            let want = want.map_or(INFINITY, Duration);
            assert_eq!(stn.distance(p(a), p(b)).unwrap(), want, "case {case}: d[{a}][{b}] of {bounds:?}");
        }
        let w = stn.window(p(a)).unwrap();
        assert_eq!(w.latest.0, stn.distance(p(0), p(a)).unwrap().0, "case {case}: latest of {a}");
        let back = stn.distance(p(a), p(0)).unwrap();
        let earliest = if back == INFINITY { i64::MIN } else { -back.0 };
        assert_eq!(w.earliest.0, earliest, "case {case}: earliest of {a}");
    }
}

/// A random constraint among `n` points: around `schedule` when given (so it holds there), else free.
fn random_bound(rng: &mut Rng, n: usize, schedule: Option<&[i64]>) -> Bound {
    let from = rng.range(0, n as i64 - 1) as usize;
    let to = if rng.chance(5) { from } else { rng.range(0, n as i64 - 1) as usize };
    let (lo, hi) = match schedule {
        Some(t) => {
            let gap = t[to] - t[from];
            (gap - rng.range(0, 30), gap + rng.range(0, 30))
        }
        None => {
            let lo = rng.range(-40, 40);
            (lo, lo + rng.range(0, 25))
        }
    };
    let lo = if rng.chance(15) { NEG_INFINITY } else { Duration(lo) };
    let hi = if rng.chance(15) { INFINITY } else { Duration(hi) };
    Bound { from, to, lo, hi }
}

/// Adds `bounds` to a cleared network of `n` points and closes it.
fn build(stn: &mut Stn, n: usize, bounds: &[Bound]) -> Result<(), StnError> {
    stn.clear();
    for i in 1..n {
        assert_eq!(stn.add_point().unwrap(), p(i));
    }
    for b in bounds {
        stn.add_constraint(p(b.from), p(b.to), b.lo, b.hi).unwrap();
    }
    stn.close()
}

#[test]
fn closure_tightening_and_inconsistency_agree_with_bellman_ford() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut stn = boxed();
    let mut reference = boxed();
    let (mut consistent, mut inconsistent, mut tightened, mut refused) = (0, 0, 0, 0);
    for case in 0..400 {
        let n = rng.range(2, 20) as usize;
        let schedule: Vec<i64> = (0..n).map(|i| if i == 0 { 0 } else { rng.range(-50, 200) }).collect();
        let around = rng.chance(50);
        let m = rng.range(0, 3 * n as i64) as usize;
        let mut bounds: Vec<Bound> =
            (0..m).map(|_| random_bound(&mut rng, n, around.then_some(schedule.as_slice()))).collect();
        if around && rng.chance(30) {
            bounds.push(random_bound(&mut rng, n, None)); // may break the schedule
        }
        stn.clear();
        for _ in 1..n {
            stn.add_point().unwrap();
        }
        // A constraint that contradicts itself is refused at once, and only then.
        bounds.retain(|b| match stn.add_constraint(p(b.from), p(b.to), b.lo, b.hi) {
            Ok(()) => true,
            Err(StnError::Inconsistent { constraint }) => {
                assert!(b.from == b.to && (b.lo.0 > 0 || b.hi.0 < 0), "case {case}: refused {b:?}");
                assert_eq!(constraint, Constraint { from: p(b.from), to: p(b.to) });
                false
            }
            Err(e) => panic!("case {case}: {e:?}"),
        });
        let before = matrix(&stn);
        let was_closed = stn.is_closed();
        let negative = has_negative_cycle(n, &edges(&bounds));
        match stn.close() {
            Ok(()) => {
                assert!(!negative, "case {case}: closure missed a negative cycle in {bounds:?}");
                consistent += 1;
            }
            Err(StnError::Inconsistent { constraint: Constraint { from, to } }) => {
                assert!(negative, "case {case}: no negative cycle in {bounds:?}");
                assert_eq!(matrix(&stn), before, "case {case}: a failed closure changed the matrix");
                assert_eq!(stn.is_closed(), was_closed);
                // The named edge is one of the network's, and a negative closed walk runs through it.
                let (u, v) = (from.index(), to.index());
                let w = before[u * n + v];
                assert_ne!(w, INFINITY, "case {case}: named ({u}, {v}), not an edge");
                let back = shortest(n, &edges(&bounds), v, n - 1)[u];
                assert!(back.is_some_and(|b| w.0 + b < 0), "case {case}: ({u}, {v}) is on no negative cycle");
                inconsistent += 1;
                continue;
            }
            Err(e) => panic!("case {case}: {e:?}"),
        }
        assert!(stn.is_closed());
        assert_matches_model(&stn, n, &bounds, case);

        // Incremental tightening: as the model says, and the same matrix as a closure from scratch.
        for _ in 0..4 {
            let near = rng.chance(50);
            let extra = random_bound(&mut rng, n, near.then_some(schedule.as_slice()));
            let before = matrix(&stn);
            let mut with = bounds.clone();
            with.push(extra);
            let negative = has_negative_cycle(n, &edges(&with));
            match stn.tighten(p(extra.from), p(extra.to), extra.lo, extra.hi) {
                Ok(t) => {
                    assert!(!negative, "case {case}: tightening by {extra:?} missed a negative cycle");
                    build(&mut reference, n, &with).unwrap();
                    let after = matrix(&stn);
                    assert_eq!(after, matrix(&reference), "case {case}: tightening by {extra:?} != re-closure");
                    assert_matches_model(&stn, n, &with, case);
                    let changed = before.iter().zip(&after).filter(|(x, y)| x != y).count();
                    assert_eq!(t.entries as usize, changed, "case {case}: entries changed");
                    for i in 0..n {
                        let moved = before[i] != after[i] || before[i * n] != after[i * n];
                        assert_eq!(t.moved.contains(p(i)), moved, "case {case}: window of {i} moved?");
                    }
                    bounds = with;
                    tightened += 1;
                }
                Err(StnError::Inconsistent { constraint }) => {
                    assert!(negative, "case {case}: refused {extra:?} without a negative cycle");
                    assert_eq!(constraint, Constraint { from: p(extra.from), to: p(extra.to) });
                    assert_eq!(matrix(&stn), before, "case {case}: a failed tightening changed the matrix");
                    assert!(stn.is_closed());
                    refused += 1;
                }
                Err(e) => panic!("case {case}: {e:?}"),
            }
        }
        // A constraint recorded on the closed network and a full closure agree with the model too.
        let extra = random_bound(&mut rng, n, Some(&schedule));
        stn.add_constraint(p(extra.from), p(extra.to), extra.lo, extra.hi).unwrap();
        bounds.push(extra);
        let negative = has_negative_cycle(n, &edges(&bounds));
        assert_eq!(stn.close().is_err(), negative, "case {case}: re-closure after {extra:?}");
        if !negative {
            assert_matches_model(&stn, n, &bounds, case);
        }
    }
    // The generator exercises every branch, each a fair number of times.
    println!("consistent {consistent}, inconsistent {inconsistent}, tightened {tightened}, refused {refused}");
    for (what, count) in
        [("consistent", consistent), ("inconsistent", inconsistent), ("tightened", tightened), ("refused", refused)]
    {
        assert!(count >= 50, "only {count} {what} cases");
    }
}

/// A plan-shaped network at capacity: (N - 1) / 2 steps, each a start and an end point with a duration
/// in [10, 12] s, each step after the previous one ends (a chain, the worst case for propagation), all
/// inside a horizon.
fn plan_network(stn: &mut Stn) -> (usize, Vec<(Point, Point)>) {
    let s = |x: i64| Duration(x * 1_000_000);
    stn.clear();
    let steps = (MAX_TIME_POINTS - 1) / 2;
    let mut points = Vec::new();
    let mut prev = Point::ORIGIN;
    for _ in 0..steps {
        let (start, end) = (stn.add_point().unwrap(), stn.add_point().unwrap());
        stn.add_constraint(Point::ORIGIN, start, s(0), INFINITY).unwrap();
        stn.add_constraint(start, end, s(10), s(12)).unwrap();
        stn.add_constraint(prev, start, s(0), INFINITY).unwrap();
        points.push((start, end));
        prev = end;
    }
    stn.add_constraint(Point::ORIGIN, prev, s(0), s(12 * steps as i64)).unwrap();
    (steps, points)
}

#[test]
fn closure_cost_at_capacity() {
    let mut stn = boxed();
    let (steps, points) = plan_network(&mut stn);
    let t0 = Instant::now();
    stn.close().unwrap();
    let close = t0.elapsed();
    // Step k starts in [10 k, 2 steps + 10 k] s: after k shortest steps, and early enough for the rest to
    // fit the 12 steps s horizon at their shortest.
    let sec = 1_000_000;
    let slack = 2 * steps as i64;
    for (k, &(start, _)) in points.iter().enumerate() {
        let w = stn.window(start).unwrap();
        assert_eq!((w.earliest.0, w.latest.0), (10 * sec * k as i64, (slack + 10 * k as i64) * sec), "step {k}");
    }
    // The first step is observed to take 12 s: every later step starts 2 s later at the earliest, and the
    // first must start 2 s earlier at the latest: every window moves.
    let (s0, e0) = points[0];
    let t1 = Instant::now();
    let moved = stn.tighten(s0, e0, Duration(12 * sec), Duration(12 * sec)).unwrap();
    let tighten = t1.elapsed();
    assert_eq!(moved.moved.len(), 2 * steps);
    assert_eq!(stn.window(s0).unwrap().latest.0, (slack - 2) * sec);
    for (k, &(start, _)) in points.iter().enumerate().skip(1) {
        let w = stn.window(start).unwrap();
        assert_eq!((w.earliest.0, w.latest.0), ((10 * k as i64 + 2) * sec, (slack + 10 * k as i64) * sec), "step {k}");
    }
    let mut reference = boxed();
    plan_network(&mut reference);
    reference.add_constraint(s0, e0, Duration(12 * sec), Duration(12 * sec)).unwrap();
    reference.close().unwrap();
    assert_eq!(matrix(&stn), matrix(&reference));

    // A dense random network at capacity: a schedule-consistent constraint between every few pairs.
    let mut rng = Rng(42);
    let n = MAX_TIME_POINTS;
    let schedule: Vec<i64> = (0..n).map(|i| if i == 0 { 0 } else { rng.range(0, 1_000_000) }).collect();
    let mut dense = boxed();
    for _ in 1..n {
        dense.add_point().unwrap();
    }
    for _ in 0..8 * n {
        let (a, b) = (rng.range(0, n as i64 - 1) as usize, rng.range(0, n as i64 - 1) as usize);
        let gap = schedule[b] - schedule[a];
        dense
            .add_constraint(p(a), p(b), Duration(gap - rng.range(0, 1000)), Duration(gap + rng.range(0, 1000)))
            .unwrap();
    }
    let t2 = Instant::now();
    dense.close().unwrap();
    let random = t2.elapsed();
    assert!(dense.window(p(n - 1)).unwrap().contains(gotcha_core::time::Time(schedule[n - 1])));

    // The same pairs with upper bounds only: no negative edge, so the consistency check stops after one
    // round and the time is Floyd-Warshall's alone.
    let mut upper = boxed();
    for _ in 1..n {
        upper.add_point().unwrap();
    }
    for _ in 0..8 * n {
        let (a, b) = (rng.range(0, n as i64 - 1) as usize, rng.range(0, n as i64 - 1) as usize);
        upper.add_constraint(p(a), p(b), NEG_INFINITY, Duration(rng.range(0, 1000))).unwrap();
    }
    let t3 = Instant::now();
    upper.close().unwrap();
    let floyd = t3.elapsed();
    assert!(upper.window(p(1)).unwrap().latest.0 < 1000 * n as i64);

    println!("STN N = {n}: {} bytes ({} of matrix)", size_of::<Stn>(), 8 * n * n);
    println!("  closure of a {steps}-step chain: {close:?}; one tightening of it: {tighten:?}");
    println!("  closure of a random network ({} constraints): {random:?}", 8 * n);
    println!("  closure of a random network without negative edges (Floyd-Warshall alone): {floyd:?}");
}
