//! The T-REX agent: reactors own internal timelines and subscribe to external ones; goals are tokens
//! posted to a timeline's owner; a tick loop keeps every reactor's view of the timelines consistent.
//!
//! One [`Agent::tick`], in T-REX order:
//! 1. goals waiting in the agent are delivered to their owner once their start can fall in the owner's
//!    dispatch window `[now + latency, now + latency + look_ahead]` (a goal whose end has passed is
//!    dropped); each gets `Accepted` or `Rejected` feedback;
//! 2. every reactor's `handle_tick_start` (the Planning Reactor dispatches there), then delivery again, so
//!    that a dispatched token reaches its owner in the same tick;
//! 3. synchronisation in dependency order, owners before their subscribers: each reactor is first
//!    `notify`-ed of this tick's observations on its external timelines (in the first tick after
//!    [`Agent::init`], of every external timeline's value: a restarted reactor learns the state it
//!    restarts in), then `synchronize`s and posts its own. A reactor that fails is isolated and `Failed`
//!    is posted on its timelines;
//! 4. deliberation: up to `budget` bounded `resume` steps, each given to the reactor with work whose
//!    latency is shortest (earliest deadline first).
//!
//! Everything is logged in [`log::Log`]. Capacities are [`crate::limits`] constants; running out is an
//! [`AgentError`].

pub mod checkpoint;
pub mod commanding;
pub mod controller;
pub mod executive;
pub mod log;
pub mod model;
pub mod planning;
pub mod pus;
mod reactor;
pub mod telemetry;
pub mod world;

use crate::limits::{Limit, MAX_MESSAGES, MAX_REACTORS, MAX_SUBSCRIPTIONS, MAX_TIMELINES};
use crate::port::Nvm;
use crate::time::{Duration, Time};
use crate::value::{Name, Value};
use core::fmt;
use heapless::Vec;
pub use log::{Event, Feedback, Log, Replan, TcFailure};
use reactor::Message;
pub use reactor::{Context, Reactor, ReactorError};

/// Agent ticks since start (tick 0 is the first).
pub type Tick = u32;

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug, Default)]
pub struct TimelineId(pub u8);

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct GoalId(pub u16);

/// The lowest priority of a hard goal (paper section 4.3): a goal of this priority or more must be in the
/// plan, one below it is soft, achieved if the resources allow.
pub const HARD_PRIORITY: u8 = 10;

/// A goal: a value wanted on a timeline, with its start and end windows (absolute times, bounds
/// included; [`Time::MAX`] for "no bound") and a priority (hard from [`HARD_PRIORITY`] on, paper section
/// 4.3).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Goal {
    /// Set by the agent when the goal is posted.
    pub id: GoalId,
    pub timeline: TimelineId,
    pub value: Value,
    pub start: (Time, Time),
    pub end: (Time, Time),
    pub priority: u8,
}

/// Whether a goal of `priority` is hard.
pub const fn is_hard(priority: u8) -> bool {
    priority >= HARD_PRIORITY
}

impl Goal {
    /// A goal on `timeline` with open windows.
    pub fn new(timeline: TimelineId, value: Value, priority: u8) -> Goal {
        Goal { id: GoalId(0), timeline, value, start: (Time::ZERO, Time::MAX), end: (Time::ZERO, Time::MAX), priority }
    }

    /// Whether the goal is hard (priority [`HARD_PRIORITY`] or more).
    pub fn is_hard(&self) -> bool {
        is_hard(self.priority)
    }

    /// The end bound, if any: the goal's deadline.
    pub fn deadline(&self) -> Option<Time> {
        (self.end.1 != Time::MAX).then_some(self.end.1)
    }
}

/// Why the agent refused something.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[non_exhaustive]
pub enum AgentError {
    LimitReached(Limit),
    /// A timeline declared internal by two reactors.
    AlreadyOwned(TimelineId),
    /// An observation on a timeline the reactor does not own.
    NotOwner(TimelineId),
    UnknownTimeline,
    /// Reactors subscribe to each other in a cycle: there is no synchronisation order.
    Cycle,
    /// The reactor's `handle_init` failed.
    InitFailed {
        reactor: u8,
    },
}

