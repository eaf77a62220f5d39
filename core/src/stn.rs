//! The simple temporal network (Dechter, Meiri & Pearl 1991) behind flexible timeline plans.
//!
//! A network has time points `0..n` (point 0 is the origin: plan start, or the "now" a dispatcher measures
//! from) and constraints `lo <= t(to) - t(from) <= hi`. Each constraint is two edges of a distance graph:
//! `from -> to` of weight `hi` and `to -> from` of weight `-lo`. The network is kept as the N x N matrix
//! `d` of the tightest known upper bounds, `t(j) - t(i) <= d[i][j]`; [`i64::MAX`] stands for "no bound".
//! Once the matrix is *closed* (all-pairs shortest paths), `d[i][j]` is the tightest bound the constraints
//! imply, the window of point `p` relative to the origin is `[-d[p][0], d[0][p]]`, and the network is
//! consistent (has a schedule) exactly when the distance graph has no negative cycle.
//!
//! Operations and their cost, `n` the current number of points:
//! - [`Stn::add_point`], [`Stn::add_constraint`] record without propagating: O(n) and O(1).
//! - [`Stn::close`] checks consistency first, with a Bellman-Ford pass over the matrix from a virtual source
//!   (O(n^2) per round, at most n rounds, stopping at the first round that changes nothing; rounds
//!   alternate direction so a chain of points converges in one or two whatever order it was added in), and
//!   only then runs Floyd-Warshall in place (exactly n^3 relaxations). Checking first is what lets a failed
//!   closure leave the matrix as it was without a second N x N copy.
//! - [`Stn::tighten`] adds one constraint to a closed network and keeps it closed in O(n^2): every pair
//!   `(i, j)` is updated through each new edge `a -> b`, `d[i][j] = min(d[i][j], d[i][a] + w + d[b][j])`,
//!   after checking in O(1) that the edge closes no negative cycle (`w + d[b][a] < 0`).
//!
//! Bytes per capacity N = [`MAX_TIME_POINTS`]: the matrix is 8 N^2 bytes, plus 18 N bytes of scratch for
//! the consistency check (an `i128` potential and a `u16` parent per point) and a few bytes of header:
//!
//! | profile | N | matrix | `size_of::<Stn>()` (x86_64) | closure, chain / dense | `tighten` |
//! |---|---:|---:|---:|---:|---:|
//! | default (flight) | 64 | 32 KiB | 33 936 | 0.03 ms / 0.26 ms | 6 us |
//! | ground | 512 | 2 MiB | 2 106 384 | 1.6 ms / 55-70 ms | 0.25 ms |
//!
//! Times are an x86_64 host in release mode, from `closure_cost_at_capacity` in `core/tests/stn_props.rs`
//! (`cargo test -p gotcha-core --release --test stn_props -- --nocapture closure_cost`): "chain" is a
//! plan-shaped network of (N - 1) / 2 steps in sequence (Floyd-Warshall skips the many pairs not yet
//! related), "dense" 8 N random constraints (all N^3 relaxations, about 0.4-0.5 ns each, plus the consistency
//! check's rounds). Place a network in static or zeroed memory (see [`crate::Zeroable`]), not on a small
//! stack.
//!
//! Bounds are integer microseconds ([`Duration`]), finite ones at most [`MAX_BOUND`] (100 years) in
//! magnitude: then no shortest path or sum of two of them can overflow an `i64` (a compile-time check ties
//! this to [`MAX_TIME_POINTS`]). The arithmetic saturates anyway, except in Floyd-Warshall's inner loop,
//! which relies on that bound and wraps (never panics) for speed. [`INFINITY`] as an upper bound and
//! [`NEG_INFINITY`] as a lower bound mean "unbounded".

use crate::limits::{Limit, MAX_TIME_POINTS};
use crate::time::{Duration, Time, UNITS_PER_SECOND};
use core::fmt;

/// The matrix entry for "no path": no upper bound.
const INF: i64 = i64::MAX;
/// No parent in the consistency check's shortest-path forest.
const NO_PARENT: u16 = u16::MAX;
/// Words of a [`PointSet`].
const SET_WORDS: usize = MAX_TIME_POINTS.div_ceil(64);

/// An upper bound meaning "unbounded".
pub const INFINITY: Duration = Duration(i64::MAX);
/// A lower bound meaning "unbounded".
pub const NEG_INFINITY: Duration = Duration(i64::MIN);
/// The largest magnitude of a finite bound: 100 Julian years, far beyond any mission.
pub const MAX_BOUND: Duration = Duration(36_525 * 86_400 * UNITS_PER_SECOND);

