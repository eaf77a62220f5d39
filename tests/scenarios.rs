//! The scenario files of `domains/rover/scenarios/` end to end, as `gotcha run` runs them: each is
//! loaded, run on the simulated rover with its downlink in a temporary folder, and the assertions read
//! the telemetry JSON lines it wrote (`telemetry.jsonl`), the plans and the Gantt chart. Then the uplink
//! folder: files taken from the inbox only once complete, moved to accepted/ or rejected/.

use gotcha_hosted::mission::{self, Outcome, PlanRecord, Scenario, Station};
use gotcha_hosted::scenario::{self, Loaded};
use gotcha_hosted::uplink::{Inbox, Link};
use serde_json::{Value, json};
use std::fs;
use std::path::{Path, PathBuf};

fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../domains/rover/scenarios").join(format!("{name}.toml"))
}

/// An empty temporary folder of its own.
fn temp(name: &str) -> PathBuf {
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("gotcha-scenarios-{}", std::process::id())).join(format!("{name}-{n}"));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

struct Run {
    loaded: Loaded,
    out: Outcome,
    telemetry: Vec<Value>,
    downlink: PathBuf,
}

impl Run {
    /// The telemetry lines of `event` whose fields include `fields`.
    fn find(&self, event: &str, fields: Value) -> Vec<&Value> {
        self.telemetry
            .iter()
            .filter(|l| l["event"] == event && fields.as_object().unwrap().iter().all(|(k, v)| &l[k] == v))
            .collect()
    }

    fn ticks(&self, event: &str, fields: Value) -> Vec<u64> {
        self.find(event, fields).iter().map(|l| l["tick"].as_u64().unwrap()).collect()
    }

    /// Every value `timeline` was observed holding.
    fn observed(&self, timeline: &str) -> Vec<String> {
        self.find("Observed", json!({ "timeline": timeline })).iter().map(|l| l["value"].to_string()).collect()
    }

    /// Mission goals achieved, from the telemetry: the ids the scenario or E4 files posted on Mission.
    fn mission_achieved(&self) -> usize {
        let posted = self.find("GoalPosted", json!({ "timeline": "Mission" }));
        posted
            .iter()
            .filter(|g| !self.find("GoalFeedback", json!({ "goal": g["goal"], "feedback": "Achieved" })).is_empty())
            .count()
    }
}

fn read_telemetry(dir: &Path) -> Vec<Value> {
    let text = fs::read_to_string(dir.join("telemetry.jsonl")).unwrap();
    text.lines().map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}"))).collect()
}

fn run_with(loaded: Loaded, name: &str, station_dir: Option<&Path>) -> Run {
    let dir = temp(name);
    let mut link = Link::open(station_dir, &dir).unwrap();
    let out = mission::run_with(&loaded.scenario, &mut link);
    assert_eq!(link.error, None);
    let downlink = link.downlink.dir.clone();
    drop(link);
    if std::env::var_os("AGENT_TRACE").is_some() {
        for e in &out.log {
            eprintln!("{}", mission::describe(e, &out.timelines));
        }
    }
    assert!(!out.log.iter().any(|e| e.event == gotcha_core::agent::Event::PlanInvalid), "a plan failed validation");
    let telemetry = read_telemetry(&downlink);
    let tokens = out.plans.iter().map(|p| p.tokens.len()).sum::<usize>();
    assert_eq!(telemetry.len(), out.log.len() + tokens, "one line per log entry and per adopted plan's token");
    Run { loaded, out, telemetry, downlink }
}

fn run(name: &str) -> Run {
    let loaded = scenario::load(&scenario_path(name)).unwrap_or_else(|e| panic!("{e}"));
    run_with(loaded, name, None)
}

#[test]
fn the_seed_file_is_the_built_in_seed_mission() {
    let file = scenario::load(&scenario_path("seed")).unwrap();
    let seed = Scenario::seed();
    assert_eq!(file.scenario.initial_problem(), seed.initial_problem());
    assert_eq!(seed.initial_problem(), mission::INITIAL, "the built-in mission starts from initial.pddl as it is");
    let (a, b) = (mission::run(&file.scenario, |_, _, _| {}), mission::run(&seed, |_, _, _| {}));
    assert_eq!(a.log, b.log);
}

