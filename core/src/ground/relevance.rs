//! Backward relevance: which action instances can matter to the goals, found on the lifted domain
//! before anything is grounded.
//!
//! A fact is *wanted true* if a goal or preference asks for it or a condition of a relevant action
//! does, and *wanted false* if one asks for its negation. An action instance is relevant if an add
//! effect makes a wanted-true fact, a delete makes a wanted-false one, or a numeric effect changes a
//! function that a goal or a relevant action reads. Wanted facts are held as [`Pattern`]s (a
//! predicate with each argument an object or any), so a mission with twenty pictures wants twenty
//! `picture_stored` atoms, not every file at every place and heading.
//!
//! One refinement keeps resource locks from making everything relevant: a predicate whose every
//! change is an action *borrowing* it (required and deleted at start, given back at end) and that no
//! timed literal, negative condition or negative goal mentions is a *lock*, and giving it back does
//! not make an action relevant. Removing an irrelevant borrower from a plan leaves the lock true over
//! its interval instead of false, which no condition minds, so the pruning loses no plan (nor a better
//! metric: the metric reads only time and preferences). When the patterns outgrow [`MAX_RELEVANT`]
//! the analysis keeps every instance.

use super::set;
use crate::limits::{MAX_ACTIONS, MAX_ARITY, MAX_DEPTH, MAX_FUNCTIONS, MAX_PREDICATES, MAX_RELEVANT};
use crate::pddl::ast::*;
use heapless::Vec;

/// Any object, in a pattern or a partial binding.
const ANY: u16 = u16::MAX;

/// Atoms of one predicate, each argument an object or [`ANY`], wanted true (`positive`) or false.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
struct Pattern {
    predicate: PredicateId,
    positive: bool,
    /// Whether the actions that make it have been followed back.
    done: bool,
    args: [u16; MAX_ARITY],
}

impl Pattern {
    /// Every atom `other` stands for, `self` stands for too.
    #[inline(always)]
    fn covers(&self, other: &Pattern) -> bool {
        self.predicate == other.predicate
            && self.positive == other.positive
            && self.args.iter().zip(&other.args).all(|(&a, &b)| a == ANY || a == b)
    }

    /// Whether some atom `self` stands for can be the atom `args` (an argument [`ANY`] there is a
    /// parameter not bound yet).
    fn matches(&self, predicate: PredicateId, positive: bool, args: &[ObjectId]) -> bool {
        self.predicate == predicate
            && self.positive == positive
            && self.args.iter().zip(args).all(|(&a, b)| a == ANY || b.0 == ANY || a == b.0)
    }
}

/// The relevance analysis of one task, in the grounder's working memory.
#[derive(Debug)]
pub(super) struct Relevance {
    patterns: Vec<Pattern, MAX_RELEVANT>,
    /// Functions whose values a goal or a relevant action reads.
    functions: [bool; MAX_FUNCTIONS],
    locks: [bool; MAX_PREDICATES],
    /// Schemas every instance of which is relevant (they change a relevant function).
    whole: [bool; MAX_ACTIONS],
    /// Schemas whose read functions are marked.
    read: [bool; MAX_ACTIONS],
    /// Predicates actions or timed literals change (the others need no action).
    dynamic: [bool; MAX_PREDICATES],
    /// Per predicate, whether a pattern wants some of its atoms true, and false: an effect on any other
    /// makes no instance relevant.
    wanted: [[bool; 2]; MAX_PREDICATES],
    /// The analysis gave up: every instance is relevant.
    all: bool,
}

impl Relevance {
    pub const fn new() -> Self {
        Relevance {
            patterns: Vec::new(),
            functions: [false; MAX_FUNCTIONS],
            locks: [false; MAX_PREDICATES],
            whole: [false; MAX_ACTIONS],
            read: [false; MAX_ACTIONS],
            dynamic: [false; MAX_PREDICATES],
            wanted: [[false; 2]; MAX_PREDICATES],
            all: false,
        }
    }

    /// Analyses `problem`'s goals against `domain`; `dynamic` says which predicates actions or timed
    /// literals change.
    pub fn analyse(&mut self, domain: &Domain<'_>, problem: &Problem<'_>, dynamic: &[bool]) {
        self.follow_goals(domain, problem, dynamic);
        for p in &self.patterns {
            if let Some([false_wanted, true_wanted]) = self.wanted.get_mut(usize::from(p.predicate.0)) {
                *(if p.positive { true_wanted } else { false_wanted }) = true;
            }
        }
    }

