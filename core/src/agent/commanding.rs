//! The ground interface on board: telecommand files uplinked into a [`Mailbox`], decoded all or nothing
//! ([`crate::tc`]), and run at the ECSS-E-70-11 autonomy level the controller is at.
//!
//! The Commanding reactor owns the `Autonomy` timeline (its value is the level: `E1` .. `E4`) and runs:
//! - E1 direct commands one after the other, each as a goal on the executive timeline that does it
//!   (the rover's functional layer, paper Fig. 5: `CMOV X Y` is `GoingTo(wX-Y)` on RobotBase, `CPTU P T`
//!   `PointingTo(hP-T)` on PTU, `CCAM N` `TakingPicture(fN)` on Camera, `CCOM N` `Communicating(fN)` on
//!   Communication, `CLSTP` `Stop` on RobotBase, `CINIT` `Init` on every device (stopped, back to its
//!   rest state, its failure cleared: [`crate::port::Device::init`]) and then the PTU parked,
//!   `PointingTo(h0-0)`), the next
//!   once the previous one has its final feedback. The sequence stops at the first command that does not
//!   complete (refused, failed or dropped): the rest of the file's sequence is not run;
//! - E2 time-tagged commands at their times (the on-board schedule);
//! - E3 procedures once, at the first tick their timeline holds their trigger value (already holding it
//!   when the file arrives counts); their commands then run as an E1 sequence;
//! - E4 goals, posted to the Planning Reactor's timeline;
//! - the emergency stop, a `STOP` file, at every level and at the start of the tick it arrives in (every
//!   other file is taken at the synchronisation): a `Stop` on every executive timeline (RobotBase, PTU,
//!   Camera, Communication) reaches the devices in that tick, and a drive ends where it has got to; the
//!   waiting telecommands are dropped and the level drops to E1, so that the Planning Reactor dispatches
//!   nothing more and keeps its goals. Ground raises the level again with a `LEVEL` file.
//!
//! Each telecommand of an accepted file reports what became of it, by the file's sequence number and
//! its index in the file: [`Event::TcStarted`] (issued, posted, applied), then [`Event::TcCompleted`]
//! (its goals achieved) or [`Event::TcFailed`] with a [`TcFailure`] (`Aborted` for one never run); the
//! PUS verification reports of the downlink are made from them. A reset forgets the telecommands under
//! way (their goals' feedback after it is in the log, not in these reports).
//!
//! Autonomy policy. A `LEVEL` file sets the level; a change of level drops the telecommands still
//! waiting (they were written for the old level). The Planning Reactor dispatches only at E4. When it
//! reports that no plan reaches the hard goals (`NoPlan`, at the first plan or any re-plan), that its
//! deliberations keep overrunning their latency (`Overrun`, `planning::MAX_OVERRUNS` in a row), or when
//! it was isolated after a failed synchronisation (its timeline `Failed`), the level drops on board to
//! E3 (the event before [`Event::AutonomyChanged`] says which: `NoPlan`, `LatencyExceeded`,
//! `ReactorFailed`): the rover is stopped
//! (`Stop` on RobotBase), the goals stay in the Planning Reactor's book, and the change is logged
//! ([`Event::AutonomyChanged`] with `automatic`). Ground raises it again with a `LEVEL E4` file, and the
//! Planning Reactor then tries its goals again: a hard goal told `Failed` when no plan reached it keeps
//! that as its one final feedback, even if the retry reaches it after all.

use super::checkpoint::{Cold, Reader, SaveError, Writer};
use super::executive::{INIT, STOP};
use super::log::{Event, Feedback, TcFailure};
use super::{Context, Goal, GoalId, HARD_PRIORITY, Reactor, ReactorError, TimelineId};
use crate::grid::CellName;
use crate::limits::{Limit, MAX_KEYS, MAX_PROGRAM, MAX_TC_FILE};
use crate::tc::{self, Command, Keyring, Kind, Level, Signer, Staging, Telecommand};
use crate::time::Time;
use crate::value::{Name, Value};
use core::cell::RefCell;
use core::fmt::Write;
use heapless::{String, Vec};

/// The timeline the Commanding reactor owns.
pub const AUTONOMY: &str = "Autonomy";
/// The Planning Reactor's timeline: ground posts mission goals on it (the rover model's `goal Mission ...`
/// rule), and its `NoPlan` value lowers the autonomy.
pub const MISSION: &str = "Mission";

