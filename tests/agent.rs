//! The paper's scenarios (sections 4.2-4.5) on the T-REX agent with the Planning Reactor and four
//! executive reactors over the simulated rover (gotcha_core::sim): nominal, unexpected observation,
//! missed bound, a goal injected mid-execution, a soft goal made infeasible by the battery, an infeasible
//! hard goal, and a replay of a run's log. Every assertion is on goals' feedback, dispatched tokens,
//! times and the rover, read from the agent's log; every plan the reactor ran was validated first.

use gotcha_core::agent::planning::Phase;
use gotcha_core::agent::{Event, Feedback, GoalId, Replan};
use gotcha_core::num::Fixed;
use gotcha_core::sim::Fault;
use gotcha_hosted::mission::{self, Outcome, Scenario};

fn run(scenario: &Scenario) -> Outcome {
    let out = mission::run(scenario, |_, _, _| {});
    if std::env::var_os("AGENT_TRACE").is_some() {
        for e in &out.log {
            eprintln!("{:4} {:?}", e.tick, e.event);
        }
        eprintln!("{}", out.problem);
    }
    assert!(!out.log.iter().any(|e| e.event == Event::PlanInvalid), "a plan failed validation");
    out
}

fn feedback(out: &Outcome, goal: GoalId) -> Vec<Feedback> {
    out.log
        .iter()
        .filter_map(|e| match e.event {
            Event::GoalFeedback { goal: g, feedback } if g == goal => Some(feedback),
            _ => None,
        })
        .collect()
}

fn count(out: &Outcome, f: impl Fn(&Event) -> bool) -> usize {
    out.log.iter().filter(|e| f(&e.event)).count()
}

/// The ticks of the events matching `f`.
fn ticks(out: &Outcome, f: impl Fn(&Event) -> bool) -> Vec<u32> {
    out.log.iter().filter(|e| f(&e.event)).map(|e| e.tick).collect()
}

fn drives(out: &Outcome) -> Vec<String> {
    out.commands.iter().filter(|(_, v)| v.state.as_str() == "GoingTo").map(|(_, v)| v.to_string()).collect()
}

const ACHIEVED: [Feedback; 2] = [Feedback::Accepted, Feedback::Achieved];

/// Both goals achieved: f1 taken at w4-5 looking 35-45 and f2 at w5-2 looking 55-45, both sent.
fn both_achieved(out: &Outcome) {
    assert_eq!(feedback(out, out.goals[0]), ACHIEVED);
    assert_eq!(feedback(out, out.goals[1]), ACHIEVED);
    let mut pictures = out.pictures.clone();
    pictures.sort();
    assert_eq!(pictures, [("f1".to_string(), (4, 5), (35, 45)), ("f2".to_string(), (5, 2), (55, 45))]);
    let mut sent = out.sent.clone();
    sent.sort();
    assert_eq!(sent, ["f1", "f2"]);
}

