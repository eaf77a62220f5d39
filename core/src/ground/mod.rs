//! Grounding: the parsed domain and problem become a [`Task`].
//!
//! 1. Predicates and functions no effect and no timed literal changes are *static*: their atoms are looked
//!    up in `:init` while instantiating and never become facts or variables.
//! 2. Relevance ([`relevance`]): a backward analysis of the lifted domain from the goals keeps only
//!    instances that can matter to them, so a picture at a place and heading no goal names is never
//!    grounded.
//! 3. Relaxed reachability: starting from the initial facts and the timed literals, relevant action
//!    instances whose positive conditions (at-end ones excepted: another action may achieve them while
//!    it runs) are all reachable add their effects, until nothing new is reached. Parameters are bound
//!    one at a time, and each static condition is tested as soon as its parameters are bound, so
//!    `(connected ?from ?to)` prunes the moves of a grid before the rest is looked at; so is relevance,
//!    so a picture of a file no goal names is dropped as soon as the file is bound.
//! 4. The reachable instances become ground actions, with every numeric expression folded into a
//!    [`Linear`](crate::task::Linear) over the variables and `?duration`.

mod linear;
mod relevance;

use crate::hash::{HashIndex, hash_head};
use crate::limits::*;
use crate::num::Fixed;
use crate::pddl::ast::*;
use crate::task::{self, GroundAction, Lit, NumCondition, NumOp, Sign, Task, TimedFact};
use heapless::Vec;
use linear::{Lin, NonLinear};
use relevance::Relevance;

/// Why a task could not be grounded.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[non_exhaustive]
pub enum GroundError {
    /// A capacity of [`crate::limits`] ran out.
    LimitReached(Limit),
    /// An expression of this domain action multiplies or divides by a state variable.
    NonLinear { schema: u8 },
    /// The metric (or a numeric goal) uses something other than `total-time`, `is-violated` and constants.
    UnsupportedMetric,
    /// A ground task broke one of its invariants (a bug, reported rather than trusted).
    Invalid(task::Invalid),
}

impl From<Limit> for GroundError {
    fn from(l: Limit) -> Self {
        GroundError::LimitReached(l)
    }
}

impl core::fmt::Display for GroundError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            GroundError::LimitReached(limit) => match capacity_of(*limit) {
                Some(what) => write!(f, "grounding stopped: the task has more {what} than the profile holds ({limit})"),
                None => write!(f, "grounding stopped: the task does not fit the profile ({limit})"),
            },
            GroundError::NonLinear { schema } => write!(
                f,
                "grounding stopped: an expression of the domain's action number {} (in declaration order) \
                 multiplies or divides by a numeric fluent that actions change; only linear expressions are supported",
                u16::from(*schema) + 1
            ),
            GroundError::UnsupportedMetric => f.write_str(
                "grounding stopped: the metric or a numeric goal uses something other than total-time, \
                 is-violated and numbers, which the planner does not support",
            ),
            GroundError::Invalid(invalid) => {
                let what = match invalid {
                    task::Invalid::SpanOutOfRange => "a span reaches past the end of its pool",
                    task::Invalid::IdOutOfRange => "an id refers past the end of its table",
                    task::Invalid::NegativeEffect => "an add or delete list holds a negative literal",
                    task::Invalid::UnsortedTimedLiterals => "the timed literals are not sorted by time",
                    task::Invalid::DuplicateKey => "a fact or variable is listed twice",
                };
                write!(f, "grounding built an invalid task ({what}): a bug in the grounder")
            }
        }
    }
}

/// What a capacity that grounding fills counts, for its error sentence.
const fn capacity_of(limit: Limit) -> Option<&'static str> {
    Some(match limit {
        Limit::Facts => "ground facts",
        Limit::Vars => "numeric state variables",
        Limit::GroundActions => "ground actions",
        Limit::GroundArgs => "arguments of ground actions",
        Limit::TaskLits => "literals in ground conditions and effects",
        Limit::NumConditions => "numeric conditions",
        Limit::NumEffects => "numeric effects",
        Limit::Linears => "linear expressions",
        Limit::LinearTerms => "terms in linear expressions",
        Limit::InitFacts => "initial facts",
        Limit::InitValues => "initial values",
        Limit::TimedLiterals => "timed literals",
        Limit::Preferences => "preferences",
        Limit::Conditions => "conditions in one action",
        Limit::Arity => "arguments in one fluent",
        _ => return None,
    })
}

const INIT_SLOTS: usize = (2 * MAX_INIT_FACTS).next_power_of_two();
const VALUE_SLOTS: usize = (2 * MAX_INIT_VALUES).next_power_of_two();

/// Grounding's working memory, reusable from one task to the next.
#[derive(Debug)]
pub struct Grounder {
    init_index: HashIndex<INIT_SLOTS>,
    value_index: HashIndex<VALUE_SLOTS>,
    dynamic_predicates: [bool; MAX_PREDICATES],
    dynamic_functions: [bool; MAX_FUNCTIONS],
    /// The objects of each type (its subtypes' included): the candidates of a parameter.
    of_type: [Objects; MAX_TYPES],
    relevance: Relevance,
}

impl Default for Grounder {
    fn default() -> Self {
        Self::new()
    }
}

/// A parameter binding of one action schema.
type Binding = Vec<ObjectId, MAX_ARITY>;

/// A set of a problem's objects (the domain's constants and the problem's), one bit each.
type Objects = [u64; (2 * MAX_OBJECTS).div_ceil(64)];

/// The least member of `set` that is at least `from`.
fn next_member(set: &Objects, from: u16) -> Option<u16> {
    let (first, shift) = (usize::from(from) / 64, u32::from(from) % 64);
    set.iter().enumerate().skip(first).find_map(|(i, &word)| {
        let word = if i == first { word & (u64::MAX << shift) } else { word };
        (word != 0).then(|| (i * 64) as u16 + word.trailing_zeros() as u16)
    })
}

