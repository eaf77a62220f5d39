//! The paper's scenarios (sections 4.2-4.5) on the T-REX agent with the Planning Reactor and four
//! executive reactors over a small simulated rover: nominal, unexpected observation, missed bound, a goal
//! injected mid-execution, a soft goal made infeasible by the battery, an infeasible hard goal. Every
//! assertion is on goals' feedback, dispatched tokens, times and the world, read from the agent's log.

use gotcha_core::agent::executive::Executive;
use gotcha_core::agent::log::Entry;
use gotcha_core::agent::model::Model;
use gotcha_core::agent::planning::{Config, Phase, PlanningMemory, PlanningReactor};
use gotcha_core::agent::{Agent, Event, Feedback, Goal, GoalId, Value};
use gotcha_core::num::Fixed;
use gotcha_core::pddl::{Domain, Problem};
use gotcha_core::plan::validate::Validator;
use gotcha_core::port::{Device, DeviceError, ExternalFunctions};
use gotcha_core::time::{Duration, Time};
use gotcha_core::timeline::Mapping;
use gotcha_hosted::boxed;
use std::cell::RefCell;
use std::rc::Rc;

const DOMAIN: &str = include_str!("../domains/rover/domain.pddl");
const INITIAL: &str = include_str!("../domains/rover/initial.pddl");
const MAPPING: &str = include_str!("../domains/rover/timelines.txt");
const MODEL: &str = include_str!("../domains/rover/reactor.txt");
const SECOND: i64 = 1_000_000;

/// `w4-5` -> (4, 5), `h35-45` -> (35, 45).
fn coords(name: &str) -> (i64, i64) {
    let (a, b) = name[1..].split_once('-').unwrap();
    (a.parse().unwrap(), b.parse().unwrap())
}

fn manhattan(a: (i64, i64), b: (i64, i64)) -> i64 {
    (a.0 - b.0).abs() + (a.1 - b.1).abs()
}

/// An activity of a device: its value, when it ends, and where it leaves the base or PTU.
type Activity = (Value, Time, (i64, i64));

/// A rover on an obstacle-free grid: 10 s and 1 battery unit per grid step, the PTU slews 20 degrees a
/// second, a picture takes 2 s and sending a file 5 s (the seed problem's numbers).
#[derive(Default)]
struct Rover {
    at: (i64, i64),
    ptu: (i64, i64),
    /// Running activity of each device (base, PTU, camera, radio): its value, end, and where it ends.
    running: [Option<Activity>; 4],
    /// The next drive ends here instead of at its target (an unexpected observation).
    divert: Option<(i64, i64)>,
    /// The next drive command is accepted and silently lost (a missed bound).
    lose_next_drive: bool,
    commands: Vec<(Time, Value)>,
}

struct Dev(Rc<RefCell<Rover>>, usize);

impl Device for Dev {
    fn command(&mut self, value: &Value, now: Time) -> Result<(), DeviceError> {
        let mut r = self.0.borrow_mut();
        r.commands.push((now, *value));
        if r.running[self.1].is_some() {
            return Err(DeviceError::Busy);
        }
        let arg = value.args().first().map(|a| a.as_str().to_string()).unwrap_or_default();
        let (seconds, target) = match (self.1, value.state.as_str()) {
            (0, "GoingTo") => {
                if std::mem::take(&mut r.lose_next_drive) {
                    return Ok(());
                }
                let t = coords(&arg);
                (manhattan(r.at, t) * 10, r.divert.take().unwrap_or(t))
            }
            (1, "PointingTo") => {
                let t = coords(&arg);
                (manhattan(r.ptu, t) / 20, t)
            }
            (2, "TakingPicture") => (2, (0, 0)),
            (3, "Communicating") => (5, (0, 0)),
            _ => return Err(DeviceError::Unknown),
        };
        r.running[self.1] = Some((*value, now.plus(Duration(seconds * SECOND)), target));
        Ok(())
    }

    fn stop(&mut self, _now: Time) {
        self.0.borrow_mut().running[self.1] = None;
    }

    fn state(&mut self, now: Time) -> Value {
        let mut r = self.0.borrow_mut();
        if let Some((v, end, target)) = r.running[self.1] {
            if now < end {
                return v;
            }
            r.running[self.1] = None;
            match self.1 {
                0 => r.at = target,
                1 => r.ptu = target,
                _ => {}
            }
        }
        match self.1 {
            0 => Value::new("At", &[&format!("w{}-{}", r.at.0, r.at.1)]).unwrap(),
            1 => Value::new("At", &[&format!("h{}-{}", r.ptu.0, r.ptu.1)]).unwrap(),
            _ => Value::new("Idle", &[]).unwrap(),
        }
    }
}

/// The path planner and PTU model, from the same grid.
struct Paths;

impl ExternalFunctions for Paths {
    fn evaluate(&mut self, name: &str, args: &[&str]) -> Option<Fixed> {
        let (a, b) = (coords(args.first()?), coords(args.get(1)?));
        if a == b {
            return None;
        }
        let steps = manhattan(a, b);
        Some(Fixed::from_int(match name {
            "connected" => 1,
            "pathplanner_time" => steps * 10,
            "pathplanner_battery" => steps,
            "ptu_time" => steps / 20,
            _ => return None,
        }))
    }
}

