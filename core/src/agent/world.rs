//! The Planning Reactor's world: what it believes holds now, in names, and the PDDL problem it writes
//! from it (paper section 4.2): only the objects the goals and the current state mention, the world's
//! facts and values about them, the external functions evaluated for their tuples, the goals (hard, or
//! preferences with penalty `max_time + 50 * priority`) and the metric.

use super::model::{External, Model, Slot, Template};
use crate::limits::{
    Limit, MAX_ARITY, MAX_OBJECTS, MAX_PROBLEM_TEXT, MAX_REFINED, MAX_WORLD_FACTS, MAX_WORLD_OBJECTS, MAX_WORLD_TIMED,
    MAX_WORLD_VALUES,
};
use crate::num::Fixed;
use crate::pddl::ast::{FunctionId, ObjectId, PredicateId, TermKind, TypeId};
use crate::pddl::{Domain, Problem};
use crate::port::ExternalFunctions;
use crate::time::Time;
use crate::value::Name;
use core::fmt::Write;
use heapless::{String, Vec};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// An object of the world, by index.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug, Default, Serialize, Deserialize)]
pub struct Sym(pub u8);

#[derive(Clone, Copy, PartialEq, Eq, Debug, Serialize, Deserialize)]
pub struct Object {
    pub name: Name,
    pub ty: TypeId,
}

/// The platform's external functions, and the exact values of estimated ones refined so far.
pub struct Externals<'x> {
    pub functions: &'x mut dyn ExternalFunctions,
    pub refined: &'x Refined,
}

/// Exact values of estimated externals' tuples asked for when a plan step was refined, the newest
/// [`MAX_REFINED`]: a problem written after it carries them instead of the estimates, so that the
/// re-plan a refinement asks for sees the truth. `None`: undefined (false, no path).
#[derive(Clone, Debug, Default)]
pub struct Refined {
    values: Vec<(External, Ground, Option<Fixed>), MAX_REFINED>,
}

impl Refined {
    /// The exact value of `external` for `tuple`, if refined.
    pub fn get(&self, external: External, tuple: &Ground) -> Option<Option<Fixed>> {
        self.values.iter().find(|(e, g, _)| *e == external && g == tuple).map(|&(_, _, v)| v)
    }

    /// Keeps `value`, forgetting the oldest when full.
    pub fn insert(&mut self, external: External, tuple: Ground, value: Option<Fixed>) {
        self.values.retain(|(e, g, _)| !(*e == external && *g == tuple));
        if self.values.is_full() {
            self.values.remove(0);
        }
        let _ = self.values.push((external, tuple, value));
    }
}

/// A ground atom (a predicate's) or fluent (a function's) of the world.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, Default)]
pub struct Ground {
    pub head: u8,
    arity: u8,
    args: [Sym; MAX_ARITY],
}

impl Ground {
    /// # Errors
    /// [`Limit::Arity`].
    pub fn new(head: u8, args: &[Sym]) -> Result<Ground, Limit> {
        let mut g = Ground { head, arity: args.len() as u8, args: [Sym(0); MAX_ARITY] };
        g.args.get_mut(..args.len()).ok_or(Limit::Arity)?.copy_from_slice(args);
        Ok(g)
    }

    pub fn args(&self) -> &[Sym] {
        self.args.get(..usize::from(self.arity)).unwrap_or_default()
    }
}

/// As its head and used arguments (the checkpoint's encoding).
impl Serialize for Ground {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        (self.head, self.args()).serialize(s)
    }
}

impl<'de> Deserialize<'de> for Ground {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Ground, D::Error> {
        let (head, args) = <(u8, Vec<Sym, MAX_ARITY>)>::deserialize(d)?;
        Ground::new(head, &args).map_err(serde::de::Error::custom)
    }
}

/// A timed fact of the world (a communication window opening or closing), at an absolute time.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default, Serialize, Deserialize)]
pub struct Timed {
    pub at: Time,
    pub fact: Ground,
    pub positive: bool,
}

/// A goal as the problem writer sees it.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct ProblemGoal {
    pub fact: Ground,
    /// `None` for a hard goal, else the preference's penalty.
    pub penalty: Option<Fixed>,
    /// Names the preference `gN`.
    pub id: u16,
}

