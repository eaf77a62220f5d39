//! The grounded task: what search, heuristics and the agent work on.
//!
//! Everything is ground and dense: facts and numeric variables are small integer ids, static facts and
//! static fluents are folded away (a `(pathplanner_time ?from ?to)` duration is a constant per action),
//! and every numeric expression is linear over the numeric variables and `?duration`.

use crate::hash::{HashIndex, hash_head, hash_words};
use crate::limits::*;
use crate::num::Fixed;
use crate::pddl::ast::{FunctionId, ObjectId, PredicateId, Span};
use crate::time::Time;
use heapless::Vec;

/// A ground fact (a non-static atom).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct FactId(pub u16);

/// A numeric state variable (a non-static ground fluent).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct VarId(pub u16);

/// A ground action.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct ActionId(pub u16);

/// A linear expression of the task's pool.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct LinearId(pub u16);

/// A fact or its negation, packed in 16 bits.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Lit(u16);

impl Lit {
    const NEGATIVE: u16 = 0x8000;

    pub const fn new(fact: FactId, positive: bool) -> Lit {
        Lit(if positive { fact.0 } else { fact.0 | Self::NEGATIVE })
    }

    pub const fn fact(self) -> FactId {
        FactId(self.0 & !Self::NEGATIVE)
    }

    pub const fn positive(self) -> bool {
        self.0 & Self::NEGATIVE == 0
    }
}

/// A set of facts, one bit each.
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub struct FactSet {
    words: [u32; FACT_WORDS],
}

const FACT_WORDS: usize = MAX_FACTS.div_ceil(32);

impl Default for FactSet {
    fn default() -> Self {
        Self::new()
    }
}

impl FactSet {
    pub const fn new() -> Self {
        FactSet { words: [0; FACT_WORDS] }
    }

    pub fn contains(&self, f: FactId) -> bool {
        self.words.get(usize::from(f.0) / 32).is_some_and(|w| w & (1 << (f.0 % 32)) != 0)
    }

    pub fn set(&mut self, f: FactId, value: bool) {
        if let Some(w) = self.words.get_mut(usize::from(f.0) / 32) {
            if value {
                *w |= 1 << (f.0 % 32);
            } else {
                *w &= !(1 << (f.0 % 32));
            }
        }
    }

    /// Whether `lit` holds in this set.
    pub fn holds(&self, lit: Lit) -> bool {
        self.contains(lit.fact()) == lit.positive()
    }

    pub fn words(&self) -> &[u32] {
        &self.words
    }

    pub fn clear(&mut self) {
        self.words = [0; FACT_WORDS];
    }
}

/// `(constant + per_duration * ?duration + sum(coef * var)) / divisor`; the divisor is positive.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Linear {
    pub constant: Fixed,
    pub per_duration: Fixed,
    /// `(VarId, coefficient)` pairs in [`Task::terms`].
    pub terms: Span,
    /// Keeps a division by a constant exact until the single rounding in [`Task::eval`].
    pub divisor: Fixed,
}

/// How a [`NumCondition`] compares its expression with zero.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Sign {
    /// `expr >= 0`
    NonNegative,
    /// `expr > 0`
    Positive,
    /// `expr = 0`
    Zero,
}

/// `expr SIGN 0`.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct NumCondition {
    pub expr: LinearId,
    pub sign: Sign,
}

#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum NumOp {
    Assign,
    /// `var += value` (PDDL `decrease` is stored with a negated value).
    Increase,
    /// `var *= value` (PDDL `scale-down` is stored with the reciprocal only when it is constant).
    Scale,
}

/// `var OP value`, the value evaluated in the state just before the happening.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct NumEffect {
    pub var: VarId,
    pub op: NumOp,
    pub value: LinearId,
    /// Whether it can raise its variable ([`RAISES`]) and lower it ([`LOWERS`]), from its operation and
    /// its value's signs ([`Task::push_effect`]): what a relaxation by direction asks of every effect
    /// (in the padding: the effect is 6 bytes either way).
    moves: u8,
}

const RAISES: u8 = 1;
const LOWERS: u8 = 2;

impl NumEffect {
    pub fn raises(&self) -> bool {
        self.moves & RAISES != 0
    }

    pub fn lowers(&self) -> bool {
        self.moves & LOWERS != 0
    }
}

/// The three moments of a durative action where conditions are checked.
pub const AT_START: usize = 0;
pub const OVER_ALL: usize = 1;
pub const AT_END: usize = 2;

