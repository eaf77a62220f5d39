//! The plan validator and the plan-text reader, on hand-written plans checked by reasoning.
//!
//! Every case also states what VAL (`Validate -t 0.001`) answers. With `GOTCHA_VAL=/path/to/Validate` in
//! the environment each case is run through it too and its verdict asserted, so the claims stay honest;
//! without it (CI) only gotcha's answers are checked. The few cases where VAL accepts what gotcha refuses
//! are gotcha's stricter rules, by design: happenings less than 1 ms apart must not interfere (VAL at
//! `-t 0.001` only groups happenings 0.1 ms apart), and a duration must be within 0.5 ms (VAL: < 1 ms).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use gotcha_core::limits::{Limit, MAX_PLAN_STEPS};
use gotcha_core::num::Fixed;
use gotcha_core::pddl::ast::PreferenceId;
use gotcha_core::pddl::{Domain, Problem};
use gotcha_core::plan::Plan;
use gotcha_core::plan::text::{PlanTextError, PlanTextErrorKind};
use gotcha_core::plan::validate::{Happening, Invalid, Report, Validator, validate, validate_by};
use gotcha_core::time::Time;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A domain and problem, as text and as files VAL can read.
struct Setup {
    name: &'static str,
    domain: String,
    problem: String,
    files: Option<(PathBuf, PathBuf)>,
}

fn files(name: &'static str, domain: &str, problem: &str) -> Setup {
    let (d, p) = (root().join(domain), root().join(problem));
    Setup {
        name,
        domain: std::fs::read_to_string(&d).unwrap(),
        problem: std::fs::read_to_string(&p).unwrap(),
        files: Some((d, p)),
    }
}

fn inline(name: &'static str, domain: &str, problem: &str) -> Setup {
    Setup { name, domain: domain.to_string(), problem: problem.to_string(), files: None }
}

fn seed() -> Setup {
    files("seed", "domains/rover/domain.pddl", "domains/rover/seed.pddl")
}

fn rovers1() -> Setup {
    let dir = "tests/bench/ipc2002/rovers-time";
    files("rovers1", &format!("{dir}/domain.pddl"), &format!("{dir}/instances/instance-1.pddl"))
}

fn satellite1() -> Setup {
    let dir = "tests/bench/ipc2002/satellite-time";
    files("satellite1", &format!("{dir}/domain.pddl"), &format!("{dir}/instances/instance-1.pddl"))
}

/// What VAL says about a plan.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Val {
    Valid,
    Invalid,
}

impl Setup {
    /// Parses the plan (which must succeed) and validates it; runs VAL too when `GOTCHA_VAL` is set.
    fn check(&self, plan: &str, val: Val) -> Result<Report, Invalid> {
        let result = self.check_by(plan, &[]);
        if let Ok(bin) = std::env::var("GOTCHA_VAL") {
            let said = self.val(&bin, plan);
            assert_eq!(said, val, "{}: VAL disagrees with the case's claim for\n{plan}", self.name);
        }
        result
    }

    /// Parses the plan (which must succeed) and validates it with goal deadlines (VAL has none), against
    /// the problem as parsed and as the Planning Reactor keeps it (without its names): both must agree.
    fn check_by(&self, plan: &str, deadlines: &[(u16, Time)]) -> Result<Report, Invalid> {
        let mut d = Box::new(Domain::new());
        d.parse(&self.domain).unwrap();
        let mut p = Box::new(Problem::new());
        p.parse(&self.problem, &d).unwrap();
        let plan_ast = Plan::parse(plan, &d, &p).unwrap_or_else(|e| panic!("{}: plan text: {e:?}", self.name));
        let mut scratch: Box<Validator> = gotcha_hosted::boxed();
        let result = validate_by(&d, &p, &plan_ast, deadlines, &mut scratch);
        let mut unnamed = Box::new(Problem::new());
        p.copy_unnamed(&mut unnamed);
        assert_eq!(unnamed.objects.len(), p.objects.len());
        assert!(unnamed.objects.iter().all(|(name, _)| name.is_empty()));
        assert_eq!(validate_by(&d, &unnamed, &plan_ast, deadlines, &mut scratch), result, "{}: unnamed", self.name);
        result
    }