// A finite entry is a shortest simple path, at most (N - 1) * MAX_BOUND in magnitude; the largest sum
// formed (in `tighten`, two entries and an edge) stays below (2N - 1) * MAX_BOUND. Keep that in an i64.
const _: () = assert!(4 * (MAX_TIME_POINTS as i64) <= i64::MAX / MAX_BOUND.0);
// Points are numbered in a u16, and `NO_PARENT` is not one of them.
const _: () = assert!(MAX_TIME_POINTS < u16::MAX as usize);

/// A time point of one network, numbered in the order [`Stn::add_point`] returned it.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct Point(pub u16);

impl Point {
    /// The origin every window is measured from.
    pub const ORIGIN: Point = Point(0);

    /// The point's row in the distance matrix.
    pub const fn index(self) -> usize {
        self.0 as usize
    }
}

/// A constraint between two points, named by its endpoints: it bounds `t(to) - t(from)`. The bounds stated
/// between the same two points intersect, so the pair is what identifies a constraint of the network.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Constraint {
    pub from: Point,
    pub to: Point,
}

/// Why a network operation failed. Every failing operation leaves the network as it was.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[non_exhaustive]
pub enum StnError {
    /// [`MAX_TIME_POINTS`] points exist already (`Limit::TimePoints`).
    LimitReached(Limit),
    /// The point is not one of this network's (from another network, or from before a `clear`).
    UnknownPoint(Point),
    /// A finite bound beyond [`MAX_BOUND`], an infinite upper bound given as a lower one or the reverse.
    OutOfRange,
    /// [`Stn::tighten`] needs a closed network: call [`Stn::close`] after [`Stn::add_constraint`].
    NotClosed,
    /// The constraints admit no schedule (the distance graph has a negative cycle). From
    /// [`Stn::add_constraint`] and [`Stn::tighten`], `constraint` is the one being added; from
    /// [`Stn::close`], it is an edge on a negative cycle: `t(to) - t(from) <= d[from][to]` as the matrix
    /// held it, i.e. a stated constraint if the network had never been closed, else possibly a bound
    /// implied by constraints of an earlier closure.
    Inconsistent { constraint: Constraint },
}

impl From<Limit> for StnError {
    fn from(l: Limit) -> Self {
        StnError::LimitReached(l)
    }
}

impl fmt::Display for StnError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StnError::LimitReached(l) => write!(f, "capacity exceeded: {l}"),
            StnError::UnknownPoint(p) => write!(f, "unknown time point {}", p.0),
            StnError::OutOfRange => write!(f, "temporal bound out of range (at most {MAX_BOUND} s)"),
            StnError::NotClosed => f.write_str("temporal network not closed"),
            StnError::Inconsistent { constraint: c } => {
                write!(f, "temporal network inconsistent at the constraint from point {} to {}", c.from.0, c.to.0)
            }
        }
    }
}

/// Where a point can be, relative to the origin, in a closed network.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Window {
    /// `Time(i64::MIN)` when nothing bounds the point from below.
    pub earliest: Time,
    /// [`Time::MAX`] when nothing bounds the point from above.
    pub latest: Time,
}

impl Window {
    /// Whether `t` is inside the window (bounds included).
    pub fn contains(&self, t: Time) -> bool {
        self.earliest <= t && t <= self.latest
    }
}

/// A set of points of one network, in a fixed bitmap.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct PointSet {
    words: [u64; SET_WORDS],
}

impl PointSet {
    pub const EMPTY: PointSet = PointSet { words: [0; SET_WORDS] };

    pub fn contains(&self, p: Point) -> bool {
        self.words.get(p.index() / 64).is_some_and(|w| (w >> (p.index() % 64)) & 1 == 1)
    }

    pub fn len(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.words.iter().all(|&w| w == 0)
    }

    /// The points in increasing order.
    pub fn iter(&self) -> impl Iterator<Item = Point> + '_ {
        (0..MAX_TIME_POINTS).filter_map(|i| u16::try_from(i).ok()).map(Point).filter(|&p| self.contains(p))
    }

    fn insert(&mut self, index: usize) {
        if let Some(w) = self.words.get_mut(index / 64) {
            *w |= 1 << (index % 64);
        }
    }
}

impl Default for PointSet {
    fn default() -> Self {
        PointSet::EMPTY
    }
}

/// What a successful [`Stn::tighten`] changed.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub struct Tightened {
    /// Matrix entries that became tighter (0: the constraint was already implied).
    pub entries: u32,
    /// Points whose window relative to the origin moved: what a dispatcher re-checks.
    pub moved: PointSet,
}