/// What one pass over the instances of the schemas does with each instance.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Pass {
    /// Add the instance's add effects to the reached facts.
    Reach,
    /// Build the ground action.
    Build,
}

/// Grounding of one task: the inputs, the task being built and the grounder's indexes.
struct Cx<'a, 's> {
    domain: &'a Domain<'s>,
    problem: &'a Problem<'s>,
    g: &'a Grounder,
    task: &'a mut Task,
    /// The dynamic atoms a condition of this pass found unreached, as a Bloom filter.
    refused: Refused,
}

/// A set of ground atoms that may answer "maybe" for an atom it lacks, never "no" for one it holds: 256
/// bits, two per atom.
#[derive(Default)]
struct Refused([u64; 4]);

impl Refused {
    fn bits(head: PredicateId, args: &[ObjectId]) -> [usize; 2] {
        let h = atom_hash(head.0, args.iter().copied()) as usize;
        [h % 256, (h >> 8) % 256]
    }

    fn insert(&mut self, head: PredicateId, args: &[ObjectId]) {
        for b in Self::bits(head, args) {
            if let Some(w) = self.0.get_mut(b / 64) {
                *w |= 1 << (b % 64);
            }
        }
    }

    fn may_hold(&self, head: PredicateId, args: &[ObjectId]) -> bool {
        Self::bits(head, args).iter().all(|&b| self.0.get(b / 64).is_some_and(|w| w & (1 << (b % 64)) != 0))
    }
}

impl Grounder {
    pub const fn new() -> Self {
        Grounder {
            init_index: HashIndex::new(),
            value_index: HashIndex::new(),
            dynamic_predicates: [false; MAX_PREDICATES],
            dynamic_functions: [false; MAX_FUNCTIONS],
            of_type: [[0; _]; MAX_TYPES],
            relevance: Relevance::new(),
        }
    }

    /// Grounds `problem` (parsed against `domain`) into `task`, replacing what it held.
    ///
    /// A hard goal that cannot be reached still becomes a fact (that no action adds), so the planner
    /// answers "unsolvable" rather than grounding failing.
    ///
    /// # Errors
    /// [`GroundError`]; `task` is then left empty.
    pub fn ground(&mut self, domain: &Domain<'_>, problem: &Problem<'_>, task: &mut Task) -> Result<(), GroundError> {
        task.clear();
        let result = self.run(domain, problem, task);
        if result.is_err() {
            task.clear();
        }
        result
    }

    fn run(&mut self, domain: &Domain<'_>, problem: &Problem<'_>, task: &mut Task) -> Result<(), GroundError> {
        self.index(domain, problem)?;
        self.relevance.analyse(domain, problem, &self.dynamic_predicates);
        let mut cx = Cx { domain, problem, g: self, task, refused: Refused::default() };
        cx.initial_state()?;
        // Each pass but the last reaches at least one new fact, so the loop ends within MAX_FACTS passes.
        // A pass visits what the one before it visited, and what a condition then refused for an atom
        // reached since: when no atom the pass reached was refused in it, the next pass would reach
        // nothing new, and is not made.
        for _ in 0..=MAX_FACTS {
            let before = cx.task.facts.len();
            cx.refused = Refused::default();
            cx.instantiate(Pass::Reach)?;
            let task = &*cx.task;
            let mut reached = task.facts.iter().skip(before);
            if !reached.any(|f| cx.refused.may_hold(f.head, f.args.of(&task.args))) {
                break;
            }
        }
        cx.instantiate(Pass::Build)?;
        cx.goals()?;
        cx.metric()?;
        cx.task.validate().map_err(GroundError::Invalid)
    }

    /// Which predicates and functions change, the objects of each type, and hash indexes over `:init`.
    fn index(&mut self, domain: &Domain<'_>, problem: &Problem<'_>) -> Result<(), GroundError> {
        self.dynamic_predicates = [false; MAX_PREDICATES];
        self.dynamic_functions = [false; MAX_FUNCTIONS];
        for e in domain.effects.iter() {
            match e.kind {
                EffectKind::Add(a) | EffectKind::Delete(a) => set(&mut self.dynamic_predicates, a.predicate.0),
                EffectKind::Update { fluent, .. } => set(&mut self.dynamic_functions, fluent.function.0),
            }
        }
        for t in problem.timed.iter() {
            set(&mut self.dynamic_predicates, t.atom.predicate.0);
        }
        for (t, set) in self.of_type.iter_mut().enumerate().take(domain.types.len()) {
            *set = [0; _];
            for o in 0..problem.object_count() {
                if domain.is_subtype(problem.object_type(domain, ObjectId(o as u16)), TypeId(t as u8))
                    && let Some(word) = set.get_mut(o / 64)
                {
                    *word |= 1 << (o % 64);
                }
            }
        }
        self.init_index.clear();
        for (i, a) in problem.init.iter().enumerate() {
            let h = atom_hash(a.predicate.0, objects(problem, a.args));
            self.init_index.insert(h, i as u16).map_err(|_| Limit::InitFacts)?;
        }
        self.value_index.clear();
        for (i, v) in problem.values.iter().enumerate() {
            let h = atom_hash(v.fluent.function.0, objects(problem, v.fluent.args));
            self.value_index.insert(h, i as u16).map_err(|_| Limit::InitValues)?;
        }
        Ok(())
    }

    fn is_dynamic_predicate(&self, p: PredicateId) -> bool {
        self.dynamic_predicates.get(usize::from(p.0)).copied().unwrap_or(false)
    }

    fn is_dynamic_function(&self, f: FunctionId) -> bool {
        self.dynamic_functions.get(usize::from(f.0)).copied().unwrap_or(false)
    }