    fn val(&self, bin: &str, plan: &str) -> Val {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        (self.name, plan).hash(&mut h);
        let dir = std::env::temp_dir().join(format!("gotcha-validate-{:016x}", h.finish()));
        std::fs::create_dir_all(&dir).unwrap();
        let (d, p) = self.files.clone().unwrap_or_else(|| {
            let (d, p) = (dir.join("domain.pddl"), dir.join("problem.pddl"));
            std::fs::write(&d, &self.domain).unwrap();
            std::fs::write(&p, &self.problem).unwrap();
            (d, p)
        });
        let plan_file = dir.join("plan.txt");
        std::fs::write(&plan_file, plan).unwrap();
        let out =
            std::process::Command::new(bin).arg("-t").arg("0.001").arg(d).arg(p).arg(&plan_file).output().unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        if text.contains("Plan valid") { Val::Valid } else { Val::Invalid }
    }

    /// Index in `domain.conditions` of the `k`-th condition (as written) of `action`.
    fn condition(&self, action: &str, k: u16) -> u16 {
        let mut d = Box::new(Domain::new());
        d.parse(&self.domain).unwrap();
        let a = d.actions.get(d.actions.find(action).unwrap()).unwrap();
        assert!(k < a.conditions.len);
        a.conditions.start + k
    }

    fn parse_plan(&self, plan: &str) -> Result<Plan, PlanTextError> {
        let mut d = Box::new(Domain::new());
        d.parse(&self.domain).unwrap();
        let mut p = Box::new(Problem::new());
        p.parse(&self.problem, &d).unwrap();
        Plan::parse(plan, &d, &p)
    }
}

fn n(s: &str) -> Fixed {
    Fixed::parse(s).unwrap()
}

fn t(s: &str) -> Time {
    Time::from_seconds(n(s))
}

fn report(makespan: &str, metric: Option<&str>, violated: &[u8]) -> Report {
    Report {
        makespan: t(makespan),
        metric: metric.map(n),
        violated: violated.iter().map(|&p| PreferenceId(p)).collect(),
    }
}

// ----- (a) the seed mission -----

/// Both goals: drive to w5-2 while the PTU turns, picture f2, then send f2 while driving to w4-5 and
/// turning the PTU, picture f1 and send it. Every dependent happening is 1 ms after what it needs.
const SEED_BOTH: &str = "\
; both goals of the seed mission
0.000: (robotbase_goingto r1 w0-0 w5-2) [70.000]
0.000: (ptu_pointingat r1 h0-0 h55-45) [5.000]
70.001: (camera_takingpicture r1 f2 w5-2 h55-45) [2.000]
72.002: (communication_communicating r1 f2 w5-2 h55-45) [5.000]
72.002: (robotbase_goingto r1 w5-2 w4-5) [40.000]
72.002: (ptu_pointingat r1 h55-45 h35-45) [1.000]
112.003: (camera_takingpicture r1 f1 w4-5 h35-45) [2.000]
114.004: (communication_communicating r1 f1 w4-5 h35-45) [5.000]
";

/// The hard goal only: g0 is violated, so the metric is the makespan plus 500.
const SEED_HARD_ONLY: &str = "\
0.000: (ptu_pointingat r1 h0-0 h35-45) [4.000]
0.000: (robotbase_goingto r1 w0-0 w4-5) [90.000]
90.001: (camera_takingpicture r1 f1 w4-5 h35-45) [2.000]
92.002: (communication_communicating r1 f1 w4-5 h35-45) [5.000]
";

#[test]
fn seed_plan_achieving_both_goals_has_metric_equal_to_its_makespan() {
    let r = seed().check(SEED_BOTH, Val::Valid).unwrap();
    assert_eq!(r, report("119.004", Some("119.004"), &[]));
}

#[test]
fn seed_plan_without_the_soft_goal_pays_its_penalty() {
    let r = seed().check(SEED_HARD_ONLY, Val::Valid).unwrap();
    assert_eq!(r, report("97.002", Some("597.002"), &[0]));
}

