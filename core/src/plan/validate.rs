//! An independent plan validator with VAL's semantics (PDDL 2.1/3 as `Validate -t 0.001` checks them).
//!
//! Independent on purpose: it reads the AST and instantiates each step's action schema itself, sharing
//! nothing with grounding, the task or search, so that a bug there cannot hide a bad plan here.
//!
//! The rules, and where they differ from VAL:
//! - A durative step is a start happening at `start` and an end happening at `start + duration`; an
//!   instantaneous step is one happening; each timed initial literal is a happening at its time (only for
//!   a plan with steps: VAL applies none to an empty plan).
//! - Happenings run in time order. Those at the same instant form a group: every condition is read in the
//!   state before the group, then the effects apply, deletes before adds (as VAL's effect records do).
//!   Numeric effects are evaluated in the state before their happening; increases of one fluent add up.
//! - Happenings less than [`EPSILON`] apart are simultaneous for a real executive, so they must not
//!   interfere: one must not add or delete an atom the other reads, nor add what the other deletes, nor
//!   write a fluent the other reads or writes, except two increases/decreases of a fluent neither reads.
//!   Over-all conditions are not reads here (as in VAL). VAL at `-t 0.001` only groups happenings
//!   0.0001 apart (tolerance / 10), so it accepts some plans this check refuses; the rules are meant to
//!   be stricter than VAL's, never looser.
//! - Because interfering happenings are refused, running two happenings less than EPSILON apart one after
//!   the other gives the same states as running them together; so only exact instants are grouped, and an
//!   over-all condition is checked in every state strictly inside its interval: after each group from
//!   the step's start group up to the group before its end (VAL checks its invariants the same way).
//! - At-start conditions and the duration constraint are checked in the state before the start, at-end
//!   conditions in the state before the end. `(= ?duration e)` holds if `|d - e| <= EPSILON / 2`, `<=` if
//!   `d <= e + EPSILON / 2`, `>=` if `d >= e - EPSILON / 2` (stricter than VAL's `< 0.001`).
//! - Comparisons are exact on [`Fixed`]; arithmetic overflow, division by zero and reading a fluent
//!   without a value make the plan invalid.
//! - At the end (after every happening, timed literals after the last step included, as VAL does) the
//!   hard goals must hold; a preference is violated if any of its goal literals is false; the metric is
//!   evaluated with `total-time` = the time of the last step happening and `is-violated` = 1 or 0.

use crate::hash::{HashIndex, hash_head};
use crate::limits::{
    Limit, MAX_ARITY, MAX_DEPTH, MAX_EFFECTS, MAX_PLAN_STEPS, MAX_PREFERENCES, MAX_STATE_ATOMS, MAX_STATE_FLUENTS,
    MAX_TIMED_LITERALS,
};
use crate::num::{Fixed, NumError};
use crate::pddl::ast::*;
use crate::pddl::{Domain, Problem};
use crate::plan::{Plan, Seconds, Step};
use crate::time::{EPSILON, Time};
use core::fmt;
use heapless::Vec;

/// One point of a plan's timeline: the steps are numbered as in [`Plan::steps`], the timed literals as
/// in [`Problem::timed`].
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Happening {
    /// The start of a durative step.
    Start(u16),
    /// The end of a durative step.
    End(u16),
    /// An instantaneous step.
    Step(u16),
    /// A timed initial literal.
    Timed(u16),
}

impl Happening {
    /// The plan step this happening belongs to (`None` for a timed literal).
    pub const fn step(self) -> Option<u16> {
        match self {
            Happening::Start(s) | Happening::End(s) | Happening::Step(s) => Some(s),
            Happening::Timed(_) => None,
        }
    }

    /// When it happens (zero if the index is out of range).
    pub fn time(self, plan: &Plan, problem: &Problem<'_>) -> Time {
        let step = |s: u16| plan.steps.get(usize::from(s));
        match self {
            Happening::Start(s) | Happening::Step(s) => step(s).map_or(Time::ZERO, |st| st.start),
            Happening::End(s) => step(s).map_or(Time::ZERO, Step::end),
            Happening::Timed(t) => problem.timed.get(usize::from(t)).map_or(Time::ZERO, |l| l.at),
        }
    }
}

/// What a valid plan achieves.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Report {
    /// The time of the last step happening (zero for an empty plan).
    pub makespan: Time,
    /// The problem's metric (`None` without one), as its value whether minimized or maximized.
    pub metric: Option<Fixed>,
    /// The preferences violated at the end, in id order.
    pub violated: Vec<PreferenceId, MAX_PREFERENCES>,
}

/// Why a plan is invalid. Conditions are indices into `domain.conditions`, goals into `problem.goals`.
#[derive(Clone, PartialEq, Eq, Debug)]
#[non_exhaustive]
pub enum Invalid {
    /// The step names an action the domain lacks, the wrong number of arguments, an object the problem
    /// lacks or of the wrong type, or a negative time or duration.
    BadStep { step: u16 },
    /// An at-start, at-end or (instantaneous) precondition is false in the state before its happening.
    Condition { at: Happening, condition: u16 },
    /// An over-all condition of `step` is false in the state after happening `by`, inside its interval.
    Invariant { step: u16, condition: u16, by: Happening },
    /// The step's duration does not satisfy bound `bound` of its action, whose value was `expected`.
    Duration { step: u16, bound: u8, expected: Fixed },
    /// Two happenings less than [`EPSILON`] apart interfere; `first` comes first in time.
    Mutex { first: Happening, second: Happening },
    /// A timed literal less than [`EPSILON`] from a happening it interferes with.
    TimedLiteral { literal: u16, with: Happening },
    /// Arithmetic failed at a happening, or at the end (`None`: in the goals or the metric).
    Arithmetic { at: Option<Happening>, error: NumError },
    /// A fluent without a value was read or increased.
    Undefined { at: Option<Happening>, function: FunctionId, args: Vec<ObjectId, MAX_ARITY> },
    /// A hard goal is false at the end.
    Goal { goal: u16 },
    /// A capacity of [`crate::limits`] ran out.
    Capacity(Limit),
    /// The AST breaks an invariant the parser guarantees (a term, expression or parameter out of range).
    Corrupt,
}