// A whole E4 file's goals are posted in one synchronisation, into the (then empty) outbox: all of them
// fit, so an accepted file is never half posted.
const _: () = assert!(crate::limits::MAX_TELECOMMANDS <= crate::limits::MAX_MESSAGES);

/// Where the platform puts an uplinked file for the next tick: one file at a time, as it came. A file
/// the controller cannot read (longer than [`MAX_TC_FILE`], not UTF-8) is taken too, without its bytes,
/// and rejected at the next tick with its reason like any other: ground hears of every file it sent.
#[derive(Default)]
pub struct Mailbox {
    text: String<MAX_TC_FILE>,
    /// Why the waiting file cannot be read, if so.
    unreadable: Option<tc::Reason>,
    full: bool,
}

impl Mailbox {
    pub const fn new() -> Mailbox {
        Mailbox { text: String::new(), unreadable: None, full: false }
    }

    /// Leaves a file for the next tick, whatever its bytes.
    ///
    /// # Errors
    /// [`Limit::TcFile`] when a file is already waiting (one per tick): nothing changed.
    pub fn submit(&mut self, file: &[u8]) -> Result<(), Limit> {
        if self.full {
            return Err(Limit::TcFile);
        }
        self.text.clear();
        self.unreadable = match core::str::from_utf8(file) {
            _ if file.len() > MAX_TC_FILE => Some(tc::Reason::TooLong),
            Ok(text) => self.text.push_str(text).err().map(|_| tc::Reason::TooLong),
            Err(_) => Some(tc::Reason::NotText),
        };
        self.full = true;
        Ok(())
    }

    pub fn is_full(&self) -> bool {
        self.full
    }
}

/// Which telecommand of which accepted file: what the execution reports name.
#[derive(Clone, Copy, PartialEq, Eq, Debug, serde::Serialize, serde::Deserialize)]
pub(super) struct Origin {
    pub sequence: u32,
    /// 0-based, in file order.
    pub index: u16,
}

/// A telecommand waiting to run.
#[derive(Clone, Copy, PartialEq, Eq, Debug, serde::Serialize, serde::Deserialize)]
pub(super) enum Item {
    /// Next in the E1 sequence.
    Sequence(Origin, Command),
    /// At a mission time (E2).
    At(Origin, Time, Command),
    /// When `timeline` holds `value` (E3); the commands of one procedure are consecutive.
    When(Origin, Name, Value, Command),
    /// The second half of a `CINIT` of the E1 sequence, once every device is initialised: the PTU parked
    /// at h0-0.
    Park(Origin),
}

impl Item {
    fn origin(&self) -> Origin {
        match *self {
            Item::Sequence(o, _) | Item::At(o, ..) | Item::When(o, ..) | Item::Park(o) => o,
        }
    }
}

/// One goal of a telecommand under way (a stop or an initialisation posts one per device).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
struct Running {
    goal: GoalId,
    origin: Origin,
    /// The E1 sequence's command: the next one waits for it, and its failure ends the sequence.
    sequence: bool,
}

/// Goals of telecommands under way, followed to their completion (the E1 command, E2 and E3 commands,
/// E4 goals from files).
const MAX_RUNNING: usize = 16;

/// The executive timelines an emergency stop reaches.
const DEVICES: [&str; 4] = ["RobotBase", "PTU", "Camera", "Communication"];

/// The Commanding reactor.
pub struct Commanding<'a> {
    mailbox: &'a RefCell<Mailbox>,
    staging: Staging,
    level: Level,
    /// Who may command, and the last sequence number accepted from each.
    keys: Keyring,
    autonomy: TimelineId,
    program: Vec<Item, MAX_PROGRAM>,
    running: Vec<Running, MAX_RUNNING>,
}

impl<'a> Commanding<'a> {
    /// A reactor at `level` reading files from `mailbox` that `keys` authenticate.
    pub fn new(mailbox: &'a RefCell<Mailbox>, level: Level, keys: Keyring) -> Self {
        Commanding {
            mailbox,
            staging: Staging::new(),
            level,
            keys,
            autonomy: TimelineId(0),
            program: Vec::new(),
            running: Vec::new(),
        }
    }

    pub fn level(&self) -> Level {
        self.level
    }