    /// Whether the ground atom is in `:init`.
    fn in_init(&self, problem: &Problem<'_>, p: PredicateId, args: &[ObjectId]) -> bool {
        let h = atom_hash(p.0, args.iter().copied());
        self.init_index
            .find(h, |i| {
                problem
                    .init
                    .get(usize::from(i))
                    .is_some_and(|a| a.predicate == p && objects(problem, a.args).eq(args.iter().copied()))
            })
            .is_some()
    }

    /// The `:init` value of a ground fluent.
    fn init_value(&self, problem: &Problem<'_>, f: FunctionId, args: &[ObjectId]) -> Option<Fixed> {
        let h = atom_hash(f.0, args.iter().copied());
        let i = self.value_index.find(h, |i| {
            problem
                .values
                .get(usize::from(i))
                .is_some_and(|v| v.fluent.function == f && objects(problem, v.fluent.args).eq(args.iter().copied()))
        })?;
        problem.values.get(usize::from(i)).map(|v| v.value)
    }
}

// SAFETY: hash indexes (empty when zero), bool arrays and the relevance analysis (an empty
// pattern list, bool arrays).
unsafe impl crate::Zeroable for Grounder {}

fn set(flags: &mut [bool], index: u8) {
    if let Some(f) = flags.get_mut(usize::from(index)) {
        *f = true;
    }
}

/// `lhs - rhs` in `env`.
fn difference(env: &mut linear::Env<'_, '_, '_>, lhs: ExprId, rhs: ExprId) -> Result<Option<Lin>, NonLinear> {
    let Some(a) = linear::linearize(env, lhs, 0)? else { return Ok(None) };
    let Some(b) = linear::linearize(env, rhs, 0)? else { return Ok(None) };
    a.sub(&b).map(Some)
}

fn atom_hash(head: u8, args: impl Iterator<Item = ObjectId>) -> u32 {
    hash_head(u16::from(head), args.map(|o| o.0))
}

/// The objects of a problem-level atom's arguments (variables cannot occur there).
fn objects<'a>(problem: &'a Problem<'_>, args: Span) -> impl Iterator<Item = ObjectId> + Clone + 'a {
    args.of(&problem.terms).iter().map(|t| match t.kind() {
        TermKind::Object(o) => o,
        TermKind::Param(_) => ObjectId(u16::MAX),
    })
}

/// Ground arguments of a domain-level atom under `binding`; `None` if a parameter is unbound (or, which
/// the parser rules out, the atom has more than `MAX_ARITY` arguments). A loop, not a `collect`: it runs
/// for every condition of every partial binding, and the flight profile kept the collect as a call.
fn bind(domain: &Domain<'_>, args: Span, binding: &[ObjectId]) -> Option<Binding> {
    let mut bound = Binding::new();
    for t in args.of(&domain.terms) {
        let o = match t.kind() {
            TermKind::Object(o) => o,
            TermKind::Param(i) => *binding.get(usize::from(i))?,
        };
        bound.push(o).ok()?;
    }
    Some(bound)
}

impl Cx<'_, '_> {
    fn initial_state(&mut self) -> Result<(), GroundError> {
        let p = self.problem;
        for a in p.init.iter() {
            if self.g.is_dynamic_predicate(a.predicate) {
                let args: Binding = objects(p, a.args).collect();
                let f = self.task.intern_fact(a.predicate, &args)?;
                self.task.init.set(f, true);
            }
        }
        for v in p.values.iter() {
            if self.g.is_dynamic_function(v.fluent.function) {
                let args: Binding = objects(p, v.fluent.args).collect();
                let var = self.task.intern_var(v.fluent.function, &args)?;
                if let Some(slot) = self.task.init_values.get_mut(usize::from(var.0)) {
                    *slot = Some(v.value);
                }
            }
        }
        for t in p.timed.iter() {
            let args: Binding = objects(p, t.atom.args).collect();
            let f = self.task.intern_fact(t.atom.predicate, &args)?;
            self.task
                .timed
                .push(TimedFact { at: t.at, lit: Lit::new(f, t.positive) })
                .map_err(|_| Limit::TimedLiterals)?;
        }
        // Insertion sort keeps equal times in source order; the list is short.
        let timed = &mut self.task.timed;
        for i in 1..timed.len() {
            let mut j = i;
            while j > 0 && timed.get(j - 1).map(|t| t.at) > timed.get(j).map(|t| t.at) {
                timed.swap(j - 1, j);
                j -= 1;
            }
        }
        Ok(())
    }

    /// Enumerates every instance of every schema that passes the static tests and whose positive
    /// conditions are reached, and handles it as `pass` says.
    fn instantiate(&mut self, pass: Pass) -> Result<(), GroundError> {
        let domain = self.domain;
        for (schema, (_, action)) in domain.actions.iter().enumerate() {
            let params = action.params.of(&domain.params);
            let conds = action.conditions.of(&domain.conditions);
            // The level (last parameter) at which each condition can be tested.
            let mut level: Vec<u8, { MAX_CONDITIONS }> = Vec::new();
            let last = params.len().saturating_sub(1) as u8;
            for c in conds {
                let l = self.last_param(c.literal);
                level.push(if l == u8::MAX { l } else { l.min(last) }).map_err(|_| Limit::Conditions)?;
            }
            let mut binding = Binding::new();
            let mut next: [u16; MAX_ARITY] = [0; MAX_ARITY];
            let relevance = &self.g.relevance;
            if !self.passes(action, conds, &level, &binding, None)?
                || !relevance.wants(domain, schema as u8, action, &binding)
            {
                continue;
            }
            if params.is_empty() {
                self.visit(pass, schema as u8, action, &binding)?;
                continue;
            }
            // Iterative backtracking: `binding` holds the bound prefix, `next` the next object to try.
            loop {
                let depth = binding.len();
                let Some(slot) = next.get_mut(depth) else { break };
                let want = params.get(depth).map_or(TypeId::OBJECT, |p| p.ty);
                let candidate = self.g.of_type.get(usize::from(want.0)).and_then(|set| next_member(set, *slot));
                let Some(o) = candidate else {
                    // Exhausted this level: backtrack.
                    if binding.pop().is_none() {
                        break;
                    }
                    continue;
                };
                *slot = o + 1;
                let _ = binding.push(ObjectId(o));
                if !self.passes(action, conds, &level, &binding, Some(depth as u8))?
                    || !relevance.wants(domain, schema as u8, action, &binding)
                {
                    binding.pop();
                    continue;
                }
                if binding.len() == params.len() {
                    self.visit(pass, schema as u8, action, &binding)?;
                    binding.pop();
                } else if let Some(n) = next.get_mut(depth + 1) {
                    *n = 0;
                }
            }
        }
        Ok(())
    }