const ATOM_SLOTS: usize = (2 * MAX_STATE_ATOMS).next_power_of_two();
const FLUENT_SLOTS: usize = (2 * MAX_STATE_FLUENTS).next_power_of_two();
/// A start and an end per step, plus the timed literals: cannot run out.
const MAX_HAPPENINGS: usize = 2 * MAX_PLAN_STEPS + MAX_TIMED_LITERALS;
/// Expression nesting followed: the parser's depth, each level a left-nested chain of `+` or `*`.
const MAX_EXPR_DEPTH: usize = MAX_DEPTH * MAX_ARITY;
/// Half of [`EPSILON`], in the raw units of [`Fixed`] (microseconds): the duration tolerance.
const HALF_EPSILON: Fixed = Fixed::from_raw(EPSILON.0 / 2);

const IDLE: u8 = 0;
const RUNNING: u8 = 1;
const ENDED: u8 = 2;

/// A ground atom or fluent: a predicate or function id and its object arguments. Word-aligned (20 bytes,
/// not 18), it is copied by words, not byte by byte: 23 k instructions fewer a validation on the Cortex-M4.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[repr(align(4))]
struct Key {
    symbol: u8,
    len: u8,
    args: [u16; MAX_ARITY],
}

impl Key {
    fn args(&self) -> &[u16] {
        self.args.get(..usize::from(self.len)).unwrap_or(&[])
    }

    fn hash(&self) -> u32 {
        hash_head(u16::from(self.symbol), self.args().iter().copied())
    }

    fn objects(&self) -> Vec<ObjectId, MAX_ARITY> {
        self.args().iter().map(|&a| ObjectId(a)).collect()
    }
}

/// Distinct keys, numbered in the order they were first seen. Keys are never removed: a deleted atom
/// keeps its number and is marked false, so the index needs no tombstones.
#[derive(Debug)]
struct Interner<const N: usize, const SLOTS: usize> {
    keys: Vec<Key, N>,
    index: HashIndex<SLOTS>,
}

impl<const N: usize, const SLOTS: usize> Interner<N, SLOTS> {
    const fn new() -> Self {
        Interner { keys: Vec::new(), index: HashIndex::new() }
    }

    fn clear(&mut self) {
        self.keys.clear();
        self.index.clear();
    }

    fn find(&self, key: &Key) -> Option<usize> {
        self.index.find(key.hash(), |i| self.keys.get(usize::from(i)) == Some(key)).map(usize::from)
    }

    /// The number of `key`, and whether it is new.
    fn intern(&mut self, key: Key) -> Option<(usize, bool)> {
        if let Some(i) = self.find(&key) {
            return Some((i, false));
        }
        let id = self.keys.len();
        self.keys.push(key).ok()?;
        if self.index.insert(key.hash(), u16::try_from(id).ok()?).is_err() {
            self.keys.pop();
            return None;
        }
        Some((id, true))
    }
}

/// The current state: which atoms are true and what each fluent is worth.
#[derive(Debug)]
struct State {
    atoms: Interner<MAX_STATE_ATOMS, ATOM_SLOTS>,
    truth: [bool; MAX_STATE_ATOMS],
    fluents: Interner<MAX_STATE_FLUENTS, FLUENT_SLOTS>,
    values: [Fixed; MAX_STATE_FLUENTS],
    defined: [bool; MAX_STATE_FLUENTS],
}

impl State {
    fn holds_atom(&self, key: &Key) -> bool {
        self.atoms.find(key).is_some_and(|i| self.truth.get(i).copied().unwrap_or(false))
    }

    fn set_atom(&mut self, key: Key, value: bool) -> Result<(), Invalid> {
        if !value {
            if let Some(i) = self.atoms.find(&key)
                && let Some(t) = self.truth.get_mut(i)
            {
                *t = false;
            }
            return Ok(());
        }
        let (i, _) = self.atoms.intern(key).ok_or(Invalid::Capacity(Limit::StateAtoms))?;
        self.truth.get_mut(i).map(|t| *t = true).ok_or(Invalid::Capacity(Limit::StateAtoms))
    }

    fn value(&self, key: &Key) -> Result<Fixed, Fail> {
        self.fluents
            .find(key)
            .filter(|&i| self.defined.get(i).copied().unwrap_or(false))
            .and_then(|i| self.values.get(i).copied())
            .ok_or(Fail::Undefined(*key))
    }

    /// The number of fluent `key`, added (without a value) if new.
    fn fluent_slot(&mut self, key: Key) -> Result<usize, Invalid> {
        let (i, new) = self.fluents.intern(key).ok_or(Invalid::Capacity(Limit::StateFluents))?;
        if new {
            self.defined.get_mut(i).map(|d| *d = false).ok_or(Invalid::Capacity(Limit::StateFluents))?;
        }
        Ok(i)
    }

    fn set_value(&mut self, slot: usize, value: Fixed) -> Result<(), Invalid> {
        let cell = self.values.get_mut(slot).ok_or(Invalid::Corrupt)?;
        *cell = value;
        self.defined.get_mut(slot).map(|d| *d = true).ok_or(Invalid::Corrupt)
    }
}

/// A happening placed on the timeline.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
struct Entry {
    time: Time,
    happening: Happening,
}

impl Entry {
    /// Sort key: time, then ends, timed literals, starts, each by index (any fixed order would do:
    /// a group's conditions are all read before any of its effects apply).
    fn order(&self) -> (Time, u8, u16) {
        match self.happening {
            Happening::End(s) => (self.time, 0, s),
            Happening::Timed(t) => (self.time, 1, t),
            Happening::Start(s) | Happening::Step(s) => (self.time, 2, s),
        }
    }
}

/// A numeric effect of one happening, evaluated before any of them is applied.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
struct Pending {
    slot: u16,
    op: UpdateOp,
    value: Fixed,
}

/// The validator's working memory, reusable from one plan to the next.
#[derive(Debug)]
pub struct Validator {
    state: State,
    happenings: Vec<Entry, MAX_HAPPENINGS>,
    /// Per step: [`IDLE`], [`RUNNING`] (started in an earlier group) or [`ENDED`].
    status: [u8; MAX_PLAN_STEPS],
    pending: Vec<Pending, MAX_EFFECTS>,
}

// SAFETY: every field is zero-valid: heapless Vecs (empty at length 0), hash indexes (empty when zero),
// bool and u8 arrays, and `Fixed` (an i64).
unsafe impl crate::Zeroable for Validator {}

impl Default for Validator {
    fn default() -> Self {
        Self::new()
    }
}