impl From<Limit> for AgentError {
    fn from(l: Limit) -> Self {
        AgentError::LimitReached(l)
    }
}

impl fmt::Display for AgentError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AgentError::LimitReached(l) => write!(f, "capacity exceeded: {l}"),
            AgentError::AlreadyOwned(t) => write!(f, "timeline {} already has an owner", t.0),
            AgentError::NotOwner(t) => write!(f, "observation on timeline {} by a reactor that does not own it", t.0),
            AgentError::UnknownTimeline => f.write_str("unknown timeline"),
            AgentError::Cycle => f.write_str("reactors depend on each other in a cycle"),
            AgentError::InitFailed { reactor } => write!(f, "reactor {reactor} failed to initialise"),
        }
    }
}

/// A timeline, its owner and subscribers, and what it holds now.
#[derive(Clone, Copy, Debug)]
struct Timeline {
    name: Name,
    owner: Option<u8>,
    value: Value,
}

/// Every timeline of the agent, by [`TimelineId`].
#[derive(Clone, Debug, Default)]
pub struct Timelines(Vec<Timeline, MAX_TIMELINES>);

impl Timelines {
    /// The timeline called `name` (a `&str` or a [`Name`]).
    pub fn find(&self, name: impl AsRef<[u8]>) -> Option<TimelineId> {
        let name = name.as_ref();
        self.0.iter().position(|t| t.name.is(name)).map(|i| TimelineId(i as u8))
    }

    pub fn name(&self, id: TimelineId) -> Option<&Name> {
        self.0.get(usize::from(id.0)).map(|t| &t.name)
    }

    /// What `timeline` holds now (its last observation).
    pub fn value(&self, id: TimelineId) -> Option<&Value> {
        self.0.get(usize::from(id.0)).map(|t| &t.value)
    }
}

/// A reactor in the agent.
struct Slot<'r> {
    reactor: &'r mut dyn Reactor,
    failed: bool,
    /// Its own latency plus the largest execution latency of the reactors it depends on.
    exec_latency: u32,
    look_ahead: u32,
}

/// The agent: reactors, timelines, goals in flight, the log.
pub struct Agent<'r> {
    slots: Vec<Slot<'r>, MAX_REACTORS>,
    /// Reactor indices, owners before subscribers.
    order: Vec<u8, MAX_REACTORS>,
    timelines: Timelines,
    subscriptions: Vec<(u8, TimelineId), MAX_SUBSCRIPTIONS>,
    observations: Vec<(TimelineId, Value), MAX_MESSAGES>,
    outbox: Vec<Message, MAX_MESSAGES>,
    /// Goals waiting for their owner's dispatch window.
    queue: Vec<Goal, MAX_MESSAGES>,
    /// Goals posted by reactors and not yet finished, with their poster (to hear their feedback).
    posters: Vec<(GoalId, u8), MAX_MESSAGES>,
    /// The last goal id given.
    next_goal: u16,
    pub log: Log,
    tick: Tick,
    tick_length: Duration,
    started: bool,
    /// Whether the next synchronisation tells every reactor the values of all its external timelines.
    announce: bool,
    /// Where checkpoints go ([`Agent::recover`]), for the texts of this fingerprint.
    nvm: Option<&'r mut dyn Nvm>,
    fingerprint: u32,
    /// The newest checkpoint's generation, the slot the next one goes to, and the log's count of
    /// entries when it was written.
    generation: u32,
    slot: usize,
    saved: u32,
}

/// What one tick did.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub struct TickReport {
    pub tick: Tick,
    /// Deliberation steps given.
    pub steps: u32,
}

impl<'r> Agent<'r> {
    pub fn new(tick_length: Duration) -> Self {
        Agent {
            slots: Vec::new(),
            order: Vec::new(),
            timelines: Timelines::default(),
            subscriptions: Vec::new(),
            observations: Vec::new(),
            outbox: Vec::new(),
            queue: Vec::new(),
            posters: Vec::new(),
            next_goal: 0,
            log: Log::default(),
            tick: 0,
            tick_length,
            started: false,
            announce: false,
            nvm: None,
            fingerprint: 0,
            generation: 0,
            slot: 0,
            saved: 0,
        }
    }

