//! The Planning Reactor (paper section 4): a goal book, online problem generation from the real state,
//! the planner run in slices across ticks, plan -> STN -> tokens dispatched to the executive reactors in
//! their windows, synchronisation with their observations every tick, and re-planning from the real
//! state when an observation is unexpected, a bound passes, an action fails, or the goals change.
//!
//! The real state is the [`World`]: the expected state (the initial problem plus the effects of every
//! step as it is observed to start and end) updated with the observations, through the domain's
//! [`Model`]. Re-planning waits until no step is running (an action under way cannot be undone), then
//! writes a new problem with the goals still pending.

use super::log::{Event, Feedback, Replan};
use super::model::Model;
use super::world::{Ground, ProblemGoal, Sym, World, Written};
use super::{AgentError, Context, Goal, GoalId, HARD_PRIORITY, Reactor, ReactorError, Tick, TimelineId, is_hard};
use crate::dispatch::Dispatcher;
use crate::flex::{self, FlexScratch, FlexiblePlan};
use crate::ground::Grounder;
use crate::limits::{Limit, MAX_BOOK_GOALS, MAX_MESSAGES, MAX_OBJECTS, MAX_PLAN_STEPS, MAX_PROBLEM_TEXT};
use crate::num::Fixed;
use crate::pddl::ast::{ObjectId, PredicateId};
use crate::pddl::{Domain, Problem};
use crate::plan::Plan;
use crate::plan::search::{Planner, Progress, Solution};
use crate::plan::validate::{Validator, validate};
use crate::port::ExternalFunctions;
use crate::stn::{NEG_INFINITY, Point, Stn};
use crate::task::{AT_END, AT_START, FactId, NumOp, Task};
use crate::time::{Duration, Time};
use crate::timeline::Mapping;
use crate::value::Value;
use heapless::{String, Vec};

/// The penalty of a soft goal the plan leaves out, per point of priority, on top of `max_time` (paper
/// section 4.3: `penalty(g) = max_time + 50 * p`).
pub const PENALTY_PER_PRIORITY: i64 = 50;

/// How the reactor deliberates and how much slack its plans get.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Config {
    /// Ticks it keeps improving a plan before dispatching the best one (T-REX latency).
    pub latency: u32,
    /// Ticks ahead it accepts goals for.
    pub look_ahead: u32,
    /// Planner expansions per deliberation step.
    pub slice: u32,
    /// `max_time` of the penalty `max_time + PENALTY_PER_PRIORITY * priority` when no pending goal has a
    /// deadline.
    pub max_time: Duration,
    /// How far past the makespan the windows of a plan without deadlines reach.
    pub slack: Duration,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            latency: 2,
            look_ahead: 1_000_000,
            slice: 64,
            max_time: Duration::from_millis(100_000),
            slack: Duration::from_millis(60_000),
        }
    }
}

/// A goal in the book.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct BookGoal {
    pub id: GoalId,
    pub fact: Ground,
    pub priority: u8,
    pub deadline: Option<Time>,
    /// A hard goal no plan could achieve: kept, but left out of planning until the autonomy level is
    /// raised to E4 again.
    pub failed: bool,
}

/// The goals the reactor works for, in the order they arrived.
pub type GoalBook = Vec<BookGoal, MAX_BOOK_GOALS>;

/// How a plan leaves a goal's fact.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Achieved {
    No,
    Initially,
    /// Made true last by this step.
    By(usize),
}

/// Where a plan step is in its execution.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
enum Exec {
    #[default]
    Pending,
    /// Sent to its timeline's owner; its start not yet observed.
    Dispatched,
    Running,
    Done,
    /// Its end was never observed; re-planning went on without it.
    Abandoned,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
struct StepExec {
    /// `None` for a step no timeline shows (the reactor runs it itself, for its planned duration).
    timeline: Option<TimelineId>,
    value: Value,
    exec: Exec,
    /// The goal it was dispatched as.
    goal: GoalId,
}

/// What the reactor is doing.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub enum Phase {
    /// No goals.
    #[default]
    Idle,
    /// Will plan as soon as no step is running.
    Waiting,
    Deliberating,
    Executing,
    /// The hard goals cannot be planned: nothing is dispatched.
    NoPlan,
    /// The autonomy level is below E4: ground commands, the reactor only keeps its world and goals.
    Suspended,
}

impl Phase {
    fn state(self) -> &'static str {
        match self {
            Phase::Idle => "Idle",
            Phase::Waiting | Phase::Deliberating => "Planning",
            Phase::Executing => "Executing",
            Phase::NoPlan => "NoPlan",
            Phase::Suspended => "Suspended",
        }
    }
}

