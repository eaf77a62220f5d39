//! The temporal relaxed planning graph heuristic.
//!
//! Ignoring deletes, numeric conditions and mutexes, each fact gets the earliest time it can hold
//! (Dijkstra over the actions: an action starts once its last precondition holds, adds its start effects
//! then and its end effects a duration later; a fact true in the state holds from when it last changed).
//! The latest goal time bounds the makespan from below; a relaxed plan extracted backwards through the
//! first achievers gives the FF estimate of the work left and the helpful actions. A second relaxation
//! that also places actions as the schedule would after the state's happenings (`Relaxation::Scheduled`)
//! gives a higher bound, for pruning only.
//!
//! Numeric conditions are relaxed by direction: a condition false in the state waits for some action
//! that can move one of its variables the right way (a recharge for `(>= (energy ?r) 8)`), so the
//! relaxed plan pays for the resource it needs instead of ignoring it.

use super::schedule::State;
use crate::limits::{Limit, MAX_FACTS, MAX_GROUND_ACTIONS, MAX_NUM_CONDITIONS, MAX_TASK_LITS, MAX_VARS};
use crate::num::Fixed;
use crate::task::{AT_END, AT_START, ActionId, FactId, Lit, NumCondition, NumOp, OVER_ALL, Sign, Task};
use crate::time::{Duration, EPSILON, Time};
use heapless::Vec;
use heapless::binary_heap::{BinaryHeap, Min};

const NONE: u16 = u16::MAX;
/// `need` of an action that can never run: its count of missing preconditions never reaches zero.
const NEVER: u16 = u16::MAX;
/// Facts, then two pseudo-facts per variable: "it can increase" and "it can decrease".
const NODES: usize = MAX_FACTS + 2 * MAX_VARS;
/// Pending facts of the Dijkstra queue: each fact enters once per improvement of its time (rarely
/// more than twice); running out is reported, never ignored.
const QUEUE: usize = 4 * MAX_FACTS;
/// Helpful actions reported per evaluation.
pub const HELPFUL: usize = 64;

/// A Dijkstra queue entry in one word, so that entries compare and move at once (and the queue takes
/// half the bytes of a pair): a node's time (µs) in the high 48 bits, its index in the low 16. Times from
/// [`Queued::LATEST`] on (8.9 years) share its key, which ends the relaxation (see `relax_until`).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
struct Queued(u64);

const _: () = assert!(NODES <= 1 << 16);

impl Queued {
    const LATEST: u64 = (1 << 48) - 1;

    fn new(at: Time, node: usize) -> Self {
        // Relaxed times are never negative: states start at 0, durations last at least an epsilon.
        let time = u64::try_from(at.0).unwrap_or(0).min(Self::LATEST);
        Queued(time << 16 | (node as u64 & 0xFFFF))
    }

    /// The time it was queued for, or [`Queued::LATEST`].
    fn time(self) -> Time {
        Time((self.0 >> 16) as i64)
    }

    fn node(self) -> usize {
        (self.0 & 0xFFFF) as usize
    }

    /// Whether `at` is at or past the end of the keys' range.
    fn beyond(at: Time) -> bool {
        at.0 >= Self::LATEST as i64
    }
}

/// What the heuristic says of a state.
#[derive(Clone, Debug, Default)]
pub struct Estimate {
    /// A hard goal cannot be reached even in the relaxation.
    pub dead_end: bool,
    /// The earliest time all hard goals (and the reachable preferred ones) can hold: a lower bound on the
    /// makespan of any completion (up to the preferences it counts).
    pub makespan: Time,
    /// Actions of the relaxed plan.
    pub actions: u32,
    /// Penalties of the preferences the relaxation cannot reach: paid by every completion.
    pub forgone: Fixed,
    /// Relaxed-plan actions applicable now, in task order.
    pub helpful: Vec<ActionId, HELPFUL>,
}

/// The heuristic's precomputed index and working memory.
#[derive(Debug)]
pub struct Heuristic {
    /// Actions having each fact as a relaxed precondition: `pre_actions[pre_start[f]..pre_start[f + 1]]`.
    pre_start: [u32; MAX_FACTS + 1],
    pre_actions: Vec<u16, MAX_TASK_LITS>,
    /// Relaxed preconditions of each action.
    need: [u16; MAX_GROUND_ACTIONS],
    /// Actions with numeric conditions, the only ones whose relaxed preconditions depend on the state.
    numeric: Vec<u16, MAX_GROUND_ACTIONS>,
    /// Each action's duration when it does not depend on the state (raw time units), else -1.
    fixed_duration: [i64; MAX_GROUND_ACTIONS],
    time: [Time; NODES],
    supporter: [u16; NODES],
    /// (pseudo-fact, action) for each numeric condition false in the evaluated state.
    waiters: Vec<(u16, u16), MAX_NUM_CONDITIONS>,
    waiting: [u16; MAX_GROUND_ACTIONS],
    /// When each action may start: the latest of its preconditions released so far.
    start: [Time; MAX_GROUND_ACTIONS],
    in_plan: [bool; MAX_GROUND_ACTIONS],
    queue: BinaryHeap<Queued, Min, QUEUE>,
    stack: Vec<u16, NODES>,
    /// The facts of the hard goals and the preferences, and how many: once all have left the queue, the
    /// rest of the relaxation cannot change the estimate ([`Self::evaluate`]).
    goals: [u64; GOAL_WORDS],
    goal_count: u32,
    /// No action raises a variable: no shortage can ask for a replenisher, and the relaxation may stop at
    /// the goals.
    no_replenisher: bool,
    /// The mean duration of the task's actions that have a fixed positive one (raw time units; 0 when
    /// none has).
    step_cost: i64,
    /// What the current relaxation charges each action on top of its duration (see
    /// [`Self::evaluate`]).
    charge: i64,
    /// The relaxation running.
    mode: Relaxation,
}

