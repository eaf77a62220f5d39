//! Forward search over schedules, anytime and resumable.
//!
//! A node is a sequence of ground actions, each placed at its earliest start by [`State::apply_after`]. Nodes
//! keep only their parent, action and bounds: a state is reached on the [`Trail`], which keeps the
//! prefix it shares with the last one and applies the rest of its path. As in Fast
//! Downward's lazy search, the open lists hold (parent, action) pairs, and a node is made only when
//! its pair is popped, so memory grows with the states expanded, not with every successor seen. Duplicates (same facts and values) are detected by a
//! 64-bit hash and kept only with a better makespan; a collision could only hide a state, never make
//! a plan invalid, since every plan is the replay of real applications. The hash of a pair's state is
//! mostly known before its action is applied ([`State::hash_change`]): a duplicate at least as early as
//! the parent is dropped unapplied.
//!
//! Enforced hill-climbing on helpful actions (FF) tries first: breadth-first from the current state
//! until a state with a smaller relaxed plan appears, then from there, past the hard goals while
//! preferences are in reach. When it gets stuck or has a plan, the search restarts from the initial
//! state as a complete one:
//! lazy greedy best-first search on the relaxed plan size (as in Fast Downward: a
//! node is evaluated when expanded, its successors queued with its estimate, and the successors through
//! helpful actions also go to a preferred queue that is favoured after each improvement). Every state
//! reaching the hard goals is a candidate priced with the metric, so the search goes on improving the
//! best plan, pruning nodes whose lower bound (makespan bound and the penalties no completion can
//! avoid) cannot beat it.
//!
//! Each new best plan is also improved by local search (`Planner::improve_once`), which gets as
//! much work as the search while it lasts, the search's turn first: candidates are replays of the best
//! plan with a step dropped (action elimination, with the steps that no longer apply re-targeted), a
//! goal's achiever dropped and the goal achieved again greedily where the schedule has room, or a step
//! moved a few places in the order. Every candidate is a replay of real applications, so it is as valid
//! as the search's plans.

use super::heuristic::{Estimate, Heuristic};
use super::schedule::{Placement, State};
use super::trail::{Placing, Trail};
use crate::limits::{Limit, MAX_NODES, MAX_OPEN, MAX_PLAN_STEPS};
use crate::num::Fixed;
use crate::task::{AT_END, ActionId, FactId, Task, VarId};
use crate::time::Time;
use heapless::Vec;
use heapless::binary_heap::{BinaryHeap, Min};

const NO_PARENT: u32 = u32::MAX;
const PREFERRED: usize = MAX_OPEN / 4;
/// States hill-climbing may expand on one plateau before giving way to the complete search.
const PLATEAU: u32 = 64;
/// Preferred pops earned by a new best estimate (Fast Downward's boost).
const BOOST: u32 = 1000;
const TABLE: usize = (2 * MAX_NODES).next_power_of_two();

#[derive(Clone, Copy, Debug)]
struct Node {
    parent: u32,
    action: Placing,
    /// Actions from the initial state (a node deeper than a plan can be is never made).
    depth: u16,
    makespan: Time,
    /// The metric no completion of this node can beat, from its estimate (`Fixed::MIN` until it is
    /// evaluated, or when the metric has no bound): a successor is not applied once the best plan is
    /// at least as good.
    bound: Fixed,
    hash: u64,
}

/// A plan found by search: ground actions with their placements, and the metric they score.
#[derive(Clone, Debug, Default)]
pub struct Solution {
    pub steps: Vec<(ActionId, Placement), MAX_PLAN_STEPS>,
    pub makespan: Time,
    pub metric: Fixed,
}

/// How a search ended.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Outcome {
    /// The search space is exhausted: the best solution is the best this search can find.
    Exhausted,
    /// No plan exists: proven, the hard goals are unreachable even in the relaxation of the initial state.
    Unsolvable,
    /// The search ended without a plan. It is incomplete, so this does not prove that none exists.
    NotFound,
    /// A pool ran out; the best solution so far stands.
    LimitReached(Limit),
}

impl core::fmt::Display for Outcome {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Outcome::Exhausted => f.write_str("search space exhausted"),
            Outcome::Unsolvable => f.write_str("no plan exists: the hard goals are unreachable (proven by relaxation)"),
            Outcome::NotFound => f.write_str(
                "search exhausted without a plan (not a proof: the search places whole actions, each at its earliest start with the shortest duration that fits, at most OPEN_ENDS = 2 at-end conditions open at once)",
            ),
            Outcome::LimitReached(limit) => match limit {
                Limit::Nodes => write!(f, "search stopped: more search nodes than the profile holds ({limit})"),
                Limit::Open => write!(f, "search stopped: a longer open list than the profile holds ({limit})"),
                Limit::PlanSteps => write!(f, "search stopped: a longer plan than the profile holds ({limit})"),
                _ => write!(f, "search stopped: the search does not fit the profile ({limit})"),
            },
        }
    }
}

/// The result of one [`Planner::step`]. `repr(u8)`: a zeroed planner's record of it is `Searching`.
#[repr(u8)]
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Progress {
    /// More work remains; `step` again.
    Searching,
    Done(Outcome),
}

/// An open-list entry: the parent's relaxed plan size, the order of generation (newest first: depth
/// first on plateaus, deterministic), the parent node and the action to apply.
type Entry = (u32, u32, u32, Placing);

/// Which search is running.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Mode {
    /// Enforced hill-climbing, with the estimate of the state it climbs from and the states it has
    /// expanded since (a plateau wider than [`PLATEAU`] means it is the wrong tool).
    HillClimbing(u32, u32),
    /// Complete lazy greedy best-first search, breaking ties among equal estimates newest first (a dive)
    /// or, after [`STALL`] states without a plan, oldest first (breadth): each solves problems the other
    /// gets lost in.
    BestFirst(Ties),
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Ties {
    Newest,
    Oldest,
}

/// States the newest-first search may expand without a plan before the oldest-first one takes over.
const STALL: u32 = 4096;

/// Units of work the search and the local search on the best plan each spend before the other's turn.
const TURN: i64 = 16;

/// A node whose bound, or its parent's, comes within this many percent of the best plan's metric is
/// bounded again by the relaxation that follows the schedule ([`Heuristic::scheduled_makespan`]): when
/// it is made, or, when the best plan comes near only later, at the next pop of one of its successors.
/// Further off, that one seldom prunes, and it costs a second relaxation per node (a search that
/// improves satellites' plans for a second expands a third fewer nodes when it always runs).
const NEAR_BEST: i64 = 95;

/// How many places earlier or later the local search tries to move a step of the best plan.
const REORDER: usize = 8;

/// How a candidate of the local search is replayed.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Replay {
    /// Every step must apply: the first that does not ends the replay (a shift that breaks a step is
    /// not a reordering; what dropping steps gains, the drops try).
    Exact,
    /// Skip the steps that do not apply.
    Skip,
    /// Replace them by a variant that does (see `Planner::substitute`), else skip them.
    Repair,
    /// Repair, then complete the plan greedily if it misses goals (see `Planner::complete`).
    Reassign,
}

/// Actions the local search may append to re-achieve the goals of a dropped step.
const COMPLETE: usize = 16;

