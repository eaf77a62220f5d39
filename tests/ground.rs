//! Grounding: static folding, reachability pruning, linear expressions, goals and metric.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use gotcha_core::ground::{GroundError, Grounder};
use gotcha_core::num::Fixed;
use gotcha_core::pddl::{Domain, Problem};
use gotcha_core::task::{AT_END, AT_START, GroundAction, NumOp, Sign, Task};

fn read(rel: &str) -> String {
    std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)).unwrap()
}

type Grounded<'s> = (Box<Domain<'s>>, Box<Problem<'s>>, Result<Box<Task>, GroundError>);

/// Parses (which must succeed) and grounds.
fn grounded<'s>(domain: &'s str, problem: &'s str) -> Grounded<'s> {
    let mut d = Box::new(Domain::new());
    d.parse(domain).unwrap();
    let mut p = Box::new(Problem::new());
    p.parse(problem, &d).unwrap();
    let mut t: Box<Task> = gotcha_hosted::boxed();
    let result = gotcha_hosted::boxed::<Grounder>().ground(&d, &p, &mut t).map(|()| t);
    (d, p, result)
}

fn ground(domain: &str, problem: &str) -> Result<Box<Task>, GroundError> {
    grounded(domain, problem).2
}

/// The ground action of `schema` (an index) with these argument names, found through the problem.
fn find<'t>(t: &'t Task, d: &Domain<'_>, p: &Problem<'_>, name: &str, args: &[&str]) -> &'t GroundAction {
    let schema = d.actions.find(name).unwrap() as u8;
    t.actions
        .iter()
        .find(|a| {
            a.schema == schema && a.args.of(&t.args).iter().map(|&o| p.object_name(d, o)).eq(args.iter().copied())
        })
        .unwrap_or_else(|| panic!("no ground {name} {args:?}"))
}

fn n(s: &str) -> Fixed {
    Fixed::parse(s).unwrap()
}

#[test]
fn seed_folds_path_planner_values_into_constants() {
    let (ds, ps) = (read("domains/rover/domain.pddl"), read("domains/rover/seed.pddl"));
    let (d, p, t) = grounded(&ds, &ps);
    let t = t.unwrap();
    // 3 waypoints fully connected: 6 moves; 6 PTU moves; pictures and sends only of the two goals' files
    // at their places and headings (goal relevance: not 2 files x 3 waypoints x 3 headings).
    let count = |name: &str| t.actions.iter().filter(|a| a.schema == d.actions.find(name).unwrap() as u8).count();
    assert_eq!(
        (
            count("robotbase_goingto"),
            count("ptu_pointingat"),
            count("camera_takingpicture"),
            count("communication_communicating")
        ),
        (6, 6, 2, 2)
    );
    assert_eq!(t.vars.len(), 1, "only the battery changes; path-planner values are static");
    let go = find(&t, &d, &p, "robotbase_goingto", &["r1", "w0-0", "w4-5"]);
    let values = &t.init_values;
    assert_eq!(t.eval(go.duration[0], values, Fixed::ZERO), Some(n("90")));
    assert_eq!(t.eval(go.duration[1], values, Fixed::ZERO), Some(n("90")), "(= ?duration ...) bounds both ends");
    // (>= (battery ?r) (pathplanner_battery ?from ?to)) -> battery - 9 >= 0
    let cond = go.num_pre[AT_START].of(&t.conditions)[0];
    assert_eq!(cond.sign, Sign::NonNegative);
    assert_eq!(t.eval(cond.expr, values, Fixed::ZERO), Some(n("91")));
    // (decrease (battery ?r) 9) -> battery += -9 at start
    let eff = go.num_eff[0].of(&t.effects)[0];
    assert_eq!((eff.op, t.eval(eff.value, values, Fixed::ZERO)), (NumOp::Increase, Some(n("-9"))));
    assert_eq!(go.pre[AT_START].len, 2, "robot_at and robot_stopped; connected is static");
    assert_eq!((go.add[1].len, go.del[0].len), (2, 2));
    // The metric: total-time + 500 * is-violated(g0).
    assert_eq!((t.metric.per_time, t.preferences[0].penalty), (Fixed::ONE, n("500")));
    assert!(t.preferences[0].reachable);
    t.validate().unwrap();
}

