//! The ground interface end to end (paper section 5.2): telecommand files uplinked to the simulated
//! rover at E1 (direct), E2 (time-tagged), E3 (event-based) and E4 (goals), files rejected whole with
//! nothing of them run, and the automatic decrease of autonomy when no plan reaches a hard goal.

use gotcha_core::agent::planning::Phase;
use gotcha_core::agent::{Event, Feedback};
use gotcha_core::tc::{Kind, Level, Reason};
use gotcha_hosted::mission::{self, Outcome, Scenario};
use gotcha_hosted::uplink::sealed;

/// A scenario with no goals at `level`, uplinking `files` (whole texts, trailer included) at the given
/// ticks.
fn commanded(level: Level, files: &[(u32, String)], ticks: u32) -> Outcome {
    let mut s = Scenario::seed();
    s.goals.clear();
    s.level = level;
    s.ticks = ticks;
    s.uplinks = files.to_vec();
    let out = mission::run(&s, |_, _, _| {});
    if std::env::var_os("AGENT_TRACE").is_some() {
        for e in &out.log {
            eprintln!("{}", mission::describe(e, &out.timelines));
        }
    }
    out
}

fn commands(out: &Outcome) -> Vec<(i64, String)> {
    out.commands.iter().map(|(t, v)| (t.0 / 1_000_000, v.to_string())).collect()
}

fn rejections(out: &Outcome) -> Vec<(u32, Reason)> {
    out.log
        .iter()
        .filter_map(|e| if let Event::TcRejected(r) = e.event { Some((r.line, r.reason)) } else { None })
        .collect()
}

fn accepted(out: &Outcome) -> Vec<(u32, Kind)> {
    out.log
        .iter()
        .filter_map(|e| if let Event::TcAccepted { sequence, kind } = e.event { Some((sequence, kind)) } else { None })
        .collect()
}

#[test]
fn an_e1_file_drives_the_rover_command_after_command() {
    let out = commanded(Level::E1, &[(2, include_str!("../domains/rover/tc/e1-drive.tc").to_string())], 200);
    assert_eq!(accepted(&out), [(1, Kind::Commands(Level::E1))]);
    let c = commands(&out);
    let names: Vec<&str> = c.iter().map(|(_, v)| v.as_str()).collect();
    assert_eq!(
        names,
        [
            // CINIT: every device to rest, then the PTU parked.
            "Init",
            "Init",
            "Init",
            "Init",
            "PointingTo(h0-0)",
            "GoingTo(w4-5)",
            "PointingTo(h35-45)",
            "TakingPicture(f1)",
            "Communicating(f1)",
            "Stop"
        ]
    );
    // Each command starts once the previous one is over: the drive takes 90 s.
    assert!(c[6].0 >= c[5].0 + 90, "{c:?}");
    assert_eq!(out.at, (4, 5));
    assert_eq!(out.pictures, [("f1".to_string(), (4, 5), (35, 45))]);
    assert_eq!(out.sent, ["f1"]);
}

#[test]
fn an_e2_schedule_runs_at_its_times() {
    let body = "TCFILE 7 E2\nAT 10 CPTU 20 0\nAT 12.5 CMOV 1 0\nAT 40 CCAM 3\n";
    let out = commanded(Level::E2, &[(1, sealed(body))], 60);
    assert_eq!(accepted(&out), [(7, Kind::Commands(Level::E2))]);
    // Ticks are whole seconds: 12.5 s runs at the first tick at or after it.
    assert_eq!(
        commands(&out),
        [(10, "PointingTo(h20-0)".into()), (13, "GoingTo(w1-0)".into()), (40, "TakingPicture(f3)".into())]
    );
}

#[test]
fn an_e3_procedure_fires_on_its_observation() {
    // The first block fires at once (the rover is at w0-0); the second when the drive it sent ends.
    let body =
        "TCFILE 3 E3\nWHEN RobotBase At(w0-0)\n  CMOV 2 0\nEND\nWHEN RobotBase At(w2-0)\n  CPTU 40 0\n  CCAM 5\nEND\n";
    let out = commanded(Level::E3, &[(1, sealed(body))], 40);
    assert_eq!(accepted(&out), [(3, Kind::Commands(Level::E3))]);
    // Accepted at tick 1, the first block runs at tick 2; the 2-step drive ends at 22 s, when At(w2-0)
    // is observed; the procedure runs from the next tick: the PTU (2 s), then the picture.
    assert_eq!(
        commands(&out),
        [(2, "GoingTo(w2-0)".into()), (23, "PointingTo(h40-0)".into()), (26, "TakingPicture(f5)".into())]
    );
    assert_eq!(out.pictures, [("f5".to_string(), (2, 0), (40, 0))]);
}