#[test]
fn a_goal_reached_after_its_deadline_counts_as_not_reached() {
    // The Planning Reactor's deadlines, which PDDL problems do not carry. Goal 0 is the hard f1, sent by
    // 119.004; goal 1 the preference g0, f2 sent by 77.002.
    let check = |deadlines: &[(u16, &str)]| {
        let deadlines: Vec<(u16, Time)> = deadlines.iter().map(|&(g, at)| (g, t(at))).collect();
        seed().check_by(SEED_BOTH, &deadlines)
    };
    assert_eq!(check(&[(0, "119.004"), (1, "77.002")]), Ok(report("119.004", Some("119.004"), &[])), "just in time");
    assert_eq!(check(&[(1, "77.001")]), Ok(report("119.004", Some("619.004"), &[0])), "late: violated");
    assert_eq!(check(&[(0, "119.003")]), Err(Invalid::Goal { goal: 0 }), "a hard goal late: not reached");
    assert_eq!(check(&[]), seed().check(SEED_BOTH, Val::Valid));
}

#[test]
fn seed_picture_while_the_robot_drives_away_breaks_the_over_all_condition() {
    let s = seed();
    let plan = "\
0.000: (robotbase_goingto r1 w0-0 w5-2) [70.000]
0.000: (ptu_pointingat r1 h0-0 h55-45) [5.000]
70.001: (camera_takingpicture r1 f2 w5-2 h55-45) [2.000]
71.000: (robotbase_goingto r1 w5-2 w4-5) [40.000]
";
    // (over all (robot_at ?r ?w)) is the picture's third condition; the move's start deletes it.
    let robot_at = s.condition("camera_takingpicture", 2);
    assert_eq!(
        s.check(plan, Val::Invalid),
        Err(Invalid::Invariant { step: 2, condition: robot_at, by: Happening::Start(3) })
    );
}

#[test]
fn seed_move_started_with_too_little_battery_fails_its_at_start_condition() {
    let s = seed();
    // Eleven 9-unit drives between w0-0 and w4-5 leave 1 of the 100 units; the twelfth needs 9.
    let plan: String = (0..12)
        .map(|k| {
            let (from, to) = if k % 2 == 0 { ("w0-0", "w4-5") } else { ("w4-5", "w0-0") };
            format!("{}.{:03}: (robotbase_goingto r1 {from} {to}) [90.000]\n", 90 * k, k)
        })
        .collect();
    let battery = s.condition("robotbase_goingto", 3);
    assert_eq!(s.check(&plan, Val::Invalid), Err(Invalid::Condition { at: Happening::Start(11), condition: battery }));
}

#[test]
fn seed_wrong_duration_is_refused_with_the_expected_value() {
    let plan = "0.000: (robotbase_goingto r1 w0-0 w5-2) [60.000]\n";
    assert_eq!(seed().check(plan, Val::Invalid), Err(Invalid::Duration { step: 0, bound: 0, expected: n("70") }));
}

#[test]
fn seed_overlapping_moves_of_one_robot_are_refused() {
    let s = seed();
    let later = "0.000: (robotbase_goingto r1 w0-0 w5-2) [70.000]\n10.000: (robotbase_goingto r1 w0-0 w4-5) [90.000]\n";
    let robot_at = s.condition("robotbase_goingto", 0);
    assert_eq!(s.check(later, Val::Invalid), Err(Invalid::Condition { at: Happening::Start(1), condition: robot_at }));
    // Started together, each deletes what the other reads.
    let together =
        "0.000: (robotbase_goingto r1 w0-0 w5-2) [70.000]\n0.000: (robotbase_goingto r1 w0-0 w4-5) [90.000]\n";
    assert_eq!(
        s.check(together, Val::Invalid),
        Err(Invalid::Mutex { first: Happening::Start(0), second: Happening::Start(1) })
    );
}

#[test]
fn seed_plan_that_never_sends_the_hard_goal_file_misses_the_goal() {
    let plan = "\
0.000: (ptu_pointingat r1 h0-0 h35-45) [4.000]
0.000: (robotbase_goingto r1 w0-0 w4-5) [90.000]
90.001: (camera_takingpicture r1 f1 w4-5 h35-45) [2.000]
";
    assert_eq!(seed().check(plan, Val::Invalid), Err(Invalid::Goal { goal: 0 }));
    // With no steps at all the goals are checked in the initial state.
    assert_eq!(seed().check("; nothing to do\n", Val::Invalid), Err(Invalid::Goal { goal: 0 }));
}