/// How a happening uses a ground atom or fluent, for interference.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Use {
    Read,
    Add,
    Delete,
    ReadValue,
    Write { additive: bool },
}

#[derive(Clone, Copy, Debug)]
struct Item {
    usage: Use,
    key: Key,
}

/// Whether two uses of the same key by different happenings conflict.
fn conflict(x: Item, y: Item) -> bool {
    x.key == y.key
        && match (x.usage, y.usage) {
            (Use::Read, Use::Add | Use::Delete) | (Use::Add | Use::Delete, Use::Read) => true,
            (Use::Add, Use::Delete) | (Use::Delete, Use::Add) => true,
            (Use::ReadValue, Use::Write { .. }) | (Use::Write { .. }, Use::ReadValue) => true,
            (Use::Write { additive: a }, Use::Write { additive: b }) => !(a && b),
            _ => false,
        }
}

/// Why an evaluation failed, before it is tied to a happening.
#[derive(Clone, Copy, Debug)]
enum Fail {
    Num(NumError),
    Undefined(Key),
    Corrupt,
}

impl From<NumError> for Fail {
    fn from(e: NumError) -> Self {
        Fail::Num(e)
    }
}

impl Fail {
    fn at(self, at: Option<Happening>) -> Invalid {
        match self {
            Fail::Num(error) => Invalid::Arithmetic { at, error },
            Fail::Undefined(key) => Invalid::Undefined { at, function: FunctionId(key.symbol), args: key.objects() },
            Fail::Corrupt => Invalid::Corrupt,
        }
    }
}

/// What names and values in a condition, effect or expression refer to.
#[derive(Clone, Copy)]
struct Scope<'a> {
    exprs: &'a [Expr],
    terms: &'a [Term],
    /// The step's arguments, for parameters.
    args: &'a [ObjectId],
    duration: Option<Fixed>,
    total_time: Option<Fixed>,
    violated: Option<&'a [bool]>,
}

impl Scope<'_> {
    fn object(&self, term: Term) -> Result<ObjectId, Fail> {
        match term.kind() {
            TermKind::Object(id) => Ok(id),
            TermKind::Param(i) => self.args.get(usize::from(i)).copied().ok_or(Fail::Corrupt),
        }
    }

    fn key(&self, symbol: u8, args: Span) -> Result<Key, Fail> {
        let terms = args.of(self.terms);
        if terms.len() != usize::from(args.len) || terms.len() > MAX_ARITY {
            return Err(Fail::Corrupt);
        }
        let mut key = Key { symbol, len: u8::try_from(terms.len()).map_err(|_| Fail::Corrupt)?, args: [0; MAX_ARITY] };
        for (slot, &t) in key.args.iter_mut().zip(terms) {
            *slot = self.object(t)?.0;
        }
        Ok(key)
    }

    /// The node `id`, which must come before its parent (the parser pushes children first), so that
    /// every walk ends whatever the arena holds.
    fn node(&self, id: ExprId, parent: Option<ExprId>, depth: usize) -> Result<Expr, Fail> {
        if depth > MAX_EXPR_DEPTH || parent.is_some_and(|p| id.0 >= p.0) {
            return Err(Fail::Corrupt);
        }
        self.exprs.get(usize::from(id.0)).copied().ok_or(Fail::Corrupt)
    }

    fn eval(&self, state: &State, id: ExprId, parent: Option<ExprId>, depth: usize) -> Result<Fixed, Fail> {
        Ok(match self.node(id, parent, depth)? {
            Expr::Number(x) => x,
            Expr::Fluent(fl) => state.value(&self.key(fl.function.0, fl.args)?)?,
            Expr::Duration => self.duration.ok_or(Fail::Corrupt)?,
            Expr::TotalTime => self.total_time.ok_or(Fail::Corrupt)?,
            Expr::IsViolated(p) => {
                let violated = self.violated.and_then(|v| v.get(usize::from(p.0)).copied()).ok_or(Fail::Corrupt)?;
                if violated { Fixed::ONE } else { Fixed::ZERO }
            }
            Expr::Negate(e) => self.eval(state, e, Some(id), depth + 1)?.checked_neg()?,
            Expr::Binary { op, lhs, rhs } => {
                let a = self.eval(state, lhs, Some(id), depth + 1)?;
                let b = self.eval(state, rhs, Some(id), depth + 1)?;
                match op {
                    BinaryOp::Add => a.checked_add(b)?,
                    BinaryOp::Sub => a.checked_sub(b)?,
                    BinaryOp::Mul => a.checked_mul(b)?,
                    BinaryOp::Div => a.checked_div(b)?,
                }
            }
        })
    }

    fn holds(&self, state: &State, literal: Literal) -> Result<bool, Fail> {
        Ok(match literal {
            Literal::Atom { atom, positive } => state.holds_atom(&self.key(atom.predicate.0, atom.args)?) == positive,
            Literal::Equal { lhs, rhs, positive } => (self.object(lhs)? == self.object(rhs)?) == positive,
            Literal::Compare { op, lhs, rhs } => {
                let (a, b) = (self.eval(state, lhs, None, 0)?, self.eval(state, rhs, None, 0)?);
                match op {
                    Comparison::Less => a < b,
                    Comparison::LessEq => a <= b,
                    Comparison::Equal => a == b,
                    Comparison::GreaterEq => a >= b,
                    Comparison::Greater => a > b,
                }
            }
        })
    }

    /// Calls `f` with each ground fluent expression `id` reads, until `f` returns true (then true).
    fn fluents(
        &self,
        id: ExprId,
        parent: Option<ExprId>,
        depth: usize,
        f: &mut dyn FnMut(Key) -> bool,
    ) -> Result<bool, Fail> {
        match self.node(id, parent, depth)? {
            Expr::Fluent(fl) => Ok(f(self.key(fl.function.0, fl.args)?)),
            Expr::Negate(e) => self.fluents(e, Some(id), depth + 1, f),
            Expr::Binary { lhs, rhs, .. } => {
                Ok(self.fluents(lhs, Some(id), depth + 1, f)? || self.fluents(rhs, Some(id), depth + 1, f)?)
            }
            Expr::Number(_) | Expr::Duration | Expr::TotalTime | Expr::IsViolated(_) => Ok(false),
        }
    }

    /// Calls `f` with what `literal` reads, until `f` returns true (then true).
    fn reads(&self, literal: Literal, f: &mut dyn FnMut(Item) -> bool) -> Result<bool, Fail> {
        match literal {
            Literal::Atom { atom, .. } => Ok(f(Item { usage: Use::Read, key: self.key(atom.predicate.0, atom.args)? })),
            Literal::Equal { .. } => Ok(false),
            Literal::Compare { lhs, rhs, .. } => {
                let mut g = |key| f(Item { usage: Use::ReadValue, key });
                Ok(self.fluents(lhs, None, 0, &mut g)? || self.fluents(rhs, None, 0, &mut g)?)
            }
        }
    }
}

