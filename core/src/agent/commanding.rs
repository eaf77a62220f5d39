//! The ground interface on board: telecommand files uplinked into a [`Mailbox`], decoded all or nothing
//! ([`crate::tc`]), and run at the ECSS-E-70-11 autonomy level the controller is at.
//!
//! The Commanding reactor owns the `Autonomy` timeline (its value is the level: `E1` .. `E4`) and runs:
//! - E1 direct commands one after the other, each as a goal on the executive timeline that does it
//!   (the rover's functional layer, paper Fig. 5: `CMOV X Y` is `GoingTo(wX-Y)` on RobotBase, `CPTU P T`
//!   `PointingTo(hP-T)` on PTU, `CCAM N` `TakingPicture(fN)` on Camera, `CCOM N` `Communicating(fN)` on
//!   Communication, `CLSTP` `Stop` on RobotBase, `CINIT` parks the PTU: `PointingTo(h0-0)`), the next
//!   once the previous one has its final feedback;
//! - E2 time-tagged commands at their times (the on-board schedule);
//! - E3 procedures once, at the first tick their timeline holds their trigger value (already holding it
//!   when the file arrives counts); their commands then run as an E1 sequence;
//! - E4 goals, posted to the Planning Reactor's timeline.
//!
//! Autonomy policy. A `LEVEL` file sets the level; a change of level drops the telecommands still
//! waiting (they were written for the old level). The Planning Reactor dispatches only at E4. When it
//! reports that no plan reaches the hard goals, the level drops on board to E3: the rover is stopped
//! (`Stop` on RobotBase), the goals stay in the Planning Reactor's book, and the change is logged
//! ([`Event::AutonomyChanged`] with `automatic`). Ground raises it again with a `LEVEL E4` file, and the
//! Planning Reactor then tries its goals again.

use super::checkpoint::{Cold, Reader, SaveError, Writer};
use super::log::{Event, Feedback};
use super::{Context, Goal, GoalId, HARD_PRIORITY, Reactor, ReactorError, TimelineId};
use crate::grid::CellName;
use crate::limits::{Limit, MAX_KEYS, MAX_PROGRAM, MAX_TC_FILE};
use crate::tc::{self, Command, Keyring, Level, Signer, Staging, Telecommand};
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

/// A telecommand waiting to run.
#[derive(Clone, Copy, PartialEq, Eq, Debug, serde::Serialize, serde::Deserialize)]
pub(super) enum Item {
    /// Next in the E1 sequence.
    Sequence(Command),
    /// At a mission time (E2).
    At(Time, Command),
    /// When `timeline` holds `value` (E3); the commands of one procedure are consecutive.
    When(Name, Value, Command),
}