#[test]
fn nominal_both_goals_achieved_in_one_plan() {
    let out = run(&Scenario::seed());
    both_achieved(&out);
    // Both goals are planned together, with the paper's metric: 119 s and no violated preference.
    let metrics: Vec<Fixed> = out
        .log
        .iter()
        .filter_map(|e| if let Event::PlanReady { metric, .. } = e.event { Some(metric) } else { None })
        .collect();
    assert_eq!(metrics, [Fixed::from_raw(119_001_000)]);
    assert_eq!(drives(&out), ["GoingTo(w5-2)", "GoingTo(w4-5)"]);
    assert_eq!((out.at, out.battery), ((4, 5), 100 - 11));
    assert_eq!(out.phase, Some(Phase::Idle));
    // Every step of the plan was dispatched once, and its command issued in the tick it was dispatched.
    let steps =
        out.log.iter().find_map(|e| if let Event::PlanReady { steps, .. } = e.event { Some(steps) } else { None });
    let dispatched = count(&out, |e| matches!(e, Event::Dispatched { .. }));
    assert_eq!(Some(dispatched as u16), steps);
    assert_eq!(dispatched, out.commands.len());
    // Each command was issued inside its token's start window, and the plan reads back in IPC format.
    let plan = &out.plans[0];
    assert_eq!(plan.text.lines().count(), dispatched);
    assert!(plan.text.starts_with("0.000: (robotbase_goingto r1 w0-0 w5-2) [70.000]"), "{}", plan.text);
    for (at, value) in &out.commands {
        let start = plan.tokens.iter().find(|t| t.value == *value).expect("a token per command").start;
        assert!(start.0 <= *at && *at <= start.1, "{value} at {at} outside [{}, {}]", start.0, start.1);
    }
    // The rover drives from tick 1 (plan time 0) and sends its last file 119-120 s later (the ticks
    // round each epsilon-separated start up to the next second).
    let done = ticks(&out, |e| *e == Event::GoalFeedback { goal: out.goals[0], feedback: Feedback::Achieved });
    assert!((120..=125).contains(&done[0]), "G1 achieved at tick {}", done[0]);
    assert_eq!(count(&out, |e| matches!(e, Event::NoPlan | Event::ReactorFailed { .. } | Event::Replanning { .. })), 1);
}

#[test]
fn an_unexpected_arrival_replans_from_the_observed_position() {
    let mut s = Scenario::seed();
    s.faults = vec![Fault::Divert { nth: 1, at: (4, 2) }];
    let out = run(&s);
    both_achieved(&out);
    assert_eq!(count(&out, |e| *e == Event::Replanning { reason: Replan::Unexpected }), 1);
    // The new plan starts from w4-2, where the rover really is: back to w5-2, then w4-5.
    assert_eq!(drives(&out), ["GoingTo(w5-2)", "GoingTo(w5-2)", "GoingTo(w4-5)"]);
    assert!(out.problem.contains("(robot_at r1 w4-2)"), "the last problem starts where the rover was: {}", out.problem);
}

#[test]
fn a_missed_bound_replans_and_dispatches_again() {
    let mut s = Scenario::seed();
    s.faults = vec![Fault::Lose { device: 0, nth: 1 }];
    let out = run(&s);
    both_achieved(&out);
    let missed = ticks(&out, |e| *e == Event::Replanning { reason: Replan::MissedBound });
    // The first drive's start window is the plan's slack wide (60 s): missed once it has closed.
    let first = ticks(&out, |e| matches!(e, Event::Dispatched { .. }))[0];
    assert_eq!(missed.len(), 1);
    assert!(missed[0] > first + 60 && missed[0] <= first + 62, "dispatched at {first}, missed at {}", missed[0]);
    assert_eq!(drives(&out), ["GoingTo(w5-2)", "GoingTo(w5-2)", "GoingTo(w4-5)"]);
}

#[test]
fn a_goal_injected_mid_execution_joins_the_new_plan() {
    let mut s = Scenario::seed();
    s.goals[1].tick = 30;
    let out = run(&s);
    both_achieved(&out);
    // G1 alone sends the rover straight to w4-5; G2 arrives while it drives and is planned from there.
    assert_eq!(drives(&out), ["GoingTo(w4-5)", "GoingTo(w5-2)"]);
    let replans = ticks(&out, |e| *e == Event::Replanning { reason: Replan::Goals });
    assert_eq!(replans, [0, 30], "G1 is planned alone at first; G2's arrival re-plans at once");
    // Re-planning waits for the drive under way (90 s from tick 1) to end.
    let plans = ticks(&out, |e| matches!(e, Event::PlanReady { .. }));
    assert_eq!(plans.len(), 2);
    assert!(plans[1] >= 91, "second plan at {}", plans[1]);
}