/// The inputs of one validation.
#[derive(Clone, Copy)]
struct Cx<'a> {
    domain: &'a Domain<'a>,
    problem: &'a Problem<'a>,
    plan: &'a Plan,
    /// Goal conjuncts due by a time: (index in `problem.goals`, time).
    deadlines: &'a [(u16, Time)],
}

/// Per deadline of [`Cx::deadlines`]: the goal was false in a state at or after its time.
type Late = [bool; MAX_DEADLINES];

/// Goals with a deadline a validation checks.
pub const MAX_DEADLINES: usize = crate::limits::MAX_BATCH_GOALS;

impl<'a> Cx<'a> {
    fn step(&self, s: u16) -> Result<(&'a Step, &'a Action), Invalid> {
        let step = self.plan.steps.get(usize::from(s)).ok_or(Invalid::Corrupt)?;
        let action = self.domain.actions.get(usize::from(step.action)).ok_or(Invalid::BadStep { step: s })?;
        Ok((step, action))
    }

    fn step_scope(&self, step: &'a Step) -> Scope<'a> {
        Scope {
            exprs: &self.domain.exprs,
            terms: &self.domain.terms,
            args: &step.args,
            duration: Some(step.duration.seconds()),
            total_time: None,
            violated: None,
        }
    }

    fn problem_scope(&self) -> Scope<'a> {
        Scope {
            exprs: &self.problem.exprs,
            terms: &self.problem.terms,
            args: &[],
            duration: None,
            total_time: None,
            violated: None,
        }
    }

