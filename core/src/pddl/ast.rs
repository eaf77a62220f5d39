//! The parsed task: names borrowed from the source text, everything else in fixed-capacity pools.
//!
//! Trees are flattened: a condition or effect is a conjunction, so an action holds a [`Span`] of
//! [`Condition`]s and [`Effect`]s; atoms hold a [`Span`] of [`Term`]s; numeric expressions are nodes in an
//! arena addressed by [`ExprId`]. Every id is checked when the parser creates it, and every accessor
//! returns an `Option`, so no lookup can panic.

use super::table::{Table, copy};
use crate::limits::*;
use crate::num::Fixed;
use crate::time::Time;
use heapless::Vec;

/// A type; [`TypeId::OBJECT`] is the root of the hierarchy.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug, serde::Serialize, serde::Deserialize)]
pub struct TypeId(pub u8);

impl TypeId {
    pub const OBJECT: TypeId = TypeId(0);
}

/// A domain constant (the first `domain.constants.len()` ids) or a problem object (the rest).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct ObjectId(pub u16);

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct PredicateId(pub u8);

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct FunctionId(pub u8);

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct PreferenceId(pub u8);

/// A node of an expression arena (the domain's or the problem's).
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct ExprId(pub u16);

/// `len` consecutive entries of a pool, from `start`.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default, Debug)]
pub struct Span {
    pub start: u16,
    pub len: u16,
}

impl Span {
    /// The entries of `pool` this span covers (empty if out of range).
    pub fn of<T>(self, pool: &[T]) -> &[T] {
        let start = usize::from(self.start);
        pool.get(start..start + usize::from(self.len)).unwrap_or_default()
    }
}

/// An argument: an object, or a parameter of the enclosing action. Packed in 16 bits because the init
/// section of a problem is mostly arguments.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Term(u16);

/// What a [`Term`] refers to.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum TermKind {
    Object(ObjectId),
    /// The n-th parameter of the enclosing action.
    Param(u8),
}

impl Term {
    const PARAM: u16 = 0x8000;

    /// `id` must be below `0x8000` (guaranteed by [`MAX_OBJECTS`]).
    pub const fn object(id: ObjectId) -> Term {
        Term(id.0 & !Self::PARAM)
    }

    pub const fn param(index: u8) -> Term {
        Term(Self::PARAM | index as u16)
    }

    pub const fn kind(self) -> TermKind {
        if self.0 & Self::PARAM != 0 {
            TermKind::Param((self.0 & 0xff) as u8)
        } else {
            TermKind::Object(ObjectId(self.0))
        }
    }
}

/// A predicate applied to arguments (in the owner's term pool).
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Atom {
    pub predicate: PredicateId,
    pub args: Span,
}

/// A function applied to arguments (in the owner's term pool).
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Fluent {
    pub function: FunctionId,
    pub args: Span,
}

#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Comparison {
    Less,
    LessEq,
    Equal,
    GreaterEq,
    Greater,
}

impl Comparison {
    pub const fn symbol(self) -> &'static str {
        match self {
            Comparison::Less => "<",
            Comparison::LessEq => "<=",
            Comparison::Equal => "=",
            Comparison::GreaterEq => ">=",
            Comparison::Greater => ">",
        }
    }

    /// The comparison that holds exactly when `self` does not.
    pub const fn negated(self) -> Option<Comparison> {
        match self {
            Comparison::Less => Some(Comparison::GreaterEq),
            Comparison::LessEq => Some(Comparison::Greater),
            Comparison::GreaterEq => Some(Comparison::Less),
            Comparison::Greater => Some(Comparison::LessEq),
            Comparison::Equal => None,
        }
    }
}

/// One conjunct of a condition or goal.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Literal {
    Atom {
        atom: Atom,
        positive: bool,
    },
    /// `(= a b)` between objects (`:equality`).
    Equal {
        lhs: Term,
        rhs: Term,
        positive: bool,
    },
    /// A numeric comparison between two expressions of the owner's arena.
    Compare {
        op: Comparison,
        lhs: ExprId,
        rhs: ExprId,
    },
}

/// When a condition must hold, or an effect happens. Instantaneous actions use `AtStart`.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Timing {
    AtStart,
    OverAll,
    AtEnd,
}