/// A simple temporal network of at most [`MAX_TIME_POINTS`] points. See the module documentation.
#[derive(Debug)]
pub struct Stn {
    /// `d[i][j]`: the tightest known upper bound on `t(j) - t(i)`, [`INF`] for none. Only the top-left
    /// `n x n` block is meaningful; [`Stn::add_point`] initialises a point's row and column.
    d: [[i64; MAX_TIME_POINTS]; MAX_TIME_POINTS],
    /// The consistency check's shortest distances from a virtual source. `i128`: on an inconsistent
    /// network they keep falling, over walks of up to N^2 edges, which an `i64` might not hold.
    potential: [i128; MAX_TIME_POINTS],
    /// The consistency check's shortest-path forest ([`NO_PARENT`] at roots).
    parent: [u16; MAX_TIME_POINTS],
    /// Points besides the origin (so that all-zero memory is the same as [`Stn::new`]).
    added: u16,
    /// Constraints were added since the last closure.
    dirty: bool,
}

// SAFETY: every field is an integer, a bool or an array of those, and all-zero is exactly `Stn::new()`.
unsafe impl crate::Zeroable for Stn {}

impl Default for Stn {
    fn default() -> Self {
        Self::new()
    }
}

/// The edge weights of `lo <= t(to) - t(from) <= hi`: `(from -> to, to -> from)`, `None` for no edge.
fn weights(lo: Duration, hi: Duration) -> Result<(Option<i64>, Option<i64>), StnError> {
    let finite = |x: Duration| -MAX_BOUND.0 <= x.0 && x.0 <= MAX_BOUND.0;
    let up = match hi {
        INFINITY => None,
        _ if finite(hi) => Some(hi.0),
        _ => return Err(StnError::OutOfRange),
    };
    let down = match lo {
        NEG_INFINITY => None,
        _ if finite(lo) => Some(-lo.0),
        _ => return Err(StnError::OutOfRange),
    };
    Ok((up, down))
}

impl Stn {
    /// An empty network: the origin alone, closed.
    pub const fn new() -> Self {
        Stn {
            d: [[0; MAX_TIME_POINTS]; MAX_TIME_POINTS],
            potential: [0; MAX_TIME_POINTS],
            parent: [0; MAX_TIME_POINTS],
            added: 0,
            dirty: false,
        }
    }

    /// Back to the origin alone, in O(1): rows and columns are initialised as points are added.
    pub fn clear(&mut self) {
        self.added = 0;
        self.dirty = false;
        if let Some(origin) = self.d.first_mut().and_then(|row| row.first_mut()) {
            *origin = 0;
        }
    }

    /// The number of points, the origin included.
    pub fn points(&self) -> usize {
        usize::from(self.added) + 1
    }

    /// Whether every entry is the tightest bound the constraints imply: no constraint was added by
    /// [`Stn::add_constraint`] since the last [`Stn::close`].
    pub fn is_closed(&self) -> bool {
        !self.dirty
    }

    /// A new point, unconstrained (a closed network stays closed). O(n).
    ///
    /// # Errors
    /// [`StnError::LimitReached`] when [`MAX_TIME_POINTS`] points exist.
    pub fn add_point(&mut self) -> Result<Point, StnError> {
        let p = self.points();
        if p >= MAX_TIME_POINTS {
            return Err(StnError::LimitReached(Limit::TimePoints));
        }
        let id = u16::try_from(p).map_err(|_| StnError::LimitReached(Limit::TimePoints))?;
        for (i, row) in self.d.iter_mut().enumerate().take(p + 1) {
            if let Some(x) = row.get_mut(p) {
                *x = if i == p { 0 } else { INF };
            }
        }
        if let Some(row) = self.d.get_mut(p) {
            row.iter_mut().take(p).for_each(|x| *x = INF);
        }
        self.added = id;
        Ok(Point(id))
    }

    /// Records `lo <= t(to) - t(from) <= hi` without propagating it: O(1). Call [`Stn::close`] before reading
    /// windows. Use [`INFINITY`] / [`NEG_INFINITY`] for a missing bound.
    ///
    /// # Errors
    /// [`StnError::UnknownPoint`], [`StnError::OutOfRange`], and [`StnError::Inconsistent`] naming this
    /// constraint when it contradicts itself (`lo > hi`, or `from == to` without `lo <= 0 <= hi`); inconsistency
    /// with the other constraints is found by [`Stn::close`].
    pub fn add_constraint(&mut self, from: Point, to: Point, lo: Duration, hi: Duration) -> Result<(), StnError> {
        let (a, b, up, down) = self.check(from, to, lo, hi)?;
        if a == b {
            return Ok(());
        }
        for (i, j, w) in [(a, b, up), (b, a, down)] {
            if let Some(w) = w
                && let Some(x) = self.d.get_mut(i).and_then(|row| row.get_mut(j))
                && w < *x
            {
                *x = w;
                self.dirty = true;
            }
        }
        Ok(())
    }