    /// The conditions of a step's happening, with their indices in `domain.conditions`.
    fn conditions_at(&self, action: &'a Action, timing: Timing) -> impl Iterator<Item = (u16, Condition)> + 'a {
        let start = action.conditions.start;
        action
            .conditions
            .of(&self.domain.conditions)
            .iter()
            .enumerate()
            .filter(move |(_, c)| c.timing == timing)
            .map(move |(i, c)| (start.saturating_add(u16::try_from(i).unwrap_or(u16::MAX)), *c))
    }

    fn effects_at(&self, action: &'a Action, timing: Timing) -> impl Iterator<Item = Effect> + 'a {
        action.effects.of(&self.domain.effects).iter().filter(move |e| e.timing == timing).copied()
    }

    /// Steps must name an action with arguments of the right number and types, at a time not before 0.
    fn check_steps(&self) -> Result<(), Invalid> {
        let objects = self.problem.object_count();
        for (s, step) in self.plan.steps.iter().enumerate() {
            let index = u16::try_from(s).map_err(|_| Invalid::Capacity(Limit::PlanSteps))?;
            let bad = Invalid::BadStep { step: index };
            let action = self.domain.actions.get(usize::from(step.action)).ok_or(bad.clone())?;
            let params = action.params.of(&self.domain.params);
            let typed = params.len() == step.args.len()
                && params.iter().zip(&step.args).all(|(p, &o)| {
                    usize::from(o.0) < objects && self.domain.is_subtype(self.problem.object_type(self.domain, o), p.ty)
                });
            if !typed || step.start < Time::ZERO || (action.durative && step.duration.0 < 0) {
                return Err(bad);
            }
        }
        Ok(())
    }

    /// Calls `f` with each use `h` makes of an atom or fluent, until `f` returns true (then true).
    fn uses(&self, h: Happening, f: &mut dyn FnMut(Item) -> bool) -> Result<bool, Fail> {
        let (s, timing) = match h {
            Happening::Timed(t) => {
                let til = self.problem.timed.get(usize::from(t)).ok_or(Fail::Corrupt)?;
                let key = self.problem_scope().key(til.atom.predicate.0, til.atom.args)?;
                return Ok(f(Item { usage: if til.positive { Use::Add } else { Use::Delete }, key }));
            }
            Happening::Start(s) | Happening::Step(s) => (s, Timing::AtStart),
            Happening::End(s) => (s, Timing::AtEnd),
        };
        let (step, action) = self.step(s).map_err(|_| Fail::Corrupt)?;
        let scope = self.step_scope(step);
        for (_, c) in self.conditions_at(action, timing) {
            if scope.reads(c.literal, f)? {
                return Ok(true);
            }
        }
        if matches!(h, Happening::Start(_)) {
            for bound in &action.duration {
                if scope.fluents(bound.value, None, 0, &mut |key| f(Item { usage: Use::ReadValue, key }))? {
                    return Ok(true);
                }
            }
        }
        for e in self.effects_at(action, timing) {
            let hit = match e.kind {
                EffectKind::Add(a) => f(Item { usage: Use::Add, key: scope.key(a.predicate.0, a.args)? }),
                EffectKind::Delete(a) => f(Item { usage: Use::Delete, key: scope.key(a.predicate.0, a.args)? }),
                EffectKind::Update { op, fluent, value } => {
                    let additive = matches!(op, UpdateOp::Increase | UpdateOp::Decrease);
                    let key = scope.key(fluent.function.0, fluent.args)?;
                    f(Item { usage: Use::Write { additive }, key })
                        || scope.fluents(value, None, 0, &mut |key| f(Item { usage: Use::ReadValue, key }))?
                }
            };
            if hit {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Whether two happenings interfere.
    fn interfere(&self, a: Happening, b: Happening) -> Result<bool, Invalid> {
        let mut failure = None;
        let hit = self
            .uses(a, &mut |x| match self.uses(b, &mut |y| conflict(x, y)) {
                Ok(hit) => hit,
                Err(e) => {
                    failure = Some(e);
                    true
                }
            })
            .map_err(|e| e.at(Some(b)))?;
        match failure {
            Some(e) => Err(e.at(Some(b))),
            None => Ok(hit),
        }
    }

    /// Whether happening `h` changes something `literal` (read in `scope`) reads.
    fn touches(&self, h: Happening, scope: &Scope<'_>, literal: Literal) -> bool {
        let mut failed = false;
        let hit = self.uses(h, &mut |w| {
            matches!(w.usage, Use::Add | Use::Delete | Use::Write { .. })
                && scope.reads(literal, &mut |r| conflict(w, r)).unwrap_or_else(|_| {
                    failed = true;
                    false
                })
        });
        hit.unwrap_or(false) && !failed
    }
}

impl Validator {
    pub const fn new() -> Self {
        Validator {
            state: State {
                atoms: Interner::new(),
                truth: [false; MAX_STATE_ATOMS],
                fluents: Interner::new(),
                values: [Fixed::ZERO; MAX_STATE_FLUENTS],
                defined: [false; MAX_STATE_FLUENTS],
            },
            happenings: Vec::new(),
            status: [IDLE; MAX_PLAN_STEPS],
            pending: Vec::new(),
        }
    }

    fn time(&self, i: usize) -> Time {
        self.happenings.get(i).map_or(Time::MAX, |e| e.time)
    }

    fn happening(&self, i: usize) -> Result<Happening, Invalid> {
        self.happenings.get(i).map(|e| e.happening).ok_or(Invalid::Corrupt)
    }

    /// The initial state of `problem`.
    fn load(&mut self, cx: &Cx<'_>) -> Result<(), Invalid> {
        self.state.atoms.clear();
        self.state.fluents.clear();
        let scope = cx.problem_scope();
        for a in &cx.problem.init {
            let key = scope.key(a.predicate.0, a.args).map_err(|f| f.at(None))?;
            self.state.set_atom(key, true)?;
        }
        for v in &cx.problem.values {
            let key = scope.key(v.fluent.function.0, v.fluent.args).map_err(|f| f.at(None))?;
            let slot = self.state.fluent_slot(key)?;
            self.state.set_value(slot, v.value)?;
        }
        Ok(())
    }

    /// Every happening of the plan and the problem's timed literals, in time order.
    fn schedule(&mut self, cx: &Cx<'_>) -> Result<(), Invalid> {
        self.happenings.clear();
        self.pending.clear();
        let full = Invalid::Capacity(Limit::PlanSteps);
        for (s, step) in cx.plan.steps.iter().enumerate() {
            let index = u16::try_from(s).map_err(|_| full.clone())?;
            if let Some(status) = self.status.get_mut(s) {
                *status = IDLE;
            }
            let durative = cx.domain.actions.get(usize::from(step.action)).is_some_and(|a| a.durative);
            let mut push = |time, happening| self.happenings.push(Entry { time, happening }).map_err(|_| full.clone());
            if durative {
                push(step.start, Happening::Start(index))?;
                push(step.end(), Happening::End(index))?;
            } else {
                push(step.start, Happening::Step(index))?;
            }
        }
        if !cx.plan.steps.is_empty() {
            for (t, til) in cx.problem.timed.iter().enumerate() {
                let index = u16::try_from(t).map_err(|_| Invalid::Capacity(Limit::TimedLiterals))?;
                let entry = Entry { time: til.at, happening: Happening::Timed(index) };
                self.happenings.push(entry).map_err(|_| Invalid::Capacity(Limit::TimedLiterals))?;
            }
        }
        self.happenings.sort_unstable_by_key(Entry::order);
        Ok(())
    }

    /// Runs the happenings group by group (one group per distinct time).
    fn run(&mut self, cx: &Cx<'_>) -> Result<Late, Invalid> {
        let n = self.happenings.len();
        let mut late = [false; MAX_DEADLINES];
        let mut lo = 0;
        let mut previous: Option<(usize, usize)> = None;
        // Each pass consumes at least one happening.
        for _ in 0..n {
            if lo >= n {
                break;
            }
            let time = self.time(lo);
            let mut hi = lo + 1;
            while hi < n && self.time(hi) == time {
                hi += 1;
            }
            if let Some((plo, phi)) = previous {
                self.invariants(cx, plo, phi)?;
            }
            // The state before a group after a deadline is one from the deadline on: its goal must hold.
            for (&(goal, due), late) in cx.deadlines.iter().zip(late.iter_mut()) {
                let g = cx.problem.goals.get(usize::from(goal)).ok_or(Invalid::Corrupt)?;
                if time > due && !cx.problem_scope().holds(&self.state, g.literal).map_err(|f| f.at(None))? {
                    *late = true;
                }
            }
            for i in lo..hi {
                self.conditions(cx, self.happening(i)?)?;
            }
            for j in lo..hi {
                self.mutexes(cx, j)?;
            }
            for i in lo..hi {
                self.apply(cx, self.happening(i)?)?;
            }
            for i in lo..hi {
                if let Happening::Start(s) = self.happening(i)?
                    && let Some(status) = self.status.get_mut(usize::from(s))
                {
                    *status = RUNNING;
                }
            }
            for i in lo..hi {
                if let Happening::End(s) = self.happening(i)?
                    && let Some(status) = self.status.get_mut(usize::from(s))
                {
                    *status = ENDED;
                }
            }
            previous = Some((lo, hi));
            lo = hi;
        }
        Ok(late)
    }

    /// The over-all conditions of every running step, in the state the group `[lo, hi)` left.
    fn invariants(&self, cx: &Cx<'_>, lo: usize, hi: usize) -> Result<(), Invalid> {
        let first = self.happening(lo)?;
        for (s, &status) in self.status.iter().enumerate().take(cx.plan.steps.len()) {
            if status != RUNNING {
                continue;
            }
            let index = u16::try_from(s).map_err(|_| Invalid::Corrupt)?;
            let (step, action) = cx.step(index)?;
            let scope = cx.step_scope(step);
            for (condition, c) in cx.conditions_at(action, Timing::OverAll) {
                if scope.holds(&self.state, c.literal).map_err(|f| f.at(Some(first)))? {
                    continue;
                }
                let mut by = first;
                for i in lo..hi {
                    let h = self.happening(i)?;
                    if cx.touches(h, &scope, c.literal) {
                        by = h;
                        break;
                    }
                }
                return Err(Invalid::Invariant { step: index, condition, by });
            }
        }
        Ok(())
    }

    /// The duration constraint and the conditions of `h`, in the state before its group.
    fn conditions(&self, cx: &Cx<'_>, h: Happening) -> Result<(), Invalid> {
        let (s, timing) = match h {
            Happening::Timed(_) => return Ok(()),
            Happening::Start(s) | Happening::Step(s) => (s, Timing::AtStart),
            Happening::End(s) => (s, Timing::AtEnd),
        };
        let (step, action) = cx.step(s)?;
        let scope = cx.step_scope(step);
        if let Happening::Start(_) = h {
            let d = step.duration.seconds();
            for (b, bound) in action.duration.iter().enumerate() {
                let e = scope.eval(&self.state, bound.value, None, 0).map_err(|f| f.at(Some(h)))?;
                let low = e.checked_sub(HALF_EPSILON).map_err(|error| Invalid::Arithmetic { at: Some(h), error })?;
                let high = e.checked_add(HALF_EPSILON).map_err(|error| Invalid::Arithmetic { at: Some(h), error })?;
                let ok = match bound.op {
                    Comparison::Equal => low <= d && d <= high,
                    Comparison::LessEq | Comparison::Less => d <= high,
                    Comparison::GreaterEq | Comparison::Greater => d >= low,
                };
                if !ok {
                    return Err(Invalid::Duration { step: s, bound: u8::try_from(b).unwrap_or(u8::MAX), expected: e });
                }
            }
        }
        for (condition, c) in cx.conditions_at(action, timing) {
            if !scope.holds(&self.state, c.literal).map_err(|f| f.at(Some(h)))? {
                return Err(Invalid::Condition { at: h, condition });
            }
        }
        Ok(())
    }

    /// Happening `j` against every earlier one less than EPSILON before it.
    fn mutexes(&self, cx: &Cx<'_>, j: usize) -> Result<(), Invalid> {
        let second = self.happening(j)?;
        let t = self.time(j);
        for i in (0..j).rev() {
            if t.since(self.time(i)) >= EPSILON {
                break;
            }
            let first = self.happening(i)?;
            if cx.interfere(first, second)? {
                return Err(match (first, second) {
                    (Happening::Timed(literal), with) | (with, Happening::Timed(literal)) => {
                        Invalid::TimedLiteral { literal, with }
                    }
                    _ => Invalid::Mutex { first, second },
                });
            }
        }
        Ok(())
    }

    /// The effects of `h`: numeric values first (in the state before `h`), then deletes, adds, updates.
    fn apply(&mut self, cx: &Cx<'_>, h: Happening) -> Result<(), Invalid> {
        let (s, timing) = match h {
            Happening::Timed(t) => {
                let til = cx.problem.timed.get(usize::from(t)).ok_or(Invalid::Corrupt)?;
                let key = cx.problem_scope().key(til.atom.predicate.0, til.atom.args).map_err(|f| f.at(Some(h)))?;
                return self.state.set_atom(key, til.positive);
            }
            Happening::Start(s) | Happening::Step(s) => (s, Timing::AtStart),
            Happening::End(s) => (s, Timing::AtEnd),
        };
        let (step, action) = cx.step(s)?;
        let scope = cx.step_scope(step);
        let fail = |f: Fail| f.at(Some(h));
        self.pending.clear();
        for e in cx.effects_at(action, timing) {
            if let EffectKind::Update { op, fluent, value } = e.kind {
                let key = scope.key(fluent.function.0, fluent.args).map_err(fail)?;
                if op != UpdateOp::Assign {
                    self.state.value(&key).map_err(fail)?;
                }
                let value = scope.eval(&self.state, value, None, 0).map_err(fail)?;
                let slot = u16::try_from(self.state.fluent_slot(key)?).map_err(|_| Invalid::Corrupt)?;
                self.pending.push(Pending { slot, op, value }).map_err(|_| Invalid::Capacity(Limit::Effects))?;
            }
        }
        for e in cx.effects_at(action, timing) {
            if let EffectKind::Delete(a) = e.kind {
                self.state.set_atom(scope.key(a.predicate.0, a.args).map_err(fail)?, false)?;
            }
        }
        for e in cx.effects_at(action, timing) {
            if let EffectKind::Add(a) = e.kind {
                self.state.set_atom(scope.key(a.predicate.0, a.args).map_err(fail)?, true)?;
            }
        }
        for i in 0..self.pending.len() {
            let Some(&Pending { slot, op, value }) = self.pending.get(i) else { break };
            let slot = usize::from(slot);
            let current = || -> Result<Fixed, Invalid> {
                let key = self.state.fluents.keys.get(slot).ok_or(Invalid::Corrupt)?;
                self.state.value(key).map_err(fail)
            };
            let arithmetic = |error| Invalid::Arithmetic { at: Some(h), error };
            let new = match op {
                UpdateOp::Assign => value,
                UpdateOp::Increase => current()?.checked_add(value).map_err(arithmetic)?,
                UpdateOp::Decrease => current()?.checked_sub(value).map_err(arithmetic)?,
                UpdateOp::ScaleUp => current()?.checked_mul(value).map_err(arithmetic)?,
                UpdateOp::ScaleDown => current()?.checked_div(value).map_err(arithmetic)?,
            };
            self.state.set_value(slot, new)?;
        }
        Ok(())
    }

    /// Goals, preferences and the metric in the final state.
    fn finish(&self, cx: &Cx<'_>, makespan: Time, late: &Late) -> Result<Report, Invalid> {
        let scope = cx.problem_scope();
        let mut violated = [false; MAX_PREFERENCES];
        for (i, g) in cx.problem.goals.iter().enumerate() {
            let overdue = cx.deadlines.iter().zip(late).any(|(&(goal, _), &late)| late && usize::from(goal) == i);
            if !overdue && scope.holds(&self.state, g.literal).map_err(|f| f.at(None))? {
                continue;
            }
            match g.preference {
                None => return Err(Invalid::Goal { goal: u16::try_from(i).map_err(|_| Invalid::Corrupt)? }),
                Some(p) => {
                    if let Some(v) = violated.get_mut(usize::from(p.0)) {
                        *v = true;
                    }
                }
            }
        }
        let prefs = cx.problem.preferences.len().min(MAX_PREFERENCES);
        let flags = violated.get(..prefs).unwrap_or(&[]);
        let metric = match cx.problem.metric {
            Some(m) => {
                let scope = Scope { total_time: Some(makespan.seconds()), violated: Some(flags), ..scope };
                Some(scope.eval(&self.state, m.expr, None, 0).map_err(|f| f.at(None))?)
            }
            None => None,
        };
        let violated = flags
            .iter()
            .enumerate()
            .filter(|(_, v)| **v)
            .filter_map(|(p, _)| u8::try_from(p).ok().map(PreferenceId))
            .collect();
        Ok(Report { makespan, metric, violated })
    }
}

/// Validates `plan` for `problem` (parsed against `domain`), using `scratch` as working memory.
///
/// # Errors
/// [`Invalid`]: the first reason the plan fails, in time order (within a group: over-all conditions,
/// then durations and conditions, then interference, then effects), then the goals.
pub fn validate(
    domain: &Domain<'_>,
    problem: &Problem<'_>,
    plan: &Plan,
    scratch: &mut Validator,
) -> Result<Report, Invalid> {
    validate_by(domain, problem, plan, &[], scratch)
}

/// [`validate`], with goals due by a time (the Planning Reactor's goal deadlines, which PDDL problems do
/// not carry): each of `deadlines` names a conjunct of `problem.goals` by its index and its time, and that
/// goal counts as false unless it holds in every state from that time on (it last became true by then): a
/// hard goal makes the plan invalid, a preference is violated.
///
/// # Errors
/// As [`validate`]; [`Invalid::Capacity`] for more than [`MAX_DEADLINES`] deadlines.
pub fn validate_by(
    domain: &Domain<'_>,
    problem: &Problem<'_>,
    plan: &Plan,
    deadlines: &[(u16, Time)],
    scratch: &mut Validator,
) -> Result<Report, Invalid> {
    if deadlines.len() > MAX_DEADLINES {
        return Err(Invalid::Capacity(Limit::BatchGoals));
    }
    let cx = Cx { domain, problem, plan, deadlines };
    cx.check_steps()?;
    scratch.load(&cx)?;
    scratch.schedule(&cx)?;
    let late = scratch.run(&cx)?;
    let makespan = plan
        .steps
        .iter()
        .map(|s| if domain.actions.get(usize::from(s.action)).is_some_and(|a| a.durative) { s.end() } else { s.start })
        .max()
        .unwrap_or(Time::ZERO);
    scratch.finish(&cx, makespan, &late)
}

// ----- display -----

/// Names a happening: `the start of step 3 (name args) [d] at t`.
struct HappeningText<'a, 's> {
    h: Happening,
    domain: &'a Domain<'s>,
    problem: &'a Problem<'s>,
    plan: &'a Plan,
}

impl fmt::Display for HappeningText<'_, '_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (d, p) = (self.domain, self.problem);
        let time = self.h.time(self.plan, p);
        match self.h {
            Happening::Start(s) => {
                write!(f, "the start of {}", StepText { s, domain: d, problem: p, plan: self.plan })?
            }
            Happening::End(s) => write!(f, "the end of {}", StepText { s, domain: d, problem: p, plan: self.plan })?,
            Happening::Step(s) => write!(f, "{}", StepText { s, domain: d, problem: p, plan: self.plan })?,
            Happening::Timed(t) => {
                f.write_str("timed literal ")?;
                if let Some(til) = p.timed.get(usize::from(t)) {
                    let g = Ground::problem(d, p);
                    g.literal(f, Literal::Atom { atom: til.atom, positive: til.positive })?;
                }
            }
        }
        write!(f, " at {}", Seconds(time.0))
    }
}

/// `step 3 (name args) [d]`, as the plan gives it.
struct StepText<'a, 's> {
    s: u16,
    domain: &'a Domain<'s>,
    problem: &'a Problem<'s>,
    plan: &'a Plan,
}

impl fmt::Display for StepText<'_, '_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "step {}", self.s)?;
        let Some(step) = self.plan.steps.get(usize::from(self.s)) else { return Ok(()) };
        write!(f, " \"{}: (", Seconds(step.start.0))?;
        f.write_str(self.domain.actions.name(usize::from(step.action)).unwrap_or("?"))?;
        for &o in &step.args {
            write!(f, " {}", self.problem.object_name(self.domain, o))?;
        }
        f.write_str(")")?;
        if self.domain.actions.get(usize::from(step.action)).is_some_and(|a| a.durative) {
            write!(f, " [{}]", Seconds(step.duration.0))?;
        }
        f.write_str("\"")
    }
}