/// What the Planning Reactor believes holds now.
#[derive(Clone, PartialEq, Debug, Default, Serialize, Deserialize)]
pub struct World {
    pub objects: Vec<Object, MAX_WORLD_OBJECTS>,
    pub facts: Vec<Ground, MAX_WORLD_FACTS>,
    /// `(function, args)` fluents and their values.
    pub values: Vec<(Ground, Fixed), MAX_WORLD_VALUES>,
    /// Future timed facts, sorted by time.
    pub timed: Vec<Timed, MAX_WORLD_TIMED>,
}

// SAFETY: heapless containers are empty at length 0; every element type is integers and arrays of them.
unsafe impl crate::Zeroable for World {}

/// The problem text and, for each of its objects (domain constants first), the world's symbol.
pub struct Written<'a> {
    pub text: &'a mut String<MAX_PROBLEM_TEXT>,
    /// Index = the object's [`ObjectId`] in the parsed problem.
    pub objects: &'a mut Vec<Sym, MAX_OBJECTS>,
}

impl World {
    pub fn clear(&mut self) {
        self.objects.clear();
        self.facts.clear();
        self.values.clear();
        self.timed.clear();
    }

    /// The object called `name` (a `&str` or a [`Name`]).
    pub fn find(&self, name: impl AsRef<[u8]>) -> Option<Sym> {
        let name = name.as_ref();
        self.objects.iter().position(|o| o.name.is(name)).map(|i| Sym(i as u8))
    }

    pub fn name(&self, s: Sym) -> &str {
        self.objects.get(usize::from(s.0)).map_or("?", |o| o.name.as_str())
    }

    /// The object called `name`, added with type `ty` if the world does not know it yet. Whether it was
    /// new is the second field.
    ///
    /// # Errors
    /// [`Limit::WorldObjects`] or [`Limit::Name`].
    pub fn intern(&mut self, name: &str, ty: TypeId) -> Result<(Sym, bool), Limit> {
        if let Some(s) = self.find(name) {
            return Ok((s, false));
        }
        let s = Sym(self.objects.len() as u8);
        self.objects.push(Object { name: Name::new(name)?, ty }).map_err(|_| Limit::WorldObjects)?;
        Ok((s, true))
    }

    /// Loads `problem`'s objects, facts, values and timed literals (at absolute times: the problem's time
    /// 0 is the agent's). Its goals are not the world's business.
    ///
    /// # Errors
    /// A world capacity.
    pub fn load(&mut self, domain: &Domain<'_>, problem: &Problem<'_>) -> Result<(), Limit> {
        self.clear();
        for id in 0..problem.object_count() {
            let id = ObjectId(id as u16);
            self.intern(problem.object_name(domain, id), problem.object_type(domain, id))?;
        }
        let sym = |t: &crate::pddl::ast::Term, w: &World| match t.kind() {
            TermKind::Object(o) => w.find(problem.object_name(domain, o)).ok_or(Limit::WorldObjects),
            TermKind::Param(_) => Err(Limit::WorldObjects),
        };
        let ground = |head: u8, span: crate::pddl::ast::Span, w: &World| -> Result<Ground, Limit> {
            let mut args: Vec<Sym, MAX_ARITY> = Vec::new();
            for t in span.of(&problem.terms) {
                args.push(sym(t, w)?).map_err(|_| Limit::Arity)?;
            }
            Ground::new(head, &args)
        };
        for a in &problem.init {
            let g = ground(a.predicate.0, a.args, self)?;
            self.set(g, true)?;
        }
        for v in &problem.values {
            let g = ground(v.fluent.function.0, v.fluent.args, self)?;
            self.set_value(g, v.value)?;
        }
        for t in &problem.timed {
            let fact = ground(t.atom.predicate.0, t.atom.args, self)?;
            let timed = Timed { at: t.at, fact, positive: t.positive };
            let at = self.timed.iter().position(|x| x.at > t.at).unwrap_or(self.timed.len());
            self.timed.insert(at, timed).map_err(|_| Limit::WorldTimed)?;
        }
        Ok(())
    }

    pub fn holds(&self, fact: &Ground) -> bool {
        self.facts.contains(fact)
    }