#[test]
fn the_nominal_seed_mission_achieves_both_goals() {
    let r = run("seed");
    assert_eq!(r.mission_achieved(), 2);
    assert!(r.loaded.expect.met(&r.out));
    assert_eq!(r.find("PlanReady", json!({})).len(), 1, "one plan for both goals");
    assert!(r.find("Replanning", json!({ "reason": "Goals" })).len() == 1);
    // The telemetry line format.
    let first = &r.telemetry[0];
    assert_eq!(first, &json!({ "tick": 0, "id": 3, "event": "Observed", "timeline": "Mission", "value": "Idle" }));
    // The plan, downlinked in IPC format.
    let plan = fs::read_to_string(r.downlink.join("plan-1.txt")).unwrap();
    assert!(plan.starts_with("0.000: (robotbase_goingto r1 w0-0 w5-2) [70.000]"), "{plan}");
    assert!(r.observed("RobotBase").contains(&"\"At(w4-5)\"".to_string()));
    // And token by token in telemetry, right after the entries of the tick that adopted it.
    let ready = r.telemetry.iter().position(|l| l["event"] == "PlanReady").unwrap();
    let tick = &r.telemetry[ready]["tick"];
    let first = r.telemetry.iter().position(|l| l["event"] == "PlanToken").unwrap();
    assert!(r.telemetry[ready..first].iter().all(|l| l["tick"] == *tick && l["event"] != "PlanToken"));
    let tokens: Vec<&Value> = r.telemetry[first..].iter().take_while(|l| l["event"] == "PlanToken").collect();
    assert_eq!(tokens.len(), plan.lines().count());
    assert_eq!(tokens.len(), r.telemetry.iter().filter(|l| l["event"] == "PlanToken").count(), "one plan");
    let planned = &r.out.plans[0].tokens[0];
    let seconds = |key: &str| tokens[0][key].as_f64().map(|s| (s * 1e6).round() as i64);
    assert_eq!(
        (&tokens[0]["id"], &tokens[0]["step"], &tokens[0]["timeline"], &tokens[0]["value"]),
        (&json!(25), &json!(0), &json!("RobotBase"), &json!("GoingTo(w5-2)"))
    );
    let windows = ["start_min", "start_max", "end_min", "end_max"].map(seconds);
    let (start, end) = (planned.start, planned.end);
    assert_eq!(windows, [start.0, start.1, end.0, end.1].map(|t| Some(t.0)));
}

#[test]
fn an_e4_file_gives_the_goals_and_their_priorities() {
    let r = run("e4-goals");
    assert_eq!(r.ticks("TcAccepted", json!({ "sequence": 4, "kind": "E4" })), [0]);
    let priorities: Vec<u8> = r.out.mission.iter().map(|g| g.priority).collect();
    assert_eq!(priorities, [10, 8]);
    assert_eq!(r.mission_achieved(), 2);
    assert_eq!((r.out.achieved(true), r.out.achieved(false)), ((1, 1), (1, 1)));
}

#[test]
fn an_e1_file_drives_the_rover() {
    let r = run("e1-drive");
    assert_eq!(r.ticks("TcAccepted", json!({ "sequence": 1, "kind": "E1" })), [2]);
    assert_eq!(r.observed("RobotBase"), ["\"At(w0-0)\"", "\"GoingTo(w4-5)\"", "\"At(w4-5)\""]);
    assert!(r.observed("PTU").contains(&"\"At(h35-45)\"".to_string()));
    assert_eq!(r.find("Observed", json!({ "timeline": "Camera", "value": "TakingPicture(f1)" })).len(), 1);
    assert_eq!(r.find("Observed", json!({ "timeline": "Communication", "value": "Communicating(f1)" })).len(), 1);
    assert_eq!(r.out.sent, ["f1"]);
}

#[test]
fn an_e2_schedule_runs_at_its_times() {
    let r = run("e2-schedule");
    assert_eq!(r.ticks("TcAccepted", json!({ "sequence": 7, "kind": "E2" })), [1]);
    // Each command is posted at its time (12.5 s at the first tick after it) and seen running then.
    assert_eq!(r.ticks("GoalPosted", json!({ "timeline": "PTU", "value": "PointingTo(h20-0)" })), [10]);
    assert_eq!(r.ticks("GoalPosted", json!({ "timeline": "RobotBase", "value": "GoingTo(w1-0)" })), [13]);
    assert_eq!(r.ticks("GoalPosted", json!({ "timeline": "Camera", "value": "TakingPicture(f3)" })), [40]);
    let driving = r.ticks("Observed", json!({ "timeline": "RobotBase", "value": "GoingTo(w1-0)" }));
    assert!(driving.len() == 1 && (13..=14).contains(&driving[0]), "{driving:?}");
}

