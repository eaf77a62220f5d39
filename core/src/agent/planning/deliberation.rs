//! Deliberation: the problem of the pending goals written from the real state, grounded and planned in
//! slices across ticks; the best plan validated and adopted, or no plan.

use super::book::BookGoal;
use super::{MAX_OVERRUNS, Phase, PlanningReactor, StepExec};
use crate::agent::log::{Event, Feedback};
use crate::agent::world::{Externals, Ground, Sym, Written};
use crate::agent::{Context, is_hard};
use crate::dispatch::Dispatcher;
use crate::flex;
use crate::ground::{GroundError, Grounder};
use crate::limits::Limit;
use crate::pddl::ast::{Literal, ObjectId, PredicateId, TermKind};
use crate::pddl::{ErrorKind, Problem};
use crate::plan::Plan;
use crate::plan::search::Progress;
use crate::plan::validate::{MAX_DEADLINES, validate_by};
use crate::task::{FactId, Task};
use crate::time::{Duration, Time};
use crate::value::Value;
use heapless::Vec;

/// How a plan leaves a goal's fact.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(super) enum Achieved {
    No,
    Initially,
    /// Made true last by this step.
    By(usize),
}

impl PlanningReactor<'_> {
    /// Writes, parses and grounds the problem of the pending goals, and starts the planner.
    pub(super) fn deliberate(&mut self, cx: &mut Context<'_>) {
        let now = cx.now;
        let batch = self.batch();
        let max_time = self.horizon(&batch, now);
        let goals = self.problem_goals(&batch, max_time);
        self.mark_planned(&batch);
        // Plan time 0 is the next tick's start ([`Self::adopt`]): the horizon counts from there.
        let horizon = Time(max_time.0.saturating_sub(cx.tick_length.0).max(0));
        if goals.is_empty() {
            self.phase = Phase::Idle;
            return;
        }
        // Err: the problem could not be built, and the capacity that ran out if one did.
        let grounded: Result<(), Option<Limit>> = {
            let mem = &mut *self.mem;
            let out = Written { text: &mut mem.text, objects: &mut mem.objects };
            let externals = Externals { functions: &mut *self.functions, refined: &mem.refined };
            let written = mem.world.write_problem(self.domain, self.model, &goals, externals, now, out);
            // The problem lives on the stack only while it is grounded: the task keeps no reference to it.
            let mut problem = Problem::default();
            written
                .map_err(Some)
                .and_then(|()| {
                    problem.parse(&mem.text, self.domain).map_err(|e| match e.kind {
                        ErrorKind::Capacity(limit) => Some(limit),
                        _ => None,
                    })
                })
                .map(|()| {
                    if let Some(kept) = mem.parsed.first_mut() {
                        problem.copy_unnamed(kept);
                    }
                })
                .and_then(|()| {
                    Grounder::default().ground(self.domain, &problem, &mut mem.task).map_err(|e| match e {
                        GroundError::LimitReached(limit) => Some(limit),
                        _ => None,
                    })
                })
        }
        .and_then(|()| self.due(&batch, now.plus(cx.tick_length)).map_err(Some))
        .and_then(|()| self.mem.planner.start_within(&self.mem.task, Some(horizon)).map_err(Some));
        if let Err(limit) = grounded {
            if let Some(limit) = limit {
                cx.event(Event::CapacityExceeded { limit });
            }
            cx.event(Event::ProblemError);
            self.no_plan(cx);
            return;
        }
        match self.impossible(cx, &batch, now.plus(cx.tick_length)) {
            Ok(false) => {}
            // Not worth a search: no plan achieves every hard goal.
            Ok(true) => return self.no_plan(cx),
            Err(limit) => {
                cx.event(Event::CapacityExceeded { limit });
                return self.no_plan(cx);
            }
        }
        self.phase = Phase::Deliberating;
        self.since = cx.tick;
        self.warned = false;
    }

    /// [`resume`](crate::agent::Reactor::resume): one slice of search; the best plan is adopted when the
    /// search is over, or once one is found and the latency has passed.
    pub(super) fn search(&mut self, cx: &mut Context<'_>) {
        let mem = &mut *self.mem;
        let progress = mem.planner.step(&mem.task, self.config.slice);
        let waited = cx.tick.saturating_sub(self.since);
        let found = mem.planner.best().is_some();
        if !found && waited > self.config.latency && !self.warned {
            self.warned = true;
            cx.event(Event::LatencyExceeded { reactor: 0 });
            self.overruns = self.overruns.saturating_add(1);
            if self.overruns >= MAX_OVERRUNS {
                // Given up for now, the goals kept: the autonomy policy hands control back to ground,
                // and a return to E4 plans again.
                self.overruns = 0;
                self.mem.steps.clear();
                self.phase = Phase::Overrun;
                return;
            }
        }
        if matches!(progress, Progress::Done(_)) || (found && waited >= self.config.latency) {
            if !self.warned {
                self.overruns = 0;
            }
            self.adopt(cx);
        }
    }

    pub(super) fn no_plan(&mut self, cx: &mut Context<'_>) {
        cx.event(Event::NoPlan);
        for g in self.mem.book.iter_mut().filter(|g| is_hard(g.priority) && !g.failed) {
            g.failed = true;
            if !core::mem::replace(&mut g.told_failed, true) {
                cx.feedback(g.id, Feedback::Failed);
            }
        }
        self.mem.steps.clear();
        self.phase = Phase::NoPlan;
    }

    /// Puts the deadlines of the `batch`'s goals into the grounded task, in plan time (0 at `origin`),
    /// so that the search itself keeps to them (a goal the task cannot reach has none to keep).
    fn due(&mut self, batch: &[BookGoal], origin: Time) -> Result<(), Limit> {
        for g in batch {
            let (Some(deadline), Some(f)) = (g.deadline, self.task_fact(&g.fact)) else { continue };
            self.mem.task.deadlines.push((f, Time(deadline.since(origin).0))).map_err(|_| Limit::BatchGoals)?;
        }
        Ok(())
    }

    /// Tells the `batch`'s goals no plan can achieve, from the relaxed task (a lower bound on when each
    /// can hold, on the problem's optimistic estimates): unreachable, or not before the deadline (plan
    /// time from `origin`). Whether one of them is hard.
    fn impossible(&mut self, cx: &mut Context<'_>, batch: &[BookGoal], origin: Time) -> Result<bool, Limit> {
        // A goal the grounded task has no fact for is not reachable.
        let facts: Vec<Option<FactId>, { crate::limits::MAX_BATCH_GOALS }> =
            batch.iter().take(crate::limits::MAX_BATCH_GOALS).map(|g| self.task_fact(&g.fact)).collect();
        let known: Vec<FactId, { crate::limits::MAX_BATCH_GOALS }> = facts.iter().flatten().copied().collect();
        let mut times = [None; crate::limits::MAX_BATCH_GOALS];
        let mem = &mut *self.mem;
        mem.planner.earliest(&mem.task, &known, &mut times)?;
        let mut times = times.into_iter();
        let mut hard = false;
        for (g, f) in batch.iter().zip(facts) {
            let at = f.and_then(|_| times.next().flatten());
            let late = |at: Time| g.deadline.is_some_and(|d| at > Time(d.since(origin).0));
            if at.is_none_or(late) {
                cx.event(Event::GoalImpossible { goal: g.id });
                hard |= is_hard(g.priority);
            }
        }
        Ok(hard)
    }

    /// The grounded task's fact of a world atom, if the task has it.
    fn task_fact(&self, fact: &Ground) -> Option<FactId> {
        let mut args: Vec<ObjectId, { crate::limits::MAX_ARITY }> = Vec::new();
        for &s in fact.args() {
            args.push(self.object_of(s)?).ok()?;
        }
        self.mem.task.find_fact(PredicateId(fact.head), &args)
    }

    /// The problem's object id of a world symbol.
    fn object_of(&self, s: Sym) -> Option<ObjectId> {
        self.mem.objects.iter().position(|&o| o == s).map(|i| ObjectId(i as u16))
    }

    /// How the solution leaves `fact`: false, true as it was initially (no step touches it last), or made
    /// true last by a step.
    pub(super) fn achiever(&self, fact: &Ground) -> Achieved {
        let mem = &*self.mem;
        let Some(f) = self.task_fact(fact) else { return Achieved::No };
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

    /// Takes the best plan found: tells which soft goals it leaves out, builds its network, prepares its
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
        // Against the problem as parsed when it was written: the text is not parsed again.
        let valid = self.validator.as_deref_mut().is_none_or(|v| {
            mem.parsed.first().is_some_and(|problem| {
                validate_by(self.domain, problem, &mem.plan, &goal_deadlines(&mem.task, problem), v)
                    .is_ok_and(|r| r.metric == Some(mem.solution.metric))
            })
        });
        if !valid {
            cx.event(Event::PlanInvalid);
            self.no_plan(cx);
            return;
        }
        // The soft goals of its batch it leaves out stay pending: a later re-plan may reach them
        // (resources back, another goal achieved) until their deadline passes ([`Self::leave_expired`]).
        // Those beyond the batch wait for the next plan.
        for i in 0..self.mem.book.len() {
            let Some(g) = self.mem.book.get(i).copied() else { break };
            if g.planned && !g.failed && !is_hard(g.priority) && self.achiever(&g.fact) == Achieved::No {
                cx.event(Event::GoalDeferred { goal: g.id });
                if let Some(g) = self.mem.book.get_mut(i) {
                    g.left_out = true;
                }
            }
        }
        self.origin = cx.now.plus(cx.tick_length);
        let mem = &mut *self.mem;
        let deadline = mem.book.iter().filter_map(|g| g.deadline).max().map(|d| d.since(self.origin));
        let makespan = Duration(mem.solution.makespan.0);
        let horizon = Time(deadline.unwrap_or(Duration::ZERO).0.max(makespan.plus(self.config.slack).0));
        let (mapping, domain, plan) = (self.mapping, self.domain, &mem.plan);
        let late = |i: usize| plan.steps.get(i).map_or(Duration::ZERO, |s| mapping.late(domain, s));
        match flex::build_tolerant(&mem.task, &mem.solution, horizon, late, &mut mem.stn, &mut mem.scratch) {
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
        for i in 0..self.mem.steps.len() {
            match self.estimated_uses(i) {
                Ok(uses) => {
                    if let Some(s) = self.mem.steps.get_mut(i) {
                        s.estimated = !uses.is_empty();
                    }
                }
                Err(limit) => {
                    cx.event(Event::CapacityExceeded { limit });
                    self.no_plan(cx);
                    return;
                }
            }
        }
        let mem = &mut *self.mem;
        cx.event(Event::PlanReady { steps: mem.steps.len() as u16, metric: mem.solution.metric });
        self.phase = Phase::Executing;
        if let Some(o) = self.observer.as_deref_mut() {
            o.plan_adopted(self.origin, self.domain, self.mem);
        }
    }
}

/// The task's goal deadlines as the validator takes them (it reads only the problem): each conjunct of
/// `problem`'s goal whose fact is due, by its index.
fn goal_deadlines(task: &Task, problem: &Problem<'_>) -> Vec<(u16, Time), MAX_DEADLINES> {
    let mut due = Vec::new();
    for (i, g) in problem.goals.iter().enumerate() {
        let Literal::Atom { atom, positive: true } = g.literal else { continue };
        let mut args: Vec<ObjectId, { crate::limits::MAX_ARITY }> = Vec::new();
        for t in atom.args.of(&problem.terms) {
            if let TermKind::Object(o) = t.kind() {
                let _ = args.push(o);
            }
        }
        let Some(deadline) = task.find_fact(atom.predicate, &args).and_then(|f| task.deadline(f)) else { continue };
        // As many as the task has deadlines, at most MAX_DEADLINES; one missing would make the metrics
        // differ, and the plan be refused, not run.
        if let Ok(i) = u16::try_from(i) {
            let _ = due.push((i, deadline));
        }
    }
    due
}
