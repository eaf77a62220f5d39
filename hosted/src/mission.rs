//! A mission on the simulated rover: the agent with the Planning Reactor, the five executive reactors
//! over [`gotcha_core::sim`] (RobotBase, PTU, Camera, Communication, Power) and the Commanding reactor,
//! assembled by [`gotcha_core::agent::controller`] as on board, ticked
//! once per simulated second, with goals posted and telecommand files uplinked at given ticks. A
//! [`Station`] (the ground segment: [`crate::uplink`]'s folders, the `gotcha run` progress) can uplink
//! more files and is told each tick's log entries and each adopted plan. Returns the whole transaction
//! log, what the rover did, and what each tick cost. [`replay`] runs the Planning Reactor again against a
//! log's observations (T-REX's log player).

use crate::boxed;
use gotcha_core::agent::commanding::Mailbox;
use gotcha_core::agent::controller::{self, Parsed, Reactors, Texts};
use gotcha_core::agent::log::Entry;
use gotcha_core::agent::planning::{Config, Phase, PlanObserver, PlanToken, PlanningMemory};
use gotcha_core::agent::{
    Agent, Context, Event, Feedback, Goal, GoalId, Reactor, ReactorError, Tick, TimelineId, is_hard, telemetry,
};
use gotcha_core::limits::{Limit, MAX_CHECKPOINT};
use gotcha_core::pddl::Domain;
use gotcha_core::plan::validate::Validator;
use gotcha_core::port::{Device, NvmMemory};
use gotcha_core::sim::{Cell, CellName, DEVICES, Fault, Map, PathPlanner, Record, Sim, SimDevice};
use gotcha_core::tc::{self, Key, Keyring, Kind, Level, Staging, Telecommand};
use gotcha_core::time::{Duration, Time};
use gotcha_core::value::Value;
use std::cell::RefCell;
use std::collections::VecDeque;
use std::fmt::Write;
use std::time::Duration as Elapsed;

pub const DOMAIN: &str = include_str!("../../domains/rover/domain.pddl");
pub const INITIAL: &str = include_str!("../../domains/rover/initial.pddl");
pub const MAPPING: &str = include_str!("../../domains/rover/timelines.txt");
pub const MODEL: &str = include_str!("../../domains/rover/reactor.txt");

/// The rover's texts, with `initial` as the initial state and `model` as the Planning Reactor's model.
pub fn texts<'t>(initial: &'t str, model: &'t str) -> Texts<'t> {
    Texts { domain: DOMAIN, timelines: MAPPING, model, initial }
}

/// A picture taken: its file, where the rover was, where the PTU pointed.
pub type Picture = (String, Cell, Cell);

/// One simulated second per tick.
pub const TICK: Duration = Duration(1_000_000);

/// A goal to post: at `tick`, `Communicating(file, waypoint, heading)` with `priority`.
#[derive(Clone, Debug)]
pub struct GoalAt {
    pub tick: Tick,
    pub file: String,
    pub waypoint: String,
    pub heading: String,
    pub priority: u8,
    /// Seconds from the start of the mission.
    pub deadline: Option<i64>,
}

/// What to run.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub map: Map,
    /// Where the rover starts (its PTU at h0-0).
    pub start: Cell,
    pub battery: i64,
    /// Communication visibility windows, `[start, end)` seconds; empty: always visible.
    pub windows: Vec<(i64, i64)>,
    /// The Planning Reactor's initial problem, when it is not [`Scenario::initial_problem`]'s.
    pub initial: Option<String>,
    pub goals: Vec<GoalAt>,
    pub faults: Vec<Fault>,
    /// The autonomy level at the start.
    pub level: Level,
    /// Telecommand files uplinked at given ticks (their text, trailer included).
    pub uplinks: Vec<(Tick, String)>,
    /// Processor resets of the controller.
    pub resets: Vec<Reset>,
    /// The telecommand keys the rover is provisioned with; none: it takes files sealed with a CRC only.
    pub keys: Vec<Key>,
    pub ticks: Tick,
    /// Deliberation steps per tick.
    pub budget: u32,
    pub config: Config,
    /// Every external function evaluated exactly for every tuple: the model's `estimate` rules (sufficient
    /// planning) left out, as `gotcha run --eager` does.
    pub eager: bool,
}