#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct GroundAction {
    /// The domain action it instantiates, and its arguments in [`Task::args`].
    pub schema: u8,
    pub args: Span,
    /// Whether it is a `:durative-action` (else it has one happening, and duration 0).
    pub durative: bool,
    /// Lower and upper bound of the duration (equal for `(= ?duration ...)`), evaluated at the start.
    pub duration: [LinearId; 2],
    /// Fact conditions at start, over all, at end, in [`Task::lits`].
    pub pre: [Span; 3],
    /// Numeric conditions at start, over all, at end, in [`Task::conditions`].
    pub num_pre: [Span; 3],
    /// Facts added at start and at end, in [`Task::lits`] (all positive).
    pub add: [Span; 2],
    /// Facts deleted at start and at end, in [`Task::lits`] (all positive).
    pub del: [Span; 2],
    /// Numeric effects at start and at end, in [`Task::effects`].
    pub num_eff: [Span; 2],
}

/// A timed initial literal on a fact.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct TimedFact {
    pub at: Time,
    pub lit: Lit,
}

/// A ground atom or fluent: its predicate or function and arguments in [`Task::args`].
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Ground<H> {
    pub head: H,
    pub args: Span,
}

/// A goal preference, its facts and numeric conditions, and what violating it costs in the metric.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Preference {
    /// The preference's index in the problem.
    pub id: u8,
    pub lits: Span,
    pub conditions: Span,
    pub penalty: Fixed,
    /// False when grounding proved a goal of it unreachable: it is violated by every plan.
    pub reachable: bool,
}

/// The metric, minimised: `constant + per_time * total-time + sum(penalties of violated preferences)`.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Metric {
    pub constant: Fixed,
    pub per_time: Fixed,
}

/// A grounded planning task. Built by [`crate::ground`]; see [`Task::validate`] for its invariants.
#[derive(Clone, PartialEq, Debug)]
pub struct Task {
    pub facts: Vec<Ground<PredicateId>, MAX_FACTS>,
    pub vars: Vec<Ground<FunctionId>, MAX_VARS>,
    pub args: Vec<ObjectId, MAX_GROUND_ARGS>,
    pub init: FactSet,
    /// The initial value of each variable; `None` when the problem leaves it undefined.
    pub init_values: Vec<Option<Fixed>, MAX_VARS>,
    /// Timed initial literals, sorted by time (stable).
    pub timed: Vec<TimedFact, MAX_TIMED_LITERALS>,
    pub actions: Vec<GroundAction, MAX_GROUND_ACTIONS>,
    pub lits: Vec<Lit, MAX_TASK_LITS>,
    pub conditions: Vec<NumCondition, MAX_NUM_CONDITIONS>,
    pub effects: Vec<NumEffect, MAX_NUM_EFFECTS>,
    pub linears: Vec<Linear, MAX_LINEARS>,
    pub terms: Vec<(VarId, Fixed), MAX_LINEAR_TERMS>,
    /// Hard goals: facts in `lits`, numeric conditions in `conditions`.
    pub goal: Span,
    pub goal_conditions: Span,
    pub preferences: Vec<Preference, MAX_PREFERENCES>,
    /// Goal facts due by a time (those of the Planning Reactor's batch with a deadline): a plan achieves
    /// such a goal only if the fact last became true by then (a preference reached later is violated).
    pub deadlines: Vec<(FactId, Time), MAX_BATCH_GOALS>,
    pub metric: Metric,
    fact_index: HashIndex<FACT_SLOTS>,
    var_index: HashIndex<VAR_SLOTS>,
    /// Equal expressions are stored once: most durations and costs are a handful of constants.
    linear_index: HashIndex<LINEAR_SLOTS>,
}

const FACT_SLOTS: usize = (2 * MAX_FACTS).next_power_of_two();
const VAR_SLOTS: usize = (2 * MAX_VARS).next_power_of_two();
const LINEAR_SLOTS: usize = (2 * MAX_LINEARS).next_power_of_two();

/// A broken invariant of a [`Task`].
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[non_exhaustive]
pub enum Invalid {
    /// A span reaches past the end of its pool.
    SpanOutOfRange,
    /// An id refers past the end of its table.
    IdOutOfRange,
    /// An add or delete list holds a negative literal.
    NegativeEffect,
    /// Timed literals are not sorted by time.
    UnsortedTimedLiterals,
    /// A fact or variable is listed twice.
    DuplicateKey,
}

impl Default for Task {
    fn default() -> Self {
        Self::new()
    }
}