    /// The index of the last parameter a literal uses (`u8::MAX` for none).
    fn last_param(&self, literal: Literal) -> u8 {
        let d = self.domain;
        let term_level = |t: &Term| match t.kind() {
            TermKind::Param(i) => Some(i),
            TermKind::Object(_) => None,
        };
        let max = match literal {
            Literal::Atom { atom, .. } => atom.args.of(&d.terms).iter().filter_map(term_level).max(),
            Literal::Equal { lhs, rhs, .. } => term_level(&lhs).max(term_level(&rhs)),
            Literal::Compare { lhs, rhs, .. } => linear::last_param(d, lhs).max(linear::last_param(d, rhs)),
        };
        max.unwrap_or(u8::MAX)
    }

    /// Tests the conditions that become testable at `depth` (all parameter-free ones when `None`):
    /// static atoms against `:init`, equalities, static numeric comparisons, and reachability of
    /// positive dynamic atoms not added by the action's own start. Inlined into its two calls, once per
    /// partial binding (as `Pattern::covers`, `Parser::bump`: the call cost the Cortex-M4 7 k instructions
    /// a grounding).
    #[inline(always)]
    fn passes(
        &mut self,
        action: &Action,
        conds: &[Condition],
        level: &[u8],
        binding: &[ObjectId],
        depth: Option<u8>,
    ) -> Result<bool, GroundError> {
        let d = self.domain;
        for (c, &l) in conds.iter().zip(level) {
            let due = match depth {
                None => l == u8::MAX,
                Some(depth) => l == depth,
            };
            if !due {
                continue;
            }
            let ok = match c.literal {
                Literal::Atom { atom, positive } => {
                    let Some(args) = bind(d, atom.args, binding) else { continue };
                    if !self.g.is_dynamic_predicate(atom.predicate) {
                        self.g.in_init(self.problem, atom.predicate, &args) == positive
                    } else if positive {
                        // An at-end condition may be achieved while the action runs (by an action
                        // started inside it), so it does not keep the action from being reached.
                        let reached = c.timing == Timing::AtEnd
                            || self.task.find_fact(atom.predicate, &args).is_some()
                            || (c.timing != Timing::AtStart
                                && self.adds_at_start(action, atom.predicate, &args, binding));
                        if !reached {
                            self.refused.insert(atom.predicate, &args);
                        }
                        reached
                    } else {
                        true
                    }
                }
                Literal::Equal { lhs, rhs, positive } => {
                    let t = |t: Term| match t.kind() {
                        TermKind::Object(o) => Some(o),
                        TermKind::Param(i) => binding.get(usize::from(i)).copied(),
                    };
                    (t(lhs) == t(rhs)) == positive
                }
                Literal::Compare { op, lhs, rhs } => {
                    // `None`: it reads the state, which search checks.
                    self.static_compare(op, lhs, rhs, binding)?.unwrap_or(true)
                }
            };
            if !ok {
                return Ok(false);
            }
        }
        Ok(true)
    }

    fn adds_at_start(&self, action: &Action, p: PredicateId, args: &[ObjectId], binding: &[ObjectId]) -> bool {
        action.effects.of(&self.domain.effects).iter().any(|e| match e.kind {
            EffectKind::Add(a) if e.timing == Timing::AtStart && a.predicate == p => {
                bind(self.domain, a.args, binding).is_some_and(|b| b.as_slice() == args)
            }
            _ => false,
        })
    }

    /// The value of a comparison over static fluents only; `None` if it reads a variable or `?duration`.
    fn static_compare(
        &self,
        op: Comparison,
        lhs: ExprId,
        rhs: ExprId,
        binding: &[ObjectId],
    ) -> Result<Option<bool>, GroundError> {
        let diff = match self.difference(lhs, rhs, binding) {
            Ok(Some(d)) => d,
            Ok(None) => return Ok(Some(false)), // an undefined static fluent: the comparison is false
            Err(NonLinear::Dynamic) => return Ok(None),
            Err(NonLinear::Product) => return Ok(None),
            Err(NonLinear::Limit(l)) => return Err(l.into()),
        };
        if !diff.is_constant() {
            return Ok(None);
        }
        // The divisor is positive: the numerator has the sign of the value.
        let x = diff.constant;
        Ok(Some(match op {
            Comparison::Less => x < Fixed::ZERO,
            Comparison::LessEq => x <= Fixed::ZERO,
            Comparison::Equal => x == Fixed::ZERO,
            Comparison::GreaterEq => x >= Fixed::ZERO,
            Comparison::Greater => x > Fixed::ZERO,
        }))
    }