/// The reactor's large working memory, caller-owned (a `static`, a buffer, a zeroed heap block).
#[derive(Debug, Default)]
pub struct PlanningMemory {
    pub world: World,
    pub book: GoalBook,
    /// The last problem written, and the world's symbol of each of its objects.
    pub text: String<MAX_PROBLEM_TEXT>,
    objects: Vec<Sym, MAX_OBJECTS>,
    pub task: Task,
    planner: Planner,
    pub solution: Solution,
    pub plan: Plan,
    pub stn: Stn,
    scratch: FlexScratch,
    pub flexible: FlexiblePlan,
    dispatcher: Dispatcher,
    steps: Vec<StepExec, MAX_PLAN_STEPS>,
    heard: Vec<(TimelineId, Value), MAX_MESSAGES>,
}

// SAFETY: every field is Zeroable or a heapless container of integers, `Value`s and `Option`s with a tag.
unsafe impl crate::Zeroable for PlanningMemory {}

/// Told of every plan the reactor adopts (to downlink it, draw it, log it), with the reactor's memory
/// to read it from: [`PlanningMemory::plan`], [`PlanningMemory::window`], [`PlanningMemory::token`].
pub trait PlanObserver {
    /// A plan is in force from `origin` (agent time of its time 0).
    fn plan_adopted(&mut self, origin: Time, domain: &Domain<'_>, mem: &PlanningMemory);
}

impl PlanningMemory {
    /// The name of an object of the current problem.
    pub fn object_name(&self, o: ObjectId) -> &str {
        self.objects.get(usize::from(o.0)).map_or("?", |&s| self.world.name(s))
    }

    /// Step `i`'s windows in the current plan (plan time).
    pub fn window(&self, i: usize) -> Option<crate::flex::StepWindow> {
        self.flexible.window(&self.stn, i).ok()
    }

    /// Step `i`'s timeline and value (`None`: a step no timeline shows).
    pub fn token(&self, i: usize) -> Option<(TimelineId, Value)> {
        self.steps.get(i).and_then(|s| s.timeline.map(|t| (t, s.value)))
    }
}

/// The Planning Reactor.
pub struct PlanningReactor<'a> {
    domain: &'a Domain<'a>,
    mapping: &'a Mapping<'a>,
    model: &'a Model<'a>,
    functions: &'a mut dyn ExternalFunctions,
    pub mem: &'a mut PlanningMemory,
    /// When set, every plan is checked by the validator (which shares no code with search) before it runs.
    validator: Option<&'a mut Validator>,
    observer: Option<&'a mut dyn PlanObserver>,
    config: Config,
    mission: TimelineId,
    /// The Commanding reactor's level; dispatching only at E4 (or with no such timeline).
    autonomy: TimelineId,
    phase: Phase,
    /// Plan time 0.
    origin: Time,
    /// When the current deliberation began.
    since: Tick,
    warned: bool,
    /// What the tick start found for synchronisation to act on (it cannot fail or re-plan itself): a
    /// step of the reactor's own started outside its window, a capacity its effects ran out of.
    replan_at_sync: Option<Replan>,
    failed_at_start: Option<Limit>,
}

impl<'a> PlanningReactor<'a> {
    /// A reactor whose world starts as `initial` (its goals are ignored: goals arrive as tokens).
    ///
    /// # Errors
    /// A world capacity.
    pub fn new(
        domain: &'a Domain<'a>,
        mapping: &'a Mapping<'a>,
        model: &'a Model<'a>,
        functions: &'a mut dyn ExternalFunctions,
        mem: &'a mut PlanningMemory,
        initial: &Problem<'_>,
        config: Config,
    ) -> Result<Self, Limit> {
        mem.world.load(domain, initial)?;
        mem.book.clear();
        mem.steps.clear();
        mem.heard.clear();
        let (mission, phase, origin) = (TimelineId(0), Phase::Idle, Time::ZERO);
        Ok(PlanningReactor {
            domain,
            mapping,
            model,
            functions,
            mem,
            validator: None,
            observer: None,
            config,
            mission,
            autonomy: TimelineId(u8::MAX),
            phase,
            origin,
            since: 0,
            warned: false,
            replan_at_sync: None,
            failed_at_start: None,
        })
    }

