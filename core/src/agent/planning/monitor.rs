//! Execution monitoring: each plan step's execution state, dispatch of the steps whose window opens,
//! what the observations mean for the plan and the world, bounds that pass without their observation,
//! the steps' effects on the world, and re-planning.

use super::{Phase, PlanningReactor};
use crate::agent::log::{Event, Feedback, Replan};
use crate::agent::world::{Ground, Sym};
use crate::agent::{AgentError, Context, Goal, GoalId, HARD_PRIORITY, ReactorError, TimelineId};
use crate::limits::Limit;
use crate::num::Fixed;
use crate::pddl::ast::ObjectId;
use crate::task::{AT_END, AT_START, FactId, NumOp};
use crate::time::{Duration, Time};
use crate::value::Value;
use heapless::Vec;

/// A step's effects on the world: facts made true or false, fluents' new values.
pub(super) type Changes = (Vec<(Ground, bool), 32>, Vec<(Ground, Fixed), 16>);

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

/// A plan step's token and where it is in its execution.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub(super) struct StepExec {
    /// `None` for a step no timeline shows (the reactor runs it itself, for its planned duration).
    pub(super) timeline: Option<TimelineId>,
    pub(super) value: Value,
    exec: Exec,
    /// The goal it was dispatched as.
    goal: GoalId,
    /// It reads an estimated external value: refined before it may be dispatched.
    pub(super) estimated: bool,
}

impl StepExec {
    pub(super) fn is_pending(&self) -> bool {
        self.exec == Exec::Pending
    }
}

impl PlanningReactor<'_> {
    /// Plans again from the real state as soon as no step is running (not while suspended).
    pub(super) fn replan(&mut self, cx: &mut Context<'_>, reason: Replan) {
        // Below E4, or given up until ground hands control back (the autonomy is lowered next).
        if matches!(self.phase, Phase::Suspended | Phase::Overrun) {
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

    /// [`handle_tick_start`](crate::agent::Reactor::handle_tick_start): while executing, each pending step
    /// whose start window is open and that may start is sent to its timeline's owner as a goal, or (a step
    /// no timeline shows) started by the reactor itself.
    pub(super) fn dispatch(&mut self, cx: &mut Context<'_>) {
        if self.phase != Phase::Executing {
            return;
        }
        let at = self.rel(cx.now);
        for i in 0..self.mem.steps.len() {
            let mem = &*self.mem;
            // Only a pending step's window is worth reading.
            let Some(s) = mem.steps.get(i).copied().filter(|s| s.is_pending() && !s.estimated) else { continue };
            let Ok(w) = mem.flexible.window(&mem.stn, i) else { continue };
            if at < w.start.0 || at > w.start.1 || !self.enabled(i) {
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

    /// [`handle_feedback`](crate::agent::Reactor::handle_feedback) on a step's goal: a step its owner
    /// refused or could not do, the plan cannot go on as planned.
    pub(super) fn step_feedback(&mut self, cx: &mut Context<'_>, goal: GoalId, feedback: Feedback) {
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

    /// The world atom (or fluent) of a task fact's head and arguments.
    pub(super) fn world_ground(&self, head: u8, args: &[ObjectId]) -> Option<Ground> {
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
        let mut out = Changes::default();
        self.changes(i, which, undo, &mut out)?;
        for &(g, v) in &out.0 {
            self.mem.world.set(g, v)?;
        }
        for &(g, v) in &out.1 {
            self.mem.world.set_value(g, v)?;
        }
        Ok(())
    }

    /// What [`Self::effects`] changes in the world, into `out` (empty; filled in place, as the lists are
    /// 0.8 KiB to move): facts made true or false, fluents' new values.
    pub(super) fn changes(&self, i: usize, which: usize, undo: bool, out: &mut Changes) -> Result<(), Limit> {
        let (changes, updates) = out;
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
        Ok(())
    }

    /// Whether step `i` runs (started, its end not yet observed).
    pub(super) fn is_running(&self, i: usize) -> bool {
        self.mem.steps.get(i).is_some_and(|s| s.exec == Exec::Running)
    }

    /// Plan time of `now`.
    pub(super) fn rel(&self, now: Time) -> Time {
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
        let rule = cx.timelines().name(timeline).and_then(|name| self.model.observe_rule(name, &value.state));
        if let Some(rule) = rule {
            let templates = self.model.atoms_of(rule.atoms);
            if self.mem.world.observe(self.domain, templates, value.args())? && self.phase != Phase::Idle {
                reason = reason.or(Some(Replan::Unexpected));
            }
        }
        Ok(reason)
    }

    /// [`synchronize`](crate::agent::Reactor::synchronize): what this tick's observations mean, the goals
    /// achieved, re-planning.
    pub(super) fn sync(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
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
        self.leave_achieved(cx);
        self.leave_expired(cx);
        match reason {
            Some(r) if self.phase != Phase::Idle && self.phase != Phase::NoPlan => self.replan(cx, r),
            _ => {}
        }
        if self.phase == Phase::Executing && self.mem.steps.iter().all(|s| s.exec == Exec::Done) {
            // Goals still pending after a plan that did something are planned for again from where it
            // left the world; after a plan of no step (every goal of its batch is a soft one it left
            // out), only goals no plan has tried yet, or a new reason to re-plan.
            let pending = self.mem.book.iter().any(|g| !g.failed);
            let next = pending && (!self.mem.steps.is_empty() || self.untried());
            self.phase = if next { Phase::Waiting } else { Phase::Idle };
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
                    // Late past its bound, the step still runs on its timeline: the new plan starts from
                    // where it ends (its end is observed as any other), unless it overruns by as long
                    // again as it was allowed, when it is given up and planned around.
                    let allowed = w.end.1.0.saturating_sub(w.start.0.0);
                    if self.phase == Phase::Waiting
                        && at.0 > w.end.1.0.saturating_add(allowed)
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