impl Timing {
    pub const fn keyword(self) -> &'static str {
        match self {
            Timing::AtStart => "at start",
            Timing::OverAll => "over all",
            Timing::AtEnd => "at end",
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Condition {
    pub timing: Timing,
    pub literal: Literal,
}

#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum UpdateOp {
    Assign,
    Increase,
    Decrease,
    ScaleUp,
    ScaleDown,
}

impl UpdateOp {
    pub const fn keyword(self) -> &'static str {
        match self {
            UpdateOp::Assign => "assign",
            UpdateOp::Increase => "increase",
            UpdateOp::Decrease => "decrease",
            UpdateOp::ScaleUp => "scale-up",
            UpdateOp::ScaleDown => "scale-down",
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum EffectKind {
    Add(Atom),
    Delete(Atom),
    Update { op: UpdateOp, fluent: Fluent, value: ExprId },
}

/// One conjunct of an effect; `timing` is `AtStart` or `AtEnd`.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Effect {
    pub timing: Timing,
    pub kind: EffectKind,
}

#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum BinaryOp {
    Add,
    Sub,
    Mul,
    Div,
}

impl BinaryOp {
    pub const fn symbol(self) -> &'static str {
        match self {
            BinaryOp::Add => "+",
            BinaryOp::Sub => "-",
            BinaryOp::Mul => "*",
            BinaryOp::Div => "/",
        }
    }
}

/// A numeric expression node. N-ary `+` and `*` are read as left-nested binary nodes.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Expr {
    Number(Fixed),
    Fluent(Fluent),
    /// `?duration`, inside a durative action.
    Duration,
    /// `(total-time)`, in a metric.
    TotalTime,
    /// `(is-violated NAME)`, in a metric.
    IsViolated(PreferenceId),
    Binary {
        op: BinaryOp,
        lhs: ExprId,
        rhs: ExprId,
    },
    Negate(ExprId),
}

/// A typed parameter of a predicate, function or action.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Param<'s> {
    pub name: &'s str,
    pub ty: TypeId,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Function {
    pub params: Span,
    /// Named `ef-...`: evaluated by an external function (paper section 4.6), not only given in `:init`.
    pub external: bool,
}

/// `?duration OP EXPR`.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct DurationBound {
    pub op: Comparison,
    pub value: ExprId,
}

#[derive(Clone, PartialEq, Debug)]
pub struct Action {
    pub params: Span,
    /// `:durative-action` (else `:action`, whose conditions and effects are all `AtStart`).
    pub durative: bool,
    /// One `=` bound, or up to two inequalities (`:duration-inequalities`).
    pub duration: Vec<DurationBound, 2>,
    pub conditions: Span,
    pub effects: Span,
}

/// PDDL requirement flags, one bit per keyword as written.
#[derive(Clone, Copy, PartialEq, Eq, Default, Debug)]
pub struct Requirements(pub u32);

/// Requirement keywords this front end accepts, in printing order.
pub const REQUIREMENTS: [&str; 13] = [
    ":strips",
    ":typing",
    ":negative-preconditions",
    ":equality",
    ":fluents",
    ":numeric-fluents",
    ":durative-actions",
    ":duration-inequalities",
    ":timed-initial-literals",
    ":preferences",
    ":action-costs",
    ":goal-utilities",
    ":time",
];

/// Requirement keywords of PDDL 1.2–3.1 that this front end does not implement.
pub const UNSUPPORTED_REQUIREMENTS: [&str; 12] = [
    ":disjunctive-preconditions",
    ":existential-preconditions",
    ":universal-preconditions",
    ":quantified-preconditions",
    ":conditional-effects",
    ":adl",
    ":derived-predicates",
    ":continuous-effects",
    ":constraints",
    ":object-fluents",
    ":numeric-fluents-continuous",
    ":domain-axioms",
];

impl Requirements {
    pub const fn contains(self, index: usize) -> bool {
        index < 32 && self.0 & (1 << index) != 0
    }

    pub fn iter(self) -> impl Iterator<Item = &'static str> {
        REQUIREMENTS.into_iter().enumerate().filter(move |(i, _)| self.contains(*i)).map(|(_, r)| r)
    }
}

