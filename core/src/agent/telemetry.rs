//! Telemetry: each transaction-log [`Entry`] (and each token of an adopted plan) as one JSON line ([`json`], [`line`]) or as one line of
//! text ([`text`]), from the one schema of [`Event::name`] and [`Event::fields`]. The hosted downlink
//! (`telemetry.jsonl`), the C ABI (`gotcha_platform_telemetry`), `gotcha run` and the bare-metal images
//! all write through here; the space packets of [`super::pus`] carry the same lines.
//!
//! # JSON lines
//! `{"tick":71,"id":3,"event":"Observed","timeline":"RobotBase","value":"At(w5-2)"}`: `tick` and `id`
//! (the event's telemetry id, [`Event::id`], never reused) are numbers, `event` the event's name, then
//! the event's fields in this order. Every field of an event is always present with the one JSON type
//! given here, or `null` where the table says so, so that a ground decoder can rely on it. Timelines are
//! written by name (`"?"` for an id without one), values as text (`"Communicating(f1, w4-5, h35-45)"`),
//! enums by their stable names ([`Feedback::name`], [`Replan::name`], [`Reason::name`],
//! [`Level::as_str`], [`Kind::as_str`]); strings are escaped (`\"`, `\\`, control characters as
//! `\u00XX`), nothing else is. A line longer than [`MAX_LINE`] bytes is sent as
//! `{"tick":71,"id":3,"truncated":true}` ([`line`]).
//!
//! | id | event | fields (JSON type) |
//! |---|---|---|
//! | 1 | `GoalPosted` | `goal` (number), `timeline` (string), `value` (string), `from` (`"ground"` or `"reactor"`), `reactor` (the posting reactor's number, or `null` from ground) |
//! | 2 | `GoalFeedback` | `goal` (number), `feedback` (`"Accepted"`, `"Rejected"`, `"Achieved"`, `"Dropped"`, `"Failed"`) |
//! | 3 | `Observed` | `timeline` (string), `value` (string) |
//! | 4 | `Dispatched` | `step` (number), `goal` (number), `timeline` (string), `value` (string) |
//! | 5 | `PlanReady` | `steps` (number), `metric` (number, up to 6 decimals) |
//! | 6 | `Replanning` | `reason` (`"Goals"`, `"Unexpected"`, `"MissedBound"`, `"ActionFailed"`, `"Refined"`) |
//! | 7 | `NoPlan` | none |
//! | 8 | `ReactorFailed` | `reactor` (number) |
//! | 9 | `LatencyExceeded` | `reactor` (number) |
//! | 10 | `Lost` | `entries` (number) |
//! | 11 | `ProblemError` | none |
//! | 12 | `PlanInvalid` | none |
//! | 13 | `TcAccepted` | `sequence` (number), `kind` (`"E1"` .. `"E4"`, `"LEVEL"`) |
//! | 14 | `TcRejected` | `line` (number), `reason` (string: `"BadCrc"` ...), `code` (number: the reason's id, [`Reason::code`]), `text` (string: line and why), `sequence` (number, or `null` when rejected before it was read) |
//! | 15 | `AutonomyChanged` | `from` (`"E1"` .. `"E4"`), `to` (same), `automatic` (bool: on board, because no plan reaches the hard goals) |
//! | 16 | `CommandFailed` | `goal` (number) |
//! | 17 | `DeadlineMissed` | `goal` (number) |
//! | 18 | `CapacityExceeded` | `limit` (string: the constant, `"MAX_MESSAGES"` ...), `capacity` (number: its value on board) |
//! | 19 | `Restored` | `generation` (number: the checkpoint's), `saved` (number: the tick after which it was written) |
//! | 20 | `ColdStart` | `reason` (`"Empty"`, `"Corrupt"`, `"OtherTexts"`, `"OtherVersion"`, `"Undecodable"`) |
//! | 21 | `CheckpointFailed` | `reason` (`"Nvm"`, `"TooLarge"`, `"Encode"`), `slot` (number: bytes of a memory slot) |
//! | 22 | `TcStarted` | `sequence` (number: the file's), `index` (number: the telecommand's, 0-based in file order) |
//! | 23 | `TcCompleted` | `sequence` (number), `index` (number) |
//! | 24 | `TcFailed` | `sequence` (number), `index` (number), `cause` (`"Refused"`, `"Failed"`, `"Dropped"`, `"Aborted"`) |
//! | 25 | `PlanToken` | `step` (number: the step's in the plan, as `Dispatched` names it), `timeline` (string), `value` (string), `start_min`, `start_max`, `end_min`, `end_max` (numbers: its windows in seconds of agent time, up to 6 decimals) |
//! | 26 | `GoalDeferred` | `goal` (number: a soft goal the adopted plan leaves out, still pending) |
//! | 27 | `GoalImpossible` | `goal` (number: no plan can achieve it, shown without a search) |
//!
//! `PlanToken` is not a logged event ([`PlanEntry`]): after a tick that logged `PlanReady`, the downlink
//! sends the tokens of the plan in force, one line each in step order, after the tick's entries (none when
//! the plan was dropped in the same tick).
//!
//! # Text
//! `   71  RobotBase      At(w5-2)`, `    0  goal 1 posted by ground on Mission: Communicating(...)`:
//! the tick right-aligned in 5 columns, two spaces, one sentence per event.