    /// `lhs - rhs` as a linear expression, without interning variables (a dynamic fluent is
    /// `Err(Dynamic)`). `Ok(None)`: an undefined static fluent.
    fn difference(&self, lhs: ExprId, rhs: ExprId, binding: &[ObjectId]) -> Result<Option<Lin>, NonLinear> {
        let statics = |f: FunctionId, args: &[ObjectId]| self.static_value(f, args);
        let mut env = linear::Env { domain: self.domain, binding, statics: &statics, task: None };
        difference(&mut env, lhs, rhs)
    }

    /// Expression `id` as a linear form, interning the variables it reads. `Ok(None)`: it reads an
    /// undefined static fluent.
    fn expr(&mut self, id: ExprId, binding: &[ObjectId]) -> Result<Option<Lin>, NonLinear> {
        let Cx { domain, problem, g, task, .. } = self;
        let statics = |f: FunctionId, args: &[ObjectId]| {
            if g.is_dynamic_function(f) { None } else { Some(g.init_value(problem, f, args)) }
        };
        let mut env = linear::Env { domain, binding, statics: &statics, task: Some(&mut **task) };
        linear::linearize(&mut env, id, 0)
    }

    /// `lhs - rhs`, interning variables.
    fn difference_interned(
        &mut self,
        lhs: ExprId,
        rhs: ExprId,
        binding: &[ObjectId],
    ) -> Result<Option<Lin>, NonLinear> {
        let Some(a) = self.expr(lhs, binding)? else { return Ok(None) };
        let Some(b) = self.expr(rhs, binding)? else { return Ok(None) };
        a.sub(&b).map(Some)
    }

    /// The value of a static fluent (`None` for a dynamic one or an undefined value).
    fn static_value(&self, f: FunctionId, args: &[ObjectId]) -> Option<Option<Fixed>> {
        if self.g.is_dynamic_function(f) { None } else { Some(self.g.init_value(self.problem, f, args)) }
    }

    /// Handles a relevant instance whose static conditions pass and whose positive conditions are reached.
    fn visit(&mut self, pass: Pass, schema: u8, action: &Action, binding: &[ObjectId]) -> Result<(), GroundError> {
        match pass {
            Pass::Reach => {
                for e in action.effects.of(&self.domain.effects) {
                    if let EffectKind::Add(a) = e.kind
                        && let Some(args) = bind(self.domain, a.args, binding)
                    {
                        self.task.intern_fact(a.predicate, &args)?;
                    }
                }
                Ok(())
            }
            Pass::Build => self.build(schema, action, binding),
        }
    }

    fn build(&mut self, schema: u8, action: &Action, binding: &[ObjectId]) -> Result<(), GroundError> {
        let nonlinear = |e: NonLinear| match e {
            NonLinear::Limit(l) => GroundError::LimitReached(l),
            _ => GroundError::NonLinear { schema },
        };
        let args = self.task.push_args(binding)?;
        let mut ground = GroundAction {
            schema,
            args,
            durative: action.durative,
            duration: [task::LinearId(0); 2],
            pre: [Span::default(); 3],
            num_pre: [Span::default(); 3],
            add: [Span::default(); 2],
            del: [Span::default(); 2],
            num_eff: [Span::default(); 2],
        };
        // Duration bounds: [0, +inf) unless constrained; instantaneous actions take 0.
        let mut lo = Lin::constant(Fixed::ZERO);
        let mut hi = Lin::constant(if action.durative { Fixed::MAX } else { Fixed::ZERO });
        for b in action.duration.iter() {
            let value = self.expr(b.value, binding).map_err(nonlinear)?;
            let Some(value) = value else { return Ok(()) }; // undefined duration: not applicable
            match b.op {
                Comparison::Equal => {
                    lo = value.clone();
                    hi = value;
                }
                Comparison::GreaterEq | Comparison::Greater => lo = value,
                Comparison::LessEq | Comparison::Less => hi = value,
            }
        }
        let d = self.domain;
        // Conditions, by timing.
        let conds = action.conditions.of(&d.conditions);
        for (slot, timing) in [Timing::AtStart, Timing::OverAll, Timing::AtEnd].into_iter().enumerate() {
            let start = self.task.lits.len();
            for c in conds.iter().filter(|c| c.timing == timing) {
                if let Literal::Atom { atom, positive } = c.literal {
                    if !self.g.is_dynamic_predicate(atom.predicate) {
                        continue;
                    }
                    let Some(args) = bind(d, atom.args, binding) else { continue };
                    match self.task.find_fact(atom.predicate, &args) {
                        Some(f) => self.task.lits.push(Lit::new(f, positive)).map_err(|_| Limit::TaskLits)?,
                        None if positive => {} // reached through the action's own start effect
                        None => {}             // never true: the negation always holds
                    }
                }
            }
            let lits = task::span(start, self.task.lits.len(), Limit::TaskLits)?;
            let start = self.task.conditions.len();
            for c in conds.iter().filter(|c| c.timing == timing) {
                if let Literal::Compare { op, lhs, rhs } = c.literal {
                    if self.static_compare(op, lhs, rhs, binding)?.is_some() {
                        continue; // decided while instantiating
                    }
                    let diff = self.difference_interned(lhs, rhs, binding).map_err(nonlinear)?;
                    let Some(diff) = diff else { return Ok(()) };
                    self.push_condition(op, diff)?;
                }
            }
            let nums = task::span(start, self.task.conditions.len(), Limit::NumConditions)?;
            if let (Some(p), Some(n)) = (ground.pre.get_mut(slot), ground.num_pre.get_mut(slot)) {
                *p = lits;
                *n = nums;
            }
        }
        ground.duration = [self.push_linear(&lo)?, self.push_linear(&hi)?];
        // Effects, by timing.
        let effects = action.effects.of(&d.effects);
        for (slot, timing) in [Timing::AtStart, Timing::AtEnd].into_iter().enumerate() {
            let timed = || effects.iter().filter(move |e| e.timing == timing);
            let adds = self.effect_lits(
                timed().filter_map(|e| match e.kind {
                    EffectKind::Add(a) => Some(a),
                    _ => None,
                }),
                binding,
                true,
            )?;
            let dels = self.effect_lits(
                timed().filter_map(|e| match e.kind {
                    EffectKind::Delete(a) => Some(a),
                    _ => None,
                }),
                binding,
                false,
            )?;
            let start = self.task.effects.len();
            for e in timed() {
                if let EffectKind::Update { op, fluent, value } = e.kind {
                    let Some(args) = bind(d, fluent.args, binding) else { continue };
                    let var = self.task.intern_var(fluent.function, &args)?;
                    let Some(mut v) = self.expr(value, binding).map_err(nonlinear)? else { return Ok(()) };
                    let op = match op {
                        UpdateOp::Assign => NumOp::Assign,
                        UpdateOp::Increase => NumOp::Increase,
                        UpdateOp::Decrease => {
                            v = v.neg().map_err(nonlinear)?;
                            NumOp::Increase
                        }
                        UpdateOp::ScaleUp => NumOp::Scale,
                        UpdateOp::ScaleDown => {
                            v = v.reciprocal().map_err(nonlinear)?;
                            NumOp::Scale
                        }
                    };
                    let value = self.push_linear(&v)?;
                    self.task.push_effect(var, op, value)?;
                }
            }
            let nums = task::span(start, self.task.effects.len(), Limit::NumEffects)?;
            if let (Some(a), Some(dl), Some(n)) =
                (ground.add.get_mut(slot), ground.del.get_mut(slot), ground.num_eff.get_mut(slot))
            {
                *a = adds;
                *dl = dels;
                *n = nums;
            }
        }
        self.task.actions.push(ground).map_err(|_| Limit::GroundActions)?;
        Ok(())
    }