#[test]
fn a_soft_goal_the_battery_cannot_afford_stays_pending_and_is_tried_again_after_the_plan() {
    // w0-0 -> w4-5 costs 9 units; any tour with w5-2 costs at least 11.
    let mut s = Scenario::seed();
    s.battery = 10;
    let out = run(&s);
    assert_eq!(feedback(&out, out.goals[0]), ACHIEVED);
    // Left out by the first plan, and by the second, made from w4-5 once G1 is achieved (1 unit left):
    // pending, with no final feedback, and the reactor idle rather than planning for it every tick.
    assert_eq!(feedback(&out, out.goals[1]), [Feedback::Accepted]);
    let deferred = ticks(&out, |e| *e == Event::GoalDeferred { goal: out.goals[1] });
    let plans = ticks(&out, |e| matches!(e, Event::PlanReady { .. }));
    assert_eq!(deferred, plans, "each plan leaves it out");
    assert_eq!(plans.len(), 2);
    let achieved = ticks(&out, |e| *e == Event::GoalFeedback { goal: out.goals[0], feedback: Feedback::Achieved });
    assert!(plans[1] >= achieved[0], "the second plan after G1: {plans:?}, {achieved:?}");
    assert_eq!(out.phase, Some(Phase::Idle));
    assert_eq!(drives(&out), ["GoingTo(w4-5)"]);
    assert_eq!(out.sent, ["f1"]);
}

#[test]
fn a_soft_goal_left_out_is_dropped_once_its_deadline_passes() {
    let mut s = Scenario::seed();
    s.battery = 10;
    s.goals[1].deadline = Some(150);
    let out = run(&s);
    assert_eq!(feedback(&out, out.goals[0]), ACHIEVED);
    assert_eq!(feedback(&out, out.goals[1]), [Feedback::Accepted, Feedback::Dropped]);
    let dropped = ticks(&out, |e| *e == Event::GoalFeedback { goal: out.goals[1], feedback: Feedback::Dropped });
    // Pending until 150 s (one-second ticks), dropped in the first tick after.
    assert_eq!(dropped, [151]);
    assert!(count(&out, |e| *e == Event::GoalDeferred { goal: out.goals[1] }) >= 1);
    assert_eq!(count(&out, |e| *e == Event::DeadlineMissed { goal: out.goals[1] }), 0);
}

#[test]
fn an_infeasible_hard_goal_is_reported_and_nothing_is_dispatched() {
    let mut s = Scenario::seed();
    s.battery = 5;
    s.ticks = 60;
    let out = run(&s);
    assert_eq!(feedback(&out, out.goals[0]), [Feedback::Accepted, Feedback::Failed]);
    assert_eq!(count(&out, |e| *e == Event::NoPlan), 1);
    assert_eq!(count(&out, |e| matches!(e, Event::Dispatched { .. })), 0);
    // The autonomy level drops to E3 (tests/commanding.rs): the rover is stopped, nothing else runs.
    assert_eq!(drives(&out), Vec::<String>::new());
    assert_eq!(out.commands.iter().map(|(_, v)| v.to_string()).collect::<Vec<_>>(), ["Stop"]);
    assert_eq!(out.phase, Some(Phase::Suspended));
    assert_eq!(feedback(&out, out.goals[1]), [Feedback::Accepted]);
}

#[test]
fn obstacles_lengthen_the_drives_the_path_planner_reports() {
    // A wall along x = 3 for y = 0..5 leaves one way east, through (3, 6).
    let mut s = Scenario::seed();
    for y in 0..6 {
        s.map.block((3, y));
    }
    let out = run(&s);
    both_achieved(&out);
    let metric =
        out.log.iter().find_map(|e| if let Event::PlanReady { metric, .. } = e.event { Some(metric) } else { None });
    // w0-0 -> w4-5 is 9 + 2 steps round the wall, w4-5 -> w5-2 stays 4: 150 s of driving plus the
    // last picture and transmission, 9 s.
    assert_eq!(metric, Some(Fixed::from_raw(159_001_000)), "{}", out.problem);
    assert_eq!(drives(&out), ["GoingTo(w4-5)", "GoingTo(w5-2)"]);
}