use super::log::{Entry, Event, Field};
use super::planning::PlanToken;
use super::{Tick, TimelineId, Timelines};
use crate::num::Fixed;
use crate::time::Time;
use core::fmt::{self, Write};
#[cfg(doc)]
use {
    super::{Feedback, Replan},
    crate::tc::{Kind, Level, Reason},
};

/// Names of timelines by id: the agent's [`Timelines`], or a list of names (`&[String]` on the ground).
pub trait TimelineNames {
    /// The name of timeline `id`, if it has one.
    fn timeline_name(&self, id: TimelineId) -> Option<&str>;
}

impl TimelineNames for Timelines {
    fn timeline_name(&self, id: TimelineId) -> Option<&str> {
        self.name(id).map(crate::value::Name::as_str)
    }
}

impl<S: AsRef<str>> TimelineNames for [S] {
    fn timeline_name(&self, id: TimelineId) -> Option<&str> {
        self.get(usize::from(id.0)).map(AsRef::as_ref)
    }
}

/// The name of `id`, or `?`.
fn name_of<N: TimelineNames + ?Sized>(names: &N, id: TimelineId) -> &str {
    names.timeline_name(id).unwrap_or("?")
}

/// What telemetry reports, each in the one schema of this module: a logged [`Entry`], or a token of an
/// adopted plan ([`PlanEntry`]), which the log does not hold (a plan has up to `MAX_PLAN_STEPS` tokens,
/// the log 32 entries) but the downlink reads from the Planning Reactor after a tick that logged
/// `PlanReady` ([`super::Agent::plan_tokens`]).
pub trait Record {
    /// The tick it belongs to.
    fn tick(&self) -> Tick;
    /// Its telemetry id, never reused.
    fn id(&self) -> u16;
    /// Its stable name, the JSON line's `event`.
    fn name(&self) -> &'static str;
    /// Calls `visit` with each field, name and value, in their telemetry order; stops at its first error.
    fn fields<E>(&self, visit: impl FnMut(&'static str, Field<'_>) -> Result<(), E>) -> Result<(), E>;
    /// Writes its sentence of [`text`], timelines named by `name`.
    fn sentence<'n>(&self, f: &mut fmt::Formatter<'_>, name: &dyn Fn(TimelineId) -> &'n str) -> fmt::Result;
    /// The logged event it is, if it is one.
    fn event(&self) -> Option<&Event>;
}

impl Record for Entry {
    fn tick(&self) -> Tick {
        self.tick
    }
    fn id(&self) -> u16 {
        self.event.id()
    }
    fn name(&self) -> &'static str {
        self.event.name()
    }
    fn fields<E>(&self, visit: impl FnMut(&'static str, Field<'_>) -> Result<(), E>) -> Result<(), E> {
        self.event.fields(visit)
    }
    fn sentence<'n>(&self, f: &mut fmt::Formatter<'_>, name: &dyn Fn(TimelineId) -> &'n str) -> fmt::Result {
        sentence(&self.event, f, name)
    }
    fn event(&self) -> Option<&Event> {
        Some(&self.event)
    }
}