#[test]
fn malformed_files_are_rejected_whole_and_nothing_of_them_runs() {
    let good = "TCFILE 10 E1\nCMOV 1 0\n";
    let mut bad_crc = sealed("TCFILE 11 E1\nCMOV 2 0\n");
    bad_crc = bad_crc.replace("CMOV 2 0", "CMOV 3 0");
    let unknown = sealed("TCFILE 12 E1\nCMOV 2 0\nCFLY 1\n");
    let wrong_level = sealed("TCFILE 13 E4\nGOAL Mission Communicating(f1, w4-5, h35-45) PRIORITY 10\n");
    // Cut short: the upload ended before the trailer.
    let truncated = "TCFILE 14 E1\nCMOV 2 0\nCMOV 3 0\n".to_string();
    let replayed = sealed("TCFILE 10 E1\nCMOV 2 0\n");
    let too_many = sealed(&format!("TCFILE 15 E1\n{}", "CPTU 10 10\n".repeat(33)));
    let files = [good.to_string(), bad_crc, unknown, wrong_level, truncated, replayed, too_many];
    let uplinks: Vec<(u32, String)> =
        files.iter().enumerate().map(|(i, f)| (1 + i as u32, if i == 0 { sealed(f) } else { f.clone() })).collect();
    let out = commanded(Level::E1, &uplinks, 30);
    assert_eq!(accepted(&out), [(10, Kind::Commands(Level::E1))]);
    assert_eq!(
        rejections(&out),
        [
            (3, Reason::BadCrc),
            (3, Reason::UnknownCommand),
            (1, Reason::WrongLevel),
            (3, Reason::MissingTrailer),
            (1, Reason::Replayed),
            (34, Reason::TooManyCommands),
        ]
    );
    // Only the good file's command ran: none of the rejected files' CMOV 2 0 / 3 0 / CPTU.
    // (Accepted in tick 1's synchronisation, run from tick 2.)
    assert_eq!(commands(&out), [(2, "GoingTo(w1-0)".to_string())]);
}

#[test]
fn an_impossible_hard_goal_lowers_the_autonomy_and_ground_can_raise_it_again() {
    let mut s = Scenario::seed();
    // 5 battery units: G1 at w4-5 needs 9.
    s.battery = 5;
    s.goals.truncate(1);
    s.ticks = 40;
    s.uplinks = vec![(20, sealed("TCFILE 1 LEVEL\nLEVEL E4\n"))];
    let out = mission::run(&s, |_, _, _| {});
    let changes: Vec<(u32, Level, Level, bool)> = out
        .log
        .iter()
        .filter_map(|e| match e.event {
            Event::AutonomyChanged { from, to, automatic } => Some((e.tick, from, to, automatic)),
            _ => None,
        })
        .collect();
    // Down on board as soon as the reactor says NoPlan, up by ground at tick 20, down again: the goal
    // was kept, tried again, and is still impossible.
    assert_eq!(changes.len(), 3, "{changes:?}");
    assert_eq!((changes[0].1, changes[0].2, changes[0].3), (Level::E4, Level::E3, true));
    assert_eq!((changes[1].0, changes[1].2, changes[1].3), (20, Level::E4, false));
    assert_eq!((changes[2].2, changes[2].3), (Level::E3, true));
    let no_plans = out.log.iter().filter(|e| e.event == Event::NoPlan).count();
    assert_eq!(no_plans, 2);
    let failed = out.log.iter().filter(|e| matches!(e.event, Event::GoalFeedback { feedback: Feedback::Failed, .. }));
    assert_eq!(failed.count(), 1, "Failed once: a goal has one final feedback, the retry says NoPlan again");
    assert_eq!(out.level, Some(Level::E3));
    assert_eq!(out.phase, Some(Phase::Suspended));
    // Stopped safely each time, and nothing else commanded.
    assert!(out.commands.iter().all(|(_, v)| v.state.as_str() == "Stop"));
    assert_eq!(out.commands.len(), 2);
}