impl Task {
    pub const fn new() -> Self {
        Task {
            facts: Vec::new(),
            vars: Vec::new(),
            args: Vec::new(),
            init: FactSet::new(),
            init_values: Vec::new(),
            timed: Vec::new(),
            actions: Vec::new(),
            lits: Vec::new(),
            conditions: Vec::new(),
            effects: Vec::new(),
            linears: Vec::new(),
            terms: Vec::new(),
            goal: Span { start: 0, len: 0 },
            goal_conditions: Span { start: 0, len: 0 },
            preferences: Vec::new(),
            deadlines: Vec::new(),
            metric: Metric { constant: Fixed::ZERO, per_time: Fixed::ZERO },
            fact_index: HashIndex::new(),
            var_index: HashIndex::new(),
            linear_index: HashIndex::new(),
        }
    }

    /// When `fact` is due, if it is a goal with a deadline.
    pub fn deadline(&self, fact: FactId) -> Option<Time> {
        self.deadlines.iter().find(|&&(f, _)| f == fact).map(|&(_, d)| d)
    }

    /// Empties the task in place.
    pub fn clear(&mut self) {
        self.facts.clear();
        self.vars.clear();
        self.args.clear();
        self.init.clear();
        self.init_values.clear();
        self.timed.clear();
        self.actions.clear();
        self.lits.clear();
        self.conditions.clear();
        self.effects.clear();
        self.linears.clear();
        self.terms.clear();
        self.goal = Span::default();
        self.goal_conditions = Span::default();
        self.preferences.clear();
        self.deadlines.clear();
        self.metric = Metric { constant: Fixed::ZERO, per_time: Fixed::ZERO };
        self.fact_index.clear();
        self.var_index.clear();
        self.linear_index.clear();
    }

    /// The fact `(head args...)`, if the task has it.
    pub fn find_fact(&self, head: PredicateId, args: &[ObjectId]) -> Option<FactId> {
        let h = key_hash(u16::from(head.0), args);
        self.fact_index
            .find(h, |id| {
                self.facts.get(usize::from(id)).is_some_and(|f| f.head == head && f.args.of(&self.args) == args)
            })
            .map(FactId)
    }

    /// Adds the effect `var op value`, with the directions it can move `var` in:
    /// both for an assignment or a scaling; for an increase, up if a term of `value` (constant, per
    /// duration or coefficient) is positive, down if one is negative.
    ///
    /// # Errors
    /// [`Limit::NumEffects`] when the effects are full.
    pub fn push_effect(&mut self, var: VarId, op: NumOp, value: LinearId) -> Result<(), Limit> {
        let moves = match (op, self.linear(value)) {
            (NumOp::Increase, Some(l)) => {
                let coefs = l.terms.of(&self.terms).iter().map(|&(_, c)| c);
                let parts = || [l.constant, l.per_duration].into_iter().chain(coefs.clone());
                let up = if parts().any(|c| c > Fixed::ZERO) { RAISES } else { 0 };
                up | if parts().any(|c| c < Fixed::ZERO) { LOWERS } else { 0 }
            }
            _ => RAISES | LOWERS,
        };
        self.effects.push(NumEffect { var, op, value, moves }).map_err(|_| Limit::NumEffects)
    }

    /// The variable `(head args...)`, if the task has it.
    pub fn find_var(&self, head: FunctionId, args: &[ObjectId]) -> Option<VarId> {
        let h = key_hash(u16::from(head.0), args);
        self.var_index
            .find(h, |id| {
                self.vars.get(usize::from(id)).is_some_and(|v| v.head == head && v.args.of(&self.args) == args)
            })
            .map(VarId)
    }

    /// The fact `(head args...)`, added if new.
    ///
    /// # Errors
    /// The [`Limit`] that ran out.
    pub fn intern_fact(&mut self, head: PredicateId, args: &[ObjectId]) -> Result<FactId, Limit> {
        if let Some(f) = self.find_fact(head, args) {
            return Ok(f);
        }
        let id = u16::try_from(self.facts.len()).map_err(|_| Limit::Facts)?;
        let args = self.push_args(args)?;
        self.facts.push(Ground { head, args }).map_err(|_| Limit::Facts)?;
        self.fact_index.insert(key_hash(u16::from(head.0), args.of(&self.args)), id).map_err(|_| Limit::Facts)?;
        Ok(FactId(id))
    }