    /// Sets the level; the telecommands still waiting are dropped (they were written for the old one).
    fn set_level(&mut self, cx: &mut Context<'_>, to: Level, automatic: bool) -> Result<(), ReactorError> {
        let from = self.level;
        if from != to {
            self.level = to;
            self.abort_program(cx);
            cx.event(Event::AutonomyChanged { from, to, automatic });
        }
        cx.observe(self.autonomy, Value::new(to.as_str(), &[])?)?;
        Ok(())
    }

    /// Drops every telecommand still waiting, each told `Aborted` (a `CINIT` waiting for its park: its
    /// initialisations under way are no longer followed).
    fn abort_program(&mut self, cx: &mut Context<'_>) {
        for item in self.program.iter() {
            let origin = item.origin();
            cx.event(Event::TcFailed { sequence: origin.sequence, index: origin.index, cause: TcFailure::Aborted });
            self.running.retain(|r| r.origin != origin);
        }
        self.program.clear();
    }

    /// Decodes the file waiting in the mailbox, if any, and takes its telecommands. With `only_stop`
    /// (at the start of the tick) only an emergency stop is taken; any other file, and a rejection, is
    /// left for the synchronisation.
    fn take_file(&mut self, cx: &mut Context<'_>, only_stop: bool) -> Result<(), ReactorError> {
        let Ok(mut mailbox) = self.mailbox.try_borrow_mut() else { return Ok(()) };
        if !mailbox.full || (only_stop && (mailbox.unreadable.is_some() || !tc::claims_stop(&mailbox.text))) {
            return Ok(());
        }
        if let Some(reason) = mailbox.unreadable.take() {
            mailbox.full = false;
            cx.event(Event::TcRejected(tc::Rejection { line: 0, reason, sequence: None }));
            return Ok(());
        }
        let decoded = tc::decode(&mailbox.text, self.level, &self.keys, &mut self.staging);
        if only_stop && !matches!(decoded, Ok(a) if a.kind == Kind::Stop) {
            // Decoding is a pure function of the text: the synchronisation decodes it again.
            self.staging.clear();
            return Ok(());
        }
        mailbox.full = false;
        let accepted = match decoded {
            Ok(a) => (a.signer, a.sequence, a.kind),
            Err(rejection) => {
                cx.event(Event::TcRejected(rejection));
                return Ok(());
            }
        };
        drop(mailbox);
        let (signer, sequence, kind) = accepted;
        // What only the agent can check, before anything runs: the file runs whole or not at all.
        let items = self
            .staging
            .commands()
            .iter()
            .filter(|t| !matches!(t, Telecommand::Goal(_) | Telecommand::Level(_) | Telecommand::Recall(_)));
        let unknown = self.staging.commands().iter().any(|t| match t {
            Telecommand::Goal(g) => cx.timelines().find(g.timeline).is_none(),
            Telecommand::Recall(tc::Recall::Value { timeline, .. }) => cx.timelines().find(timeline).is_none(),
            Telecommand::When { timeline, .. } => cx.timelines().find(timeline).is_none(),
            _ => false,
        });
        let reason = if unknown {
            Some(tc::Reason::UnknownTimeline)
        } else {
            let room = kind == Kind::Stop || self.program.len() + items.count() <= MAX_PROGRAM;
            (!room).then_some(tc::Reason::TooManyCommands)
        };
        if let Some(reason) = reason {
            self.staging.clear();
            cx.event(Event::TcRejected(tc::Rejection { line: 0, reason, sequence: Some(sequence) }));
            return Ok(());
        }
        self.keys.accepted(signer, sequence)?;
        cx.event(Event::TcAccepted { sequence, kind });
        if kind == Kind::Stop {
            self.staging.clear();
            return self.emergency_stop(cx, Origin { sequence, index: 0 });
        }
        for i in 0..self.staging.commands().len() {
            let Some(t) = self.staging.commands().get(i).copied() else { break };
            let origin = Origin { sequence, index: u16::try_from(i).unwrap_or(u16::MAX) };
            let item = match t {
                Telecommand::Direct(c) => Item::Sequence(origin, c),
                Telecommand::At { time, command } => Item::At(origin, time, command),
                Telecommand::When { timeline, value, command } => Item::When(origin, timeline, value, command),
                Telecommand::Goal(g) => {
                    let Some(timeline) = cx.timelines().find(g.timeline) else { continue }; // checked above
                    let mut goal = Goal::new(timeline, g.value, g.priority);
                    if let Some(d) = g.deadline {
                        goal.end.1 = d;
                    }
                    let id = cx.post_goal(goal)?;
                    self.started(cx, origin, id, false, true);
                    continue;
                }
                Telecommand::Recall(recall) => {
                    // Applied at once; a goal no longer pending is recalled by nothing.
                    cx.event(Event::TcStarted { sequence, index: origin.index });
                    match recall {
                        tc::Recall::Goal(id) => cx.recall(GoalId(id))?,
                        tc::Recall::Value { timeline, value } => {
                            let Some(t) = cx.timelines().find(timeline) else { continue }; // checked above
                            cx.recall_value(t, value)?;
                        }
                    }
                    cx.event(Event::TcCompleted { sequence, index: origin.index });
                    continue;
                }
                Telecommand::Level(level) => {
                    cx.event(Event::TcStarted { sequence, index: origin.index });
                    self.set_level(cx, level, false)?;
                    cx.event(Event::TcCompleted { sequence, index: origin.index });
                    continue;
                }
            };
            self.program.push(item).map_err(|_| Limit::Program)?;
        }
        self.staging.clear();
        Ok(())
    }