    /// Checks every plan with `validator` before running it; a plan it refuses is logged
    /// ([`Event::PlanInvalid`]) and treated as no plan.
    pub fn with_validator(mut self, validator: &'a mut Validator) -> Self {
        self.validator = Some(validator);
        self
    }

    /// Tells `observer` of every plan adopted.
    pub fn with_observer(mut self, observer: &'a mut dyn PlanObserver) -> Self {
        self.observer = Some(observer);
        self
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Plan time 0 of the plan in force, in agent time.
    pub fn origin(&self) -> Time {
        self.origin
    }

    fn replan(&mut self, cx: &mut Context<'_>, reason: Replan) {
        if self.phase == Phase::Suspended {
            return;
        }
        if self.phase != Phase::Waiting {
            cx.event(Event::Replanning { reason });
        }
        if self.phase == Phase::Executing {
            self.forget_dispatched();
        }
        self.phase = Phase::Waiting;
    }

    /// Steps sent but not started are as if never sent: whatever plans next decides again.
    fn forget_dispatched(&mut self) {
        for s in self.mem.steps.iter_mut().filter(|s| s.exec == Exec::Dispatched) {
            s.exec = Exec::Pending;
        }
    }

    fn running(&self) -> bool {
        self.mem.steps.iter().any(|s| matches!(s.exec, Exec::Running | Exec::Dispatched))
    }

    /// The problem's object id of a world symbol.
    fn object_of(&self, s: Sym) -> Option<ObjectId> {
        self.mem.objects.iter().position(|&o| o == s).map(|i| ObjectId(i as u16))
    }

    /// The world atom (or fluent) of a task fact's head and arguments.
    fn world_ground(&self, head: u8, args: &[ObjectId]) -> Option<Ground> {
        let mut syms: Vec<Sym, { crate::limits::MAX_ARITY }> = Vec::new();
        for o in args {
            syms.push(*self.mem.objects.get(usize::from(o.0))?).ok()?;
        }
        Ground::new(head, &syms).ok()
    }

    /// Applies step `i`'s effects at `which` (`AT_START` or `AT_END`) to the world.
    fn apply(&mut self, i: usize, which: usize) -> Result<(), Limit> {
        self.effects(i, which, false)
    }

    /// Applies step `i`'s effects at `which`, or (`undo`) reverts its fact effects there: what a step
    /// that failed is assumed to have left (the resources it spent stay spent; observations then say
    /// where things really are).
    fn effects(&mut self, i: usize, which: usize, undo: bool) -> Result<(), Limit> {
        let mem = &*self.mem;
        let Some(&(a, placement)) = mem.solution.steps.get(i) else { return Ok(()) };
        let Some(act) = mem.task.action(a).copied() else { return Ok(()) };
        let ([del_start, del_end], [add_start, add_end], [num_start, num_end]) = (act.del, act.add, act.num_eff);
        let (del, add, num) =
            if which == AT_START { (del_start, add_start, num_start) } else { (del_end, add_end, num_end) };
        let fact = |f: FactId| {
            let g = mem.task.facts.get(usize::from(f.0))?;
            self.world_ground(g.head.0, g.args.of(&mem.task.args))
        };
        let mut changes: Vec<(Ground, bool), 32> = Vec::new();
        for (span, value) in [(del, false), (add, true)] {
            for lit in span.of(&mem.task.lits) {
                if let Some(g) = fact(lit.fact()) {
                    changes.push((g, value != undo)).map_err(|_| Limit::WorldFacts)?;
                }
            }
        }
        let var = |v: crate::task::VarId| {
            let g = mem.task.vars.get(usize::from(v.0))?;
            self.world_ground(g.head.0, g.args.of(&mem.task.args))
        };
        let mut updates: Vec<(Ground, Fixed), 16> = Vec::new();
        let duration = placement.duration.seconds();
        for e in num.of(&mem.task.effects).iter().filter(|_| !undo) {
            let Some(g) = var(e.var) else { continue };
            let value = mem.task.eval_with(e.value, |v| var(v).and_then(|g| mem.world.value(&g)), duration);
            let (Some(value), old) = (value, mem.world.value(&g)) else { continue };
            let new = match (e.op, old) {
                (NumOp::Assign, _) => Some(value),
                (NumOp::Increase, Some(o)) => o.checked_add(value).ok(),
                (NumOp::Scale, Some(o)) => o.checked_mul(value).ok(),
                (_, None) => None,
            };
            if let Some(n) = new {
                updates.push((g, n)).map_err(|_| Limit::WorldValues)?;
            }
        }
        for (g, v) in changes {
            self.mem.world.set(g, v)?;
        }
        for (g, v) in updates {
            self.mem.world.set_value(g, v)?;
        }
        Ok(())
    }

    /// Writes, parses and grounds the problem of the pending goals, and starts the planner.
    fn deliberate(&mut self, cx: &mut Context<'_>) {
        let now = cx.now;
        let deadline = self.mem.book.iter().filter(|g| !g.failed).filter_map(|g| g.deadline).max();
        let max_time = deadline.map_or(self.config.max_time, |d| d.since(now));
        let mut goals: Vec<ProblemGoal, MAX_BOOK_GOALS> = Vec::new();
        for g in self.mem.book.iter().filter(|g| !g.failed) {
            let penalty = (!is_hard(g.priority)).then(|| {
                let p = Fixed::from_int(PENALTY_PER_PRIORITY * i64::from(g.priority));
                max_time.seconds().checked_add(p).unwrap_or(p)
            });
            let _ = goals.push(ProblemGoal { fact: g.fact, penalty, id: g.id.0 });
        }
        if goals.is_empty() {
            self.phase = Phase::Idle;
            return;
        }
        let grounded = {
            let mem = &mut *self.mem;
            let out = Written { text: &mut mem.text, objects: &mut mem.objects };
            let written = mem.world.write_problem(self.domain, self.model, &goals, self.functions, now, out);
            // The problem lives on the stack only while it is grounded: the task keeps no reference to it.
            let mut problem = Problem::default();
            written.is_ok()
                && problem.parse(&mem.text, self.domain).is_ok()
                && Grounder::default().ground(self.domain, &problem, &mut mem.task).is_ok()
                && mem.planner.start(&mem.task).is_ok()
        };
        if !grounded {
            cx.event(Event::ProblemError);
            self.no_plan(cx);
            return;
        }
        self.phase = Phase::Deliberating;
        self.since = cx.tick;
        self.warned = false;
    }

    fn no_plan(&mut self, cx: &mut Context<'_>) {
        cx.event(Event::NoPlan);
        for g in self.mem.book.iter_mut().filter(|g| is_hard(g.priority) && !g.failed) {
            g.failed = true;
            cx.feedback(g.id, Feedback::Failed);
        }
        self.mem.steps.clear();
        self.phase = Phase::NoPlan;
    }

    /// How the solution leaves `fact`: false, true as it was initially (no step touches it last), or made
    /// true last by a step.
    fn achiever(&self, fact: &Ground) -> Achieved {
        let mem = &*self.mem;
        let mut args: Vec<ObjectId, { crate::limits::MAX_ARITY }> = Vec::new();
        for &s in fact.args() {
            let Some(o) = self.object_of(s) else { return Achieved::No };
            let _ = args.push(o);
        }
        let Some(f) = mem.task.find_fact(PredicateId(fact.head), &args) else { return Achieved::No };
        // The last happening that touches it (an add wins a tie with a delete).
        let mut last: Option<(Time, bool, Option<usize>)> =
            mem.task.init.contains(f).then_some((Time(i64::MIN), true, None));
        for (i, &(a, p)) in mem.solution.steps.iter().enumerate() {
            let Some(act) = mem.task.action(a) else { continue };
            let ([del_start, del_end], [add_start, add_end]) = (act.del, act.add);
            let end = p.start.plus(p.duration);
            for (at, del, add) in [(p.start, del_start, add_start), (end, del_end, add_end)] {
                for (span, value) in [(del, false), (add, true)] {
                    if span.of(&mem.task.lits).iter().any(|l| l.fact() == f)
                        && last.is_none_or(|(t, v, _)| at > t || (at == t && value && !v))
                    {
                        last = Some((at, value, Some(i)));
                    }
                }
            }
        }
        match last {
            Some((_, true, Some(i))) => Achieved::By(i),
            Some((_, true, None)) => Achieved::Initially,
            _ => Achieved::No,
        }
    }

    /// Adds each pending deadline to the network as a bound on the end of the step that achieves its
    /// goal. A hard goal the plan cannot achieve in time means no plan; a soft one is dropped and the
    /// reactor plans again without it. Whether the plan stands.
    fn bound_deadlines(&mut self, cx: &mut Context<'_>) -> bool {
        let mut dropped = false;
        let mut k = 0;
        while let Some(g) = self.mem.book.get(k).copied() {
            k += 1;
            let (Some(deadline), false) = (g.deadline, g.failed) else { continue };
            let Achieved::By(step) = self.achiever(&g.fact) else { continue };
            let mem = &mut *self.mem;
            let Ok(points) = mem.flexible.points(step) else { continue };
            let latest = Duration(deadline.0.saturating_sub(self.origin.0));
            if mem.stn.tighten(Point::ORIGIN, points.end, NEG_INFINITY, latest).is_ok() {
                continue;
            }
            cx.event(Event::DeadlineMissed { goal: g.id });
            if is_hard(g.priority) {
                self.no_plan(cx);
                return false;
            }
            cx.feedback(g.id, Feedback::Dropped);
            k -= 1;
            self.mem.book.remove(k);
            dropped = true;
        }
        if dropped {
            cx.event(Event::Replanning { reason: Replan::Goals });
            self.mem.steps.clear();
            self.phase = Phase::Waiting;
            return false;
        }
        true
    }

    /// Takes the best plan found: drops the soft goals it leaves out, builds its network, prepares its
    /// steps' tokens.
    fn adopt(&mut self, cx: &mut Context<'_>) {
        let mem = &mut *self.mem;
        mem.planner.polish(&mem.task);
        let Some(best) = mem.planner.best().cloned() else {
            self.no_plan(cx);
            return;
        };
        mem.plan = Plan::from_solution(&mem.task, &best);
        mem.solution = best;
        let valid = self.validator.as_deref_mut().is_none_or(|v| {
            let mut problem = Problem::default();
            problem.parse(&mem.text, self.domain).is_ok()
                && validate(self.domain, &problem, &mem.plan, v).is_ok_and(|r| r.metric == Some(mem.solution.metric))
        });
        if !valid {
            cx.event(Event::PlanInvalid);
            self.no_plan(cx);
            return;
        }
        let mut i = 0;
        while let Some(g) = self.mem.book.get(i).copied() {
            if !g.failed && !is_hard(g.priority) && self.achiever(&g.fact) == Achieved::No {
                cx.feedback(g.id, Feedback::Dropped);
                self.mem.book.remove(i);
            } else {
                i += 1;
            }
        }
        self.origin = cx.now.plus(cx.tick_length);
        let mem = &mut *self.mem;
        let deadline = mem.book.iter().filter_map(|g| g.deadline).max().map(|d| d.since(self.origin));
        let makespan = Duration(mem.solution.makespan.0);
        let horizon = Time(deadline.unwrap_or(Duration::ZERO).0.max(makespan.plus(self.config.slack).0));
        match flex::build(&mem.task, &mem.solution, horizon, &mut mem.stn, &mut mem.scratch) {
            Ok(f) => mem.flexible = f,
            Err(_) => {
                cx.event(Event::ProblemError);
                self.no_plan(cx);
                return;
            }
        }
        if !self.bound_deadlines(cx) {
            return;
        }
        let mem = &mut *self.mem;
        mem.dispatcher = Dispatcher::new(&mem.flexible);
        mem.steps.clear();
        for step in &mem.plan.steps {
            let mut exec = StepExec::default();
            if let Ok(Some((index, args))) = self.mapping.shown(self.domain, step)
                && let Some(entry) = self.mapping.entries.get(usize::from(index))
            {
                exec.timeline = cx.timelines().find(entry.timeline);
                // A token whose value does not fit (a long object name, too many shown arguments) would
                // command something else than the plan: no plan rather than a wrong one.
                let value = Value::new(entry.state, &[]).and_then(|mut v| {
                    args.into_iter().try_for_each(|o| v.push(crate::value::Name::new(mem.object_name(o))?))?;
                    Ok(v)
                });
                match value {
                    Ok(v) => exec.value = v,
                    Err(limit) => {
                        cx.event(Event::CapacityExceeded { limit });
                        self.no_plan(cx);
                        return;
                    }
                }
            }
            // As many as the plan has steps, which both hold at most MAX_PLAN_STEPS.
            let _ = mem.steps.push(exec);
        }
        cx.event(Event::PlanReady { steps: mem.steps.len() as u16, metric: mem.solution.metric });
        self.phase = Phase::Executing;
        if let Some(o) = self.observer.as_deref_mut() {
            o.plan_adopted(self.origin, self.domain, self.mem);
        }
    }

    /// Plan time of `now`.
    fn rel(&self, now: Time) -> Time {
        Time(now.since(self.origin).0)
    }

    /// Whether step `i` may start now: no point that has not happened yet must come before its start or
    /// at the same instant (an invariant that begins as a write ends has a gap of 0, and the write is
    /// only seen when its owner synchronises, after dispatch).
    fn enabled(&self, i: usize) -> bool {
        let mem = &*self.mem;
        let Ok(me) = mem.flexible.points(i) else { return false };
        mem.steps.iter().enumerate().filter(|(j, _)| *j != i).all(|(j, s)| {
            let Ok(p) = mem.flexible.points(j) else { return true };
            let unexecuted = match s.exec {
                Exec::Pending | Exec::Dispatched => [Some(p.start), Some(p.end)],
                Exec::Running => [None, Some(p.end)],
                Exec::Done | Exec::Abandoned => [None, None],
            };
            unexecuted.into_iter().flatten().all(|q| mem.stn.bounds(q, me.start).is_ok_and(|(lo, _)| lo.0 < 0))
        })
    }

    /// What an observation on `timeline` means for the plan and the world.
    fn observed(&mut self, cx: &mut Context<'_>, timeline: TimelineId, value: &Value) -> Result<Option<Replan>, Limit> {
        let mut reason = None;
        if timeline == self.autonomy {
            let autonomous = value.state.is("E4") || value.state.is("undefined");
            if !autonomous && self.phase != Phase::Suspended {
                self.forget_dispatched();
                self.phase = Phase::Suspended;
            } else if autonomous && self.phase == Phase::Suspended {
                // Back at E4: every goal is tried again, those no plan reached before included.
                for g in self.mem.book.iter_mut() {
                    g.failed = false;
                }
                cx.event(Event::Replanning { reason: Replan::Goals });
                self.phase = Phase::Waiting;
            }
            return Ok(None);
        }
        let executing = matches!(self.phase, Phase::Executing | Phase::Waiting | Phase::Suspended);
        let at = self.rel(cx.now);
        let on = |s: &StepExec, e: Exec| s.timeline == Some(timeline) && s.exec == e;
        if executing {
            if let Some(i) = self.mem.steps.iter().position(|s| on(s, Exec::Dispatched) && s.value == *value) {
                let mem = &mut *self.mem;
                if mem.dispatcher.observe_start(&mem.flexible, &mut mem.stn, i, at).is_err() {
                    reason = Some(Replan::Unexpected);
                }
                if let Some(s) = self.mem.steps.get_mut(i) {
                    s.exec = Exec::Running;
                }
                self.apply(i, AT_START)?;
                return Ok(reason);
            }
            if let Some(i) = self.mem.steps.iter().position(|s| on(s, Exec::Running) && s.value != *value) {
                if let Some(s) = self.mem.steps.get_mut(i) {
                    s.exec = Exec::Done;
                }
                if value.is_failed() {
                    self.effects(i, AT_START, true)?;
                    return Ok(Some(Replan::ActionFailed));
                }
                let mem = &mut *self.mem;
                if mem.dispatcher.observe_end(&mem.flexible, &mut mem.stn, i, at).is_err() {
                    reason = Some(Replan::Unexpected);
                }
                self.apply(i, AT_END)?;
            }
        }
        let name = cx.timelines().name(timeline).unwrap_or_default();
        if let Some(rule) = self.model.observe_rule(name, value.state.as_str()) {
            let templates = self.model.atoms_of(rule.atoms);
            if self.mem.world.observe(self.domain, templates, value.args())? && self.phase != Phase::Idle {
                reason = reason.or(Some(Replan::Unexpected));
            }
        }
        Ok(reason)
    }

    /// [`Reactor::synchronize`]: what this tick's observations mean, the goals achieved, re-planning.
    fn sync(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
        if let Some(limit) = self.failed_at_start.take() {
            return Err(limit.into());
        }
        self.mem.world.advance(cx.now)?;
        let (mut reason, mut failed) = (self.replan_at_sync.take(), None);
        for k in 0..self.mem.heard.len() {
            let Some((t, v)) = self.mem.heard.get(k).copied() else { break };
            match self.observed(cx, t, &v) {
                Ok(r) => reason = reason.or(r),
                Err(e) => failed = failed.or(Some(e)),
            }
        }
        // Heard once: even when the world could not take it all (a capacity), it is not heard again.
        self.mem.heard.clear();
        if let Some(e) = failed {
            return Err(e.into());
        }
        if matches!(self.phase, Phase::Executing | Phase::Waiting) {
            reason = reason.or(self.check_bounds(cx.now)?);
        }
        let mut i = 0;
        while let Some(g) = self.mem.book.get(i).copied() {
            if self.mem.world.holds(&g.fact) {
                cx.feedback(g.id, Feedback::Achieved);
                self.mem.book.remove(i);
            } else {
                i += 1;
            }
        }
        match reason {
            Some(r) if self.phase != Phase::Idle && self.phase != Phase::NoPlan => self.replan(cx, r),
            _ => {}
        }
        if self.phase == Phase::Executing && self.mem.steps.iter().all(|s| s.exec == Exec::Done) {
            self.phase = if self.mem.book.iter().any(|g| !g.failed) { Phase::Waiting } else { Phase::Idle };
        }
        if self.phase == Phase::Waiting && !self.running() {
            self.deliberate(cx);
        }
        cx.observe(self.mission, Value::new(self.phase.state(), &[])?)?;
        Ok(())
    }

    /// Bounds that passed without their observation, and the reactor's own steps that are over.
    fn check_bounds(&mut self, now: Time) -> Result<Option<Replan>, Limit> {
        let at = self.rel(now);
        let mut reason = None;
        for i in 0..self.mem.steps.len() {
            let mem = &*self.mem;
            let (Some(s), Ok(w)) = (mem.steps.get(i).copied(), mem.flexible.window(&mem.stn, i)) else { continue };
            match s.exec {
                Exec::Pending | Exec::Dispatched if at > w.start.1 && self.phase == Phase::Executing => {
                    reason = Some(Replan::MissedBound);
                }
                Exec::Running if s.timeline.is_none() && at >= w.end.0 => {
                    let mem = &mut *self.mem;
                    if mem.dispatcher.observe_end(&mem.flexible, &mut mem.stn, i, at).is_err() {
                        reason = Some(Replan::Unexpected);
                    }
                    if let Some(s) = self.mem.steps.get_mut(i) {
                        s.exec = Exec::Done;
                    }
                    self.apply(i, AT_END)?;
                }
                Exec::Running if at > w.end.1 => {
                    reason = Some(Replan::MissedBound);
                    if self.phase == Phase::Waiting
                        && let Some(s) = self.mem.steps.get_mut(i)
                    {
                        s.exec = Exec::Abandoned;
                    }
                }
                _ => {}
            }
        }
        Ok(reason)
    }
}

impl Reactor for PlanningReactor<'_> {
    fn latency(&self) -> u32 {
        self.config.latency
    }

