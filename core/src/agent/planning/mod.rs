//! The Planning Reactor (paper section 4): a goal book, online problem generation from the real state,
//! the planner run in slices across ticks, plan -> STN -> tokens dispatched to the executive reactors in
//! their windows, synchronisation with their observations every tick, and re-planning from the real
//! state when an observation is unexpected, a bound passes, an action fails, or the goals change.
//!
//! The real state is the [`World`]: the expected state (the initial problem plus the effects of every
//! step as it is observed to start and end) updated with the observations, through the domain's
//! [`Model`]. Re-planning waits until no step is running (an action under way cannot be undone), then
//! writes a new problem with the goals still pending.

mod book;
mod deliberation;
mod monitor;
mod refine;

pub use book::{BookGoal, GoalBook};
use monitor::StepExec;

use super::checkpoint::{Cold, Reader, SaveError, Writer};
use super::log::{Event, Feedback, Replan};
use super::model::Model;
use super::world::{Refined, Sym, World};
use super::{AgentError, Context, Goal, GoalId, Reactor, ReactorError, Tick, TimelineId};
use crate::dispatch::Dispatcher;
use crate::flex::{FlexScratch, FlexiblePlan};
use crate::limits::{Limit, MAX_MESSAGES, MAX_OBJECTS, MAX_PLAN_STEPS, MAX_PROBLEM_TEXT};
use crate::pddl::ast::ObjectId;
use crate::pddl::{Domain, Problem};
use crate::plan::Plan;
use crate::plan::search::{Planner, Solution};
use crate::plan::validate::Validator;
use crate::port::ExternalFunctions;
use crate::stn::Stn;
use crate::task::{AT_START, Task};
use crate::time::{Duration, Time};
use crate::timeline::Mapping;
use crate::value::Value;
use heapless::{String, Vec};

/// The penalty of a soft goal the plan leaves out, per point of priority, on top of `max_time` (paper
/// section 4.3: `penalty(g) = max_time + 50 * p`, `max_time` the planning horizon: [`Config::horizon`]).
pub const PENALTY_PER_PRIORITY: i64 = 50;

/// How the reactor deliberates and how much slack its plans get.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Config {
    /// Ticks it keeps improving a plan before dispatching the best one (T-REX latency).
    pub latency: u32,
    /// Ticks ahead it accepts goals for.
    pub look_ahead: u32,
    /// Planner expansions per deliberation step.
    pub slice: u32,
    /// How far ahead a plan may reach when a pending goal has no deadline: no plan ends later, so this
    /// `max_time` of the penalties `max_time + PENALTY_PER_PRIORITY * priority` keeps each larger than
    /// any plan's makespan (paper section 4.3). With a deadline on every pending goal, the latest one
    /// is both.
    pub horizon: Duration,
    /// How far past the makespan the windows of a plan without deadlines reach.
    pub slack: Duration,
    /// Goals planned in detail at once, at most [`crate::limits::MAX_BATCH_GOALS`] (the default); the
    /// others wait in the book, the most urgent planned first.
    pub batch: usize,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            latency: 2,
            look_ahead: 1_000_000,
            slice: 64,
            // Two hours: twenty drives across a 20x20 grid, with their pictures and transmissions.
            horizon: Duration::from_millis(7_200_000),
            slack: Duration::from_millis(60_000),
            batch: crate::limits::MAX_BATCH_GOALS,
        }
    }
}

/// Deliberations in a row that may pass their latency without a plan before the reactor gives up
/// ([`Phase::Overrun`]): a planner that cannot keep up is a reason to hand control back to ground.
pub const MAX_OVERRUNS: u8 = 3;