    /// Wants what `problem`'s goals ask for, and follows every wanted pattern back to the actions that
    /// make it.
    fn follow_goals(&mut self, domain: &Domain<'_>, problem: &Problem<'_>, dynamic: &[bool]) {
        *self = Relevance::new();
        for (slot, &d) in self.dynamic.iter_mut().zip(dynamic) {
            *slot = d;
        }
        self.find_locks(domain, problem);
        for g in problem.goals.iter() {
            match g.literal {
                Literal::Atom { atom, positive } => {
                    let mut args = [ANY; MAX_ARITY];
                    for (slot, t) in args.iter_mut().zip(atom.args.of(&problem.terms)) {
                        if let TermKind::Object(o) = t.kind() {
                            *slot = o.0;
                        }
                    }
                    self.want(Pattern { predicate: atom.predicate, positive, done: false, args });
                }
                Literal::Compare { lhs, rhs, .. } => {
                    self.read_expr(&problem.exprs, lhs, 0);
                    self.read_expr(&problem.exprs, rhs, 0);
                }
                Literal::Equal { .. } => {}
            }
        }
        // Each round follows one pattern or one schema back; a pattern is replaced only by a more
        // general one, so the rounds are few, and the bound only guards against a bug.
        for _ in 0..(8 * MAX_RELEVANT + MAX_ACTIONS) {
            if self.all {
                return;
            }
            if let Some(p) = self.patterns.iter_mut().find(|p| !p.done) {
                p.done = true;
                let p = *p;
                for (schema, (_, action)) in domain.actions.iter().enumerate() {
                    for e in action.effects.of(&domain.effects) {
                        let (atom, positive) = match e.kind {
                            EffectKind::Add(a) => (a, true),
                            EffectKind::Delete(a) => (a, false),
                            EffectKind::Update { .. } => continue,
                        };
                        if atom.predicate != p.predicate || positive != p.positive || (positive && self.is_lock(atom)) {
                            continue;
                        }
                        if let Some(binding) = unify(&domain.terms, atom.args, &p.args) {
                            self.follow(domain, schema, action, &binding);
                        }
                    }
                }
                continue;
            }
            let changes = |action: &Action, functions: &[bool]| {
                action.effects.of(&domain.effects).iter().any(|e| match e.kind {
                    EffectKind::Update { fluent, .. } => flag(functions, fluent.function.0),
                    _ => false,
                })
            };
            let next =
                domain.actions.iter().enumerate().find(|(schema, (_, action))| {
                    !flag(&self.whole, *schema as u8) && changes(action, &self.functions)
                });
            let Some((schema, (_, action))) = next else { return };
            set(&mut self.whole, schema as u8);
            self.follow(domain, schema, action, &[ANY; MAX_ARITY]);
        }
        self.all = true;
    }

    /// Whether the instance of `action` under `binding` is relevant; for a partial binding (a prefix of
    /// the parameters), whether one of its completions may be. A `false` there prunes every completion.
    pub fn wants(&self, domain: &Domain<'_>, schema: u8, action: &Action, binding: &[ObjectId]) -> bool {
        if self.all || flag(&self.whole, schema) {
            return true;
        }
        action.effects.of(&domain.effects).iter().any(|e| {
            let (atom, positive) = match e.kind {
                EffectKind::Add(a) => (a, true),
                EffectKind::Delete(a) => (a, false),
                EffectKind::Update { fluent, .. } => return flag(&self.functions, fluent.function.0),
            };
            let wanted =
                self.wanted.get(usize::from(atom.predicate.0)).is_some_and(|&[f, t]| if positive { t } else { f });
            if !wanted || (positive && self.is_lock(atom)) {
                return false;
            }
            let mut args = [ObjectId(ANY); MAX_ARITY];
            for (slot, t) in args.iter_mut().zip(atom.args.of(&domain.terms)) {
                *slot = match t.kind() {
                    TermKind::Object(o) => o,
                    TermKind::Param(i) => binding.get(usize::from(i)).copied().unwrap_or(ObjectId(ANY)),
                };
            }
            self.patterns.iter().any(|p| p.matches(atom.predicate, positive, &args))
        })
    }

    /// The action's conditions under `binding` become wanted, and what it reads relevant.
    fn follow(&mut self, domain: &Domain<'_>, schema: usize, action: &Action, binding: &[u16; MAX_ARITY]) {
        for c in action.conditions.of(&domain.conditions) {
            match c.literal {
                Literal::Atom { atom, positive } => {
                    let mut args = [ANY; MAX_ARITY];
                    for (slot, t) in args.iter_mut().zip(atom.args.of(&domain.terms)) {
                        *slot = match t.kind() {
                            TermKind::Object(o) => o.0,
                            TermKind::Param(i) => binding.get(usize::from(i)).copied().unwrap_or(ANY),
                        };
                    }
                    self.want(Pattern { predicate: atom.predicate, positive, done: false, args });
                }
                Literal::Compare { lhs, rhs, .. } if !flag(&self.read, schema as u8) => {
                    self.read_expr(&domain.exprs, lhs, 0);
                    self.read_expr(&domain.exprs, rhs, 0);
                }
                _ => {}
            }
        }
        if flag(&self.read, schema as u8) {
            return;
        }
        set(&mut self.read, schema as u8);
        for b in action.duration.iter() {
            self.read_expr(&domain.exprs, b.value, 0);
        }
        for e in action.effects.of(&domain.effects) {
            if let EffectKind::Update { value, .. } = e.kind {
                self.read_expr(&domain.exprs, value, 0);
            }
        }
    }

