//! The reactor's side of the agent: the [`Reactor`] trait every control loop implements, and the
//! [`Context`] it sees the timelines through and posts to during a callback.

use super::checkpoint::{Cold, Reader, SaveError, Writer};
use super::log::{Event, Feedback, Log};
use super::planning::PlanToken;
use super::{AgentError, Goal, GoalId, Tick, Timeline, TimelineId, Timelines};
use crate::limits::{Limit, MAX_MESSAGES, MAX_SUBSCRIPTIONS};
use crate::time::{Duration, Time};
use crate::value::{Name, Value};
use heapless::Vec;

/// Why a reactor refused a goal or failed a callback.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[non_exhaustive]
pub enum ReactorError {
    /// The goal's value is not one the timeline can take.
    BadValue,
    /// The reactor is busy with another goal on this timeline.
    Busy,
    /// A capacity of the reactor ran out.
    LimitReached(Limit),
    /// The platform below the reactor failed.
    Platform,
    Agent(AgentError),
}

impl From<AgentError> for ReactorError {
    fn from(e: AgentError) -> Self {
        ReactorError::Agent(e)
    }
}

impl From<Limit> for ReactorError {
    fn from(l: Limit) -> Self {
        ReactorError::LimitReached(l)
    }
}

/// One control loop of the agent. Every callback MUST be short compared with a tick; long work is cut
/// into `resume` steps.
pub trait Reactor {
    /// Ticks it may need to deliberate before it must act.
    fn latency(&self) -> u32 {
        0
    }
    /// Ticks ahead it accepts goals for; 0 means it takes no goals.
    fn look_ahead(&self) -> u32 {
        1
    }
    /// Declares its timelines ([`Context::own`], [`Context::subscribe`]) and initial observations.
    ///
    /// # Errors
    /// The reactor cannot start; the agent refuses to run.
    fn handle_init(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError>;
    fn handle_tick_start(&mut self, _cx: &mut Context<'_>) {}
    /// An observation on one of its external timelines, delivered before its `synchronize`.
    fn notify(&mut self, _timeline: TimelineId, _value: &Value) {}
    /// Resolves its state for this tick and posts the observations of its internal timelines.
    ///
    /// # Errors
    /// The reactor lost track of its timelines: it is isolated and they are marked `Failed`.
    fn synchronize(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError>;
    /// Whether it wants `resume` steps.
    fn has_work(&self) -> bool {
        false
    }
    /// One bounded deliberation step.
    fn resume(&mut self, _cx: &mut Context<'_>) {}
    /// A goal on one of its internal timelines.
    ///
    /// # Errors
    /// The goal is rejected (the poster gets `Rejected` feedback).
    fn handle_request(&mut self, cx: &mut Context<'_>, goal: &Goal) -> Result<(), ReactorError>;
    /// A goal it accepted is withdrawn; it may not be able to undo what is under way.
    fn handle_recall(&mut self, _cx: &mut Context<'_>, _goal: GoalId) {}
    /// The id of a pending goal it accepted on its timeline `timeline` with `value`, if it has one (for
    /// a recall by value).
    fn find_goal(&self, _timeline: &str, _value: &Value) -> Option<GoalId> {
        None
    }
    /// Each token of the plan it has in force, for downlink (only the Planning Reactor plans).
    fn plan_tokens(&self, _visit: &mut dyn FnMut(&PlanToken)) {}
    /// What became of a goal it posted (every post gets `Accepted` or `Rejected`, then at most one of
    /// `Achieved`, `Dropped`, `Failed`).
    fn handle_feedback(&mut self, _cx: &mut Context<'_>, _goal: GoalId, _feedback: Feedback) {}
    /// Puts what must survive a processor reset into the checkpoint ([`super::checkpoint`]); most
    /// reactors keep nothing (an executive learns its device's state from the device).
    ///
    /// # Errors
    /// The checkpoint could not take it: no checkpoint is written this tick.
    fn save(&self, _out: &mut Writer<'_>) -> Result<(), SaveError> {
        Ok(())
    }
    /// Takes back what [`Reactor::save`] put, in the same order, after `handle_init`, and changes itself
    /// only when [`Reader::commit`] says so (a first pass only decodes).
    ///
    /// # Errors
    /// What it reads does not decode: the agent cold-starts.
    fn restore(&mut self, _cx: &mut Context<'_>, _input: &mut Reader<'_>) -> Result<(), Cold> {
        Ok(())
    }
}

/// What reactors hand the agent during a callback.
#[derive(Clone, Copy, Debug)]
pub(super) enum Message {
    /// A goal and the reactor that posted it.
    Goal(Goal, u8),
    Recall(GoalId),
    /// A recall by the goal's timeline and value.
    RecallValue(TimelineId, Value),
    Feedback(GoalId, Feedback),
}

/// The shared state a reactor sees and posts to during a callback.
pub struct Context<'a> {
    pub tick: Tick,
    /// The start of this tick.
    pub now: Time,
    /// The length of a tick.
    pub tick_length: Duration,
    pub(super) reactor: u8,
    pub(super) timelines: &'a mut Timelines,
    pub(super) subscriptions: &'a mut Vec<(u8, TimelineId), MAX_SUBSCRIPTIONS>,
    /// Observations posted this tick, in order.
    pub(super) observations: &'a mut Vec<(TimelineId, Value), MAX_MESSAGES>,
    pub(super) outbox: &'a mut Vec<Message, MAX_MESSAGES>,
    pub(super) next_goal: &'a mut u16,
    pub(super) log: &'a mut Log,
}

impl Context<'_> {
    fn find_or_add(&mut self, name: &str) -> Result<TimelineId, AgentError> {
        if let Some(i) = self.timelines.0.iter().position(|t| t.name.is(name)) {
            return Ok(TimelineId(i as u8));
        }
        let name = Name::new(name)?;
        let id = TimelineId(self.timelines.0.len() as u8);
        let value = Value::new("undefined", &[])?;
        self.timelines.0.push(Timeline { name, owner: None, value }).map_err(|_| Limit::Timelines)?;
        Ok(id)
    }

    /// Declares `name` internal: this reactor alone observes it and takes goals on it.
    ///
    /// # Errors
    /// [`AgentError::AlreadyOwned`], or a capacity.
    pub fn own(&mut self, name: &str) -> Result<TimelineId, AgentError> {
        let id = self.find_or_add(name)?;
        let t = self.timelines.0.get_mut(usize::from(id.0)).ok_or(AgentError::UnknownTimeline)?;
        match t.owner {
            Some(o) if o != self.reactor => Err(AgentError::AlreadyOwned(id)),
            _ => {
                t.owner = Some(self.reactor);
                Ok(id)
            }
        }
    }

    /// Subscribes to `name`, an external timeline (its owner may declare it later).
    ///
    /// # Errors
    /// A capacity.
    pub fn subscribe(&mut self, name: &str) -> Result<TimelineId, AgentError> {
        let id = self.find_or_add(name)?;
        if !self.subscriptions.contains(&(self.reactor, id)) {
            self.subscriptions.push((self.reactor, id)).map_err(|_| Limit::Subscriptions)?;
        }
        Ok(id)
    }

    /// The agent's timelines, as they are now.
    pub fn timelines(&self) -> &Timelines {
        self.timelines
    }

    /// Says what holds on one of this reactor's internal timelines from now on. Within a tick the last
    /// observation wins; an unchanged value is not posted again.
    ///
    /// # Errors
    /// [`AgentError::NotOwner`], or the tick's observations are full.
    pub fn observe(&mut self, timeline: TimelineId, value: Value) -> Result<(), AgentError> {
        let t = self.timelines.0.get_mut(usize::from(timeline.0)).ok_or(AgentError::UnknownTimeline)?;
        if t.owner != Some(self.reactor) {
            return Err(AgentError::NotOwner(timeline));
        }
        if t.value == value {
            return Ok(());
        }
        t.value = value;
        self.observations.push((timeline, value)).map_err(|_| Limit::Messages)?;
        self.log.push(self.tick, Event::Observed { timeline, value });
        Ok(())
    }

    /// Posts a goal to the owner of `goal.timeline`; the agent delivers it when its window opens.
    ///
    /// # Errors
    /// The agent's queue is full.
    pub fn post_goal(&mut self, mut goal: Goal) -> Result<GoalId, AgentError> {
        if self.outbox.is_full() {
            return Err(Limit::Messages.into());
        }
        *self.next_goal = self.next_goal.wrapping_add(1);
        goal.id = GoalId(*self.next_goal);
        self.outbox.push(Message::Goal(goal, self.reactor)).map_err(|_| Limit::Messages)?;
        let from = Some(self.reactor);
        self.log.push(self.tick, Event::GoalPosted { goal: goal.id, timeline: goal.timeline, value: goal.value, from });
        Ok(goal.id)
    }

    /// Withdraws a goal.
    ///
    /// # Errors
    /// The agent's queue is full.
    pub fn recall(&mut self, goal: GoalId) -> Result<(), AgentError> {
        self.outbox.push(Message::Recall(goal)).map_err(|_| Limit::Messages.into())
    }

    /// Withdraws the pending goal on `timeline` with `value`, if there is one.
    ///
    /// # Errors
    /// The agent's queue is full.
    pub fn recall_value(&mut self, timeline: TimelineId, value: Value) -> Result<(), AgentError> {
        self.outbox.push(Message::RecallValue(timeline, value)).map_err(|_| Limit::Messages.into())
    }

    /// Reports what became of a goal this reactor accepted; the agent logs it and tells the poster.
    pub fn feedback(&mut self, goal: GoalId, feedback: Feedback) {
        if self.outbox.push(Message::Feedback(goal, feedback)).is_err() {
            // Still logged, but the poster will not hear it: say so in the log.
            self.log.push(self.tick, Event::GoalFeedback { goal, feedback });
            self.log.push(self.tick, Event::Lost { entries: 1 });
        }
    }

    /// Logs an event.
    pub fn event(&mut self, event: Event) {
        self.log.push(self.tick, event);
    }
}