    /// Appends a linear form to the task's pools.
    fn push_linear(&mut self, l: &Lin) -> Result<task::LinearId, GroundError> {
        Ok(self.task.intern_linear(l.constant, l.per_duration, l.divisor, &l.terms)?)
    }

    /// Appends `lhs OP rhs`, given as `diff = lhs - rhs`, as `expr SIGN 0`.
    fn push_condition(&mut self, op: Comparison, diff: Lin) -> Result<(), GroundError> {
        let overflow = |_| GroundError::NonLinear { schema: u8::MAX };
        let (expr, sign) = match op {
            Comparison::GreaterEq => (diff, Sign::NonNegative),
            Comparison::Greater => (diff, Sign::Positive),
            Comparison::Equal => (diff, Sign::Zero),
            Comparison::LessEq => (diff.neg().map_err(overflow)?, Sign::NonNegative),
            Comparison::Less => (diff.neg().map_err(overflow)?, Sign::Positive),
        };
        let expr = self.push_linear(&expr)?;
        self.task.conditions.push(NumCondition { expr, sign }).map_err(|_| Limit::NumConditions)?;
        Ok(())
    }

    /// Appends the facts of ground effect atoms (adds are interned; deletes of facts never reached are
    /// dropped, as those facts are never true).
    fn effect_lits(
        &mut self,
        atoms: impl Iterator<Item = Atom>,
        binding: &[ObjectId],
        add: bool,
    ) -> Result<Span, GroundError> {
        let start = self.task.lits.len();
        for a in atoms {
            let Some(args) = bind(self.domain, a.args, binding) else { continue };
            let fact = if add {
                Some(self.task.intern_fact(a.predicate, &args)?)
            } else {
                self.task.find_fact(a.predicate, &args)
            };
            if let Some(f) = fact {
                self.task.lits.push(Lit::new(f, true)).map_err(|_| Limit::TaskLits)?;
            }
        }
        Ok(task::span(start, self.task.lits.len(), Limit::TaskLits)?)
    }

    /// Hard goals and preferences. An unreachable goal fact is interned all the same (no action adds it).
    fn goals(&mut self) -> Result<(), GroundError> {
        let p = self.problem;
        let mut ids: Vec<Option<PreferenceId>, { MAX_PREFERENCES + 1 }> = Vec::new();
        let _ = ids.push(None);
        for i in 0..p.preferences.len() {
            let _ = ids.push(Some(PreferenceId(i as u8)));
        }
        for which in ids {
            let lit_start = self.task.lits.len();
            let cond_start = self.task.conditions.len();
            let mut reachable = true;
            for g in p.goals.iter().filter(|g| g.preference == which) {
                match g.literal {
                    Literal::Atom { atom, positive } => {
                        let args: Binding = objects(p, atom.args).collect();
                        if !self.g.is_dynamic_predicate(atom.predicate)
                            && self.g.in_init(p, atom.predicate, &args) == positive
                        {
                            continue; // static and true
                        }
                        reachable &= self.task.find_fact(atom.predicate, &args).is_some() || !positive;
                        let f = self.task.intern_fact(atom.predicate, &args)?;
                        if !self.g.is_dynamic_predicate(atom.predicate) && self.g.in_init(p, atom.predicate, &args) {
                            self.task.init.set(f, true);
                        }
                        self.task.lits.push(Lit::new(f, positive)).map_err(|_| Limit::TaskLits)?;
                    }
                    Literal::Equal { lhs, rhs, positive } => {
                        if (lhs == rhs) != positive {
                            reachable = false;
                            self.push_condition(Comparison::GreaterEq, Lin::constant(Fixed::from_int(-1)))?;
                        }
                    }
                    Literal::Compare { op, lhs, rhs } => {
                        let diff = self.problem_difference(lhs, rhs)?;
                        self.push_condition(op, diff)?;
                    }
                }
            }
            let lits = task::span(lit_start, self.task.lits.len(), Limit::TaskLits)?;
            let conditions = task::span(cond_start, self.task.conditions.len(), Limit::NumConditions)?;
            match which {
                None => {
                    self.task.goal = lits;
                    self.task.goal_conditions = conditions;
                }
                Some(id) => {
                    let pref = task::Preference { id: id.0, lits, conditions, penalty: Fixed::ZERO, reachable };
                    self.task.preferences.push(pref).map_err(|_| Limit::Preferences)?;
                }
            }
        }
        Ok(())
    }