/// The next move of the local search on the best plan.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Move {
    /// Drop the step at this index.
    Drop(usize),
    /// Move the step at the first index as the second number says (see [`shifted`]).
    Shift(usize, usize),
    /// Drop the step at this index, which achieves a goal, and complete the plan again.
    Reassign(usize),
}

/// The sum of the plan's step ends: with the same metric, the plan that finishes its work sooner leaves
/// more room to improve (one image fewer on the busiest of two equally late satellites).
fn flow<'a>(placements: impl Iterator<Item = &'a Placement>) -> i64 {
    placements.fold(0i64, |sum, p| sum.saturating_add(p.start.plus(p.duration).0))
}

/// Whether action `a` adds a positive literal of the hard goal.
fn achieves_goal(task: &Task, a: ActionId) -> bool {
    let goal = task.goal.of(&task.lits);
    task.action(a).is_some_and(|act| {
        act.add.iter().flat_map(|s| s.of(&task.lits)).any(|l| goal.iter().any(|g| g.positive() && g.fact() == l.fact()))
    })
}

/// The facts and variables action `a`'s conditions, duration and effects name, as bits of a mask (facts
/// modulo 48, variables modulo 16 above them; disjoint masks mean nothing in common), or
/// [`NEVER_COMMUTES`] when it has an at-end condition (one may be left open, and how many are open at
/// once depends on the order).
fn footprint(task: &Task, a: ActionId) -> u64 {
    let Some(act) = task.action(a) else { return NEVER_COMMUTES };
    if !act.pre[AT_END].of(&task.lits).is_empty() {
        return NEVER_COMMUTES;
    }
    let mut mask = 0u64;
    for span in act.pre.iter().chain(&act.add).chain(&act.del) {
        for l in span.of(&task.lits) {
            mask |= 1 << (l.fact().0 % 48);
        }
    }
    let var = |v: VarId| 1u64 << (48 + v.0 % 16);
    let reads = |e: crate::task::LinearId| {
        task.linear(e).map_or(&[][..], |l| l.terms.of(&task.terms)).iter().fold(0, |m, &(v, _)| m | var(v))
    };
    act.duration.iter().for_each(|&e| mask |= reads(e));
    act.num_pre.iter().flat_map(|s| s.of(&task.conditions)).for_each(|c| mask |= reads(c.expr));
    for e in act.num_eff.iter().flat_map(|s| s.of(&task.effects)) {
        mask |= reads(e.value) | var(e.var);
    }
    mask
}

/// Whether step `j` of a plan whose steps have these [`footprint`]s, moved to index `to` among the
/// others, passes only steps it commutes with: then the order changes no placement (each action is placed
/// after the last change and read of what it names), and the move gives the same schedule. Conservative:
/// a shared bit of the footprints counts as something in common.
fn passes_only_commuting(footprints: &[u64], j: usize, to: usize) -> bool {
    // Among the others, index `to` is the original `to` before `j`, `to + 1` after it.
    let passed = if to < j { to..j } else { j + 1..to + 1 };
    let Some(&mask) = footprints.get(j).filter(|&&m| m != NEVER_COMMUTES) else { return false };
    footprints.get(passed).is_some_and(|ms| ms.iter().all(|&m| m != NEVER_COMMUTES && m & mask == 0))
}

/// The [`footprint`] of an action that commutes with none.
const NEVER_COMMUTES: u64 = u64::MAX;

/// Where shift `k` (1, 2, 3, ... for -1, +1, -2, +2, ...) moves step `j` of `n`: its index among the
/// others, if within the plan and the window.
fn shifted(j: usize, k: usize, n: usize) -> Option<usize> {
    let by = k.div_ceil(2);
    let to = if k % 2 == 1 { j.checked_sub(by)? } else { j + by };
    (to < n).then_some(to)
}

/// The actions of `plan` without step `j`, or with step `j` moved to index `to` among the others.
fn reordered(plan: &Solution, j: usize, to: Option<usize>) -> Vec<ActionId, MAX_PLAN_STEPS> {
    let mut out: Vec<ActionId, MAX_PLAN_STEPS> = Vec::new();
    for (i, &(a, _)) in plan.steps.iter().enumerate() {
        if i != j {
            let _ = out.push(a);
        }
    }
    if let (Some(to), Some(&(a, _))) = (to, plan.steps.get(j)) {
        let _ = out.insert(to, a);
    }
    out
}

/// Whether the local search on the best plan runs, and where. Not an `Option<Sweep>`: a zeroed planner
/// (`Zeroable`) must be idle, and the all-zero bytes of a `repr(u8)` enum are its first variant, where
/// an `Option`'s `None` may be any pattern the compiler picks (here a zeroed `Option<Sweep>` is `Some`).
#[repr(u8)]
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Local {
    Idle,
    Sweeping(Sweep),
}

/// Where the local search on the best plan is.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
struct Sweep {
    next: Move,
    /// Whether this sweep of drops has changed the plan.
    changed: bool,
}

/// The planner's working memory: node pool, open list, duplicate table, state and heuristic.
#[derive(Debug)]
pub struct Planner {
    mode: Mode,
    nodes: Vec<Node, MAX_NODES>,
    open: BinaryHeap<Entry, Min, MAX_OPEN>,
    /// Successors through helpful actions (also in `open`).
    preferred: BinaryHeap<Entry, Min, PREFERRED>,
    /// Entries generated so far: the first-in first-out tie-break.
    sequence: u32,
    /// Pops left to take from `preferred` first, earned by improving the best estimate.
    boost: u32,
    /// Alternates the two queues when there is no boost.
    turn: bool,
    /// Some action of the task holds a fact only while it runs ([`State::makes_window`]): only then
    /// are late successors ([`Placing::late`]) worth generating.
    windows: bool,
    /// `expanded` when the current search began.
    restarted_at: u32,
    best_estimate: u32,
    table: [u32; TABLE],
    /// The nodes whose bound is the one that follows the schedule too ([`Self::scheduled_bound`]).
    scheduled: [u64; MAX_NODES.div_ceil(64)],
    /// The state of the node or candidate plan last worked on, with the actions that lead to it.
    trail: Trail,
    heuristic: Heuristic,
    successors: Successors,
    path: Vec<Placing, MAX_PLAN_STEPS>,
    best: Option<Solution>,
    /// The local search on the best plan; `None` when the best plan is a local optimum.
    sweep: Local,
    /// The best plan's steps' [`footprint`]s while the local search shifts them.
    footprints: Vec<u64, MAX_PLAN_STEPS>,
    /// Work the local search may still do before the search's next expansion (negative: owed).
    local_credit: i64,
    /// The local search's turn lasts until it owes [`TURN`] units.
    local_turn: bool,
    /// Replays and heuristic evaluations the local search has made.
    local_work: u32,
    finished: Progress,
    /// The state just admitted reaches the hard goals, and hill-climbing goes on from it towards the
    /// preferences still in reach: this plan does not end the climb.
    climbs_on: bool,
    /// No plan may end later than this (`None`: unbounded).
    horizon: Option<Time>,
    pub expanded: u32,
    pub generated: u32,
}

// SAFETY: all-zero is a valid value of every field: heapless containers (empty), integers, bools,
// `Time`, and enums for which discriminant 0 exists (`Option` with a tag, `Outcome::Exhausted`).
// Whatever such a zeroed planner holds, `start` resets all of it before a search.
unsafe impl crate::Zeroable for Planner {}