/// The telemetry id of a [`PlanEntry`], which no event's ([`Event::id`]) takes.
pub const PLAN_TOKEN: u16 = 25;

/// A token of the plan adopted in tick `tick`, as telemetry reports it (id [`PLAN_TOKEN`]).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct PlanEntry {
    pub tick: Tick,
    pub token: PlanToken,
}

impl Record for PlanEntry {
    fn tick(&self) -> Tick {
        self.tick
    }
    fn id(&self) -> u16 {
        PLAN_TOKEN
    }
    fn name(&self) -> &'static str {
        "PlanToken"
    }
    fn fields<E>(&self, mut visit: impl FnMut(&'static str, Field<'_>) -> Result<(), E>) -> Result<(), E> {
        let PlanToken { step, timeline, value, start, end } = &self.token;
        let seconds = |t: Time| Field::Number(Fixed::from_raw(t.0));
        visit("step", Field::Unsigned(u32::from(*step)))?;
        visit("timeline", Field::Timeline(*timeline))?;
        visit("value", Field::Value(value))?;
        visit("start_min", seconds(start.0))?;
        visit("start_max", seconds(start.1))?;
        visit("end_min", seconds(end.0))?;
        visit("end_max", seconds(end.1))
    }
    fn sentence<'n>(&self, f: &mut fmt::Formatter<'_>, name: &dyn Fn(TimelineId) -> &'n str) -> fmt::Result {
        let PlanToken { step, timeline, value, start, end } = &self.token;
        let s = |t: Time| Fixed::from_raw(t.0);
        let (timeline, start, end) = (name(*timeline), (s(start.0), s(start.1)), (s(end.0), s(end.1)));
        write!(f, "plan step {step} on {timeline}: {value}, ")?;
        write!(f, "start {}..{} s, end {}..{} s", start.0, start.1, end.0, end.1)
    }
    fn event(&self) -> Option<&Event> {
        None
    }
}

/// `record` as its JSON line (without the newline), to write with `write!`.
pub fn json<'a, R: Record, N: TimelineNames + ?Sized>(record: &'a R, names: &'a N) -> Json<'a, R, N> {
    Json { record, names }
}

/// Bytes of the longest JSON line sent whole: every line of a plan token, whatever its names and times
/// (the longest, 315 bytes, has names of `MAX_NAME` characters and the extreme times), and every event's
/// (the longest, a file rejected for too many telecommands, takes 215 with the flight limits).
pub const MAX_LINE: usize = 315;

/// `record`'s JSON line ([`json`]) in a fixed buffer, or, when it has more than [`MAX_LINE`] bytes,
/// `{"tick":12,"id":4,"truncated":true}`: a parser still gets a closed object and knows it was cut.
pub fn line<R: Record, N: TimelineNames + ?Sized>(record: &R, names: &N) -> heapless::String<MAX_LINE> {
    let mut line = heapless::String::new();
    if write!(line, "{}", json(record, names)).is_err() {
        line.clear();
        // Fits: a cut line has at most 47 bytes.
        let _ = write!(line, "{{\"tick\":{},\"id\":{},\"truncated\":true}}", record.tick(), record.id());
    }
    line
}

/// A record as a JSON line ([`json`]).
pub struct Json<'a, R, N: ?Sized> {
    record: &'a R,
    names: &'a N,
}

impl<R: Record, N: TimelineNames + ?Sized> fmt::Display for Json<'_, R, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = self.record;
        write!(f, "{{\"tick\":{},\"id\":{},\"event\":\"{}\"", r.tick(), r.id(), r.name())?;
        r.fields(|key, value| {
            write!(f, ",\"{key}\":")?;
            match value {
                Field::Unsigned(n) => write!(f, "{n}"),
                Field::Bool(b) => write!(f, "{b}"),
                Field::Number(x) => write!(f, "{x}"),
                Field::Name(s) => write!(f, "{}", JsonString(s)),
                Field::Text(t) => write!(f, "{}", JsonString(t)),
                Field::Timeline(t) => write!(f, "{}", JsonString(name_of(self.names, t))),
                Field::Value(v) => write!(f, "{}", JsonString(v)),
                Field::Null => f.write_str("null"),
            }
        })?;
        f.write_str("}")
    }
}