impl Scenario {
    /// The Planning Reactor's model: the rover's, without its `estimate` rules when [`Self::eager`].
    pub fn model(&self) -> String {
        let estimate = |line: &&str| self.eager && line.trim_start().starts_with("estimate");
        MODEL.lines().filter(|line| !estimate(line)).map(|line| format!("{line}\n")).collect()
    }

    /// The paper's seed mission (Fig. 1): a 7x7 grid, the rover at w0-0, G1 hard (f1 at w4-5, heading
    /// 35-45) and G2 soft with priority 8 (f2 at w5-2, heading 55-45), both posted at tick 0.
    pub fn seed() -> Scenario {
        let goal = |file: &str, waypoint: &str, heading: &str, priority| GoalAt {
            tick: 0,
            file: file.into(),
            waypoint: waypoint.into(),
            heading: heading.into(),
            priority,
            deadline: None,
        };
        Scenario {
            map: Map::open(7, 7).expect("a 7x7 grid fits MAX_MAP_SIDE"),
            start: (0, 0),
            battery: 100,
            windows: Vec::new(),
            initial: None,
            goals: vec![goal("f1", "w4-5", "h35-45", 10), goal("f2", "w5-2", "h55-45", 8)],
            faults: Vec::new(),
            level: Level::E4,
            uplinks: Vec::new(),
            resets: Vec::new(),
            keys: Vec::new(),
            ticks: 300,
            budget: 16,
            config: Config::default(),
            eager: false,
        }
    }

    /// The Planning Reactor's initial problem: `initial`, or domains/rover/initial.pddl with the rover at
    /// `start`, `battery` units, and the visibility windows as timed initial literals
    /// (`(at 200 (comm_visible)) (at 260 (not (comm_visible)))`).
    pub fn initial_problem(&self) -> String {
        if let Some(text) = &self.initial {
            return text.clone();
        }
        let battery = format!("(= (battery r1) {})", self.battery);
        let mut text =
            INITIAL.replace("w0-0", &CellName('w', self.start).to_string()).replace("(= (battery r1) 100)", &battery);
        if !self.windows.is_empty() {
            let mut comm = String::new();
            for &(start, end) in &self.windows {
                if start <= 0 && 0 < end {
                    comm.push_str(" (comm_visible)");
                } else if start > 0 {
                    let _ = write!(comm, " (at {start} (comm_visible))");
                }
                let _ = write!(comm, " (at {end} (not (comm_visible)))");
            }
            text = text.replace(" (comm_visible)\n", &format!("{comm}\n"));
        }
        text
    }

    /// The rover's keyring: [`Scenario::keys`] and a MAC required, or, without keys, files sealed with
    /// a CRC only taken.
    ///
    /// # Errors
    /// [`Limit::Keys`]: more keys than the rover holds.
    pub fn keyring(&self) -> Result<Keyring, Limit> {
        crate::keys::keyring(&self.keys)
    }

    /// The simulated rover of the scenario: its map, start, battery, windows and faults.
    ///
    /// # Errors
    /// A capacity of the simulated rover ([`Limit::SimWindows`], [`Limit::SimFaults`]).
    pub fn rover(&self) -> Result<Sim, Limit> {
        let mut sim = Sim::new(self.map.clone(), self.battery);
        sim.at = self.start;
        for &(start, end) in &self.windows {
            sim.add_window(start, end)?;
        }
        for &fault in &self.faults {
            sim.add_fault(fault)?;
        }
        Ok(sim)
    }
}

/// A processor reset: before tick `tick` the controller loses its RAM, and runs again `down` ticks later
/// (at least one), from its checkpoint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reset {
    pub tick: Tick,
    pub down: Tick,
}

/// A plan the Planning Reactor adopted.
#[derive(Clone, Debug, Default)]
pub struct PlanRecord {
    /// Agent time of the plan's time 0.
    pub origin: Time,
    /// In IPC format: `0.000: (robotbase_goingto r1 w0-0 w5-2) [70.000]`.
    pub text: String,
    /// Its tokens with their windows in agent time, as the downlink reports them.
    pub tokens: Vec<PlanToken>,
}

