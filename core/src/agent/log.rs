//! The agent's transaction log: every goal, feedback, dispatch, observation and plan change of every
//! tick, in a fixed ring the host drains each tick (to print it, or to replay a run). Each event has a
//! stable name and named fields ([`Event::name`], [`Event::fields`]): the one schema that telemetry
//! ([`super::telemetry`]) writes as JSON lines and as text.

use super::checkpoint::{Cold, SaveError};
use super::{GoalId, Tick, TimelineId};
use crate::limits::{Limit, MAX_LOG};
use crate::num::Fixed;
use crate::tc::{Kind, Level, Rejection};
use crate::value::Value;
use core::fmt;
use heapless::Deque;

/// What happened to a goal. Every goal post gets `Accepted` or `Rejected`, then at most one of the rest.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[repr(u8)]
pub enum Feedback {
    Accepted = 0,
    Rejected = 1,
    Achieved = 2,
    /// Given up: a soft goal the plan cannot fit, a recalled goal, or one whose window has passed.
    Dropped = 3,
    /// The owner cannot achieve it (no plan even without the soft goals, or its action failed).
    Failed = 4,
}

impl Feedback {
    /// Its stable telemetry name: `Accepted`, `Achieved`, ...
    pub const fn name(self) -> &'static str {
        match self {
            Feedback::Accepted => "Accepted",
            Feedback::Rejected => "Rejected",
            Feedback::Achieved => "Achieved",
            Feedback::Dropped => "Dropped",
            Feedback::Failed => "Failed",
        }
    }
}

/// Why a telecommand of an accepted file did not complete.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[repr(u8)]
pub enum TcFailure {
    /// Refused when issued: its device or the agent would not take it.
    Refused = 0,
    /// Its activity failed.
    Failed = 1,
    /// Stopped before it completed (an emergency stop, a recall, a goal the plan gave up).
    Dropped = 2,
    /// Never run: an earlier command of its sequence failed, or an emergency stop or a change of level
    /// cancelled it.
    Aborted = 3,
}

impl TcFailure {
    /// Its failure code in execution failure reports (TM[1,8], [`super::pus`]): its number.
    pub const fn code(self) -> u16 {
        self as u16
    }

    /// Its stable telemetry name: `Refused`, `Failed`, ...
    pub const fn name(self) -> &'static str {
        match self {
            TcFailure::Refused => "Refused",
            TcFailure::Failed => "Failed",
            TcFailure::Dropped => "Dropped",
            TcFailure::Aborted => "Aborted",
        }
    }
}

/// Why the Planning Reactor plans again.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[repr(u8)]
pub enum Replan {
    /// New goals arrived, or goals were recalled.
    Goals = 0,
    /// An observation the plan did not expect (the rover reached another waypoint).
    Unexpected = 1,
    /// A bound passed without its observation.
    MissedBound = 2,
    /// An action reported `Failed`.
    ActionFailed = 3,
    /// A step's estimated values, evaluated exactly before it runs, differ from their estimates
    /// (sufficient planning).
    Refined = 4,
}

impl Replan {
    /// Its stable telemetry name: `Goals`, `Unexpected`, ...
    pub const fn name(self) -> &'static str {
        match self {
            Replan::Goals => "Goals",
            Replan::Unexpected => "Unexpected",
            Replan::MissedBound => "MissedBound",
            Replan::ActionFailed => "ActionFailed",
            Replan::Refined => "Refined",
        }
    }
}

