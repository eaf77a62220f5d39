//! The flexible plan: a timed plan turned into a simple temporal network of the orderings that matter.
//!
//! Each durative step gets two time points (start, end), an instantaneous one a single point. The
//! network holds:
//! - each step's duration: the task's bounds when they are constants and nothing the step does depends
//!   on `?duration` (`(and (>= ?duration 2) (<= ?duration 10))` gives `[2, 10]`), else `[d, d]`, the
//!   duration the planner placed it with (a state-dependent duration, or effects that scale with it,
//!   are only valid as planned);
//! - `0 <= start` for every step, `end <= horizon` (the plan's makespan, or a later deadline);
//! - for every fact and every numeric variable, the accesses of the plan to it (reads at start and at end,
//!   invariants over `[start, end]`, numeric conditions over all, writes at start and at end, and the
//!   timed literals on it as writes at fixed times) walked in time order, each linked only to its nearest
//!   conflicting neighbours: a write to the reads that follow it and to the next write, every read to the
//!   next write. The gap is [`EPSILON`] (the planner's and VAL's mutex rule), except 0 from a write to an
//!   invariant that starts at the same instant and from an invariant's end to a write (an invariant is
//!   checked on the open interval). Timed literals always keep an epsilon.
//!
//! Since the order of conflicting accesses to every fact and variable is the plan's, every schedule
//! inside the network sees the same sequence of values for each of them as the plan did, so it is valid
//! if the plan was. The number of constraints is linear in the number of accesses, not quadratic in the
//! steps: building costs one sort of the accesses (O(a log a)), then [`Stn::close`] costs O(n^3).

pub use crate::limits::MAX_PLAN_ACCESSES;
use crate::limits::{Limit, MAX_PLAN_STEPS};
use crate::plan::search::Solution;
use crate::stn::{INFINITY, NEG_INFINITY, Point, Stn, StnError};
use crate::task::{AT_END, AT_START, OVER_ALL, Task};
use crate::time::{Duration, EPSILON, Time};
use core::fmt;
use heapless::Vec;

/// "Not a point": an access at a fixed time (a timed literal).
const FIXED: u16 = u16::MAX;
/// Keys of variables come after those of facts.
const VAR_KEY: u32 = 1 << 16;

/// Why a flexible plan could not be built or read.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[non_exhaustive]
pub enum FlexError {
    /// A capacity ran out: [`Limit::TimePoints`] (too many steps for the network), [`Limit::PlanSteps`],
    /// or [`Limit::PlanAccesses`] (the scratch list of accesses).
    LimitReached(Limit),
    /// A step names an action the task does not have.
    UnknownAction,
    /// There is no such step.
    UnknownStep,
    /// The network rejected a constraint (an inconsistent plan or horizon, a bound out of range).
    Stn(StnError),
}

impl From<StnError> for FlexError {
    fn from(e: StnError) -> Self {
        match e {
            StnError::LimitReached(l) => FlexError::LimitReached(l),
            e => FlexError::Stn(e),
        }
    }
}

impl fmt::Display for FlexError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FlexError::LimitReached(l) => write!(f, "capacity exceeded: {l}"),
            FlexError::UnknownAction => f.write_str("plan step names an unknown action"),
            FlexError::UnknownStep => f.write_str("unknown plan step"),
            FlexError::Stn(e) => write!(f, "{e}"),
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    /// At one instant (point `a == b`), an epsilon from any write.
    Read,
    /// A fact's invariant over `[a, b]`: a write may be at either end.
    Invariant,
    /// A numeric condition over all on `[a, b]`: an epsilon from any write.
    Span,
    /// At one instant (`a == b`, or [`FIXED`] for a timed literal at `time`).
    Write,
}

/// One access of the plan to a fact or variable.
#[derive(Clone, Copy, Debug)]
struct Access {
    /// When it starts in the plan (sort key after `key`).
    time: Time,
    /// The fact, or [`VAR_KEY`] + the variable.
    key: u32,
    /// The step (for a timed literal, [`FIXED`]).
    step: u16,
    a: u16,
    b: u16,
    /// At equal times: reads before writes (a step reads before its own effects), writes before the
    /// invariants they start.
    rank: u8,
    kind: Kind,
}