#[test]
fn an_e3_procedure_fires_on_its_observation() {
    let r = run("e3-procedure");
    assert_eq!(r.ticks("TcAccepted", json!({ "sequence": 3, "kind": "E3" })), [1]);
    let arrived = r.ticks("Observed", json!({ "timeline": "RobotBase", "value": "At(w2-0)" }));
    assert_eq!(arrived.len(), 1);
    // The second block's first command is posted the tick after its trigger was observed, not before.
    let pointed = r.ticks("GoalPosted", json!({ "timeline": "PTU", "value": "PointingTo(h40-0)" }));
    assert_eq!(pointed, [arrived[0] + 1]);
    assert_eq!(r.find("Observed", json!({ "timeline": "Camera", "value": "TakingPicture(f5)" })).len(), 1);
}

#[test]
fn malformed_files_are_each_rejected_whole_with_nothing_executed() {
    let r = run("malformed");
    assert_eq!(r.find("TcAccepted", json!({})).len(), 1, "only the good file");
    let reasons: Vec<(u64, &str)> = r
        .find("TcRejected", json!({}))
        .iter()
        .map(|l| (l["tick"].as_u64().unwrap(), l["reason"].as_str().unwrap()))
        .collect();
    assert_eq!(
        reasons,
        [
            (2, "BadCrc"),
            (3, "UnknownCommand"),
            (4, "WrongLevel"),
            (5, "MissingTrailer"),
            (6, "Replayed"),
            (7, "TooManyCommands")
        ]
    );
    // Nothing of them ran: the only command is the good file's drive to w1-0.
    let posted: Vec<&str> = r.find("GoalPosted", json!({})).iter().map(|l| l["value"].as_str().unwrap()).collect();
    assert_eq!(posted, ["GoingTo(w1-0)"]);
    assert_eq!(r.observed("PTU"), ["\"At(h0-0)\""]);
    assert_eq!(r.observed("RobotBase"), ["\"At(w0-0)\"", "\"GoingTo(w1-0)\"", "\"At(w1-0)\""]);
    // Every bad file says what is wrong with it in its first line.
    let bad = Path::new(env!("CARGO_MANIFEST_DIR")).join("../domains/rover/tc/bad");
    for entry in fs::read_dir(bad).unwrap() {
        let text = fs::read_to_string(entry.unwrap().path()).unwrap();
        assert!(text.starts_with("# Malformed: "), "{text}");
    }
}

#[test]
fn over_an_authenticated_uplink_forged_files_are_rejected_and_the_sealed_goals_achieved() {
    let r = run("authenticated");
    let reasons: Vec<(u64, &str)> = r
        .find("TcRejected", json!({}))
        .iter()
        .map(|l| (l["tick"].as_u64().unwrap(), l["reason"].as_str().unwrap()))
        .collect();
    assert_eq!(reasons, [(0, "Unauthenticated"), (1, "BadMac"), (2, "UnknownKey"), (3, "RevokedKey"), (5, "Replayed")]);
    assert_eq!(r.ticks("TcAccepted", json!({ "sequence": 4 })), [4]);
    // Only the sealed file's two goals were posted on Mission, and both were achieved.
    let posted: Vec<&str> =
        r.find("GoalPosted", json!({ "timeline": "Mission" })).iter().map(|l| l["value"].as_str().unwrap()).collect();
    assert_eq!(posted, ["Communicating(f1, w4-5, h35-45)", "Communicating(f2, w5-2, h55-45)"]);
    assert_eq!(r.mission_achieved(), 2);
}

#[test]
fn a_diverted_drive_replans_and_still_achieves_the_goals() {
    let r = run("divert");
    assert_eq!(r.find("Replanning", json!({ "reason": "Unexpected" })).len(), 1);
    assert!(r.observed("RobotBase").contains(&"\"At(w4-2)\"".to_string()));
    assert_eq!(r.mission_achieved(), 2);
    assert!(r.find("PlanReady", json!({})).len() >= 2);
}

// The failed step's at-start effects are undone in the Planning Reactor's world (`camera_free` and
// `file_empty` true again), so the new plan takes the picture again.
#[test]
fn a_failed_picture_replans_and_still_achieves_the_goals() {
    let r = run("failed-picture");
    assert_eq!(r.find("Observed", json!({ "timeline": "Camera", "value": "Failed" })).len(), 1);
    assert_eq!(r.find("Replanning", json!({ "reason": "ActionFailed" })).len(), 1);
    assert_eq!(r.mission_achieved(), 2);
}