    /// Adds a reactor; returns its index.
    ///
    /// # Errors
    /// [`Limit::Reactors`].
    pub fn add(&mut self, reactor: &'r mut dyn Reactor) -> Result<u8, AgentError> {
        let index = self.slots.len() as u8;
        let (exec_latency, look_ahead) = (reactor.latency(), reactor.look_ahead());
        self.slots.push(Slot { reactor, failed: false, exec_latency, look_ahead }).map_err(|_| Limit::Reactors)?;
        Ok(index)
    }

    /// The start time of tick `tick`.
    pub fn time_of(&self, tick: Tick) -> Time {
        Time::ZERO.plus(self.tick_length.times(tick))
    }

    /// The tick the next [`Agent::tick`] runs.
    pub fn next_tick(&self) -> Tick {
        self.tick
    }

    /// The timelines, as they are now.
    pub fn timelines(&self) -> &Timelines {
        &self.timelines
    }

    /// Whether reactor `index` has been isolated.
    pub fn is_failed(&self, index: u8) -> bool {
        self.slots.get(usize::from(index)).is_some_and(|s| s.failed)
    }

    fn context(&mut self, reactor: u8) -> (Context<'_>, Option<&mut Slot<'r>>) {
        let now = self.time_of(self.tick);
        let cx = Context {
            tick: self.tick,
            now,
            tick_length: self.tick_length,
            reactor,
            timelines: &mut self.timelines,
            subscriptions: &mut self.subscriptions,
            observations: &mut self.observations,
            outbox: &mut self.outbox,
            next_goal: &mut self.next_goal,
            log: &mut self.log,
        };
        (cx, self.slots.get_mut(usize::from(reactor)))
    }

    /// Initialises every reactor (they declare their timelines), then orders them owners first and
    /// propagates execution latencies.
    ///
    /// # Errors
    /// A reactor's `handle_init` failed, two reactors own a timeline, or they depend on each other in a
    /// cycle.
    pub fn init(&mut self) -> Result<(), AgentError> {
        for r in 0..self.slots.len() as u8 {
            let (mut cx, slot) = self.context(r);
            let slot = slot.ok_or(AgentError::InitFailed { reactor: r })?;
            slot.reactor.handle_init(&mut cx).map_err(|e| match e {
                ReactorError::Agent(e) => e,
                _ => AgentError::InitFailed { reactor: r },
            })?;
        }
        self.route();
        self.order_reactors()?;
        self.observations.clear();
        self.started = true;
        self.announce = true;
        Ok(())
    }

    /// Kahn's order of the dependency graph (a subscriber depends on the owner of each of its external
    /// timelines), with execution latencies propagated along it.
    fn order_reactors(&mut self) -> Result<(), AgentError> {
        let n = self.slots.len();
        self.order.clear();
        for _ in 0..n {
            let next = (0..n as u8).find(|&r| {
                !self.order.contains(&r) && self.dependencies(r).all(|owner| owner == r || self.order.contains(&owner))
            });
            let r = next.ok_or(AgentError::Cycle)?;
            let inherited = self
                .dependencies(r)
                .filter(|&o| o != r)
                .filter_map(|o| self.slots.get(usize::from(o)).map(|s| s.exec_latency))
                .max()
                .unwrap_or(0);
            if let Some(s) = self.slots.get_mut(usize::from(r)) {
                s.exec_latency = s.exec_latency.saturating_add(inherited);
            }
            self.order.push(r).map_err(|_| Limit::Reactors)?;
        }
        Ok(())
    }