#[test]
fn rovers_recharge_has_a_state_dependent_duration_and_a_duration_dependent_effect() {
    let dir = "tests/bench/ipc2002/rovers-time";
    let (ds, ps) = (read(&format!("{dir}/domain.pddl")), read(&format!("{dir}/instances/instance-1.pddl")));
    let (d, _, t) = grounded(&ds, &ps);
    let t = t.unwrap();
    let schema = d.actions.find("recharge").unwrap() as u8;
    let recharge = t.actions.iter().find(|a| a.schema == schema).unwrap();
    // (/ (- 80 (energy rover0)) 11) with energy 50 at the start: 30/11.
    let mut values = t.init_values.clone();
    assert_eq!(t.eval(recharge.duration[0], &values, Fixed::ZERO), Some(n("2.727273")));
    values[0] = Some(n("80"));
    assert_eq!(t.eval(recharge.duration[0], &values, Fixed::ZERO), Some(n("0")));
    // (increase (energy ?x) (* ?duration 11)) at end.
    let eff = recharge.num_eff[1].of(&t.effects)[0];
    assert_eq!(t.eval(eff.value, &values, n("2")), Some(n("22")));
    assert!(recharge.num_eff[0].of(&t.effects).is_empty());
    assert_eq!(recharge.pre[AT_END].len, 0);
}

const TINY: &str = "(define (domain tiny) (:requirements :typing :fluents :durative-actions)
  (:types place)
  (:predicates (at ?p - place) (link ?a ?b - place) (goal-only))
  (:functions (f) (g))
  (:durative-action go :parameters (?a ?b - place)
    :duration (= ?duration 2)
    :condition (and (at start (at ?a)) (at start (link ?a ?b)))
    :effect (and (at start (not (at ?a))) (at end (at ?b)) (at end (increase (f) 1)))))";

#[test]
fn unreachable_instances_are_pruned_and_an_unreachable_goal_stays_a_fact() {
    let problem = "(define (problem p) (:domain tiny) (:objects a b c d - place)
      (:init (at a) (link a b) (link b a) (link c d) (= (f) 0))
      (:goal (and (at b) (goal-only))))";
    let t = ground(TINY, problem).unwrap();
    // c and d are linked but never reached: only a->b and b->a remain.
    assert_eq!(t.actions.len(), 2);
    assert_eq!(t.goal.len, 2);
    let goal_only = t.goal.of(&t.lits)[1].fact();
    assert!(!t.init.contains(goal_only));
    let adds = |a: &GroundAction| {
        [a.add[0], a.add[1]].into_iter().flat_map(|s| s.of(&t.lits)).map(|l| l.fact()).collect::<Vec<_>>()
    };
    assert!(t.actions.iter().all(|a| !adds(a).contains(&goal_only)));
}

#[test]
fn a_product_of_state_variables_is_reported_not_approximated() {
    let domain = TINY.replace("(increase (f) 1)", "(increase (f) (* (f) (g)))");
    let domain = domain.replace("(at end (at ?b))", "(at end (at ?b)) (at end (increase (g) 1))");
    let problem = "(define (problem p) (:domain tiny) (:objects a b - place)
      (:init (at a) (link a b) (= (f) 1) (= (g) 1)) (:goal (at b)))";
    assert_eq!(ground(&domain, problem).unwrap_err(), GroundError::NonLinear { schema: 0 });
}