// As the failed picture: `comm_free` is true again after the failed transmission.
#[test]
fn a_lost_communication_window_replans_into_the_next_one() {
    let r = run("lost-window");
    // The first plan sends f2 in the first window, [70, 100) s, which the radio loses.
    assert!(r.out.problem.contains("comm_visible"), "{}", r.out.problem);
    let failed = r.ticks("Observed", json!({ "timeline": "Communication", "value": "Failed" }));
    assert!(!failed.is_empty() && failed.iter().all(|t| (70..=100).contains(t)), "{failed:?}");
    assert!(!r.find("Replanning", json!({ "reason": "ActionFailed" })).is_empty());
    // Every transmission that went through was inside the second window.
    let sent: Vec<u64> = ["Communicating(f1)", "Communicating(f2)"]
        .iter()
        .flat_map(|v| r.ticks("Observed", json!({ "timeline": "Communication", "value": v })))
        .collect();
    assert!(sent.iter().any(|t| *t >= 110), "{sent:?}");
    assert_eq!(r.mission_achieved(), 2);
    let mut files = r.out.sent.clone();
    files.sort();
    assert_eq!(files, ["f1", "f2"]);
}

#[test]
fn communication_windows_make_the_plan_wait() {
    // Ground is in view from 130 s only: f2, taken at w5-2 at 73 s, waits for it.
    let mut loaded = scenario::load(&scenario_path("e4-goals")).unwrap();
    loaded.scenario.windows = vec![(130, 400)];
    let initial = loaded.scenario.initial_problem();
    assert!(initial.contains("(at 130 (comm_visible)) (at 400 (not (comm_visible)))"), "{initial}");
    assert!(!initial.contains(" (comm_visible)\n"), "not visible at first: {initial}");
    let r = run_with(loaded, "windows", None);
    assert!(r.find("Replanning", json!({ "reason": "ActionFailed" })).is_empty());
    for v in ["Communicating(f1)", "Communicating(f2)"] {
        let t = r.ticks("Observed", json!({ "timeline": "Communication", "value": v }));
        assert!(t.len() == 1 && (130..395).contains(&t[0]), "{v} at {t:?}: inside [130, 400)");
    }
    assert_eq!(r.mission_achieved(), 2);
    assert_eq!(r.out.sent.len(), 2);
}

#[test]
fn an_impossible_hard_goal_lowers_the_autonomy_with_an_event() {
    let r = run("impossible");
    assert_eq!(r.find("NoPlan", json!({})).len(), 1);
    assert_eq!(r.find("AutonomyChanged", json!({ "from": "E4", "to": "E3", "automatic": true })).len(), 1);
    assert!(r.find("Dispatched", json!({})).is_empty());
    assert_eq!(r.find("GoalFeedback", json!({ "feedback": "Failed" })).len(), 1);
    assert!(r.loaded.expect.met(&r.out), "the scenario expects the autonomy lowered");
    assert!(!scenario::Expect::Goals.met(&r.out));
    // Found without a search, in the tick the goal was planned for: the battery cannot cover the drive.
    let replanned = r.ticks("Replanning", json!({ "reason": "Goals" }));
    assert_eq!(r.ticks("GoalImpossible", json!({ "goal": 1 })), replanned);
    assert_eq!(r.ticks("NoPlan", json!({})), replanned);
}

#[test]
fn a_deadline_no_drive_can_meet_is_impossible_at_once_without_a_search() {
    let mut loaded = scenario::load(&scenario_path("seed")).unwrap();
    // G1 at w4-5 is nine steps away, 90 s at the least: not by 60 s. G2 keeps no deadline.
    loaded.scenario.goals[0].deadline = Some(60);
    let r = run_with(loaded, "impossible-deadline", None);
    let replanned = r.ticks("Replanning", json!({ "reason": "Goals" }));
    assert_eq!(replanned.len(), 1);
    assert_eq!(r.ticks("GoalImpossible", json!({ "goal": r.out.goals[0].0 })), replanned);
    assert!(r.find("GoalImpossible", json!({ "goal": r.out.goals[1].0 })).is_empty(), "G2 is possible");
    assert_eq!(r.ticks("NoPlan", json!({})), replanned, "in the same tick: no search");
    assert!(r.out.ticks[replanned[0] as usize].1 == 0, "no deliberation step was spent");
    assert!(r.find("PlanReady", json!({})).is_empty());
}