/// Prints literals and expressions with parameters replaced by a step's arguments.
struct Ground<'a, 's> {
    domain: &'a Domain<'s>,
    problem: &'a Problem<'s>,
    terms: &'a [Term],
    exprs: &'a [Expr],
    args: &'a [ObjectId],
}

impl<'a, 's> Ground<'a, 's> {
    fn problem(domain: &'a Domain<'s>, problem: &'a Problem<'s>) -> Self {
        Ground { domain, problem, terms: &problem.terms, exprs: &problem.exprs, args: &[] }
    }

    fn step(domain: &'a Domain<'s>, problem: &'a Problem<'s>, args: &'a [ObjectId]) -> Self {
        Ground { domain, problem, terms: &domain.terms, exprs: &domain.exprs, args }
    }

    fn term(&self, f: &mut fmt::Formatter<'_>, t: Term) -> fmt::Result {
        let id = match t.kind() {
            TermKind::Object(id) => Some(id),
            TermKind::Param(i) => self.args.get(usize::from(i)).copied(),
        };
        f.write_str(id.map_or("?", |id| self.problem.object_name(self.domain, id)))
    }

    fn application(&self, f: &mut fmt::Formatter<'_>, head: &str, args: Span) -> fmt::Result {
        write!(f, "({head}")?;
        for &t in args.of(self.terms) {
            f.write_str(" ")?;
            self.term(f, t)?;
        }
        f.write_str(")")
    }

