//! The Planning Reactor's model of a domain: how goals, observations and the real state become a PDDL
//! problem. The rule is declared per domain in a small text (`domains/rover/reactor.txt`), not
//! hard-coded (paper section 4.2: "this is totally domain-dependent"):
//!
//! ```text
//! goal     Mission Communicating mission_communicating   # a goal token's value is this atom
//! observe  RobotBase At (robot_at r1 $0) (robot_stopped r1)
//! relevant robot_at ptu_at
//! new      file (file_empty $0)
//! external connected pathplanner_time pathplanner_battery ptu_time
//! estimate 60 connected pathplanner_time pathplanner_battery
//! ```
//!
//! - `goal TIMELINE STATE PREDICATE`: a goal `STATE(a, b, c)` posted on `TIMELINE` asks for
//!   `(PREDICATE a b c)`.
//! - `observe TIMELINE STATE ATOM...`: observing `STATE(x)` on `TIMELINE` means these atoms hold (`$N` is
//!   argument N); each replaces the world's atoms of its predicate that agree with it on its constant
//!   arguments (`(robot_at r1 w4-0)` replaces `(robot_at r1 w4-5)`). An atom may also be a fluent's
//!   value, `(= (battery r1) $0)`: observing `Level(87)` sets it to 87.
//! - `relevant PREDICATE...`: the objects these facts mention are always in the problem, with the goals'
//!   objects; a fact or value of the world is written only when all its objects are in it.
//! - `new TYPE ATOM...`: what holds of an object of `TYPE` the world meets for the first time in a goal.
//! - `external NAME...`: predicates and functions the platform evaluates (the path planner) for every
//!   tuple of objects of their parameter types in the problem.
//! - `estimate SECONDS NAME...`: sufficient planning (paper section 4.6) for these externals. Only their
//!   tuples whose first object is one of a `relevant` fact (a drive from where the rover is) are
//!   evaluated exactly when a problem is written; the others get the platform's optimistic estimate
//!   ([`crate::port::ExternalFunctions::estimate`]). A plan step that uses an estimate is refined, its
//!   values evaluated exactly, once its earliest start is within `SECONDS`, and always before it is
//!   dispatched; a value that differs from its estimate re-plans.
//!
//! `#` starts a comment. Names borrow the text.

use crate::limits::{Limit, MAX_ARITY, MAX_MODEL_ATOMS, MAX_MODEL_RULES};
use crate::pddl::Domain;
use crate::pddl::ast::{FunctionId, PredicateId, Span, TypeId};
use crate::time::Duration;
use crate::value::Name;
use core::fmt;
use heapless::Vec;

/// Why a model could not be read. Lines are 1-based.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[non_exhaustive]
pub enum ModelError {
    /// A line that is not one of the rules, or lacks a field.
    Syntax {
        line: u32,
    },
    /// A predicate, function or type the domain does not declare.
    Unknown {
        line: u32,
    },
    /// An atom with the wrong number of arguments, or `$N` past the value's arguments.
    Arity {
        line: u32,
    },
    LimitReached(Limit),
    /// `estimate` names something no `external` line declares before it.
    NotExternal {
        line: u32,
    },
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::Syntax { line } => {
                write!(f, "line {line}: expected goal, observe, relevant, new, external or estimate")
            }
            ModelError::Unknown { line } => write!(f, "line {line}: the domain has no such name"),
            ModelError::Arity { line } => write!(f, "line {line}: wrong number of arguments"),
            ModelError::LimitReached(l) => write!(f, "capacity exceeded: {l}"),
            ModelError::NotExternal { line } => write!(f, "line {line}: estimated but not declared external"),
        }
    }
}

/// An argument of a template atom.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Slot<'s> {
    /// `$N`: the value's argument N.
    Arg(u8),
    Object(&'s str),
}

/// An atom `(p a $0)`, or a fluent's value `(= (f a) $0)`, with holes for a value's arguments.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Template<'s> {
    /// The predicate's index, or the function's when `value` is set.
    pub head: u8,
    pub args: Vec<Slot<'s>, MAX_ARITY>,
    /// The fluent's value (a number, or `$N` read as one).
    pub value: Option<Slot<'s>>,
}