/// What the reactor is doing.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub enum Phase {
    /// No goal to plan for now: none, or only soft goals the last plan (of no step) left out, tried
    /// again at the next re-plan.
    #[default]
    Idle,
    /// Will plan as soon as no step is running.
    Waiting,
    Deliberating,
    Executing,
    /// The hard goals cannot be planned: nothing is dispatched.
    NoPlan,
    /// [`MAX_OVERRUNS`] deliberations in a row found no plan within their latency: the reactor stops
    /// planning (its goals kept, not failed) and the autonomy is lowered, as for `NoPlan`.
    Overrun,
    /// The autonomy level is below E4: ground commands, the reactor only keeps its world and goals.
    Suspended,
}

impl Phase {
    fn state(self) -> &'static str {
        match self {
            Phase::Idle => "Idle",
            Phase::Waiting | Phase::Deliberating => "Planning",
            Phase::Executing => "Executing",
            Phase::NoPlan => "NoPlan",
            Phase::Overrun => "Overrun",
            Phase::Suspended => "Suspended",
        }
    }
}

/// The reactor's large working memory, caller-owned (a `static`, a buffer, a zeroed heap block).
#[derive(Debug, Default)]
pub struct PlanningMemory {
    pub world: World,
    pub book: GoalBook,
    /// The last problem written, and the world's symbol of each of its objects.
    pub text: String<MAX_PROBLEM_TEXT>,
    objects: Vec<Sym, MAX_OBJECTS>,
    /// Its parse without the names (which borrow the text), what the validator checks the plan against:
    /// one problem, in a `Vec` because zeroed memory holds none ([`PlanningReactor::new`] puts it there).
    parsed: Vec<Problem<'static>, 1>,
    pub task: Task,
    planner: Planner,
    pub solution: Solution,
    pub plan: Plan,
    pub stn: Stn,
    scratch: FlexScratch,
    pub flexible: FlexiblePlan,
    dispatcher: Dispatcher,
    steps: Vec<StepExec, MAX_PLAN_STEPS>,
    heard: Vec<(TimelineId, Value), MAX_MESSAGES>,
    /// Exact values of estimated externals the plans' refinements asked for.
    refined: Refined,
}

// SAFETY: every field is Zeroable or a heapless container of integers, `Value`s and `Option`s with a tag.
unsafe impl crate::Zeroable for PlanningMemory {}

/// A token of an adopted plan as ground sees it: the step's number in the plan, the timeline that shows
/// it and its value, and its flexible windows in agent time.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct PlanToken {
    pub step: u16,
    pub timeline: TimelineId,
    pub value: Value,
    /// Earliest and latest start.
    pub start: (Time, Time),
    /// Earliest and latest end.
    pub end: (Time, Time),
}

/// Told of every plan the reactor adopts (to downlink it, draw it, log it), with the reactor's memory
/// to read it from: [`PlanningMemory::plan`], [`PlanningMemory::window`], [`PlanningMemory::token`].
pub trait PlanObserver {
    /// A plan is in force from `origin` (agent time of its time 0).
    fn plan_adopted(&mut self, origin: Time, domain: &Domain<'_>, mem: &PlanningMemory);
}

impl PlanningMemory {
    /// The name of an object of the current problem.
    pub fn object_name(&self, o: ObjectId) -> &str {
        self.objects.get(usize::from(o.0)).map_or("?", |&s| self.world.name(s))
    }

    /// Step `i`'s windows in the current plan (plan time).
    pub fn window(&self, i: usize) -> Option<crate::flex::StepWindow> {
        self.flexible.window(&self.stn, i).ok()
    }

    /// Step `i`'s timeline and value (`None`: a step no timeline shows).
    pub fn token(&self, i: usize) -> Option<(TimelineId, Value)> {
        self.steps.get(i).and_then(|s| s.timeline.map(|t| (t, s.value)))
    }