    /// Adds `p` unless a pattern covers it, dropping the patterns it covers.
    fn want(&mut self, p: Pattern) {
        if !flag(&self.dynamic, p.predicate.0) || self.patterns.iter().any(|q| q.covers(&p)) {
            return;
        }
        self.patterns.retain(|q| !p.covers(q));
        if self.patterns.push(p).is_err() {
            self.all = true;
        }
    }

    /// Marks the functions expression `id` of `exprs` reads (children come before their parent).
    fn read_expr(&mut self, exprs: &[Expr], id: ExprId, depth: usize) {
        if depth > MAX_DEPTH * MAX_ARITY {
            self.functions = [true; MAX_FUNCTIONS];
            return;
        }
        match exprs.get(usize::from(id.0)) {
            Some(Expr::Fluent(f)) => set(&mut self.functions, f.function.0),
            Some(&Expr::Negate(e)) if e.0 < id.0 => self.read_expr(exprs, e, depth + 1),
            Some(&Expr::Binary { lhs, rhs, .. }) if lhs.0 < id.0 && rhs.0 < id.0 => {
                self.read_expr(exprs, lhs, depth + 1);
                self.read_expr(exprs, rhs, depth + 1);
            }
            _ => {}
        }
    }

    fn is_lock(&self, atom: Atom) -> bool {
        flag(&self.locks, atom.predicate.0)
    }

    /// A dynamic predicate is a lock if every effect on it is half of a borrowing (see the module).
    fn find_locks(&mut self, domain: &Domain<'_>, problem: &Problem<'_>) {
        self.locks = self.dynamic;
        for t in problem.timed.iter() {
            clear(&mut self.locks, t.atom.predicate.0);
        }
        for g in problem.goals.iter() {
            if let Literal::Atom { atom, positive: false } = g.literal {
                clear(&mut self.locks, atom.predicate.0);
            }
        }
        for (_, action) in domain.actions.iter() {
            let conditions = action.conditions.of(&domain.conditions);
            let effects = action.effects.of(&domain.effects);
            let same =
                |a: Atom, b: Atom| a.predicate == b.predicate && a.args.of(&domain.terms) == b.args.of(&domain.terms);
            let effect = |timing: Timing, add: bool, a: Atom| {
                effects.iter().any(|e| {
                    e.timing == timing
                        && match e.kind {
                            EffectKind::Add(b) => add && same(a, b),
                            EffectKind::Delete(b) => !add && same(a, b),
                            EffectKind::Update { .. } => false,
                        }
                })
            };
            let required = |a: Atom| {
                conditions.iter().any(|c| {
                    c.timing == Timing::AtStart
                        && matches!(c.literal, Literal::Atom { atom, positive: true } if same(a, atom))
                })
            };
            let borrowed = |a: Atom| {
                action.durative && required(a) && effect(Timing::AtStart, false, a) && effect(Timing::AtEnd, true, a)
            };
            for c in conditions {
                if let Literal::Atom { atom, positive: false } = c.literal {
                    clear(&mut self.locks, atom.predicate.0);
                }
            }
            for e in effects {
                let keeps = match (e.kind, e.timing) {
                    (EffectKind::Delete(a), Timing::AtStart) | (EffectKind::Add(a), Timing::AtEnd) => borrowed(a),
                    _ => false,
                };
                match e.kind {
                    EffectKind::Add(a) | EffectKind::Delete(a) if !keeps => clear(&mut self.locks, a.predicate.0),
                    _ => {}
                }
            }
        }
    }
}

/// The partial binding of an action's parameters under which an effect with `args` makes an atom of
/// `pattern`; `None` if it cannot.
fn unify(terms: &[Term], args: Span, pattern: &[u16; MAX_ARITY]) -> Option<[u16; MAX_ARITY]> {
    let mut binding = [ANY; MAX_ARITY];
    for (t, &want) in args.of(terms).iter().zip(pattern) {
        if want == ANY {
            continue;
        }
        match t.kind() {
            TermKind::Object(o) if o.0 != want => return None,
            TermKind::Object(_) => {}
            TermKind::Param(i) => {
                let slot = binding.get_mut(usize::from(i))?;
                if *slot != ANY && *slot != want {
                    return None;
                }
                *slot = want;
            }
        }
    }
    Some(binding)
}

fn flag(flags: &[bool], index: u8) -> bool {
    flags.get(usize::from(index)).copied().unwrap_or(false)
}

fn clear(flags: &mut [bool], index: u8) {
    if let Some(f) = flags.get_mut(usize::from(index)) {
        *f = false;
    }
}