/// A parsed domain.
#[derive(Clone, PartialEq, Debug)]
pub struct Domain<'s> {
    pub name: &'s str,
    pub requirements: Requirements,
    /// Each type with its parent; entry 0 is `object`, its own parent. An `(either a b)` parameter type
    /// is a type of its own, named by its text, whose subtypes `links` gives.
    pub types: Table<'s, TypeId, MAX_TYPES>,
    /// (type, supertype) besides the parents: `a` and `b` are subtypes of `(either a b)`; with
    /// `(:types c - (either a b))`, `c` is a subtype of both.
    pub links: Vec<(TypeId, TypeId), MAX_TYPE_LINKS>,
    /// Each constant with its type. Shares [`MAX_OBJECTS`] with the problem's objects.
    pub constants: Table<'s, TypeId, MAX_OBJECTS>,
    /// Each predicate with its parameters in `params`.
    pub predicates: Table<'s, Span, MAX_PREDICATES>,
    pub functions: Table<'s, Function, MAX_FUNCTIONS>,
    pub actions: Table<'s, Action, MAX_ACTIONS>,
    pub params: Vec<Param<'s>, MAX_DOMAIN_PARAMS>,
    pub terms: Vec<Term, MAX_DOMAIN_TERMS>,
    pub conditions: Vec<Condition, MAX_CONDITIONS>,
    pub effects: Vec<Effect, MAX_EFFECTS>,
    pub exprs: Vec<Expr, MAX_DOMAIN_EXPRS>,
}

/// A timed initial literal: `(at TIME (p ...))` or `(at TIME (not (p ...)))`.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct TimedLiteral {
    pub at: Time,
    pub atom: Atom,
    pub positive: bool,
}

/// `(= (f ...) VALUE)` in `:init`.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct InitValue {
    pub fluent: Fluent,
    pub value: Fixed,
}

/// A goal conjunct: hard, or part of a named preference.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Goal {
    pub preference: Option<PreferenceId>,
    pub literal: Literal,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Metric {
    pub minimize: bool,
    pub expr: ExprId,
}

/// A parsed problem, resolved against its [`Domain`].
#[derive(Clone, PartialEq, Debug)]
pub struct Problem<'s> {
    pub name: &'s str,
    pub domain_name: &'s str,
    pub requirements: Requirements,
    /// The number of domain constants: object `i` of this table is [`ObjectId`] `first_object + i`.
    pub first_object: u16,
    pub objects: Table<'s, TypeId, MAX_OBJECTS>,
    pub init: Vec<Atom, MAX_INIT_FACTS>,
    pub values: Vec<InitValue, MAX_INIT_VALUES>,
    pub timed: Vec<TimedLiteral, MAX_TIMED_LITERALS>,
    pub goals: Vec<Goal, MAX_GOALS>,
    pub preferences: Table<'s, (), MAX_PREFERENCES>,
    pub metric: Option<Metric>,
    pub terms: Vec<Term, MAX_PROBLEM_TERMS>,
    pub exprs: Vec<Expr, MAX_PROBLEM_EXPRS>,
}

impl<'s> Domain<'s> {
    /// An empty domain; `const` so that flight builds can place it in a `static`.
    pub const fn new() -> Self {
        Domain {
            name: "",
            requirements: Requirements(0),
            types: Table::new(),
            links: Vec::new(),
            constants: Table::new(),
            predicates: Table::new(),
            functions: Table::new(),
            actions: Table::new(),
            params: Vec::new(),
            terms: Vec::new(),
            conditions: Vec::new(),
            effects: Vec::new(),
            exprs: Vec::new(),
        }
    }

    pub fn type_name(&self, ty: TypeId) -> &'s str {
        self.types.name(usize::from(ty.0)).unwrap_or("?")
    }

    pub fn predicate_name(&self, p: PredicateId) -> &'s str {
        self.predicates.name(usize::from(p.0)).unwrap_or("?")
    }

    pub fn function_name(&self, f: FunctionId) -> &'s str {
        self.functions.name(usize::from(f.0)).unwrap_or("?")
    }

    /// Parameters of predicate `p`.
    pub fn predicate_params(&self, p: PredicateId) -> &[Param<'s>] {
        self.predicates.get(usize::from(p.0)).map_or(&[], |s| s.of(&self.params))
    }

    /// Parameters of function `f`.
    pub fn function_params(&self, f: FunctionId) -> &[Param<'s>] {
        self.functions.get(usize::from(f.0)).map_or(&[], |func| func.params.of(&self.params))
    }

    /// The parent of `ty` (`object` for `object`).
    pub fn parent(&self, ty: TypeId) -> TypeId {
        self.types.get(usize::from(ty.0)).copied().unwrap_or(TypeId::OBJECT)
    }

    /// Whether `sub` is `sup` or one of its descendants. Bounded by the number of types (no cycles are
    /// accepted by the parser, but the walk does not rely on it).
    pub fn is_subtype(&self, sub: TypeId, sup: TypeId) -> bool {
        is_subtype(&self.types, &self.links, sub, sup)
    }
}