#[test]
fn an_experiment_is_planned_through_its_wrapper_which_the_planning_reactor_runs_and_a_failed_picture_is_replanned() {
    let r = run("experiment");
    assert_eq!(r.mission_achieved(), 1);
    assert_eq!(r.find("Replanning", json!({ "reason": "ActionFailed" })).len(), 1, "the first picture failed");
    assert_eq!(r.out.plans.len(), 2);
    for plan in &r.out.plans {
        // The wrapper is the last step, after both sub-goals' transmissions end.
        let steps: Vec<(f64, f64, &str)> = plan
            .text
            .lines()
            .map(|l| {
                let (start, rest) = l.split_once(": ").unwrap();
                let (action, duration) = rest.rsplit_once(" [").unwrap();
                (start.parse().unwrap(), duration.trim_end_matches(']').parse().unwrap(), action)
            })
            .collect();
        let wrapper: Vec<usize> = (0..steps.len()).filter(|&i| steps[i].2.starts_with("(perform_experiment")).collect();
        assert_eq!(wrapper.len(), 1, "{}", plan.text);
        let (start, _, action) = steps[wrapper[0]];
        assert!(action.starts_with("(perform_experiment r1 w4-5 h35-45 h55-45 "), "{action}");
        let sent: Vec<f64> =
            steps.iter().filter(|s| s.2.starts_with("(communication_communicating")).map(|s| s.0 + s.1).collect();
        assert_eq!(sent.len(), 2);
        assert!(sent.iter().all(|&end| end <= start), "{}", plan.text);
        // No executive timeline shows it: no token goes down for it.
        assert_eq!(plan.tokens.len(), steps.len() - 1);
        assert!(plan.tokens.iter().all(|t| usize::from(t.step) != wrapper[0]));
    }
    // Nothing is dispatched for the wrapper; the reactor ran it and the goal was achieved only after both
    // pictures (at the two headings, the failed one taken again) were sent.
    let last = &r.out.plans[1];
    let wrapper = last.text.lines().position(|l| l.contains("perform_experiment")).unwrap();
    let after_last_plan = r.ticks("PlanReady", json!({}))[1];
    let dispatched = r.find("Dispatched", json!({ "step": wrapper }));
    assert!(dispatched.iter().all(|d| d["tick"].as_u64().unwrap() < after_last_plan), "{dispatched:?}");
    let headings: Vec<(i64, i64)> = r.out.pictures.iter().map(|p| p.2).collect();
    assert!(headings.contains(&(35, 45)) && headings.contains(&(55, 45)), "{headings:?}");
    assert_eq!(r.out.sent.len(), 2);
    let achieved = r.ticks("GoalFeedback", json!({ "goal": 1, "feedback": "Achieved" }));
    let sent = r.ticks("GoalFeedback", json!({ "feedback": "Achieved" }));
    assert_eq!(achieved.len(), 1);
    assert!(sent.iter().filter(|&&t| t < achieved[0]).count() >= 6, "both drives, pictures and transmissions first");
}

#[test]
fn with_twenty_goals_sufficient_planning_costs_a_twenty_first_of_the_traverses_before_the_first_plan() {
    let (sufficient, eager) = sufficient_and_eager("sufficient-20", 20);
    assert_eq!(eager.out.path_queries_first_plan, Some(21 * 20 * 3), "every ordered pair of 21 waypoints");
    assert_eq!(sufficient.out.path_queries_first_plan, Some(20 * 3), "the drives from the start");
    assert!(sufficient.out.path_queries * 2 < eager.out.path_queries, "{}", sufficient.out.path_queries);
}

/// Scenario `name` run as it is and with `--eager`, each achieving its `goals` goals, hard and soft.
fn sufficient_and_eager(name: &str, goals: usize) -> (Run, Run) {
    let sufficient = run(name);
    let mut loaded = scenario::load(&scenario_path(name)).unwrap();
    loaded.scenario.eager = true;
    let eager = run_with(loaded, &format!("{name}-eager"), None);
    for r in [&sufficient, &eager] {
        assert_eq!(r.mission_achieved(), goals, "every goal, hard and soft");
    }
    (sufficient, eager)
}

/// The duration of each drive in the plan it was dispatched from: `(from, to, seconds)`.
fn dispatched_drives(out: &Outcome) -> Vec<(String, String, f64)> {
    let mut plans = out.plans.iter();
    let mut plan = None;
    let mut drives = Vec::new();
    for e in &out.log {
        match e.event {
            gotcha_core::agent::Event::PlanReady { .. } => plan = plans.next(),
            gotcha_core::agent::Event::Dispatched { step, value, .. } if value.to_string().starts_with("GoingTo") => {
                let line = plan.unwrap().text.lines().nth(usize::from(step)).unwrap();
                let words: Vec<&str> = line.split(|c: char| c.is_whitespace() || "()[]".contains(c)).collect();
                let words: Vec<&str> = words.into_iter().filter(|w| !w.is_empty()).collect();
                assert_eq!(words[1], "robotbase_goingto", "{line}");
                drives.push((words[3].to_string(), words[4].to_string(), words[5].parse().unwrap()));
            }
            _ => {}
        }
    }
    drives
}