    /// Makes `fact` true or false; whether that changed anything.
    ///
    /// # Errors
    /// [`Limit::WorldFacts`].
    pub fn set(&mut self, fact: Ground, value: bool) -> Result<bool, Limit> {
        match (self.facts.iter().position(|f| *f == fact), value) {
            (Some(i), false) => {
                self.facts.swap_remove(i);
                Ok(true)
            }
            (None, true) => self.facts.push(fact).map(|_| true).map_err(|_| Limit::WorldFacts),
            _ => Ok(false),
        }
    }

    pub fn value(&self, fluent: &Ground) -> Option<Fixed> {
        self.values.iter().find(|(g, _)| g == fluent).map(|(_, v)| *v)
    }

    /// # Errors
    /// [`Limit::WorldValues`].
    pub fn set_value(&mut self, fluent: Ground, value: Fixed) -> Result<(), Limit> {
        match self.values.iter_mut().find(|(g, _)| *g == fluent) {
            Some((_, v)) => *v = value,
            None => self.values.push((fluent, value)).map_err(|_| Limit::WorldValues)?,
        }
        Ok(())
    }

    /// Applies the timed facts due at `now`; whether any changed the world.
    ///
    /// # Errors
    /// [`Limit::WorldFacts`].
    pub fn advance(&mut self, now: Time) -> Result<bool, Limit> {
        let mut changed = false;
        while let Some(t) = self.timed.first().copied().filter(|t| t.at <= now) {
            self.timed.remove(0);
            changed |= self.set(t.fact, t.positive)?;
        }
        Ok(changed)
    }

    /// The template's atom (or fluent) for a value's arguments, its objects interned with their
    /// parameter types.
    ///
    /// # Errors
    /// A `$N` past `args` ([`Limit::ValueArgs`]), or a world capacity.
    pub fn instantiate(&mut self, domain: &Domain<'_>, t: &Template<'_>, args: &[Name]) -> Result<Ground, Limit> {
        let params = match t.predicate() {
            Some(p) => domain.predicate_params(p),
            None => domain.function_params(FunctionId(t.head)),
        };
        let mut syms: Vec<Sym, MAX_ARITY> = Vec::new();
        for (i, slot) in t.args.iter().enumerate() {
            let ty = params.get(i).map_or(TypeId::OBJECT, |p| p.ty);
            syms.push(self.intern(fill(*slot, args)?, ty)?.0).map_err(|_| Limit::Arity)?;
        }
        Ground::new(t.head, &syms)
    }

