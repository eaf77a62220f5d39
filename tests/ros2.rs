//! Whole missions across ROS 2: the controller in the test's thread, its five executive timelines on
//! the topics of domains/rover/ros2.txt, and the rover's functional layer as ROS 2 nodes in another
//! DDS participant, over loopback, each test in a DDS domain of its own. A tick takes 50 ms of wall time
//! for the nodes to answer. The faults: a node that stops answering, one that restarts, one that joins
//! late. Then interoperability: the seed mission through a rover node in Python on Eclipse Cyclone DDS
//! (ignored under plain `cargo test`: tests/ros2/run makes its virtual environment and runs it).
//!
//! Every assertion is on the agent's log and on what the rover, on the far side of the middleware, did.

use gotcha_core::agent::{Event, Feedback, Replan};
use gotcha_core::sim::{Record, Sim};
use gotcha_core::time::Time;
use gotcha_hosted::mission::{Outcome, Scenario, Station};
use gotcha_hosted::ros2;
use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

const PERIOD: Duration = Duration::from_millis(50);

/// DDS domain `test` of this run's own, away from any ROS 2 system on the machine (domain 0) and from the
/// other tests, which run at the same time on the same topics.
fn domain(test: u16) -> u16 {
    100 + 4 * (std::process::id() % 30) as u16 + test
}

/// A ground segment that only listens.
struct Quiet;

impl Station for Quiet {
    fn downlink(&mut self, _: u32, _: &[gotcha_core::agent::log::Entry], _: &[String]) {}
}

/// The seed mission, long enough for both goals with the middleware's latency (124 ticks locally).
fn seed() -> Scenario {
    Scenario { ticks: 170, ..Scenario::seed() }
}

fn run(scenario: &Scenario, domain: u16) -> Outcome {
    let out = ros2::run(scenario, &mut Quiet, domain, PERIOD).unwrap();
    if std::env::var_os("AGENT_TRACE").is_some() {
        for e in &out.log {
            eprintln!("{:4} {}", e.tick, gotcha_hosted::mission::describe(e, &out.timelines));
        }
    }
    assert!(!out.log.iter().any(|e| e.event == Event::PlanInvalid), "a plan failed validation");
    out
}

/// The ticks the Planning Reactor planned again for `reason`.
fn replans(out: &Outcome, reason: Replan) -> Vec<u32> {
    out.log.iter().filter(|e| e.event == Event::Replanning { reason }).map(|e| e.tick).collect()
}

/// What the rover did, in text: `picture f2 w5-2 h55-45`, `sent f2` (sorted).
fn did(records: &[Record]) -> Vec<String> {
    let mut lines: Vec<String> = records
        .iter()
        .filter_map(|r| match r {
            Record::Picture(file, at, ptu) => Some(format!(
                "picture {file} {} {}",
                gotcha_core::sim::CellName('w', *at),
                gotcha_core::sim::CellName('h', *ptu)
            )),
            Record::Sent(file) => Some(format!("sent {file}")),
            Record::Command(..) => None,
        })
        .collect();
    lines.sort();
    lines
}

const BOTH: [&str; 4] = ["picture f1 w4-5 h35-45", "picture f2 w5-2 h55-45", "sent f1", "sent f2"];

/// The simulated rover of `scenario` served in a thread of its own, in lives: each life serves until the
/// controller's clock reaches its end (none: until the mission is over), then the node is gone for the
/// wall time given; `between` is done to the rover between two lives. Returns what the rover did.
struct Rover {
    done: Arc<AtomicBool>,
    thread: std::thread::JoinHandle<Vec<Record>>,
}

impl Rover {
    fn serve(
        scenario: &Scenario,
        domain: u16,
        lives: Vec<(Option<i64>, Duration)>,
        between: fn(&mut Sim, Time),
    ) -> Rover {
        let done = Arc::new(AtomicBool::new(false));
        let (sim, stop) = (scenario.rover().unwrap(), done.clone());
        let thread = std::thread::spawn(move || {
            let sim = RefCell::new(sim);
            let records = Mutex::new(Vec::new());
            let mut last = Time(0);
            for (end, gone) in lives {
                std::thread::sleep(gone);
                let mut serving = |now: Option<Time>| {
                    last = now.unwrap_or(last);
                    !stop.load(Ordering::Relaxed) && end.is_none_or(|end| now.is_none_or(|t| t < Time(end * 1_000_000)))
                };
                let mut did = |r| records.lock().unwrap().push(r);
                ros2::serve(&sim, domain, &mut || panic!("the controller's clock went back"), &mut serving, &mut did)
                    .unwrap();
                between(&mut sim.borrow_mut(), last);
            }
            records.into_inner().unwrap()
        });
        Rover { done, thread }
    }

    fn records(self) -> Vec<Record> {
        self.done.store(true, Ordering::Relaxed);
        self.thread.join().unwrap()
    }
}

fn nothing(_: &mut Sim, _: Time) {}