    /// Validates a constraint: its point indices and edge weights.
    fn check(
        &self,
        from: Point,
        to: Point,
        lo: Duration,
        hi: Duration,
    ) -> Result<(usize, usize, Option<i64>, Option<i64>), StnError> {
        let (a, b) = (self.index(from)?, self.index(to)?);
        let (up, down) = weights(lo, hi)?;
        let inconsistent = StnError::Inconsistent { constraint: Constraint { from, to } };
        if lo > hi || (a == b && (lo.0 > 0 || hi.0 < 0)) {
            return Err(inconsistent);
        }
        Ok((a, b, up, down))
    }

    fn index(&self, p: Point) -> Result<usize, StnError> {
        if p.index() < self.points() { Ok(p.index()) } else { Err(StnError::UnknownPoint(p)) }
    }

    fn entry(&self, i: usize, j: usize) -> i64 {
        self.d.get(i).and_then(|row| row.get(j)).copied().unwrap_or(INF)
    }

    /// Makes every entry the tightest implied bound: a consistency check, then Floyd-Warshall, O(n^3).
    /// Does nothing on a closed network.
    ///
    /// # Errors
    /// [`StnError::Inconsistent`] naming an edge on a negative cycle (see there); the matrix is then
    /// unchanged, and the network still not closed.
    pub fn close(&mut self) -> Result<(), StnError> {
        if !self.dirty {
            return Ok(());
        }
        if let Some(constraint) = self.negative_cycle() {
            return Err(StnError::Inconsistent { constraint });
        }
        let n = self.points();
        let rows = self.d.get_mut(..n).unwrap_or_default();
        for k in 0..n {
            // Row k does not change in round k (d[k][k] = 0 on a consistent network), so it is read in
            // place while the other rows are written.
            let Some((head, tail)) = rows.split_at_mut_checked(k) else { break };
            let Some((row_k, tail)) = tail.split_first_mut() else { break };
            let row_k = row_k.get(..n).unwrap_or_default();
            for row in head.iter_mut().chain(tail.iter_mut()).take(n - 1) {
                let dik = row.get(k).copied().unwrap_or(INF);
                if dik == INF {
                    continue;
                }
                for (dij, &dkj) in row.iter_mut().zip(row_k) {
                    // Finite entries are at most (n - 1) * MAX_BOUND in magnitude (see MAX_BOUND), so the sum
                    // cannot overflow; `wrapping_add` is panic-free and, in this n^3 loop, 2-3x cheaper than
                    // `saturating_add`.
                    let via = if dkj == INF { INF } else { dik.wrapping_add(dkj) };
                    *dij = (*dij).min(via);
                }
            }
        }
        self.dirty = false;
        Ok(())
    }

    /// Bellman-Ford from a virtual source joined to every point by a zero edge, over the matrix's edges:
    /// `None` if there is no negative cycle, else an edge on one. Writes only the scratch arrays.
    fn negative_cycle(&mut self) -> Option<Constraint> {
        let n = self.points();
        let rows = self.d.get(..n).unwrap_or_default();
        let potential = self.potential.get_mut(..n).unwrap_or_default();
        let parent = self.parent.get_mut(..n).unwrap_or_default();
        potential.fill(0);
        parent.fill(NO_PARENT);
        // After round r every potential is at most the weight of any path of r + 2 edges from the source,
        // so after n - 1 rounds it is at most that of every simple path: a network without a negative
        // cycle has converged, and one more round that still lowers a potential proves a negative cycle.
        let mut last = 0;
        for round in 0..n {
            let mut relaxed = None;
            for step in 0..n {
                let u = if round % 2 == 0 { step } else { n - 1 - step };
                let (Some(row), Some(&pu), Ok(parent_u)) = (rows.get(u), potential.get(u), u16::try_from(u)) else {
                    continue;
                };
                for (v, ((&w, pv), par)) in row.iter().zip(potential.iter_mut()).zip(parent.iter_mut()).enumerate() {
                    if w != INF && pu + i128::from(w) < *pv {
                        *pv = pu + i128::from(w);
                        *par = parent_u;
                        relaxed = Some(v);
                    }
                }
            }
            // A round that lowers nothing: converged, no negative cycle.
            last = relaxed?;
        }
        // `last` was lowered in round n, below the weight of every simple path from the source. Its parent
        // chain cannot end at a root: the chain would be such a simple path, weighing at most `last`'s
        // potential (a parent's potential only falls after the child's was set). So n steps up the chain
        // land on a cycle of the parent forest, and every such cycle is negative.
        let mut v = last;
        for _ in 0..n {
            match parent.get(v) {
                Some(&p) if p != NO_PARENT => v = usize::from(p),
                _ => {
                    v = last; // Unreachable by the argument above; name the last relaxed edge instead.
                    break;
                }
            }
        }
        let from = *parent.get(v)?;
        Some(Constraint { from: Point(from), to: Point(u16::try_from(v).ok()?) })
    }