impl Default for Planner {
    fn default() -> Self {
        Self::new()
    }
}

impl Planner {
    /// An idle planner, all zero bytes (so that it can be placed in zeroed memory: `Zeroable`); `start`
    /// sets what a search begins with.
    pub const fn new() -> Self {
        Planner {
            mode: Mode::HillClimbing(0, 0),
            nodes: Vec::new(),
            open: BinaryHeap::new(),
            preferred: BinaryHeap::new(),
            sequence: 0,
            boost: 0,
            turn: false,
            windows: false,
            restarted_at: 0,
            best_estimate: 0,
            table: [0; TABLE],
            scheduled: [0; MAX_NODES.div_ceil(64)],
            trail: Trail::new(),
            heuristic: Heuristic::new(),
            successors: Successors::new(),
            path: Vec::new(),
            best: None,
            sweep: Local::Idle,
            footprints: Vec::new(),
            local_credit: 0,
            local_turn: false,
            local_work: 0,
            finished: Progress::Searching,
            climbs_on: false,
            horizon: None,
            expanded: 0,
            generated: 0,
        }
    }

    /// Starts a search on `task`.
    ///
    /// # Errors
    /// The [`Limit`] a preparation step ran out of.
    pub fn start(&mut self, task: &Task) -> Result<(), Limit> {
        self.start_within(task, None)
    }

    /// Starts a search on `task` for plans that end by `horizon` (`None`: any plan); a branch is cut as
    /// soon as its makespan bound passes it.
    ///
    /// # Errors
    /// The [`Limit`] a preparation step ran out of.
    pub fn start_within(&mut self, task: &Task, horizon: Option<Time>) -> Result<(), Limit> {
        self.horizon = horizon;
        self.windows = (0..task.actions.len()).any(|a| State::makes_window(task, ActionId(a as u16)));
        self.best = None;
        self.sweep = Local::Idle;
        self.local_credit = 0;
        self.local_turn = false;
        self.finished = Progress::Searching;
        self.expanded = 0;
        self.generated = 0;
        self.heuristic.prepare(task)?;
        self.successors.prepare(task)?;
        self.mode = Mode::HillClimbing(u32::MAX, 0);
        self.restart(task)
    }

    /// Starts the search from the initial state again, keeping the best solution.
    fn restart(&mut self, task: &Task) -> Result<(), Limit> {
        self.nodes.clear();
        self.open.clear();
        self.preferred.clear();
        self.sequence = 0;
        self.boost = 0;
        self.turn = false;
        self.best_estimate = u32::MAX;
        self.table.iter_mut().for_each(|s| *s = 0);
        self.scheduled.iter_mut().for_each(|w| *w = 0);
        self.trail.reset(task);
        self.admit(task, NO_PARENT, Placing::default(), None)
    }

    /// Finishes dropping from the best plan every step it does not need (the first moves of the local
    /// search, `improve_once`). Search can leave moves that cost nothing in makespan (a PTU
    /// turned and turned back) but would waste energy on board. Quadratic in the plan length; call it
    /// once the search is over or before dispatching.
    pub fn polish(&mut self, task: &Task) {
        // Each dropped step shortens the plan, so a plan of n steps takes at most n + 1 sweeps.
        for _ in 0..(MAX_PLAN_STEPS + 1) * (MAX_PLAN_STEPS + 1) {
            if !matches!(self.sweep, Local::Sweeping(Sweep { next: Move::Drop(_), .. })) {
                break;
            }
            self.improve_once(task);
        }
        self.sweep = Local::Idle;
    }

    /// One move of the local search on the best plan, each a candidate replayed from the initial state
    /// with every step at its earliest start:
    /// - drop a step (action elimination), skipping the steps that no longer apply: kept if the goals
    ///   are reached with a metric no worse; failing that, with a variant in place of each step that no
    ///   longer applies (see [`Planner::substitute`]: a chain of turns `A-B`, `B-C`, `C-D` without
    ///   `B-C` becomes `A-B`, `B-D`), kept only if the metric is better, as the variant changes what
    ///   the plan does; sweeps of drops repeat until one drops nothing;
    /// - then drop a step that achieves a goal and let [`Planner::complete`] achieve it again, on the
    ///   agent the schedule leaves free soonest (an image moved from the busiest satellite);
    /// - then move a step up to [`REORDER`] places earlier or later (the order decides which action
    ///   takes a shared resource first: the rover whose data is ready talks first).
    ///
    /// These two are kept if the metric is better, or the same with a smaller [`flow`], and the sweeps
    /// start again from the drops. Every accepted move makes the plan shorter or better, so the local
    /// search ends.
    fn improve_once(&mut self, task: &Task) {
        let Local::Sweeping(Sweep { next, changed }) = self.sweep else { return };
        let Some(best) = &self.best else {
            self.sweep = Local::Idle;
            return;
        };
        let (n, metric) = (best.steps.len(), best.metric);
        let (candidate, later) = match next {
            Move::Drop(at) if at < n => (reordered(best, at, None), Move::Drop(at + 1)),
            Move::Drop(_) => {
                let next = if changed { Move::Drop(0) } else { Move::Reassign(0) };
                self.sweep = Local::Sweeping(Sweep { next, changed: false });
                return;
            }
            Move::Shift(j, k) => {
                // The next shift that stays inside the plan: -1, +1, -2, +2, ...
                let mut found = None;
                let (mut j, mut k) = (j, k);
                for _ in 0..=n * 2 * REORDER {
                    if j >= n {
                        break;
                    }
                    // A step moved only past steps it commutes with gives the same schedule: not a candidate.
                    if k <= 2 * REORDER
                        && let Some(to) = shifted(j, k, n)
                        && !passes_only_commuting(&self.footprints, j, to)
                    {
                        found = Some(to);
                        break;
                    }
                    (j, k) = if k < 2 * REORDER { (j, k + 1) } else { (j + 1, 1) };
                }
                let Some(to) = found else {
                    self.sweep = Local::Idle; // a local optimum
                    return;
                };
                (reordered(best, j, Some(to)), Move::Shift(j, k + 1))
            }
            Move::Reassign(j) => {
                // Only the steps that achieve a goal: what is left of their work the completion redoes.
                let Some(j) = (j..n).find(|&j| best.steps.get(j).is_some_and(|&(a, _)| achieves_goal(task, a))) else {
                    // The shifts of this plan next: its steps' footprints, once for all of them.
                    self.footprints.clear();
                    for &(a, _) in &best.steps {
                        let _ = self.footprints.push(footprint(task, a));
                    }
                    self.sweep = Local::Sweeping(Sweep { next: Move::Shift(0, 1), changed: false });
                    return;
                };
                (reordered(best, j, None), Move::Reassign(j + 1))
            }
        };
        // Ties on the metric: a smaller flow (sum of step ends) wins; any flow beats `i64::MAX`.
        let tie = flow(best.steps.iter().map(|(_, p)| p));
        let better = match next {
            // Substitutes are only worth a second replay if a step did not apply.
            Move::Drop(_) => match self.replay(task, &candidate, Replay::Skip, (metric, i64::MAX)) {
                (None, true) => self.replay(task, &candidate, Replay::Repair, (metric, tie)).0,
                (found, _) => found,
            },
            Move::Shift(..) => self.replay(task, &candidate, Replay::Exact, (metric, tie)).0,
            Move::Reassign(_) => self.replay(task, &candidate, Replay::Reassign, (metric, tie)).0,
        };
        if let Some(metric) = better {
            self.take_trail(metric);
        }
        self.sweep = Local::Sweeping(match (better, next) {
            // The same place again: it holds the next step now.
            (Some(_), Move::Drop(_)) => Sweep { next, changed: true },
            (Some(_), Move::Shift(..) | Move::Reassign(_)) => Sweep { next: Move::Drop(0), changed: false },
            (None, _) => Sweep { next: later, changed },
        });
    }