/// What `T` displays, as a JSON string: quoted, with quotes, backslashes and control characters
/// escaped.
pub struct JsonString<T>(pub T);

impl<T: fmt::Display> fmt::Display for JsonString<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_char('"')?;
        write!(Escape(&mut *f), "{}", self.0)?;
        f.write_char('"')
    }
}

/// Escapes what is written through it for the inside of a JSON string.
struct Escape<W>(W);

impl<W: Write> Write for Escape<W> {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        // Runs of plain characters are written whole, each special one escaped.
        let mut plain = 0;
        for (i, c) in s.char_indices() {
            if c != '"' && c != '\\' && c >= ' ' {
                continue;
            }
            self.0.write_str(s.get(plain..i).unwrap_or_default())?;
            match c {
                '"' => self.0.write_str("\\\"")?,
                '\\' => self.0.write_str("\\\\")?,
                c => write!(self.0, "\\u{:04x}", u32::from(c))?,
            }
            plain = i + c.len_utf8();
        }
        self.0.write_str(s.get(plain..).unwrap_or_default())
    }
}

/// `record` as a line of text (without the newline), to write with `write!`: `   71  RobotBase      At(w5-2)`.
pub fn text<'a, R: Record, N: TimelineNames + ?Sized>(record: &'a R, names: &'a N) -> Text<'a, R, N> {
    Text { record, names }
}

/// A record as a line of text ([`text`]).
pub struct Text<'a, R, N: ?Sized> {
    record: &'a R,
    names: &'a N,
}

impl<R: Record, N: TimelineNames + ?Sized> fmt::Display for Text<'_, R, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:5}  ", self.record.tick())?;
        self.record.sentence(f, &|t| name_of(self.names, t))
    }
}

/// `event`'s sentence, timelines named by `name`.
fn sentence<'n>(event: &Event, f: &mut fmt::Formatter<'_>, name: &dyn Fn(TimelineId) -> &'n str) -> fmt::Result {
    match *event {
        Event::GoalPosted { goal, timeline, value, from } => {
            let who = if from.is_some() { "reactor" } else { "ground" };
            write!(f, "goal {} posted by {who} on {}: {value}", goal.0, name(timeline))
        }
        Event::GoalFeedback { goal, feedback } => write!(f, "goal {} {}", goal.0, feedback.name()),
        Event::Observed { timeline, value } => write!(f, "{:<14} {value}", name(timeline)),
        Event::Dispatched { step, goal, timeline, value } => {
            write!(f, "dispatch step {step} as goal {} to {}: {value}", goal.0, name(timeline))
        }
        Event::PlanReady { steps, metric } => write!(f, "plan ready: {steps} steps, metric {metric}"),
        Event::Replanning { reason } => write!(f, "re-planning: {}", reason.name()),
        Event::NoPlan => f.write_str("NO PLAN for the hard goals"),
        Event::ReactorFailed { reactor } => write!(f, "reactor {reactor} failed and was isolated"),
        Event::LatencyExceeded { reactor } => write!(f, "reactor {reactor} exceeded its latency"),
        Event::Lost { entries } => write!(f, "{entries} log entries lost"),
        Event::ProblemError => f.write_str("the problem could not be written or grounded"),
        Event::PlanInvalid => f.write_str("the validator refused the plan"),
        Event::TcAccepted { sequence, kind } => write!(f, "telecommand file {sequence} ({kind}) accepted"),
        Event::TcRejected(r) => {
            f.write_str("telecommand file ")?;
            if let Some(s) = r.sequence {
                write!(f, "{s} ")?;
            }
            write!(f, "rejected ({}): {r}", r.reason.name())
        }
        Event::AutonomyChanged { from, to, automatic } => {
            let by = if automatic { "on board (no plan reaches the hard goals)" } else { "by ground" };
            write!(f, "autonomy level {from} -> {to} {by}")
        }
        Event::CommandFailed { goal } => write!(f, "the telecommand of goal {} could not be run", goal.0),
        Event::DeadlineMissed { goal } => write!(f, "goal {} would be achieved after its deadline", goal.0),
        Event::GoalDeferred { goal } => {
            write!(f, "goal {} left out of the plan, planned for again at the next re-plan", goal.0)
        }
        Event::GoalImpossible { goal } => {
            write!(f, "goal {} cannot be achieved, even on optimistic estimates", goal.0)
        }
        Event::CapacityExceeded { limit } => {
            write!(f, "capacity exceeded on board: {} = {}", limit.name(), limit.capacity())
        }
        Event::Restored { generation, saved } => {
            write!(f, "restarted from checkpoint {generation}, written after tick {saved}")
        }
        Event::ColdStart { reason } => write!(f, "cold start, no checkpoint restored: {}", reason.name()),
        Event::TcStarted { sequence, index } => write!(f, "telecommand {index} of file {sequence} started"),
        Event::TcCompleted { sequence, index } => write!(f, "telecommand {index} of file {sequence} completed"),
        Event::TcFailed { sequence, index, cause } => {
            write!(f, "telecommand {index} of file {sequence} failed: {}", cause.name())
        }
        Event::CheckpointFailed { reason, slot } => write!(
            f,
            "checkpoint not written: {} (slots of {slot} bytes; MAX_CHECKPOINT = {} holds every checkpoint)",
            reason.name(),
            crate::limits::MAX_CHECKPOINT
        ),
    }
}