// ----- (b) IPC-2002 rovers-time and satellite-time, instance 1 -----

/// Rock at waypoint3 (where the rover starts), image of objective1, then drive to waypoint2 for the
/// soil sample. Energy: 50 - 5 (rock) - 2 (calibrate) - 1 (image) - 4 - 6 (sends) - 8 - 8 (drives)
/// - 3 (soil) - 4 (send) = 9, never below a threshold.
const ROVERS1: &str = "\
0.000: (sample_rock rover0 rover0store waypoint3) [8.000]
0.001: (calibrate rover0 camera0 objective1 waypoint3) [5.000]
5.002: (take_image rover0 waypoint3 objective1 camera0 high_res) [7.000]
8.001: (communicate_rock_data rover0 general waypoint3 waypoint3 waypoint0) [10.000]
8.001: (drop rover0 rover0store) [1.000]
18.002: (communicate_image_data rover0 general objective1 high_res waypoint3 waypoint0) [15.000]
33.003: (navigate rover0 waypoint3 waypoint1) [5.000]
38.004: (navigate rover0 waypoint1 waypoint2) [5.000]
43.005: (sample_soil rover0 rover0store waypoint2) [10.000]
53.006: (communicate_soil_data rover0 general waypoint2 waypoint2 waypoint0) [10.000]
";

/// Switch on while slewing to the calibration target, calibrate, then Phenomenon4, Phenomenon6, Star5
/// (slews 39.73, 2.098 and 29.32 from the problem's slew_time table).
const SATELLITE1: &str = "\
0.000: (switch_on instrument0 satellite0) [2.000]
0.000: (turn_to satellite0 GroundStation2 Phenomenon6) [50.730]
50.731: (calibrate satellite0 instrument0 GroundStation2) [5.900]
50.732: (turn_to satellite0 Phenomenon4 GroundStation2) [39.730]
90.463: (take_image satellite0 Phenomenon4 instrument0 thermograph0) [7.000]
97.464: (turn_to satellite0 Phenomenon6 Phenomenon4) [2.098]
99.563: (take_image satellite0 Phenomenon6 instrument0 thermograph0) [7.000]
106.564: (turn_to satellite0 Star5 Phenomenon6) [29.320]
135.885: (take_image satellite0 Star5 instrument0 thermograph0) [7.000]
";

#[test]
fn rovers_instance_1_hand_plan_is_valid() {
    assert_eq!(rovers1().check(ROVERS1, Val::Valid).unwrap(), report("63.006", Some("63.006"), &[]));
}

#[test]
fn satellite_instance_1_hand_plan_is_valid() {
    assert_eq!(satellite1().check(SATELLITE1, Val::Valid).unwrap(), report("142.885", Some("142.885"), &[]));
}

#[test]
fn satellite_slewing_away_while_calibrating_starts_is_a_mutex() {
    // turn_to deletes (pointing satellite0 GroundStation2), which calibrate's start reads.
    let same = SATELLITE1.replace("50.732: (turn_to", "50.731: (turn_to");
    let mutex = Err(Invalid::Mutex { first: Happening::Start(2), second: Happening::Start(3) });
    assert_eq!(satellite1().check(&same, Val::Invalid), mutex);
    // Half a millisecond apart is still simultaneous for gotcha; VAL sees two ordered happenings.
    let half = SATELLITE1.replace("50.732: (turn_to", "50.7315: (turn_to");
    assert_eq!(satellite1().check(&half, Val::Valid), mutex);
}

#[test]
fn rovers_two_energy_users_starting_together_are_a_mutex() {
    // Both read (energy rover0) in a condition and decrease it: a read/write conflict.
    let plan = "0.000: (sample_rock rover0 rover0store waypoint3) [8.000]\n0.000: (calibrate rover0 camera0 objective1 waypoint3) [5.000]\n";
    let mutex = Err(Invalid::Mutex { first: Happening::Start(0), second: Happening::Start(1) });
    assert_eq!(rovers1().check(plan, Val::Invalid), mutex);
}

// ----- (c) timed initial literals -----

