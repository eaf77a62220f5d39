//! The planner end to end: every plan is checked by the independent validator, and the metric it
//! computes must be the planner's.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use gotcha_core::num::Fixed;
use gotcha_core::pddl::{Domain, Problem};
use gotcha_core::plan::Plan;
use gotcha_core::plan::search::Outcome;
use gotcha_core::plan::validate::{Validator, validate};
use gotcha_hosted::planning::{self, Options};
use std::time::Duration;

fn read(rel: &str) -> String {
    std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)).unwrap()
}

/// What a test learns from one planning run.
struct Planned {
    text: String,
    plan: Plan,
    metric: Fixed,
    outcome: Option<Outcome>,
    violated: usize,
}

/// Plans until the search ends (`first`: until the first plan), then validates.
fn plan(domain: &str, problem: &str, first: bool) -> Option<Planned> {
    search(domain, problem, first).ok()
}

/// How a search that found no plan ended (`None`: it ran out of time).
fn no_plan(domain: &str, problem: &str) -> Option<Outcome> {
    match search(domain, problem, false) {
        Ok(r) => panic!("a plan where none was expected:\n{}", r.text),
        Err(outcome) => outcome,
    }
}

/// Plans as [`plan`] does; without a plan, how the search ended.
fn search(domain: &str, problem: &str, first: bool) -> Result<Planned, Option<Outcome>> {
    let mut d = Box::new(Domain::new());
    d.parse(domain).unwrap();
    let mut p = Box::new(Problem::new());
    p.parse(problem, &d).unwrap();
    let options = Options { time_limit: Duration::from_secs(120), first, ..Options::default() };
    let run = planning::run(&d, &p, options).unwrap();
    let Some((plan, metric)) = run.best else { return Err(run.outcome) };
    let report = validate(&d, &p, &plan, &mut gotcha_hosted::boxed::<Validator>())
        .unwrap_or_else(|e| panic!("invalid plan: {}\n{}", e.display(&d, &p, &plan), plan.display(&d, &p)));
    // Without a :metric the planner minimises the makespan.
    assert_eq!(report.metric.unwrap_or(report.makespan.seconds()), metric, "the planner's metric is the validator's");
    let text = plan.display(&d, &p).to_string();
    Ok(Planned { text, plan, metric, outcome: run.outcome, violated: report.violated.len() })
}

/// Whether a validation result is a failure or a metric worse than `metric`.
fn fails_or_scores_worse<E>(result: &Result<gotcha_core::plan::validate::Report, E>, metric: Fixed) -> bool {
    match result {
        Err(_) => true,
        Ok(report) => report.metric.is_some_and(|m| m > metric),
    }
}

fn n(s: &str) -> Fixed {
    Fixed::parse(s).unwrap()
}

#[test]
fn on_board_seed_achieves_both_goals_with_the_optimal_metric() {
    let r = plan(&read("domains/rover/domain.pddl"), &read("domains/rover/seed.pddl"), false).unwrap();
    assert_eq!(r.outcome, Some(Outcome::Exhausted));
    // 70 + 2 + 40 + 2 + 5 on the critical path. A picture may start the instant the drive ends (its
    // position is an invariant, not an at-start read) and the next drive the instant it ends; only the
    // send, which reads the picture at its start, waits 1 ms.
    assert_eq!(r.metric, n("119.001"));
    assert_eq!(r.violated, 0);
    // Nothing redundant is left by polishing: without any one step the plan fails or scores worse.
    let (d, p) = (read("domains/rover/domain.pddl"), read("domains/rover/seed.pddl"));
    let mut dom = Box::new(Domain::new());
    dom.parse(&d).unwrap();
    let mut prob = Box::new(Problem::new());
    prob.parse(&p, &dom).unwrap();
    for i in 0..r.plan.steps.len() {
        let mut shorter = r.plan.clone();
        shorter.steps.remove(i);
        let report = validate(&dom, &prob, &shorter, &mut gotcha_hosted::boxed::<Validator>());
        assert!(fails_or_scores_worse(&report, r.metric), "step {i} is not needed:\n{}", r.text);
    }
    assert!(r.text.contains("(communication_communicating r1 f1 w4-5 h35-45) [5.000]"), "{}", r.text);
    assert!(r.text.contains("(communication_communicating r1 f2 w5-2 h55-45) [5.000]"), "{}", r.text);
}