/// One logged transaction. Ids are explicit and never reused: telemetry decoders key on them (25 is a
/// plan token's, which is not logged: [`super::telemetry::PLAN_TOKEN`]).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[repr(u16)]
#[non_exhaustive]
pub enum Event {
    /// A goal entered the agent, from ground (`from` = `None`) or a reactor.
    GoalPosted {
        goal: GoalId,
        timeline: TimelineId,
        value: Value,
        from: Option<u8>,
    } = 1,
    GoalFeedback {
        goal: GoalId,
        feedback: Feedback,
    } = 2,
    /// A timeline's owner said what holds from this tick on.
    Observed {
        timeline: TimelineId,
        value: Value,
    } = 3,
    /// The Planning Reactor sent a plan step to the owner of its timeline.
    Dispatched {
        step: u16,
        goal: GoalId,
        timeline: TimelineId,
        value: Value,
    } = 4,
    /// A new plan is in force: its steps and metric.
    PlanReady {
        steps: u16,
        metric: Fixed,
    } = 5,
    /// The Planning Reactor dropped its plan and plans again.
    Replanning {
        reason: Replan,
    } = 6,
    /// No plan achieves the hard goals: the autonomy level should be lowered.
    NoPlan = 7,
    /// A reactor failed to synchronise and was isolated; its timelines hold `Failed`.
    ReactorFailed {
        reactor: u8,
    } = 8,
    /// A reactor deliberated longer than its latency.
    LatencyExceeded {
        reactor: u8,
    } = 9,
    /// Entries lost because the ring was full (the host did not drain it).
    Lost {
        entries: u16,
    } = 10,
    /// The Planning Reactor could not build or ground the problem (a capacity ran out).
    ProblemError = 11,
    /// The independent validator refused the planner's plan (a planner bug caught on board): not run.
    PlanInvalid = 12,
    /// A telecommand file was accepted whole.
    TcAccepted {
        sequence: u32,
        kind: Kind,
    } = 13,
    /// A telecommand file was rejected whole: nothing of it runs.
    TcRejected(Rejection) = 14,
    /// The autonomy level changed: by a ground `LEVEL` file, or on board (`automatic`) because no plan
    /// reaches the hard goals.
    AutonomyChanged {
        from: Level,
        to: Level,
        automatic: bool,
    } = 15,
    /// A telecommand could not be run (its device refused it, or the program was full).
    CommandFailed {
        goal: GoalId,
    } = 16,
    /// The plan achieves this goal only after its deadline (the goal is then failed or dropped).
    DeadlineMissed {
        goal: GoalId,
    } = 17,
    /// A capacity of the Planning Reactor ran out on board (a dispatch the agent's queue had no room for,
    /// the world's facts, the problem's text): what it cut is what the events around it say (a re-plan,
    /// a failed reactor, `ProblemError`).
    CapacityExceeded {
        limit: Limit,
    } = 18,
    /// The controller started from the checkpoint of generation `generation`, written after tick `saved`
    /// (its last tick before the reset).
    Restored {
        generation: u32,
        saved: Tick,
    } = 19,
    /// The controller started from its initial state, without a checkpoint.
    ColdStart {
        reason: Cold,
    } = 20,
    /// No checkpoint could be written after this tick (the previous one stays the newest); `slot` is the
    /// size of the memory's slots in bytes.
    CheckpointFailed {
        reason: SaveError,
        slot: u32,
    } = 21,
    /// Telecommand `index` (0-based, in file order) of accepted file `sequence` started: issued to its
    /// device, posted as a goal, or (a level) applied.
    TcStarted {
        sequence: u32,
        index: u16,
    } = 22,
    /// ... completed: its activity ended as commanded, its goal was achieved.
    TcCompleted {
        sequence: u32,
        index: u16,
    } = 23,
    /// ... did not complete, and why.
    TcFailed {
        sequence: u32,
        index: u16,
        cause: TcFailure,
    } = 24,
    /// The plan adopted leaves this soft goal out: it stays pending, planned for again at every later
    /// re-plan until its deadline passes (then `Dropped`).
    GoalDeferred {
        goal: GoalId,
    } = 26,
    /// No plan can achieve this goal, not even in a relaxation from the real state on optimistic
    /// estimates (unreachable, or not before its deadline): found without a search. A hard goal then
    /// fails as `NoPlan` says; a soft one is left out.
    GoalImpossible {
        goal: GoalId,
    } = 27,
}