const WINDOW_DOMAIN: &str = "
(define (domain window)
  (:requirements :strips :durative-actions :timed-initial-literals)
  (:predicates (visible) (observed) (ready))
  (:durative-action observe
    :parameters ()
    :duration (= ?duration 5)
    :condition (and (at start (ready)) (over all (visible)))
    :effect (at end (observed)))
  (:durative-action peek
    :parameters ()
    :duration (= ?duration 1)
    :condition (at start (visible))
    :effect (at end (observed))))
";

const WINDOW_PROBLEM: &str = "
(define (problem window-1)
  (:domain window)
  (:init (ready) (at 10 (visible)) (at 20 (not (visible))))
  (:goal (observed)))
";

fn window() -> Setup {
    inline("window", WINDOW_DOMAIN, WINDOW_PROBLEM)
}

#[test]
fn over_all_condition_inside_a_timed_window_holds() {
    let w = window();
    assert_eq!(w.check("10.000: (observe) [5.000]\n", Val::Valid).unwrap(), report("15", None, &[]));
    // Ending exactly when the window closes: the interval is open, the last state inside has (visible).
    assert_eq!(w.check("15.000: (observe) [5.000]\n", Val::Valid).unwrap(), report("20", None, &[]));
}

#[test]
fn over_all_condition_crossing_the_end_of_the_window_is_broken_by_the_timed_literal() {
    let w = window();
    let visible = w.condition("observe", 1);
    let broken = |by| Err(Invalid::Invariant { step: 0, condition: visible, by });
    assert_eq!(w.check("16.000: (observe) [5.000]\n", Val::Invalid), broken(Happening::Timed(1)));
    // Starting before the window opens: false right after the start.
    assert_eq!(w.check("9.000: (observe) [5.000]\n", Val::Invalid), broken(Happening::Start(0)));
}

#[test]
fn a_condition_read_as_a_timed_literal_changes_it_interferes() {
    let w = window();
    let clash = Err(Invalid::TimedLiteral { literal: 1, with: Happening::Start(0) });
    assert_eq!(w.check("20.000: (peek) [1.000]\n", Val::Invalid), clash);
    assert_eq!(w.check("19.9995: (peek) [1.000]\n", Val::Valid), clash);
    assert_eq!(w.check("19.000: (peek) [1.000]\n", Val::Valid).unwrap(), report("20", None, &[]));
}

#[test]
fn goals_are_checked_after_the_timed_literals_that_follow_the_plan() {
    let w = inline(
        "window-goal",
        WINDOW_DOMAIN,
        "(define (problem window-2) (:domain window)
           (:init (ready) (at 10 (visible)) (at 20 (not (visible))))
           (:goal (and (observed) (visible))))",
    );
    assert_eq!(w.check("10.000: (observe) [5.000]\n", Val::Invalid), Err(Invalid::Goal { goal: 1 }));
}

// ----- (d) a state-dependent duration: rovers-time recharge -----

/// Drive to the sunny waypoint0 (energy 50 - 8 = 42), recharge for (80 - 42) / 11 = 3.4545454... s,
/// printed 3.454545, drive back and run the instance-1 plan from 13.457545 on.
const RECHARGE: &str = "\
0.000: (navigate rover0 waypoint3 waypoint0) [5.000]
5.001: (recharge rover0 waypoint0) [3.454545]
8.456545: (navigate rover0 waypoint0 waypoint3) [5.000]
13.457545: (sample_rock rover0 rover0store waypoint3) [8.000]
13.458545: (calibrate rover0 camera0 objective1 waypoint3) [5.000]
18.459545: (take_image rover0 waypoint3 objective1 camera0 high_res) [7.000]
21.458545: (communicate_rock_data rover0 general waypoint3 waypoint3 waypoint0) [10.000]
21.458545: (drop rover0 rover0store) [1.000]
31.459545: (communicate_image_data rover0 general objective1 high_res waypoint3 waypoint0) [15.000]
46.460545: (navigate rover0 waypoint3 waypoint1) [5.000]
51.461545: (navigate rover0 waypoint1 waypoint2) [5.000]
56.462545: (sample_soil rover0 rover0store waypoint2) [10.000]
66.463545: (communicate_soil_data rover0 general waypoint2 waypoint2 waypoint0) [10.000]
";