    /// Makes the trail's steps, a plan scoring `metric`, the best solution (written in place: a
    /// solution is 0.6 KiB to move).
    fn take_trail(&mut self, metric: Fixed) {
        let best = self.best.get_or_insert_with(Solution::default);
        best.steps.clear();
        for &(p, placement) in self.trail.steps() {
            let _ = best.steps.push((p.action(), placement));
        }
        best.makespan = self.trail.state().makespan();
        best.metric = metric;
    }

    /// The metric of the solution the actions give when applied in order from the initial state (left on
    /// the trail), if it reaches the goals with a better metric than `beat.0`, or the same and a smaller
    /// [`flow`] than `beat.1`, and whether some action did not apply before the replay ended. Such an action
    /// ends an exact replay; otherwise it is skipped or, unless `how` skips, replaced by its first
    /// applicable variant. The replay ends as soon as the makespan so far rules the metric out.
    fn replay(&mut self, task: &Task, actions: &[ActionId], how: Replay, beat: (Fixed, i64)) -> (Option<Fixed>, bool) {
        self.local_work = self.local_work.wrapping_add(1);
        // The candidate's steps so far: the trail's first `depth`.
        let mut depth = 0;
        let mut missed = false;
        for &a in actions {
            if depth == MAX_PLAN_STEPS {
                return (None, missed); // longer than a plan can be
            }
            // A step the trail holds next is not replayed.
            if self.trail.steps().get(depth).is_some_and(|&(p, _)| p == Placing::earliest(a)) {
                depth += 1;
                continue;
            }
            self.trail.truncate(task, depth);
            let placed = self.try_apply(task, a).is_some() || {
                missed = true;
                if how == Replay::Exact {
                    return (None, true);
                }
                how != Replay::Skip && self.substitute(task, a)
            };
            if placed {
                depth += 1;
                if self.cannot_beat(task, self.trail.state().makespan(), Fixed::ZERO, (beat.0, true)) {
                    return (None, missed);
                }
            }
        }
        self.trail.truncate(task, depth);
        let reached = self.is_goal(task) || (how == Replay::Reassign && self.complete(task, beat));
        let makespan = self.trail.state().makespan();
        if !reached || self.beyond(makespan) {
            return (None, missed);
        }
        let metric = self.metric(task);
        let better = metric < beat.0 || (metric == beat.0 && flow(self.trail.steps().iter().map(|(_, p)| p)) < beat.1);
        (better.then_some(metric), missed)
    }

    /// Extends the replay on the trail, which misses goals, greedily: each time with the helpful
    /// action after which the schedule-aware relaxation promises the earliest end (then the fewest
    /// actions left), so that the goals go to the agent free soonest. Whether the goals are reached.
    fn complete(&mut self, task: &Task, beat: (Fixed, i64)) -> bool {
        for _ in 0..COMPLETE {
            if self.is_goal(task) {
                return true;
            }
            self.local_work = self.local_work.wrapping_add(1);
            let Ok(est) = self.heuristic.evaluate(task, self.trail.state(), true) else { return false };
            if est.dead_end
                || self.cannot_beat(task, self.trail.state().makespan().max(est.makespan), est.forgone, (beat.0, true))
            {
                return false;
            }
            let mut choice: Option<((Time, u32), ActionId)> = None;
            let depth = self.trail.steps().len();
            for &a in est.helpful.iter() {
                if self.try_apply(task, a).is_none() {
                    continue;
                }
                self.local_work = self.local_work.wrapping_add(1);
                let after = self.heuristic.evaluate(task, self.trail.state(), true);
                let end = self.trail.state().makespan();
                self.trail.truncate(task, depth);
                let Ok(after) = after else { continue };
                let key = (end.max(after.makespan), after.actions);
                if !after.dead_end && choice.is_none_or(|(k, _)| key < k) {
                    choice = Some((key, a));
                }
            }
            let Some((_, a)) = choice else { return false };
            if self.try_apply(task, a).is_none() {
                return false;
            }
        }
        self.is_goal(task)
    }

    /// Applies `a` at its earliest to the trail, leaving it unchanged when `a` does not apply.
    fn try_apply(&mut self, task: &Task, a: ActionId) -> Option<Placement> {
        self.trail.push(task, Placing::earliest(a)).ok()
    }

    /// Applies the first action (in task order) that instantiates the same schema as `a` with the same
    /// arguments but one, and applies: the step re-targeted to where the plan now is. Whether one did.
    fn substitute(&mut self, task: &Task, a: ActionId) -> bool {
        let Some(act) = task.action(a) else { return false };
        let args = act.args.of(&task.args);
        for b in 0..task.actions.len() {
            let Some(other) = task.actions.get(b) else { break };
            if other.schema != act.schema || b == usize::from(a.0) {
                continue;
            }
            let theirs = other.args.of(&task.args);
            if theirs.len() != args.len() || theirs.iter().zip(args).filter(|(x, y)| x != y).count() != 1 {
                continue;
            }
            if self.try_apply(task, ActionId(b as u16)).is_some() {
                return true;
            }
        }
        false
    }

    /// The smallest relaxed plan met so far (search progress).
    pub fn best_estimate(&self) -> u32 {
        self.best_estimate
    }

    /// Relaxes the task from its initial state (ignoring deletes, numeric conditions relaxed by
    /// direction) and gives, for each fact of `facts`, no earlier than when any plan can make it true
    /// (`None`: no plan can) in `out`, without a search. Call after [`Self::start_within`]; the search
    /// goes on as if it had not been called.
    ///
    /// # Errors
    /// The [`Limit`] the relaxation ran out of.
    pub fn earliest(&mut self, task: &Task, facts: &[FactId], out: &mut [Option<Time>]) -> Result<(), Limit> {
        // The search's state is reloaded from its node the next time it is needed.
        self.trail.reset(task);
        self.heuristic.relax(task, self.trail.state(), true)?;
        // With durations that depend on the state the relaxed times bound nothing: reachable is all.
        let fixed = self.heuristic.durations_fixed(task);
        for (&f, slot) in facts.iter().zip(out.iter_mut()) {
            *slot = self.heuristic.earliest(f).map(|t| if fixed { t } else { Time::ZERO });
        }
        Ok(())
    }

    /// The best solution so far.
    pub fn best(&self) -> Option<&Solution> {
        self.best.as_ref()
    }