#[test]
fn a_replay_of_the_log_gives_the_same_plans_and_dispatches() {
    let mut s = Scenario::seed();
    s.faults = vec![Fault::Divert { nth: 1, at: (4, 2) }];
    let out = run(&s);
    let replayed = mission::replay(&s, &out);
    let decisions = |log: &[gotcha_core::agent::log::Entry]| -> Vec<String> {
        log.iter()
            .filter(|e| {
                matches!(e.event, Event::PlanReady { .. } | Event::Dispatched { .. } | Event::Replanning { .. })
                    || matches!(e.event, Event::GoalFeedback { goal, .. } if out.goals.contains(&goal))
            })
            .map(|e| format!("{} {:?}", e.tick, e.event))
            .collect()
    };
    let (original, again) = (decisions(&out.log), decisions(&replayed));
    assert!(original.len() > 10);
    assert_eq!(original, again);
}

#[test]
fn deadlines_bound_the_achieving_steps() {
    // G2 (soft) by 60 s: the rover needs 70 s to reach w5-2 at all, which the relaxation shows before
    // any search (GoalImpossible); the search leaves it out (late, its preference is violated) and plans
    // G1 alone; G2 is dropped once 60 s have passed. G1 by 300 s is easy.
    let mut s = Scenario::seed();
    s.goals[0].deadline = Some(300);
    s.goals[1].deadline = Some(60);
    let out = run(&s);
    assert_eq!(feedback(&out, out.goals[0]), ACHIEVED);
    assert_eq!(feedback(&out, out.goals[1]), [Feedback::Accepted, Feedback::Dropped]);
    assert_eq!(count(&out, |e| *e == Event::GoalImpossible { goal: out.goals[1] }), 1);
    assert_eq!(count(&out, |e| *e == Event::GoalImpossible { goal: out.goals[0] }), 0);
    assert_eq!(count(&out, |e| *e == Event::GoalDeferred { goal: out.goals[1] }), 1);
    assert_eq!(count(&out, |e| matches!(e, Event::DeadlineMissed { .. })), 0);
    assert_eq!(ticks(&out, |e| matches!(e, Event::GoalFeedback { feedback: Feedback::Dropped, .. })), [61]);
    assert_eq!(drives(&out), ["GoingTo(w4-5)"]);
    // Every step ended by the deadline of the goal it achieved (G1's transmission, well before 300 s).
    let sent = out.commands.iter().find(|(_, v)| v.to_string() == "Communicating(f1)").map(|(t, _)| t.0);
    assert!(sent.is_some_and(|t| t + 5_000_000 <= 300_000_000));

    // G1 (hard) by 60 s cannot be met: the search, bounded by the latest deadline, finds no plan; nothing
    // is dispatched, the autonomy goes down.
    let mut s = Scenario::seed();
    s.goals[0].deadline = Some(60);
    s.goals.truncate(1);
    s.ticks = 30;
    let out = run(&s);
    assert_eq!(count(&out, |e| *e == Event::NoPlan), 1);
    assert_eq!(count(&out, |e| matches!(e, Event::PlanReady { .. })), 0);
    assert_eq!(feedback(&out, out.goals[0]), [Feedback::Accepted, Feedback::Failed]);
    assert_eq!(count(&out, |e| matches!(e, Event::Dispatched { .. })), 0);
}