#[test]
fn recharge_duration_printed_exactly_is_accepted() {
    let r = rovers1();
    assert_eq!(r.check(RECHARGE, Val::Valid).unwrap(), report("76.463545", Some("76.463545"), &[]));
    // Printed with ten decimals, as some planners do: rounded to the microsecond when read.
    let long = RECHARGE.replace("[3.454545]", "[3.4545454545]");
    assert_eq!(r.check(&long, Val::Valid).unwrap(), report("76.463545", Some("76.463545"), &[]));
}

#[test]
fn recharge_duration_rounded_too_far_is_refused() {
    let r = rovers1();
    let rounded = RECHARGE.replace("[3.454545]", "[3.450]");
    assert_eq!(r.check(&rounded, Val::Invalid), Err(Invalid::Duration { step: 1, bound: 0, expected: n("3.454545") }));
    // 0.65 ms off: VAL's tolerance (< 1 ms) accepts it, gotcha's (0.5 ms) does not.
    let off = RECHARGE.replace("[3.454545]", "[3.4552]");
    assert_eq!(r.check(&off, Val::Valid), Err(Invalid::Duration { step: 1, bound: 0, expected: n("3.454545") }));
}

// ----- numeric effects, instantaneous actions, maximize -----

const COUNTER_DOMAIN: &str = "
(define (domain counter)
  (:requirements :typing :durative-actions :fluents)
  (:types token)
  (:predicates (free ?t - token))
  (:functions (count) (limit))
  (:durative-action add
    :parameters (?t - token)
    :duration (= ?duration 1)
    :condition (at start (free ?t))
    :effect (and (at start (not (free ?t))) (at end (increase (count) 1))))
  (:durative-action add-capped
    :parameters (?t - token)
    :duration (= ?duration 1)
    :condition (and (at start (free ?t)) (at end (< (count) (limit))))
    :effect (and (at start (not (free ?t))) (at end (increase (count) 1)))))
";

const COUNTER_PROBLEM: &str = "
(define (problem counter-1)
  (:domain counter)
  (:objects a b - token)
  (:init (free a) (free b) (= (count) 0) (= (limit) 5))
  (:goal (>= (count) 2))
  (:metric maximize (* 10 (count))))
";

#[test]
fn simultaneous_increases_of_a_fluent_nobody_reads_add_up() {
    let c = inline("counter", COUNTER_DOMAIN, COUNTER_PROBLEM);
    let plan = "0.000: (add a) [1.000]\n0.000: (add b) [1.000]\n";
    // Maximized metrics are reported as their value: 10 * 2.
    assert_eq!(c.check(plan, Val::Valid).unwrap(), report("1", Some("20"), &[]));
}

#[test]
fn an_increase_simultaneous_with_a_read_of_the_same_fluent_is_a_mutex() {
    let c = inline("counter-read", COUNTER_DOMAIN, COUNTER_PROBLEM);
    // add-capped's end reads (count), which add's simultaneous end increases.
    let plan = "0.000: (add a) [1.000]\n0.000: (add-capped b) [1.000]\n";
    assert_eq!(
        c.check(plan, Val::Invalid),
        Err(Invalid::Mutex { first: Happening::End(0), second: Happening::End(1) })
    );
}

const SWITCH_DOMAIN: &str = "
(define (domain switches)
  (:requirements :strips :typing)
  (:types switch)
  (:predicates (off ?s - switch) (on ?s - switch))
  (:action flip
    :parameters (?s - switch)
    :precondition (off ?s)
    :effect (and (on ?s) (not (off ?s)))))
";

const SWITCH_PROBLEM: &str = "
(define (problem switches-1)
  (:domain switches)
  (:objects s1 s2 - switch)
  (:init (off s1) (off s2))
  (:goal (and (on s1) (on s2))))
";