#[cfg(test)]
pub(super) mod tests {
    extern crate std;
    use super::*;
    use crate::agent::checkpoint::{Cold, SaveError};
    use crate::agent::{Feedback, GoalId, Replan};
    use crate::num::Fixed;
    use crate::tc::{Kind, Level, Reason, Rejection};
    use crate::value::Value;
    use std::format;
    use std::string::{String, ToString};
    use std::vec::Vec;

    const NAMES: [&str; 2] = ["Mission", "RobotBase"];

    fn v(text: &str) -> Value {
        Value::parse(text).unwrap()
    }

    /// Every event once (both forms of those with an optional field), with its JSON line and text.
    pub(crate) fn every_event() -> Vec<(Event, String, String)> {
        let (g, mission, base) = (GoalId(1), TimelineId(0), TimelineId(1));
        let goal = v("Communicating(f1, w4-5, h35-45)");
        let rejection = |sequence| Rejection { line: 4, reason: Reason::BadCrc, sequence };
        let limit = crate::limits::MAX_TELECOMMANDS;
        let too_many = format!("line 35: too many telecommands (capacity exceeded: MAX_TELECOMMANDS = {limit})");
        let all: [(Event, &str, &str); 30] = [
            (
                Event::GoalPosted { goal: g, timeline: mission, value: goal, from: None },
                r#""event":"GoalPosted","goal":1,"timeline":"Mission","value":"Communicating(f1, w4-5, h35-45)","from":"ground","reactor":null"#,
                "goal 1 posted by ground on Mission: Communicating(f1, w4-5, h35-45)",
            ),
            (
                Event::GoalPosted { goal: GoalId(3), timeline: base, value: v("GoingTo(w5-2)"), from: Some(0) },
                r#""event":"GoalPosted","goal":3,"timeline":"RobotBase","value":"GoingTo(w5-2)","from":"reactor","reactor":0"#,
                "goal 3 posted by reactor on RobotBase: GoingTo(w5-2)",
            ),
            (
                Event::GoalFeedback { goal: g, feedback: Feedback::Achieved },
                r#""event":"GoalFeedback","goal":1,"feedback":"Achieved""#,
                "goal 1 Achieved",
            ),
            (
                Event::Observed { timeline: base, value: v("At(w5-2)") },
                r#""event":"Observed","timeline":"RobotBase","value":"At(w5-2)""#,
                "RobotBase      At(w5-2)",
            ),
            (
                Event::Dispatched { step: 2, goal: GoalId(5), timeline: TimelineId(9), value: v("Idle") },
                r#""event":"Dispatched","step":2,"goal":5,"timeline":"?","value":"Idle""#,
                "dispatch step 2 as goal 5 to ?: Idle",
            ),
            (
                Event::PlanReady { steps: 8, metric: Fixed::from_raw(119_001_000) },
                r#""event":"PlanReady","steps":8,"metric":119.001"#,
                "plan ready: 8 steps, metric 119.001",
            ),
            (
                Event::Replanning { reason: Replan::MissedBound },
                r#""event":"Replanning","reason":"MissedBound""#,
                "re-planning: MissedBound",
            ),
            (Event::NoPlan, r#""event":"NoPlan""#, "NO PLAN for the hard goals"),
            (
                Event::ReactorFailed { reactor: 2 },
                r#""event":"ReactorFailed","reactor":2"#,
                "reactor 2 failed and was isolated",
            ),
            (
                Event::LatencyExceeded { reactor: 0 },
                r#""event":"LatencyExceeded","reactor":0"#,
                "reactor 0 exceeded its latency",
            ),
            (Event::Lost { entries: 3 }, r#""event":"Lost","entries":3"#, "3 log entries lost"),
            (Event::ProblemError, r#""event":"ProblemError""#, "the problem could not be written or grounded"),
            (Event::PlanInvalid, r#""event":"PlanInvalid""#, "the validator refused the plan"),
            (
                Event::TcAccepted { sequence: 4, kind: Kind::Commands(Level::E4) },
                r#""event":"TcAccepted","sequence":4,"kind":"E4""#,
                "telecommand file 4 (E4) accepted",
            ),
            (
                Event::TcAccepted { sequence: 20, kind: Kind::SetLevel },
                r#""event":"TcAccepted","sequence":20,"kind":"LEVEL""#,
                "telecommand file 20 (LEVEL) accepted",
            ),
            (
                Event::TcRejected(rejection(None)),
                r#""event":"TcRejected","line":4,"reason":"BadCrc","code":2,"text":"line 4: CRC mismatch or unreadable trailer","sequence":null"#,
                "telecommand file rejected (BadCrc): line 4: CRC mismatch or unreadable trailer",
            ),
            (
                Event::TcRejected(Rejection { line: 35, reason: Reason::TooManyCommands, sequence: Some(15) }),
                r#""event":"TcRejected","line":35,"reason":"TooManyCommands","code":12,"text":"TOO_MANY","sequence":15"#,
                "telecommand file 15 rejected (TooManyCommands): TOO_MANY",
            ),
            (
                Event::AutonomyChanged { from: Level::E4, to: Level::E3, automatic: true },
                r#""event":"AutonomyChanged","from":"E4","to":"E3","automatic":true"#,
                "autonomy level E4 -> E3 on board (no plan reaches the hard goals)",
            ),
            (
                Event::AutonomyChanged { from: Level::E3, to: Level::E4, automatic: false },
                r#""event":"AutonomyChanged","from":"E3","to":"E4","automatic":false"#,
                "autonomy level E3 -> E4 by ground",
            ),
            (
                Event::CommandFailed { goal: GoalId(7) },
                r#""event":"CommandFailed","goal":7"#,
                "the telecommand of goal 7 could not be run",
            ),
            (
                Event::DeadlineMissed { goal: g },
                r#""event":"DeadlineMissed","goal":1"#,
                "goal 1 would be achieved after its deadline",
            ),
            (
                Event::CapacityExceeded { limit: crate::limits::Limit::Messages },
                r#""event":"CapacityExceeded","limit":"MAX_MESSAGES","capacity":32"#,
                "capacity exceeded on board: MAX_MESSAGES = 32",
            ),
            (
                Event::Restored { generation: 12, saved: 80 },
                r#""event":"Restored","generation":12,"saved":80"#,
                "restarted from checkpoint 12, written after tick 80",
            ),
            (
                Event::ColdStart { reason: Cold::OtherTexts },
                r#""event":"ColdStart","reason":"OtherTexts""#,
                "cold start, no checkpoint restored: OtherTexts",
            ),
            (
                Event::CheckpointFailed { reason: SaveError::TooLarge, slot: 4096 },
                r#""event":"CheckpointFailed","reason":"TooLarge","slot":4096"#,
                "checkpoint not written: TooLarge (slots of 4096 bytes; MAX_CHECKPOINT = SLOT_BYTES holds every checkpoint)",
            ),
            (
                Event::TcStarted { sequence: 7, index: 2 },
                r#""event":"TcStarted","sequence":7,"index":2"#,
                "telecommand 2 of file 7 started",
            ),
            (
                Event::TcCompleted { sequence: 7, index: 2 },
                r#""event":"TcCompleted","sequence":7,"index":2"#,
                "telecommand 2 of file 7 completed",
            ),
            (
                Event::TcFailed { sequence: 7, index: 3, cause: crate::agent::TcFailure::Aborted },
                r#""event":"TcFailed","sequence":7,"index":3,"cause":"Aborted""#,
                "telecommand 3 of file 7 failed: Aborted",
            ),
            (
                Event::GoalDeferred { goal: GoalId(2) },
                r#""event":"GoalDeferred","goal":2"#,
                "goal 2 left out of the plan, planned for again at the next re-plan",
            ),
            (
                Event::GoalImpossible { goal: GoalId(4) },
                r#""event":"GoalImpossible","goal":4"#,
                "goal 4 cannot be achieved, even on optimistic estimates",
            ),
        ];
        let checkpoint = crate::limits::MAX_CHECKPOINT.to_string();
        let fill = |s: &str| s.replace("TOO_MANY", &too_many).replace("SLOT_BYTES", &checkpoint);
        all.into_iter().map(|(e, json, text)| (e, fill(json), fill(text))).collect()
    }

    #[test]
    fn every_event_has_its_json_line_and_its_sentence() {
        for (event, fields, sentence) in every_event() {
            let entry = Entry { tick: 71, event };
            assert_eq!(json(&entry, &NAMES[..]).to_string(), format!(r#"{{"tick":71,"id":{},{fields}}}"#, event.id()));
            assert_eq!(text(&entry, &NAMES[..]).to_string(), format!("   71  {sentence}"));
        }
    }

    #[test]
    fn every_event_kind_is_covered_and_named_after_its_variant() {
        let events: Vec<Event> = every_event().into_iter().map(|(e, ..)| e).collect();
        for id in (1..PLAN_TOKEN).chain([26]) {
            let e = events.iter().find(|e| e.id() == id).unwrap_or_else(|| panic!("event {id} not covered"));
            assert!(format!("{e:?}").starts_with(e.name()), "{e:?}");
        }
        for f in [Feedback::Accepted, Feedback::Rejected, Feedback::Achieved, Feedback::Dropped, Feedback::Failed] {
            assert_eq!(f.name(), format!("{f:?}"));
        }
        for r in [Replan::Goals, Replan::Unexpected, Replan::MissedBound, Replan::ActionFailed, Replan::Refined] {
            assert_eq!(r.name(), format!("{r:?}"));
        }
        for r in Reason::ALL {
            assert_eq!(r.name(), format!("{r:?}"));
        }
    }

    fn token(step: u16, value: Value, start: (i64, i64), end: (i64, i64)) -> PlanToken {
        let (start, end) = ((Time(start.0), Time(start.1)), (Time(end.0), Time(end.1)));
        PlanToken { step, timeline: TimelineId(1), value, start, end }
    }

    #[test]
    fn a_plan_token_has_its_line_after_the_events_ids_and_its_sentence() {
        assert!(every_event().iter().all(|(e, ..)| e.id() != PLAN_TOKEN));
        let token = token(2, v("GoingTo(w5-2)"), (70_000_000, 75_500_000), (140_000_000, 152_250_001));
        let entry = PlanEntry { tick: 70, token };
        assert_eq!(
            json(&entry, &NAMES[..]).to_string(),
            r#"{"tick":70,"id":25,"event":"PlanToken","step":2,"timeline":"RobotBase","value":"GoingTo(w5-2)","start_min":70,"start_max":75.5,"end_min":140,"end_max":152.250001}"#
        );
        assert_eq!(
            text(&entry, &NAMES[..]).to_string(),
            "   70  plan step 2 on RobotBase: GoingTo(w5-2), start 70..75.5 s, end 140..152.250001 s"
        );
    }

    #[test]
    fn the_longest_plan_token_line_is_sent_whole() {
        let long = "n".repeat(crate::limits::MAX_NAME);
        let value = Value::new(&long, &[long.as_str(); crate::limits::MAX_VALUE_ARGS]).unwrap();
        let names = [long.clone(), long];
        let token = token(u16::MAX, value, (i64::MIN, i64::MIN), (i64::MIN, i64::MIN));
        let entry = PlanEntry { tick: Tick::MAX, token };
        assert_eq!(json(&entry, &names[..]).to_string().len(), MAX_LINE);
        assert_eq!(line(&entry, &names[..]).as_str(), json(&entry, &names[..]).to_string());
    }

    /// The kind of a field's JSON value: `u` number, `b` bool, `s` string, `0` null.
    fn kinds(event: &Event) -> Vec<(&'static str, char)> {
        let mut kinds = Vec::new();
        let _ = event.fields(|key, value| {
            let kind = match value {
                Field::Unsigned(_) | Field::Number(_) => 'u',
                Field::Bool(_) => 'b',
                Field::Name(_) | Field::Text(_) | Field::Timeline(_) | Field::Value(_) => 's',
                Field::Null => '0',
            };
            kinds.push((key, kind));
            Ok::<(), ()>(())
        });
        kinds
    }

    #[test]
    fn an_event_always_has_the_same_fields_each_of_one_type_or_null() {
        let events: Vec<(Event, String, String)> = every_event();
        for (a, ..) in &events {
            for (b, ..) in events.iter().filter(|(b, ..)| b.id() == a.id()) {
                let (ka, kb) = (kinds(a), kinds(b));
                assert_eq!(ka.len(), kb.len(), "{a:?} / {b:?}");
                for ((key_a, x), (key_b, y)) in ka.iter().zip(&kb) {
                    assert_eq!(key_a, key_b);
                    assert!(x == y || *x == '0' || *y == '0', "{key_a} of {a:?} / {b:?}");
                }
            }
        }
        // The optional fields: null when absent.
        assert!(kinds(&events[0].0).contains(&("reactor", '0')));
        assert!(kinds(&events[1].0).contains(&("reactor", 'u')));
        assert!(kinds(&events[15].0).contains(&("sequence", '0')));
        assert!(kinds(&events[16].0).contains(&("sequence", 'u')));
    }

    #[test]
    fn json_strings_escape_quotes_backslashes_and_control_characters() {
        let quoted = |s: &str| JsonString(s).to_string();
        assert_eq!(quoted("At(w5-2)"), r#""At(w5-2)""#);
        assert_eq!(quoted(r#"say "hi"\"#), r#""say \"hi\"\\""#);
        assert_eq!(quoted("a\nb\tc\u{0}\u{1f}"), r#""a\u000ab\u0009c\u0000\u001f""#);
        assert_eq!(quoted("é ü \u{7f} ✓"), "\"é ü \u{7f} ✓\"");
        assert_eq!(quoted(""), r#""""#);
        // A timeline name, in a whole line.
        let names = ["say \"x\""];
        let entry = Entry { tick: 0, event: Event::Observed { timeline: TimelineId(0), value: Value::default() } };
        let line = json(&entry, &names[..]).to_string();
        assert!(line.contains(r#""timeline":"say \"x\"""#), "{line}");
    }

    #[test]
    fn the_agent_timelines_and_a_list_of_names_name_alike() {
        let mut timelines = Timelines::default();
        for name in NAMES {
            let name = crate::value::Name::new(name).unwrap();
            let _ = timelines.0.push(crate::agent::Timeline { name, owner: None, value: Value::default() });
        }
        let owned: Vec<String> = NAMES.iter().map(|n| n.to_string()).collect();
        for (event, ..) in every_event() {
            let entry = Entry { tick: 5, event };
            assert_eq!(json(&entry, &timelines).to_string(), json(&entry, owned.as_slice()).to_string());
            assert_eq!(text(&entry, &timelines).to_string(), text(&entry, owned.as_slice()).to_string());
        }
    }
}