#[test]
fn an_e4_file_hands_the_seed_goals_to_the_planning_reactor() {
    let mut s = Scenario::seed();
    s.goals.clear();
    s.uplinks = vec![(0, include_str!("../domains/rover/tc/e4-goals.tc").to_string())];
    let out = mission::run(&s, |_, _, _| {});
    assert_eq!(accepted(&out), [(4, Kind::Commands(Level::E4))]);
    let achieved =
        out.log.iter().filter(|e| matches!(e.event, Event::GoalFeedback { feedback: Feedback::Achieved, .. }));
    // 8 steps and the two mission goals.
    assert!(achieved.count() >= 10);
    let mut sent = out.sent.clone();
    sent.sort();
    assert_eq!(sent, ["f1", "f2"]);
}

#[test]
fn a_goal_on_a_timeline_the_rover_lacks_rejects_the_whole_file() {
    let body = "TCFILE 5 E4\nGOAL Mission Communicating(f1, w4-5, h35-45) PRIORITY 10\nGOAL Drill Drilling(w1-1) PRIORITY 10\n";
    let mut s = Scenario::seed();
    s.goals.clear();
    s.ticks = 20;
    s.uplinks = vec![(1, sealed(body))];
    let out = mission::run(&s, |_, _, _| {});
    assert_eq!(rejections(&out), [(0, Reason::UnknownTimeline)]);
    assert_eq!(accepted(&out), []);
    // Not even the good first goal was posted.
    assert!(!out.log.iter().any(|e| matches!(e.event, Event::GoalPosted { .. })));
    assert!(out.commands.is_empty());
}

/// The execution reports of the log: (sequence, index, what became of it).
fn reports(out: &Outcome) -> Vec<(u32, u16, String)> {
    out.log
        .iter()
        .filter_map(|e| match e.event {
            Event::TcStarted { sequence, index } => Some((sequence, index, "started".to_string())),
            Event::TcCompleted { sequence, index } => Some((sequence, index, "completed".to_string())),
            Event::TcFailed { sequence, index, cause } => Some((sequence, index, cause.name().to_string())),
            _ => None,
        })
        .collect()
}

#[test]
fn each_telecommand_of_a_file_reports_its_start_and_its_completion() {
    let out = commanded(Level::E1, &[(2, include_str!("../domains/rover/tc/e1-drive.tc").to_string())], 200);
    let expected: Vec<(u32, u16, String)> =
        (0..6).flat_map(|i| [(1, i, "started".to_string()), (1, i, "completed".to_string())]).collect();
    assert_eq!(reports(&out), expected);
}

#[test]
fn an_e1_sequence_stops_at_its_first_failed_command_and_runs_nothing_after_it() {
    // (9, 9) is off the 7x7 map: the drive is refused; the PTU and camera commands after it never run.
    let file = sealed("TCFILE 5 E1\nCMOV 1 0\nCMOV 9 9\nCPTU 35 45\nCCAM 1\n");
    let out = commanded(Level::E1, &[(2, file)], 60);
    let r = reports(&out);
    assert_eq!(
        r,
        [
            (5, 0, "started".into()),
            (5, 0, "completed".into()),
            (5, 1, "started".into()),
            (5, 1, "Refused".into()),
            (5, 2, "Aborted".into()),
            (5, 3, "Aborted".into()),
        ],
    );
    let names: Vec<String> = commands(&out).into_iter().map(|(_, v)| v).collect();
    assert_eq!(names, ["GoingTo(w1-0)", "GoingTo(w9-9)"], "nothing after the failed drive");
    assert_eq!(out.at, (1, 0));
}