#[test]
fn instantaneous_steps_need_no_duration_and_names_ignore_case() {
    let s = inline("switches", SWITCH_DOMAIN, SWITCH_PROBLEM);
    let plan = "0: (flip s1)\n\n   ; a comment line\n0.001: (FLIP S2) ; trailing comment\n";
    let parsed = s.parse_plan(plan).unwrap();
    assert_eq!(parsed.steps.len(), 2);
    assert_eq!(parsed.steps[1].start, t("0.001"));
    assert_eq!(s.check(plan, Val::Valid).unwrap(), report("0.001", None, &[]));
    let twice = "0.000: (flip s1)\n1.000: (flip s1)\n";
    let off = s.condition("flip", 0);
    assert_eq!(s.check(twice, Val::Invalid), Err(Invalid::Condition { at: Happening::Step(1), condition: off }));
}

// ----- plan text errors -----

fn text_error(s: &Setup, plan: &str) -> (u32, PlanTextErrorKind, String) {
    let e = s.parse_plan(plan).unwrap_err();
    (e.line, e.kind, e.text(plan).to_string())
}

#[test]
fn plan_text_errors_name_the_line_and_the_culprit() {
    let s = seed();
    let good = "0.000: (robotbase_goingto r1 w0-0 w5-2) [70.000]\n";
    let cases: &[(&str, u32, PlanTextErrorKind, &str)] = &[
        (
            "; header\n0.000: (robotbase_goingt r1 w0-0 w5-2) [70]\n",
            2,
            PlanTextErrorKind::UnknownAction,
            "robotbase_goingt",
        ),
        ("0.000: (robotbase_goingto r1 w0-0 w9-9) [70]\n", 1, PlanTextErrorKind::UnknownObject, "w9-9"),
        (
            "0.000: (robotbase_goingto r1 w0-0) [70]\n",
            1,
            PlanTextErrorKind::WrongArity { expected: 3, found: 2 },
            "robotbase_goingto",
        ),
        ("0.000: (robotbase_goingto r1 h0-0 w5-2) [70]\n", 1, PlanTextErrorKind::ArgumentType, "h0-0"),
        ("0.0x0: (robotbase_goingto r1 w0-0 w5-2) [70]\n", 1, PlanTextErrorKind::BadNumber, "0.0x0"),
        ("0.000: (robotbase_goingto r1 w0-0 w5-2) [-7]\n", 1, PlanTextErrorKind::BadNumber, "-7"),
        ("0.000: (robotbase_goingto r1 w0-0 w5-2)\n", 1, PlanTextErrorKind::MissingDuration, "robotbase_goingto"),
        ("0.000 (robotbase_goingto r1 w0-0 w5-2) [70]\n", 1, PlanTextErrorKind::Syntax("':' after the time"), ""),
        ("0.000: (robotbase_goingto r1 w0-0 w5-2) [70] x\n", 1, PlanTextErrorKind::Syntax("end of line"), "x"),
    ];
    for (plan, line, kind, culprit) in cases {
        let text = format!("{good}{plan}");
        assert_eq!(text_error(&s, &text), (line + 1, *kind, culprit.to_string()), "{plan}");
    }
}

#[test]
fn more_steps_than_the_plan_holds_is_a_capacity_error() {
    let s = seed();
    let plan = "0.000: (ptu_pointingat r1 h0-0 h35-45) [4.000]\n".repeat(MAX_PLAN_STEPS + 1);
    let line = u32::try_from(MAX_PLAN_STEPS + 1).unwrap();
    assert_eq!(
        text_error(&s, &plan),
        (line, PlanTextErrorKind::Capacity(Limit::PlanSteps), "0.000: (ptu_pointingat r1 h0-0 h35-45) [4.000]".into())
    );
}

#[test]
fn invalid_plans_are_explained_with_the_step_text() {
    let s = seed();
    let mut d = Box::new(Domain::new());
    d.parse(&s.domain).unwrap();
    let mut p = Box::new(Problem::new());
    p.parse(&s.problem, &d).unwrap();
    let plan = Plan::parse("0.000: (robotbase_goingto r1 w0-0 w5-2) [60.000]\n", &d, &p).unwrap();
    let mut scratch: Box<Validator> = gotcha_hosted::boxed();
    let e = validate(&d, &p, &plan, &mut scratch).unwrap_err();
    assert_eq!(
        e.display(&d, &p, &plan).to_string(),
        "step 0 \"0.000: (robotbase_goingto r1 w0-0 w5-2) [60.000]\": duration 60.000 does not satisfy \
         (= ?duration 70) within 0.0005"
    );
}