    /// The emergency stop, in the tick its file arrives: every device stopped where it is, the waiting
    /// telecommands dropped, the autonomy at E1 (the Planning Reactor, below E4, dispatches nothing and
    /// keeps its goals).
    fn emergency_stop(&mut self, cx: &mut Context<'_>, origin: Origin) -> Result<(), ReactorError> {
        self.abort_program(cx);
        self.set_level(cx, Level::E1, false)?;
        self.post(cx, (origin, false, true), &DEVICES, Value::new(STOP, &[])?);
        Ok(())
    }

    /// Telecommand `origin` is under way as `goal` (`first`: its start is reported with its first goal).
    fn started(&mut self, cx: &mut Context<'_>, origin: Origin, goal: GoalId, sequence: bool, first: bool) {
        if first && !self.running.iter().any(|r| r.origin == origin) {
            cx.event(Event::TcStarted { sequence: origin.sequence, index: origin.index });
        }
        if self.running.push(Running { goal, origin, sequence }).is_err() {
            // It runs; only its completion goes unreported.
            cx.event(Event::CapacityExceeded { limit: Limit::Program });
        }
    }

    /// Telecommand `origin` did not complete: the rest of its E1 sequence is not run.
    fn failed(&mut self, cx: &mut Context<'_>, origin: Origin, cause: TcFailure, sequence: bool) {
        cx.event(Event::TcFailed { sequence: origin.sequence, index: origin.index, cause });
        self.running.retain(|r| r.origin != origin);
        self.program.retain(|i| *i != Item::Park(origin));
        if sequence {
            let rest = |i: &Item| matches!(i, Item::Sequence(o, _) if o.sequence == origin.sequence);
            for item in self.program.iter().filter(|i| rest(i)) {
                let Origin { sequence, index } = item.origin();
                cx.event(Event::TcFailed { sequence, index, cause: TcFailure::Aborted });
            }
            self.program.retain(|i| !rest(i));
        }
    }

    /// Posts `command` as a goal on the executive timeline that does it, for telecommand `origin`
    /// (`sequence`: the E1 sequence's).
    fn issue(
        &mut self,
        cx: &mut Context<'_>,
        (origin, sequence): (Origin, bool),
        command: Command,
    ) -> Result<(), ReactorError> {
        let mut arg: String<{ crate::limits::MAX_NAME }> = String::new();
        let (timelines, state): (&[&str], &str) = match command {
            // Every device to rest, its failure cleared; then (in its turn, `Item::Park`) the PTU parked.
            Command::Init => {
                self.program.insert(0, Item::Park(origin)).map_err(|_| Limit::Program)?;
                (&DEVICES, INIT)
            }
            Command::Move { x, y } => {
                write!(arg, "{}", CellName('w', (i64::from(x), i64::from(y)))).map_err(|_| Limit::Name)?;
                (&["RobotBase"], "GoingTo")
            }
            Command::Ptu { pan, tilt } => {
                write!(arg, "{}", CellName('h', (i64::from(pan), i64::from(tilt)))).map_err(|_| Limit::Name)?;
                (&["PTU"], "PointingTo")
            }
            Command::Picture { file } => {
                write!(arg, "f{file}").map_err(|_| Limit::Name)?;
                (&["Camera"], "TakingPicture")
            }
            Command::Communicate { file } => {
                write!(arg, "f{file}").map_err(|_| Limit::Name)?;
                (&["Communication"], "Communicating")
            }
            // In its turn in a sequence: the rover's motion (what ran before it has ended).
            Command::Stop => (&["RobotBase"], STOP),
        };
        let args: &[&str] = if arg.is_empty() { &[] } else { &[arg.as_str()] };
        self.post(cx, (origin, sequence, true), timelines, Value::new(state, args)?);
        Ok(())
    }