#[test]
fn full_grid_seed_keeps_the_soft_goal_and_its_hard_variant_is_optimal() {
    let domain = read("tests/bench/gotcha/domain.pddl");
    let soft = plan(&domain, &read("tests/bench/gotcha/p00-seed.pddl"), false).unwrap();
    assert_eq!((soft.outcome, soft.metric, soft.violated), (Some(Outcome::Exhausted), n("119.001"), 0));
    let hard = plan(&domain, &read("tests/bench/gotcha/p00-seed-hard.pddl"), false).unwrap();
    assert_eq!((hard.outcome, hard.metric), (Some(Outcome::Exhausted), n("97.001")));
}

#[test]
fn first_instance_of_every_ipc_suite_is_solved_validly() {
    for suite in ["rovers-time-simple", "rovers-time", "satellite-time-simple", "satellite-time"] {
        let dir = format!("tests/bench/ipc2002/{suite}");
        let r = plan(&read(&format!("{dir}/domain.pddl")), &read(&format!("{dir}/instances/instance-1.pddl")), true);
        let r = r.unwrap_or_else(|| panic!("{suite} instance 1 unsolved"));
        assert!(!r.plan.steps.is_empty());
    }
}

#[test]
fn same_input_same_plan() {
    let (d, p) = (
        read("tests/bench/ipc2002/satellite-time/domain.pddl"),
        read("tests/bench/ipc2002/satellite-time/instances/instance-3.pddl"),
    );
    let a = plan(&d, &p, true).unwrap();
    let b = plan(&d, &p, true).unwrap();
    assert_eq!(a.text, b.text);
}

/// A window domain: sending needs the communication window, which opens at 150 and closes at 200.
const WINDOW_DOMAIN: &str = "(define (domain window) (:requirements :typing :durative-actions :timed-initial-literals)
  (:types file)
  (:predicates (visible) (taken ?f - file) (sent ?f - file))
  (:durative-action take :parameters (?f - file) :duration (= ?duration 10)
    :condition (at start (not (taken ?f))) :effect (at end (taken ?f)))
  (:durative-action send :parameters (?f - file) :duration (= ?duration 20)
    :condition (and (at start (taken ?f)) (over all (visible)))
    :effect (at end (sent ?f))))";

#[test]
fn an_action_waits_for_a_window_that_opens_later() {
    let problem = "(define (problem p) (:domain window) (:objects f1 f2 - file)
      (:init (at 150 (visible)) (at 200 (not (visible))))
      (:goal (and (sent f1) (sent f2))))";
    let r = plan(WINDOW_DOMAIN, problem, false).unwrap();
    for s in r.plan.steps.iter().filter(|s| s.action == 1) {
        assert!(s.start.0 > 150_000_000 && s.end().0 < 200_000_000, "{}", r.text);
    }
    // Nothing forbids two sends at once: both start 1 ms into the window and take 20 s.
    assert_eq!(r.metric, n("170.001"), "{}", r.text);
}

#[test]
fn a_window_too_short_makes_the_goal_unreachable() {
    let problem = "(define (problem p) (:domain window) (:objects f1 - file)
      (:init (at 150 (visible)) (at 160 (not (visible))))
      (:goal (sent f1)))";
    // Proven: the 20 s send fits no window, so `sent` is unreachable even in the relaxation.
    assert_eq!(no_plan(WINDOW_DOMAIN, problem), Some(Outcome::Unsolvable));
    // With a window long enough there is a plan.
    let wider = problem.replace("(at 160 (not (visible)))", "(at 171 (not (visible)))");
    assert!(plan(WINDOW_DOMAIN, &wider, false).is_some());
}

#[test]
fn a_soft_goal_the_battery_cannot_afford_is_dropped_and_the_hard_goal_kept() {
    // 9 units reach w4-5 (the hard goal); going on to w5-2 needs 4 more.
    let problem = read("domains/rover/seed.pddl").replace("(= (battery r1) 100)", "(= (battery r1) 10)");
    let r = plan(&read("domains/rover/domain.pddl"), &problem, false).unwrap();
    assert_eq!(r.violated, 1);
    assert!(r.text.contains("(communication_communicating r1 f1 w4-5 h35-45)"), "{}", r.text);
    assert!(!r.text.contains("f2"), "{}", r.text);
    // w0-0 -> w4-5 (90), picture (2), send (5) one separation later; plus the penalty.
    assert_eq!(r.metric, n("597.001"));
}

#[test]
fn a_hard_goal_the_battery_cannot_afford_has_no_plan() {
    let problem = read("domains/rover/seed.pddl").replace("(= (battery r1) 100)", "(= (battery r1) 8)");
    // The relaxation ignores what the drives spend, so nothing proves it: the search only says it
    // found none.
    assert_eq!(no_plan(&read("domains/rover/domain.pddl"), &problem), Some(Outcome::NotFound));
}