    /// The tokens of the plan in memory, adopted with its time 0 at `origin` (agent time), in step order
    /// (a step no timeline shows has none).
    pub fn tokens(&self, origin: Time) -> impl Iterator<Item = PlanToken> + '_ {
        let at = move |t: Time| origin.plus(Duration(t.0));
        (0..self.steps.len()).filter_map(move |i| {
            let ((timeline, value), w) = (self.token(i)?, self.window(i)?);
            // At most MAX_PLAN_STEPS steps: the number fits.
            let step = u16::try_from(i).ok()?;
            Some(PlanToken {
                step,
                timeline,
                value,
                start: (at(w.start.0), at(w.start.1)),
                end: (at(w.end.0), at(w.end.1)),
            })
        })
    }
}

/// The Planning Reactor.
pub struct PlanningReactor<'a> {
    domain: &'a Domain<'a>,
    mapping: &'a Mapping<'a>,
    model: &'a Model<'a>,
    functions: &'a mut dyn ExternalFunctions,
    pub mem: &'a mut PlanningMemory,
    /// When set, every plan is checked by the validator (which shares no code with search) before it runs.
    validator: Option<&'a mut Validator>,
    observer: Option<&'a mut dyn PlanObserver>,
    config: Config,
    mission: TimelineId,
    /// The Commanding reactor's level; dispatching only at E4 (or with no such timeline).
    autonomy: TimelineId,
    phase: Phase,
    /// Plan time 0.
    origin: Time,
    /// When the current deliberation began.
    since: Tick,
    warned: bool,
    /// Deliberations in a row that passed their latency without a plan.
    overruns: u8,
    /// What the tick start found for synchronisation to act on (it cannot fail or re-plan itself): a
    /// step of the reactor's own started outside its window, a capacity its effects ran out of.
    replan_at_sync: Option<Replan>,
    failed_at_start: Option<Limit>,
}

impl<'a> PlanningReactor<'a> {
    /// A reactor whose world starts as `initial` (its goals are ignored: goals arrive as tokens).
    ///
    /// # Errors
    /// A world capacity.
    pub fn new(
        domain: &'a Domain<'a>,
        mapping: &'a Mapping<'a>,
        model: &'a Model<'a>,
        functions: &'a mut dyn ExternalFunctions,
        mem: &'a mut PlanningMemory,
        initial: &Problem<'_>,
        config: Config,
    ) -> Result<Self, Limit> {
        mem.world.load(domain, initial)?;
        if mem.parsed.is_empty() {
            // Here, at start, where the stack has room for the 8 KiB on its way.
            let _ = mem.parsed.push(Problem::new());
        }
        mem.book.clear();
        mem.steps.clear();
        mem.heard.clear();
        let (mission, phase, origin) = (TimelineId(0), Phase::Idle, Time::ZERO);
        Ok(PlanningReactor {
            domain,
            mapping,
            model,
            functions,
            mem,
            validator: None,
            observer: None,
            config,
            mission,
            autonomy: TimelineId(u8::MAX),
            phase,
            origin,
            since: 0,
            warned: false,
            overruns: 0,
            replan_at_sync: None,
            failed_at_start: None,
        })
    }

    /// Checks every plan with `validator` before running it; a plan it refuses is logged
    /// ([`Event::PlanInvalid`]) and treated as no plan.
    pub fn with_validator(mut self, validator: &'a mut Validator) -> Self {
        self.validator = Some(validator);
        self
    }

    /// Tells `observer` of every plan adopted.
    pub fn with_observer(mut self, observer: &'a mut dyn PlanObserver) -> Self {
        self.observer = Some(observer);
        self
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Plan time 0 of the plan in force, in agent time.
    pub fn origin(&self) -> Time {
        self.origin
    }
}

impl Reactor for PlanningReactor<'_> {
    fn latency(&self) -> u32 {
        self.config.latency
    }

    fn look_ahead(&self) -> u32 {
        self.config.look_ahead
    }