/// Whether `sub` is `sup` or one of its descendants, given each type's parent in `types` and the other
/// supertypes in `links`. Bounded by the number of types.
pub fn is_subtype(types: &Table<'_, TypeId, MAX_TYPES>, links: &[(TypeId, TypeId)], sub: TypeId, sup: TypeId) -> bool {
    let parent = |t: TypeId| types.get(usize::from(t.0)).copied().unwrap_or(TypeId::OBJECT);
    if links.is_empty() {
        // A tree (most domains): up the parents, as many steps as there are types at most.
        let mut t = sub;
        for _ in 0..=types.len() {
            if t == sup {
                return true;
            }
            if t == TypeId::OBJECT {
                return false;
            }
            t = parent(t);
        }
        return false;
    }
    let mut seen = [false; MAX_TYPES];
    let mut todo: Vec<TypeId, MAX_TYPES> = Vec::new();
    // A walk over parents and links, each type entered once: there is room for every type.
    let mut visit = |t: TypeId, todo: &mut Vec<TypeId, MAX_TYPES>| {
        if let Some(s) = seen.get_mut(usize::from(t.0))
            && !core::mem::replace(s, true)
        {
            let _ = todo.push(t);
        }
    };
    visit(sub, &mut todo);
    while let Some(t) = todo.pop() {
        if t == sup {
            return true;
        }
        let linked = links.iter().filter(|&&(from, _)| from == t).map(|&(_, to)| to);
        for next in linked.chain((t != TypeId::OBJECT).then(|| parent(t))) {
            visit(next, &mut todo);
        }
    }
    false
}

impl Default for Domain<'_> {
    fn default() -> Self {
        Self::new()
    }
}

impl<'s> Problem<'s> {
    /// An empty problem; `const` so that flight builds can place it in a `static`.
    pub const fn new() -> Self {
        Problem {
            name: "",
            domain_name: "",
            requirements: Requirements(0),
            first_object: 0,
            objects: Table::new(),
            init: Vec::new(),
            values: Vec::new(),
            timed: Vec::new(),
            goals: Vec::new(),
            preferences: Table::new(),
            metric: None,
            terms: Vec::new(),
            exprs: Vec::new(),
        }
    }

    /// The name of a constant of `domain` or an object of this problem.
    pub fn object_name<'d>(&self, domain: &Domain<'d>, id: ObjectId) -> &'s str
    where
        'd: 's,
    {
        let i = usize::from(id.0);
        match i.checked_sub(usize::from(self.first_object)) {
            None => domain.constants.name(i).unwrap_or("?"),
            Some(j) => self.objects.name(j).unwrap_or("?"),
        }
    }

    /// The type of a constant of `domain` or an object of this problem.
    pub fn object_type(&self, domain: &Domain<'_>, id: ObjectId) -> TypeId {
        let i = usize::from(id.0);
        let ty = match i.checked_sub(usize::from(self.first_object)) {
            None => domain.constants.get(i),
            Some(j) => self.objects.get(j),
        };
        ty.copied().unwrap_or(TypeId::OBJECT)
    }

    /// Constants and objects together.
    pub fn object_count(&self) -> usize {
        usize::from(self.first_object) + self.objects.len()
    }

    pub fn preference_name(&self, p: PreferenceId) -> &'s str {
        self.preferences.name(usize::from(p.0)).unwrap_or("?")
    }

    /// Copies this problem into `out` without its names, which borrow the source text: all that a check
    /// of a plan reads, kept beyond the text's borrow (every name of `out` reads "").
    pub fn copy_unnamed(&self, out: &mut Problem<'static>) {
        // Every field, so that a new one cannot be left out.
        let Problem {
            name: _,
            domain_name: _,
            requirements,
            first_object,
            objects,
            init,
            values,
            timed,
            goals,
            preferences,
            metric,
            terms,
            exprs,
        } = self;
        (out.name, out.domain_name) = ("", "");
        (out.requirements, out.first_object, out.metric) = (*requirements, *first_object, *metric);
        objects.copy_unnamed(&mut out.objects);
        preferences.copy_unnamed(&mut out.preferences);
        copy(init, &mut out.init);
        copy(values, &mut out.values);
        copy(timed, &mut out.timed);
        copy(goals, &mut out.goals);
        copy(terms, &mut out.terms);
        copy(exprs, &mut out.exprs);
    }
}

impl Default for Problem<'_> {
    fn default() -> Self {
        Self::new()
    }
}