/// Required concurrency: the fuse can only be mended by the light of a match, which burns 8 s.
const MATCH_DOMAIN: &str = include_str!("data/cellar-domain.pddl");

#[test]
fn an_action_is_placed_inside_another_when_its_invariant_demands_it() {
    let problem = "(define (problem p) (:domain cellar) (:objects m1 - match f1 - fuse)
      (:init (unused m1) (handfree)) (:goal (mended f1)))";
    let r = plan(MATCH_DOMAIN, problem, false).unwrap();
    let light = r.plan.steps.iter().find(|s| s.action == 0).unwrap();
    let mend = r.plan.steps.iter().find(|s| s.action == 1).unwrap();
    assert!(light.start <= mend.start && mend.end() <= light.end(), "{}", r.text);
    assert_eq!(r.metric, n("8"), "{}", r.text);
}

#[test]
fn a_second_fuse_needs_a_second_match_when_one_light_is_too_short() {
    let problem = "(define (problem p) (:domain cellar) (:objects m1 m2 - match f1 f2 - fuse)
      (:init (unused m1) (unused m2) (handfree)) (:goal (and (mended f1) (mended f2))))";
    let r = plan(MATCH_DOMAIN, problem, false).unwrap();
    // One hand: the mends cannot overlap, and 5 + 5 s of mending does not fit one 8 s light.
    assert_eq!(r.plan.steps.iter().filter(|s| s.action == 0).count(), 2, "{}", r.text);
}

/// The handle springs back unless the door is open by the time it is released: the push must run
/// inside the turn, and the turn can only end after the push. Both depend on each other.
const DOOR_DOMAIN: &str = include_str!("data/door-domain.pddl");

#[test]
fn an_at_end_condition_is_met_by_an_action_placed_inside() {
    // The push needs the turn started; the turn can only end once the push has opened the door.
    let problem = "(define (problem p) (:domain door) (:objects d1 d2 - door) (:init)
      (:goal (and (through d1) (through d2))))";
    let r = plan(DOOR_DOMAIN, problem, false).unwrap();
    let turns: Vec<_> = r.plan.steps.iter().filter(|s| s.action == 0).collect();
    assert_eq!(turns.len(), 2, "{}", r.text);
    for turn in turns {
        let push = r.plan.steps.iter().find(|s| s.action == 1 && s.args == turn.args).unwrap();
        assert!(turn.start <= push.start && push.end() < turn.end(), "{}", r.text);
    }
    // Each door: the push as the turn starts (its invariant holds on the open interval), the walk one
    // epsilon after the push; both doors at once.
    assert_eq!(r.metric, n("3.001"), "{}", r.text);
}

#[test]
fn a_turn_that_leaves_the_facts_as_they_were_still_leaves_its_window() {
    // After the knob is turned and released the facts are those of the initial state; only the window
    // the turn held the knob in differs, and the door is opened inside it (a duplicate check on the
    // facts alone dropped that state).
    let knob = "(define (domain knob) (:requirements :durative-actions)
      (:predicates (closed) (turned) (open))
      (:durative-action turn :parameters () :duration (= ?duration 3)
        :condition (at start (closed))
        :effect (and (at start (turned)) (at end (not (turned)))))
      (:durative-action push :parameters () :duration (= ?duration 2)
        :condition (and (at start (closed)) (over all (turned)))
        :effect (and (at start (not (closed))) (at end (open)))))";
    let problem = "(define (problem p) (:domain knob) (:init (closed)) (:goal (open)))";
    let r = plan(knob, problem, false).unwrap();
    let (turn, push) = (&r.plan.steps[0], &r.plan.steps[1]);
    assert!(turn.start < push.start && push.end() <= turn.end(), "{}", r.text);
    assert_eq!(r.metric, n("3"), "{}", r.text);
}