/// What a run left behind.
struct Run {
    log: Vec<Entry>,
    commands: Vec<(Time, Value)>,
    phase: Phase,
    /// G1 and G2's ids.
    goals: [GoalId; 2],
    /// The rover's final position.
    at: (i64, i64),
}

impl Run {
    fn feedback(&self, goal: GoalId) -> Vec<Feedback> {
        self.log
            .iter()
            .filter_map(|e| match e.event {
                Event::GoalFeedback { goal: g, feedback } if g == goal => Some(feedback),
                _ => None,
            })
            .collect()
    }

    fn count(&self, f: impl Fn(&Event) -> bool) -> usize {
        self.log.iter().filter(|e| f(&e.event)).count()
    }

    /// The tick of the first event matching `f`.
    fn first(&self, f: impl Fn(&Event) -> bool) -> Option<u32> {
        self.log.iter().find(|e| f(&e.event)).map(|e| e.tick)
    }
}

/// Runs the seed mission for `ticks` one-second ticks: G1 (hard) posted at tick 0, G2 (soft, priority 8)
/// posted at tick `g2_at`. `setup` prepares the rover.
fn mission(battery: i64, g2_at: u32, ticks: u32, setup: impl FnOnce(&mut Rover)) -> Run {
    let mut domain: Box<Domain> = Box::default();
    domain.parse(DOMAIN).unwrap();
    let initial_text = INITIAL.replace("(= (battery r1) 100)", &format!("(= (battery r1) {battery})"));
    let mut initial: Box<Problem> = Box::default();
    initial.parse(&initial_text, &domain).unwrap();
    let mapping = Mapping::parse(MAPPING).unwrap();
    let model = Model::parse(MODEL, &domain).unwrap();
    let rover = Rc::new(RefCell::new(Rover::default()));
    setup(&mut rover.borrow_mut());
    let mut paths = Paths;
    let mut mem: Box<PlanningMemory> = boxed();
    let mut validator: Box<Validator> = boxed();
    let mut planning =
        PlanningReactor::new(&domain, &mapping, &model, &mut paths, &mut mem, &initial, Config::default())
            .unwrap()
            .with_validator(&mut validator);
    let mut devs: Vec<Dev> = (0..4).map(|i| Dev(rover.clone(), i)).collect();
    let mut execs: Vec<Executive> = devs
        .iter_mut()
        .zip(["RobotBase", "PTU", "Camera", "Communication"])
        .map(|(d, name)| Executive::new(name, d))
        .collect();
    let mut agent = Agent::new(Duration(SECOND));
    agent.add(&mut planning).unwrap();
    for e in &mut execs {
        agent.add(e).unwrap();
    }
    agent.init().unwrap();
    let mission = agent.timelines().find("Mission").unwrap();
    let goal =
        |f: &str, w: &str, h: &str, p: u8| Goal::new(mission, Value::new("Communicating", &[f, w, h]).unwrap(), p);
    let g1 = agent.post_goal(goal("f1", "w4-5", "h35-45", 10)).unwrap();
    let mut g2 = GoalId(0);
    let mut log = Vec::new();
    for t in 0..ticks {
        if t == g2_at {
            g2 = agent.post_goal(goal("f2", "w5-2", "h55-45", 8)).unwrap();
        }
        agent.tick(16);
        while let Some(e) = agent.log.pop() {
            log.push(e);
        }
    }
    drop(agent);
    // Every plan the reactor ran was accepted by the validator first.
    assert!(!log.iter().any(|e| e.event == Event::PlanInvalid), "a plan failed validation");
    drop(execs);
    let phase = planning.phase();
    let r = rover.borrow();
    if std::env::var_os("AGENT_TRACE").is_some() {
        for e in &log {
            eprintln!("{:4} {:?}", e.tick, e.event);
        }
        eprintln!("{}", mem.text);
    }
    Run { log, commands: r.commands.clone(), phase, goals: [g1, g2], at: r.at }
}

fn drives(run: &Run) -> Vec<String> {
    run.commands.iter().filter(|(_, v)| v.state.as_str() == "GoingTo").map(|(_, v)| v.to_string()).collect()
}