/// Keeps every adopted plan where the tick loop can read it between ticks.
struct Recorder<'a>(&'a RefCell<Vec<PlanRecord>>);

impl PlanObserver for Recorder<'_> {
    fn plan_adopted(&mut self, origin: Time, domain: &Domain<'_>, mem: &PlanningMemory) {
        use gotcha_core::plan::Seconds;
        let mut record = PlanRecord { origin, ..PlanRecord::default() };
        for step in &mem.plan.steps {
            let name = domain.actions.name(usize::from(step.action)).unwrap_or("?");
            let args: Vec<&str> = step.args.iter().map(|&o| mem.object_name(o)).collect();
            let line =
                format!("{}: ({name} {}) [{}]\n", Seconds(step.start.0), args.join(" "), Seconds(step.duration.0));
            record.text.push_str(&line);
        }
        record.tokens = mem.tokens(origin).collect();
        self.0.borrow_mut().push(record);
    }
}

/// A goal on the Mission timeline, posted by the scenario or an E4 file, and its priority.
#[derive(Clone, Copy, Debug)]
pub struct MissionGoal {
    pub id: GoalId,
    pub value: Value,
    /// Hard from `HARD_PRIORITY` (10) on.
    pub priority: u8,
}

/// The ground segment of a run: files to uplink besides the scenario's, and what it is told.
pub trait Station {
    /// Asked before tick `tick` when the mailbox is free and no scenario file is waiting.
    fn uplink(&mut self, _tick: Tick) -> Option<Vec<u8>> {
        None
    }
    /// After each tick, with the entries it logged (`timelines`: names by id).
    fn downlink(&mut self, tick: Tick, entries: &[Entry], timelines: &[String]);
    /// After [`Station::downlink`], each plan adopted during tick `tick`, numbered from 1.
    fn plan(&mut self, _tick: Tick, _number: usize, _plan: &PlanRecord, _timelines: &[String]) {}
}

/// A closure as a station that only listens.
struct Listener<F>(F);

impl<F: FnMut(Tick, &[Entry], &[String])> Station for Listener<F> {
    fn downlink(&mut self, tick: Tick, entries: &[Entry], timelines: &[String]) {
        (self.0)(tick, entries, timelines);
    }
}

/// What a mission left behind.
#[derive(Debug, Default)]
pub struct Outcome {
    pub log: Vec<Entry>,
    /// Timeline names, by id.
    pub timelines: Vec<String>,
    /// The ids given to the scenario's goals, in its order.
    pub goals: Vec<GoalId>,
    /// Every goal posted on the Mission timeline (the scenario's, then E4 files' as they came).
    pub mission: Vec<MissionGoal>,
    pub commands: Vec<(Time, Value)>,
    pub pictures: Vec<Picture>,
    pub sent: Vec<String>,
    pub at: (i64, i64),
    pub battery: i64,
    pub phase: Option<Phase>,
    /// The autonomy level at the end.
    pub level: Option<Level>,
    /// Processor time (of the simulation thread) and deliberation steps of each tick.
    pub ticks: Vec<(Elapsed, u32)>,
    /// The last problem the Planning Reactor wrote.
    pub problem: String,
    /// Every plan it adopted, in order.
    pub plans: Vec<PlanRecord>,
    /// Traverses the path planner costed exactly (each may search a path), in all and until the first
    /// plan was adopted.
    pub path_queries: u64,
    pub path_queries_first_plan: Option<u64>,
    /// Each processor reset: the tick it happened before, and the tick the controller ran again.
    pub resets: Vec<(Tick, Tick)>,
}

impl Outcome {
    pub fn timeline(&self, id: TimelineId) -> &str {
        self.timelines.get(usize::from(id.0)).map_or("?", String::as_str)
    }

    /// The last feedback `goal` got.
    pub fn fate(&self, goal: GoalId) -> Option<Feedback> {
        self.log.iter().rev().find_map(|e| match e.event {
            Event::GoalFeedback { goal: g, feedback } if g == goal => Some(feedback),
            _ => None,
        })
    }

    /// How many of the hard (or soft) mission goals were achieved, of how many.
    pub fn achieved(&self, hard: bool) -> (usize, usize) {
        let goals: Vec<&MissionGoal> = self.mission.iter().filter(|g| is_hard(g.priority) == hard).collect();
        let achieved = goals.iter().filter(|g| self.fate(g.id) == Some(Feedback::Achieved)).count();
        (achieved, goals.len())
    }