    /// The variable `(head args...)`, added (undefined) if new.
    ///
    /// # Errors
    /// The [`Limit`] that ran out.
    pub fn intern_var(&mut self, head: FunctionId, args: &[ObjectId]) -> Result<VarId, Limit> {
        if let Some(v) = self.find_var(head, args) {
            return Ok(v);
        }
        let id = u16::try_from(self.vars.len()).map_err(|_| Limit::Vars)?;
        let args = self.push_args(args)?;
        self.vars.push(Ground { head, args }).map_err(|_| Limit::Vars)?;
        self.init_values.push(None).map_err(|_| Limit::Vars)?;
        self.var_index.insert(key_hash(u16::from(head.0), args.of(&self.args)), id).map_err(|_| Limit::Vars)?;
        Ok(VarId(id))
    }

    /// Appends ids to [`Task::args`].
    ///
    /// # Errors
    /// [`Limit::GroundArgs`].
    pub fn push_args(&mut self, args: &[ObjectId]) -> Result<Span, Limit> {
        let start = self.args.len();
        self.args.extend_from_slice(args).map_err(|_| Limit::GroundArgs)?;
        span(start, self.args.len(), Limit::GroundArgs)
    }

    /// The expression `(constant + per_duration * ?duration + sum(terms)) / divisor`, stored once.
    ///
    /// # Errors
    /// The [`Limit`] that ran out.
    pub fn intern_linear(
        &mut self,
        constant: Fixed,
        per_duration: Fixed,
        divisor: Fixed,
        terms: &[(VarId, Fixed)],
    ) -> Result<LinearId, Limit> {
        let words = [constant, per_duration, divisor].into_iter().flat_map(|x| x.raw().to_le_bytes().map(u16::from));
        let h = hash_words(words.chain(terms.iter().flat_map(|(v, c)| [v.0, c.raw() as u16])));
        let same = |l: &Linear| {
            l.constant == constant
                && l.per_duration == per_duration
                && l.divisor == divisor
                && l.terms.of(&self.terms) == terms
        };
        if let Some(id) = self.linear_index.find(h, |i| self.linears.get(usize::from(i)).is_some_and(same)) {
            return Ok(LinearId(id));
        }
        let id = u16::try_from(self.linears.len()).map_err(|_| Limit::Linears)?;
        let start = self.terms.len();
        self.terms.extend_from_slice(terms).map_err(|_| Limit::LinearTerms)?;
        let terms = span(start, self.terms.len(), Limit::LinearTerms)?;
        self.linears.push(Linear { constant, per_duration, terms, divisor }).map_err(|_| Limit::Linears)?;
        self.linear_index.insert(h, id).map_err(|_| Limit::Linears)?;
        Ok(LinearId(id))
    }

    pub fn action(&self, a: ActionId) -> Option<&GroundAction> {
        self.actions.get(usize::from(a.0))
    }

    pub fn linear(&self, id: LinearId) -> Option<&Linear> {
        self.linears.get(usize::from(id.0))
    }

    /// `expr` with `?duration = duration`, over variable values `values`; `None` if a variable it reads
    /// is undefined or the arithmetic overflows.
    pub fn eval(&self, id: LinearId, values: &[Option<Fixed>], duration: Fixed) -> Option<Fixed> {
        self.eval_with(id, |v| values.get(usize::from(v.0)).copied().flatten(), duration)
    }

    /// [`Task::eval`] with the value of each variable given by `value`.
    pub fn eval_with(&self, id: LinearId, value: impl Fn(VarId) -> Option<Fixed>, duration: Fixed) -> Option<Fixed> {
        let e = self.linear(id)?;
        // Most expressions are constants or unit sums: skip the wide multiplications then.
        let scaled = |k: Fixed, x: Fixed| if k == Fixed::ONE { Some(x) } else { k.checked_mul(x).ok() };
        let mut acc = e.constant;
        if e.per_duration != Fixed::ZERO {
            acc = acc.checked_add(scaled(e.per_duration, duration)?).ok()?;
        }
        for &(var, coef) in e.terms.of(&self.terms) {
            acc = acc.checked_add(scaled(coef, value(var)?)?).ok()?;
        }
        if e.divisor == Fixed::ONE { Some(acc) } else { acc.checked_div(e.divisor).ok() }
    }