    fn literal(&self, f: &mut fmt::Formatter<'_>, literal: Literal) -> fmt::Result {
        match literal {
            Literal::Atom { atom, positive } => {
                if !positive {
                    f.write_str("(not ")?;
                }
                self.application(f, self.domain.predicate_name(atom.predicate), atom.args)?;
                if !positive { f.write_str(")") } else { Ok(()) }
            }
            Literal::Equal { lhs, rhs, positive } => {
                f.write_str(if positive { "(= " } else { "(not (= " })?;
                self.term(f, lhs)?;
                f.write_str(" ")?;
                self.term(f, rhs)?;
                f.write_str(if positive { ")" } else { "))" })
            }
            Literal::Compare { op, lhs, rhs } => {
                write!(f, "({} ", op.symbol())?;
                self.expr(f, lhs, None, 0)?;
                f.write_str(" ")?;
                self.expr(f, rhs, None, 0)?;
                f.write_str(")")
            }
        }
    }

    fn expr(&self, f: &mut fmt::Formatter<'_>, id: ExprId, parent: Option<ExprId>, depth: usize) -> fmt::Result {
        let node = match self.exprs.get(usize::from(id.0)) {
            Some(node) if depth <= MAX_EXPR_DEPTH && parent.is_none_or(|p| id.0 < p.0) => *node,
            _ => return f.write_str("?"),
        };
        match node {
            Expr::Number(x) => write!(f, "{x}"),
            Expr::Fluent(fl) => self.application(f, self.domain.function_name(fl.function), fl.args),
            Expr::Duration => f.write_str("?duration"),
            Expr::TotalTime => f.write_str("(total-time)"),
            Expr::IsViolated(p) => write!(f, "(is-violated {})", self.problem.preference_name(p)),
            Expr::Negate(e) => {
                f.write_str("(- ")?;
                self.expr(f, e, Some(id), depth + 1)?;
                f.write_str(")")
            }
            Expr::Binary { op, lhs, rhs } => {
                write!(f, "({} ", op.symbol())?;
                self.expr(f, lhs, Some(id), depth + 1)?;
                f.write_str(" ")?;
                self.expr(f, rhs, Some(id), depth + 1)?;
                f.write_str(")")
            }
        }
    }
}

