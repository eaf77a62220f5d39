//! The search state: the facts and values the plan so far leads to, and for each fact and variable
//! when it last changed and until when scheduled actions read it. Applying an action places it at the
//! earliest start that keeps every earlier-scheduled action valid: after the last change of what it
//! reads, after the last read and change of what it writes (one epsilon apart, VAL's mutex rule),
//! inside the windows of timed literals. Plans are therefore partially ordered by their causal and
//! interference links only, and independent actions (two rovers) run in parallel.
//!
//! A fact an action holds only while it runs (added at its start, deleted at its end: a match lit)
//! leaves a window behind: another action may be placed inside it (mending the fuse by that light),
//! which is how required concurrency is planned.
//!
//! An at-end condition may also be left open when the action is placed: another action, placed later
//! inside it, must achieve it by its end (a handle turned and held until the door it opens is pushed).
//! Until then the state is not a plan's end; an achiever too late for it is not applicable.
//!
//! Every write is journalled, so a successor is evaluated in place and undone, not copied.
//!
//! The small helpers every application calls per fact or variable it reads or writes are
//! `#[inline(always)]`: the flight profile (opt-level "s") would keep their calls, which on the
//! Cortex-M4 cost about as much as their bodies.

use crate::limits::{MAX_FACTS, MAX_PLAN_STEPS, MAX_VARS};
use crate::num::Fixed;
use crate::task::{AT_END, AT_START, ActionId, FactId, Lit, NumCondition, NumOp, OVER_ALL, Sign, Task, VarId};
use crate::time::{Duration, EPSILON, Time};
use heapless::{Deque, Vec};

/// New values of the variables one happening writes.
type Updates = Vec<(VarId, Fixed), 16>;

/// "Never changed or read since the initial state."
const INITIAL: Time = Time(i64::MIN);

/// Entries a journal holds: the writes of the newest applications, about six each in the rover domain
/// (each fact or variable an action touches is saved once per kind of write).
pub const JOURNAL: usize = 128;

/// At-end conditions a state holds open at once, waiting for an action placed inside their own.
pub const OPEN_ENDS: usize = 2;

/// One write's undo. 24 bytes: a fact's window and a variable's value, which few writes change, are
/// saved apart from the times every write changes.
#[derive(Clone, Copy, Debug)]
enum Saved {
    Fact {
        fact: u16,
        on: bool,
        changed: Time,
        free: Time,
    },
    Window {
        fact: u16,
        window: (Time, Time),
    },
    Var {
        var: u16,
        changed: Time,
        read: Time,
    },
    Value {
        var: u16,
        value: Option<Fixed>,
    },
    Makespan(Time),
    /// An open end was added (undo: remove the last one).
    Opened,
    /// The open end at this index was met (undo: put it back).
    Met(u8, FactId, Time),
}

/// The writes of the applications that led to a state, one level per application, to undo them newest
/// first. When it is full, the oldest level's entries make room: the levels from `floor` on can be
/// undone.
#[derive(Debug)]
pub struct Journal {
    /// A ring of the newest writes: `len` of them from `start`.
    saved: [Saved; JOURNAL],
    start: usize,
    len: usize,
    /// Levels held (from `floor` on), and the entries of each: the newest's in `newest`, the others'
    /// in `older`, oldest first.
    held: usize,
    older: Deque<u16, MAX_PLAN_STEPS>,
    newest: u16,
    /// Levels below this one lost their entries.
    floor: usize,
    /// The newest level alone outgrew the journal: it cannot be undone.
    lost: bool,
}

const _: () = assert!(JOURNAL.is_power_of_two());

impl Default for Journal {
    fn default() -> Self {
        Self::new()
    }
}

impl Journal {
    pub const fn new() -> Self {
        Journal {
            // What zeroed memory holds (the planner lives in it): an entry of no level, never read.
            saved: [Saved::Fact { fact: 0, on: false, changed: Time::ZERO, free: Time::ZERO }; JOURNAL],
            start: 0,
            len: 0,
            held: 0,
            older: Deque::new(),
            newest: 0,
            floor: 0,
            lost: false,
        }
    }

    /// Forgets every level: the state is a new base.
    pub fn clear(&mut self) {
        self.forget(0);
    }

    /// Forgets every level: the state, at `depth`, is a new base.
    fn forget(&mut self, depth: usize) {
        (self.start, self.len, self.held, self.newest, self.floor, self.lost) = (0, 0, 0, 0, depth, false);
        self.older.clear();
    }

    /// Opens a level for the next application's writes (the state's depth is `depth`, this level's).
    pub fn begin(&mut self, depth: usize) {
        if self.lost || self.floor + self.held != depth {
            // The last level could not be kept: none below this one can be undone.
            self.forget(depth);
        }
        if self.held > 0 {
            if self.older.is_full() {
                self.drop_oldest();
            }
            let _ = self.older.push_back(self.newest);
        }
        self.newest = 0;
        self.held += 1;
    }

    /// The lowest depth undoing can reach.
    pub fn floor(&self) -> usize {
        if self.lost { self.floor + self.held } else { self.floor }
    }

    fn drop_oldest(&mut self) {
        if let Some(n) = self.older.pop_front() {
            let n = usize::from(n);
            self.start = (self.start + n) & (JOURNAL - 1);
            self.len -= n;
            self.held -= 1;
            self.floor += 1;
        }
    }

    #[inline(always)]
    fn save(&mut self, s: Saved) {
        // The oldest levels make room (one may hold no entry, so as many as it takes).
        while self.len == JOURNAL {
            if self.older.is_empty() {
                self.lost = true;
                return;
            }
            self.drop_oldest();
        }
        if let Some(slot) = self.saved.get_mut((self.start + self.len) & (JOURNAL - 1)) {
            *slot = s;
            self.len += 1;
            self.newest += 1;
        }
    }