#[test]
fn an_emergency_stop_halts_a_drive_where_it_is_in_the_tick_it_arrives_and_keeps_the_goals() {
    let mut s = Scenario::seed();
    s.ticks = 120;
    // The first drive (w0-0 -> w5-2, 70 s) starts at tick 2; the stop arrives at tick 30, mid-way.
    s.uplinks = vec![(30, sealed("TCFILE 50 STOP\nCLSTP\n"))];
    let out = mission::run(&s, |_, _, _| {});
    let at = |tick| out.log.iter().filter(move |e| e.tick == tick).map(|e| e.event).collect::<Vec<_>>();
    let tick30 = at(30);
    assert!(tick30.contains(&Event::TcAccepted { sequence: 50, kind: Kind::Stop }), "{tick30:?}");
    assert!(tick30.iter().any(|e| matches!(e, Event::AutonomyChanged { to: Level::E1, automatic: false, .. })));
    // The rover's Stop reached the simulator in tick 30, and every device got one.
    let stops: Vec<i64> = commands(&out).into_iter().filter(|(_, v)| v == "Stop").map(|(t, _)| t).collect();
    assert_eq!(stops, [30, 30, 30, 30], "{:?}", commands(&out));
    // It stopped where it was: neither back at the start nor at the drive's end.
    assert!(out.at != (0, 0) && out.at != (5, 2), "the rover is at {:?}", out.at);
    // Nothing is dispatched after it, the goals wait in the book (no final feedback), and the stop
    // itself completed.
    assert!(!out.log.iter().any(|e| e.tick > 30 && matches!(e.event, Event::Dispatched { .. })));
    for goal in &out.goals {
        let finals = out.log.iter().filter(|e| {
            matches!(e.event, Event::GoalFeedback { goal: g, feedback: Feedback::Achieved | Feedback::Failed | Feedback::Dropped } if g == *goal)
        });
        assert_eq!(finals.count(), 0, "goal {goal:?} ended");
    }
    assert!(reports(&out).contains(&(50, 0, "completed".to_string())));
    assert_eq!(out.phase, Some(Phase::Suspended));
    // Ground raises the level again: the kept goals are planned from where the rover stopped.
    s.uplinks.push((60, sealed("TCFILE 51 LEVEL\nLEVEL E4\n")));
    s.ticks = 400;
    let out = mission::run(&s, |_, _, _| {});
    for goal in &out.goals {
        let achieved = Event::GoalFeedback { goal: *goal, feedback: Feedback::Achieved };
        assert!(out.log.iter().any(|e| e.event == achieved), "goal {goal:?} not achieved after LEVEL E4");
    }
}

#[test]
fn a_recalled_goal_is_dropped_and_the_plan_is_made_again_without_it() {
    let e4 = include_str!("../domains/rover/tc/e4-goals.tc").to_string();
    for (recall, kept, sent) in [("RECALL Mission Communicating(f2, w5-2, h55-45)", 0, "f1"), ("RECALL 1", 1, "f2")] {
        let mut s = Scenario::seed();
        s.goals.clear();
        s.ticks = 300;
        s.uplinks = vec![(0, e4.clone()), (5, sealed(&format!("TCFILE 5 E4\n{recall}\n")))];
        let out = mission::run(&s, |_, _, _| {});
        let posted: Vec<_> = out
            .log
            .iter()
            .filter_map(|e| match e.event {
                Event::GoalPosted { goal, from: Some(_), value, .. }
                    if value.state.as_str() == "Communicating" && value.args().len() == 3 =>
                {
                    Some(goal)
                }
                _ => None,
            })
            .collect();
        assert_eq!(posted.len(), 2, "{recall}");
        let recalled = posted[1 - kept];
        assert!(
            out.log.iter().any(|e| e.event == Event::GoalFeedback { goal: recalled, feedback: Feedback::Dropped }),
            "{recall}"
        );
        assert!(
            out.log.iter().any(|e| e.event == Event::GoalFeedback { goal: posted[kept], feedback: Feedback::Achieved }),
            "{recall}"
        );
        assert!(
            out.log.iter().any(|e| e.tick == 5 && matches!(e.event, Event::Replanning { .. })),
            "{recall}: no re-plan"
        );
        assert_eq!(out.sent, [sent], "{recall}");
        assert!(reports(&out).contains(&(5, 0, "completed".to_string())));
    }
}