/// How the relaxation times what holds in the state and what actions do. `repr(u8)`: zeroed memory (where
/// the heuristic lives) holds `Classical`.
#[repr(u8)]
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Relaxation {
    /// Facts of the state hold from time 0 (FF's relaxation).
    Classical,
    /// Facts of the state hold from when they last changed.
    Timed,
    /// As [`Relaxation::Timed`], and actions are placed as the schedule would place them after the
    /// state's happenings: a start reads what a happening made true one epsilon later, and a fact
    /// changes again only once the state's actions are done reading it (a rover does not drive off
    /// while its camera is still taking a picture there). Later times, still a lower bound.
    Scheduled,
}

const GOAL_WORDS: usize = MAX_FACTS.div_ceil(64);

// SAFETY: integer and bool arrays, `Time` (an i64), heapless vectors and a heapless binary heap (empty
// at length zero).
unsafe impl crate::Zeroable for Heuristic {}

impl Default for Heuristic {
    fn default() -> Self {
        Self::new()
    }
}

/// Calls `each` with the relaxed preconditions of `a`: positive literals at start and over all, except
/// over-all ones its own start adds. At-end conditions are left out: another action may achieve them
/// while `a` runs. With each, whether the start happening reads it (then one epsilon after the happening
/// that made it true). Plain loops, as [`for_each_failing`].
fn for_each_relaxed_read(
    task: &Task,
    a: ActionId,
    mut each: impl FnMut(FactId, bool) -> Result<(), Limit>,
) -> Result<(), Limit> {
    let Some(act) = task.action(a) else { return Ok(()) };
    let start_adds = act.add[0].of(&task.lits);
    for l in act.pre[AT_START].of(&task.lits) {
        if l.positive() {
            each(l.fact(), true)?;
        }
    }
    for l in act.pre[OVER_ALL].of(&task.lits) {
        if l.positive() && !start_adds.iter().any(|a| a.fact() == l.fact()) {
            each(l.fact(), false)?;
        }
    }
    Ok(())
}

/// The bit of a `pre_actions` entry saying that the action's start reads the fact.
const READ_AT_START: u16 = 0x8000;
const _: () = assert!(MAX_GROUND_ACTIONS <= READ_AT_START as usize);

impl Heuristic {
    /// No task's heuristic yet, all zero bytes (it lives in zeroed memory): `prepare` and `evaluate` set
    /// what they read.
    pub const fn new() -> Self {
        Heuristic {
            pre_start: [0; MAX_FACTS + 1],
            pre_actions: Vec::new(),
            need: [0; MAX_GROUND_ACTIONS],
            numeric: Vec::new(),
            fixed_duration: [0; MAX_GROUND_ACTIONS],
            time: [Time::ZERO; NODES],
            supporter: [0; NODES],
            waiters: Vec::new(),
            waiting: [0; MAX_GROUND_ACTIONS],
            start: [Time::ZERO; MAX_GROUND_ACTIONS],
            in_plan: [false; MAX_GROUND_ACTIONS],
            queue: BinaryHeap::new(),
            stack: Vec::new(),
            goals: [0; GOAL_WORDS],
            goal_count: 0,
            no_replenisher: false,
            step_cost: 0,
            charge: 0,
            mode: Relaxation::Classical,
        }
    }

    /// Builds the precondition index of `task`.
    ///
    /// # Errors
    /// [`Limit::TaskLits`] if the index does not fit.
    pub fn prepare(&mut self, task: &Task) -> Result<(), Limit> {
        let nf = task.facts.len();
        self.numeric.clear();
        for (a, act) in task.actions.iter().enumerate() {
            if act.num_pre.iter().any(|s| s.len > 0) {
                let _ = self.numeric.push(a as u16);
            }
            let constant = task.linear(act.duration[0]).is_some_and(|l| l.terms.len == 0);
            if let Some(slot) = self.fixed_duration.get_mut(a) {
                *slot = if constant || !act.durative { duration(task, act, &[]).0 } else { -1 };
            }
        }
        let fixed = self.fixed_duration.iter().take(task.actions.len()).filter(|&&d| d > 0);
        let (sum, n) = fixed.fold((0i64, 0i64), |(sum, n), &d| (sum.saturating_add(d), n + 1));
        self.step_cost = if n > 0 { sum / n } else { 0 };
        self.pre_start.iter_mut().for_each(|x| *x = 0);
        for a in 0..task.actions.len() {
            let mut n = 0u16;
            let pre_start = &mut self.pre_start;
            for_each_relaxed_read(task, ActionId(a as u16), |f, _| {
                if let Some(c) = pre_start.get_mut(usize::from(f.0) + 1) {
                    *c += 1;
                }
                n += 1;
                Ok(())
            })?;
            if let Some(slot) = self.need.get_mut(a) {
                *slot = n;
            }
        }
        // An action of fixed duration that fits no window of the timed literals never runs (a
        // transmission longer than every visibility window): it never fires, so what only it achieves
        // is unreachable, which is a proof.
        if !task.timed.is_empty() {
            let timed = |f: FactId| task.timed.iter().any(|t| t.lit.fact() == f);
            for (a, act) in task.actions.iter().enumerate() {
                if let Some(d) = exact_duration(task, act)
                    && super::schedule::fit_windows(task, act, Time::ZERO, d, timed).is_none()
                    && let Some(slot) = self.need.get_mut(a)
                {
                    *slot = NEVER;
                }
            }
        }
        for f in 0..nf {
            let prev = self.pre_start.get(f).copied().unwrap_or(0);
            if let Some(c) = self.pre_start.get_mut(f + 1) {
                *c += prev;
            }
        }
        self.goals = [0; GOAL_WORDS];
        self.goal_count = 0;
        self.no_replenisher = task
            .actions
            .iter()
            .flat_map(|act| act.num_eff.iter().flat_map(|s| s.of(&task.effects)))
            .all(|e| !e.raises());
        let preferred = task.preferences.iter().flat_map(|p| p.lits.of(&task.lits));
        for l in task.goal.of(&task.lits).iter().chain(preferred).filter(|l| l.positive()) {
            let (word, bit) = (usize::from(l.fact().0) / 64, 1u64 << (l.fact().0 % 64));
            if let Some(w) = self.goals.get_mut(word)
                && *w & bit == 0
            {
                *w |= bit;
                self.goal_count += 1;
            }
        }
        let total = self.pre_start.get(nf).copied().unwrap_or(0) as usize;
        self.pre_actions.clear();
        self.pre_actions.resize(total, 0).map_err(|_| Limit::TaskLits)?;
        // Fill using `time` as a per-fact cursor (it is reset by every evaluation).
        let mut cursor: Vec<u32, MAX_FACTS> = self.pre_start.iter().take(nf).copied().collect();
        for a in 0..task.actions.len() {
            let pre_actions = &mut self.pre_actions;
            for_each_relaxed_read(task, ActionId(a as u16), |f, at_start| {
                if let Some(c) = cursor.get_mut(usize::from(f.0)) {
                    if let Some(slot) = pre_actions.get_mut(*c as usize) {
                        *slot = a as u16 | if at_start { READ_AT_START } else { 0 };
                    }
                    *c += 1;
                }
                Ok(())
            })?;
        }
        Ok(())
    }