    /// The newest level's writes, newest first, removed; `None` when it cannot be undone.
    fn pop_level(&mut self) -> Option<impl Iterator<Item = Saved> + '_> {
        if self.lost || self.held == 0 {
            return None;
        }
        let n = usize::from(self.newest);
        self.held -= 1;
        self.newest = if self.held > 0 { self.older.pop_back().unwrap_or(0) } else { 0 };
        self.len -= n;
        let (start, len) = (self.start, self.len);
        Some((0..n).rev().filter_map(move |k| self.saved.get((start + len + k) & (JOURNAL - 1)).copied()))
    }
}

/// Why an action cannot be applied in a state.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum NotApplicable {
    Condition,
    /// The duration is undefined, not positive, or its bounds are contradictory.
    Duration,
    /// No start time satisfies the timed literal windows.
    Window,
    /// A value is undefined or out of range.
    Arithmetic,
}

/// Facts, values and their timing after a sequence of actions.
#[derive(Clone, Debug)]
pub struct State {
    on: [bool; MAX_FACTS],
    /// Facts that timed literals change: their value depends on the time, not on the plan.
    timed: [bool; MAX_FACTS],
    changed: [Time; MAX_FACTS],
    /// The earliest time each fact may change again: one epsilon after its last change, and not before
    /// the actions that read it are done with it.
    free: [Time; MAX_FACTS],
    /// For a false fact that an action held only while it ran, that interval (`INITIAL` when none).
    window: [(Time, Time); MAX_FACTS],
    values: [Option<Fixed>; MAX_VARS],
    var_changed: [Time; MAX_VARS],
    var_read: [Time; MAX_VARS],
    makespan: Time,
    /// At-end conditions left open: the fact and the end by which an action must make it true.
    open_ends: Vec<(FactId, Time), OPEN_ENDS>,
}

/// Where an applied action was placed.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Placement {
    pub start: Time,
    pub duration: Duration,
}

impl State {
    /// The state of no task, all zero bytes (the planner lives in zeroed memory); [`State::reset`] makes it
    /// a task's initial state.
    pub const fn new() -> Self {
        State {
            on: [false; MAX_FACTS],
            timed: [false; MAX_FACTS],
            changed: [Time::ZERO; MAX_FACTS],
            window: [(Time::ZERO, Time::ZERO); MAX_FACTS],
            free: [Time::ZERO; MAX_FACTS],
            values: [None; MAX_VARS],
            var_changed: [Time::ZERO; MAX_VARS],
            var_read: [Time::ZERO; MAX_VARS],
            makespan: Time::ZERO,
            open_ends: Vec::new(),
        }
    }

    /// The initial state of `task`.
    pub fn reset(&mut self, task: &Task) {
        let n = task.facts.len();
        for (i, on) in self.on.iter_mut().enumerate().take(n) {
            *on = task.init.contains(FactId(i as u16));
        }
        self.timed.iter_mut().take(n).for_each(|t| *t = false);
        for t in task.timed.iter() {
            if let Some(slot) = self.timed.get_mut(usize::from(t.lit.fact().0)) {
                *slot = true;
            }
        }
        self.changed.iter_mut().take(n).for_each(|t| *t = INITIAL);
        self.window.iter_mut().take(n).for_each(|w| *w = (INITIAL, INITIAL));
        self.free.iter_mut().take(n).for_each(|t| *t = INITIAL);
        for (slot, init) in self.values.iter_mut().zip(task.init_values.iter()) {
            *slot = *init;
        }
        let m = task.vars.len();
        self.var_changed.iter_mut().take(m).for_each(|t| *t = INITIAL);
        self.var_read.iter_mut().take(m).for_each(|t| *t = INITIAL);
        self.makespan = Time::ZERO;
        self.open_ends.clear();
    }

    /// Whether `lit` holds in the state; a literal on a timed fact "holds" here, its windows are
    /// checked when the action is placed in time.
    pub fn holds(&self, lit: Lit) -> bool {
        let i = usize::from(lit.fact().0);
        self.timed.get(i).copied().unwrap_or(false) || self.on.get(i).copied().unwrap_or(false) == lit.positive()
    }

    /// For a false fact, the interval it last held (its adder's time to its deleter's).
    pub fn past_window(&self, f: FactId) -> Option<(Time, Time)> {
        let i = usize::from(f.0);
        match (self.on.get(i), self.window.get(i)) {
            (Some(false), Some(&(from, until))) if until != INITIAL => Some((from.max(Time::ZERO), until)),
            _ => None,
        }
    }

    /// Whether `lit` holds now, or (positive) held in a past window an action could still be placed in.
    fn available(&self, lit: Lit) -> bool {
        self.holds(lit) || (lit.positive() && self.past_window(lit.fact()).is_some())
    }

    /// Whether timed literals change fact `f`.
    pub fn is_timed(&self, f: FactId) -> bool {
        self.timed.get(usize::from(f.0)).copied().unwrap_or(false)
    }

    pub fn values(&self) -> &[Option<Fixed>] {
        &self.values
    }

    /// Whether no at-end condition is left open: only then can the state end a plan.
    pub fn settled(&self) -> bool {
        self.open_ends.is_empty()
    }