/// The build's working memory, caller-owned: [`MAX_PLAN_ACCESSES`] accesses of 24 bytes (see
/// `memory-budget.md`).
#[derive(Debug)]
pub struct FlexScratch {
    accesses: Vec<Access, MAX_PLAN_ACCESSES>,
}

// SAFETY: a `heapless::Vec` is empty at length 0, whatever its storage holds.
unsafe impl crate::Zeroable for FlexScratch {}

impl FlexScratch {
    pub const fn new() -> Self {
        FlexScratch { accesses: Vec::new() }
    }
}

impl Default for FlexScratch {
    fn default() -> Self {
        Self::new()
    }
}

/// The time points of one step.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct StepPoints {
    pub start: Point,
    /// Equal to `start` for an instantaneous step.
    pub end: Point,
}

/// Bounds `(lower, upper)` of a step's start, end (relative to the origin) and duration.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct StepWindow {
    pub start: (Time, Time),
    pub end: (Time, Time),
    pub duration: (Duration, Duration),
}

/// A plan's steps as points of a network ([`build`]), in the solution's step order.
#[derive(Clone, PartialEq, Eq, Debug, Default)]
pub struct FlexiblePlan {
    pub steps: Vec<StepPoints, MAX_PLAN_STEPS>,
}

impl FlexiblePlan {
    /// The step's points.
    ///
    /// # Errors
    /// [`FlexError::UnknownStep`].
    pub fn points(&self, step: usize) -> Result<StepPoints, FlexError> {
        self.steps.get(step).copied().ok_or(FlexError::UnknownStep)
    }

    /// The step's windows, read from `stn` (tightest once it is closed).
    ///
    /// # Errors
    /// [`FlexError::UnknownStep`], or an unknown point (`stn` is not the network of this plan).
    pub fn window(&self, stn: &Stn, step: usize) -> Result<StepWindow, FlexError> {
        let p = self.points(step)?;
        let (s, e) = (stn.window(p.start)?, stn.window(p.end)?);
        Ok(StepWindow {
            start: (s.earliest, s.latest),
            end: (e.earliest, e.latest),
            duration: stn.bounds(p.start, p.end)?,
        })
    }
}

/// Builds the flexible plan of `solution` into `stn` (cleared first) and closes it. `horizon` bounds every
/// end: the plan's makespan, or a later goal deadline.
///
/// # Errors
/// [`FlexError::LimitReached`] naming the capacity that ran out (`MAX_TIME_POINTS` when the plan has more
/// steps than the network has points), [`FlexError::UnknownAction`], and [`FlexError::Stn`] when the
/// constraints are inconsistent (a horizon before the makespan).
pub fn build(
    task: &Task,
    solution: &Solution,
    horizon: Time,
    stn: &mut Stn,
    scratch: &mut FlexScratch,
) -> Result<FlexiblePlan, FlexError> {
    build_tolerant(task, solution, horizon, |_| Duration::ZERO, stn, scratch)
}