    /// Whether the autonomy level was lowered on board.
    pub fn autonomy_lowered(&self) -> bool {
        self.log.iter().any(|e| matches!(e.event, Event::AutonomyChanged { automatic: true, .. }))
    }
}

fn goal_of(mission: TimelineId, g: &GoalAt) -> Goal {
    let value = Value::new("Communicating", &[&g.file, &g.waypoint, &g.heading]).unwrap_or_default();
    let mut goal = Goal::new(mission, value, g.priority);
    if let Some(d) = g.deadline {
        goal.end.1 = Time(d * TICK.0);
    }
    goal
}

/// Runs `scenario`, calling `each_tick` after every tick with the entries it logged.
///
/// # Panics
/// If the agent cannot be set up (capacities too small for the rover domain).
pub fn run(scenario: &Scenario, each_tick: impl FnMut(Tick, &[Entry], &[String])) -> Outcome {
    run_with(scenario, &mut Listener(each_tick))
}

/// Runs `scenario` with `station` as its ground segment, on the simulated rover ([`run_on`]).
///
/// # Panics
/// As [`run`].
pub fn run_with(scenario: &Scenario, station: &mut dyn Station) -> Outcome {
    run_on(scenario, station, Layer::Simulated)
}

/// The rover's functional layer, as a mission reaches it.
pub enum Layer<'d> {
    /// The scenario's simulated rover, in this process, acting in the ticks' simulated time.
    Simulated,
    /// Devices elsewhere, one per timeline of [`DEVICES`] in its order (nodes over a middleware: the
    /// simulated rover `gotcha sim-node` serves, a real functional layer), acting in wall time: each tick
    /// takes `period` of it, for them to answer. The scenario's rover (its faults, its windows) is
    /// theirs; here its map only costs the paths.
    Remote { devices: Vec<&'d mut dyn Device>, period: Elapsed },
}

/// Runs `scenario` with `station` as its ground segment, on `layer`. The scenario's files are uplinked
/// at their ticks, and the station's when none is waiting: one file per tick, the others wait their turn.
/// At each of the scenario's resets the controller loses everything but its checkpoint (the rover's
/// devices stop where they are) and, after its time down, starts again from the checkpoint; what ground
/// sent while it was down waits for it.
///
/// # Panics
/// As [`run`].
pub fn run_on(scenario: &Scenario, station: &mut dyn Station, layer: Layer<'_>) -> Outcome {
    let sim = RefCell::new(scenario.rover().expect("the scenario fits the simulated rover"));
    let mut local = Vec::new();
    let (mut devices, period): (Vec<&mut dyn Device>, _) = match layer {
        Layer::Simulated => {
            local.extend((0..DEVICES.len()).map(|device| SimDevice { sim: &sim, device }));
            (local.iter_mut().map(|d| d as &mut dyn Device).collect(), None)
        }
        Layer::Remote { devices, period } => {
            (devices.into_iter().map(|d| d as &mut dyn Device).collect(), Some(period))
        }
    };
    // The non-volatile memory: what survives the resets.
    let mut nvm = vec![0u8; 2 * MAX_CHECKPOINT];
    let mut out = Outcome::default();
    let mut ground = Ground { waiting: VecDeque::new(), station };
    let mut resets = scenario.resets.clone();
    resets.sort_by_key(|r| r.tick);
    let mut from = 0;
    loop {
        let reset = resets.iter().find(|r| r.tick >= from && r.tick < scenario.ticks).copied();
        let until = reset.map_or(scenario.ticks, |r| r.tick);
        let life = Life { sim: &sim, devices: &mut devices, period, ticks: from..until };
        boot(scenario, life, &mut nvm, &mut ground, &mut out);
        let Some(reset) = reset else { break };
        let now = Time(i64::from(until) * TICK.0);
        if period.is_some() {
            devices.iter_mut().for_each(|d| d.stop(now));
        } else {
            sim.borrow_mut().reset(now);
        }
        collect(&mut sim.borrow_mut(), &mut out);
        from = until.saturating_add(reset.down.max(1)).min(scenario.ticks);
        out.resets.push((until, from));
        // Down: no tick runs (the ticks' costs stay indexed by tick).
        out.ticks.resize(from as usize, (Elapsed::ZERO, 0));
    }
    let s = sim.borrow();
    (out.at, out.battery) = if period.is_some() { last_reported(&out) } else { (s.at, s.battery) };
    out.path_queries = s.path_queries();
    out
}