    fn look_ahead(&self) -> u32 {
        self.config.look_ahead
    }

    fn handle_init(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
        let mut first = None;
        for g in &self.model.goals {
            let id = cx.own(g.timeline)?;
            first.get_or_insert(id);
        }
        self.mission = first.ok_or(ReactorError::BadValue)?;
        self.autonomy = cx.subscribe(super::commanding::AUTONOMY)?;
        for e in &self.mapping.entries {
            cx.subscribe(e.timeline)?;
        }
        for o in &self.model.observe {
            cx.subscribe(o.timeline)?;
        }
        cx.observe(self.mission, Value::new(self.phase.state(), &[])?)?;
        Ok(())
    }

    fn handle_tick_start(&mut self, cx: &mut Context<'_>) {
        if self.phase != Phase::Executing {
            return;
        }
        let at = self.rel(cx.now);
        for i in 0..self.mem.steps.len() {
            let mem = &*self.mem;
            let (Some(s), Ok(w)) = (mem.steps.get(i).copied(), mem.flexible.window(&mem.stn, i)) else { continue };
            if s.exec != Exec::Pending || at < w.start.0 || at > w.start.1 || !self.enabled(i) {
                continue;
            }
            let Some(timeline) = s.timeline else {
                let mem = &mut *self.mem;
                if mem.dispatcher.observe_start(&mem.flexible, &mut mem.stn, i, at).is_err() {
                    self.replan_at_sync = Some(Replan::Unexpected);
                }
                if let Some(s) = self.mem.steps.get_mut(i) {
                    s.exec = Exec::Running;
                }
                if let Err(limit) = self.apply(i, AT_START) {
                    self.failed_at_start = Some(limit);
                }
                continue;
            };
            let abs = |t: Time| self.origin.plus(Duration(t.0));
            let goal = Goal {
                id: GoalId(0),
                timeline,
                value: s.value,
                start: (cx.now, abs(w.start.1)),
                end: (abs(w.end.0), abs(w.end.1)),
                priority: HARD_PRIORITY,
            };
            match cx.post_goal(goal) {
                Ok(id) => {
                    cx.event(Event::Dispatched { step: i as u16, goal: id, timeline, value: s.value });
                    if let Some(s) = self.mem.steps.get_mut(i) {
                        s.exec = Exec::Dispatched;
                        s.goal = id;
                    }
                }
                // Still pending: tried again next tick while its window is open, then a missed bound. (A
                // full queue is the only way a post fails.)
                Err(e) => {
                    if let AgentError::LimitReached(limit) = e {
                        cx.event(Event::CapacityExceeded { limit });
                    }
                }
            }
        }
    }