    /// Posts `value` as a goal on each of `timelines`, for telecommand `origin` (`sequence`: the E1
    /// sequence's; `first`: its first goals, not a `CINIT`'s park).
    fn post(&mut self, cx: &mut Context<'_>, of: (Origin, bool, bool), timelines: &[&str], value: Value) {
        let (origin, sequence, first) = of;
        for name in timelines {
            let posted = cx
                .timelines()
                .find(name)
                .ok_or(ReactorError::BadValue)
                .and_then(|timeline| Ok(cx.post_goal(Goal::new(timeline, value, HARD_PRIORITY))?));
            match posted {
                Ok(goal) => self.started(cx, origin, goal, sequence, first),
                Err(_) => {
                    cx.event(Event::CommandFailed { goal: GoalId(0) });
                    self.failed(cx, origin, TcFailure::Refused, sequence);
                    return;
                }
            }
        }
    }

    /// Runs what is due: the next sequence command once the last one is over, time-tagged commands whose
    /// time has come, procedures whose trigger was heard.
    fn run_program(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
        // A procedure whose timeline holds its trigger value becomes a sequence, in file order.
        for item in self.program.iter_mut() {
            if let Item::When(origin, timeline, value, command) = *item {
                let holds = cx.timelines().find(timeline).and_then(|t| cx.timelines().value(t));
                if holds == Some(&value) {
                    *item = Item::Sequence(origin, command);
                }
            }
        }
        let now = cx.now;
        let mut i = 0;
        while let Some(item) = self.program.get(i).copied() {
            match item {
                Item::At(origin, time, command) if time <= now => {
                    self.program.remove(i);
                    self.issue(cx, (origin, false), command)?;
                }
                Item::Sequence(origin, command) if !self.running.iter().any(|r| r.sequence) => {
                    self.program.remove(i);
                    self.issue(cx, (origin, true), command)?;
                }
                Item::Park(origin) if !self.running.iter().any(|r| r.sequence) => {
                    self.program.remove(i);
                    let park = Value::new("PointingTo", &["h0-0"])?;
                    self.post(cx, (origin, true, false), &["PTU"], park);
                }
                // Later sequence commands wait for the one under way; keep their order.
                Item::Sequence(..) | Item::Park(_) => break,
                _ => i += 1,
            }
        }
        Ok(())
    }
}