#[test]
fn no_plan_is_called_unsolvable_unless_proven() {
    // Without the push no action ever opens the door: proven.
    let problem = "(define (problem p) (:domain door) (:objects d1 - door) (:init) (:goal (through d1)))";
    let no_push = DOOR_DOMAIN.replace(":effect (at end (open ?d))", ":effect (at end (turned ?d))");
    assert_ne!(no_push, DOOR_DOMAIN);
    assert_eq!(no_plan(&no_push, problem), Some(Outcome::Unsolvable));
    // Solvable: hold the switch while three lamps are lit, each lit inside the hold. The search holds
    // at most two at-end conditions open at once, so it finds none and proves nothing.
    let lamps = "(define (domain lamps) (:requirements :typing :durative-actions)
      (:types lamp) (:constants l1 l2 l3 - lamp)
      (:predicates (held) (lit ?l - lamp) (tested))
      (:durative-action hold :parameters () :duration (= ?duration 10)
        :condition (and (at end (lit l1)) (at end (lit l2)) (at end (lit l3)))
        :effect (and (at start (held)) (at end (not (held))) (at end (tested))))
      (:durative-action light :parameters (?l - lamp) :duration (= ?duration 1)
        :condition (over all (held))
        :effect (at end (lit ?l))))";
    let problem = "(define (problem p) (:domain lamps) (:init) (:goal (tested)))";
    assert_eq!(no_plan(lamps, problem), Some(Outcome::NotFound));
}

#[test]
fn a_longer_duration_is_taken_when_the_shortest_fits_no_window() {
    // The crossing must start while it is early (before 5) and end once it is late (from 10): 1 s,
    // its shortest, cannot, so it takes 10 s and 1 ms from 0.
    let bridge = "(define (domain bridge) (:requirements :durative-actions :timed-initial-literals)
      (:predicates (early) (late) (crossed))
      (:durative-action cross :parameters () :duration (and (>= ?duration 1) (<= ?duration 20))
        :condition (and (at start (early)) (at end (late)))
        :effect (at end (crossed))))";
    let problem = "(define (problem p) (:domain bridge) (:init (early) (at 5 (not (early))) (at 10 (late)))
      (:goal (crossed)))";
    let r = plan(bridge, problem, false).unwrap();
    assert_eq!(r.plan.steps.len(), 1, "{}", r.text);
    let cross = &r.plan.steps[0];
    assert!(cross.start.0 < 5_000_000 && cross.end().0 > 10_000_000, "{}", r.text);
    assert_eq!(r.metric, n("10.001"), "{}", r.text);
    // Late from 30: no duration up to 20 reaches it from before 5; the search says it found none.
    let too_late = problem.replace("(at 10 (late))", "(at 30 (late))");
    assert_eq!(no_plan(bridge, &too_late), Some(Outcome::NotFound));
}

#[test]
fn a_match_is_lit_late_when_the_hand_is_busy_until_then() {
    // One hand, three fuses, 5 s matches: the first match lights two mends (2 s each); a match lit at
    // its earliest (0) is out before the hand is free for the third, so one is lit after them.
    let matches = "(define (domain matches) (:requirements :typing :durative-actions)
      (:types match fuse)
      (:predicates (handfree) (unused ?m - match) (mended ?f - fuse) (light ?m - match))
      (:durative-action light_match :parameters (?m - match) :duration (= ?duration 5)
        :condition (at start (unused ?m))
        :effect (and (at start (not (unused ?m))) (at start (light ?m)) (at end (not (light ?m)))))
      (:durative-action mend_fuse :parameters (?f - fuse ?m - match) :duration (= ?duration 2)
        :condition (and (at start (handfree)) (over all (light ?m)))
        :effect (and (at start (not (handfree))) (at end (mended ?f)) (at end (handfree)))))";
    let problem = "(define (problem p) (:domain matches) (:objects m1 m2 m3 - match f1 f2 f3 - fuse)
      (:init (handfree) (unused m1) (unused m2) (unused m3)) (:goal (and (mended f1) (mended f2) (mended f3))))";
    let r = plan(matches, problem, false).unwrap();
    let lights: Vec<_> = r.plan.steps.iter().filter(|s| s.action == 0).collect();
    assert!(lights.iter().any(|l| l.start.0 > 0), "{}", r.text);
    for mend in r.plan.steps.iter().filter(|s| s.action == 1) {
        // Each mend inside the light of its own match (its second argument).
        let light = lights.iter().find(|l| l.args[0] == mend.args[1]).unwrap();
        assert!(light.start <= mend.start && mend.end() <= light.end(), "{}", r.text);
    }
}