#[test]
fn a_heading_with_negative_angles_is_planned_and_taken() {
    // Pan -175 and tilt -60 (CPTU's ranges are -180..180 and -90..90): the names `h-175--60` and
    // `h-175-60` must survive their signs through the problem, the path planner and the PTU.
    for (heading, angles) in [("h-175-60", (-175, 60)), ("h-175--60", (-175, -60)), ("h10--20", (10, -20))] {
        let mut s = Scenario::seed();
        s.goals.truncate(1);
        s.goals[0].waypoint = "w1-3".into();
        s.goals[0].heading = heading.into();
        let out = run(&s);
        assert_eq!(feedback(&out, out.goals[0]), ACHIEVED, "{heading}");
        assert_eq!(out.pictures, [("f1".to_string(), (1, 3), angles)], "{heading}");
        assert_eq!(out.sent, ["f1"], "{heading}");
    }
}

#[test]
fn a_step_late_within_its_tolerance_is_awaited_on_every_timeline() {
    // 10 s late: the drive (70 s, tolerance 50% + 10 s), the pointing (5 s), the picture (2 s), the
    // transmission (5 s), each tolerating 15 s (domains/rover/timelines.txt).
    for device in 0..4 {
        let mut s = Scenario::seed();
        s.faults = vec![Fault::Delay { device, nth: 1, seconds: 10 }];
        let out = run(&s);
        both_achieved(&out);
        assert_eq!(count(&out, |e| matches!(e, Event::Replanning { reason: Replan::MissedBound })), 0, "{device}");
        assert_eq!(count(&out, |e| matches!(e, Event::PlanReady { .. })), 1, "device {device}: one plan");
    }
}

#[test]
fn a_step_late_past_its_tolerance_is_awaited_and_the_new_plan_starts_where_it_ended() {
    // The first drive (70 s, tolerating 45 s more) takes 60 s more: its bound passes while it still runs.
    // The reactor re-plans once it has ended, from where it ended, instead of from half a drive.
    let mut s = Scenario::seed();
    s.faults = vec![Fault::Delay { device: 0, nth: 1, seconds: 60 }];
    let out = run(&s);
    both_achieved(&out);
    assert_eq!(count(&out, |e| matches!(e, Event::Replanning { reason: Replan::MissedBound })), 1);
    assert_eq!(count(&out, |e| matches!(e, Event::PlanReady { .. })), 2);
    assert_eq!(count(&out, |e| *e == Event::NoPlan), 0);
    // The second plan drives on from w5-2, where the late drive ended: no drive back to w5-2.
    assert_eq!(drives(&out), ["GoingTo(w5-2)", "GoingTo(w4-5)"]);
}

/// The seed mission on an open 20x20 grid with `n` soft goals, each at its own waypoint and heading,
/// and battery enough for the tour.
fn many_goals(n: usize) -> Scenario {
    let mut s = Scenario::seed();
    s.map = gotcha_core::sim::Map::open(20, 20).unwrap();
    s.battery = 1000;
    let first = s.goals[0].clone();
    s.goals = (0..n)
        .map(|i| mission::GoalAt {
            file: format!("f{}", i + 1),
            waypoint: format!("w{}-{}", i % 20, (7 * i + i / 20) % 20),
            heading: format!("h{}-{}", 4 * i, i % 90),
            priority: 5,
            ..first.clone()
        })
        .collect();
    s
}

#[test]
fn twenty_goals_on_a_twenty_by_twenty_grid_are_all_achieved() {
    // Goal relevance keeps the grounded task to the pictures the goals name (20, not every file at
    // every place and heading of the problem: 20 x 21 x 21), so the ground profile plans them at once.
    let mut s = many_goals(20);
    s.ticks = 6000;
    let out = run(&s);
    assert_eq!(out.achieved(false), (20, 20));
    assert_eq!(count(&out, |e| matches!(e, Event::CapacityExceeded { .. })), 0);
    let first = out.log.iter().find_map(|e| match e.event {
        Event::PlanReady { steps, .. } => Some(steps),
        _ => None,
    });
    assert!(first.is_some_and(|steps| steps >= 60), "the first plan holds every goal: {first:?} steps");
}