/// As [`build`], each durative step `i` allowed to run `late(i)` longer than planned on board (the
/// mapping's tolerance, [`crate::timeline::Tolerance`]): its duration's upper bound grows by that much.
///
/// # Errors
/// As [`build`].
pub fn build_tolerant(
    task: &Task,
    solution: &Solution,
    horizon: Time,
    late: impl Fn(usize) -> Duration,
    stn: &mut Stn,
    scratch: &mut FlexScratch,
) -> Result<FlexiblePlan, FlexError> {
    stn.clear();
    let mut plan = FlexiblePlan::default();
    let acc = &mut scratch.accesses;
    acc.clear();
    let full = || FlexError::LimitReached(Limit::PlanAccesses);
    for (i, &(a, placement)) in solution.steps.iter().enumerate() {
        let act = task.action(a).ok_or(FlexError::UnknownAction)?;
        let start = stn.add_point()?;
        let end = if act.durative { stn.add_point()? } else { start };
        plan.steps.push(StepPoints { start, end }).map_err(|_| FlexError::LimitReached(Limit::PlanSteps))?;
        let d = placement.duration;
        let (lo, hi) = duration_bounds(task, act, d);
        let hi = if act.durative && hi != INFINITY { hi.plus(late(i)) } else { hi };
        stn.add_constraint(start, end, lo, hi)?;
        stn.add_constraint(Point::ORIGIN, start, Duration(0), INFINITY)?;
        stn.add_constraint(Point::ORIGIN, end, NEG_INFINITY, Duration(horizon.0))?;
        let step = u16::try_from(i).map_err(|_| FlexError::LimitReached(Limit::PlanSteps))?;
        let (s, e) = (placement.start, placement.start.plus(d));
        let (ps, pe) = (start.0, end.0);
        let mut push = |time: Time, key: u32, a: u16, b: u16, kind: Kind| {
            let rank = match kind {
                Kind::Read | Kind::Span => 0,
                Kind::Write => 1,
                Kind::Invariant => 2,
            };
            acc.push(Access { time, key, step, a, b, rank, kind }).map_err(|_| full())
        };
        let lits = |k: usize| act.pre.get(k).map_or(&[][..], |sp| sp.of(&task.lits));
        for &l in lits(AT_START) {
            push(s, u32::from(l.fact().0), ps, ps, Kind::Read)?;
        }
        for &l in lits(OVER_ALL) {
            push(s, u32::from(l.fact().0), ps, pe, Kind::Invariant)?;
        }
        for &l in lits(AT_END) {
            push(e, u32::from(l.fact().0), pe, pe, Kind::Read)?;
        }
        for (k, (t, p)) in [(s, ps), (e, pe)].into_iter().enumerate() {
            let writes = [act.add.get(k), act.del.get(k)];
            for &l in writes.into_iter().flatten().flat_map(|sp| sp.of(&task.lits)) {
                push(t, u32::from(l.fact().0), p, p, Kind::Write)?;
            }
        }
        // Numeric reads: what the start evaluates (held to the end when there are numeric conditions over
        // all, as the planner does), what the end evaluates.
        let nums = |k: usize| act.num_pre.get(k).map_or(&[][..], |sp| sp.of(&task.conditions));
        let effects = |k: usize| act.num_eff.get(k).map_or(&[][..], |sp| sp.of(&task.effects));
        let spans_all = !nums(OVER_ALL).is_empty();
        let start_exprs = nums(AT_START)
            .iter()
            .chain(nums(OVER_ALL))
            .map(|c| c.expr)
            .chain(act.duration)
            .chain(effects(0).iter().map(|e| e.value));
        let end_exprs = nums(AT_END).iter().map(|c| c.expr).chain(effects(1).iter().map(|e| e.value));
        for (at_end, expr) in start_exprs.map(|x| (false, x)).chain(end_exprs.map(|x| (true, x))) {
            let Some(linear) = task.linear(expr) else { continue };
            for &(v, _) in linear.terms.of(&task.terms) {
                let key = VAR_KEY + u32::from(v.0);
                match (at_end, spans_all) {
                    (true, _) => push(e, key, pe, pe, Kind::Read)?,
                    (false, true) => push(s, key, ps, pe, Kind::Span)?,
                    (false, false) => push(s, key, ps, ps, Kind::Read)?,
                }
            }
        }
        for (k, (t, p)) in [(s, ps), (e, pe)].into_iter().enumerate() {
            for eff in effects(k) {
                push(t, VAR_KEY + u32::from(eff.var.0), p, p, Kind::Write)?;
            }
        }
    }
    for t in task.timed.iter() {
        let a = Access {
            time: t.at,
            key: u32::from(t.lit.fact().0),
            step: FIXED,
            a: FIXED,
            b: FIXED,
            rank: 1,
            kind: Kind::Write,
        };
        acc.push(a).map_err(|_| full())?;
    }
    acc.sort_unstable_by_key(|x| (x.key, x.time, x.rank, x.step, x.a, x.b));
    link_accesses(acc, stn)?;
    stn.close()?;
    Ok(plan)
}