    /// Checks the invariants every consumer of a task relies on:
    /// - every span lies inside its pool and every id inside its table;
    /// - add and delete lists hold positive literals only;
    /// - timed literals are sorted by time;
    /// - no fact or variable is listed twice, and each is found by `find_fact`/`find_var`.
    ///
    /// # Errors
    /// The first broken invariant.
    pub fn validate(&self) -> Result<(), Invalid> {
        let fits = |s: Span, len: usize| usize::from(s.start) + usize::from(s.len) <= len;
        let check = |ok: bool, e: Invalid| if ok { Ok(()) } else { Err(e) };
        for (i, f) in self.facts.iter().enumerate() {
            check(fits(f.args, self.args.len()), Invalid::SpanOutOfRange)?;
            check(self.find_fact(f.head, f.args.of(&self.args)) == Some(FactId(i as u16)), Invalid::DuplicateKey)?;
        }
        for (i, v) in self.vars.iter().enumerate() {
            check(fits(v.args, self.args.len()), Invalid::SpanOutOfRange)?;
            check(self.find_var(v.head, v.args.of(&self.args)) == Some(VarId(i as u16)), Invalid::DuplicateKey)?;
        }
        check(self.init_values.len() == self.vars.len(), Invalid::IdOutOfRange)?;
        let lit_ok = |l: &Lit| usize::from(l.fact().0) < self.facts.len();
        let lits_ok = |s: Span| fits(s, self.lits.len()) && s.of(&self.lits).iter().all(lit_ok);
        let linear_ok = |id: LinearId| usize::from(id.0) < self.linears.len();
        for e in &self.linears {
            check(fits(e.terms, self.terms.len()), Invalid::SpanOutOfRange)?;
            check(
                e.terms.of(&self.terms).iter().all(|(v, _)| usize::from(v.0) < self.vars.len()),
                Invalid::IdOutOfRange,
            )?;
        }
        let conds_ok =
            |s: Span| fits(s, self.conditions.len()) && s.of(&self.conditions).iter().all(|c| linear_ok(c.expr));
        for c in self.conditions.iter() {
            check(linear_ok(c.expr), Invalid::IdOutOfRange)?;
        }
        for e in self.effects.iter() {
            check(linear_ok(e.value) && usize::from(e.var.0) < self.vars.len(), Invalid::IdOutOfRange)?;
        }
        for a in &self.actions {
            check(fits(a.args, self.args.len()), Invalid::SpanOutOfRange)?;
            check(a.duration.iter().all(|&d| linear_ok(d)), Invalid::IdOutOfRange)?;
            check(a.pre.iter().all(|&s| lits_ok(s)), Invalid::SpanOutOfRange)?;
            check(a.num_pre.iter().all(|&s| conds_ok(s)), Invalid::SpanOutOfRange)?;
            check(a.num_eff.iter().all(|&s| fits(s, self.effects.len())), Invalid::SpanOutOfRange)?;
            for s in a.add.iter().chain(a.del.iter()) {
                check(lits_ok(*s), Invalid::SpanOutOfRange)?;
                check(s.of(&self.lits).iter().all(|l| l.positive()), Invalid::NegativeEffect)?;
            }
        }
        check(self.timed.iter().all(|t| lit_ok(&t.lit)), Invalid::IdOutOfRange)?;
        check(
            self.timed.windows(2).all(|w| w.first().map(|t| t.at) <= w.get(1).map(|t| t.at)),
            Invalid::UnsortedTimedLiterals,
        )?;
        check(lits_ok(self.goal) && conds_ok(self.goal_conditions), Invalid::SpanOutOfRange)?;
        for p in &self.preferences {
            check(lits_ok(p.lits) && conds_ok(p.conditions), Invalid::SpanOutOfRange)?;
        }
        for &(f, _) in &self.deadlines {
            check(usize::from(f.0) < self.facts.len(), Invalid::IdOutOfRange)?;
        }
        Ok(())
    }
}

// SAFETY: only integers, `Fixed`/`Span`/id newtypes over integers, `Option<Fixed>` inside vectors,
// enums with a zero variant inside vectors, heapless vectors and hash indexes (empty when zero).
unsafe impl crate::Zeroable for Task {}

fn key_hash(head: u16, args: &[ObjectId]) -> u32 {
    hash_head(head, args.iter().map(|o| o.0))
}

/// A [`Span`] of `start..end`, or `limit` if it does not fit 16 bits.
pub(crate) fn span(start: usize, end: usize, limit: Limit) -> Result<Span, Limit> {
    let start16 = u16::try_from(start).map_err(|_| limit)?;
    let len = u16::try_from(end.saturating_sub(start)).map_err(|_| limit)?;
    Ok(Span { start: start16, len })
}