    /// Adds `lo <= t(to) - t(from) <= hi` to a closed network and keeps it closed, in O(n^2) instead of a
    /// closure's O(n^3): what a dispatcher does with an observed start or end (`lo == hi`, from the origin).
    ///
    /// # Errors
    /// [`StnError::NotClosed`], [`StnError::UnknownPoint`], [`StnError::OutOfRange`], and
    /// [`StnError::Inconsistent`] naming this constraint when the network cannot take it; checked before
    /// any write, so the network is then unchanged.
    pub fn tighten(&mut self, from: Point, to: Point, lo: Duration, hi: Duration) -> Result<Tightened, StnError> {
        if self.dirty {
            return Err(StnError::NotClosed);
        }
        let (a, b, up, down) = self.check(from, to, lo, hi)?;
        let mut result = Tightened::default();
        if a == b {
            return Ok(result);
        }
        // Edge a -> b closes a negative cycle iff w + d[b][a] < 0. After the first edge is in, the second
        // sees d[a][b] = min(d[a][b], hi), so checking against the old matrix and lo <= hi covers both.
        let closes_cycle = |w: Option<i64>, back: i64| w.is_some_and(|w| back != INF && w + back < 0);
        if closes_cycle(up, self.entry(b, a)) || closes_cycle(down, self.entry(a, b)) {
            return Err(StnError::Inconsistent { constraint: Constraint { from, to } });
        }
        for (i, j, w) in [(a, b, up), (b, a, down)] {
            if let Some(w) = w
                && w < self.entry(i, j)
            {
                self.relax_through(i, j, w, &mut result);
            }
        }
        Ok(result)
    }

    /// `d[i][j] = min(d[i][j], d[i][a] + w + d[b][j])` for every pair, on a closed network that the new
    /// edge `a -> b` keeps consistent. Only rows `i` with `d[i][a] + w < d[i][b]` and columns `j` with
    /// `w + d[b][j] < d[a][j]` can change (a pair that improves improves both, by the triangle
    /// inequalities of the closed matrix), so the update costs O(n) plus their product, not O(n^2):
    /// fixing a dispatched step's start moves few bounds.
    fn relax_through(&mut self, a: usize, b: usize, w: i64, result: &mut Tightened) {
        let n = self.points();
        let mut rows: heapless::Vec<(u16, i64), MAX_TIME_POINTS> = heapless::Vec::new();
        let mut cols: heapless::Vec<(u16, i64), MAX_TIME_POINTS> = heapless::Vec::new();
        // Rows through column `a` and `b` of each row; columns along rows `a` and `b` (one pass each).
        for (k, row) in self.d.iter().take(n).enumerate() {
            let (Some(&dka), Some(&dkb)) = (row.get(a), row.get(b)) else { continue };
            // Finite terms (the edge's weight is): the sum stays within the module's bound.
            if dka != INF && dka.wrapping_add(w) < dkb {
                let _ = rows.push((k as u16, dka.wrapping_add(w)));
            }
        }
        let (Some(row_a), Some(row_b)) = (self.d.get(a), self.d.get(b)) else { return };
        for (k, (&dak, &dbk)) in row_a.iter().zip(row_b).take(n).enumerate() {
            if dbk != INF && w.wrapping_add(dbk) < dak {
                let _ = cols.push((k as u16, dbk));
            }
        }
        // A point's window relative to the origin is row 0 or column 0 (never both: d[0][0] cannot fall
        // on a consistent network); noted apart, so that the product's loop only relaxes.
        let zero_col = cols.first().filter(|&&(j, _)| j == 0).map(|&(_, db0)| db0);
        let mut entries = 0u32;
        for &(i, through) in &rows {
            let Some(row) = self.d.get_mut(usize::from(i)) else { continue };
            if i == 0 {
                for &(j, dbj) in &cols {
                    if row.get(usize::from(j)).is_some_and(|&d0j| through.wrapping_add(dbj) < d0j) {
                        result.moved.insert(usize::from(j));
                    }
                }
            } else if zero_col.is_some_and(|db0| row.first().is_some_and(|&di0| through.wrapping_add(db0) < di0)) {
                result.moved.insert(usize::from(i));
            }
            entries += Self::relax_row(row, through, &cols);
        }
        result.entries = result.entries.saturating_add(entries);
    }