/// The Commanding reactor.
pub struct Commanding<'a> {
    mailbox: &'a RefCell<Mailbox>,
    staging: Staging,
    level: Level,
    /// Who may command, and the last sequence number accepted from each.
    keys: Keyring,
    autonomy: TimelineId,
    program: Vec<Item, MAX_PROGRAM>,
    /// The sequence command under way.
    current: Option<GoalId>,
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
            current: None,
        }
    }

    pub fn level(&self) -> Level {
        self.level
    }

    fn set_level(&mut self, cx: &mut Context<'_>, to: Level, automatic: bool) -> Result<(), ReactorError> {
        let from = self.level;
        if from != to {
            self.level = to;
            self.program.clear();
            cx.event(Event::AutonomyChanged { from, to, automatic });
        }
        cx.observe(self.autonomy, Value::new(to.as_str(), &[])?)?;
        Ok(())
    }

    /// Decodes the file waiting in the mailbox, if any, and takes its telecommands.
    fn take_file(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
        let Ok(mut mailbox) = self.mailbox.try_borrow_mut() else { return Ok(()) };
        if !mailbox.full {
            return Ok(());
        }
        mailbox.full = false;
        if let Some(reason) = mailbox.unreadable.take() {
            cx.event(Event::TcRejected(tc::Rejection { line: 0, reason, sequence: None }));
            return Ok(());
        }
        let accepted = match tc::decode(&mailbox.text, self.level, &self.keys, &mut self.staging) {
            Ok(a) => (a.signer, a.sequence, a.kind),
            Err(rejection) => {
                cx.event(Event::TcRejected(rejection));
                return Ok(());
            }
        };
        drop(mailbox);
        let (signer, sequence, kind) = accepted;
        // What only the agent can check, before anything runs: the file runs whole or not at all.
        let items =
            self.staging.commands().iter().filter(|t| !matches!(t, Telecommand::Goal(_) | Telecommand::Level(_)));
        let unknown = self.staging.commands().iter().any(|t| match t {
            Telecommand::Goal(g) => cx.timelines().find(g.timeline.as_str()).is_none(),
            Telecommand::When { timeline, .. } => cx.timelines().find(timeline.as_str()).is_none(),
            _ => false,
        });
        let reason = if unknown {
            Some(tc::Reason::UnknownTimeline)
        } else {
            (self.program.len() + items.count() > MAX_PROGRAM).then_some(tc::Reason::TooManyCommands)
        };
        if let Some(reason) = reason {
            self.staging.clear();
            cx.event(Event::TcRejected(tc::Rejection { line: 0, reason, sequence: Some(sequence) }));
            return Ok(());
        }
        self.keys.accepted(signer, sequence)?;
        cx.event(Event::TcAccepted { sequence, kind });
        for i in 0..self.staging.commands().len() {
            let Some(t) = self.staging.commands().get(i).copied() else { break };
            let item = match t {
                Telecommand::Direct(c) => Item::Sequence(c),
                Telecommand::At { time, command } => Item::At(time, command),
                Telecommand::When { timeline, value, command } => Item::When(timeline, value, command),
                Telecommand::Goal(g) => {
                    let Some(timeline) = cx.timelines().find(g.timeline.as_str()) else { continue }; // checked above
                    let mut goal = Goal::new(timeline, g.value, g.priority);
                    if let Some(d) = g.deadline {
                        goal.end.1 = d;
                    }
                    cx.post_goal(goal)?;
                    continue;
                }
                Telecommand::Level(level) => {
                    self.set_level(cx, level, false)?;
                    continue;
                }
            };
            self.program.push(item).map_err(|_| Limit::Program)?;
        }
        self.staging.clear();
        Ok(())
    }

    /// Posts `command` as a goal on the executive timeline that does it.
    fn issue(&mut self, cx: &mut Context<'_>, command: Command) -> Result<GoalId, ReactorError> {
        let mut arg: String<{ crate::limits::MAX_NAME }> = String::new();
        let (timeline, state) = match command {
            Command::Init => {
                arg.push_str("h0-0").map_err(|_| Limit::Name)?;
                ("PTU", "PointingTo")
            }
            Command::Move { x, y } => {
                write!(arg, "{}", CellName('w', (i64::from(x), i64::from(y)))).map_err(|_| Limit::Name)?;
                ("RobotBase", "GoingTo")
            }
            Command::Ptu { pan, tilt } => {
                write!(arg, "{}", CellName('h', (i64::from(pan), i64::from(tilt)))).map_err(|_| Limit::Name)?;
                ("PTU", "PointingTo")
            }
            Command::Picture { file } => {
                write!(arg, "f{file}").map_err(|_| Limit::Name)?;
                ("Camera", "TakingPicture")
            }
            Command::Communicate { file } => {
                write!(arg, "f{file}").map_err(|_| Limit::Name)?;
                ("Communication", "Communicating")
            }
            Command::Stop => ("RobotBase", "Stop"),
        };
        let timeline = cx.timelines().find(timeline).ok_or(ReactorError::BadValue)?;
        let args: &[&str] = if arg.is_empty() { &[] } else { &[arg.as_str()] };
        let goal = Goal::new(timeline, Value::new(state, args)?, HARD_PRIORITY);
        Ok(cx.post_goal(goal)?)
    }

    /// Runs what is due: the next sequence command once the last one is over, time-tagged commands whose
    /// time has come, procedures whose trigger was heard.
    fn run_program(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
        // A procedure whose timeline holds its trigger value becomes a sequence, in file order.
        for item in self.program.iter_mut() {
            if let Item::When(timeline, value, command) = *item {
                let holds = cx.timelines().find(timeline.as_str()).and_then(|t| cx.timelines().value(t));
                if holds == Some(&value) {
                    *item = Item::Sequence(command);
                }
            }
        }
        let now = cx.now;
        let mut i = 0;
        while let Some(item) = self.program.get(i).copied() {
            match item {
                Item::At(time, command) if time <= now => {
                    self.program.remove(i);
                    if self.issue(cx, command).is_err() {
                        cx.event(Event::CommandFailed { goal: GoalId(0) });
                    }
                }
                Item::Sequence(command) if self.current.is_none() => {
                    self.program.remove(i);
                    match self.issue(cx, command) {
                        Ok(goal) => self.current = Some(goal),
                        Err(_) => cx.event(Event::CommandFailed { goal: GoalId(0) }),
                    }
                }
                // Later sequence commands wait for the one under way; keep their order.
                Item::Sequence(_) => break,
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
        if mission.is_some_and(|v| v.state.is("NoPlan")) && self.level == Level::E4 {
            self.set_level(cx, Level::E3, true)?;
            self.issue(cx, Command::Stop)?;
        }
        self.take_file(cx)
    }

    fn handle_tick_start(&mut self, cx: &mut Context<'_>) {
        // At tick start, so that what it posts reaches the executives in this tick.
        if self.run_program(cx).is_err() {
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
        let kept = |i: &&Item| !matches!(i, Item::Sequence(_));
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
        (self.level, self.program, self.current) = (level, program, None);
        self.keys.restore(&sequences);
        let level = Value::new(level.as_str(), &[]).map_err(|_| Cold::Undecodable)?;
        cx.observe(self.autonomy, level).map_err(|_| Cold::Undecodable)
    }

    fn handle_feedback(&mut self, cx: &mut Context<'_>, goal: GoalId, feedback: Feedback) {
        if feedback == Feedback::Rejected {
            cx.event(Event::CommandFailed { goal });
        }
        if self.current == Some(goal) && feedback != Feedback::Accepted {
            self.current = None;
        }
    }
}