/// The value of one field of an event, as telemetry writes it.
#[derive(Clone, Copy)]
pub enum Field<'a> {
    /// A count, an id, a number of a sequence or a line.
    Unsigned(u32),
    Bool(bool),
    Number(Fixed),
    /// A stable name: an enum's variant (`Achieved`, `BadCrc`, `E4`) or a fixed word (`ground`).
    Name(&'static str),
    /// Free text, as it displays.
    Text(&'a dyn fmt::Display),
    /// A timeline, written by its name.
    Timeline(TimelineId),
    Value(&'a Value),
    /// A field this event has but this instance lacks (a rejection before the sequence number was read).
    Null,
}

impl Event {
    /// The event's telemetry id.
    pub fn id(&self) -> u16 {
        // SAFETY: `Event` is `repr(u16)`, so its layout starts with the `u16` discriminant (the
        // Reference's "primitive representation of enums with fields").
        unsafe { *(self as *const Event).cast::<u16>() }
    }

    /// The event's stable telemetry name: its variant's, `GoalPosted` ...
    pub const fn name(&self) -> &'static str {
        match self {
            Event::GoalPosted { .. } => "GoalPosted",
            Event::GoalFeedback { .. } => "GoalFeedback",
            Event::Observed { .. } => "Observed",
            Event::Dispatched { .. } => "Dispatched",
            Event::PlanReady { .. } => "PlanReady",
            Event::Replanning { .. } => "Replanning",
            Event::NoPlan => "NoPlan",
            Event::ReactorFailed { .. } => "ReactorFailed",
            Event::LatencyExceeded { .. } => "LatencyExceeded",
            Event::Lost { .. } => "Lost",
            Event::ProblemError => "ProblemError",
            Event::PlanInvalid => "PlanInvalid",
            Event::TcAccepted { .. } => "TcAccepted",
            Event::TcRejected(_) => "TcRejected",
            Event::AutonomyChanged { .. } => "AutonomyChanged",
            Event::CommandFailed { .. } => "CommandFailed",
            Event::DeadlineMissed { .. } => "DeadlineMissed",
            Event::CapacityExceeded { .. } => "CapacityExceeded",
            Event::Restored { .. } => "Restored",
            Event::ColdStart { .. } => "ColdStart",
            Event::CheckpointFailed { .. } => "CheckpointFailed",
            Event::TcStarted { .. } => "TcStarted",
            Event::TcCompleted { .. } => "TcCompleted",
            Event::TcFailed { .. } => "TcFailed",
            Event::GoalDeferred { .. } => "GoalDeferred",
            Event::GoalImpossible { .. } => "GoalImpossible",
        }
    }

    /// Calls `visit` with each field of the event, name and value, in their telemetry order (the schema
    /// of [`super::telemetry`]). An event always has the same fields, each of one kind or [`Field::Null`];
    /// stops at `visit`'s first error.
    pub fn fields<E>(&self, mut visit: impl FnMut(&'static str, Field<'_>) -> Result<(), E>) -> Result<(), E> {
        use Field::{Bool, Name, Null, Number, Text, Timeline, Unsigned};
        let goal = |g: GoalId| Unsigned(u32::from(g.0));
        match self {
            Event::GoalPosted { goal: g, timeline, value, from } => {
                visit("goal", goal(*g))?;
                visit("timeline", Timeline(*timeline))?;
                visit("value", Field::Value(value))?;
                visit("from", Name(if from.is_some() { "reactor" } else { "ground" }))?;
                visit("reactor", from.map_or(Null, |r| Unsigned(u32::from(r))))
            }
            Event::GoalFeedback { goal: g, feedback } => {
                visit("goal", goal(*g))?;
                visit("feedback", Name(feedback.name()))
            }
            Event::Observed { timeline, value } => {
                visit("timeline", Timeline(*timeline))?;
                visit("value", Field::Value(value))
            }
            Event::Dispatched { step, goal: g, timeline, value } => {
                visit("step", Unsigned(u32::from(*step)))?;
                visit("goal", goal(*g))?;
                visit("timeline", Timeline(*timeline))?;
                visit("value", Field::Value(value))
            }
            Event::PlanReady { steps, metric } => {
                visit("steps", Unsigned(u32::from(*steps)))?;
                visit("metric", Number(*metric))
            }
            Event::Replanning { reason } => visit("reason", Name(reason.name())),
            Event::NoPlan | Event::ProblemError | Event::PlanInvalid => Ok(()),
            Event::ReactorFailed { reactor } | Event::LatencyExceeded { reactor } => {
                visit("reactor", Unsigned(u32::from(*reactor)))
            }
            Event::Lost { entries } => visit("entries", Unsigned(u32::from(*entries))),
            Event::TcAccepted { sequence, kind } => {
                visit("sequence", Unsigned(*sequence))?;
                visit("kind", Name(kind.as_str()))
            }
            Event::TcRejected(r) => {
                visit("line", Unsigned(r.line))?;
                visit("reason", Name(r.reason.name()))?;
                visit("code", Unsigned(u32::from(r.reason.code())))?;
                visit("text", Text(r))?;
                visit("sequence", r.sequence.map_or(Null, Unsigned))
            }
            Event::AutonomyChanged { from, to, automatic } => {
                visit("from", Name(from.as_str()))?;
                visit("to", Name(to.as_str()))?;
                visit("automatic", Bool(*automatic))
            }
            Event::CommandFailed { goal: g }
            | Event::DeadlineMissed { goal: g }
            | Event::GoalDeferred { goal: g }
            | Event::GoalImpossible { goal: g } => visit("goal", goal(*g)),
            Event::CapacityExceeded { limit } => {
                visit("limit", Name(limit.name()))?;
                visit("capacity", Unsigned(u32::try_from(limit.capacity()).unwrap_or(u32::MAX)))
            }
            Event::Restored { generation, saved } => {
                visit("generation", Unsigned(*generation))?;
                visit("saved", Unsigned(*saved))
            }
            Event::ColdStart { reason } => visit("reason", Name(reason.name())),
            Event::CheckpointFailed { reason, slot } => {
                visit("reason", Name(reason.name()))?;
                visit("slot", Unsigned(*slot))
            }
            Event::TcStarted { sequence, index } | Event::TcCompleted { sequence, index } => {
                visit("sequence", Unsigned(*sequence))?;
                visit("index", Unsigned(u32::from(*index)))
            }
            Event::TcFailed { sequence, index, cause } => {
                visit("sequence", Unsigned(*sequence))?;
                visit("index", Unsigned(u32::from(*index)))?;
                visit("cause", Name(cause.name()))
            }
        }
    }
}

/// A logged event and the tick it happened in.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Entry {
    pub tick: Tick,
    pub event: Event,
}