/// Where the base and the battery last reported to be, from the log: a remote rover's end.
fn last_reported(out: &Outcome) -> (Cell, i64) {
    let last = |timeline: &str, state: &str| {
        out.log.iter().rev().find_map(|e| match e.event {
            Event::Observed { timeline: t, value } if out.timeline(t) == timeline && value.state.is(state) => {
                value.args().first().map(|a| a.to_string())
            }
            _ => None,
        })
    };
    let at = last("RobotBase", "At").and_then(|w| gotcha_core::sim::cell(&w)).unwrap_or(out.at);
    let battery = last("Power", "Level").and_then(|n| n.parse().ok()).unwrap_or(out.battery);
    (at, battery)
}

/// Whether what ground sends at tick `at` reaches the controller at tick `t`: at once, or, sent while it
/// was down after a reset (`resets`: reset tick, tick it ran again), once it is up.
fn arrives(at: Tick, t: Tick, resets: &[(Tick, Tick)]) -> bool {
    at == t || resets.iter().any(|&(down, up)| down <= at && at < up && up == t)
}

/// The ground side of a run: the scenario's files not yet uplinked, and the station.
struct Ground<'s> {
    waiting: VecDeque<Vec<u8>>,
    station: &'s mut dyn Station,
}

/// One life of the controller: its rover's map, its devices, and its ticks.
struct Life<'l, 'd> {
    sim: &'l RefCell<Sim>,
    devices: &'l mut [&'d mut dyn Device],
    /// Wall time a tick takes, for remote devices.
    period: Option<Elapsed>,
    ticks: std::ops::Range<Tick>,
}