impl Template<'_> {
    pub fn predicate(&self) -> Option<PredicateId> {
        self.value.is_none().then_some(PredicateId(self.head))
    }
}

/// `$N` or a name.
fn slot(word: &str, line: u32) -> Result<Slot<'_>, ModelError> {
    match word.strip_prefix('$') {
        Some(n) => Ok(Slot::Arg(n.parse().map_err(|_| ModelError::Syntax { line })?)),
        None => Ok(Slot::Object(word)),
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct GoalRule<'s> {
    pub timeline: &'s str,
    pub state: &'s str,
    pub predicate: PredicateId,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct ObserveRule<'s> {
    pub timeline: &'s str,
    pub state: &'s str,
    /// Its atoms in [`Model::atoms`].
    pub atoms: Span,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct NewRule {
    pub ty: TypeId,
    pub atoms: Span,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum External {
    Predicate(PredicateId),
    Function(FunctionId),
}

/// A parsed model.
#[derive(Clone, PartialEq, Eq, Debug, Default)]
pub struct Model<'s> {
    pub goals: Vec<GoalRule<'s>, MAX_MODEL_RULES>,
    pub observe: Vec<ObserveRule<'s>, MAX_MODEL_RULES>,
    pub relevant: Vec<PredicateId, MAX_MODEL_RULES>,
    pub new: Vec<NewRule, MAX_MODEL_RULES>,
    pub externals: Vec<External, MAX_MODEL_RULES>,
    /// The externals planned with estimates, and how long before a step's earliest start it is refined.
    pub estimated: Vec<External, MAX_MODEL_RULES>,
    pub refine: Duration,
    pub atoms: Vec<Template<'s>, MAX_MODEL_ATOMS>,
}

impl<'s> Model<'s> {
    /// Reads a model (see the module documentation) against `domain`.
    ///
    /// # Errors
    /// [`ModelError`] naming the line.
    pub fn parse(text: &'s str, domain: &Domain<'_>) -> Result<Self, ModelError> {
        let mut m = Model::default();
        for (n, raw) in text.lines().enumerate() {
            let line = u32::try_from(n + 1).unwrap_or(u32::MAX);
            let content = raw.split('#').next().unwrap_or_default().trim();
            let Some((keyword, rest)) = content.split_once(char::is_whitespace) else {
                if content.is_empty() {
                    continue;
                }
                return Err(ModelError::Syntax { line });
            };
            let predicate = |name: &str| {
                domain.predicates.find(name).map(|i| PredicateId(i as u8)).ok_or(ModelError::Unknown { line })
            };
            let mut words = rest.split_whitespace();
            match keyword {
                "goal" => {
                    let (Some(timeline), Some(state), Some(p), None) =
                        (words.next(), words.next(), words.next(), words.next())
                    else {
                        return Err(ModelError::Syntax { line });
                    };
                    m.goals.push(GoalRule { timeline, state, predicate: predicate(p)? }).map_err(full)?;
                }
                "observe" => {
                    let (head, atoms) = rest.split_at(rest.find('(').unwrap_or(rest.len()));
                    let mut head = head.split_whitespace();
                    let (Some(timeline), Some(state), None) = (head.next(), head.next(), head.next()) else {
                        return Err(ModelError::Syntax { line });
                    };
                    let atoms = m.templates(atoms, domain, line)?;
                    m.observe.push(ObserveRule { timeline, state, atoms }).map_err(full)?;
                }
                "relevant" => {
                    for p in words {
                        m.relevant.push(predicate(p)?).map_err(full)?;
                    }
                }
                "new" => {
                    let (head, atoms) = rest.split_at(rest.find('(').unwrap_or(rest.len()));
                    let mut head = head.split_whitespace();
                    let (Some(ty), None) = (head.next(), head.next()) else {
                        return Err(ModelError::Syntax { line });
                    };
                    let ty = domain.types.find(ty).map(|i| TypeId(i as u8)).ok_or(ModelError::Unknown { line })?;
                    let atoms = m.templates(atoms, domain, line)?;
                    m.new.push(NewRule { ty, atoms }).map_err(full)?;
                }
                "external" => {
                    for name in words {
                        m.externals.push(external(name, domain, line)?).map_err(full)?;
                    }
                }
                "estimate" => {
                    let seconds: i64 = words.next().and_then(|w| w.parse().ok()).ok_or(ModelError::Syntax { line })?;
                    m.refine = Duration::from_millis(seconds.saturating_mul(1000).max(0));
                    for name in words {
                        let e = external(name, domain, line)?;
                        if !m.externals.contains(&e) {
                            return Err(ModelError::NotExternal { line });
                        }
                        m.estimated.push(e).map_err(full)?;
                    }
                }
                _ => return Err(ModelError::Syntax { line }),
            }
        }
        Ok(m)
    }

    /// Reads `(p a $0) (= (f b) $1)` into the atom pool.
    fn templates(&mut self, text: &'s str, domain: &Domain<'_>, line: u32) -> Result<Span, ModelError> {
        let start = self.atoms.len() as u16;
        let syntax = ModelError::Syntax { line };
        let mut rest = text.trim();
        while !rest.is_empty() {
            let inner = rest.strip_prefix('(').ok_or(syntax)?.trim_start();
            let (atom, value, after) = match inner.strip_prefix('=') {
                // `(= (f args) value)`
                Some(fluent) => {
                    let fluent = fluent.trim_start().strip_prefix('(').ok_or(syntax)?;
                    let (atom, after) = fluent.split_once(')').ok_or(syntax)?;
                    let (value, after) = after.split_once(')').ok_or(syntax)?;
                    let mut value = value.split_whitespace();
                    let (Some(v), None) = (value.next(), value.next()) else { return Err(syntax) };
                    (atom, Some(slot(v, line)?), after)
                }
                None => {
                    let (atom, after) = inner.split_once(')').ok_or(syntax)?;
                    (atom, None, after)
                }
            };
            rest = after.trim_start();
            let mut words = atom.split_whitespace();
            let name = words.next().ok_or(syntax)?;
            let (head, arity) = match value {
                None => {
                    let p = domain.predicates.find(name).ok_or(ModelError::Unknown { line })?;
                    (p as u8, domain.predicate_params(PredicateId(p as u8)).len())
                }
                Some(_) => {
                    let f = domain.functions.find(name).ok_or(ModelError::Unknown { line })?;
                    (f as u8, domain.function_params(FunctionId(f as u8)).len())
                }
            };
            let mut args = Vec::new();
            for w in words {
                args.push(slot(w, line)?).map_err(|_| ModelError::Arity { line })?;
            }
            if args.len() != arity {
                return Err(ModelError::Arity { line });
            }
            let template = Template { head, args, value };
            self.atoms.push(template).map_err(|_| ModelError::LimitReached(Limit::ModelAtoms))?;
        }
        Ok(Span { start, len: self.atoms.len() as u16 - start })
    }

    /// The atoms of a rule.
    pub fn atoms_of(&self, span: Span) -> &[Template<'s>] {
        span.of(&self.atoms)
    }

    /// The goal rule for a value `state` on `timeline`.
    pub fn goal_rule(&self, timeline: &Name, state: &Name) -> Option<&GoalRule<'s>> {
        self.goals.iter().find(|g| timeline.is(g.timeline) && state.is(g.state))
    }

    /// The observation rule for `state` on `timeline` (names compared as bytes: looked up for every
    /// observation).
    pub fn observe_rule(&self, timeline: &Name, state: &Name) -> Option<&ObserveRule<'s>> {
        self.observe.iter().find(|o| timeline.is(o.timeline) && state.is(o.state))
    }
}