impl Reactor for Commanding<'_> {
    fn handle_init(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
        self.autonomy = cx.own(AUTONOMY)?;
        // Not subscribed to the Planning Reactor's timeline, which subscribes to ours: its `NoPlan` is
        // read as the timeline's value, a tick later at most.
        for t in ["RobotBase", "PTU", "Camera", "Communication"] {
            cx.subscribe(t)?;
        }
        cx.observe(self.autonomy, Value::new(self.level.as_str(), &[])?)?;
        Ok(())
    }

    fn synchronize(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
        let mission = cx.timelines().find(MISSION).and_then(|t| cx.timelines().value(t));
        // No plan reaches the hard goals, the planner cannot keep up, or the Planning Reactor was
        // isolated after a failed synchronisation: control goes back to ground.
        let lost = |v: &Value| v.state.is("NoPlan") || v.state.is("Overrun") || v.is_failed();
        if mission.is_some_and(lost) && self.level == Level::E4 {
            self.set_level(cx, Level::E3, true)?;
            // The safe stop of the autonomy policy: the rover's motion (a picture or a transmission
            // under way may finish).
            let base = cx.timelines().find("RobotBase").ok_or(ReactorError::BadValue)?;
            cx.post_goal(Goal::new(base, Value::new(STOP, &[])?, HARD_PRIORITY))?;
        }
        self.take_file(cx, false)
    }

    fn handle_tick_start(&mut self, cx: &mut Context<'_>) {
        // At tick start, so that what it posts reaches the executives in this tick: an emergency stop
        // just uplinked, and what the program has due.
        if self.take_file(cx, true).and_then(|()| self.run_program(cx)).is_err() {
            cx.event(Event::CommandFailed { goal: GoalId(0) });
        }
    }

    fn handle_request(&mut self, _cx: &mut Context<'_>, _goal: &Goal) -> Result<(), ReactorError> {
        // The level is set by ground files, not by goals.
        Err(ReactorError::BadValue)
    }

    fn save(&self, out: &mut Writer<'_>) -> Result<(), SaveError> {
        out.put(&(self.level, self.keys.sequences()))?;
        // E2 and armed E3 telecommands; not the rest of a sequence the reset interrupts.
        let kept = |i: &&Item| !matches!(i, Item::Sequence(..));
        out.put(&(self.program.iter().filter(kept).count() as u8))?;
        self.program.iter().filter(kept).try_for_each(|item| out.put(item))
    }

    fn restore(&mut self, cx: &mut Context<'_>, input: &mut Reader<'_>) -> Result<(), Cold> {
        let (level, sequences): (Level, Vec<(Signer, u32), { MAX_KEYS + 1 }>) = input.take()?;
        let mut program: Vec<Item, MAX_PROGRAM> = Vec::new();
        for _ in 0..input.take::<u8>()? {
            program.push(input.take()?).map_err(|_| Cold::Undecodable)?;
        }
        if !input.commit() {
            return Ok(());
        }
        (self.level, self.program) = (level, program);
        self.running.clear();
        self.keys.restore(&sequences);
        let level = Value::new(level.as_str(), &[]).map_err(|_| Cold::Undecodable)?;
        cx.observe(self.autonomy, level).map_err(|_| Cold::Undecodable)
    }

    fn handle_feedback(&mut self, cx: &mut Context<'_>, goal: GoalId, feedback: Feedback) {
        if feedback == Feedback::Rejected {
            cx.event(Event::CommandFailed { goal });
        }
        let Some(at) = self.running.iter().position(|r| r.goal == goal) else { return };
        let Some(Running { origin, sequence, .. }) = self.running.get(at).copied() else { return };
        let cause = match feedback {
            Feedback::Accepted => return,
            Feedback::Achieved => {
                self.running.swap_remove(at);
                let waits = self.program.contains(&Item::Park(origin));
                if !waits && !self.running.iter().any(|r| r.origin == origin) {
                    cx.event(Event::TcCompleted { sequence: origin.sequence, index: origin.index });
                }
                return;
            }
            Feedback::Rejected => TcFailure::Refused,
            Feedback::Failed => TcFailure::Failed,
            Feedback::Dropped => TcFailure::Dropped,
        };
        self.failed(cx, origin, cause, sequence);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::Agent;
    use crate::time::Duration;

    /// A stand-in for the Planning Reactor: owns Mission, and fails its synchronisation at tick 2.
    struct Failing;

    impl Reactor for Failing {
        fn handle_init(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
            let mission = cx.own(MISSION)?;
            cx.observe(mission, Value::new("Executing", &[])?)?;
            Ok(())
        }
        fn synchronize(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
            if cx.tick == 2 { Err(ReactorError::Platform) } else { Ok(()) }
        }
        fn handle_request(&mut self, _cx: &mut Context<'_>, _goal: &Goal) -> Result<(), ReactorError> {
            Ok(())
        }
    }

    #[test]
    fn an_isolated_planning_reactor_lowers_the_autonomy() {
        let mailbox = RefCell::new(Mailbox::new());
        let mut commanding = Commanding::new(&mailbox, Level::E4, Keyring::unauthenticated());
        let mut planner = Failing;
        let mut agent = Agent::new(Duration(1_000_000));
        agent.add(&mut planner).unwrap();
        agent.add(&mut commanding).unwrap();
        agent.init().unwrap();
        for _ in 0..5 {
            agent.tick(1);
        }
        let events: heapless::Vec<(u32, Event), 64> = agent.log.iter().map(|e| (e.tick, e.event)).collect();
        let failed = events.iter().find(|(_, e)| matches!(e, Event::ReactorFailed { .. })).map(|(t, _)| *t);
        let lowered = events.iter().find_map(|(t, e)| match e {
            Event::AutonomyChanged { from: Level::E4, to: Level::E3, automatic: true } => Some(*t),
            _ => None,
        });
        assert_eq!(failed, Some(2), "{events:?}");
        assert!(lowered.is_some_and(|t| t >= 2), "{events:?}");
        drop(agent);
        assert_eq!(commanding.level(), Level::E3);
    }
}