    /// Makes the templates' atoms true and sets their fluents, replacing nothing (what a new object
    /// starts with).
    ///
    /// # Errors
    /// A world capacity, or a fluent's value that is not a number ([`Limit::ValueArgs`]).
    pub fn add(&mut self, domain: &Domain<'_>, templates: &[Template<'_>], args: &[Name]) -> Result<(), Limit> {
        for t in templates {
            let g = self.instantiate(domain, t, args)?;
            match t.value {
                Some(v) => self.set_value(g, Fixed::parse(fill(v, args)?).map_err(|_| Limit::ValueArgs)?)?,
                None => drop(self.set(g, true)?),
            }
        }
        Ok(())
    }

    /// Makes the atoms of an observation rule hold, each replacing the atoms of its predicate that agree
    /// with it on the template's constant arguments, and sets the fluents it gives; whether the world
    /// changed. A fluent's value that is not a number is ignored.
    ///
    /// # Errors
    /// A world capacity.
    pub fn observe(&mut self, domain: &Domain<'_>, templates: &[Template<'_>], args: &[Name]) -> Result<bool, Limit> {
        let mut changed = false;
        for t in templates {
            let atom = self.instantiate(domain, t, args)?;
            if let Some(v) = t.value {
                let Ok(value) = Fixed::parse(fill(v, args)?) else { continue };
                changed |= self.value(&atom) != Some(value);
                self.set_value(atom, value)?;
                continue;
            }
            let fixed = |f: &Ground| {
                f.head == atom.head
                    && t.args
                        .iter()
                        .zip(f.args().iter().zip(atom.args()))
                        .all(|(s, (a, b))| matches!(s, Slot::Arg(_)) || a == b)
            };
            let before = self.facts.len();
            self.facts.retain(|f| !fixed(f) || *f == atom);
            changed |= self.facts.len() != before;
            changed |= self.set(atom, true)?;
        }
        Ok(changed)
    }

    /// Writes the PDDL problem for `goals` from the world at `now` (the problem's time 0), and the symbol
    /// of each of its objects.
    ///
    /// # Errors
    /// [`Limit::ProblemText`] or [`Limit::Objects`].
    pub fn write_problem(
        &self,
        domain: &Domain<'_>,
        model: &Model<'_>,
        goals: &[ProblemGoal],
        externals: Externals<'_>,
        now: Time,
        out: Written<'_>,
    ) -> Result<(), Limit> {
        let (text, objects) = (out.text, out.objects);
        text.clear();
        objects.clear();
        // Domain constants come first in the problem's object ids; then the relevant objects.
        for (name, _) in domain.constants.iter() {
            objects.push(self.find(name).unwrap_or_default()).map_err(|_| Limit::Objects)?;
        }
        let constants = objects.len();
        let relevant = |s: Sym, objects: &mut Vec<Sym, MAX_OBJECTS>| {
            if !objects.contains(&s) {
                objects.push(s).map_err(|_| Limit::Objects)?;
            }
            Ok::<(), Limit>(())
        };
        for f in self.facts.iter().filter(|f| model.relevant.contains(&PredicateId(f.head))) {
            for &s in f.args() {
                relevant(s, objects)?;
            }
        }
        for g in goals {
            for &s in g.fact.args() {
                relevant(s, objects)?;
            }
        }
        // The order of the objects is the world's, so that the same state gives the same problem.
        if let Some(tail) = objects.get_mut(constants..) {
            tail.sort_unstable();
        }
        let inside = |f: &Ground, objects: &Vec<Sym, MAX_OBJECTS>| f.args().iter().all(|s| objects.contains(s));

        write!(text, "(define (problem online) (:domain {})\n(:objects", domain.name).map_err(full)?;
        for &s in objects.get(constants..).unwrap_or_default() {
            let ty = self.objects.get(usize::from(s.0)).map_or(TypeId::OBJECT, |o| o.ty);
            write!(text, " {} - {}", self.name(s), domain.type_name(ty)).map_err(full)?;
        }
        text.push_str(")\n(:init").map_err(full)?;
        for f in self.facts.iter().filter(|f| inside(f, objects)) {
            self.write_atom(text, domain.predicate_name(PredicateId(f.head)), f)?;
        }
        for (g, v) in self.values.iter().filter(|(g, _)| inside(g, objects)) {
            text.push_str(" (=").map_err(full)?;
            self.write_atom(text, domain.function_name(FunctionId(g.head)), g)?;
            write!(text, " {v})").map_err(full)?;
        }
        for t in self.timed.iter().filter(|t| t.at > now && inside(&t.fact, objects)) {
            write!(text, " (at {} ", t.at.since(now).seconds()).map_err(full)?;
            text.push_str(if t.positive { "" } else { "(not " }).map_err(full)?;
            self.write_atom(text, domain.predicate_name(PredicateId(t.fact.head)), &t.fact)?;
            text.push_str(if t.positive { ")" } else { "))" }).map_err(full)?;
        }
        let Externals { functions, refined } = externals;
        for &e in &model.externals {
            let tuples = objects.get(constants..).unwrap_or_default();
            self.write_external(
                domain,
                e,
                tuples,
                |g, names| {
                    if !model.estimated.contains(&e) || g.args().first().is_some_and(|&s| self.is_here(model, s)) {
                        functions.evaluate(names.0, names.1)
                    } else if let Some(exact) = refined.get(e, g) {
                        exact
                    } else {
                        functions.estimate(names.0, names.1)
                    }
                },
                text,
            )?;
        }
        text.push_str(")\n(:goal (and").map_err(full)?;
        for g in goals {
            let name = domain.predicate_name(PredicateId(g.fact.head));
            if g.penalty.is_some() {
                write!(text, " (preference g{}", g.id).map_err(full)?;
                self.write_atom(text, name, &g.fact)?;
                text.push(')').map_err(full)?;
            } else {
                self.write_atom(text, name, &g.fact)?;
            }
        }
        if goals.iter().all(|g| g.penalty.is_none()) {
            return text.push_str("))\n(:metric minimize (total-time)))\n").map_err(full);
        }
        text.push_str("))\n(:metric minimize (+ (total-time)").map_err(full)?;
        for g in goals {
            if let Some(p) = g.penalty {
                write!(text, " (* {p} (is-violated g{}))", g.id).map_err(full)?;
            }
        }
        text.push_str(")))\n").map_err(full)
    }

    /// ` (name a b)`.
    fn write_atom(&self, text: &mut String<MAX_PROBLEM_TEXT>, name: &str, g: &Ground) -> Result<(), Limit> {
        write!(text, " ({name}").map_err(full)?;
        for &s in g.args() {
            write!(text, " {}", self.name(s)).map_err(full)?;
        }
        text.push(')').map_err(full)
    }

    /// Whether `s` is an object of a `relevant` fact (where the rover and its PTU are): sufficient
    /// planning evaluates exactly the estimated externals of the tuples that start there.
    pub fn is_here(&self, model: &Model<'_>, s: Sym) -> bool {
        self.facts.iter().any(|f| model.relevant.contains(&PredicateId(f.head)) && f.args().contains(&s))
    }

    /// Writes an external predicate or function for every tuple of `objects` of its parameter types (an
    /// odometer over them), as `value` gives it (from the tuple and its (function, argument) names), when
    /// defined.
    fn write_external(
        &self,
        domain: &Domain<'_>,
        external: External,
        objects: &[Sym],
        mut value: impl FnMut(&Ground, (&str, &[&str])) -> Option<Fixed>,
        text: &mut String<MAX_PROBLEM_TEXT>,
    ) -> Result<(), Limit> {
        let (head, name, params) = match external {
            External::Predicate(p) => (p.0, domain.predicate_name(p), domain.predicate_params(p)),
            External::Function(f) => (f.0, domain.function_name(f), domain.function_params(f)),
        };
        let mut choices: Vec<Vec<Sym, MAX_WORLD_OBJECTS>, MAX_ARITY> = Vec::new();
        for p in params {
            let of_type = objects
                .iter()
                .copied()
                .filter(|s| self.objects.get(usize::from(s.0)).is_some_and(|o| domain.is_subtype(o.ty, p.ty)))
                .collect();
            choices.push(of_type).map_err(|_| Limit::Arity)?;
        }
        if choices.iter().any(|c| c.is_empty()) {
            return Ok(());
        }
        let mut at: Vec<usize, MAX_ARITY> = choices.iter().map(|_| 0).collect();
        // Each round advances the odometer by one; it has at most MAX_WORLD_OBJECTS^arity positions and
        // the text fills up long before a large one is exhausted.
        loop {
            let mut args: Vec<Sym, MAX_ARITY> = Vec::new();
            let mut names: Vec<&str, MAX_ARITY> = Vec::new();
            for (c, &i) in choices.iter().zip(&at) {
                let s = c.get(i).copied().unwrap_or_default();
                let _ = args.push(s);
                let _ = names.push(self.name(s));
            }
            let g = Ground::new(head, &args)?;
            if let Some(v) = value(&g, (name, &names)) {
                match external {
                    External::Predicate(_) if v != Fixed::ZERO => self.write_atom(text, name, &g)?,
                    External::Predicate(_) => {}
                    External::Function(_) => {
                        text.push_str(" (=").map_err(full)?;
                        self.write_atom(text, name, &g)?;
                        write!(text, " {v})").map_err(full)?;
                    }
                }
            }
            // Advance the odometer, last position fastest.
            let mut k = at.len();
            loop {
                let Some(k1) = k.checked_sub(1) else { return Ok(()) };
                k = k1;
                let (Some(i), Some(c)) = (at.get_mut(k), choices.get(k)) else { return Ok(()) };
                *i += 1;
                if *i < c.len() {
                    break;
                }
                *i = 0;
            }
        }
    }
}

