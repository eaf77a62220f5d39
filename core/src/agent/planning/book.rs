//! The goal book: the goals the reactor works for, admitted from requests, recalled, written into the
//! problem (the soft ones with their penalties), bounded by their deadlines, leaving once achieved (a
//! soft goal a plan leaves out stays, planned for again at each re-plan, until its deadline passes).

use super::deliberation::Achieved;
use super::{PENALTY_PER_PRIORITY, Phase, PlanningReactor};
use crate::agent::log::{Event, Feedback, Replan};
use crate::agent::world::{Ground, ProblemGoal, Sym};
use crate::agent::{Context, Goal, GoalId, ReactorError, is_hard};
use crate::limits::{Limit, MAX_BATCH_GOALS, MAX_BOOK_GOALS};
use crate::num::Fixed;
use crate::stn::{NEG_INFINITY, Point};
use crate::time::{Duration, Time};
use core::cmp::Reverse;
use heapless::Vec;

/// A goal in the book.
#[derive(Clone, Copy, PartialEq, Eq, Debug, serde::Serialize, serde::Deserialize)]
pub struct BookGoal {
    pub id: GoalId,
    pub fact: Ground,
    pub priority: u8,
    pub deadline: Option<Time>,
    /// A hard goal no plan could achieve: kept, but left out of planning until the autonomy level is
    /// raised to E4 again.
    pub failed: bool,
    /// Its poster was told `Failed` once: a goal has one final feedback, so trying it again after a
    /// return to E4 and failing again says so by `NoPlan` and the autonomy change only.
    pub told_failed: bool,
    /// In the batch of the plan being made or in force ([`PlanningReactor::batch`]).
    pub planned: bool,
    /// A soft goal a plan of its batch left out: it waits behind the goals not yet tried when the batch
    /// has no room for all.
    pub left_out: bool,
}

impl BookGoal {
    /// Tells the poster its goal's final `feedback`, unless it was told `Failed` already: a goal has one
    /// final feedback, and one a retry at E4 achieves after all leaves the book without a second (its
    /// plan's steps and their results are in the log).
    fn tell(&self, cx: &mut Context<'_>, feedback: Feedback) {
        if !self.told_failed {
            cx.feedback(self.id, feedback);
        }
    }
}

/// The goals the reactor works for, in the order they arrived.
pub type GoalBook = Vec<BookGoal, MAX_BOOK_GOALS>;