    fn notify(&mut self, timeline: TimelineId, value: &Value) {
        // Full means more observations in one tick than the agent can carry, which it refuses first.
        let _ = self.mem.heard.push((timeline, *value));
    }

    fn synchronize(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
        // A capacity that runs out here loses track of the world: the agent isolates the reactor, and
        // ground is told which capacity.
        let result = self.sync(cx);
        if let Err(ReactorError::LimitReached(limit) | ReactorError::Agent(AgentError::LimitReached(limit))) = result {
            cx.event(Event::CapacityExceeded { limit });
        }
        result
    }

    fn has_work(&self) -> bool {
        self.phase == Phase::Deliberating
    }

    fn resume(&mut self, cx: &mut Context<'_>) {
        let mem = &mut *self.mem;
        let progress = mem.planner.step(&mem.task, self.config.slice);
        let waited = cx.tick.saturating_sub(self.since);
        let found = mem.planner.best().is_some();
        if !found && waited > self.config.latency && !self.warned {
            self.warned = true;
            cx.event(Event::LatencyExceeded { reactor: 0 });
        }
        if matches!(progress, Progress::Done(_)) || (found && waited >= self.config.latency) {
            self.adopt(cx);
        }
    }

    fn handle_request(&mut self, cx: &mut Context<'_>, goal: &Goal) -> Result<(), ReactorError> {
        let timeline = cx.timelines().name(goal.timeline).ok_or(ReactorError::BadValue)?;
        let rule = self.model.goal_rule(timeline, goal.value.state.as_str()).ok_or(ReactorError::BadValue)?;
        let params = self.domain.predicate_params(rule.predicate);
        if params.len() != goal.value.args().len() {
            return Err(ReactorError::BadValue);
        }
        if self.mem.book.is_full() {
            return Err(ReactorError::LimitReached(Limit::BookGoals));
        }
        // Check every argument before the world learns any new object.
        for (a, p) in goal.value.args().iter().zip(params) {
            if let Some(s) = self.mem.world.find(a.as_str()) {
                let ty = self.mem.world.objects.get(usize::from(s.0)).map(|o| o.ty);
                if !ty.is_some_and(|t| self.domain.is_subtype(t, p.ty)) {
                    return Err(ReactorError::BadValue);
                }
            }
        }
        let mut syms: Vec<Sym, { crate::limits::MAX_ARITY }> = Vec::new();
        for (a, p) in goal.value.args().iter().zip(params) {
            let (s, new) = self.mem.world.intern(a.as_str(), p.ty)?;
            if new {
                for rule in self.model.new.iter().filter(|r| self.domain.is_subtype(p.ty, r.ty)) {
                    self.mem.world.add(self.domain, self.model.atoms_of(rule.atoms), &[*a])?;
                }
            }
            syms.push(s).map_err(|_| Limit::Arity)?;
        }
        let fact = Ground::new(rule.predicate.0, &syms)?;
        let entry = BookGoal { id: goal.id, fact, priority: goal.priority, deadline: goal.deadline(), failed: false };
        self.mem.book.push(entry).map_err(|_| Limit::BookGoals)?;
        self.replan(cx, Replan::Goals);
        Ok(())
    }

    /// A step its owner refused or could not do: the plan cannot go on as planned.
    fn handle_feedback(&mut self, cx: &mut Context<'_>, goal: GoalId, feedback: Feedback) {
        let failed = matches!(feedback, Feedback::Rejected | Feedback::Failed);
        let Some(s) = self.mem.steps.iter_mut().find(|s| s.goal == goal && s.exec != Exec::Pending) else { return };
        if failed && matches!(self.phase, Phase::Executing | Phase::Waiting) {
            if s.exec == Exec::Dispatched {
                // Never started: nothing of it happened.
                s.exec = Exec::Pending;
            }
            self.replan(cx, Replan::ActionFailed);
        }
    }

    fn handle_recall(&mut self, cx: &mut Context<'_>, goal: GoalId) {
        if let Some(i) = self.mem.book.iter().position(|g| g.id == goal) {
            self.mem.book.remove(i);
            cx.feedback(goal, Feedback::Dropped);
            self.replan(cx, Replan::Goals);
        }
    }
}