    /// `row[j] = min(row[j], through + d_bj)` for each column `(j, d_bj)`; how many entries fell. Both terms
    /// are finite: the sum stays within the bound the module keeps every sum in.
    fn relax_row(row: &mut [i64; MAX_TIME_POINTS], through: i64, cols: &[(u16, i64)]) -> u32 {
        let mut fell = 0;
        for &(j, dbj) in cols {
            if let Some(dij) = row.get_mut(usize::from(j)) {
                let via = through.wrapping_add(dbj);
                if via < *dij {
                    *dij = via;
                    fell += 1;
                }
            }
        }
        fell
    }

    /// The tightest upper bound on `t(b) - t(a)` ([`INFINITY`] for none): implied by all constraints once
    /// closed, else the tightest stated one (or implied by an earlier closure).
    ///
    /// # Errors
    /// [`StnError::UnknownPoint`].
    pub fn distance(&self, a: Point, b: Point) -> Result<Duration, StnError> {
        Ok(Duration(self.entry(self.index(a)?, self.index(b)?)))
    }

    /// `(lo, hi)` with `lo <= t(b) - t(a) <= hi`, [`NEG_INFINITY`] / [`INFINITY`] where unbounded: e.g. an
    /// action's duration bounds between its start and end points. Tightest once closed.
    ///
    /// # Errors
    /// [`StnError::UnknownPoint`].
    pub fn bounds(&self, a: Point, b: Point) -> Result<(Duration, Duration), StnError> {
        let back = self.entry(self.index(b)?, self.index(a)?);
        let lo = if back == INF { NEG_INFINITY } else { Duration(back.saturating_neg()) };
        Ok((lo, self.distance(a, b)?))
    }