/// Links the sorted accesses of each key: see the module documentation.
fn link_accesses(acc: &[Access], stn: &mut Stn) -> Result<(), FlexError> {
    let mut group = 0;
    while group < acc.len() {
        let key = acc.get(group).map_or(0, |x| x.key);
        let len = acc.get(group..).unwrap_or_default().iter().take_while(|x| x.key == key).count();
        let accesses = acc.get(group..group + len).unwrap_or_default();
        link_group(accesses, stn)?;
        group += len.max(1);
    }
    Ok(())
}

/// `t(to) - t(from) >= gap`, where [`FIXED`] stands for the access's fixed time.
fn link(stn: &mut Stn, from: (u16, Time), to: (u16, Time), gap: Duration) -> Result<(), FlexError> {
    match (from.0, to.0) {
        (FIXED, FIXED) => Ok(()),
        (FIXED, p) => {
            Ok(stn.add_constraint(Point::ORIGIN, Point(p), Duration(from.1.0.saturating_add(gap.0)), INFINITY)?)
        }
        (p, FIXED) => {
            Ok(stn.add_constraint(Point::ORIGIN, Point(p), NEG_INFINITY, Duration(to.1.0.saturating_sub(gap.0)))?)
        }
        (p, q) if p == q => Ok(()),
        (p, q) => Ok(stn.add_constraint(Point(p), Point(q), gap, INFINITY)?),
    }
}

/// The accesses to one fact or variable, in time order.
fn link_group(acc: &[Access], stn: &mut Stn) -> Result<(), FlexError> {
    let mut last_write: Option<Access> = None;
    // Reads since the last write, as a range of `acc`, and a span of the last writer's own step still open.
    let mut reads_from = 0;
    let mut carried: Option<Access> = None;
    for (i, x) in acc.iter().enumerate() {
        let fixed = x.step == FIXED;
        if x.kind == Kind::Write {
            let earlier = acc.get(reads_from..i).unwrap_or_default().iter().chain(carried.iter());
            let mut own: Option<Access> = None;
            for r in earlier {
                if r.step == x.step {
                    if r.kind != Kind::Read {
                        own = Some(*r); // its own span goes on past its own write
                    }
                    continue;
                }
                let gap = if r.kind == Kind::Invariant && !fixed { Duration(0) } else { EPSILON };
                link(stn, (r.b, r.time), (x.a, x.time), gap)?;
            }
            if let Some(w) = last_write
                && w.step != x.step
            {
                link(stn, (w.a, w.time), (x.a, x.time), EPSILON)?;
            }
            last_write = Some(*x);
            reads_from = i + 1;
            carried = own;
        } else if let Some(w) = last_write
            && w.step != x.step
        {
            let gap = if x.kind == Kind::Invariant && w.step != FIXED { Duration(0) } else { EPSILON };
            link(stn, (w.a, w.time), (x.a, x.time), gap)?;
        }
    }
    Ok(())
}

/// The durations a step may take at execution (see the module docs): the task's constant bounds, or
/// the planned duration `planned`.
fn duration_bounds(task: &Task, act: &crate::task::GroundAction, planned: Duration) -> (Duration, Duration) {
    let constant = |id| task.linear(id).is_some_and(|l| l.terms.len == 0 && l.per_duration == crate::num::Fixed::ZERO);
    let reads_duration = act
        .num_pre
        .iter()
        .flat_map(|sp| sp.of(&task.conditions))
        .map(|c| c.expr)
        .chain(act.num_eff.iter().flat_map(|sp| sp.of(&task.effects)).map(|e| e.value))
        .any(|id| task.linear(id).is_some_and(|l| l.per_duration != crate::num::Fixed::ZERO));
    if !act.durative || reads_duration || !act.duration.iter().all(|&id| constant(id)) {
        return (planned, planned);
    }
    let value = |id| task.eval(id, &[], crate::num::Fixed::ZERO);
    match (value(act.duration[0]), value(act.duration[1])) {
        (Some(lo), Some(hi)) => {
            let lo = Duration::from_seconds(lo).max(crate::time::EPSILON).min(planned);
            let hi = if hi == crate::num::Fixed::MAX { INFINITY } else { Duration::from_seconds(hi).max(planned) };
            (lo, hi)
        }
        _ => (planned, planned),
    }
}