    /// After [`Self::evaluate`]: the earliest time `f` holds in the relaxation (`None`: never). A bound
    /// on every completion of the evaluated state only when [`Self::durations_fixed`].
    pub fn earliest(&self, f: FactId) -> Option<Time> {
        self.time.get(usize::from(f.0)).copied().filter(|&t| t < Time::MAX)
    }

    /// Whether no action's duration depends on the state (as prepared for `task`).
    pub fn durations_fixed(&self, task: &Task) -> bool {
        self.fixed_duration.iter().take(task.actions.len()).all(|&d| d >= 0)
    }

    /// Whether a hard goal is unreachable from `state` in a relaxation sound for every plan: deletes,
    /// numeric conditions and time ignored, each action split into its start (at-start and over-all
    /// conditions) and its end (at-end conditions, which another action may achieve while it runs),
    /// and only actions that fit no window of the timed literals left out. `evaluate`'s relaxation
    /// is a better guide but not a proof: it asks at-end conditions before the start.
    pub fn proves_unreachable(&mut self, task: &Task, state: &State) -> bool {
        let nf = task.facts.len();
        for f in 0..nf {
            let fact = FactId(f as u16);
            let holds = if state.is_timed(fact) {
                first_true(task, fact).is_some()
            } else {
                state.holds(Lit::new(fact, true)) || state.past_window(fact).is_some()
            };
            if let Some(t) = self.time.get_mut(f) {
                *t = if holds { Time::ZERO } else { Time::MAX };
            }
        }
        // `start` and `in_plan` mark the starts and ends that fired.
        for a in 0..task.actions.len() {
            if let (Some(s), Some(e)) = (self.start.get_mut(a), self.in_plan.get_mut(a)) {
                *s = Time::MAX;
                *e = false;
            }
        }
        let reached =
            |time: &[Time; NODES], l: &Lit| !l.positive() || time.get(usize::from(l.fact().0)) == Some(&Time::ZERO);
        // Each pass that changes nothing ends it; each that does fires at least one start or end.
        for _ in 0..=2 * task.actions.len() {
            let mut changed = false;
            for (a, act) in task.actions.iter().enumerate() {
                if self.in_plan.get(a) != Some(&false) || self.need.get(a) == Some(&NEVER) {
                    continue;
                }
                let lits = |i: usize| act.pre.get(i).map_or(&[][..], |s| s.of(&task.lits));
                let adds = |i: usize| act.add.get(i).map_or(&[][..], |s| s.of(&task.lits));
                if self.start.get(a) == Some(&Time::MAX) {
                    let own = |l: &Lit| adds(0).iter().any(|x| x.fact() == l.fact());
                    if !lits(AT_START).iter().all(|l| reached(&self.time, l))
                        || !lits(OVER_ALL).iter().all(|l| own(l) || reached(&self.time, l))
                    {
                        continue;
                    }
                    if let Some(s) = self.start.get_mut(a) {
                        *s = Time::ZERO;
                    }
                    for l in adds(0) {
                        if let Some(t) = self.time.get_mut(usize::from(l.fact().0)) {
                            *t = Time::ZERO;
                        }
                    }
                    changed = true;
                }
                if lits(AT_END).iter().all(|l| reached(&self.time, l)) {
                    if let Some(e) = self.in_plan.get_mut(a) {
                        *e = true;
                    }
                    for l in adds(1) {
                        if let Some(t) = self.time.get_mut(usize::from(l.fact().0)) {
                            *t = Time::ZERO;
                        }
                    }
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        !task.goal.of(&task.lits).iter().all(|l| reached(&self.time, l))
    }

    /// Evaluates `state`. With `timed`, the facts true in the state hold from when they last changed,
    /// so the relaxed plan follows the schedule and its makespan bound is tight; without, they hold from
    /// time 0 (FF's classical relaxation), a steadier guide while no plan is known yet. Without `timed`
    /// (and without timed literals, whose times are absolute), each action also costs the mean action
    /// duration: the earliest achievers by time alone take chains of short actions where one longer
    /// action does (a satellite slewing through two directions to reach a third), relaxed plans that
    /// count actions no plan needs, and plateaus hill-climbing gets lost on; by the number of actions
    /// alone, they take slow lifts as readily as fast ones. The estimate's makespan is then zero.
    ///
    /// # Errors
    /// [`Limit::TaskLits`] if the queue overflows.
    pub fn evaluate(&mut self, task: &Task, state: &State, timed: bool) -> Result<Estimate, Limit> {
        self.relax_until(task, state, if timed { Relaxation::Timed } else { Relaxation::Classical }, true)?;
        self.extract(task, state)
    }

    /// A lower bound on the makespan of every completion of `state` the schedule can make, as high as
    /// [`Self::evaluate`]'s (with `timed`) or higher: the [`Relaxation::Scheduled`] one, for the same
    /// goals; with the penalties of the preferences out of reach. `None` when a hard goal is out of
    /// reach. It does not guide: its later times pick other first achievers, and relaxed plans through
    /// them mislead (an idle satellite takes every image).
    ///
    /// # Errors
    /// [`Limit::TaskLits`] if the queue overflows.
    pub fn scheduled_makespan(&mut self, task: &Task, state: &State) -> Result<Option<(Time, Fixed)>, Limit> {
        self.relax_until(task, state, Relaxation::Scheduled, true)?;
        let mut makespan = Time::ZERO;
        Ok(goal_facts(&self.time, task, state, |_, t| makespan = makespan.max(t)).map(|forgone| (makespan, forgone)))
    }

    /// The whole relaxation of `state` (every fact's earliest time, [`Self::earliest`]), as
    /// [`Self::evaluate`] starts it.
    ///
    /// # Errors
    /// [`Limit::TaskLits`] if the queue overflows.
    pub fn relax(&mut self, task: &Task, state: &State, timed: bool) -> Result<(), Limit> {
        self.relax_until(task, state, if timed { Relaxation::Timed } else { Relaxation::Classical }, false)
    }

    /// The relaxation, Dijkstra over the facts by time. With `goals_only`, it stops once every goal
    /// and preference fact and open end has its time: facts leave the queue in time order, so theirs and
    /// every fact's before them are final, and so are the first achievers the relaxed plan is extracted
    /// through. (Not when an action raises a variable: a shortage asks for its replenisher, reached
    /// later.)
    fn relax_until(&mut self, task: &Task, state: &State, mode: Relaxation, goals_only: bool) -> Result<(), Limit> {
        let timed = mode != Relaxation::Classical;
        let nf = task.facts.len();
        self.charge = if timed || !task.timed.is_empty() { 0 } else { self.step_cost };
        self.mode = mode;
        let mut goals_left = if goals_only && self.no_replenisher { self.goal_count } else { u32::MAX };
        let na = task.actions.len();
        self.queue.clear();
        for f in 0..nf {
            let fact = FactId(f as u16);
            let t = if state.is_timed(fact) {
                first_true(task, fact)
            } else if state.holds(Lit::new(fact, true)) {
                Some(if timed { state.since(fact) } else { Time::ZERO })
            } else {
                state.past_window(fact).map(|(from, _)| from)
            };
            if let (Some(slot), Some(sup)) = (self.time.get_mut(f), self.supporter.get_mut(f)) {
                *slot = t.unwrap_or(Time::MAX);
                *sup = NONE;
            }
            if let Some(t) = t {
                self.queue.push(Queued::new(t, f)).map_err(|_| Limit::TaskLits)?;
            }
        }
        for p in nf..nf + 2 * task.vars.len() {
            if let (Some(slot), Some(sup)) = (self.time.get_mut(p), self.supporter.get_mut(p)) {
                *slot = Time::MAX;
                *sup = NONE;
            }
        }
        self.waiters.clear();
        for a in 0..na {
            if let (Some(w), Some(&n), Some(s), Some(p)) =
                (self.waiting.get_mut(a), self.need.get(a), self.start.get_mut(a), self.in_plan.get_mut(a))
            {
                *w = n;
                *s = Time::ZERO;
                *p = false;
            }
        }
        for i in 0..self.numeric.len() {
            let Some(&a) = self.numeric.get(i) else { break };
            let (waiting, waiters) = (&mut self.waiting, &mut self.waiters);
            for_each_failing(task, ActionId(a), state, |c| {
                if let Some(w) = waiting.get_mut(usize::from(a)) {
                    *w = w.saturating_add(1);
                }
                if let Some(p) = helper(task, c) {
                    waiters.push((p, a)).map_err(|_| Limit::NumConditions)?;
                }
                Ok(())
            })?;
        }
        // Actions without relaxed preconditions start at 0.
        for a in 0..na {
            if self.waiting.get(a) == Some(&0) {
                self.fire(task, a, Time::ZERO, state)?;
            }
        }
        while let Some(entry) = self.queue.pop() {
            if Queued::beyond(entry.time()) {
                // Past the keys' range times are not told apart: what is not reached yet gets the range's
                // end, no later than it can be reached (a lower bound, as the whole relaxation is).
                for t in self.time.iter_mut().take(nf + 2 * task.vars.len()) {
                    *t = (*t).min(entry.time());
                }
                break;
            }
            let (t, f) = (entry.time().0, entry.node() as u16);
            if self.time.get(usize::from(f)).is_none_or(|&best| best.0 < t) {
                continue; // a stale entry
            }
            if goals_left != u32::MAX {
                if self.goals.get(usize::from(f) / 64).is_some_and(|w| w & (1 << (f % 64)) != 0) {
                    goals_left = goals_left.saturating_sub(1);
                }
                let settled = |end: FactId| self.time.get(usize::from(end.0)).is_some_and(|e| e.0 <= t);
                if goals_left == 0 && state.open_ends().all(settled) {
                    break;
                }
            }
            if usize::from(f) >= nf {
                // A variable can now move: the numeric conditions waiting for it are relaxed away.
                for i in 0..self.waiters.len() {
                    let Some(&(p, a)) = self.waiters.get(i) else { break };
                    if p == f {
                        self.release(task, usize::from(a), Time(t), state)?;
                    }
                }
                continue;
            }
            // Scheduled, a start reads what a happening made true one epsilon later.
            let fact = FactId(f);
            let later = mode == Relaxation::Scheduled
                && (self.supporter.get(usize::from(f)).is_some_and(|&s| s != NONE)
                    || (state.changed_by_plan(fact) && !state.is_timed(fact)));
            let read = if later { Time(t).plus(EPSILON) } else { Time(t) };
            let from = self.pre_start.get(usize::from(f)).copied().unwrap_or(0) as usize;
            let to = self.pre_start.get(usize::from(f) + 1).copied().unwrap_or(0) as usize;
            for i in from..to {
                let Some(&entry) = self.pre_actions.get(i) else { break };
                let at = if entry & READ_AT_START != 0 { read } else { Time(t) };
                self.release(task, usize::from(entry & !READ_AT_START), at, state)?;
            }
        }
        Ok(())
    }

    /// One precondition of action `a` holds from `at`; it fires when none is left. Inlined, as `reach`:
    /// each runs for every relaxed precondition (add) of every relaxation, and the call cost as much as
    /// the body (the Cortex-M4's first deliberation 39 k instructions fewer with both).
    #[inline(always)]
    fn release(&mut self, task: &Task, a: usize, at: Time, state: &State) -> Result<(), Limit> {
        let Some(w) = self.waiting.get_mut(a) else { return Ok(()) };
        if *w == 0 || *w == NEVER {
            return Ok(());
        }
        *w -= 1;
        let Some(start) = self.start.get_mut(a) else { return Ok(()) };
        *start = (*start).max(at);
        if *w == 0 {
            let at = *start;
            self.fire(task, a, at, state)?;
        }
        Ok(())
    }

    /// Reaches node `n` (a fact or pseudo-fact) at `when` through action `a`, if that is earlier. A fact
    /// true in the state (no supporter, a finite time) keeps its time: it needs no achiever.
    #[inline(always)]
    fn reach(&mut self, n: usize, when: Time, a: usize) -> Result<(), Limit> {
        if let (Some(t), Some(sup)) = (self.time.get_mut(n), self.supporter.get_mut(n))
            && when < *t
            && !(*sup == NONE && *t < Time::MAX)
        {
            *t = when;
            *sup = a as u16;
            self.queue.push(Queued::new(when, n)).map_err(|_| Limit::TaskLits)?;
        }
        Ok(())
    }

    /// Action `a` becomes applicable at `at` in the relaxation: its adds get their earliest times.
    fn fire(&mut self, task: &Task, a: usize, at: Time, state: &State) -> Result<(), Limit> {
        let Some(act) = task.action(ActionId(a as u16)) else { return Ok(()) };
        let d = match self.fixed_duration.get(a) {
            Some(&d) if d >= 0 => Duration(d),
            _ => duration(task, act, state.values()),
        };
        let d = Duration(d.0.saturating_add(self.charge));
        let nf = task.facts.len();
        let (mut at, mut end) = (at, at.plus(d));
        if self.mode == Relaxation::Scheduled {
            for l in act.add[0].of(&task.lits).iter().chain(act.del[0].of(&task.lits)) {
                at = at.max(state.free_from(l.fact()));
            }
            for e in act.num_eff[0].of(&task.effects) {
                at = at.max(state.var_free_from(e.var));
            }
            end = at.plus(d);
            for l in act.add[1].of(&task.lits).iter().chain(act.del[1].of(&task.lits)) {
                end = end.max(state.free_from(l.fact()));
            }
            for e in act.num_eff[1].of(&task.effects) {
                end = end.max(state.var_free_from(e.var));
            }
        }
        for (i, when) in [(0, at), (1, end)] {
            for l in act.add.get(i).map_or(&[][..], |s| s.of(&task.lits)) {
                self.reach(usize::from(l.fact().0), when, a)?;
            }
            for e in act.num_eff.get(i).map_or(&[][..], |s| s.of(&task.effects)) {
                let base = nf + 2 * usize::from(e.var.0);
                if e.raises() {
                    self.reach(base, when, a)?;
                }
                if e.lowers() {
                    self.reach(base + 1, when, a)?;
                }
            }
        }
        Ok(())
    }

    /// The relaxed plan for the hard goals and the reachable preferences.
    fn extract(&mut self, task: &Task, state: &State) -> Result<Estimate, Limit> {
        let mut est = Estimate::default();
        self.stack.clear();
        let (stack, makespan) = (&mut self.stack, &mut est.makespan);
        let forgone = goal_facts(&self.time, task, state, |f, t| {
            *makespan = (*makespan).max(t);
            let _ = stack.push(f.0);
        });
        match forgone {
            Some(forgone) => est.forgone = forgone,
            None => {
                est.dead_end = true;
                return Ok(est);
            }
        }
        self.backchain(task, state, &mut est)?;
        // Resources: when the relaxed plan spends more of a variable than the state holds, it also
        // needs something that replenishes it (Metric-FF's observation, without its interval maths).
        let mut short = false;
        for v in 0..task.vars.len() {
            let var = crate::task::VarId(v as u16);
            let Some(have) = state.value(var) else { continue };
            let spent = self.spent(task, var);
            let up = task.facts.len() + 2 * v;
            if have.checked_sub(spent).is_ok_and(|left| left < Fixed::ZERO)
                && self
                    .supporter
                    .get(up)
                    .is_some_and(|&s| s != NONE && !self.in_plan.get(usize::from(s)).copied().unwrap_or(true))
            {
                self.stack.push(up as u16).map_err(|_| Limit::Facts)?;
                short = true;
            }
        }
        if short {
            self.backchain(task, state, &mut est)?;
        }
        if self.charge > 0 {
            est.makespan = Time::ZERO; // charged times bound no makespan: nothing may be pruned by them
        }
        est.helpful.sort_unstable();
        Ok(est)
    }

    /// Amount of `var` the relaxed plan's actions consume (their constant decreases).
    fn spent(&self, task: &Task, var: crate::task::VarId) -> Fixed {
        let mut total = Fixed::ZERO;
        for (a, act) in task.actions.iter().enumerate() {
            if !self.in_plan.get(a).copied().unwrap_or(false) {
                continue;
            }
            for e in act.num_eff.iter().flat_map(|s| s.of(&task.effects)) {
                if e.var == var
                    && e.op == NumOp::Increase
                    && let Some(l) = task.linear(e.value)
                    && l.terms.len == 0
                    && l.per_duration == Fixed::ZERO
                    && l.constant < Fixed::ZERO
                {
                    total = total
                        .checked_sub(l.constant.checked_div(l.divisor).unwrap_or(Fixed::ZERO))
                        .unwrap_or(Fixed::MAX);
                }
            }
        }
        total
    }

    /// Extracts the relaxed plan backwards from the goals on the stack, through first achievers.
    fn backchain(&mut self, task: &Task, state: &State, est: &mut Estimate) -> Result<(), Limit> {
        // Each action joins the plan at most once.
        let mut steps = 0usize;
        while let Some(f) = self.stack.pop() {
            steps += 1;
            if steps > NODES + MAX_GROUND_ACTIONS {
                break;
            }
            let Some(&sup) = self.supporter.get(usize::from(f)) else { continue };
            if sup == NONE {
                continue;
            }
            let a = usize::from(sup);
            match self.in_plan.get_mut(a) {
                Some(mark) if !*mark => *mark = true,
                _ => continue,
            }
            est.actions += 1;
            let mut applicable = true;
            let (supporter, stack) = (&self.supporter, &mut self.stack);
            for_each_relaxed_read(task, ActionId(sup), |p, _| {
                if supporter.get(usize::from(p.0)).is_some_and(|&s| s != NONE) {
                    applicable = false;
                    stack.push(p.0).map_err(|_| Limit::Facts)?;
                }
                Ok(())
            })?;
            for_each_failing(task, ActionId(sup), state, |c| {
                applicable = false;
                if let Some(p) = helper(task, c) {
                    stack.push(p).map_err(|_| Limit::Facts)?;
                }
                Ok(())
            })?;
            if applicable {
                let _ = est.helpful.push(ActionId(sup));
            }
        }
        Ok(())
    }
}

/// Calls `each` with every fact the goals need and its relaxed time (`time`): the hard goals, the open
/// ends, and the facts of the preferences reachable and not met yet. Gives the penalties of the
/// preferences out of reach, or `None` when a hard goal or an open end is.
fn goal_facts(time: &[Time; NODES], task: &Task, state: &State, mut each: impl FnMut(FactId, Time)) -> Option<Fixed> {
    let reached = |f: FactId| time.get(usize::from(f.0)).copied().filter(|&t| t < Time::MAX);
    let hard = task.goal.of(&task.lits).iter().filter(|l| l.positive()).map(|l| l.fact());
    // An open at-end condition is a goal too: no plan ends before it is met.
    for f in hard.chain(state.open_ends()) {
        each(f, reached(f)?);
    }
    let mut forgone = Fixed::ZERO;
    for p in task.preferences.iter() {
        let lits = p.lits.of(&task.lits);
        let positive = || lits.iter().filter(|l| l.positive()).map(|l| l.fact());
        if !positive().all(|f| reached(f).is_some()) {
            forgone = forgone.checked_add(p.penalty).unwrap_or(Fixed::MAX);
        } else if !lits.iter().all(|&l| state.holds(l)) {
            positive().filter_map(|f| reached(f).map(|t| (f, t))).for_each(|(f, t)| each(f, t));
        }
    }
    Some(forgone)
}

/// The shortest duration of `act` with variable values `values` (epsilon when undefined).
fn duration(task: &Task, act: &crate::task::GroundAction, values: &[Option<Fixed>]) -> Duration {
    if !act.durative {
        return Duration::ZERO;
    }
    let lo = task.eval(act.duration[0], values, Fixed::ZERO).unwrap_or(Fixed::ZERO);
    Duration::from_seconds(lo).max(EPSILON)
}

/// The duration of `act` when it is one constant (not a range, not state-dependent).
fn exact_duration(task: &Task, act: &crate::task::GroundAction) -> Option<Duration> {
    if !act.durative {
        return Some(Duration::ZERO);
    }
    let [lo, hi] =
        act.duration.map(|e| task.linear(e).filter(|l| l.terms.len == 0).map(|_| task.eval(e, &[], Fixed::ZERO)));
    match (lo, hi) {
        (Some(Some(lo)), Some(Some(hi))) if lo == hi => Some(Duration::from_seconds(lo).max(EPSILON)),
        _ => None,
    }
}

/// The first time a fact with timed literals holds: 0 if it holds initially, else its first positive
/// literal.
fn first_true(task: &Task, f: FactId) -> Option<Time> {
    if task.init.contains(f) {
        return Some(Time::ZERO);
    }
    task.timed.iter().find(|t| t.lit.fact() == f && t.lit.positive()).map(|t| t.at)
}

/// Calls `each` with every numeric condition of action `a` (at start, over all, at end) that is false
/// in `state`. Plain loops: it runs for the numeric actions of every relaxation, and the iterator chain
/// it replaces stayed an out-of-line call (the loops took 29 k instructions off the seed's first
/// deliberation on the Cortex-M4).
fn for_each_failing<'t>(
    task: &'t Task,
    a: ActionId,
    state: &State,
    mut each: impl FnMut(&'t NumCondition) -> Result<(), Limit>,
) -> Result<(), Limit> {
    let Some(act) = task.action(a) else { return Ok(()) };
    for span in act.num_pre {
        for c in span.of(&task.conditions) {
            let holds = task.eval(c.expr, state.values(), Fixed::ZERO).is_some_and(|x| match c.sign {
                Sign::NonNegative => x >= Fixed::ZERO,
                Sign::Positive => x > Fixed::ZERO,
                Sign::Zero => x == Fixed::ZERO,
            });
            if !holds {
                each(c)?;
            }
        }
    }
    Ok(())
}

/// The pseudo-fact a false condition waits for: its first variable moving the right way. `None` for a
/// condition without variables (never true).
fn helper(task: &Task, c: &NumCondition) -> Option<u16> {
    let l = task.linear(c.expr)?;
    let &(v, coef) = l.terms.of(&task.terms).first()?;
    let base = task.facts.len() + 2 * usize::from(v.0);
    u16::try_from(if coef > Fixed::ZERO { base } else { base + 1 }).ok()
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::agent::controller::tests::zeroed;
    use crate::ground::tests::grounded;
    use crate::plan::schedule::Journal;
    use std::boxed::Box;

    /// Roads on from where the goals are seen, so the relaxation goes on past them; and a slow track
    /// that reaches the preferred place first, later than the roads do.
    const DOMAIN: &str = "(define (domain roads) (:requirements :durative-actions :typing)
        (:types place)
        (:predicates (at ?p - place) (road ?a ?b - place) (track ?a ?b - place) (seen ?p - place))
        (:durative-action go :parameters (?a ?b - place) :duration (= ?duration 10)
          :condition (and (at start (at ?a)) (at start (road ?a ?b)))
          :effect (and (at start (not (at ?a))) (at end (at ?b)) (at end (seen ?b))))
        (:durative-action crawl :parameters (?a ?b - place) :duration (= ?duration 100)
          :condition (and (at start (at ?a)) (at start (track ?a ?b)))
          :effect (and (at start (not (at ?a))) (at end (at ?b)) (at end (seen ?b)))))";
    const PROBLEM: &str = "(define (problem p) (:domain roads) (:objects a b c d e f - place)
        (:init (at a) (road a b) (road b c) (road c e) (road e d) (road d f) (road b a) (track b d))
        (:goal (and (seen b) (seen c) (preference far (seen d)))))";

    fn same(a: &Estimate, b: &Estimate) -> bool {
        (a.dead_end, a.makespan, a.actions, a.forgone, &a.helpful[..])
            == (b.dead_end, b.makespan, b.actions, b.forgone, &b.helpful[..])
    }

    /// The grounded task of a problem, its heuristic prepared, and its initial state.
    fn prepared(domain_text: &str, problem_text: &str) -> (Box<Task>, Box<Heuristic>, Box<State>) {
        let (_, _, task) = grounded(domain_text, problem_text);
        let mut h = zeroed::<Heuristic>();
        h.prepare(&task).unwrap();
        let mut state = Box::new(State::new());
        state.reset(&task);
        (task, h, state)
    }

    /// Checks the estimate stopped at the goals against the whole relaxation's, from the initial state
    /// and each state one action from it, timed and not; how many states had a relaxed plan.
    fn stopped_is_whole(domain_text: &str, problem_text: &str) -> usize {
        let (task, mut h, mut state) = prepared(domain_text, problem_text);
        let mut journal = Box::new(Journal::new());
        let mut checked = 0;
        for a in (0..task.actions.len()).map(|a| Some(ActionId(a as u16))).chain([None]) {
            journal.begin(0);
            if let Some(a) = a
                && state.apply_after(&task, a, Time::ZERO, &mut journal).is_err()
            {
                assert!(state.undo(&mut journal));
                continue;
            }
            for timed in [false, true] {
                let stopped = h.evaluate(&task, &state, timed).unwrap();
                h.relax(&task, &state, timed).unwrap();
                let whole = h.extract(&task, &state).unwrap();
                assert!(same(&stopped, &whole), "after {a:?}: {stopped:?} != {whole:?}");
                checked += usize::from(!stopped.dead_end && stopped.actions > 0);
            }
            assert!(state.undo(&mut journal));
        }
        checked
    }

    #[test]
    fn queue_entries_order_by_time_then_node_and_times_past_the_keys_range_share_one() {
        let at = |seconds: i64| Time(seconds * 1_000_000);
        assert!(Queued::new(at(5), 9) < Queued::new(at(6), 1));
        assert!(Queued::new(at(5), 1) < Queued::new(at(5), 2));
        assert_eq!((Queued::new(at(5), 7).time(), Queued::new(at(5), 7).node()), (at(5), 7));
        // 8.9 years and later: one key per node, last out.
        let late = Queued::new(Time(Queued::LATEST as i64 + 1), 3);
        assert_eq!(late, Queued::new(Time::MAX, 3));
        assert!(Queued::beyond(late.time()) && Queued::new(Time(Queued::LATEST as i64 - 1), 9) < late);
    }

    /// Roads that take years. Up to 8.9 years the relaxation tells times apart to the microsecond;
    /// past that it stops, every place not reached yet reachable from then: still a lower bound.
    #[test]
    fn past_its_keys_range_the_relaxation_stops_with_a_lower_bound() {
        let year = 31_536_000;
        let domain = DOMAIN.replace("(= ?duration 10)", &std::format!("(= ?duration {})", 4 * year));
        let domain = domain.replace("(= ?duration 100)", &std::format!("(= ?duration {})", 40 * year));
        let (task, mut h, state) = prepared(&domain, PROBLEM);
        let est = h.evaluate(&task, &state, true).unwrap();
        // Seen b after 4 years and c after 8, exactly; d, 16 years away by road, from 8.9.
        assert!(!est.dead_end);
        assert_eq!(est.makespan, Time(Queued::LATEST as i64));
        // Roads of a year are timed exactly: c is seen after two, d sooner by the track.
        let domain = DOMAIN.replace("(= ?duration 10)", &std::format!("(= ?duration {})", year));
        let (task, mut h, state) = prepared(&domain, PROBLEM);
        assert_eq!(h.evaluate(&task, &state, true).unwrap().makespan, Time(2 * year * 1_000_000));
    }

    #[test]
    fn the_estimate_stopped_at_the_goals_is_the_whole_relaxations() {
        assert!(stopped_is_whole(DOMAIN, PROBLEM) >= 4);
        // The rover's battery only falls: no shortage asks for a replenisher, so it stops there too.
        let seed = stopped_is_whole(
            include_str!("../../../domains/rover/domain.pddl"),
            include_str!("../../../domains/rover/seed.pddl"),
        );
        assert!(seed >= 4, "{seed} states");
    }

    /// A direction reached through two quick slews (2 + 2 seconds) sooner than by the direct one (6): the
    /// relaxation by time alone takes the chain, the one charging each action the mean duration (10/3)
    /// takes the single slew, as a plan would.
    #[test]
    fn before_a_plan_the_relaxation_charges_each_action_the_mean_duration() {
        let domain_text = "(define (domain slew) (:requirements :durative-actions :typing :fluents)
            (:types direction) (:predicates (pointing ?d - direction))
            (:functions (slew_time ?a ?b - direction))
            (:durative-action turn :parameters (?from ?to - direction) :duration (= ?duration (slew_time ?from ?to))
              :condition (at start (pointing ?from))
              :effect (and (at start (not (pointing ?from))) (at end (pointing ?to)))))";
        let problem_text = "(define (problem p) (:domain slew) (:objects a b c - direction)
            (:init (pointing a) (= (slew_time a b) 2) (= (slew_time b c) 2) (= (slew_time a c) 6))
            (:goal (pointing c)))";
        let (task, mut h, state) = prepared(domain_text, problem_text);
        assert_eq!(task.actions.len(), 3);
        let timed = h.evaluate(&task, &state, true).unwrap();
        assert_eq!((timed.actions, timed.makespan), (2, Time::from_seconds(Fixed::from_int(4))));
        let charged = h.evaluate(&task, &state, false).unwrap();
        assert_eq!((charged.actions, charged.makespan), (1, Time::ZERO), "{charged:?}");
        assert_eq!(charged.helpful.len(), 1);
    }

    /// From each state a rover's best plan passes through, the bound that follows the schedule is at
    /// least the guiding one and at most the plan's makespan (the rest of the plan completes the state);
    /// and somewhere it is higher: the rover cannot leave before its picture there is taken, and a
    /// downlink starts an epsilon after the picture it sends.
    fn scheduled_bounds_along_the_best_plan(problem_text: &str) -> usize {
        use crate::plan::search::{Planner, Progress};
        use crate::plan::trail::{Placing, Trail};
        let domain_text = include_str!("../../../domains/rover/domain.pddl");
        let (task, mut h, _) = prepared(domain_text, problem_text);
        let mut planner = zeroed::<Planner>();
        planner.start(&task).unwrap();
        while planner.step(&task, 1024) == Progress::Searching {}
        let best = planner.best().unwrap();
        let mut trail = Box::new(Trail::new());
        trail.reset(&task);
        let mut higher = 0;
        for &(a, _) in best.steps.iter() {
            let guiding = h.evaluate(&task, trail.state(), true).unwrap().makespan;
            let (scheduled, _) = h.scheduled_makespan(&task, trail.state()).unwrap().unwrap();
            assert!(guiding <= scheduled && scheduled <= best.makespan, "{guiding:?} {scheduled:?} {best:?}");
            higher += usize::from(scheduled > guiding);
            trail.push(&task, Placing::earliest(a)).unwrap();
        }
        assert_eq!(trail.state().makespan(), best.makespan);
        higher
    }

    #[test]
    fn the_scheduled_bound_lies_between_the_guiding_one_and_the_plans_makespan() {
        let two = scheduled_bounds_along_the_best_plan(include_str!("../../../tests/data/rover-online-g2.pddl"));
        assert!(two >= 2, "{two} states");
        let four = scheduled_bounds_along_the_best_plan(include_str!("../../../domains/rover/online-g4.pddl"));
        assert!(four >= 2, "{four} states");
    }
}