    /// The owners of reactor `r`'s external timelines.
    fn dependencies(&self, r: u8) -> impl Iterator<Item = u8> + '_ {
        self.subscriptions
            .iter()
            .filter(move |(s, _)| *s == r)
            .filter_map(|(_, t)| self.timelines.0.get(usize::from(t.0)).and_then(|t| t.owner))
    }

    /// Posts a goal from outside the agent (ground); it is delivered when its window opens.
    ///
    /// # Errors
    /// [`AgentError::UnknownTimeline`] or a full queue.
    pub fn post_goal(&mut self, mut goal: Goal) -> Result<GoalId, AgentError> {
        if self.timelines.0.get(usize::from(goal.timeline.0)).is_none() {
            return Err(AgentError::UnknownTimeline);
        }
        // A goal refused for room takes no id: ids stay consecutive.
        if self.queue.is_full() {
            return Err(Limit::Messages.into());
        }
        self.next_goal = self.next_goal.wrapping_add(1);
        goal.id = GoalId(self.next_goal);
        self.queue.push(goal).map_err(|_| Limit::Messages)?;
        let event = Event::GoalPosted { goal: goal.id, timeline: goal.timeline, value: goal.value, from: None };
        self.log.push(self.tick, event);
        Ok(goal.id)
    }

    /// Withdraws a goal: removed if still queued, else passed to its owner.
    pub fn recall(&mut self, goal: GoalId) {
        if let Some(i) = self.queue.iter().position(|g| g.id == goal) {
            self.queue.remove(i);
            self.feedback(goal, Feedback::Dropped);
            return;
        }
        for r in 0..self.slots.len() as u8 {
            let (mut cx, slot) = self.context(r);
            if let Some(slot) = slot.filter(|s| !s.failed) {
                slot.reactor.handle_recall(&mut cx, goal);
            }
        }
    }

    /// Each token of the plans in force (the Planning Reactor's), for the downlink of a tick that logged
    /// `PlanReady` ([`telemetry::PlanEntry`]).
    pub fn plan_tokens(&self, mut visit: impl FnMut(&planning::PlanToken)) {
        for slot in self.slots.iter().filter(|s| !s.failed) {
            slot.reactor.plan_tokens(&mut visit);
        }
    }

    /// Withdraws the pending goal on `timeline` with `value` (still queued, or as its owner knows it), if
    /// there is one.
    pub fn recall_value(&mut self, timeline: TimelineId, value: &Value) {
        let queued = self.queue.iter().find(|g| g.timeline == timeline && g.value == *value).map(|g| g.id);
        let owned = || {
            let owner = self.timelines.0.get(usize::from(timeline.0)).and_then(|t| t.owner)?;
            let slot = self.slots.get(usize::from(owner)).filter(|s| !s.failed)?;
            slot.reactor.find_goal(self.timelines.name(timeline)?.as_str(), value)
        };
        if let Some(goal) = queued.or_else(owned) {
            self.recall(goal);
        }
    }

    /// Moves what reactors posted into the queue, and hands feedback to the posters (whose callbacks
    /// may post more: bounded rounds).
    fn route(&mut self) {
        for _ in 0..MAX_MESSAGES {
            if self.outbox.is_empty() {
                return;
            }
            // Cloned (the messages present) and cleared, not taken: taking moves the whole 4 KiB list,
            // twice with its iterator, on every tick that routes anything.
            let messages = self.outbox.clone();
            self.outbox.clear();
            for &m in &messages {
                match m {
                    Message::Goal(g, from) => {
                        if self.queue.push(g).is_err() {
                            self.feedback(g.id, Feedback::Rejected);
                        } else if self.posters.push((g.id, from)).is_err() {
                            // The oldest unfinished post loses its feedback callback (still logged).
                            self.posters.remove(0);
                            let _ = self.posters.push((g.id, from));
                        }
                    }
                    Message::Recall(g) => self.recall(g),
                    Message::RecallValue(t, v) => self.recall_value(t, &v),
                    Message::Feedback(g, f) => self.feedback(g, f),
                }
            }
        }
    }

    /// Logs a goal's feedback and tells the reactor that posted it.
    fn feedback(&mut self, goal: GoalId, feedback: Feedback) {
        self.log.push(self.tick, Event::GoalFeedback { goal, feedback });
        let Some(i) = self.posters.iter().position(|(g, _)| *g == goal) else { return };
        let poster = self.posters.get(i).map_or(0, |p| p.1);
        if feedback != Feedback::Accepted {
            self.posters.remove(i);
        }
        let (mut cx, slot) = self.context(poster);
        if let Some(slot) = slot.filter(|s| !s.failed) {
            slot.reactor.handle_feedback(&mut cx, goal, feedback);
        }
    }

    /// Delivers the queued goals whose window is open to their owners.
    fn deliver(&mut self) {
        let now = self.time_of(self.tick);
        let mut i = 0;
        while let Some(goal) = self.queue.get(i).copied() {
            let owner = self.timelines.0.get(usize::from(goal.timeline.0)).and_then(|t| t.owner);
            let slot = owner.and_then(|o| self.slots.get(usize::from(o)));
            let verdict = match slot {
                None => Some(Feedback::Rejected),
                Some(s) if s.failed || s.look_ahead == 0 => Some(Feedback::Rejected),
                Some(_) if goal.end.1 < now => Some(Feedback::Dropped),
                Some(s) => {
                    let horizon = now.plus(self.tick_length.times(s.exec_latency.saturating_add(s.look_ahead)));
                    (goal.start.0 <= horizon).then_some(Feedback::Accepted)
                }
            };
            let Some(verdict) = verdict else {
                i += 1;
                continue;
            };
            self.queue.remove(i);
            let verdict = match (verdict, owner) {
                (Feedback::Accepted, Some(o)) => {
                    let (mut cx, slot) = self.context(o);
                    match slot.map(|s| s.reactor.handle_request(&mut cx, &goal)) {
                        Some(Ok(())) => Feedback::Accepted,
                        _ => Feedback::Rejected,
                    }
                }
                (v, _) => v,
            };
            self.feedback(goal.id, verdict);
            self.route();
        }
    }

    /// Sets the clock before [`Agent::init`]: the first tick is `tick` (the platform's clock when the
    /// controller restarts after a reset; 0 by default).
    pub fn start_at(&mut self, tick: Tick) {
        self.tick = tick;
    }

    /// Keeps the controller's state across processor resets in `nvm` ([`checkpoint`]): restores its
    /// newest valid checkpoint for the texts of `fingerprint` (logging `Restored`), or starts from the
    /// initial state (logging `ColdStart` and why); from then on a checkpoint is written after every tick
    /// when anything was logged since the last one (the first tick, then, always writes one). A restored
    /// agent resumes at its clock ([`Agent::start_at`]), or right after the checkpoint's tick if the clock
    /// says earlier. Call it once, after [`Agent::init`], before the first tick. Returns whether a
    /// checkpoint was restored.
    pub fn recover(&mut self, nvm: &'r mut dyn Nvm, fingerprint: u32) -> bool {
        self.fingerprint = fingerprint;
        let (generation, slot, restored) = match checkpoint::newest(nvm, fingerprint) {
            Ok((slot, generation, payload)) => (generation, slot ^ 1, self.restore(payload)),
            Err(cold) => (0, 0, Err(cold)),
        };
        (self.generation, self.slot, self.nvm) = (generation, slot, Some(nvm));
        let event = match restored {
            Ok(saved) => {
                self.tick = self.tick.max(saved.saturating_add(1));
                Event::Restored { generation, saved }
            }
            Err(reason) => Event::ColdStart { reason },
        };
        self.log.push(self.tick, event);
        restored.is_ok()
    }

    /// Restores the checkpoint `payload` (decoded once to check it, then for real); the tick it was
    /// written after.
    fn restore(&mut self, payload: &[u8]) -> Result<Tick, checkpoint::Cold> {
        let mut saved = 0;
        for commit in [false, true] {
            let mut input = checkpoint::Reader::new(payload, commit);
            let (tick, next_goal): (Tick, u16) = input.take()?;
            for r in 0..self.slots.len() as u8 {
                let (mut cx, slot) = self.context(r);
                if let Some(slot) = slot {
                    slot.reactor.restore(&mut cx, &mut input)?;
                }
            }
            if !input.finished() {
                return Err(checkpoint::Cold::Undecodable);
            }
            if commit {
                (saved, self.next_goal) = (tick, next_goal);
            }
        }
        Ok(saved)
    }

    /// Writes a checkpoint after the tick just run into the slot that does not hold the newest.
    fn save(&mut self) {
        let Agent { slots, nvm, fingerprint, generation, slot, saved, next_goal, tick, log, .. } = self;
        let Some(nvm) = nvm.as_deref_mut() else { return };
        let written = tick.saturating_sub(1);
        let next = generation.wrapping_add(1);
        let result = checkpoint::write(nvm, *slot, next, *fingerprint, |out| {
            out.put(&(written, *next_goal))?;
            slots.iter().try_for_each(|s| s.reactor.save(out))
        });
        match result {
            Ok(()) => (*generation, *slot) = (next, *slot ^ 1),
            Err(reason) => {
                let size = u32::try_from(nvm.slot(0).len()).unwrap_or(u32::MAX);
                log.push(written, Event::CheckpointFailed { reason, slot: size });
            }
        }
        // Its own failure is no change to keep: a memory that fails is told once per change, not every tick.
        *saved = log.pushed();
    }

    /// Runs one tick with at most `budget` deliberation steps.
    pub fn tick(&mut self, budget: u32) -> TickReport {
        let mut report = TickReport { tick: self.tick, steps: 0 };
        self.observations.clear();
        self.deliver();
        for r in 0..self.slots.len() as u8 {
            let (mut cx, slot) = self.context(r);
            if let Some(slot) = slot.filter(|s| !s.failed) {
                slot.reactor.handle_tick_start(&mut cx);
            }
            self.route();
        }
        self.deliver();
        self.synchronize();
        while report.steps < budget {
            let next = (0..self.slots.len() as u8)
                .filter(|&r| self.slots.get(usize::from(r)).is_some_and(|s| !s.failed && s.reactor.has_work()))
                .min_by_key(|&r| self.slots.get(usize::from(r)).map_or(u32::MAX, |s| s.exec_latency));
            let Some(r) = next else { break };
            let (mut cx, slot) = self.context(r);
            if let Some(slot) = slot {
                slot.reactor.resume(&mut cx);
            }
            self.route();
            report.steps += 1;
        }
        self.tick = self.tick.saturating_add(1);
        if self.log.pushed() != self.saved {
            self.save();
        }
        report
    }

    /// Step 3 of the tick: each reactor, owners first, hears this tick's observations on its external
    /// timelines, then synchronises.
    fn synchronize(&mut self) {
        let order = self.order.clone();
        for r in order {
            if self.slots.get(usize::from(r)).is_none_or(|s| s.failed) {
                continue;
            }
            // Told in place, not collected: a list of observations is 2.6 KiB to copy, per reactor and tick.
            let Some(slot) = self.slots.get_mut(usize::from(r)) else { continue };
            if self.announce {
                // The first tick: what every external timeline holds, whoever observed it when (the
                // owners' first observations were made at init, or before a reset).
                let held = self.subscriptions.iter().filter(|&&(s, _)| s == r);
                for (t, v) in held.filter_map(|&(_, t)| self.timelines.value(t).map(|v| (t, v))).take(MAX_MESSAGES) {
                    slot.reactor.notify(t, v);
                }
            } else {
                for (t, v) in self.observations.iter().filter(|(t, _)| self.subscriptions.contains(&(r, *t))) {
                    slot.reactor.notify(*t, v);
                }
            }
            let (mut cx, slot) = self.context(r);
            let Some(slot) = slot else { continue };
            if slot.reactor.synchronize(&mut cx).is_err() {
                slot.failed = true;
                self.isolate(r);
            }
            self.route();
        }
        self.announce = false;
    }

    /// Marks reactor `r`'s timelines `Failed`, telling its subscribers.
    fn isolate(&mut self, r: u8) {
        self.log.push(self.tick, Event::ReactorFailed { reactor: r });
        let failed = Value::new(Value::FAILED, &[]).unwrap_or_default();
        for (i, t) in self.timelines.0.iter_mut().enumerate() {
            if t.owner == Some(r) && t.value != failed {
                t.value = failed;
                let timeline = TimelineId(i as u8);
                let _ = self.observations.push((timeline, failed));
                self.log.push(self.tick, Event::Observed { timeline, value: failed });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::vec::Vec as StdVec;

    /// A reactor owning one timeline (posting `Count(n)` on it each tick), maybe subscribing to another,
    /// recording what it hears and the goals it gets.
    struct Toy {
        own: &'static str,
        sub: Option<&'static str>,
        look_ahead: u32,
        fail_at: Option<Tick>,
        heard: StdVec<(Tick, Value)>,
        goals: StdVec<(Tick, Value)>,
        tick: Tick,
        timeline: TimelineId,
        /// Posts this value on the timeline it subscribes to, at tick 0.
        post: Option<&'static str>,
        /// Reports `Achieved` for the goals it accepted, at tick 2.
        achieve: StdVec<GoalId>,
        feedback: StdVec<(Tick, GoalId, Feedback)>,
    }

    fn toy(own: &'static str, sub: Option<&'static str>) -> Toy {
        Toy {
            own,
            sub,
            look_ahead: 5,
            fail_at: None,
            heard: StdVec::new(),
            goals: StdVec::new(),
            tick: 0,
            timeline: TimelineId(0),
            post: None,
            achieve: StdVec::new(),
            feedback: StdVec::new(),
        }
    }

    impl Reactor for Toy {
        fn look_ahead(&self) -> u32 {
            self.look_ahead
        }
        fn handle_init(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
            self.timeline = cx.own(self.own)?;
            if let Some(s) = self.sub {
                cx.subscribe(s)?;
            }
            Ok(())
        }
        fn handle_tick_start(&mut self, cx: &mut Context<'_>) {
            self.tick = cx.tick;
            if let (0, Some(v), Some(s)) = (cx.tick, self.post, self.sub.and_then(|s| cx.timelines().find(s))) {
                cx.post_goal(Goal::new(s, Value::new(v, &[]).unwrap(), 10)).unwrap();
            }
            if cx.tick == 2 {
                for g in self.achieve.drain(..) {
                    cx.feedback(g, Feedback::Achieved);
                }
            }
        }
        fn handle_feedback(&mut self, cx: &mut Context<'_>, goal: GoalId, feedback: Feedback) {
            self.feedback.push((cx.tick, goal, feedback));
        }
        fn notify(&mut self, _t: TimelineId, value: &Value) {
            self.heard.push((self.tick, *value));
        }
        fn synchronize(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
            if self.fail_at == Some(cx.tick) {
                return Err(ReactorError::Platform);
            }
            let n = std::format!("n{}", cx.tick);
            cx.observe(self.timeline, Value::new("Count", &[&n])?)?;
            Ok(())
        }
        fn handle_request(&mut self, cx: &mut Context<'_>, goal: &Goal) -> Result<(), ReactorError> {
            if goal.value.state.is("Bad") {
                return Err(ReactorError::BadValue);
            }
            self.goals.push((cx.tick, goal.value));
            self.achieve.push(goal.id);
            Ok(())
        }
    }

    fn feedback(agent: &Agent<'_>, goal: GoalId) -> StdVec<(Tick, Feedback)> {
        agent
            .log
            .iter()
            .filter_map(|e| match e.event {
                Event::GoalFeedback { goal: g, feedback } if g == goal => Some((e.tick, feedback)),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn owners_synchronise_before_subscribers_whatever_the_order_they_were_added_in() {
        let (mut sub, mut owner) = (toy("B", Some("A")), toy("A", None));
        let mut agent = Agent::new(Duration(1_000_000));
        agent.add(&mut sub).unwrap();
        agent.add(&mut owner).unwrap();
        agent.init().unwrap();
        agent.tick(0);
        agent.tick(0);
        drop(agent);
        // The subscriber hears the owner's observation in the tick it was made.
        let heard: StdVec<std::string::String> = sub.heard.iter().map(|(t, v)| std::format!("{t}:{v}")).collect();
        assert_eq!(heard, ["0:Count(n0)", "1:Count(n1)"]);
    }

    #[test]
    fn goals_wait_for_their_owners_dispatch_window_and_always_get_feedback() {
        let mut owner = toy("A", None);
        owner.look_ahead = 3;
        let mut agent = Agent::new(Duration(1_000_000));
        agent.add(&mut owner).unwrap();
        agent.init().unwrap();
        let a = agent.timelines().find("A").unwrap();
        let at = |s: i64| Time(s * 1_000_000);
        let mut later = Goal::new(a, Value::new("Go", &[]).unwrap(), 10);
        later.start = (at(10), at(20));
        let later = agent.post_goal(later).unwrap();
        let bad = agent.post_goal(Goal::new(a, Value::new("Bad", &[]).unwrap(), 10)).unwrap();
        let mut past = Goal::new(a, Value::new("Go", &[]).unwrap(), 10);
        past.end = (at(0), at(0));
        agent.tick(0);
        let past = agent.post_goal(past).unwrap();
        for _ in 0..12 {
            agent.tick(0);
        }
        // A start at 10 s falls in [now, now + 3 s] from tick 7 on.
        assert_eq!(feedback(&agent, later), [(7, Feedback::Accepted)]);
        assert_eq!(feedback(&agent, bad), [(0, Feedback::Rejected)]);
        assert_eq!(feedback(&agent, past), [(1, Feedback::Dropped)]);
        let nobody = Goal::new(TimelineId(9), Value::default(), 10);
        assert_eq!(agent.post_goal(nobody), Err(AgentError::UnknownTimeline));
        drop(agent);
        assert_eq!(owner.goals.len(), 1);
    }

    #[test]
    fn a_reactor_that_fails_to_synchronise_is_isolated_and_its_timelines_fail() {
        let (mut owner, mut sub) = (toy("A", None), toy("B", Some("A")));
        owner.fail_at = Some(2);
        let mut agent = Agent::new(Duration(1_000_000));
        agent.add(&mut owner).unwrap();
        agent.add(&mut sub).unwrap();
        agent.init().unwrap();
        for _ in 0..4 {
            agent.tick(0);
        }
        assert!(agent.is_failed(0) && !agent.is_failed(1));
        let a = agent.timelines().find("A").unwrap();
        assert!(agent.timelines().value(a).unwrap().is_failed());
        assert_eq!(agent.log.iter().filter(|e| e.event == Event::ReactorFailed { reactor: 0 }).count(), 1);
        // Goals to a failed owner are refused.
        let g = agent.post_goal(Goal::new(a, Value::new("Go", &[]).unwrap(), 10)).unwrap();
        agent.tick(0);
        assert_eq!(feedback(&agent, g), [(4, Feedback::Rejected)]);
        drop(agent);
        let heard: StdVec<std::string::String> = sub.heard.iter().map(|(t, v)| std::format!("{t}:{v}")).collect();
        assert_eq!(heard, ["0:Count(n0)", "1:Count(n1)", "2:Failed"]);
    }

    #[test]
    fn the_poster_of_a_goal_hears_its_feedback() {
        let (mut owner, mut good, mut bad) = (toy("A", None), toy("B", Some("A")), toy("C", Some("A")));
        good.post = Some("Go");
        bad.post = Some("Bad");
        let mut agent = Agent::new(Duration(1_000_000));
        agent.add(&mut owner).unwrap();
        agent.add(&mut good).unwrap();
        agent.add(&mut bad).unwrap();
        agent.init().unwrap();
        for _ in 0..4 {
            agent.tick(0);
        }
        drop(agent);
        let heard = |t: &Toy| t.feedback.iter().map(|(tick, _, f)| (*tick, *f)).collect::<StdVec<_>>();
        assert_eq!(heard(&good), [(0, Feedback::Accepted), (2, Feedback::Achieved)]);
        assert_eq!(heard(&bad), [(0, Feedback::Rejected)]);
    }

    #[test]
    fn two_owners_or_a_cycle_are_refused_at_init() {
        let (mut a, mut b) = (toy("A", None), toy("A", None));
        let mut agent = Agent::new(Duration(1_000_000));
        agent.add(&mut a).unwrap();
        agent.add(&mut b).unwrap();
        assert_eq!(agent.init(), Err(AgentError::AlreadyOwned(TimelineId(0))));
        let (mut a, mut b) = (toy("A", Some("B")), toy("B", Some("A")));
        let mut agent = Agent::new(Duration(1_000_000));
        agent.add(&mut a).unwrap();
        agent.add(&mut b).unwrap();
        assert_eq!(agent.init(), Err(AgentError::Cycle));
    }
}