    /// `lhs - rhs` of a numeric goal, over the problem's expression arena.
    fn problem_difference(&mut self, lhs: ExprId, rhs: ExprId) -> Result<Lin, GroundError> {
        let a = self.problem_expr(lhs, 0)?;
        let b = self.problem_expr(rhs, 0)?;
        a.sub(&b).map_err(|_| GroundError::UnsupportedMetric)
    }

    /// A problem-level expression (numeric goal) as a linear form over the task's variables.
    fn problem_expr(&mut self, id: ExprId, depth: usize) -> Result<Lin, GroundError> {
        let unsupported = |_| GroundError::UnsupportedMetric;
        if depth > MAX_DEPTH * MAX_ARITY {
            return Err(GroundError::UnsupportedMetric);
        }
        let p = self.problem;
        let node = *p.exprs.get(usize::from(id.0)).ok_or(GroundError::UnsupportedMetric)?;
        Ok(match node {
            Expr::Number(x) => Lin::constant(x),
            Expr::Fluent(f) => {
                let args: Binding = objects(p, f.args).collect();
                if self.g.is_dynamic_function(f.function) {
                    let var = self.task.intern_var(f.function, &args)?;
                    let mut l = Lin::constant(Fixed::ZERO);
                    let _ = l.terms.push((var, Fixed::ONE));
                    l
                } else {
                    Lin::constant(self.g.init_value(p, f.function, &args).ok_or(GroundError::UnsupportedMetric)?)
                }
            }
            Expr::Negate(e) if e.0 < id.0 => self.problem_expr(e, depth + 1)?.neg().map_err(unsupported)?,
            Expr::Binary { op, lhs, rhs } if lhs.0 < id.0 && rhs.0 < id.0 => {
                let a = self.problem_expr(lhs, depth + 1)?;
                let b = self.problem_expr(rhs, depth + 1)?;
                match op {
                    BinaryOp::Add => a.add(&b),
                    BinaryOp::Sub => a.sub(&b),
                    BinaryOp::Mul if b.is_constant() => a.times(&b),
                    BinaryOp::Mul => b.times(&a),
                    BinaryOp::Div => a.divide(&b),
                }
                .map_err(unsupported)?
            }
            _ => return Err(GroundError::UnsupportedMetric),
        })
    }

    /// The metric as `constant + per_time * total-time + penalties`; maximising is minimising the
    /// negation. No metric means minimising the makespan.
    fn metric(&mut self) -> Result<(), GroundError> {
        let Some(m) = self.problem.metric else {
            self.task.metric = task::Metric { constant: Fixed::ZERO, per_time: Fixed::ONE };
            return Ok(());
        };
        let sign = if m.minimize { Fixed::ONE } else { Fixed::from_int(-1) };
        let mut metric = task::Metric { constant: Fixed::ZERO, per_time: Fixed::ZERO };
        let mut penalties: Vec<Fixed, MAX_PREFERENCES> = Vec::new();
        for _ in 0..self.task.preferences.len() {
            let _ = penalties.push(Fixed::ZERO);
        }
        self.metric_terms(m.expr, sign, &mut metric, &mut penalties, 0)?;
        for (pref, penalty) in self.task.preferences.iter_mut().zip(penalties) {
            pref.penalty = penalty;
        }
        self.task.metric = metric;
        Ok(())
    }

    /// Adds `scale * expr` into the metric's coefficients.
    fn metric_terms(
        &self,
        id: ExprId,
        scale: Fixed,
        metric: &mut task::Metric,
        penalties: &mut [Fixed],
        depth: usize,
    ) -> Result<(), GroundError> {
        let bad = |_| GroundError::UnsupportedMetric;
        if depth > MAX_DEPTH * MAX_ARITY {
            return Err(GroundError::UnsupportedMetric);
        }
        let p = self.problem;
        let node = *p.exprs.get(usize::from(id.0)).ok_or(GroundError::UnsupportedMetric)?;
        let constant_of = |e: ExprId| match p.exprs.get(usize::from(e.0)) {
            Some(Expr::Number(x)) => Some(*x),
            _ => None,
        };
        match node {
            Expr::Number(x) => {
                metric.constant = metric.constant.checked_add(x.checked_mul(scale).map_err(bad)?).map_err(bad)?
            }
            Expr::TotalTime => metric.per_time = metric.per_time.checked_add(scale).map_err(bad)?,
            Expr::IsViolated(pref) => {
                let slot = penalties.get_mut(usize::from(pref.0)).ok_or(GroundError::UnsupportedMetric)?;
                *slot = slot.checked_add(scale).map_err(bad)?;
            }
            Expr::Negate(e) if e.0 < id.0 => {
                self.metric_terms(e, scale.checked_neg().map_err(bad)?, metric, penalties, depth + 1)?
            }
            Expr::Binary { op: BinaryOp::Add | BinaryOp::Sub, lhs, rhs } if lhs.0 < id.0 && rhs.0 < id.0 => {
                self.metric_terms(lhs, scale, metric, penalties, depth + 1)?;
                let rscale = if matches!(node, Expr::Binary { op: BinaryOp::Sub, .. }) {
                    scale.checked_neg().map_err(bad)?
                } else {
                    scale
                };
                self.metric_terms(rhs, rscale, metric, penalties, depth + 1)?;
            }
            Expr::Binary { op: BinaryOp::Mul, lhs, rhs } if lhs.0 < id.0 && rhs.0 < id.0 => {
                let (k, e) = match (constant_of(lhs), constant_of(rhs)) {
                    (Some(k), _) => (k, rhs),
                    (None, Some(k)) => (k, lhs),
                    (None, None) => return Err(GroundError::UnsupportedMetric),
                };
                self.metric_terms(e, scale.checked_mul(k).map_err(bad)?, metric, penalties, depth + 1)?;
            }
            Expr::Binary { op: BinaryOp::Div, lhs, rhs } if lhs.0 < id.0 && rhs.0 < id.0 => {
                let k = constant_of(rhs).ok_or(GroundError::UnsupportedMetric)?;
                self.metric_terms(lhs, scale.checked_div(k).map_err(bad)?, metric, penalties, depth + 1)?;
            }
            _ => return Err(GroundError::UnsupportedMetric),
        }
        Ok(())
    }
}