/// One life of the controller, from its start (a checkpoint restored, or the initial state) to a reset
/// or the end: builds it over `life`'s devices and `nvm`, runs `life`'s ticks, and leaves in `out` what
/// happened.
fn boot(scenario: &Scenario, life: Life<'_, '_>, nvm: &mut [u8], ground: &mut Ground<'_>, out: &mut Outcome) {
    let Life { sim, devices, period, ticks } = life;
    let mut paths = PathPlanner { sim };
    let (mut parsed, mut mem, mut validator) = (boxed::<Parsed>(), boxed::<PlanningMemory>(), boxed::<Validator>());
    let adopted = RefCell::new(Vec::new());
    let mut recorder = Recorder(&adopted);
    let initial = scenario.initial_problem();
    let model = scenario.model();
    let texts = texts(&initial, &model);
    let planning = controller::planning(&texts, &mut parsed, &mut paths, &mut mem, scenario.config)
        .expect("the rover's texts load");
    let mut planning = planning.reactor.with_validator(&mut validator).with_observer(&mut recorder);
    let mailbox = RefCell::new(Mailbox::new());
    let mut reactors = Reactors::new(&mailbox, scenario.level, scenario.keyring().expect("the scenario's keys fit"));
    for (d, name) in devices.iter_mut().zip(DEVICES) {
        reactors.executive(name, &mut **d).expect("room for the executives");
    }
    let mut agent = Agent::new(TICK);
    agent.start_at(ticks.start);
    let mission = reactors.attach(&mut planning, &mut agent).expect("the rover's reactors initialise");
    let mission = mission.expect("the model declares the Mission timeline");
    let mut nvm = NvmMemory::new(nvm);
    agent.recover(&mut nvm, texts.fingerprint());
    out.timelines =
        (0..=u8::MAX).map_while(|i| agent.timelines().name(TimelineId(i)).map(ToString::to_string)).collect();
    let plans_before = out.plans.len();
    // Goals that arrive while the agent's queue is full wait for the next tick, as a platform would.
    let mut arrived: VecDeque<&GoalAt> = VecDeque::new();
    let (first_tick, wall) = (ticks.start, std::time::Instant::now());
    for t in ticks {
        arrived.extend(scenario.goals.iter().filter(|g| arrives(g.tick, t, &out.resets)));
        while let Some(g) = arrived.front() {
            let id = match agent.post_goal(goal_of(mission, g)) {
                Ok(id) => id,
                Err(gotcha_core::agent::AgentError::LimitReached(Limit::Messages)) => break,
                Err(e) => panic!("the Mission timeline takes goals: {e:?}"),
            };
            out.goals.push(id);
            out.mission.push(MissionGoal { id, value: goal_of(mission, g).value, priority: g.priority });
            arrived.pop_front();
        }
        let sent = scenario.uplinks.iter().filter(|(at, _)| arrives(*at, t, &out.resets));
        ground.waiting.extend(sent.map(|(_, text)| text.as_bytes().to_vec()));
        let mut uplinked = None;
        if !mailbox.borrow().is_full() {
            uplinked = ground.waiting.pop_front().or_else(|| ground.station.uplink(t));
            if let Some(file) = &uplinked {
                // The mailbox is free (checked above): the file goes in, readable or not.
                let _ = mailbox.borrow_mut().submit(file);
            }
        }
        let started = thread_cpu_time();
        let report = agent.tick(scenario.budget);
        out.ticks.push((thread_cpu_time().saturating_sub(started), report.steps));
        let first = out.log.len();
        while let Some(e) = agent.log.pop() {
            out.log.push(e);
        }
        collect(&mut sim.borrow_mut(), out);
        let entries = &out.log[first..];
        if out.path_queries_first_plan.is_none() && entries.iter().any(|e| matches!(e.event, Event::PlanReady { .. })) {
            out.path_queries_first_plan = Some(sim.borrow().path_queries());
        }
        let text = uplinked.as_deref().and_then(|f| std::str::from_utf8(f).ok());
        out.mission.extend(uplinked_goals(scenario, text, mission, entries));
        ground.station.downlink(t, entries, &out.timelines);
        for plan in adopted.borrow().iter().skip(out.plans.len() - plans_before) {
            out.plans.push(plan.clone());
            ground.station.plan(t, out.plans.len(), plan, &out.timelines);
        }
        if let Some(period) = period {
            // Remote devices act between the ticks: each tick takes its period of wall time.
            let due = period.saturating_mul(t - first_tick + 1);
            std::thread::sleep(due.saturating_sub(wall.elapsed()));
        }
    }
    // What the recovery logged when no tick followed it.
    while let Some(e) = agent.log.pop() {
        out.log.push(e);
    }
    drop(agent);
    out.phase = Some(planning.phase());
    out.level = Some(reactors.commanding.level());
    out.problem = planning.mem.text.to_string();
}

/// Moves what the rover did during a tick into `out`.
///
/// # Panics
/// If the rover's record ring overflowed within the tick (it holds more than a tick records).
fn collect(sim: &mut Sim, out: &mut Outcome) {
    while let Some(r) = sim.pop_record() {
        match r {
            Record::Command(at, value) => out.commands.push((at, value)),
            Record::Picture(file, at, ptu) => out.pictures.push((file.to_string(), at, ptu)),
            Record::Sent(file) => out.sent.push(file.to_string()),
        }
    }
    let lost = sim.lost_records();
    assert_eq!(lost, 0, "the simulated rover lost {lost} records in one tick (MAX_SIM_RECORDS)");
}

/// The mission goals an accepted E4 file posted in a tick, with the priorities the file gave them.
fn uplinked_goals(scenario: &Scenario, text: Option<&str>, mission: TimelineId, entries: &[Entry]) -> Vec<MissionGoal> {
    let e4 = entries.iter().any(|e| matches!(e.event, Event::TcAccepted { kind: Kind::Commands(Level::E4), .. }));
    let Some(text) = text.filter(|_| e4) else { return Vec::new() };
    // The same file, decoded again on the ground side (decoding is a pure function of the text).
    let mut staging = Box::new(Staging::new());
    let Ok(keys) = scenario.keyring() else { return Vec::new() };
    let Ok(file) = tc::decode(text, Level::E4, &keys, &mut staging) else { return Vec::new() };
    let mut specs: Vec<(Value, u8)> = file
        .commands
        .iter()
        .filter_map(|t| if let Telecommand::Goal(g) = t { Some((g.value, g.priority)) } else { None })
        .collect();
    let mut goals = Vec::new();
    for e in entries {
        if let Event::GoalPosted { goal, timeline, value, from: Some(_) } = e.event
            && timeline == mission
            && let Some(i) = specs.iter().position(|(v, _)| *v == value)
        {
            goals.push(MissionGoal { id: goal, value, priority: specs.remove(i).1 });
        }
    }
    goals
}