#[test]
fn cinit_brings_every_device_to_rest_and_clears_a_failure() {
    let mut s = Scenario::seed();
    s.goals.clear();
    s.level = Level::E1;
    s.ticks = 40;
    s.faults = vec![gotcha_core::sim::Fault::Fail { device: gotcha_core::sim::device("Camera").unwrap(), nth: 1 }];
    s.uplinks = vec![(2, sealed("TCFILE 1 E1\nCPTU 90 0\nCCAM 1\n")), (20, sealed("TCFILE 2 E1\nCINIT\n"))];
    let out = mission::run(&s, |_, _, _| {});
    let camera: Vec<String> = out
        .log
        .iter()
        .filter_map(|e| match e.event {
            Event::Observed { timeline, value } if out.timelines[usize::from(timeline.0)] == "Camera" => {
                Some(value.to_string())
            }
            _ => None,
        })
        .collect();
    assert_eq!(camera.last().map(String::as_str), Some("Idle"), "{camera:?}");
    assert!(camera.iter().any(|v| v == "Failed"), "{camera:?}");
    let r = reports(&out);
    assert!(r.contains(&(1, 1, "Failed".to_string())), "{r:?}");
    // The CINIT completes once the PTU is parked again (90 degrees: 5 s).
    let completed = out.log.iter().find(|e| e.event == Event::TcCompleted { sequence: 2, index: 0 }).map(|e| e.tick);
    assert!(completed.is_some_and(|t| t >= 25), "{completed:?} {r:?}");
    let ptu = out.log.iter().rev().find_map(|e| match e.event {
        Event::Observed { timeline, value } if out.timelines[usize::from(timeline.0)] == "PTU" => {
            Some(value.to_string())
        }
        _ => None,
    });
    assert_eq!(ptu.as_deref(), Some("At(h0-0)"));
}

/// The automatic changes of level: (tick, from, to).
fn lowered(out: &Outcome) -> Vec<(u32, Level, Level)> {
    out.log
        .iter()
        .filter_map(|e| match e.event {
            Event::AutonomyChanged { from, to, automatic: true } => Some((e.tick, from, to)),
            _ => None,
        })
        .collect()
}

#[test]
fn a_re_plan_that_finds_no_plan_in_the_middle_of_the_mission_lowers_the_autonomy() {
    let mut s = Scenario::seed();
    // 30 s into the first drive the battery falls to a few units: the re-plan from there reaches no goal.
    s.faults = vec![gotcha_core::sim::Fault::BatteryDrop { second: 30, units: 92 }];
    let out = mission::run(&s, |_, _, _| {});
    assert!(out.log.iter().any(|e| e.tick < 30 && matches!(e.event, Event::PlanReady { .. })), "a first plan");
    let no_plan = out.log.iter().find(|e| e.event == Event::NoPlan).map(|e| e.tick);
    assert!(no_plan.is_some_and(|t| t >= 30), "{no_plan:?}");
    let l = lowered(&out);
    assert_eq!(l.len(), 1, "{l:?}");
    assert!(l[0].0 >= no_plan.unwrap() && (l[0].1, l[0].2) == (Level::E4, Level::E3), "{l:?}");
}

#[test]
fn deliberations_that_keep_overrunning_their_latency_lower_the_autonomy() {
    let mut s = Scenario::seed();
    // One expansion a tick, a latency of one tick: no deliberation finds a plan in time, and each new
    // goal starts another one.
    s.budget = 1;
    s.config.slice = 1;
    s.config.latency = 1;
    for (tick, file, waypoint) in [(3, "f3", "w1-1"), (6, "f4", "w2-2")] {
        let mut g = s.goals[1].clone();
        (g.tick, g.file, g.waypoint) = (tick, file.into(), waypoint.into());
        s.goals.push(g);
    }
    s.ticks = 20;
    let out = mission::run(&s, |_, _, _| {});
    let overruns: Vec<u32> =
        out.log.iter().filter(|e| matches!(e.event, Event::LatencyExceeded { .. })).map(|e| e.tick).collect();
    assert_eq!(overruns.len(), 3, "{overruns:?}");
    let l = lowered(&out);
    assert_eq!(l.len(), 1, "{l:?}");
    assert!(l[0].0 >= overruns[2] && (l[0].1, l[0].2) == (Level::E4, Level::E3), "{l:?} {overruns:?}");
    assert!(!out.log.iter().any(|e| matches!(e.event, Event::Dispatched { .. })), "nothing dispatched");
    // The goals were kept, not failed.
    assert!(!out.log.iter().any(|e| matches!(e.event, Event::GoalFeedback { feedback: Feedback::Failed, .. })));
    assert_eq!(out.phase, Some(Phase::Suspended));
}