#[test]
fn sufficient_planning_costs_far_fewer_traverses_and_runs_every_drive_on_its_exact_cost() {
    let (sufficient, eager) = sufficient_and_eager("sufficient", 10);
    // Eager: every ordered pair of the eleven waypoints, three functions each, before the first plan.
    assert_eq!(eager.out.path_queries_first_plan, Some(11 * 10 * 3));
    assert_eq!(eager.out.path_queries, 11 * 10 * 3, "one plan, no re-plan");
    // Sufficient: only the drives from the start.
    assert_eq!(sufficient.out.path_queries_first_plan, Some(10 * 3));
    assert!(sufficient.out.path_queries * 2 < eager.out.path_queries, "{}", sufficient.out.path_queries);
    // The walls make straight-line estimates too short: refinements re-plan.
    assert!(!sufficient.find("Replanning", json!({ "reason": "Refined" })).is_empty());
    // And no drive starts on an estimate: each ran in the time its path really takes.
    let map = &sufficient.loaded.scenario.map;
    let mut reach = Box::new(gotcha_core::sim::Reach::default());
    let drives = dispatched_drives(&sufficient.out);
    assert!(drives.len() >= 10, "{drives:?}");
    for (from, to, seconds) in drives {
        let (a, b) = (gotcha_core::sim::cell(&from).unwrap(), gotcha_core::sim::cell(&to).unwrap());
        let steps = map.steps(a, b, &mut reach).unwrap();
        assert_eq!(seconds, (steps * 10) as f64, "{from} -> {to}");
    }
}

#[test]
fn obstacles_lengthen_the_plan() {
    let r = run("obstacles");
    let metrics: Vec<f64> = r.find("PlanReady", json!({})).iter().map(|l| l["metric"].as_f64().unwrap()).collect();
    assert_eq!(metrics, [159.001]);
    assert_eq!(r.mission_achieved(), 2);
}

#[test]
fn a_battery_drop_is_observed_on_the_power_timeline() {
    let r = run("battery-drop");
    assert_eq!(r.ticks("Observed", json!({ "timeline": "Power", "value": "Level(10)" })), [30]);
    assert_eq!(r.out.battery, 10 - 4);
    if mission::MODEL.contains("observe  Power") {
        // The Planning Reactor reads the level: an unexpected change, a re-plan, and the goals.
        assert!(r.ticks("Replanning", json!({ "reason": "Unexpected" })).iter().any(|t| *t >= 30));
        assert_eq!(r.mission_achieved(), 2);
    }
}