    /// Spends up to `budget` units of work: node expansions, and the local search's replays and
    /// heuristic evaluations (its last move may go over by the rest of its own cost).
    pub fn step(&mut self, task: &Task, budget: u32) -> Progress {
        if let Progress::Done(outcome) = self.finished {
            return Progress::Done(outcome);
        }
        // Every iteration spends at least one unit: an expansion, or a replay or heuristic evaluation
        // of the local search.
        let mut left = budget;
        while left > 0 {
            if self.sweep != Local::Idle && (self.local_turn || self.local_credit >= 0) {
                // The local search on the best plan gets as much work as the search: neither starves
                // the other. Each takes turns of about `TURN` units, as a switch reloads the trail.
                let before = self.local_work;
                self.improve_once(task);
                let spent = self.local_work.wrapping_sub(before).max(1);
                left = left.saturating_sub(spent);
                self.local_credit -= i64::from(spent);
                self.local_turn = self.sweep != Local::Idle && self.local_credit > -TURN;
                continue;
            }
            left -= 1;
            let applied = self.trail.applications();
            let from_preferred = !self.preferred.is_empty() && (self.boost > 0 || self.turn);
            self.turn = !self.turn;
            let entry = if from_preferred {
                self.boost = self.boost.saturating_sub(1);
                self.preferred.pop()
            } else {
                self.open.pop().or_else(|| self.preferred.pop())
            };
            let Some((_, _, parent, action)) = entry else {
                // This search is over: the next one, or the end.
                match self.next_mode() {
                    Some(mode) => {
                        if let Err(limit) = self.switch(task, mode) {
                            return self.finish(Outcome::LimitReached(limit));
                        }
                        continue;
                    }
                    None => {
                        let outcome = match self.best {
                            Some(_) => Outcome::Exhausted,
                            None => self.without_plan(task),
                        };
                        return self.finish(outcome);
                    }
                }
            };
            let first = self.best.is_none();
            self.climbs_on = false;
            let result = self.pop(task, parent, action);
            // The local search earns a unit for each pop that applied something: a pop its parent's bound
            // prunes, or its duplicate drops unapplied, costs next to nothing.
            let earned = i64::from(self.trail.applications() != applied);
            self.local_credit = if self.sweep != Local::Idle { self.local_credit + earned } else { 0 };
            if first && self.best.is_some() && result.is_ok() && !self.climbs_on {
                // The first plan: search again from the start with the timed heuristic, which follows
                // the schedule, pruning by this plan. One that leaves preferences in reach is worth
                // climbing on from: a plan that pays their penalties prunes little.
                if let Err(limit) = self.switch(task, Mode::BestFirst(Ties::Newest)) {
                    return self.finish(Outcome::LimitReached(limit));
                }
                continue;
            }
            if first
                && self.mode == Mode::BestFirst(Ties::Newest)
                && self.expanded.saturating_sub(self.restarted_at) > STALL
                && let Err(limit) = self.switch(task, Mode::BestFirst(Ties::Oldest))
            {
                return self.finish(Outcome::LimitReached(limit));
            }
            if let Err(limit) = result {
                // A pool ran out: a restart frees it for the next search, if there is one.
                let Some(mode) = self.next_mode() else { return self.finish(Outcome::LimitReached(limit)) };
                if let Err(limit) = self.switch(task, mode) {
                    return self.finish(Outcome::LimitReached(limit));
                }
            }
        }
        Progress::Searching
    }

    /// The search that follows the current one when it ends (or runs out of memory).
    fn next_mode(&self) -> Option<Mode> {
        match self.mode {
            Mode::HillClimbing(..) => Some(Mode::BestFirst(Ties::Newest)),
            Mode::BestFirst(_) => None,
        }
    }

    /// How a search that found no plan ended: [`Outcome::Unsolvable`] only when a relaxation proves
    /// the hard goals unreachable. The search itself is incomplete (whole actions at their earliest
    /// start and shortest fitting duration, few open ends, duplicates dropped), so its exhaustion
    /// proves nothing.
    fn without_plan(&mut self, task: &Task) -> Outcome {
        self.trail.reset(task);
        if self.heuristic.proves_unreachable(task, self.trail.state()) {
            Outcome::Unsolvable
        } else {
            Outcome::NotFound
        }
    }

    fn switch(&mut self, task: &Task, mode: Mode) -> Result<(), Limit> {
        self.mode = mode;
        self.restarted_at = self.expanded;
        self.restart(task)
    }

    fn finish(&mut self, outcome: Outcome) -> Progress {
        self.finished = Progress::Done(outcome);
        Progress::Done(outcome)
    }

    fn node(&self, n: u32) -> Option<&Node> {
        self.nodes.get(n as usize)
    }

    /// Loads node `n`'s state: its path from the initial state, the prefix the trail shares with it
    /// kept (one application from its parent, when the trail holds that).
    fn load(&mut self, task: &Task, n: u32) -> Result<(), Limit> {
        self.path.clear();
        let mut at = n;
        while let Some(&node) = self.node(at) {
            if node.parent == NO_PARENT {
                break;
            }
            self.path.push(node.action).map_err(|_| Limit::PlanSteps)?;
            at = node.parent;
        }
        self.path.reverse();
        self.trail.follow(task, &self.path).map_err(|_| Limit::Nodes)
    }

    /// Applies `action` to `parent`'s state and, if the result is applicable and new (or better timed),
    /// admits it as a node.
    fn pop(&mut self, task: &Task, parent: u32, action: Placing) -> Result<(), Limit> {
        let Some(&p) = self.node(parent) else { return Ok(()) };
        // The parent's bound holds for every completion through it: the best plan may have passed it
        // since the pair was queued.
        if self.pruned(task, p.makespan, Fixed::ZERO) || self.best.as_ref().is_some_and(|b| p.bound >= b.metric) {
            return Ok(());
        }
        self.load(task, parent)?;
        // A parent bounded while the best plan was further off may have come near it: bounded again by
        // the schedule, once, it may rule out all its successors unapplied.
        if self.near_best(p.bound) && !self.is_scheduled(parent) {
            self.mark_scheduled(parent);
            let mut lower = p.makespan;
            let keep = self.scheduled_bound(task, &mut lower)?;
            // Ruled out, no completion beats the best plan; else the later makespan raises the bound
            // (the penalties it counted stay in the old one).
            let bound = match &self.best {
                Some(best) if !keep => best.metric,
                _ => self.bound(task, lower, Fixed::ZERO).max(p.bound),
            };
            if let Some(node) = self.nodes.get_mut(parent as usize) {
                node.bound = bound;
            }
            if !keep {
                return Ok(());
            }
        }
        // A successor whose state is known already, as early as the parent, is not worth applying: its
        // hash follows from its parent's and the action's writes.
        let hash = (!action.is_late())
            .then(|| self.trail.state().hash_change(task, action.action()))
            .flatten()
            .map(|change| p.hash.wrapping_add(change));
        if hash.is_some_and(|h| self.known(h, p.makespan)) {
            return Ok(());
        }
        // Refused when it does not apply, or when it would be deeper than any plan of the profile.
        if self.trail.push(task, action).is_err() {
            return Ok(());
        }
        self.admit(task, parent, action, hash)
    }

    /// Whether a node with state hash `hash` is known that is as early as `makespan` (or any, until a
    /// plan is found: see [`Self::admit`]).
    fn known(&self, hash: u64, makespan: Time) -> bool {
        self.lookup(hash).and_then(|old| self.node(old)).is_some_and(|o| self.best.is_none() || o.makespan <= makespan)
    }