/// The text of a template slot for a value's arguments.
fn fill<'a>(slot: Slot<'a>, args: &'a [Name]) -> Result<&'a str, Limit> {
    match slot {
        Slot::Arg(n) => args.get(usize::from(n)).map(Name::as_str).ok_or(Limit::ValueArgs),
        Slot::Object(o) => Ok(o),
    }
}

/// Writing past the end of the problem text.
fn full<E>(_: E) -> Limit {
    Limit::ProblemText
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::model::Model;

    const DOMAIN: &str = include_str!("../../../domains/rover/domain.pddl");
    const INITIAL: &str = include_str!("../../../domains/rover/initial.pddl");
    const MODEL: &str = include_str!("../../../domains/rover/reactor.txt");

    fn domain() -> Domain<'static> {
        let mut d = Domain::new();
        d.parse(DOMAIN).unwrap();
        d
    }

    /// The world of the rover's initial problem.
    fn world(d: &Domain<'static>) -> World {
        let mut p = Problem::new();
        p.parse(INITIAL, d).unwrap();
        let mut w = World::default();
        w.load(d, &p).unwrap();
        w
    }

    /// Straight-line grid numbers: 10 s per step between waypoints, 1 s between headings.
    struct Grid;

    impl ExternalFunctions for Grid {
        fn evaluate(&mut self, name: &str, args: &[&str]) -> Option<Fixed> {
            if args.first() == args.get(1) {
                return None;
            }
            Some(Fixed::from_int(match name {
                "pathplanner_time" => 10,
                "ptu_time" => 1,
                _ => 1,
            }))
        }
    }

    #[test]
    fn the_problem_holds_only_the_relevant_objects_and_their_external_values() {
        let d = domain();
        let model = Model::parse(MODEL, &d).unwrap();
        let w = &mut world(&d);
        // A waypoint the world knows but nothing refers to stays out of the problem.
        w.intern("w9-9", TypeId(2)).unwrap();
        let pred = |n: &str| d.predicates.find(n).unwrap() as u8;
        let (f1, _) = w.intern("f1", TypeId(4)).unwrap();
        let (w45, _) = w.intern("w4-5", TypeId(2)).unwrap();
        let (h, _) = w.intern("h35-45", TypeId(3)).unwrap();
        let goal = Ground::new(pred("mission_communicating"), &[f1, w45, h]).unwrap();
        let goals = [ProblemGoal { fact: goal, penalty: Some(Fixed::from_int(500)), id: 7 }];
        let (mut text, mut objects) = (String::new(), Vec::new());
        let out = Written { text: &mut text, objects: &mut objects };
        let refined = Refined::default();
        let externals = Externals { functions: &mut Grid, refined: &refined };
        w.write_problem(&d, &model, &goals, externals, Time::ZERO, out).unwrap();
        assert!(
            text.contains(
                "(:objects r1 - robot w0-0 - waypoint h0-0 - heading f1 - file w4-5 - waypoint h35-45 - heading)"
            ),
            "{text}"
        );
        assert!(!text.contains("w9-9"));
        assert!(text.contains("(connected w0-0 w4-5) (connected w4-5 w0-0)"), "{text}");
        assert!(text.contains("(= (pathplanner_time w0-0 w4-5) 10)"));
        assert!(text.contains("(= (ptu_time h35-45 h0-0) 1)"));
        assert!(text.contains("(preference g7 (mission_communicating f1 w4-5 h35-45))"));
        assert!(text.contains("(:metric minimize (+ (total-time) (* 500 (is-violated g7))))"));
        let mut parsed = Problem::new();
        parsed.parse(&text, &d).unwrap();
        assert_eq!(objects.len(), parsed.object_count());
        assert_eq!(w.name(objects[4]), "w4-5");
    }

    #[test]
    fn an_observation_replaces_what_it_contradicts_only() {
        let d = domain();
        let model = Model::parse(MODEL, &d).unwrap();
        let w = &mut world(&d);
        let rule = model.observe_rule(&Name::new("RobotBase").unwrap(), &Name::new("At").unwrap()).unwrap();
        let at = |w: &World, name: &str| {
            let s = [w.find("r1").unwrap(), w.find(name).unwrap()];
            w.holds(&Ground::new(d.predicates.find("robot_at").unwrap() as u8, &s).unwrap())
        };
        let same = [Name::new("w0-0").unwrap()];
        assert!(!w.observe(&d, model.atoms_of(rule.atoms), &same).unwrap(), "what the world expects changes nothing");
        let other = [Name::new("w4-0").unwrap()];
        let facts = w.facts.len();
        assert!(w.observe(&d, model.atoms_of(rule.atoms), &other).unwrap());
        assert!(at(w, "w4-0") && !at(w, "w0-0"));
        assert_eq!(w.facts.len(), facts, "one robot_at replaced by another, the rest untouched");
        assert_eq!(
            w.objects[usize::from(w.find("w4-0").unwrap().0)].ty,
            TypeId(2),
            "a new object gets its parameter's type"
        );
    }
}