/// An [`Invalid`] explained with the names of the domain, the problem and the plan.
pub struct InvalidDisplay<'a, 's> {
    invalid: &'a Invalid,
    domain: &'a Domain<'s>,
    problem: &'a Problem<'s>,
    plan: &'a Plan,
}

impl Invalid {
    /// Explains the failure: which step (with its plan text) or timed literal, when, and why.
    pub fn display<'a, 's>(
        &'a self,
        domain: &'a Domain<'s>,
        problem: &'a Problem<'s>,
        plan: &'a Plan,
    ) -> InvalidDisplay<'a, 's> {
        InvalidDisplay { invalid: self, domain, problem, plan }
    }
}

impl InvalidDisplay<'_, '_> {
    fn happening(&self, h: Happening) -> HappeningText<'_, '_> {
        HappeningText { h, domain: self.domain, problem: self.problem, plan: self.plan }
    }

    fn step(&self, s: u16) -> StepText<'_, '_> {
        StepText { s, domain: self.domain, problem: self.problem, plan: self.plan }
    }

    /// Condition `c` of `domain.conditions`, instantiated with step `s`'s arguments.
    fn condition(&self, f: &mut fmt::Formatter<'_>, s: u16, c: u16) -> fmt::Result {
        let args = self.plan.steps.get(usize::from(s)).map_or(&[][..], |st| &st.args[..]);
        match self.domain.conditions.get(usize::from(c)) {
            Some(cond) => {
                write!(f, "{} condition ", cond.timing.keyword())?;
                Ground::step(self.domain, self.problem, args).literal(f, cond.literal)
            }
            None => f.write_str("condition ?"),
        }
    }

    fn at(&self, f: &mut fmt::Formatter<'_>, at: Option<Happening>) -> fmt::Result {
        match at {
            Some(h) => write!(f, "{}", self.happening(h)),
            None => f.write_str("at the end"),
        }
    }
}

impl fmt::Display for InvalidDisplay<'_, '_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.invalid {
            Invalid::BadStep { step } => {
                write!(f, "{}: unknown action, wrong arguments, or a negative time or duration", self.step(*step))
            }
            Invalid::Condition { at, condition } => {
                write!(f, "{}: ", self.happening(*at))?;
                let s = at.step().unwrap_or(0);
                if let Happening::Step(_) = at {
                    f.write_str("precondition ")?;
                    match self.domain.conditions.get(usize::from(*condition)) {
                        Some(c) => {
                            let args = self.plan.steps.get(usize::from(s)).map_or(&[][..], |st| &st.args[..]);
                            Ground::step(self.domain, self.problem, args).literal(f, c.literal)?;
                        }
                        None => f.write_str("?")?,
                    }
                } else {
                    self.condition(f, s, *condition)?;
                }
                f.write_str(" is false")
            }
            Invalid::Invariant { step, condition, by } => {
                write!(f, "{}: ", self.step(*step))?;
                self.condition(f, *step, *condition)?;
                write!(f, " is false after {}", self.happening(*by))
            }
            Invalid::Duration { step, bound, expected } => {
                let st = self.plan.steps.get(usize::from(*step));
                let op = self
                    .plan
                    .steps
                    .get(usize::from(*step))
                    .and_then(|st| self.domain.actions.get(usize::from(st.action)))
                    .and_then(|a| a.duration.get(usize::from(*bound)))
                    .map_or("?", |b| b.op.symbol());
                write!(
                    f,
                    "{}: duration {} does not satisfy ({op} ?duration {expected}) within {}",
                    self.step(*step),
                    Seconds(st.map_or(0, |st| st.duration.0)),
                    HALF_EPSILON
                )
            }
            Invalid::Mutex { first, second } => write!(
                f,
                "{} and {} interfere, less than {} apart",
                self.happening(*first),
                self.happening(*second),
                EPSILON
            ),
            Invalid::TimedLiteral { literal, with } => write!(
                f,
                "{} and {} interfere, less than {} apart",
                self.happening(Happening::Timed(*literal)),
                self.happening(*with),
                EPSILON
            ),
            Invalid::Arithmetic { at, error } => {
                self.at(f, *at)?;
                write!(f, ": {error}")
            }
            Invalid::Undefined { at, function, args } => {
                self.at(f, *at)?;
                write!(f, ": ({}", self.domain.function_name(*function))?;
                for &o in args {
                    write!(f, " {}", self.problem.object_name(self.domain, o))?;
                }
                f.write_str(") has no value")
            }
            Invalid::Goal { goal } => {
                f.write_str("goal ")?;
                match self.problem.goals.get(usize::from(*goal)) {
                    Some(g) => Ground::problem(self.domain, self.problem).literal(f, g.literal)?,
                    None => f.write_str("?")?,
                }
                f.write_str(" is false at the end")
            }
            Invalid::Capacity(limit) => write!(f, "capacity exceeded: {limit}"),
            Invalid::Corrupt => f.write_str("the parsed domain or problem breaks an invariant of the parser"),
        }
    }
}