    /// The loaded state, reached from `parent` by `action` (its state hash, if known): skip it if a
    /// node with the same facts and values is at least as early, else make it a node, record it if it
    /// reaches the goals, evaluate it and queue its successors.
    fn admit(&mut self, task: &Task, parent: u32, action: Placing, hash: Option<u64>) -> Result<(), Limit> {
        self.generated += 1;
        let makespan = self.trail.state().makespan();
        let hash = hash.unwrap_or_else(|| self.trail.state().hash(task));
        // Until a plan is found any duplicate is dropped (reopening a state for a better makespan would
        // re-expand whole subtrees on every reordering of independent actions); afterwards a state
        // reached earlier than before is worth expanding again, since the makespan is what is left
        // to improve.
        if self.known(hash, makespan) {
            return Ok(());
        }
        if self.pruned(task, makespan, Fixed::ZERO) {
            return Ok(());
        }
        let id = u32::try_from(self.nodes.len()).map_err(|_| Limit::Nodes)?;
        let depth = self.node(parent).map_or(0, |p| p.depth + 1);
        if usize::from(depth) > MAX_PLAN_STEPS {
            return Ok(()); // longer than any plan this profile holds: a dead branch, not a failure
        }
        self.nodes.push(Node { parent, action, depth, makespan, bound: Fixed::MIN, hash }).map_err(|_| Limit::Nodes)?;
        self.remember(id, hash);
        let goal = self.is_goal(task);
        if goal {
            self.record(task);
        }
        // Near the best plan, the bound that follows the schedule prunes what the guiding one cannot: the
        // epsilons between happenings, the resources the state's actions still hold. Below a parent near
        // it, it goes first: when it prunes, the guiding relaxation is not needed.
        let mut lower = makespan;
        let scheduled_first = self.node(parent).is_some_and(|p| self.near_best(p.bound));
        if scheduled_first && !self.scheduled_bound(task, &mut lower)? {
            return Ok(());
        }
        let est: Estimate = self.heuristic.evaluate(task, self.trail.state(), self.best.is_some())?;
        lower = lower.max(est.makespan);
        if est.dead_end || self.pruned(task, lower, est.forgone) {
            return Ok(());
        }
        let scheduled = scheduled_first || self.near_best(self.bound(task, lower, est.forgone));
        if !scheduled_first && scheduled && !self.scheduled_bound(task, &mut lower)? {
            return Ok(());
        }
        let bound = self.bound(task, lower, est.forgone);
        if let Some(node) = self.nodes.last_mut() {
            node.bound = bound;
        }
        if scheduled {
            self.mark_scheduled(id);
        }
        self.expanded += 1;
        if est.actions < self.best_estimate {
            self.best_estimate = est.actions;
            self.boost += BOOST;
        }
        if let Mode::HillClimbing(from, plateau) = self.mode {
            if goal {
                if est.actions == 0 {
                    self.open.clear(); // nothing left in reach: `step` switches to the complete search
                    return Ok(());
                }
                self.climbs_on = true;
            }
            if est.actions < from {
                // A better state: climb from here, forgetting the plateau.
                self.mode = Mode::HillClimbing(est.actions, 0);
                self.open.clear();
            } else if plateau >= PLATEAU {
                self.open.clear(); // stuck: `step` switches to the complete search
                return Ok(());
            } else {
                self.mode = Mode::HillClimbing(from, plateau + 1);
            }
            for &a in est.helpful.iter() {
                if self.trail.state().may_apply(task, a) {
                    self.sequence = self.sequence.wrapping_add(1);
                    self.open.push((0, self.sequence, id, Placing::earliest(a))).map_err(|_| Limit::Open)?;
                }
            }
            return Ok(());
        }
        for i in 0..self.successors.candidates(task, self.trail.state()) {
            let Some(a) = self.successors.candidate(i) else { break };
            if !self.trail.state().may_apply(task, a) {
                continue;
            }
            self.sequence = self.sequence.wrapping_add(1);
            // Ties: as the mode says until a plan exists, then the earliest schedule first, as the
            // makespan is what is left to improve.
            let tie = match self.best {
                None if self.mode == Mode::BestFirst(Ties::Oldest) => self.sequence,
                None => u32::MAX - self.sequence,
                Some(_) => u32::try_from(makespan.0 / 1000).unwrap_or(u32::MAX),
            };
            let entry = (est.actions, tie, id, Placing::earliest(a));
            self.open.push(entry).map_err(|_| Limit::Open)?;
            if est.helpful.binary_search(&a).is_ok() {
                let _ = self.preferred.push(entry); // an accelerator only: full is fine
            }
            if self.windows && makespan > Time::ZERO && State::makes_window(task, a) {
                self.sequence = self.sequence.wrapping_add(1);
                self.open.push((est.actions, tie, id, Placing::late(a))).map_err(|_| Limit::Open)?;
            }
        }
        Ok(())
    }

    fn is_goal(&self, task: &Task) -> bool {
        self.trail.state().settled()
            && self.trail.state().satisfies(task, task.goal, task.goal_conditions)
            && self.on_time(task, task.goal)
    }

    /// Whether every fact of `lits` that has a deadline last became true by it: a hard goal reached late
    /// is not reached, a preference reached late is violated (as `validate_by` counts them).
    fn on_time(&self, task: &Task, lits: crate::pddl::ast::Span) -> bool {
        task.deadlines.is_empty()
            || lits
                .of(&task.lits)
                .iter()
                .all(|l| task.deadline(l.fact()).is_none_or(|d| self.trail.state().since(l.fact()) <= d))
    }

    /// The metric of the loaded state, a goal state.
    fn metric(&self, task: &Task) -> Fixed {
        let mut m = task
            .metric
            .constant
            .checked_add(
                task.metric.per_time.checked_mul(self.trail.state().makespan().seconds()).unwrap_or(Fixed::MAX),
            )
            .unwrap_or(Fixed::MAX);
        for p in task.preferences.iter() {
            if !self.trail.state().satisfies(task, p.lits, p.conditions) || !self.on_time(task, p.lits) {
                m = m.checked_add(p.penalty).unwrap_or(Fixed::MAX);
            }
        }
        m
    }

    /// The metric of a completion with makespan `makespan` paying `forgone` in penalties, a lower bound
    /// on the metric of any completion with at least those (`Fixed::MIN`, none, when the metric
    /// maximises time).
    fn bound(&self, task: &Task, makespan: Time, forgone: Fixed) -> Fixed {
        if task.metric.per_time < Fixed::ZERO {
            return Fixed::MIN;
        }
        let time = task.metric.per_time.checked_mul(makespan.seconds()).unwrap_or(Fixed::MAX);
        time.checked_add(forgone).unwrap_or(Fixed::MAX).checked_add(task.metric.constant).unwrap_or(Fixed::MAX)
    }

    /// Whether a node whose completions all have makespan at least `makespan` and pay at least
    /// `forgone` in penalties cannot beat the best solution.
    fn pruned(&self, task: &Task, makespan: Time, forgone: Fixed) -> bool {
        self.beyond(makespan)
            || self.best.as_ref().is_some_and(|best| self.cannot_beat(task, makespan, forgone, (best.metric, false)))
    }