    /// Where `p` can be, relative to the origin: `[-d[p][0], d[0][p]]`. Tightest once closed.
    ///
    /// # Errors
    /// [`StnError::UnknownPoint`].
    pub fn window(&self, p: Point) -> Result<Window, StnError> {
        let (lo, hi) = self.bounds(Point::ORIGIN, p)?;
        Ok(Window { earliest: Time(lo.0), latest: Time(hi.0) })
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::boxed::Box;
    use std::string::ToString;
    use std::vec::Vec;

    fn boxed() -> Box<Stn> {
        // SAFETY: `Stn` is `Zeroable`: all-zero memory is `Stn::new()`.
        unsafe { Box::<Stn>::new_zeroed().assume_init() }
    }

    fn s(x: i64) -> Duration {
        Duration(x * UNITS_PER_SECOND)
    }

    fn t(x: i64) -> Time {
        Time(x * UNITS_PER_SECOND)
    }

    /// The paper's example: a picture after a pan-tilt move, both inside a 100 s horizon.
    fn camera(stn: &mut Stn) -> [Point; 4] {
        let [ps, pe, cs, ce] = [(); 4].map(|()| stn.add_point().unwrap());
        let o = Point::ORIGIN;
        stn.add_constraint(o, ps, s(0), INFINITY).unwrap();
        stn.add_constraint(ps, pe, s(5), s(10)).unwrap(); // pointing takes 5 to 10 s
        stn.add_constraint(pe, cs, s(0), INFINITY).unwrap(); // the picture after the pointing
        stn.add_constraint(cs, ce, s(1), s(199)).unwrap();
        stn.add_constraint(o, ce, NEG_INFINITY, s(100)).unwrap(); // horizon
        [ps, pe, cs, ce]
    }

    #[test]
    fn a_new_network_is_the_origin_alone_and_zeroed_memory_is_new() {
        let stn = boxed();
        assert_eq!(stn.points(), 1);
        assert!(stn.is_closed());
        assert_eq!(stn.window(Point::ORIGIN).unwrap(), Window { earliest: Time::ZERO, latest: Time::ZERO });
        assert_eq!(stn.window(Point(1)), Err(StnError::UnknownPoint(Point(1))));
        // `Stn::new()` returns the network by value: in the ground profile that is megabytes, more than a
        // test thread's default stack when the build does not optimise the move away.
        let fresh = std::thread::Builder::new()
            .stack_size(4 * core::mem::size_of::<Stn>())
            .spawn(|| {
                let fresh = Stn::new();
                (fresh.points(), fresh.is_closed())
            })
            .unwrap()
            .join()
            .unwrap();
        assert_eq!(fresh, (1, true));
    }

    #[test]
    fn closure_gives_the_windows_of_the_camera_example() {
        let mut stn = boxed();
        let [ps, pe, cs, ce] = camera(&mut stn);
        assert!(!stn.is_closed());
        // Before closure, a window only shows what was stated directly.
        assert_eq!(stn.window(pe).unwrap().latest, Time::MAX);
        stn.close().unwrap();
        assert!(stn.is_closed());
        assert_eq!(stn.window(ps).unwrap(), Window { earliest: t(0), latest: t(94) });
        assert_eq!(stn.window(pe).unwrap(), Window { earliest: t(5), latest: t(99) });
        assert_eq!(stn.window(cs).unwrap(), Window { earliest: t(5), latest: t(99) });
        assert_eq!(stn.window(ce).unwrap(), Window { earliest: t(6), latest: t(100) });
        assert_eq!(stn.bounds(cs, ce).unwrap(), (s(1), s(95)));
        assert_eq!(stn.distance(ce, ps).unwrap(), s(-6));
        assert_eq!(stn.bounds(ps, Point::ORIGIN).unwrap(), (s(-94), s(0)));
    }

    #[test]
    fn tightening_an_observed_start_moves_the_later_windows() {
        let mut stn = boxed();
        let [ps, pe, cs, ce] = camera(&mut stn);
        stn.close().unwrap();
        // The pointing was observed to start at 20 s.
        let moved = stn.tighten(Point::ORIGIN, ps, s(20), s(20)).unwrap();
        assert_eq!(stn.window(ps).unwrap(), Window { earliest: t(20), latest: t(20) });
        assert_eq!(stn.window(pe).unwrap(), Window { earliest: t(25), latest: t(30) });
        assert_eq!(stn.window(cs).unwrap(), Window { earliest: t(25), latest: t(99) });
        assert_eq!(stn.window(ce).unwrap(), Window { earliest: t(26), latest: t(100) });
        assert_eq!(moved.moved.iter().collect::<Vec<_>>(), [ps, pe, cs, ce]);
        assert_eq!(moved.moved.len(), 4);
        assert!(moved.entries > 4);
        // Already implied: nothing changes.
        assert_eq!(stn.tighten(ps, ce, s(6), s(80)).unwrap(), Tightened::default());
        assert!(stn.is_closed());
    }

    #[test]
    fn an_impossible_observation_is_refused_and_changes_nothing() {
        let mut stn = boxed();
        let [ps, pe, _, ce] = camera(&mut stn);
        stn.close().unwrap();
        let before: Vec<_> = (0..5).flat_map(|i| (0..5).map(move |j| (i, j))).collect();
        let snapshot: Vec<_> = before.iter().map(|&(i, j)| stn.distance(Point(i), Point(j)).unwrap()).collect();
        // The pointing cannot end at 200 s: the picture must end by 100 s.
        let err = stn.tighten(Point::ORIGIN, pe, s(200), s(200)).unwrap_err();
        assert_eq!(err, StnError::Inconsistent { constraint: Constraint { from: Point::ORIGIN, to: pe } });
        // Nor take 11 s, nor a negative span.
        assert!(stn.tighten(ps, pe, s(11), s(12)).is_err());
        assert!(stn.tighten(ps, pe, s(3), s(2)).is_err());
        assert!(stn.tighten(ce, ce, s(1), s(2)).is_err());
        let after: Vec<_> = before.iter().map(|&(i, j)| stn.distance(Point(i), Point(j)).unwrap()).collect();
        assert_eq!(snapshot, after);
        assert_eq!(err.to_string(), "temporal network inconsistent at the constraint from point 0 to 2");
    }

    #[test]
    fn a_failed_closure_names_an_edge_of_the_cycle_and_changes_nothing() {
        let mut stn = boxed();
        let [ps, pe, cs, ce] = camera(&mut stn);
        let x = stn.add_point().unwrap(); // off the cycle
        stn.add_constraint(Point::ORIGIN, x, s(1), s(2)).unwrap();
        stn.add_constraint(Point::ORIGIN, ps, s(95), INFINITY).unwrap(); // 95 + 5 + 1 > 100
        let snapshot: Vec<_> = (0..6).map(|i| stn.window(Point(i)).unwrap()).collect();
        let Err(StnError::Inconsistent { constraint }) = stn.close() else { panic!("expected inconsistency") };
        // The one negative cycle (-1 s): o -> ce (100), ce -> cs (-1), cs -> pe (0), pe -> ps (-5), ps -> o (-95).
        let o = Point::ORIGIN;
        let negative = [(o, ce), (ce, cs), (cs, pe), (pe, ps), (ps, o)];
        let edge = (constraint.from, constraint.to);
        assert!(negative.contains(&edge), "{edge:?} is not an edge of the negative cycle");
        assert!(!stn.is_closed());
        assert_eq!(snapshot, (0..6).map(|i| stn.window(Point(i)).unwrap()).collect::<Vec<_>>());
        assert_eq!(stn.tighten(Point::ORIGIN, x, s(1), s(1)), Err(StnError::NotClosed));
    }

    #[test]
    fn bad_arguments_are_typed_errors() {
        let mut stn = boxed();
        let p = stn.add_point().unwrap();
        let o = Point::ORIGIN;
        assert_eq!(stn.add_constraint(o, Point(9), s(0), s(1)), Err(StnError::UnknownPoint(Point(9))));
        assert_eq!(stn.add_constraint(o, p, INFINITY, INFINITY), Err(StnError::OutOfRange));
        assert_eq!(stn.add_constraint(o, p, s(0), NEG_INFINITY), Err(StnError::OutOfRange));
        assert_eq!(stn.add_constraint(o, p, s(0), Duration(MAX_BOUND.0 + 1)), Err(StnError::OutOfRange));
        assert_eq!(stn.add_constraint(o, p, NEG_INFINITY, MAX_BOUND), Ok(()));
        assert_eq!(
            stn.add_constraint(o, p, s(2), s(1)),
            Err(StnError::Inconsistent { constraint: Constraint { from: o, to: p } })
        );
        assert_eq!(stn.add_constraint(p, p, s(0), s(1)), Ok(()));
        assert!(stn.add_constraint(p, p, s(-2), s(-1)).is_err());
        stn.close().unwrap();
        assert_eq!(stn.window(p).unwrap(), Window { earliest: Time(i64::MIN), latest: Time(MAX_BOUND.0) });
    }

    #[test]
    fn extreme_bounds_do_not_overflow() {
        let mut stn = boxed();
        let o = Point::ORIGIN;
        let mut prev = o;
        let pts: Vec<_> = (1..MAX_TIME_POINTS).map(|_| stn.add_point().unwrap()).collect();
        for &p in &pts {
            stn.add_constraint(prev, p, MAX_BOUND, MAX_BOUND).unwrap();
            prev = p;
        }
        stn.close().unwrap();
        let last = *pts.last().unwrap();
        let span = MAX_BOUND.0 * (MAX_TIME_POINTS as i64 - 1);
        assert_eq!(stn.window(last).unwrap(), Window { earliest: Time(span), latest: Time(span) });
        assert_eq!(stn.distance(last, o).unwrap(), Duration(-span));
        // And the most negative cycle possible is still found.
        let mut stn2 = boxed();
        let mut prev = o;
        for _ in 1..MAX_TIME_POINTS {
            let p = stn2.add_point().unwrap();
            stn2.add_constraint(prev, p, Duration(-MAX_BOUND.0), Duration(-MAX_BOUND.0)).unwrap();
            prev = p;
        }
        stn2.add_constraint(prev, o, Duration(-MAX_BOUND.0), Duration(-MAX_BOUND.0)).unwrap();
        assert!(matches!(stn2.close(), Err(StnError::Inconsistent { .. })));
    }

    #[test]
    fn capacity_runs_out_as_a_typed_error_and_clear_starts_over() {
        let mut stn = boxed();
        for i in 1..MAX_TIME_POINTS {
            assert_eq!(stn.add_point().unwrap(), Point(i as u16));
        }
        assert_eq!(stn.add_point(), Err(StnError::LimitReached(Limit::TimePoints)));
        let profile = crate::limits::PROFILE.name();
        assert_eq!(
            StnError::LimitReached(Limit::TimePoints).to_string().split(';').next(),
            Some(std::format!("capacity exceeded: MAX_TIME_POINTS = {MAX_TIME_POINTS} ({profile} profile").as_str())
        );
        stn.add_constraint(Point(1), Point(2), s(3), s(3)).unwrap();
        stn.clear();
        assert_eq!((stn.points(), stn.is_closed()), (1, true));
        let p = stn.add_point().unwrap();
        assert_eq!(p, Point(1));
        let q = stn.add_point().unwrap();
        // The old constraint between 1 and 2 is gone.
        assert_eq!(stn.bounds(p, q).unwrap(), (NEG_INFINITY, INFINITY));
    }

    #[test]
    fn point_sets_hold_what_was_inserted() {
        let mut set = PointSet::EMPTY;
        assert!(set.is_empty());
        set.insert(0);
        set.insert(MAX_TIME_POINTS - 1);
        set.insert(MAX_TIME_POINTS); // out of range: ignored
        assert_eq!(set.iter().collect::<Vec<_>>(), [Point(0), Point(MAX_TIME_POINTS as u16 - 1)]);
        assert!(!set.contains(Point(1)));
    }
}
