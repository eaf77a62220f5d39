//! Sufficient planning (paper section 4.6): a problem carries exact values of the model's estimated
//! externals only for the tuples that start where the rover is, and the platform's optimistic estimates
//! for the others ([`crate::agent::world::World::write_problem`]). A plan step that reads an estimate
//! is refined before it runs: once its earliest start is within the model's refinement horizon, its
//! values are evaluated exactly and kept ([`crate::agent::world::Refined`]); one that differs from its
//! estimate re-plans, from a problem that then carries the exact value.

use super::{Phase, PlanningReactor};
use crate::agent::Context;
use crate::agent::log::{Event, Replan};
use crate::agent::model::External;
use crate::agent::world::Ground;
use crate::limits::{Limit, MAX_ARITY, MAX_DEPTH, MAX_REFINED};
use crate::pddl::ast::{EffectKind, Expr, ExprId, Literal, ObjectId, Span, TermKind};
use heapless::Vec;

/// The estimated values one step reads: all of them must fit the refined values at once, or the re-plan
/// a refinement asks for would find some estimated again.
type Uses = Vec<(External, Ground), MAX_REFINED>;

impl PlanningReactor<'_> {
    /// The estimated externals plan step `i` reads (in its conditions, duration and effects), each for
    /// its tuple, when that tuple was estimated: it does not start where the rover is, and no refinement
    /// has given its exact value yet.
    ///
    /// # Errors
    /// [`Limit::Depth`] for an expression nested deeper than the walk follows, [`Limit::Refined`] for more
    /// estimated values than the refined values keep.
    pub(super) fn estimated_uses(&self, i: usize) -> Result<Uses, Limit> {
        let mut uses = Uses::new();
        if self.model.estimated.is_empty() {
            return Ok(uses);
        }
        let (domain, mem) = (self.domain, &*self.mem);
        let Some(step) = mem.plan.steps.get(i) else { return Ok(uses) };
        let Some(action) = domain.actions.get(usize::from(step.action)) else { return Ok(uses) };
        let mut add = |external: External, args: Span| -> Result<(), Limit> {
            if !self.model.estimated.contains(&external) {
                return Ok(());
            }
            let mut objects: Vec<ObjectId, MAX_ARITY> = Vec::new();
            for t in args.of(&domain.terms) {
                let o = match t.kind() {
                    TermKind::Param(p) => step.args.get(usize::from(p)).copied(),
                    TermKind::Object(o) => Some(o),
                };
                objects.push(o.ok_or(Limit::Arity)?).map_err(|_| Limit::Arity)?;
            }
            let head = match external {
                External::Predicate(p) => p.0,
                External::Function(f) => f.0,
            };
            let Some(tuple) = self.world_ground(head, &objects) else { return Ok(()) };
            let here = tuple.args().first().is_some_and(|&s| mem.world.is_here(self.model, s));
            if !here && mem.refined.get(external, &tuple).is_none() && !uses.contains(&(external, tuple)) {
                uses.push((external, tuple)).map_err(|_| Limit::Refined)?;
            }
            Ok(())
        };
        let conditions = action.conditions.of(&domain.conditions);
        for c in conditions {
            if let Literal::Atom { atom, .. } = c.literal {
                add(External::Predicate(atom.predicate), atom.args)?;
            }
        }
        // The expression roots the step reads (duration, comparisons, updates); a fluent of one is a use.
        let compared = conditions.iter().flat_map(|c| match c.literal {
            Literal::Compare { lhs, rhs, .. } => [Some(lhs), Some(rhs)],
            _ => [None, None],
        });
        let updates = action.effects.of(&domain.effects).iter().map(|e| match e.kind {
            EffectKind::Update { value, .. } => Some(value),
            _ => None,
        });
        let roots = action.duration.iter().map(|b| Some(b.value)).chain(compared).chain(updates).flatten();
        // Depth first, a left operand kept for later: n-ary sums, read left-nested, keep one pending.
        let mut pending: Vec<ExprId, { 2 * MAX_DEPTH }> = Vec::new();
        for root in roots {
            let mut next = Some(root);
            while let Some(id) = next.or_else(|| pending.pop()) {
                next = None;
                match domain.exprs.get(usize::from(id.0)) {
                    Some(Expr::Fluent(f)) => add(External::Function(f.function), f.args)?,
                    Some(&Expr::Binary { lhs, rhs, .. }) => {
                        pending.push(lhs).map_err(|_| Limit::Depth)?;
                        next = Some(rhs);
                    }
                    Some(&Expr::Negate(inner)) => next = Some(inner),
                    _ => {}
                }
            }
        }
        Ok(uses)
    }

    /// At tick start, before dispatching: refines the pending steps that read estimates and whose
    /// earliest start is within the refinement horizon, in step order, until one differs from its
    /// estimate (that re-plans, one step at a time, so that what the re-plan needs is all kept).
    pub(super) fn refine(&mut self, cx: &mut Context<'_>) {
        if self.phase != Phase::Executing || self.model.estimated.is_empty() {
            return;
        }
        let horizon = self.rel(cx.now).plus(self.model.refine);
        for i in 0..self.mem.steps.len() {
            let mem = &*self.mem;
            // Only a pending estimated step's window is worth reading.
            if !mem.steps.get(i).is_some_and(|s| s.estimated && s.is_pending()) {
                continue;
            }
            if !mem.flexible.window(&mem.stn, i).is_ok_and(|w| w.start.0 <= horizon) {
                continue;
            }
            let uses = match self.estimated_uses(i) {
                Ok(uses) => uses,
                Err(limit) => {
                    // Not refinable: not run on an estimate either.
                    cx.event(Event::CapacityExceeded { limit });
                    self.no_plan(cx);
                    return;
                }
            };
            let mut changed = false;
            for (external, tuple) in uses {
                let exact = self.platform_value(external, &tuple, false);
                changed |= exact != self.platform_value(external, &tuple, true);
                self.mem.refined.insert(external, tuple, exact);
            }
            if let Some(s) = self.mem.steps.get_mut(i) {
                s.estimated = false;
            }
            if changed {
                self.replan(cx, Replan::Refined);
                return;
            }
        }
    }

    /// The platform's value of `external` for `tuple`: exact, or its estimate.
    fn platform_value(&mut self, external: External, tuple: &Ground, estimate: bool) -> Option<crate::num::Fixed> {
        let name = match external {
            External::Predicate(p) => self.domain.predicate_name(p),
            External::Function(f) => self.domain.function_name(f),
        };
        let mut names: Vec<&str, MAX_ARITY> = Vec::new();
        for &s in tuple.args() {
            names.push(self.mem.world.name(s)).ok()?;
        }
        let value =
            if estimate { self.functions.estimate(name, &names) } else { self.functions.evaluate(name, &names) };
        // A predicate is a truth value: any non-zero number is true.
        match external {
            External::Predicate(_) => value.filter(|v| *v != crate::num::Fixed::ZERO).map(|_| crate::num::Fixed::ONE),
            External::Function(_) => value,
        }
    }
}