    /// Whether a metric bound comes within [`NEAR_BEST`] percent of the best plan's metric.
    fn near_best(&self, bound: Fixed) -> bool {
        self.best.as_ref().is_some_and(|best| {
            bound > Fixed::ZERO && bound.raw().saturating_mul(100) >= best.metric.raw().saturating_mul(NEAR_BEST)
        })
    }

    /// Raises `lower`, the loaded state's makespan bound, to the one that follows the schedule
    /// ([`Heuristic::scheduled_makespan`]); whether the state may still beat the best plan.
    ///
    /// # Errors
    /// The [`Limit`] the relaxation ran out of.
    fn scheduled_bound(&mut self, task: &Task, lower: &mut Time) -> Result<bool, Limit> {
        let Some((t, forgone)) = self.heuristic.scheduled_makespan(task, self.trail.state())? else { return Ok(false) };
        *lower = (*lower).max(t);
        Ok(!self.pruned(task, *lower, forgone))
    }

    /// Whether a makespan passes the horizon.
    fn beyond(&self, makespan: Time) -> bool {
        self.horizon.is_some_and(|h| makespan > h)
    }

    /// Whether such completions all score worse than `beat.0` (or equal to it, unless `beat.1` allows
    /// ties).
    fn cannot_beat(&self, task: &Task, makespan: Time, forgone: Fixed, beat: (Fixed, bool)) -> bool {
        if self.beyond(makespan) {
            return true;
        }
        let bound = self.bound(task, makespan, forgone);
        if beat.1 { bound > beat.0 } else { bound >= beat.0 }
    }

    /// Records the loaded state's path, which reaches the goals, if it beats the best solution.
    fn record(&mut self, task: &Task) {
        let metric = self.metric(task);
        if self.beyond(self.trail.state().makespan()) || self.best.as_ref().is_some_and(|b| b.metric <= metric) {
            return;
        }
        self.take_trail(metric);
        // A plan found while the local search rests: the search, among the plan's siblings, often
        // improves it at once (or proves it best), so it takes the first turn. A plan found while the
        // local search sweeps keeps its credit, so that a search finding plan after plan cannot starve it.
        if self.sweep == Local::Idle {
            self.local_credit = -TURN;
        }
        self.sweep = Local::Sweeping(Sweep { next: Move::Drop(0), changed: false });
    }

    fn is_scheduled(&self, n: u32) -> bool {
        self.scheduled.get(n as usize / 64).is_some_and(|w| w & (1 << (n % 64)) != 0)
    }

    fn mark_scheduled(&mut self, n: u32) {
        if let Some(w) = self.scheduled.get_mut(n as usize / 64) {
            *w |= 1 << (n % 64);
        }
    }

    fn lookup(&self, hash: u64) -> Option<u32> {
        let mask = TABLE - 1;
        let mut i = (hash as usize) & mask;
        for _ in 0..TABLE {
            match self.table.get(i).copied() {
                Some(0) | None => return None,
                Some(slot) => {
                    if self.node(slot - 1).is_some_and(|n| n.hash == hash) {
                        return Some(slot - 1);
                    }
                }
            }
            i = (i + 1) & mask;
        }
        None
    }

    /// Points the table entry for `hash` at node `id` (replacing a worse duplicate).
    fn remember(&mut self, id: u32, hash: u64) {
        let mask = TABLE - 1;
        let mut i = (hash as usize) & mask;
        for _ in 0..TABLE {
            let slot = self.table.get(i).copied().unwrap_or(0);
            if slot == 0 || self.node(slot - 1).is_some_and(|n| n.hash == hash) {
                if let Some(s) = self.table.get_mut(i) {
                    *s = id + 1;
                }
                return;
            }
            i = (i + 1) & mask;
        }
    }
}

/// Finds the actions worth testing in a state: those whose indexing condition is available (indexed
/// once per task, see `first_condition`), and those without one.
#[derive(Debug)]
struct Successors {
    /// Actions by their first positive at-start fact: `by_fact[start[f]..start[f + 1]]`.
    start: [u32; crate::limits::MAX_FACTS + 1],
    by_fact: Vec<u16, { crate::limits::MAX_GROUND_ACTIONS }>,
    unconditioned: Vec<u16, { crate::limits::MAX_GROUND_ACTIONS }>,
    /// The candidates of the last `candidates` call, in action order.
    found: Vec<u16, { crate::limits::MAX_GROUND_ACTIONS }>,
}

impl Successors {
    const fn new() -> Self {
        Successors {
            start: [0; crate::limits::MAX_FACTS + 1],
            by_fact: Vec::new(),
            unconditioned: Vec::new(),
            found: Vec::new(),
        }
    }

    /// A positive fact condition every state allowing the action must make available: at start, or
    /// over all or at end when its own start does not add it.
    fn first_condition(task: &Task, a: usize) -> Option<crate::task::FactId> {
        use crate::task::{AT_END, AT_START, OVER_ALL};
        let act = task.actions.get(a)?;
        let own = act.add[0].of(&task.lits);
        let at_start = act.pre[AT_START].of(&task.lits).iter().find(|l| l.positive());
        let later = [OVER_ALL, AT_END]
            .into_iter()
            .flat_map(|i| act.pre.get(i).map_or(&[][..], |s| s.of(&task.lits)))
            .find(|l| l.positive() && !own.iter().any(|o| o.fact() == l.fact()));
        at_start.or(later).map(|l| l.fact())
    }

    fn prepare(&mut self, task: &Task) -> Result<(), Limit> {
        let nf = task.facts.len();
        self.start.iter_mut().for_each(|x| *x = 0);
        self.unconditioned.clear();
        for a in 0..task.actions.len() {
            match Self::first_condition(task, a) {
                Some(f) => {
                    if let Some(c) = self.start.get_mut(usize::from(f.0) + 1) {
                        *c += 1;
                    }
                }
                None => self.unconditioned.push(a as u16).map_err(|_| Limit::GroundActions)?,
            }
        }
        for f in 0..nf {
            let prev = self.start.get(f).copied().unwrap_or(0);
            if let Some(c) = self.start.get_mut(f + 1) {
                *c += prev;
            }
        }
        self.by_fact.clear();
        let total = self.start.get(nf).copied().unwrap_or(0) as usize;
        self.by_fact.resize(total, 0).map_err(|_| Limit::GroundActions)?;
        let mut cursor: Vec<u32, { crate::limits::MAX_FACTS }> = self.start.iter().take(nf).copied().collect();
        for a in 0..task.actions.len() {
            if let Some(f) = Self::first_condition(task, a)
                && let Some(c) = cursor.get_mut(usize::from(f.0))
            {
                if let Some(slot) = self.by_fact.get_mut(*c as usize) {
                    *slot = a as u16;
                }
                *c += 1;
            }
        }
        Ok(())
    }