#[test]
fn a_rover_node_that_stops_answering_mid_drive_is_a_missed_bound_a_replan_and_autonomy_lowered() {
    let scenario = Scenario { ticks: 320, ..seed() };
    // The node serves until the controller's time 20 s, in the middle of the first drive (w0-0 to w5-2,
    // 70 s from time 1), and is never heard from again.
    let rover = Rover::serve(&scenario, domain(0), vec![(Some(20), Duration::ZERO)], nothing);
    let out = run(&scenario, domain(0));
    let records = rover.records();
    // The drive's end never came: its bound (71 s, late by 50 % + 10 s: 116 s) is missed, and the
    // Planning Reactor plans again.
    let missed = replans(&out, Replan::MissedBound);
    assert!(missed.first().is_some_and(|&t| (110..=125).contains(&t)), "missed bounds at {missed:?}");
    // The base was last seen driving; nothing was ever achieved on it, and no picture was taken.
    let base = out.timelines.iter().position(|t| t == "RobotBase").unwrap();
    let seen: Vec<String> = out
        .log
        .iter()
        .filter_map(|e| match e.event {
            Event::Observed { timeline, value } if usize::from(timeline.0) == base => Some(value.to_string()),
            _ => None,
        })
        .collect();
    assert_eq!(seen.first().map(String::as_str), Some("At(w0-0)"));
    assert!(!seen.iter().any(|v| v == "At(w5-2)"), "{seen:?}");
    assert!(did(&records).is_empty(), "{:?}", did(&records));
    // With the base still driving as far as anyone knows, no plan reaches the goals: the hard goal fails,
    // autonomy is lowered on board, and the base is told to stop.
    assert_eq!(out.achieved(true), (0, 1));
    let no_plan = out.log.iter().find(|e| e.event == Event::NoPlan).map(|e| e.tick);
    assert!(no_plan.is_some_and(|t| t > missed[0]), "no plan at {no_plan:?}");
    assert!(out.autonomy_lowered());
    let stop = out.log.iter().any(|e| match e.event {
        Event::GoalPosted { timeline, value, from: Some(_), .. } => {
            usize::from(timeline.0) == base && value.state.is("Stop")
        }
        _ => false,
    });
    assert!(stop, "the base is not told to stop");
}

#[test]
fn a_rover_node_that_restarts_mid_drive_is_seen_where_it_stopped_and_the_mission_replans_from_there() {
    let scenario = seed();
    // The node goes down at the controller's time 30 s, in the middle of the first drive; its drivers stop
    // the motors (the base stops where it has got to), and a new node comes up a second later.
    let stop = |sim: &mut Sim, now: Time| sim.reset(now);
    let lives = vec![(Some(30), Duration::ZERO), (None, Duration::from_secs(1))];
    let rover = Rover::serve(&scenario, domain(1), lives, stop);
    let out = run(&scenario, domain(1));
    let records = rover.records();
    // The new node's first report is the base at rest short of w5-2: an observation the plan did not
    // expect, and a re-plan from where the base is.
    let unexpected = replans(&out, Replan::Unexpected);
    assert!(unexpected.first().is_some_and(|&t| (30..=60).contains(&t)), "unexpected at {unexpected:?}");
    assert_eq!(out.achieved(true), (1, 1));
    assert_eq!(out.achieved(false), (1, 1));
    assert_eq!(did(&records), BOTH);
    assert_eq!(out.at, (4, 5));
}

#[test]
fn a_controller_waits_for_rover_nodes_that_join_late_and_starts_on_what_they_report() {
    let scenario = seed();
    // The rover's nodes come up 3 s after the controller.
    let rover = Rover::serve(&scenario, domain(2), vec![(None, Duration::from_secs(3))], nothing);
    let started = std::time::Instant::now();
    let out = run(&scenario, domain(2));
    let records = rover.records();
    assert!(started.elapsed() >= Duration::from_secs(3) + PERIOD * scenario.ticks);
    // The first observations are the nodes' reports, not defaults.
    let first: Vec<String> = out
        .log
        .iter()
        .filter(|e| e.tick == 0)
        .filter_map(|e| match e.event {
            Event::Observed { timeline, value } => Some(format!("{} {value}", out.timeline(timeline))),
            _ => None,
        })
        .collect();
    for expected in ["RobotBase At(w0-0)", "PTU At(h0-0)", "Camera Idle", "Communication Idle", "Power Level(100)"] {
        assert!(first.iter().any(|o| o == expected), "{expected} not in {first:?}");
    }
    assert_eq!(out.fate(out.goals[0]), Some(Feedback::Achieved));
    assert_eq!(out.fate(out.goals[1]), Some(Feedback::Achieved));
    assert_eq!(did(&records), BOTH);
}

/// The Python node, killed when the test ends, however it ends.
struct Python(std::process::Child);

impl Drop for Python {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
#[ignore = "needs Cyclone DDS for Python: tests/ros2/run"]
fn the_seed_mission_achieves_both_goals_through_a_rover_node_in_python_on_cyclone_dds() {
    use std::io::Read;
    let python = std::env::var("GOTCHA_CYCLONE_PYTHON").expect("GOTCHA_CYCLONE_PYTHON names a python with cyclonedds");
    let dir = env!("CARGO_MANIFEST_DIR");
    let (script, routes) = (format!("{dir}/ros2/rover_node.py"), format!("{dir}/../domains/rover/ros2.txt"));
    let mut node = Python(
        std::process::Command::new(python)
            .args([script.as_str(), &domain(3).to_string(), &routes, "120"])
            .stdout(std::process::Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let scenario = seed();
    let out = run(&scenario, domain(3));
    let _ = node.0.kill();
    let mut printed = String::new();
    node.0.stdout.take().unwrap().read_to_string(&mut printed).unwrap();
    let mut did: Vec<&str> = printed.lines().collect();
    did.sort_unstable();
    assert_eq!(did, BOTH);
    assert_eq!(out.fate(out.goals[0]), Some(Feedback::Achieved));
    assert_eq!(out.fate(out.goals[1]), Some(Feedback::Achieved));
    // Planned once, for the goals, and never again: the Python rover's durations are the plan's.
    let replanned = |e: &&gotcha_core::agent::log::Entry| matches!(e.event, Event::Replanning { .. });
    let replans: Vec<_> = out.log.iter().filter(replanned).map(|e| e.event).collect();
    assert_eq!(replans, [Event::Replanning { reason: Replan::Goals }]);
    assert_eq!((out.at, out.battery), ((4, 5), 89));
}