/// The predicate or function `name`.
fn external(name: &str, domain: &Domain<'_>, line: u32) -> Result<External, ModelError> {
    match (domain.predicates.find(name), domain.functions.find(name)) {
        (Some(p), _) => Ok(External::Predicate(PredicateId(p as u8))),
        (None, Some(f)) => Ok(External::Function(FunctionId(f as u8))),
        (None, None) => Err(ModelError::Unknown { line }),
    }
}

/// A full rule table.
fn full<E>(_: E) -> ModelError {
    ModelError::LimitReached(Limit::ModelRules)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pddl::Domain;

    fn n(text: &str) -> Name {
        Name::new(text).unwrap()
    }

    const DOMAIN: &str = "(define (domain d) (:types robot place)
        (:predicates (at ?r - robot ?p - place) (stopped ?r - robot) (done ?p - place))
        (:functions (cost ?a - place ?b - place)))";

    #[test]
    fn a_model_resolves_its_names() {
        let mut d = Domain::default();
        d.parse(DOMAIN).unwrap();
        let text = "goal Mission Done done\n# comment\nobserve Base At (at r1 $0) (stopped r1)\n\
                    relevant at\nnew place (done $0)\nexternal cost stopped\n";
        let m = Model::parse(text, &d).unwrap();
        assert_eq!(m.goal_rule(&n("mission"), &n("DONE")).map(|g| g.predicate), Some(PredicateId(2)));
        let o = m.observe_rule(&n("Base"), &n("At")).unwrap();
        let atoms = m.atoms_of(o.atoms);
        assert_eq!(atoms.len(), 2);
        assert_eq!(atoms[0].args.as_slice(), &[Slot::Object("r1"), Slot::Arg(0)]);
        assert_eq!(atoms[0].predicate(), Some(PredicateId(0)));
        let text = "observe Power Level (= (cost a b) $0) (stopped r1)\n";
        let power = Model::parse(text, &d).unwrap();
        let atoms = power.atoms_of(power.observe_rule(&n("Power"), &n("Level")).unwrap().atoms);
        assert_eq!((atoms[0].head, atoms[0].value, atoms[0].predicate()), (0, Some(Slot::Arg(0)), None));
        assert_eq!(atoms[1].predicate(), Some(PredicateId(1)));
        assert_eq!(m.relevant.as_slice(), &[PredicateId(0)]);
        assert_eq!(m.new[0].ty, TypeId(2));
        assert_eq!(m.externals.as_slice(), &[External::Function(FunctionId(0)), External::Predicate(PredicateId(1))]);
        assert!(m.estimated.is_empty());
        let sufficient = Model::parse("external cost stopped\nestimate 45 cost\n", &d).unwrap();
        assert_eq!(sufficient.estimated.as_slice(), &[External::Function(FunctionId(0))]);
        assert_eq!(sufficient.refine, Duration::from_millis(45_000));
    }

    #[test]
    fn bad_models_name_the_line() {
        let mut d = Domain::default();
        d.parse(DOMAIN).unwrap();
        assert_eq!(Model::parse("\nfoo bar\n", &d), Err(ModelError::Syntax { line: 2 }));
        assert_eq!(Model::parse("goal M S nope\n", &d), Err(ModelError::Unknown { line: 1 }));
        assert_eq!(Model::parse("observe B At (at r1)\n", &d), Err(ModelError::Arity { line: 1 }));
        assert_eq!(Model::parse("observe B At (at r1 $0\n", &d), Err(ModelError::Syntax { line: 1 }));
        assert_eq!(Model::parse("new robot (stopped $x)\n", &d), Err(ModelError::Syntax { line: 1 }));
        assert_eq!(Model::parse("external nothing\n", &d), Err(ModelError::Unknown { line: 1 }));
        assert_eq!(Model::parse("observe P L (= (cost a) $0)\n", &d), Err(ModelError::Arity { line: 1 }));
        assert_eq!(Model::parse("observe P L (= (cost a b) $0 1)\n", &d), Err(ModelError::Syntax { line: 1 }));
        assert_eq!(Model::parse("observe P L (= (nope a b) 1)\n", &d), Err(ModelError::Unknown { line: 1 }));
        assert_eq!(Model::parse("estimate 60 cost\n", &d), Err(ModelError::NotExternal { line: 1 }));
        assert_eq!(Model::parse("external cost\nestimate cost\n", &d), Err(ModelError::Syntax { line: 2 }));
    }
}