/// Goal relevance (the grounder keeps only what can serve the goals) loses no plan: each domain below
/// is solvable only through an action that serves the goal indirectly (`tests/ground.rs` has the locks).
#[test]
fn goal_relevance_keeps_every_action_a_plan_needs() {
    // A negative condition makes the action that deletes its atom relevant.
    let gate = "(define (domain gate) (:requirements :strips :negative-preconditions)
      (:predicates (blocked) (through))
      (:action unblock :parameters () :precondition (and) :effect (not (blocked)))
      (:action pass :parameters () :precondition (not (blocked)) :effect (through)))";
    let problem = "(define (problem p) (:domain gate) (:init (blocked)) (:goal (through)))";
    let r = plan(gate, problem, false).unwrap();
    assert_eq!(r.plan.steps.len(), 2, "{}", r.text);
    // A numeric condition makes the actions that change its fluent relevant.
    let fuel = "(define (domain fuel) (:requirements :strips :fluents)
      (:predicates (arrived)) (:functions (fuel))
      (:action refuel :parameters () :precondition (and) :effect (increase (fuel) 5))
      (:action fly :parameters () :precondition (>= (fuel) 5) :effect (arrived)))";
    let problem = "(define (problem p) (:domain fuel) (:init (= (fuel) 0)) (:goal (arrived)))";
    let r = plan(fuel, problem, false).unwrap();
    assert_eq!(r.plan.steps.len(), 2, "{}", r.text);
}

#[test]
fn the_generated_ten_and_twenty_goal_missions_plan_validly() {
    // 20x20 grid, half the goals soft, communication windows as timed literals (tests/bench/gotcha).
    let domain = read("tests/bench/gotcha/domain.pddl");
    for (problem, goals) in [("p02-g10", 10), ("p03-g20", 20)] {
        let r = plan(&domain, &read(&format!("tests/bench/gotcha/{problem}.pddl")), true).unwrap();
        // Every hard goal is met (the validator's verdict) and soft ones too (half the goals are hard);
        // each goal achieved costs a picture and a transmission.
        let achieved = goals - r.violated;
        assert!(r.plan.steps.len() >= 2 * achieved, "{problem}: {}", r.text);
        assert!(achieved > goals / 2, "{problem}: only {achieved} of {goals} goals:\n{}", r.text);
    }
}

/// Vehicles of two kinds load a crate: `load`'s vehicle is `(either truck plane)`, and `:types` makes
/// `hovercraft` both a truck and a boat.
const EITHER_DOMAIN: &str = "(define (domain either) (:requirements :strips :typing :durative-actions)
  (:types truck plane boat place crate - object hovercraft - (either truck boat))
  (:predicates (at ?v - (either truck plane) ?p - place) (crate_at ?c - crate ?p - place)
               (in ?c - crate ?v - (either truck plane)) (docked ?b - boat) (floats ?b - boat))
  (:durative-action load
    :parameters (?c - crate ?v - (either truck plane) ?p - place)
    :duration (= ?duration 2)
    :condition (and (at start (crate_at ?c ?p)) (over all (at ?v ?p)))
    :effect (and (at start (not (crate_at ?c ?p))) (at end (in ?c ?v))))
  (:durative-action launch
    :parameters (?b - boat)
    :duration (= ?duration 1)
    :condition (at start (docked ?b))
    :effect (and (at start (not (docked ?b))) (at end (floats ?b)))))";

#[test]
fn either_types_take_an_object_of_any_of_their_members() {
    let domain = EITHER_DOMAIN;
    let problem = "(define (problem p) (:domain either)
      (:objects t1 - truck a1 - plane h1 - hovercraft p1 p2 - place c1 c2 c3 - crate)
      (:init (at t1 p1) (at a1 p2) (at h1 p1) (docked h1) (crate_at c1 p1) (crate_at c2 p2) (crate_at c3 p1))
      (:goal (and (in c1 t1) (in c2 a1) (in c3 h1) (floats h1))))";
    let r = plan(domain, problem, false).unwrap();
    assert!(r.text.contains("(load c2 a1 p2)"), "a plane is an (either truck plane):\n{}", r.text);
    assert!(r.text.contains("(load c3 h1 p1)"), "a hovercraft is a truck:\n{}", r.text);
    assert!(r.text.contains("(launch h1)"), "and a boat:\n{}", r.text);
    // The domain prints back as PDDL that reads the same.
    let mut d = Box::new(Domain::new());
    d.parse(domain).unwrap();
    let printed = d.to_string();
    assert!(printed.contains("hovercraft - (either truck boat)"), "{printed}");
    assert!(printed.contains("?v - (either truck plane)"), "{printed}");
    let mut again = Box::new(Domain::new());
    again.parse(&printed).unwrap_or_else(|e| panic!("{e:?}\n{printed}"));
    assert_eq!(again.to_string(), printed);
    // An object of another type is refused where the either type is wanted.
    let boat = problem.replace("h1 - hovercraft", "h1 - boat");
    let mut p = Box::new(Problem::new());
    assert!(p.parse(&boat, &d).is_err(), "a boat is no (either truck plane): (at h1 p1)");
}