/// The timelines a replay plays back: the executives' and the autonomy level.
const PLAYED: [&str; 6] = ["RobotBase", "PTU", "Camera", "Communication", "Power", "Autonomy"];

/// Owns the played timelines during a replay: posts the observations a log recorded on them, at their
/// ticks, and accepts every goal.
struct Player {
    /// (tick, timeline name, value), in log order.
    script: Vec<(Tick, String, Value)>,
    next: usize,
    ids: Vec<TimelineId>,
}

impl Reactor for Player {
    fn handle_init(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
        for name in PLAYED {
            self.ids.push(cx.own(name)?);
        }
        self.synchronize(cx)
    }

    fn synchronize(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
        while let Some((tick, name, value)) = self.script.get(self.next) {
            if *tick > cx.tick {
                break;
            }
            if let Some(id) = cx.timelines().find(name) {
                cx.observe(id, *value)?;
            }
            self.next += 1;
        }
        Ok(())
    }

    fn handle_request(&mut self, _cx: &mut Context<'_>, _goal: &Goal) -> Result<(), ReactorError> {
        Ok(())
    }
}

/// The Planning Reactor run again against `outcome`'s log: the executive timelines replay the recorded
/// observations and the scenario's goals arrive at their ticks. Returns the replayed log; with a
/// deterministic controller its plans, dispatches and goal feedback are the original's.
///
/// # Panics
/// As [`run`].
pub fn replay(scenario: &Scenario, outcome: &Outcome) -> Vec<Entry> {
    let sim = RefCell::new(Sim::new(scenario.map.clone(), scenario.battery));
    let mut paths = PathPlanner { sim: &sim };
    let (mut parsed, mut mem) = (boxed::<Parsed>(), boxed::<PlanningMemory>());
    let initial = scenario.initial_problem();
    let model = scenario.model();
    let planning = controller::planning(&texts(&initial, &model), &mut parsed, &mut paths, &mut mem, scenario.config)
        .expect("the rover's texts load");
    let mut planning = planning.reactor;
    let script = outcome
        .log
        .iter()
        .filter_map(|e| match e.event {
            Event::Observed { timeline, value } if PLAYED.contains(&outcome.timeline(timeline)) => {
                Some((e.tick, outcome.timeline(timeline).to_string(), value))
            }
            _ => None,
        })
        .collect();
    let mut player = Player { script, next: 0, ids: Vec::new() };
    let mut agent = Agent::new(TICK);
    agent.add(&mut planning).expect("room for the Planning Reactor");
    agent.add(&mut player).expect("room for the player");
    agent.init().expect("the replay initialises");
    let mission = agent.timelines().find("Mission").expect("the Mission timeline");
    let mut log = Vec::new();
    for t in 0..scenario.ticks {
        for g in scenario.goals.iter().filter(|g| g.tick == t) {
            let _ = agent.post_goal(goal_of(mission, g));
        }
        agent.tick(scenario.budget);
        while let Some(e) = agent.log.pop() {
            log.push(e);
        }
    }
    log
}

/// One log entry as a line: `   71  RobotBase      At(w5-2)` ([`telemetry::text`]).
pub fn describe(entry: &Entry, timelines: &[String]) -> String {
    telemetry::text(entry, timelines).to_string()
}

/// The processor time this thread has used: a tick's cost measured with it does not grow with
/// whatever else the machine runs (a campaign beside a build, two shards on two cores).
fn thread_cpu_time() -> Elapsed {
    let mut now = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `now` is a valid timespec for the call to write; the clock exists on every Linux.
    let status = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut now) };
    if status != 0 {
        return Elapsed::ZERO;
    }
    Elapsed::new(u64::try_from(now.tv_sec).unwrap_or(0), u32::try_from(now.tv_nsec).unwrap_or(0))
}