impl PlanningReactor<'_> {
    /// [`handle_request`](crate::agent::Reactor::handle_request): a goal the model knows, on objects of the
    /// right types (new ones join the world), enters the book, and the reactor plans again.
    pub(super) fn admit(&mut self, cx: &mut Context<'_>, goal: &Goal) -> Result<(), ReactorError> {
        let timeline = cx.timelines().name(goal.timeline).ok_or(ReactorError::BadValue)?;
        let rule = self.model.goal_rule(timeline, &goal.value.state).ok_or(ReactorError::BadValue)?;
        let params = self.domain.predicate_params(rule.predicate);
        if params.len() != goal.value.args().len() {
            return Err(ReactorError::BadValue);
        }
        if self.mem.book.is_full() {
            return Err(ReactorError::LimitReached(Limit::BookGoals));
        }
        // Check every argument before the world learns any new object.
        for (a, p) in goal.value.args().iter().zip(params) {
            if let Some(s) = self.mem.world.find(a) {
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
        let entry = BookGoal {
            id: goal.id,
            fact,
            priority: goal.priority,
            deadline: goal.deadline(),
            failed: false,
            told_failed: false,
            planned: false,
            left_out: false,
        };
        self.mem.book.push(entry).map_err(|_| Limit::BookGoals)?;
        self.replan(cx, Replan::Goals);
        Ok(())
    }

    /// [`handle_recall`](crate::agent::Reactor::handle_recall): the goal leaves the book, and the reactor
    /// plans again without it.
    pub(super) fn recall(&mut self, cx: &mut Context<'_>, goal: GoalId) {
        if let Some(i) = self.mem.book.iter().position(|g| g.id == goal) {
            let g = self.mem.book.remove(i);
            g.tell(cx, Feedback::Dropped);
            self.replan(cx, Replan::Goals);
        }
    }

    /// The pending goal on timeline `timeline` with `value` ([`find_goal`](crate::agent::Reactor::find_goal)):
    /// the book goal whose atom the model makes of it, its objects as the world names them.
    pub(super) fn find(&self, timeline: &str, value: &crate::value::Value) -> Option<GoalId> {
        let rule = self.model.goal_rule(&crate::value::Name::new(timeline).ok()?, &value.state)?;
        let mut syms: Vec<Sym, { crate::limits::MAX_ARITY }> = Vec::new();
        for a in value.args() {
            syms.push(self.mem.world.find(a)?).ok()?;
        }
        let fact = Ground::new(rule.predicate.0, &syms).ok()?;
        self.mem.book.iter().find(|g| g.fact == fact).map(|g| g.id)
    }

    /// The goals planned for now: those not failed, at most [`Config::batch`](super::Config::batch) of
    /// them, in book order. When there are more, the most urgent: goals not yet left out by a plan before
    /// those that were, then the earliest deadline, hard before soft, higher priority, first posted. The
    /// others wait in the book for a later plan (sufficient planning, paper section 4.6: detail only the
    /// near future).
    pub(super) fn batch(&self) -> Vec<BookGoal, MAX_BOOK_GOALS> {
        let mut open: Vec<BookGoal, MAX_BOOK_GOALS> = self.mem.book.iter().filter(|g| !g.failed).copied().collect();
        let room = self.config.batch.clamp(1, MAX_BATCH_GOALS);
        if open.len() > room {
            let urgency = |g: &BookGoal| {
                let deadline = g.deadline.map_or(i64::MAX, |d| d.0);
                (g.left_out, deadline, !is_hard(g.priority), Reverse(g.priority), g.id.0)
            };
            let mut ranked = open.clone();
            ranked.sort_unstable_by_key(urgency);
            // Keys differ (goal ids do): exactly `room` goals rank up to the cut.
            let cut = ranked.get(room - 1).map(urgency);
            open.retain(|g| Some(urgency(g)) <= cut);
        }
        open
    }

    /// Marks the goals of `batch` as planned, the others not.
    pub(super) fn mark_planned(&mut self, batch: &[BookGoal]) {
        for g in self.mem.book.iter_mut() {
            g.planned = batch.iter().any(|b| b.id == g.id);
        }
    }

    /// Whether a goal waits that no plan has tried yet: after a plan that does nothing, the next batch
    /// is worth planning only then.
    pub(super) fn untried(&self) -> bool {
        self.mem.book.iter().any(|g| !g.failed && !g.planned && !g.left_out)
    }

    /// How far from `now` the plan may reach: to the latest deadline when every goal of the `batch` has
    /// one, else [`Config::horizon`](super::Config::horizon). It is the penalties' `max_time` too: no plan
    /// is longer, so leaving a soft goal out always costs more than any plan that reaches it.
    pub(super) fn horizon(&self, batch: &[BookGoal], now: Time) -> Duration {
        if batch.is_empty() || batch.iter().any(|g| g.deadline.is_none()) {
            return self.config.horizon;
        }
        batch.iter().filter_map(|g| g.deadline).max().map_or(Duration::ZERO, |d| d.since(now).max(Duration::ZERO))
    }

    /// The goals the problem is written with: the `batch`, each soft one with its penalty
    /// `max_time + PENALTY_PER_PRIORITY * priority`, `max_time` the [`Self::horizon`].
    pub(super) fn problem_goals(&self, batch: &[BookGoal], max_time: Duration) -> Vec<ProblemGoal, MAX_BOOK_GOALS> {
        let mut goals: Vec<ProblemGoal, MAX_BOOK_GOALS> = Vec::new();
        for g in batch {
            let penalty = (!is_hard(g.priority)).then(|| {
                let p = Fixed::from_int(PENALTY_PER_PRIORITY * i64::from(g.priority));
                max_time.seconds().checked_add(p).unwrap_or(p)
            });
            let _ = goals.push(ProblemGoal { fact: g.fact, penalty, id: g.id.0 });
        }
        goals
    }

    /// Adds each pending deadline to the network as a bound on the end of the step that achieves its
    /// goal. A hard goal the plan cannot achieve in time means no plan; a soft one is dropped and the
    /// reactor plans again without it. Whether the plan stands.
    pub(super) fn bound_deadlines(&mut self, cx: &mut Context<'_>) -> bool {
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

    /// The soft goals the plan in force leaves out whose deadline has passed leave the book, dropped
    /// (those it plans for are held to their deadline by the network: [`Self::bound_deadlines`]).
    pub(super) fn leave_expired(&mut self, cx: &mut Context<'_>) {
        let left_out = |r: &Self, g: &BookGoal| match r.phase {
            Phase::Idle => true,
            Phase::Executing => r.achiever(&g.fact) == Achieved::No,
            // A plan is being made, or none can be: the next adoption decides.
            _ => false,
        };
        let mut i = 0;
        while let Some(g) = self.mem.book.get(i).copied() {
            let expired = g.deadline.is_some_and(|d| d < cx.now);
            if expired && !g.failed && !is_hard(g.priority) && left_out(self, &g) {
                g.tell(cx, Feedback::Dropped);
                self.mem.book.remove(i);
            } else {
                i += 1;
            }
        }
    }

    /// The goals whose fact holds leave the book, achieved.
    pub(super) fn leave_achieved(&mut self, cx: &mut Context<'_>) {
        let mut i = 0;
        while let Some(g) = self.mem.book.get(i).copied() {
            if self.mem.world.holds(&g.fact) {
                g.tell(cx, Feedback::Achieved);
                self.mem.book.remove(i);
            } else {
                i += 1;
            }
        }
    }
}