#[test]
fn the_gantt_chart_has_a_bar_per_executed_token() {
    let r = run("seed");
    let svg = gotcha_hosted::gantt::svg(&r.out, "seed");
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    let dispatched = r.find("Dispatched", json!({})).len();
    assert!(dispatched >= 8);
    assert_eq!(svg.matches(r#"<g class="exec">"#).count(), dispatched, "a bar per executed token");
    let planned: usize = r.out.plans.iter().map(|p| p.tokens.len()).sum();
    assert_eq!(svg.matches(r#"<g class="planned">"#).count(), planned);
    assert_eq!(svg.matches(r#"<g class="achieved">"#).count(), 2);
    for value in ["GoingTo(w5-2)", "TakingPicture(f1)", "Communicating(f2)"] {
        assert!(svg.contains(&format!(">{value}</text>")), "{value} labelled");
    }
}

#[test]
fn bad_scenario_files_say_which_file_and_what() {
    let dir = temp("bad-files");
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        fs::write(&p, text).unwrap();
        scenario::load(&p).unwrap_err()
    };
    let e = write("syntax.toml", "ticks = 10\n[map\nwidth = 3\n");
    assert!(e.starts_with(&format!("{}: ", dir.join("syntax.toml").display())), "{e}");
    assert!(e.contains("line 2"), "{e}");
    let e = write("unknown.toml", "ticks = 10\nspeed = 3\n[map]\nwidth = 3\nheight = 3\n");
    assert!(e.contains("unknown field `speed`"), "{e}");
    let e = write(
        "device.toml",
        "ticks = 1\n[map]\nwidth = 3\nheight = 3\n[[fault]]\nkind = \"fail\"\ndevice = \"Drill\"\nnth = 1\n",
    );
    assert!(e.contains("unknown device 'Drill'"), "{e}");
    let e = write("tc.toml", "ticks = 1\n[map]\nwidth = 3\nheight = 3\n[[tc]]\ntick = 0\nfile = \"nope.tc\"\n");
    assert!(e.contains("nope.tc"), "{e}");
    assert!(scenario::load(&dir.join("missing.toml")).unwrap_err().contains("missing.toml"));
}

#[test]
fn every_scenario_file_loads() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../domains/rover/scenarios");
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let loaded = scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(!loaded.description.is_empty(), "{} has a description", path.display());
    }
}

#[test]
fn the_inbox_takes_a_file_only_once_complete() {
    let dir = temp("inbox");
    let mut inbox = Inbox::open(&dir).unwrap();
    let put = |name: &str, text: &str| fs::write(dir.join("inbox").join(name), text).unwrap();
    let file = gotcha_hosted::uplink::sealed("TCFILE 5 LEVEL\nLEVEL E4\n");
    put(".hidden.tc", &file);
    put("x.tc.part", &file);
    put("notes.txt", &file);
    put("b.tc", &file[..10]);
    assert_eq!(inbox.poll().unwrap(), None, "nothing seen before");
    put("b.tc", &file);
    assert_eq!(inbox.poll().unwrap(), None, "b.tc grew since the last poll");
    assert_eq!(inbox.poll().unwrap().as_deref(), Some(file.as_bytes()));
    assert_eq!(inbox.poll().unwrap(), None, "one at a time, until its verdict");
    for _ in 0..3 {
        assert_eq!(inbox.poll().unwrap(), None, "dot-files, *.part and other names are never taken");
    }
}

/// A ground station that writes a file into the inbox in two halves, at ticks 3 and 4.
struct SlowWriter {
    link: Link,
    path: PathBuf,
    text: String,
}

impl Station for SlowWriter {
    fn uplink(&mut self, tick: u32) -> Option<Vec<u8>> {
        let half = self.text.len() / 2;
        match tick {
            3 => fs::write(&self.path, &self.text[..half]).unwrap(),
            4 => fs::write(&self.path, &self.text).unwrap(),
            _ => {}
        }
        self.link.uplink(tick)
    }
    fn downlink(&mut self, tick: u32, entries: &[gotcha_core::agent::log::Entry], timelines: &[String]) {
        self.link.downlink(tick, entries, timelines);
    }
    fn plan(&mut self, tick: u32, number: usize, plan: &PlanRecord, timelines: &[String]) {
        self.link.plan(tick, number, plan, timelines);
    }
}

#[test]
fn the_uplink_folder_moves_files_by_their_verdict() {
    let dir = temp("uplink");
    let inbox = dir.join("inbox");
    let goals = fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../domains/rover/tc/e4-goals.tc"));
    fs::create_dir_all(&inbox).unwrap();
    fs::write(inbox.join("01-goals.tc"), goals.unwrap()).unwrap();
    let bad = fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../domains/rover/tc/bad/bad-crc.tc"));
    fs::write(inbox.join("02-bad.tc"), bad.unwrap()).unwrap();
    let mut s = Scenario::seed();
    s.goals.clear();
    let link = Link::open(Some(&dir), &dir).unwrap();
    let text = gotcha_hosted::uplink::sealed("TCFILE 20 LEVEL\nLEVEL E4\n");
    let mut station = SlowWriter { link, path: inbox.join("03-level.tc"), text };
    let out = mission::run_with(&s, &mut station);
    assert_eq!(station.link.error, None);
    drop(station);
    let telemetry = read_telemetry(&dir.join("downlink"));
    let verdicts: Vec<(u64, &str)> = telemetry
        .iter()
        .filter(|l| l["event"] == "TcAccepted" || l["event"] == "TcRejected")
        .map(|l| (l["tick"].as_u64().unwrap(), l["event"].as_str().unwrap()))
        .collect();
    // Seen at tick 0, taken at tick 1 (size unchanged), one a tick in name order; 03-level.tc, written
    // in halves at ticks 3 and 4, only at tick 5.
    assert_eq!(verdicts, [(1, "TcAccepted"), (2, "TcRejected"), (5, "TcAccepted")]);
    let names = |sub: &str| -> Vec<String> {
        let mut v: Vec<String> =
            fs::read_dir(dir.join(sub)).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into()).collect();
        v.sort();
        v
    };
    assert_eq!(names("inbox"), Vec::<String>::new());
    assert_eq!(names("accepted"), ["01-goals.tc", "03-level.tc"]);
    assert_eq!(names("rejected"), ["02-bad.tc", "02-bad.tc.reason"]);
    let reason = fs::read_to_string(dir.join("rejected/02-bad.tc.reason")).unwrap();
    assert!(reason.contains("BadCrc"), "{reason}");
    // The goals the accepted file gave were achieved, and the plan downlinked.
    assert_eq!(out.achieved(true), (1, 1));
    assert!(dir.join("downlink/plan-1.txt").exists());
}

#[test]
fn a_file_the_rover_cannot_read_is_rejected_in_telemetry_too() {
    let dir = temp("unreadable");
    let inbox = dir.join("inbox");
    fs::create_dir_all(&inbox).unwrap();
    fs::write(inbox.join("01-binary.tc"), [b'T', b'C', 0xff, 0xfe, b'\n']).unwrap();
    fs::write(inbox.join("02-huge.tc"), vec![b'#'; gotcha_core::limits::MAX_TC_FILE + 1]).unwrap();
    // A right CRC in a trailer with a blank after it: not the trailer the format defines.
    let mut blank = gotcha_hosted::uplink::sealed("TCFILE 7 LEVEL\nLEVEL E4\n");
    blank.insert(blank.len() - 1, ' ');
    fs::write(inbox.join("03-blank.tc"), blank).unwrap();
    let mut s = Scenario::seed();
    s.goals.clear();
    s.ticks = 8;
    let mut link = Link::open(Some(&dir), &dir).unwrap();
    mission::run_with(&s, &mut link);
    assert_eq!(link.error, None);
    let telemetry = read_telemetry(&dir.join("downlink"));
    let rejected: Vec<(u64, &str, u64)> = telemetry
        .iter()
        .filter(|l| l["event"] == "TcRejected")
        .map(|l| (l["tick"].as_u64().unwrap(), l["reason"].as_str().unwrap(), l["line"].as_u64().unwrap()))
        .collect();
    assert_eq!(rejected, [(1, "NotText", 0), (2, "TooLong", 0), (3, "BadCrc", 3)]);
    assert!(!telemetry.iter().any(|l| l["event"] == "TcAccepted"));
    for (name, reason) in [("01-binary.tc", "NotText"), ("02-huge.tc", "TooLong"), ("03-blank.tc", "BadCrc")] {
        let why = fs::read_to_string(dir.join("rejected").join(format!("{name}.reason"))).unwrap();
        assert!(why.contains(reason), "{name}: {why}");
    }
}

#[test]
fn a_drive_slower_than_planned_is_awaited_and_both_goals_are_achieved() {
    let r = run("delayed-drive");
    assert_eq!(r.mission_achieved(), 2);
    assert!(r.loaded.expect.met(&r.out));
    assert_eq!(r.find("PlanReady", json!({})).len(), 1, "no re-plan: the delay is within the tolerance");
    assert!(r.find("Replanning", json!({ "reason": "MissedBound" })).is_empty());
    // Dispatched at tick 2, planned to arrive 70 s later: it arrives 10 s after that.
    let arrived = r.ticks("Observed", json!({ "timeline": "RobotBase", "value": "At(w5-2)" }));
    assert_eq!(arrived, [82]);
}

#[test]
fn a_reset_in_the_middle_of_a_drive_restarts_from_the_checkpoint_and_achieves_both_goals() {
    let r = run("reset-drive");
    assert_eq!(r.out.resets, [(30, 35)]);
    assert_eq!(r.ticks("ColdStart", json!({ "reason": "Empty" })), [0]);
    // The checkpoint of the last tick that logged anything before the reset (the PTU arriving at 7).
    assert_eq!(r.ticks("Restored", json!({ "saved": 7 })), [35]);
    // The drive stopped where the reset found it, two of its seven steps done; the new plan drives on
    // from there.
    assert_eq!(r.ticks("Observed", json!({ "timeline": "RobotBase", "value": "At(w2-0)" })), [35]);
    let plan = fs::read_to_string(r.downlink.join("plan-2.txt")).unwrap();
    assert!(plan.starts_with("0.000: (robotbase_goingto r1 w2-0 w5-2) [50.000]"), "{plan}");
    // The E4 file again after the reset: its sequence number survived, so it is a replay.
    assert_eq!(r.ticks("TcAccepted", json!({ "sequence": 4 })), [0]);
    assert_eq!(r.ticks("TcRejected", json!({ "reason": "Replayed", "sequence": 4 })), [40]);
    // Both goals once, as posted before the reset: no goal lost, none doubled.
    assert_eq!(r.mission_achieved(), 2);
    assert_eq!(r.find("GoalPosted", json!({ "timeline": "Mission" })).len(), 2);
    assert!(r.loaded.expect.met(&r.out));
    assert_eq!(r.out.at, (4, 5));
}