#[test]
fn nominal_both_goals_achieved_in_one_plan() {
    let run = mission(100, 0, 200, |_| {});
    let [g1, g2] = run.goals;
    assert_eq!(run.feedback(g1), [Feedback::Accepted, Feedback::Achieved]);
    assert_eq!(run.feedback(g2), [Feedback::Accepted, Feedback::Achieved]);
    // Both goals are planned together (one plan after the second goal), with the paper's metric.
    let plans: Vec<Fixed> = run
        .log
        .iter()
        .filter_map(|e| if let Event::PlanReady { metric, .. } = e.event { Some(metric) } else { None })
        .collect();
    assert_eq!(plans.last().copied(), Some(Fixed::from_raw(119_001_000)), "plans {plans:?}");
    assert_eq!(drives(&run), ["GoingTo(w5-2)", "GoingTo(w4-5)"]);
    assert_eq!(run.at, (4, 5));
    assert_eq!(run.phase, Phase::Idle);
    // Every step of the plan was dispatched once, and its command issued in the tick it was dispatched.
    let steps = run
        .log
        .iter()
        .rev()
        .find_map(|e| if let Event::PlanReady { steps, .. } = e.event { Some(steps) } else { None });
    let dispatched = run.count(|e| matches!(e, Event::Dispatched { .. }));
    assert_eq!(Some(dispatched as u16), steps);
    assert_eq!(dispatched, run.commands.len());
    let commands = |state: &str| run.commands.iter().filter(|(_, v)| v.state.as_str() == state).count();
    assert_eq!((commands("TakingPicture"), commands("Communicating")), (2, 2));
    assert!(commands("PointingTo") >= 2);
    assert_eq!(run.count(|e| matches!(e, Event::NoPlan | Event::ReactorFailed { .. })), 0);
}

#[test]
fn an_unexpected_arrival_replans_from_the_observed_position() {
    let run = mission(100, 0, 260, |r| r.divert = Some((4, 2)));
    let [g1, g2] = run.goals;
    assert_eq!(run.feedback(g1), [Feedback::Accepted, Feedback::Achieved]);
    assert_eq!(run.feedback(g2), [Feedback::Accepted, Feedback::Achieved]);
    assert_eq!(run.count(|e| matches!(e, Event::Replanning { reason: gotcha_core::agent::Replan::Unexpected })), 1);
    // The new plan starts from w4-2, where the rover really is: back to w5-2, then w4-5.
    assert_eq!(drives(&run), ["GoingTo(w5-2)", "GoingTo(w5-2)", "GoingTo(w4-5)"]);
    assert_eq!(run.at, (4, 5));
}

#[test]
fn a_missed_bound_replans_and_dispatches_again() {
    let run = mission(100, 0, 300, |r| r.lose_next_drive = true);
    let [g1, g2] = run.goals;
    assert_eq!(run.feedback(g1), [Feedback::Accepted, Feedback::Achieved]);
    assert_eq!(run.feedback(g2), [Feedback::Accepted, Feedback::Achieved]);
    let missed = run.first(|e| matches!(e, Event::Replanning { reason: gotcha_core::agent::Replan::MissedBound }));
    // The first drive's start window is the plan's slack wide (60 s): missed after it closes, not before.
    let first_dispatch = run.first(|e| matches!(e, Event::Dispatched { .. })).unwrap();
    let missed = missed.expect("no missed-bound re-plan");
    assert!(
        missed > first_dispatch + 60 && missed < first_dispatch + 70,
        "dispatched {first_dispatch}, missed {missed}"
    );
    assert_eq!(drives(&run)[..2], ["GoingTo(w5-2)", "GoingTo(w5-2)"]);
}

#[test]
fn a_goal_injected_mid_execution_joins_the_new_plan() {
    let run = mission(100, 30, 300, |_| {});
    let [g1, g2] = run.goals;
    assert_eq!(run.feedback(g1), [Feedback::Accepted, Feedback::Achieved]);
    assert_eq!(run.feedback(g2), [Feedback::Accepted, Feedback::Achieved]);
    // G1 alone sends the rover straight to w4-5; G2 arrives while it drives and is planned from there.
    assert_eq!(drives(&run), ["GoingTo(w4-5)", "GoingTo(w5-2)"]);
    let replans: Vec<u32> = run
        .log
        .iter()
        .filter(|e| matches!(e.event, Event::Replanning { reason: gotcha_core::agent::Replan::Goals }))
        .map(|e| e.tick)
        .collect();
    assert_eq!(replans, [0, 30], "G1 is planned alone at first; G2's arrival re-plans at once");
}

#[test]
fn a_soft_goal_the_battery_cannot_afford_is_dropped() {
    // w0-0 -> w4-5 costs 9 units; any tour with w5-2 costs at least 11.
    let run = mission(10, 0, 200, |_| {});
    let [g1, g2] = run.goals;
    assert_eq!(run.feedback(g1), [Feedback::Accepted, Feedback::Achieved]);
    assert_eq!(run.feedback(g2), [Feedback::Accepted, Feedback::Dropped]);
    assert_eq!(drives(&run), ["GoingTo(w4-5)"]);
}

#[test]
fn an_infeasible_hard_goal_is_reported_and_nothing_is_dispatched() {
    let run = mission(5, 0, 60, |_| {});
    let [g1, g2] = run.goals;
    assert!(run.feedback(g1).ends_with(&[Feedback::Failed]), "{:?}", run.feedback(g1));
    assert!(run.count(|e| matches!(e, Event::NoPlan)) >= 1);
    assert_eq!(run.count(|e| matches!(e, Event::Dispatched { .. })), 0);
    assert!(run.commands.is_empty());
    assert_eq!(run.phase, Phase::NoPlan);
    assert!(!run.feedback(g2).contains(&Feedback::Achieved));
}