/// The ring of the last [`MAX_LOG`] entries.
#[derive(Default)]
pub struct Log {
    entries: Deque<Entry, MAX_LOG>,
    lost: u16,
    /// Entries pushed since the start (wrapping): a tick that pushed none changed nothing.
    pushed: u32,
}

impl Log {
    /// Appends, dropping the oldest entry when full (counted, and reported by the next drain).
    pub fn push(&mut self, tick: Tick, event: Event) {
        self.pushed = self.pushed.wrapping_add(1);
        if self.entries.is_full() {
            let _ = self.entries.pop_front();
            self.lost = self.lost.saturating_add(1);
        }
        let _ = self.entries.push_back(Entry { tick, event });
    }

    /// The oldest entry, removed; a `Lost` entry first if some were dropped.
    pub fn pop(&mut self) -> Option<Entry> {
        if self.lost > 0 {
            let tick = self.entries.front().map_or(0, |e| e.tick);
            let entries = core::mem::take(&mut self.lost);
            return Some(Entry { tick, event: Event::Lost { entries } });
        }
        self.entries.pop_front()
    }

    /// Entries pushed since the start, wrapping.
    pub fn pushed(&self) -> u32 {
        self.pushed
    }

    pub fn iter(&self) -> impl Iterator<Item = &Entry> {
        self.entries.iter()
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tc::Reason;

    /// The telemetry id each event must have, decided event by event: a new event does not compile until
    /// it is given one here (and ids are never reused: ground decoders key on them).
    fn declared_id(e: &Event) -> u16 {
        match e {
            Event::GoalPosted { .. } => 1,
            Event::GoalFeedback { .. } => 2,
            Event::Observed { .. } => 3,
            Event::Dispatched { .. } => 4,
            Event::PlanReady { .. } => 5,
            Event::Replanning { .. } => 6,
            Event::NoPlan => 7,
            Event::ReactorFailed { .. } => 8,
            Event::LatencyExceeded { .. } => 9,
            Event::Lost { .. } => 10,
            Event::ProblemError => 11,
            Event::PlanInvalid => 12,
            Event::TcAccepted { .. } => 13,
            Event::TcRejected(_) => 14,
            Event::AutonomyChanged { .. } => 15,
            Event::CommandFailed { .. } => 16,
            Event::DeadlineMissed { .. } => 17,
            Event::CapacityExceeded { .. } => 18,
            Event::Restored { .. } => 19,
            Event::ColdStart { .. } => 20,
            Event::CheckpointFailed { .. } => 21,
            Event::TcStarted { .. } => 22,
            Event::TcCompleted { .. } => 23,
            Event::TcFailed { .. } => 24,
            // 25: a plan token's (telemetry::PLAN_TOKEN), not an event.
            Event::GoalDeferred { .. } => 26,
            Event::GoalImpossible { .. } => 27,
        }
    }

    #[test]
    fn event_ids_are_the_declared_ones() {
        let v = Value::default();
        let (g, t) = (GoalId(1), TimelineId(0));
        let all = [
            (Event::GoalPosted { goal: g, timeline: t, value: v, from: None }, 1),
            (Event::GoalFeedback { goal: g, feedback: Feedback::Achieved }, 2),
            (Event::Observed { timeline: t, value: v }, 3),
            (Event::Dispatched { step: 0, goal: g, timeline: t, value: v }, 4),
            (Event::PlanReady { steps: 1, metric: Fixed::ZERO }, 5),
            (Event::Replanning { reason: Replan::Goals }, 6),
            (Event::NoPlan, 7),
            (Event::ReactorFailed { reactor: 0 }, 8),
            (Event::LatencyExceeded { reactor: 0 }, 9),
            (Event::Lost { entries: 1 }, 10),
            (Event::ProblemError, 11),
            (Event::PlanInvalid, 12),
            (Event::TcAccepted { sequence: 1, kind: Kind::SetLevel }, 13),
            (Event::TcRejected(Rejection { line: 1, reason: Reason::BadCrc, sequence: None }), 14),
            (Event::AutonomyChanged { from: Level::E4, to: Level::E3, automatic: true }, 15),
            (Event::CommandFailed { goal: g }, 16),
            (Event::DeadlineMissed { goal: g }, 17),
            (Event::CapacityExceeded { limit: crate::limits::Limit::Messages }, 18),
            (Event::Restored { generation: 1, saved: 0 }, 19),
            (Event::ColdStart { reason: Cold::Empty }, 20),
            (Event::CheckpointFailed { reason: SaveError::Nvm, slot: 0 }, 21),
            (Event::TcStarted { sequence: 1, index: 0 }, 22),
            (Event::TcCompleted { sequence: 1, index: 0 }, 23),
            (Event::TcFailed { sequence: 1, index: 0, cause: TcFailure::Aborted }, 24),
            (Event::GoalDeferred { goal: g }, 26),
            (Event::GoalImpossible { goal: g }, 27),
        ];
        // `id` reads the discriminant through a pointer: check it against the declaration, and the
        // declaration against the ids ground was given.
        for (e, id) in all {
            assert_eq!((e.id(), declared_id(&e)), (id, id), "{e:?}");
        }
    }

    #[test]
    fn a_full_ring_counts_what_it_lost() {
        let mut log = Log::default();
        for t in 0..(MAX_LOG as u32 + 3) {
            log.push(t, Event::NoPlan);
        }
        assert_eq!(log.pop().map(|e| e.event), Some(Event::Lost { entries: 3 }));
        assert_eq!(log.pop().map(|e| e.tick), Some(3));
        assert_eq!(log.len(), MAX_LOG - 1);
    }
}