#[test]
fn a_problem_too_large_to_write_names_the_capacity_it_ran_out_of() {
    // Sixty goals at distinct waypoints: the path planner's values for every pair of them outgrow the
    // ground profile's MAX_PROBLEM_TEXT, and ground is told which capacity.
    let mut s = many_goals(60);
    s.ticks = 20;
    let out = run(&s);
    let errors = ticks(&out, |e| *e == Event::ProblemError);
    assert!(!errors.is_empty(), "the problem fits: make it larger");
    let limit = gotcha_core::limits::Limit::ProblemText;
    assert_eq!(ticks(&out, |e| *e == Event::CapacityExceeded { limit }), errors);
}

#[test]
fn goals_beyond_the_batch_are_planned_after_a_batch_the_plan_leaves_out() {
    // Two goals planned at a time. The two most urgent (the highest priority) are soft and out of reach,
    // w6-6 walled in: their plan does nothing and leaves them out. The next plan takes the two goals no
    // plan has tried yet, reachable, and achieves them; the walled-in ones stay pending, deferred.
    let mut s = Scenario::seed();
    s.config.batch = 2;
    s.map.block((5, 6));
    s.map.block((6, 5));
    let first = s.goals[0].clone();
    let goal = |file: &str, waypoint: &str, priority| mission::GoalAt {
        file: file.into(),
        waypoint: waypoint.into(),
        priority,
        ..first.clone()
    };
    s.goals = vec![goal("f1", "w6-6", 9), goal("f2", "w6-6", 9), goal("f3", "w4-5", 5), goal("f4", "w5-2", 5)];
    let out = run(&s);
    assert_eq!(out.achieved(false), (2, 4));
    for (i, achieved) in [(0, false), (1, false), (2, true), (3, true)] {
        let fate = feedback(&out, out.goals[i]);
        let expected = if achieved { vec![Feedback::Accepted, Feedback::Achieved] } else { vec![Feedback::Accepted] };
        assert_eq!(fate, expected, "goal {i}");
    }
    let deferred = |e: &Event| matches!(e, Event::GoalDeferred { goal } if *goal == out.goals[0]);
    assert!(count(&out, deferred) >= 1);
    let plans: Vec<u16> = out
        .log
        .iter()
        .filter_map(|e| if let Event::PlanReady { steps, .. } = e.event { Some(steps) } else { None })
        .collect();
    assert_eq!(plans.first(), Some(&0), "the first batch's plan does nothing: {plans:?}");
}

#[test]
fn a_deadline_the_cheapest_order_misses_is_met_by_another_order() {
    // The seed mission's cheapest plan takes f2's picture first and sends f1 at 119 s. With G1 due by
    // 110 s the search itself must go to w4-5 first (sent by about 100 s), not find the cheap order
    // and fail it afterwards.
    let mut s = Scenario::seed();
    s.goals[0].deadline = Some(110);
    let out = run(&s);
    both_achieved(&out);
    assert!(!out.autonomy_lowered());
    assert_eq!(drives(&out), ["GoingTo(w4-5)", "GoingTo(w5-2)"]);
    assert_eq!(count(&out, |e| matches!(e, Event::DeadlineMissed { .. })), 0);
}

#[test]
fn a_soft_deadline_the_cheapest_order_misses_is_met_by_another_order() {
    // As above with G1 soft: the search counts it violated when reached late, so it goes to w4-5 first
    // rather than plan the cheap order and lose G1 when its network misses the deadline.
    let mut s = Scenario::seed();
    s.goals[0].priority = 8;
    s.goals[0].deadline = Some(110);
    let out = run(&s);
    both_achieved(&out);
    assert_eq!(drives(&out), ["GoingTo(w4-5)", "GoingTo(w5-2)"]);
    assert_eq!(count(&out, |e| matches!(e, Event::DeadlineMissed { .. } | Event::GoalDeferred { .. })), 0);
    assert_eq!(count(&out, |e| matches!(e, Event::PlanInvalid)), 0, "the validator counts the deadline too");
}