    /// The facts at-end conditions wait for.
    pub fn open_ends(&self) -> impl Iterator<Item = FactId> + '_ {
        self.open_ends.iter().map(|&(f, _)| f)
    }

    /// The end of the last happening scheduled so far.
    pub fn makespan(&self) -> Time {
        self.makespan
    }

    /// When fact `f` became what it is now (0 for the initial state).
    pub fn since(&self, f: FactId) -> Time {
        self.changed.get(usize::from(f.0)).copied().unwrap_or(INITIAL).max(Time::ZERO)
    }

    /// Whether every numeric condition holds with the values `value` gives and `?duration = d`.
    #[inline(always)]
    fn numeric_holds(
        task: &Task,
        conds: &[NumCondition],
        value: impl Fn(VarId) -> Option<Fixed>,
        d: Fixed,
    ) -> Result<bool, NotApplicable> {
        for c in conds {
            let x = task.eval_with(c.expr, &value, d).ok_or(NotApplicable::Arithmetic)?;
            let ok = match c.sign {
                Sign::NonNegative => x >= Fixed::ZERO,
                Sign::Positive => x > Fixed::ZERO,
                Sign::Zero => x == Fixed::ZERO,
            };
            if !ok {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// Whether the goal literals and conditions hold at the end.
    pub fn satisfies(&self, task: &Task, lits: crate::pddl::ast::Span, conds: crate::pddl::ast::Span) -> bool {
        lits.of(&task.lits).iter().all(|&l| self.holds(l))
            && Self::numeric_holds(task, conds.of(&task.conditions), |v| self.value(v), Fixed::ZERO).unwrap_or(false)
    }

    /// Whether the fact conditions of `a` allow it: at-start ones hold, over-all and at-end ones hold
    /// after its own start effects. (Numeric conditions, duration and windows are checked by `apply`.)
    pub fn may_apply(&self, task: &Task, a: ActionId) -> bool {
        let Some(act) = task.action(a) else { return false };
        let lits = |i: usize| act.pre.get(i).map_or(&[][..], |s| s.of(&task.lits));
        if !lits(AT_START).iter().all(|&l| self.available(l)) {
            return false;
        }
        let adds = act.add[0].of(&task.lits);
        let dels = act.del[0].of(&task.lits);
        let added = |f: FactId| adds.iter().any(|l| l.fact() == f);
        let deleted = |f: FactId| dels.iter().any(|l| l.fact() == f) && !added(f);
        let met = |l: &Lit| {
            if l.positive() {
                added(l.fact()) || (self.available(*l) && !deleted(l.fact()))
            } else {
                deleted(l.fact()) || (self.holds(*l) && !added(l.fact()))
            }
        };
        // Positive at-end conditions not met now are left open, as many as there is room for.
        let open = lits(AT_END)
            .iter()
            .filter(|l| !met(l))
            .try_fold(0usize, |n, &l| self.left_open(task, act, l).then_some(n + 1));
        lits(OVER_ALL).iter().all(met) && open.is_some_and(|n| self.open_ends.len() + n <= OPEN_ENDS)
    }

    /// Whether at-end condition `l` of `act` is left open: positive, not added by its own start, and
    /// not available now or deleted by its own start (as `may_apply` counts them).
    fn left_open(&self, task: &Task, act: &crate::task::GroundAction, l: Lit) -> bool {
        let at_start = |s: crate::pddl::ast::Span| s.of(&task.lits).iter().any(|x| x.fact() == l.fact());
        l.positive() && !at_start(act.add[0]) && (!self.available(l) || at_start(act.del[0]))
    }

    /// Whether `a` holds a fact only while it runs (adds it at its start, deletes it at its end): the
    /// window it leaves may have to open later than its earliest start (a match lit for the next fuse).
    pub fn makes_window(task: &Task, a: ActionId) -> bool {
        task.action(a).is_some_and(|act| {
            let dels = act.del[1].of(&task.lits);
            act.add[0].of(&task.lits).iter().any(|l| dels.iter().any(|d| d.fact() == l.fact()))
        })
    }

    /// The shortest and longest duration `act` may take here, evaluated before its start.
    #[inline(always)]
    fn durations(&self, task: &Task, act: &crate::task::GroundAction) -> Result<(Fixed, Fixed), NotApplicable> {
        let lo = task.eval(act.duration[0], &self.values, Fixed::ZERO).ok_or(NotApplicable::Duration)?;
        // An exact duration (`=`) is one expression: evaluated once.
        let hi = if act.duration[1] == act.duration[0] {
            lo
        } else {
            task.eval(act.duration[1], &self.values, Fixed::ZERO).ok_or(NotApplicable::Duration)?
        };
        let lo = if act.durative { lo.max(EPSILON.seconds()) } else { lo };
        if lo > hi || (act.durative && lo <= Fixed::ZERO) {
            return Err(NotApplicable::Duration);
        }
        Ok((lo, hi))
    }

    /// What applying `a` adds to the state's [`hash`](State::hash) (wrapping), found from the facts and
    /// values alone, without placing it: `None` when the result may depend on where it is placed (it
    /// leaves a window behind, an at-end condition is or would be left open, a longer duration may be
    /// chosen and an effect reads it) or a duration or value is undefined. Applicability is not checked:
    /// an action that does not apply gets the change it would make.
    pub fn hash_change(&self, task: &Task, a: ActionId) -> Option<u64> {
        let act = task.action(a)?;
        let lits = |s: crate::pddl::ast::Span| s.of(&task.lits);
        if !self.open_ends.is_empty() || Self::makes_window(task, a) {
            return None;
        }
        if lits(act.pre[AT_END]).iter().any(|&l| self.left_open(task, act, l)) {
            return None;
        }
        let (d, hi) = self.durations(task, act).ok()?;
        let effects = |i: usize| act.num_eff.get(i).map_or(&[][..], |s| s.of(&task.effects));
        let reads_duration = || {
            effects(0)
                .iter()
                .chain(effects(1))
                .any(|e| task.linear(e.value).is_some_and(|l| l.per_duration != Fixed::ZERO))
        };
        if hi > d && reads_duration() {
            return None;
        }
        // The facts it writes, in the order `apply_after` writes them, each with its last value. One it
        // leaves false it did not add (that would leave a window), so its window stays as it is.
        let mut facts: Vec<(FactId, bool), 16> = Vec::new();
        let writes = [(act.del[0], false), (act.add[0], true), (act.del[1], false), (act.add[1], true)];
        for (span, on) in writes {
            for l in lits(span) {
                let f = l.fact();
                match facts.iter_mut().find(|(g, _)| *g == f) {
                    Some(entry) => entry.1 = on,
                    None => facts.push((f, on)).ok()?,
                }
            }
        }
        let mut change = 0u64;
        for &(f, on) in &facts {
            let i = usize::from(f.0);
            change = change.wrapping_add(fact_key(i, on, *self.window.get(i)?)).wrapping_sub(self.fact_key(i));
        }
        if effects(0).is_empty() && effects(1).is_empty() {
            return Some(change);
        }
        // The values it writes: the start's from the state, the end's after them; the last write wins.
        let mut start = Updates::new();
        Self::updates_with(task, effects(0), d, |v| self.value(v), &mut start).ok()?;
        let after_start = |v: VarId| start.iter().rev().find(|(w, _)| *w == v).map_or(self.value(v), |&(_, x)| Some(x));
        let mut end = Updates::new();
        Self::updates_with(task, effects(1), d, after_start, &mut end).ok()?;
        let mut last = Updates::new();
        for &(v, x) in start.iter().chain(&end) {
            match last.iter_mut().find(|(w, _)| *w == v) {
                Some(entry) => entry.1 = x,
                None => last.push((v, x)).ok()?,
            }
        }
        for &(v, x) in &last {
            change = change.wrapping_add(var_key(v, Some(x))).wrapping_sub(var_key(v, self.value(v)));
        }
        Some(change)
    }

    /// Fact `i`'s term of the [`hash`](State::hash).
    fn fact_key(&self, i: usize) -> u64 {
        match (self.on.get(i), self.window.get(i)) {
            (Some(&on), Some(&window)) => fact_key(i, on, window),
            _ => 0,
        }
    }

    /// Applies action `a` at its earliest valid start no earlier than `not_before`, journalling every
    /// write in `journal`'s newest level.
    ///
    /// # Errors
    /// [`NotApplicable`]. An end effect found out of range is found after the start's writes, which the
    /// level then holds: undo it ([`super::trail::Trail::push`] does).
    pub fn apply_after(
        &mut self,
        task: &Task,
        a: ActionId,
        not_before: Time,
        journal: &mut Journal,
    ) -> Result<Placement, NotApplicable> {
        let act = task.action(a).ok_or(NotApplicable::Condition)?;
        let lits = |i: usize| act.pre.get(i).map_or(&[][..], |s| s.of(&task.lits));
        let nums = |i: usize| act.num_pre.get(i).map_or(&[][..], |s| s.of(&task.conditions));
        let adds = |i: usize| act.add.get(i).map_or(&[][..], |s| s.of(&task.lits));
        let dels = |i: usize| act.del.get(i).map_or(&[][..], |s| s.of(&task.lits));
        let effects = |i: usize| act.num_eff.get(i).map_or(&[][..], |s| s.of(&task.effects));
        let added_at_start = |f: FactId| adds(0).iter().any(|l| l.fact() == f);

        if !self.may_apply(task, a) {
            return Err(NotApplicable::Condition);
        }
        let (lo, hi) = self.durations(task, act)?;
        let mut reads_at_start: Vec<VarId, 16> = Vec::new();
        let mut reads_at_end: Vec<VarId, 16> = Vec::new();
        let start_reads = nums(AT_START)
            .iter()
            .chain(nums(OVER_ALL))
            .map(|c| c.expr)
            .chain(act.duration)
            .chain(effects(0).iter().map(|e| e.value));
        for e in start_reads {
            collect_vars(task, e, &mut reads_at_start);
        }
        for e in nums(AT_END).iter().map(|c| c.expr).chain(effects(1).iter().map(|e| e.value)) {
            collect_vars(task, e, &mut reads_at_end);
        }
        // The earliest start with duration `d` (`unfitted`: before the timed literals' windows).
        let mut start_updates = Updates::new();
        let place = |d: Fixed, start_updates: &mut Updates, unfitted: &mut Time| -> Result<Time, NotApplicable> {
            if !Self::numeric_holds(task, nums(AT_START), |v| self.value(v), d)? {
                return Err(NotApplicable::Condition);
            }
            // Values after the start effects, for over-all and at-end conditions.
            start_updates.clear();
            self.updates(task, effects(0), d, start_updates)?;
            let after = |v: VarId| start_updates.iter().find(|(w, _)| *w == v).map_or(self.value(v), |&(_, x)| Some(x));
            if !Self::numeric_holds(task, nums(OVER_ALL), after, d)?
                || !Self::numeric_holds(task, nums(AT_END), after, d)?
            {
                return Err(NotApplicable::Condition);
            }

            // Earliest start.
            let dur = Duration::from_seconds(d);
            let mut s = not_before;
            let after_change = |t: Time| if t == INITIAL { Time::ZERO } else { t.plus(EPSILON) };
            let before_end = |t: Time| Time(t.0.saturating_sub(dur.0));
            let own = |f: FactId| added_at_start(f) || dels(0).iter().any(|l| l.fact() == f);
            // Conditions met only in a past window bound the start from above too.
            let mut latest = Time::MAX;
            let in_window = |l: &Lit| if self.holds(*l) { None } else { self.past_window(l.fact()) };
            for &l in lits(AT_START) {
                if let Some((from, until)) = in_window(&l) {
                    s = s.max(from.plus(EPSILON));
                    latest = latest.min(Time(until.0.saturating_sub(EPSILON.0)));
                } else if !own(l.fact()) {
                    s = s.max(after_change(self.fact_changed(l.fact())));
                }
            }
            // An invariant is not read by the start happening (VAL checks it on the open interval), so it
            // may begin at the very time its fact changes.
            let since_change = |t: Time| if t == INITIAL { Time::ZERO } else { t };
            for &l in lits(OVER_ALL) {
                if own(l.fact()) {
                    continue;
                }
                if let Some((from, until)) = in_window(&l) {
                    s = s.max(from);
                    latest = latest.min(before_end(until));
                } else {
                    s = s.max(since_change(self.fact_changed(l.fact())));
                }
            }
            for &l in lits(AT_END) {
                if own(l.fact()) || self.left_open(task, act, l) {
                    continue;
                }
                if let Some((from, until)) = in_window(&l) {
                    s = s.max(before_end(from.plus(EPSILON)));
                    latest = latest.min(before_end(Time(until.0.saturating_sub(EPSILON.0))));
                } else {
                    s = s.max(before_end(after_change(self.fact_changed(l.fact()))));
                }
            }
            for &l in adds(0).iter().chain(dels(0)) {
                s = s.max(self.free_from(l.fact()));
            }
            for &l in adds(1).iter().chain(dels(1)) {
                if !own(l.fact()) {
                    s = s.max(before_end(self.free_from(l.fact())));
                }
            }
            let written_at_start = |v: VarId| effects(0).iter().any(|e| e.var == v);
            for &v in &reads_at_start {
                s = s.max(after_change(self.var_changed_at(v)));
            }
            for &v in &reads_at_end {
                if !written_at_start(v) {
                    s = s.max(before_end(after_change(self.var_changed_at(v))));
                }
            }
            for e in effects(0) {
                s = s.max(self.var_free_from(e.var));
            }
            for e in effects(1) {
                if !written_at_start(e.var) {
                    s = s.max(before_end(self.var_free_from(e.var)));
                }
            }
            *unfitted = s;
            let s = self.fit_windows(task, act, s, dur)?;
            if s > latest {
                return Err(NotApplicable::Window);
            }
            Ok(s)
        };
        let mut unfitted = Time::ZERO;
        let mut d = lo;
        let mut placed = place(d, &mut start_updates, &mut unfitted);
        if placed == Err(NotApplicable::Window) && hi > lo {
            // A longer duration may end in a window the shortest misses: one epsilon after a timed
            // literal, or the longest.
            let base = unfitted;
            let ends = task.timed.iter().map(|t| Duration(t.at.plus(EPSILON).0.saturating_sub(base.0)).seconds());
            for longer in ends.chain(core::iter::once(hi)).filter(|&x| x > lo && x <= hi) {
                if longer <= d {
                    continue;
                }
                d = longer;
                placed = place(d, &mut start_updates, &mut unfitted);
                if placed.is_ok() {
                    break;
                }
            }
        }
        let s = placed?;
        let dur = Duration::from_seconds(d);
        let e = s.plus(dur);
        // An achiever of an open end must make it true one epsilon before that end, and an action
        // cannot meet its own.
        let opens = |f: FactId| lits(AT_END).iter().any(|&l| l.fact() == f && self.left_open(task, act, l));
        if !self.open_ends.is_empty() || !lits(AT_END).is_empty() {
            for (&l, at) in adds(0).iter().map(|l| (l, s)).chain(adds(1).iter().map(|l| (l, e))) {
                if self.open_ends.iter().any(|&(f, by)| f == l.fact() && at.plus(EPSILON) > by)
                    || (at == e && opens(l.fact()))
                {
                    return Err(NotApplicable::Condition);
                }
            }
        }

        // Apply: reads, then start effects (deletes before adds), then end effects.
        // What the reads leave to writers: after an at-start or at-end read, one epsilon later; after an
        // invariant, its end itself (VAL checks it on the open interval only). A read that this action's
        // own write of the same fact or variable ends no earlier than is not noted: later writers wait
        // for that write anyway (the same placements, fewer journal entries).
        let written_at_end = |f: FactId| adds(1).iter().chain(dels(1)).any(|l| l.fact() == f);
        let written = |f: FactId| written_at_end(f) || adds(0).iter().chain(dels(0)).any(|l| l.fact() == f);
        for &l in lits(AT_START) {
            if !written(l.fact()) {
                self.note_read(l.fact(), s.plus(EPSILON), journal);
            }
        }
        for &l in lits(OVER_ALL) {
            if !written_at_end(l.fact()) {
                self.note_read(l.fact(), e, journal);
            }
        }
        for &l in lits(AT_END) {
            if self.left_open(task, act, l) {
                if self.open_ends.push((l.fact(), e)).is_ok() {
                    journal.save(Saved::Opened);
                }
            } else if !written_at_end(l.fact()) {
                self.note_read(l.fact(), e.plus(EPSILON), journal);
            }
        }
        let var_written = |v: VarId, at: usize| effects(at).iter().any(|x| x.var == v);
        let start_read = if nums(OVER_ALL).is_empty() { s } else { e };
        for &v in &reads_at_start {
            if !(var_written(v, 1) || (start_read == s && var_written(v, 0))) {
                self.note_var_read(v, start_read, journal);
            }
        }
        for &v in &reads_at_end {
            if !var_written(v, 1) {
                self.note_var_read(v, e, journal);
            }
        }
        for &l in dels(0) {
            self.write_fact(l.fact(), false, s, journal);
        }
        for &l in adds(0) {
            self.write_fact(l.fact(), true, s, journal);
        }
        self.write_values(&start_updates, s, journal);
        for &l in dels(1) {
            self.write_fact(l.fact(), false, e, journal);
            if added_at_start(l.fact()) {
                self.set_window(l.fact(), (s, e), journal); // held only while this action ran: others may run inside
            }
        }
        for &l in adds(1) {
            self.write_fact(l.fact(), true, e, journal);
        }
        let mut end_updates = Updates::new();
        self.updates(task, effects(1), d, &mut end_updates)?;
        self.write_values(&end_updates, e, journal);
        if e > self.makespan {
            journal.save(Saved::Makespan(self.makespan));
            self.makespan = e;
        }
        Ok(Placement { start: s, duration: dur })
    }

    /// Whether a happening of the plan so far changed fact `f` (a start that reads it comes one
    /// epsilon later).
    pub fn changed_by_plan(&self, f: FactId) -> bool {
        self.fact_changed(f) != INITIAL
    }

    /// The earliest time an action placed after this state may change variable `v`: one epsilon after
    /// its last change and its last read.
    pub fn var_free_from(&self, v: VarId) -> Time {
        let after = |t: Time| if t == INITIAL { Time::ZERO } else { t.plus(EPSILON) };
        after(self.var_changed_at(v)).max(after(self.var_read_at(v)))
    }

    /// The earliest start at or after `s` that fits the timed literals' windows ([`fit_windows`]).
    fn fit_windows(
        &self,
        task: &Task,
        act: &crate::task::GroundAction,
        s: Time,
        dur: Duration,
    ) -> Result<Time, NotApplicable> {
        if task.timed.is_empty() {
            return Ok(s);
        }
        fit_windows(task, act, s, dur, |f| self.is_timed(f)).ok_or(NotApplicable::Window)
    }

    fn fact_changed(&self, f: FactId) -> Time {
        self.changed.get(usize::from(f.0)).copied().unwrap_or(INITIAL)
    }

    /// The earliest time an action placed after this state may change `f` ([`State::apply_after`]
    /// places writers no earlier): one epsilon after its last change, after its readers.
    pub fn free_from(&self, f: FactId) -> Time {
        self.free.get(usize::from(f.0)).copied().unwrap_or(INITIAL).max(Time::ZERO)
    }

    fn var_changed_at(&self, v: VarId) -> Time {
        self.var_changed.get(usize::from(v.0)).copied().unwrap_or(INITIAL)
    }

    fn var_read_at(&self, v: VarId) -> Time {
        self.var_read.get(usize::from(v.0)).copied().unwrap_or(INITIAL)
    }

    #[inline(always)]
    fn save_fact(&self, f: FactId, journal: &mut Journal) {
        let i = usize::from(f.0);
        if let (Some(&on), Some(&changed), Some(&free)) = (self.on.get(i), self.changed.get(i), self.free.get(i)) {
            journal.save(Saved::Fact { fact: f.0, on, changed, free });
        }
    }

    /// Sets the window fact `f` was last held in, journalled if it changes.
    #[inline(always)]
    fn set_window(&mut self, f: FactId, to: (Time, Time), journal: &mut Journal) {
        if let Some(w) = self.window.get_mut(usize::from(f.0))
            && *w != to
        {
            journal.save(Saved::Window { fact: f.0, window: *w });
            *w = to;
        }
    }

    fn save_var(&self, v: VarId, journal: &mut Journal) {
        let i = usize::from(v.0);
        if let (Some(&changed), Some(&read)) = (self.var_changed.get(i), self.var_read.get(i)) {
            journal.save(Saved::Var { var: v.0, changed, read });
        }
    }

    /// Records that `f` may not change before `until`.
    fn note_read(&mut self, f: FactId, until: Time, journal: &mut Journal) {
        if self.free.get(usize::from(f.0)).copied().unwrap_or(INITIAL) < until {
            self.save_fact(f, journal);
            if let Some(r) = self.free.get_mut(usize::from(f.0)) {
                *r = until;
            }
        }
    }

    fn note_var_read(&mut self, v: VarId, until: Time, journal: &mut Journal) {
        if self.var_read_at(v) < until {
            self.save_var(v, journal);
            if let Some(r) = self.var_read.get_mut(usize::from(v.0)) {
                *r = until;
            }
        }
    }

    #[inline(always)]
    fn write_fact(&mut self, f: FactId, on: bool, at: Time, journal: &mut Journal) {
        // Making an open end's fact true (in time: `apply` checked) meets it; the fact must then stay
        // true until that end reads it.
        if on && let Some(i) = self.open_ends.iter().position(|&(g, _)| g == f) {
            let (_, by) = self.open_ends.remove(i);
            journal.save(Saved::Met(i as u8, f, by));
            self.note_read(f, by.plus(EPSILON), journal);
        }
        self.save_fact(f, journal);
        if on {
            self.set_window(f, (INITIAL, INITIAL), journal);
        }
        let i = usize::from(f.0);
        if let (Some(o), Some(c), Some(r)) = (self.on.get_mut(i), self.changed.get_mut(i), self.free.get_mut(i)) {
            *o = on;
            *c = at;
            *r = (*r).max(at.plus(EPSILON));
        }
    }

    pub fn value(&self, v: VarId) -> Option<Fixed> {
        self.values.get(usize::from(v.0)).copied().flatten()
    }

    /// The new value of each variable `effects` write, all evaluated in the current state, into `out`
    /// (filled in place: returning it by value is a copy per action placed).
    fn updates(
        &self,
        task: &Task,
        effects: &[crate::task::NumEffect],
        d: Fixed,
        out: &mut Updates,
    ) -> Result<(), NotApplicable> {
        Self::updates_with(task, effects, d, |v| self.value(v), out)
    }

    /// [`State::updates`] with the variables' values given by `value`.
    fn updates_with(
        task: &Task,
        effects: &[crate::task::NumEffect],
        d: Fixed,
        value: impl Fn(VarId) -> Option<Fixed>,
        out: &mut Updates,
    ) -> Result<(), NotApplicable> {
        for e in effects {
            let x = task.eval_with(e.value, &value, d).ok_or(NotApplicable::Arithmetic)?;
            let old = value(e.var);
            let new = match e.op {
                NumOp::Assign => Some(x),
                NumOp::Increase => old.and_then(|o| o.checked_add(x).ok()),
                NumOp::Scale => old.and_then(|o| o.checked_mul(x).ok()),
            };
            out.push((e.var, new.ok_or(NotApplicable::Arithmetic)?)).map_err(|_| NotApplicable::Arithmetic)?;
        }
        Ok(())
    }

    #[inline(always)]
    fn write_values(&mut self, updates: &Updates, at: Time, journal: &mut Journal) {
        for &(var, new) in updates {
            self.save_var(var, journal);
            journal.save(Saved::Value { var: var.0, value: self.value(var) });
            let i = usize::from(var.0);
            if let (Some(v), Some(c), Some(r)) =
                (self.values.get_mut(i), self.var_changed.get_mut(i), self.var_read.get_mut(i))
            {
                *v = Some(new);
                *c = at;
                *r = (*r).max(at);
            }
        }
    }

    /// Undoes the newest application journalled: restores the state from before it (newest write
    /// first). False when it cannot be undone (it outgrew the journal, or its entries made room for
    /// newer ones): the caller must rebuild the state.
    pub fn undo(&mut self, journal: &mut Journal) -> bool {
        let Some(writes) = journal.pop_level() else { return false };
        for s in writes {
            match s {
                Saved::Fact { fact, on, changed, free } => {
                    let i = usize::from(fact);
                    if let (Some(o), Some(c), Some(r)) =
                        (self.on.get_mut(i), self.changed.get_mut(i), self.free.get_mut(i))
                    {
                        (*o, *c, *r) = (on, changed, free);
                    }
                }
                Saved::Window { fact, window } => {
                    if let Some(w) = self.window.get_mut(usize::from(fact)) {
                        *w = window;
                    }
                }
                Saved::Var { var, changed, read } => {
                    let i = usize::from(var);
                    if let (Some(c), Some(r)) = (self.var_changed.get_mut(i), self.var_read.get_mut(i)) {
                        (*c, *r) = (changed, read);
                    }
                }
                Saved::Value { var, value } => {
                    if let Some(v) = self.values.get_mut(usize::from(var)) {
                        *v = value;
                    }
                }
                Saved::Makespan(t) => self.makespan = t,
                Saved::Opened => {
                    self.open_ends.pop();
                }
                Saved::Met(i, f, by) => {
                    let _ = self.open_ends.insert(usize::from(i), (f, by));
                }
            }
        }
        true
    }

    /// A 64-bit hash of the facts, values, open ends and windows (with their opening, but no other
    /// timing): states that differ only in timing are the same search state, kept with the best makespan.
    /// A wrapping sum of one term per true fact, window, variable and open end, so that an action's
    /// [`hash_change`](State::hash_change) can be found without applying it.
    pub fn hash(&self, task: &Task) -> u64 {
        let facts = (0..task.facts.len()).fold(0u64, |h, i| h.wrapping_add(self.fact_key(i)));
        let vars = (0..task.vars.len())
            .fold(facts, |h, v| h.wrapping_add(var_key(VarId(v as u16), self.value(VarId(v as u16)))));
        self.open_ends.iter().fold(vars, |h, &(f, _)| h.wrapping_add(key(u64::from(f.0) | 1 << 63)))
    }
}

/// A 64-bit mix of `x` (SplitMix64's finaliser): the hash's terms.
fn key(x: u64) -> u64 {
    let x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    let x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

/// Fact `i`'s term of the state hash: true, or false with a window left behind (and when it opened),
/// or nothing. A window left behind is state too, and when it opens: after a doorknob turned and
/// released, a door can be opened inside the turn, which the same facts without the window do not
/// allow; a match lit later lights a later mend.
#[inline(always)]
fn fact_key(i: usize, on: bool, window: (Time, Time)) -> u64 {
    if on {
        key(i as u64)
    } else if window.1 != INITIAL {
        key(key(i as u64 | 1 << 62) ^ window.0.0 as u64)
    } else {
        0
    }
}

/// Variable `v`'s term of the state hash.
fn var_key(v: VarId, value: Option<Fixed>) -> u64 {
    key(key(u64::from(v.0) | 1 << 61) ^ value.map_or(u64::MAX, |x| x.raw() as u64))
}

impl Default for State {
    fn default() -> Self {
        Self::new()
    }
}

/// Adds the variables expression `e` reads to `out` (once each).
fn collect_vars<const N: usize>(task: &Task, e: crate::task::LinearId, out: &mut Vec<VarId, N>) {
    if let Some(l) = task.linear(e) {
        for &(v, _) in l.terms.of(&task.terms) {
            if !out.contains(&v) {
                let _ = out.push(v);
            }
        }
    }
}

/// The earliest start at or after `s` where every condition of `act` on a fact with timed literals
/// (`is_timed`) holds (at start at `s`, over all on `[s, s + dur]`, at end at `s + dur`), one epsilon
/// clear of the literals' own happenings; `None` when no start fits.
pub fn fit_windows(
    task: &Task,
    act: &crate::task::GroundAction,
    s: Time,
    dur: Duration,
    is_timed: impl Fn(FactId) -> bool,
) -> Option<Time> {
    let ok = |t: Time| {
        [AT_START, OVER_ALL, AT_END].into_iter().all(|i| {
            let (from, to) = match i {
                AT_START => (t, t),
                OVER_ALL => (t, t.plus(dur)),
                _ => (t.plus(dur), t.plus(dur)),
            };
            act.pre
                .get(i)
                .map_or(&[][..], |sp| sp.of(&task.lits))
                .iter()
                .all(|&l| !is_timed(l.fact()) || timed_holds(task, l, from, to, task.init.contains(l.fact())))
        })
    };
    // Candidates: `s`, and just after each timed literal (the start of a window, or the end of an
    // interference), shifted for the end of the action.
    let mut best: Option<Time> = ok(s).then_some(s);
    for t in task.timed.iter() {
        for c in [t.at.plus(EPSILON), Time(t.at.plus(EPSILON).0.saturating_sub(dur.0))] {
            if c > s && best.is_none_or(|b| c < b) && ok(c) {
                best = Some(c);
            }
        }
    }
    best
}

/// Whether `lit`, on a fact that timed literals change, holds throughout `[from, to]` and no timed
/// literal on its fact happens within an epsilon of that interval. `initially` is the fact's value
/// before any timed literal.
fn timed_holds(task: &Task, lit: Lit, from: Time, to: Time, initially: bool) -> bool {
    let f = lit.fact();
    let mut value = initially;
    for t in task.timed.iter().filter(|t| t.lit.fact() == f) {
        if t.at.plus(EPSILON) > from && t.at < to.plus(EPSILON) {
            return false; // a window edge inside (or just next to) the interval
        }
        if t.at < from {
            value = t.lit.positive();
        }
    }
    value == lit.positive()
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::ground::tests::grounded;
    use std::boxed::Box;

    /// Walks a deterministic path of up to `steps` actions from the initial state; in each state of it,
    /// applies every action, and checks the hash of the state reached against the state's hash plus the
    /// action's [`State::hash_change`] wherever that is known. How many changes were known.
    fn hash_changes_checked(domain_text: &str, problem_text: &str, steps: usize) -> usize {
        let (_, _, task) = grounded(domain_text, problem_text);
        let mut state = Box::new(State::new());
        state.reset(&task);
        let mut journal = Box::new(Journal::new());
        let (mut known, mut pick) = (0, 0x2545_f491u32);
        for depth in 0..steps {
            let before = state.hash(&task);
            let mut applicable: Vec<ActionId, 256> = Vec::new();
            for a in (0..task.actions.len()).map(|a| ActionId(a as u16)) {
                let change = state.hash_change(&task, a);
                journal.begin(depth);
                if state.apply_after(&task, a, Time::ZERO, &mut journal).is_ok() {
                    if let Some(change) = change {
                        assert_eq!(state.hash(&task), before.wrapping_add(change), "action {a:?} at depth {depth}");
                        known += 1;
                    }
                    applicable.push(a).unwrap();
                }
                assert!(state.undo(&mut journal));
                assert_eq!(state.hash(&task), before, "undone");
            }
            if applicable.is_empty() {
                break;
            }
            pick = pick.wrapping_mul(1_103_515_245).wrapping_add(12_345);
            let a = applicable[(pick >> 16) as usize % applicable.len()];
            journal.begin(depth);
            state.apply_after(&task, a, Time::ZERO, &mut journal).unwrap();
        }
        known
    }

    #[test]
    fn an_actions_hash_change_is_the_hash_its_application_leads_to() {
        // The rover: locks, a battery spent at start, and an online problem of four goals.
        let rover = include_str!("../../../domains/rover/domain.pddl");
        let online = include_str!("../../../domains/rover/online-g4.pddl");
        assert!(hash_changes_checked(rover, online, 12) > 50);
        // Values written at start and end, an effect reading an exact ?duration, and one reading a
        // duration that may be longer (not known before it is placed).
        let tank = "(define (domain tank) (:requirements :durative-actions :fluents)
          (:predicates (idle) (full) (warm))
          (:functions (fuel) (heat))
          (:durative-action burn :parameters () :duration (= ?duration 3)
            :condition (and (at start (idle)) (at start (>= (fuel) 1)))
            :effect (and (at start (not (idle))) (at start (decrease (fuel) 1)) (at end (increase (fuel) 3))
              (at end (increase (heat) ?duration)) (at end (idle)) (at end (warm))))
          (:durative-action fill :parameters () :duration (and (>= ?duration 1) (<= ?duration 4))
            :condition (at start (idle))
            :effect (and (at end (full)) (at end (increase (fuel) (* 2 ?duration))))))";
        let p =
            "(define (problem p) (:domain tank) (:init (idle) (= (fuel) 2) (= (heat) 0)) (:goal (and (full) (warm))))";
        assert!(hash_changes_checked(tank, p, 6) >= 6, "burn is known in every state of the walk");
        // A window left behind (a match lit and burnt out; a lamp lit after it clears it) and an at-end
        // condition left open (a handle held until a door is pushed): known only where they play no part.
        let lamp = "(:durative-action lamp :parameters () :duration (= ?duration 2)
            :condition (at start (handfree)) :effect (at end (light))))";
        let cellar = include_str!("../../../tests/data/cellar-domain.pddl");
        let cellar = std::format!("{}{lamp}", cellar.trim_end().strip_suffix(')').unwrap());
        let p = "(define (problem p) (:domain cellar) (:objects m1 m2 - match f1 f2 - fuse)
          (:init (unused m1) (unused m2) (handfree)) (:goal (and (mended f1) (mended f2))))";
        assert!(hash_changes_checked(&cellar, p, 6) > 0);
        let door = include_str!("../../../tests/data/door-domain.pddl");
        let p = "(define (problem p) (:domain door) (:objects d1 d2 - door) (:init) (:goal (and (through d1) (through d2))))";
        hash_changes_checked(door, p, 6);
    }

    fn makespan(t: i64) -> Saved {
        Saved::Makespan(Time(t))
    }

    #[test]
    fn a_full_journal_drops_as_many_old_levels_as_it_takes_even_empty_ones() {
        let mut j = Journal::new();
        j.begin(0); // an application that wrote nothing
        j.begin(1);
        (0..JOURNAL - 1).for_each(|t| j.save(makespan(t as i64)));
        j.begin(2);
        j.save(makespan(1000)); // the journal is full now
        j.save(makespan(1001)); // makes room: the empty level and the next both go
        assert_eq!(j.floor(), 2);
        let undone: Vec<i64, 4> =
            j.pop_level().unwrap().filter_map(|s| if let Saved::Makespan(t) = s { Some(t.0) } else { None }).collect();
        assert_eq!(undone.as_slice(), &[1001, 1000]);
        assert!(j.pop_level().is_none(), "the levels below the floor are gone");
    }
}