    fn handle_init(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
        let mut first = None;
        for g in &self.model.goals {
            let id = cx.own(g.timeline)?;
            first.get_or_insert(id);
        }
        self.mission = first.ok_or(ReactorError::BadValue)?;
        self.autonomy = cx.subscribe(super::commanding::AUTONOMY)?;
        for e in &self.mapping.entries {
            cx.subscribe(e.timeline)?;
        }
        for o in &self.model.observe {
            cx.subscribe(o.timeline)?;
        }
        cx.observe(self.mission, Value::new(self.phase.state(), &[])?)?;
        Ok(())
    }

    fn handle_tick_start(&mut self, cx: &mut Context<'_>) {
        self.refine(cx);
        self.dispatch(cx);
    }

    fn notify(&mut self, timeline: TimelineId, value: &Value) {
        // Full means more observations in one tick than the agent can carry, which it refuses first.
        let _ = self.mem.heard.push((timeline, *value));
    }

    fn synchronize(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
        // A capacity that runs out here loses track of the world: the agent isolates the reactor, and
        // ground is told which capacity.
        let result = self.sync(cx);
        if let Err(ReactorError::LimitReached(limit) | ReactorError::Agent(AgentError::LimitReached(limit))) = result {
            cx.event(Event::CapacityExceeded { limit });
        }
        result
    }

    fn has_work(&self) -> bool {
        self.phase == Phase::Deliberating
    }

    fn resume(&mut self, cx: &mut Context<'_>) {
        self.search(cx);
    }

    fn handle_request(&mut self, cx: &mut Context<'_>, goal: &Goal) -> Result<(), ReactorError> {
        self.admit(cx, goal)
    }

    fn handle_feedback(&mut self, cx: &mut Context<'_>, goal: GoalId, feedback: Feedback) {
        self.step_feedback(cx, goal, feedback);
    }

    fn handle_recall(&mut self, cx: &mut Context<'_>, goal: GoalId) {
        self.recall(cx, goal);
    }

    fn find_goal(&self, timeline: &str, value: &Value) -> Option<GoalId> {
        self.find(timeline, value)
    }

    fn plan_tokens(&self, visit: &mut dyn FnMut(&PlanToken)) {
        // Only a plan in force: one dropped in the same tick may be half overwritten by the next search.
        if self.phase == Phase::Executing {
            self.mem.tokens(self.origin).for_each(|t| visit(&t));
        }
    }

    fn save(&self, out: &mut Writer<'_>) -> Result<(), SaveError> {
        out.put(&(self.phase == Phase::Suspended))?;
        out.put(&self.mem.book)?;
        let running = (0..self.mem.steps.len()).filter(|&i| self.is_running(i));
        if running.clone().next().is_none() {
            return out.put(&self.mem.world);
        }
        // A step a reset interrupts has not happened: the world is kept without its start effects, as
        // for a step that failed (a copy: the plan in force goes on from the real world).
        let mut world = self.mem.world.clone();
        let mut undone = monitor::Changes::default();
        for i in running {
            undone.0.clear();
            self.changes(i, AT_START, true, &mut undone).map_err(|_| SaveError::Encode)?;
            for &(g, v) in &undone.0 {
                world.set(g, v).map_err(|_| SaveError::Encode)?;
            }
        }
        out.put(&world)
    }

    fn restore(&mut self, cx: &mut Context<'_>, input: &mut Reader<'_>) -> Result<(), Cold> {
        let suspended: bool = input.take()?;
        let book: GoalBook = input.take()?;
        let world: World = input.take()?;
        if !input.commit() {
            return Ok(());
        }
        let pending = book.iter().any(|g| !g.failed);
        (self.mem.book, self.mem.world) = (book, world);
        self.mem.steps.clear();
        self.mem.heard.clear();
        // Plans again from what the executives report in the first tick.
        self.phase = match (suspended, pending) {
            (true, _) => Phase::Suspended,
            (false, true) => Phase::Waiting,
            (false, false) => Phase::Idle,
        };
        let phase = Value::new(self.phase.state(), &[]).map_err(|_| Cold::Undecodable)?;
        cx.observe(self.mission, phase).map_err(|_| Cold::Undecodable)
    }
}