    /// Collects the candidates in `state`, sorted by action; returns how many.
    fn candidates(&mut self, task: &Task, state: &State) -> usize {
        self.found.clear();
        let _ = self.found.extend_from_slice(&self.unconditioned);
        for f in 0..task.facts.len() {
            let fact = crate::task::FactId(f as u16);
            if !state.holds(crate::task::Lit::new(fact, true)) && state.past_window(fact).is_none() {
                continue;
            }
            let from = self.start.get(f).copied().unwrap_or(0) as usize;
            let to = self.start.get(f + 1).copied().unwrap_or(0) as usize;
            let _ = self.found.extend_from_slice(self.by_fact.get(from..to).unwrap_or_default());
        }
        self.found.sort_unstable();
        self.found.len()
    }

    fn candidate(&self, i: usize) -> Option<ActionId> {
        self.found.get(i).map(|&a| ActionId(a))
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::ground::tests::grounded;
    use crate::pddl::{Domain, Problem};

    /// Whether two actions commute, as the local search tells: the first moved past the second.
    fn commute(task: &Task, a: ActionId, b: ActionId) -> bool {
        passes_only_commuting(&[footprint(task, a), footprint(task, b)], 0, 1)
    }
    use std::string::String;
    use std::vec::Vec;

    const DOMAIN: &str = include_str!("../../../domains/rover/domain.pddl");
    const SEED: &str = include_str!("../../../domains/rover/seed.pddl");

    /// The seed's ground action whose printed form starts with `name`.
    fn action(task: &Task, domain: &Domain, problem: &Problem, name: &str) -> ActionId {
        let found = (0..task.actions.len()).find(|&a| {
            let act = &task.actions[a];
            let schema = domain.actions.name(usize::from(act.schema)).unwrap();
            let args = act.args.of(&task.args).iter().map(|&o| problem.object_name(domain, o));
            let text: String = core::iter::once(schema).chain(args).collect::<Vec<_>>().join(" ");
            text == name
        });
        ActionId(found.unwrap() as u16)
    }

    #[test]
    fn steps_on_separate_devices_commute_and_steps_sharing_a_fact_do_not() {
        let (domain, problem, task) = grounded(DOMAIN, SEED);
        let a = |name: &str| action(&task, &domain, &problem, name);
        let drive = a("robotbase_goingto r1 w0-0 w5-2");
        let turn = a("ptu_pointingat r1 h0-0 h55-45");
        let picture = a("camera_takingpicture r1 f2 w5-2 h55-45");
        let send = a("communication_communicating r1 f1 w4-5 h35-45");
        // The drive and the turn name disjoint facts; the picture reads where the rover is and where
        // the unit points; sending f1 shares nothing with taking f2.
        assert!(commute(&task, drive, turn));
        assert!(!commute(&task, drive, picture));
        assert!(!commute(&task, turn, picture));
        assert!(commute(&task, picture, send));
        assert!(!commute(&task, drive, drive));
    }

    #[test]
    fn a_parent_the_best_plan_comes_near_is_bounded_again_by_the_schedule_once() {
        // The 2-goal rover problem: its parents come near the best plan as it improves (139, 124, then
        // 119.001), and are bounded again by the schedule when their successors are popped.
        let (domain, problem, task) = grounded(DOMAIN, include_str!("../../../tests/data/rover-online-g2.pddl"));
        let mut planner = crate::agent::controller::tests::zeroed::<Planner>();
        planner.start(&task).unwrap();
        let outcome = loop {
            if let Progress::Done(outcome) = planner.step(&task, 1) {
                break outcome;
            }
        };
        // Picture f2 on the way (70 s), then f1 (40 s more), each sent an epsilon after it is taken: no
        // bound pruned it, and the search proved that nothing beats it.
        let best = planner.best().unwrap();
        assert_eq!((outcome, best.metric), (Outcome::Exhausted, Fixed::parse("119.001").unwrap()));
        let plan = crate::plan::Plan::from_solution(&task, best);
        let mut validator = crate::agent::controller::tests::zeroed::<crate::plan::validate::Validator>();
        let report = crate::plan::validate::validate(&domain, &problem, &plan, &mut validator).unwrap();
        assert_eq!(report.metric, Some(best.metric));
        // Again, up to that plan. The nodes near it that no successor's pop has bounded again yet:
        // popping a successor bounds the node again, once, no lower; bounded out, the node's other
        // successors are not applied.
        let metric = best.metric;
        planner.start(&task).unwrap();
        while planner.best().is_none_or(|b| b.metric > metric) {
            assert_eq!(planner.step(&task, 1), Progress::Searching);
        }
        let near: Vec<u32> = (0..planner.nodes.len() as u32)
            .filter(|&n| {
                let bound = planner.node(n).unwrap().bound;
                !planner.is_scheduled(n) && planner.near_best(bound) && bound < metric
            })
            .collect();
        assert!(!near.is_empty());
        let mut pruned = 0;
        for n in near {
            let before = planner.node(n).unwrap().bound;
            planner.pop(&task, n, Placing::earliest(ActionId(0))).unwrap();
            let after = planner.node(n).unwrap().bound;
            assert!(planner.is_scheduled(n) && after >= before, "node {n}: {before:?} -> {after:?}");
            if after >= metric {
                pruned += 1;
                let applied = planner.trail.applications();
                planner.pop(&task, n, Placing::earliest(ActionId(1))).unwrap();
                assert_eq!(planner.trail.applications(), applied);
            }
        }
        assert!(pruned > 0);
    }

    #[test]
    fn the_search_takes_the_first_turn_after_a_plan_found_while_the_local_search_rests() {
        let (_, _, task) = grounded(DOMAIN, include_str!("../../../tests/data/rover-online-g2.pddl"));
        let mut planner = crate::agent::controller::tests::zeroed::<Planner>();
        planner.start(&task).unwrap();
        while planner.best().is_none() {
            assert_eq!(planner.step(&task, 1), Progress::Searching);
        }
        // The local search has a plan to sweep, and waits for the search's turn: pops that apply something.
        assert!(planner.sweep != Local::Idle);
        let (work, applied) = (planner.local_work, planner.trail.applications());
        let mut pops_that_applied = 0;
        while planner.local_work == work {
            let before = planner.trail.applications();
            assert_eq!(planner.step(&task, 1), Progress::Searching);
            pops_that_applied += i64::from(planner.trail.applications() != before && planner.local_work == work);
        }
        assert!(planner.trail.applications() > applied);
        // The pop that found the plan counts towards the search's turn.
        assert!(pops_that_applied >= TURN - 1, "{pops_that_applied}");
    }

    #[test]
    fn hill_climbing_goes_on_past_a_first_plan_that_pays_a_penalty_it_could_avoid() {
        // Picture f1 is a hard goal, f2 a preference whose penalty (7600) dwarfs any makespan.
        let (_, _, task) = grounded(DOMAIN, include_str!("../../../tests/data/rover-online-g2.pddl"));
        let mut planner = crate::agent::controller::tests::zeroed::<Planner>();
        planner.start(&task).unwrap();
        let mut first = None;
        while matches!(planner.mode, Mode::HillClimbing(..)) {
            assert_eq!(planner.step(&task, 1), Progress::Searching);
            first = first.or(planner.best().map(|b| b.metric));
        }
        let penalty = Fixed::from_int(7600);
        // The first plan leaves f2 out; the complete search starts only once a plan sends it too.
        assert!(first.is_some_and(|m| m > penalty), "{first:?}");
        assert!(planner.best().is_some_and(|b| b.metric < penalty), "{:?}", planner.best().map(|b| b.metric));
    }
}