#[test]
fn timed_literals_make_a_predicate_dynamic_and_are_sorted() {
    let domain = TINY
        .replace("(goal-only))", "(goal-only) (visible))")
        .replace("(at start (link ?a ?b)))", "(at start (link ?a ?b)) (over all (visible)))");
    let problem = "(define (problem p) (:domain tiny) (:objects a b - place)
      (:init (at a) (link a b) (= (f) 0) (at 200 (not (visible))) (at 150 (visible))) (:goal (at b)))";
    let t = ground(&domain, problem).unwrap();
    let times: Vec<String> = t.timed.iter().map(|x| format!("{} {}", x.at, x.lit.positive())).collect();
    assert_eq!(times, ["150 true", "200 false"]);
    let go = &t.actions[0];
    assert_eq!(go.pre[1].of(&t.lits), &[t.timed[0].lit], "over all (visible) is a condition on the timed fact");
}

/// A lock (required, taken and given back by the same action, and changed by nothing else) makes no
/// action relevant by giving it back; a predicate that another action takes is no lock.
#[test]
fn goal_relevance_discounts_giving_back_only_a_true_lock() {
    let domain = |spoil: &str| {
        format!(
            "(define (domain locks) (:requirements :strips :typing :durative-actions)
      (:types thing) (:predicates (free) (done ?x - thing) (spoiled))
      (:durative-action work :parameters (?x - thing) :duration (= ?duration 5)
        :condition (at start (free))
        :effect (and (at start (not (free))) (at end (free)) (at end (done ?x)))) {spoil})"
        )
    };
    let works = |t: &Task, d: &Domain<'_>, p: &Problem<'_>| -> Vec<String> {
        let work = d.actions.find("work").unwrap() as u8;
        let of = |a: &GroundAction| p.object_name(d, a.args.of(&t.args)[0]).to_string();
        t.actions.iter().filter(|a| a.schema == work).map(of).collect()
    };
    let lock = domain("");
    let problem = "(define (problem p) (:domain locks) (:objects a b - thing) (:init (free)) (:goal (done a)))";
    let (d, p, t) = grounded(&lock, problem);
    assert_eq!(works(&t.unwrap(), &d, &p), ["a"], "work b only gives the lock back");
    let taken = domain("(:action spoil :parameters () :precondition (and) :effect (and (spoiled) (not (free))))");
    let problem = "(define (problem p) (:domain locks) (:objects a b - thing) (:init (free))
      (:goal (and (spoiled) (free))))";
    let (d, p, t) = grounded(&taken, problem);
    assert_eq!(works(&t.unwrap(), &d, &p), ["a", "b"], "giving `free` back after `spoil` serves the goal");
}

#[test]
fn parameters_range_over_their_types_objects_past_the_first_64_and_only_relevant_bindings() {
    let domain = "(define (domain d) (:requirements :strips :typing)
        (:types a b - thing)
        (:predicates (touched ?x - thing) (given ?x - thing ?y - thing))
        (:action touch :parameters (?x - b) :effect (touched ?x))
        (:action give :parameters (?x - thing ?y - a) :effect (given ?x ?y)))";
    // Seventy objects, even ones of type a and odd ones of type b: the sets span two 64-bit words.
    let objects: String = (0..70).map(|i| format!("o{i} - {} ", if i % 2 == 0 { "a" } else { "b" })).collect();
    let problem = format!(
        "(define (problem p) (:domain d) (:objects {objects}) (:init)
         (:goal (and (touched o3) (touched o69) (touched o64) (given o65 o2) (given o1 o67))))"
    );
    let (d, p, t) = grounded(domain, &problem);
    let t = t.unwrap();
    let args = |schema: &str| -> Vec<Vec<&str>> {
        let schema = d.actions.find(schema).unwrap() as u8;
        let mut out: Vec<Vec<&str>> = t
            .actions
            .iter()
            .filter(|a| a.schema == schema)
            .map(|a| a.args.of(&t.args).iter().map(|&o| p.object_name(&d, o)).collect())
            .collect();
        out.sort();
        out
    };
    // o64 is of type a, which `touch` does not take; o67 is of type b, which `give`'s second does not.
    assert_eq!(args("touch"), [["o3"], ["o69"]]);
    assert_eq!(args("give"), [["o65", "o2"]]);
}