/// The parse-and-ground setup the planner's unit tests share.
#[cfg(test)]
pub(crate) mod tests {
    extern crate std;
    use super::*;
    use crate::agent::controller::tests::zeroed;
    use std::boxed::Box;

    /// `domain_text` and `problem_text` parsed, and the task they ground to.
    pub(crate) fn grounded<'s>(
        domain_text: &'s str,
        problem_text: &'s str,
    ) -> (Box<Domain<'s>>, Box<Problem<'s>>, Box<Task>) {
        let mut domain = Box::new(Domain::new());
        domain.parse(domain_text).unwrap();
        let mut problem = Box::new(Problem::new());
        problem.parse(problem_text, &domain).unwrap();
        let mut task = zeroed::<Task>();
        zeroed::<Grounder>().ground(&domain, &problem, &mut task).unwrap();
        (domain, problem, task)
    }

    /// The names of the task's actions, as `schema arg...`.
    fn action_names(domain: &Domain<'_>, problem: &Problem<'_>, task: &Task) -> std::vec::Vec<std::string::String> {
        task.actions
            .iter()
            .map(|a| {
                let args = a.args.of(&task.args).iter().map(|&o| problem.object_name(domain, o));
                let schema = domain.actions.name(usize::from(a.schema)).unwrap_or("?");
                core::iter::once(schema).chain(args).collect::<std::vec::Vec<_>>().join(" ")
            })
            .collect()
    }

    /// A road walked against the order of its objects is reached one place a pass: each pass reaches the
    /// place that the one before refused, until one reaches nothing it refused (the dead end `e`).
    #[test]
    fn reachability_goes_on_while_a_pass_reaches_an_atom_it_refused() {
        let domain = "(define (domain road) (:requirements :strips)
            (:predicates (at ?p) (road ?from ?to))
            (:action walk :parameters (?from ?to) :precondition (and (at ?from) (road ?from ?to))
                :effect (and (not (at ?from)) (at ?to))))";
        let problem = "(define (problem p) (:domain road) (:objects a b c d e)
            (:init (at d) (road d c) (road c b) (road b a) (road e a)) (:goal (at a)))";
        let (domain, problem, task) = grounded(domain, problem);
        let mut names = action_names(&domain, &problem, &task);
        names.sort();
        assert_eq!(names, ["walk b a", "walk c b", "walk d c"]);
    }

    /// Each numeric effect knows which ways it can move its variable: an increase by a positive amount
    /// only up, a decrease only down, one whose sign depends on the state both, an assignment both.
    #[test]
    fn numeric_effects_know_which_ways_they_move_their_variable() {
        let domain = "(define (domain tank) (:requirements :fluents)
            (:functions (level) (rate))
            (:action fill :parameters () :precondition (>= (level) 0) :effect (increase (level) 2))
            (:action drain :parameters () :precondition (>= (level) 0) :effect (decrease (level) 3))
            (:action flow :parameters () :precondition (>= (level) 0) :effect (increase (level) (- (rate) 1)))
            (:action reset :parameters () :precondition (>= (level) 0) :effect (assign (level) 5))
            (:action tune :parameters () :precondition (>= (rate) 0) :effect (increase (rate) 1)))";
        let problem = "(define (problem p) (:domain tank) (:init (= (level) 1) (= (rate) 1))
            (:goal (>= (level) 10)))";
        let (domain, _, task) = grounded(domain, problem);
        let moves: std::vec::Vec<(&str, bool, bool)> = task
            .actions
            .iter()
            .flat_map(|a| {
                let name = domain.actions.name(usize::from(a.schema)).unwrap_or("?");
                a.num_eff.iter().flat_map(|s| s.of(&task.effects)).map(move |e| (name, e.raises(), e.lowers()))
            })
            .collect();
        // `flow` adds `rate - 1`, which is negative or positive as `tune` has left `rate`.
        let expected = [("fill", true, false), ("drain", false, true), ("flow", true, true), ("reset", true, true)];
        assert_eq!(moves, [&expected[..], &[("tune", true, false)]].concat());
    }

    /// A goal that a fact be false makes its deleters relevant, and only them: not its adders, nor the
    /// deleters of the same predicate's other atoms.
    #[test]
    fn a_negative_goal_makes_only_the_deleters_of_its_fact_relevant() {
        let domain = "(define (domain rooms) (:requirements :strips :negative-preconditions)
            (:predicates (room ?r) (dirty ?r))
            (:action clean :parameters (?r) :precondition (room ?r) :effect (not (dirty ?r)))
            (:action soil :parameters (?r) :precondition (room ?r) :effect (dirty ?r)))";
        let problem = "(define (problem p) (:domain rooms) (:objects a b)
            (:init (room a) (room b) (dirty a) (dirty b)) (:goal (not (dirty a))))";
        let (domain, problem, task) = grounded(domain, problem);
        assert_eq!(action_names(&domain, &problem, &task), ["clean a"]);
    }
}
