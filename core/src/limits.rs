//! Every capacity of the core, in one place.
//!
//! The default profile is the flight profile: the whole on-board controller (the rows of
//! `memory-budget.md` marked `static` or `stack`) fits the 256 KiB of RAM of the bare-metal images
//! (`ports/cortex-m4`, `ports/leon3`) with its painted stack high-water mark, the plan validator included.
//! It is sized for what the Planning Reactor generates on board (only the relevant objects, paper section
//! 4.2), with the largest case being **four goals pending at once at distinct places**
//! (`domains/rover/online-g4.pddl`: 218 facts, 240 ground actions, 1564 ground arguments, 1644
//! literals, a 16-step plan of 33 time points, a 3.3 KB problem text); the seed mission (two goals) grounds
//! to 48 facts and 48 actions, a fifth of that. From that case:
//!
//! - grounding: 256 facts and 256 ground actions (4 goals: 218 and 240), 2048 ground arguments and
//!   literals (1564, 1644), 256 numeric conditions and effects (IPC rovers-time 5 to 7 need more than
//!   128), 128 linear expressions, 32 state variables;
//! - problem: 64 objects (`MAX_WORLD_OBJECTS`: a generated problem has no more than the world), 192
//!   initial facts and 128 initial values (4 goals: 34 and 63; IPC rovers 7: 96 facts), 1024 terms;
//!   domain: 128 parameters, conditions, effects and expression nodes, 512 terms (the rover domain uses
//!   38, 14, 16, 7 and 52);
//! - search: 256 nodes and 1024 open-list entries. The seed search (53 expanded, 296 generated) is
//!   exhausted well within them and finds what the large profile finds; for four goals the open list
//!   fills after 120 expansions and the best plan so far stands (`Outcome::LimitReached`: the same metric
//!   the large profile reaches there);
//! - plan and network: 24 plan steps and 40 time points (19 durative steps; 4 goals: 16 steps, 33
//!   points), whose 8 N^2 distance matrix is 12.8 KiB; validator: 256 atoms and 128 fluents;
//! - agent: a 32-entry log (the busiest tick of the seed mission logs 12), models of 16 rules and 32
//!   atoms, a 6 KiB problem text.
//!
//! What no longer fits: the GOTCHA missions of five goals at once (`p01-g5`: 381 facts, 420 actions,
//! `MAX_FACTS`), the IPC-2002 rovers instances 8 to 10 (`MAX_GROUND_ACTIONS`; 1 to 7 fit), the
//! standalone `p00-seed` grid. The `large` feature is the ground profile: every benchmark file, including
//! the standalone `p00-seed` files that list a fully connected 49-waypoint grid (7074 initial facts and
//! values); the hosted tools and the benchmark use it. Running out of any capacity is a [`Limit`] in a
//! typed error, never a crash.

use core::fmt;

#[cfg(not(feature = "large"))]
mod profile {
    pub const TYPES: usize = 32;
    pub const OBJECTS: usize = 64;
    pub const PREDICATES: usize = 64;
    pub const FUNCTIONS: usize = 32;
    pub const ACTIONS: usize = 32;
    pub const DOMAIN_PARAMS: usize = 128;
    pub const DOMAIN_TERMS: usize = 512;
    pub const CONDITIONS: usize = 128;
    pub const EFFECTS: usize = 128;
    pub const DOMAIN_EXPRS: usize = 128;
    pub const INIT_FACTS: usize = 192;
    pub const INIT_VALUES: usize = 128;
    pub const TIMED_LITERALS: usize = 32;
    pub const GOALS: usize = 32;
    pub const PREFERENCES: usize = 16;
    pub const PROBLEM_TERMS: usize = 1024;
    pub const PROBLEM_EXPRS: usize = 64;
    pub const FACTS: usize = 256;
    pub const VARS: usize = 32;
    pub const GROUND_ARGS: usize = 2048;
    pub const GROUND_ACTIONS: usize = 256;
    pub const TASK_LITS: usize = 2048;
    pub const NUM_CONDITIONS: usize = 256;
    pub const NUM_EFFECTS: usize = 256;
    pub const LINEARS: usize = 128;
    pub const LINEAR_TERMS: usize = 256;
    pub const PLAN_STEPS: usize = 24;
    pub const NODES: usize = 256;
    pub const OPEN: usize = 1024;
    pub const STATE_ATOMS: usize = 256;
    pub const STATE_FLUENTS: usize = 128;
    pub const TIME_POINTS: usize = 40;
    pub const LOG: usize = 32;
    pub const MODEL_RULES: usize = 16;
    pub const MODEL_ATOMS: usize = 32;
    pub const PROBLEM_TEXT: usize = 6144;
}

#[cfg(feature = "large")]
mod profile {
    pub const TYPES: usize = 64;
    pub const OBJECTS: usize = 1024;
    pub const PREDICATES: usize = 128;
    pub const FUNCTIONS: usize = 64;
    pub const ACTIONS: usize = 64;
    pub const DOMAIN_PARAMS: usize = 512;
    pub const DOMAIN_TERMS: usize = 2048;
    pub const CONDITIONS: usize = 512;
    pub const EFFECTS: usize = 512;
    pub const DOMAIN_EXPRS: usize = 512;
    pub const INIT_FACTS: usize = 8192;
    pub const INIT_VALUES: usize = 8192;
    pub const TIMED_LITERALS: usize = 256;
    pub const GOALS: usize = 512;
    pub const PREFERENCES: usize = 128;
    pub const PROBLEM_TERMS: usize = 32768;
    pub const PROBLEM_EXPRS: usize = 256;
    pub const FACTS: usize = 16384;
    pub const VARS: usize = 1024;
    pub const GROUND_ARGS: usize = 65535;
    pub const GROUND_ACTIONS: usize = 32768;
    pub const TASK_LITS: usize = 65535;
    pub const NUM_CONDITIONS: usize = 32768;
    pub const NUM_EFFECTS: usize = 32768;
    pub const LINEARS: usize = 16384;
    pub const LINEAR_TERMS: usize = 32768;
    pub const PLAN_STEPS: usize = 1024;
    pub const NODES: usize = 1 << 20;
    pub const OPEN: usize = 1 << 23;
    pub const STATE_ATOMS: usize = 16384;
    pub const STATE_FLUENTS: usize = 16384;
    pub const TIME_POINTS: usize = 512;
    pub const LOG: usize = 64;
    pub const MODEL_RULES: usize = 32;
    pub const MODEL_ATOMS: usize = 64;
    pub const PROBLEM_TEXT: usize = 8192;
}

/// Declared types, `object` included.
pub const MAX_TYPES: usize = profile::TYPES;
/// Domain constants plus problem objects.
pub const MAX_OBJECTS: usize = profile::OBJECTS;
pub const MAX_PREDICATES: usize = profile::PREDICATES;
pub const MAX_FUNCTIONS: usize = profile::FUNCTIONS;
pub const MAX_ACTIONS: usize = profile::ACTIONS;
/// Typed parameters of all predicates, functions and actions of a domain together.
pub const MAX_DOMAIN_PARAMS: usize = profile::DOMAIN_PARAMS;
/// Arguments of all atoms written in a domain.
pub const MAX_DOMAIN_TERMS: usize = profile::DOMAIN_TERMS;
/// Condition literals of all actions together.
pub const MAX_CONDITIONS: usize = profile::CONDITIONS;
/// Effects of all actions together.
pub const MAX_EFFECTS: usize = profile::EFFECTS;
/// Numeric expression nodes of a domain (durations, comparisons, effect values).
pub const MAX_DOMAIN_EXPRS: usize = profile::DOMAIN_EXPRS;
/// Initial facts of a problem.
pub const MAX_INIT_FACTS: usize = profile::INIT_FACTS;
/// Initial fluent values of a problem.
pub const MAX_INIT_VALUES: usize = profile::INIT_VALUES;
pub const MAX_TIMED_LITERALS: usize = profile::TIMED_LITERALS;
/// Goal literals, hard and preferred.
pub const MAX_GOALS: usize = profile::GOALS;
pub const MAX_PREFERENCES: usize = profile::PREFERENCES;
/// Arguments of all atoms written in a problem.
pub const MAX_PROBLEM_TERMS: usize = profile::PROBLEM_TERMS;
/// Numeric expression nodes of a problem (metric, numeric goals).
pub const MAX_PROBLEM_EXPRS: usize = profile::PROBLEM_EXPRS;

/// Ground facts (non-static atoms) of a task.
pub const MAX_FACTS: usize = profile::FACTS;
/// Numeric state variables (non-static ground fluents) of a task.
pub const MAX_VARS: usize = profile::VARS;
/// Arguments of all ground facts, variables and actions of a task.
pub const MAX_GROUND_ARGS: usize = profile::GROUND_ARGS;
pub const MAX_GROUND_ACTIONS: usize = profile::GROUND_ACTIONS;
/// Fact literals of all ground actions' conditions and effects, goals and preferences.
pub const MAX_TASK_LITS: usize = profile::TASK_LITS;
/// Ground numeric conditions of a task.
pub const MAX_NUM_CONDITIONS: usize = profile::NUM_CONDITIONS;
/// Ground numeric effects of a task.
pub const MAX_NUM_EFFECTS: usize = profile::NUM_EFFECTS;
/// Ground linear expressions (durations, conditions, effect values) of a task.
pub const MAX_LINEARS: usize = profile::LINEARS;
/// `(variable, coefficient)` terms of all linear expressions of a task.
pub const MAX_LINEAR_TERMS: usize = profile::LINEAR_TERMS;

/// Search nodes (each a few dozen bytes: parent, action, placement, hash); also the open list's size.
pub const MAX_NODES: usize = profile::NODES;
/// Open-list entries (a parent node and an action, 16 bytes each).
pub const MAX_OPEN: usize = profile::OPEN;
/// Steps of a plan.
pub const MAX_PLAN_STEPS: usize = profile::PLAN_STEPS;
/// Ground atoms the plan validator tracks: the initial facts and every atom a happening adds.
pub const MAX_STATE_ATOMS: usize = profile::STATE_ATOMS;
/// Ground fluents the plan validator tracks: the initial values and every fluent an effect assigns.
pub const MAX_STATE_FLUENTS: usize = profile::STATE_FLUENTS;

/// Time points of a simple temporal network, its origin included. The network stores an N x N distance
/// matrix of `i64`, so it costs 8 N^2 bytes (32 KiB at 64, 2 MiB at 512) and a closure O(N^3) time.
pub const MAX_TIME_POINTS: usize = profile::TIME_POINTS;
/// Accesses to facts and variables a flexible plan is built from (`crate::flex`): 16 per time point on
/// average (a plan's steps have at most `MAX_TIME_POINTS - 1` points), plus the timed literals.
pub const MAX_PLAN_ACCESSES: usize = 16 * MAX_TIME_POINTS + MAX_TIMED_LITERALS;
/// Lines of a timeline mapping (`crate::timeline`): actions mapped to a timeline and state.
pub const MAX_TIMELINE_ENTRIES: usize = MAX_ACTIONS;

/// Parameters of one predicate, function or action (and so arguments of one atom).
pub const MAX_ARITY: usize = 8;
/// Nesting of parentheses inside one condition, effect or expression; bounds the parser's recursion.
pub const MAX_DEPTH: usize = 24;

/// Timelines of an agent, internal and external together.
pub const MAX_TIMELINES: usize = 16;
/// Reactors of an agent.
pub const MAX_REACTORS: usize = 8;
/// Subscriptions of all reactors to external timelines.
pub const MAX_SUBSCRIPTIONS: usize = 32;
/// Goals, observations and recalls in flight between reactors within one tick.
pub const MAX_MESSAGES: usize = 32;
/// Bytes of a name on a timeline (a state or an object): `TakingPicture`, `w4-5`.
pub const MAX_NAME: usize = 15;
/// Arguments of a timeline value: `Communicating(f1, w4-5, h35-45)`.
pub const MAX_VALUE_ARGS: usize = 4;
/// Entries of the agent's transaction log, a ring the host drains every tick.
pub const MAX_LOG: usize = profile::LOG;
/// Goals the Planning Reactor keeps at once, pending and in the plan.
pub const MAX_BOOK_GOALS: usize = 16;
/// Objects the Planning Reactor's world knows (every waypoint, heading and file it has seen).
pub const MAX_WORLD_OBJECTS: usize = 64;
/// Facts of the Planning Reactor's world (the real state).
pub const MAX_WORLD_FACTS: usize = 128;
/// Numeric values of the Planning Reactor's world.
pub const MAX_WORLD_VALUES: usize = 64;
/// Timed facts of the world (communication windows), at absolute times.
pub const MAX_WORLD_TIMED: usize = 16;
/// Lines of a domain's Planning Reactor model (`crate::agent::model`).
pub const MAX_MODEL_RULES: usize = profile::MODEL_RULES;
/// Atoms of all rules of a model together.
pub const MAX_MODEL_ATOMS: usize = profile::MODEL_ATOMS;
/// Bytes of an uplinked telecommand file waiting for the next tick.
pub const MAX_TC_FILE: usize = 4096;
/// Telecommands waiting to run: E1 sequences, the E2 schedule, armed E3 procedures.
pub const MAX_PROGRAM: usize = 32;
/// Bytes of a generated PDDL problem (the seed mission's is about 2 KB).
pub const MAX_PROBLEM_TEXT: usize = profile::PROBLEM_TEXT;
/// Telecommands of one telecommand file (`crate::tc`): each command, time-tagged command, command of an
/// event procedure, goal or level line takes one.
pub const MAX_TELECOMMANDS: usize = 32;
/// Cells along each side of the simulated rover's grid map (`crate::sim`): one row is a `u32` bitset.
pub const MAX_MAP_SIDE: usize = 32;
/// Communication visibility windows of the simulated rover (two timed facts each in the world).
pub const MAX_SIM_WINDOWS: usize = 8;
/// Faults injected into the simulated rover at once.
pub const MAX_SIM_FAULTS: usize = 8;
/// What the simulated rover did (commands, pictures, files sent) kept until the host drains it: a
/// tick records at most a command and a stop per device, a picture and a file sent.
pub const MAX_SIM_RECORDS: usize = 16;

/// A capacity that can run out, named in errors.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[non_exhaustive]
pub enum Limit {
    Types,
    Objects,
    Predicates,
    Functions,
    Actions,
    DomainParams,
    DomainTerms,
    Conditions,
    Effects,
    DomainExprs,
    InitFacts,
    InitValues,
    TimedLiterals,
    Goals,
    Preferences,
    ProblemTerms,
    ProblemExprs,
    Facts,
    Vars,
    GroundArgs,
    GroundActions,
    TaskLits,
    NumConditions,
    NumEffects,
    Linears,
    LinearTerms,
    PlanSteps,
    StateAtoms,
    StateFluents,
    TimePoints,
    PlanAccesses,
    TimelineEntries,
    Nodes,
    Open,
    Arity,
    Depth,
    Timelines,
    Reactors,
    Subscriptions,
    Messages,
    Name,
    ValueArgs,
    BookGoals,
    WorldObjects,
    WorldFacts,
    WorldValues,
    WorldTimed,
    ModelRules,
    ModelAtoms,
    ProblemText,
    TcFile,
    Program,
    Telecommands,
    MapSide,
    SimWindows,
    SimFaults,
}

impl Limit {
    /// The constant's name in this module.
    pub const fn name(self) -> &'static str {
        match self {
            Limit::Types => "MAX_TYPES",
            Limit::Objects => "MAX_OBJECTS",
            Limit::Predicates => "MAX_PREDICATES",
            Limit::Functions => "MAX_FUNCTIONS",
            Limit::Actions => "MAX_ACTIONS",
            Limit::DomainParams => "MAX_DOMAIN_PARAMS",
            Limit::DomainTerms => "MAX_DOMAIN_TERMS",
            Limit::Conditions => "MAX_CONDITIONS",
            Limit::Effects => "MAX_EFFECTS",
            Limit::DomainExprs => "MAX_DOMAIN_EXPRS",
            Limit::InitFacts => "MAX_INIT_FACTS",
            Limit::InitValues => "MAX_INIT_VALUES",
            Limit::TimedLiterals => "MAX_TIMED_LITERALS",
            Limit::Goals => "MAX_GOALS",
            Limit::Preferences => "MAX_PREFERENCES",
            Limit::ProblemTerms => "MAX_PROBLEM_TERMS",
            Limit::ProblemExprs => "MAX_PROBLEM_EXPRS",
            Limit::Facts => "MAX_FACTS",
            Limit::Vars => "MAX_VARS",
            Limit::GroundArgs => "MAX_GROUND_ARGS",
            Limit::GroundActions => "MAX_GROUND_ACTIONS",
            Limit::TaskLits => "MAX_TASK_LITS",
            Limit::NumConditions => "MAX_NUM_CONDITIONS",
            Limit::NumEffects => "MAX_NUM_EFFECTS",
            Limit::Linears => "MAX_LINEARS",
            Limit::LinearTerms => "MAX_LINEAR_TERMS",
            Limit::PlanSteps => "MAX_PLAN_STEPS",
            Limit::StateAtoms => "MAX_STATE_ATOMS",
            Limit::StateFluents => "MAX_STATE_FLUENTS",
            Limit::TimePoints => "MAX_TIME_POINTS",
            Limit::PlanAccesses => "MAX_PLAN_ACCESSES",
            Limit::TimelineEntries => "MAX_TIMELINE_ENTRIES",
            Limit::Nodes => "MAX_NODES",
            Limit::Open => "MAX_OPEN",
            Limit::Arity => "MAX_ARITY",
            Limit::Depth => "MAX_DEPTH",
            Limit::Timelines => "MAX_TIMELINES",
            Limit::Reactors => "MAX_REACTORS",
            Limit::Subscriptions => "MAX_SUBSCRIPTIONS",
            Limit::Messages => "MAX_MESSAGES",
            Limit::Name => "MAX_NAME",
            Limit::ValueArgs => "MAX_VALUE_ARGS",
            Limit::BookGoals => "MAX_BOOK_GOALS",
            Limit::WorldObjects => "MAX_WORLD_OBJECTS",
            Limit::WorldFacts => "MAX_WORLD_FACTS",
            Limit::WorldValues => "MAX_WORLD_VALUES",
            Limit::WorldTimed => "MAX_WORLD_TIMED",
            Limit::ModelRules => "MAX_MODEL_RULES",
            Limit::ModelAtoms => "MAX_MODEL_ATOMS",
            Limit::ProblemText => "MAX_PROBLEM_TEXT",
            Limit::TcFile => "MAX_TC_FILE",
            Limit::Program => "MAX_PROGRAM",
            Limit::Telecommands => "MAX_TELECOMMANDS",
            Limit::MapSide => "MAX_MAP_SIDE",
            Limit::SimWindows => "MAX_SIM_WINDOWS",
            Limit::SimFaults => "MAX_SIM_FAULTS",
        }
    }

    /// The capacity in the profile this build was compiled with.
    pub const fn capacity(self) -> usize {
        match self {
            Limit::Types => MAX_TYPES,
            Limit::Objects => MAX_OBJECTS,
            Limit::Predicates => MAX_PREDICATES,
            Limit::Functions => MAX_FUNCTIONS,
            Limit::Actions => MAX_ACTIONS,
            Limit::DomainParams => MAX_DOMAIN_PARAMS,
            Limit::DomainTerms => MAX_DOMAIN_TERMS,
            Limit::Conditions => MAX_CONDITIONS,
            Limit::Effects => MAX_EFFECTS,
            Limit::DomainExprs => MAX_DOMAIN_EXPRS,
            Limit::InitFacts => MAX_INIT_FACTS,
            Limit::InitValues => MAX_INIT_VALUES,
            Limit::TimedLiterals => MAX_TIMED_LITERALS,
            Limit::Goals => MAX_GOALS,
            Limit::Preferences => MAX_PREFERENCES,
            Limit::ProblemTerms => MAX_PROBLEM_TERMS,
            Limit::ProblemExprs => MAX_PROBLEM_EXPRS,
            Limit::Facts => MAX_FACTS,
            Limit::Vars => MAX_VARS,
            Limit::GroundArgs => MAX_GROUND_ARGS,
            Limit::GroundActions => MAX_GROUND_ACTIONS,
            Limit::TaskLits => MAX_TASK_LITS,
            Limit::NumConditions => MAX_NUM_CONDITIONS,
            Limit::NumEffects => MAX_NUM_EFFECTS,
            Limit::Linears => MAX_LINEARS,
            Limit::LinearTerms => MAX_LINEAR_TERMS,
            Limit::PlanSteps => MAX_PLAN_STEPS,
            Limit::StateAtoms => MAX_STATE_ATOMS,
            Limit::StateFluents => MAX_STATE_FLUENTS,
            Limit::TimePoints => MAX_TIME_POINTS,
            Limit::PlanAccesses => MAX_PLAN_ACCESSES,
            Limit::TimelineEntries => MAX_TIMELINE_ENTRIES,
            Limit::Nodes => MAX_NODES,
            Limit::Open => MAX_OPEN,
            Limit::Arity => MAX_ARITY,
            Limit::Depth => MAX_DEPTH,
            Limit::Timelines => MAX_TIMELINES,
            Limit::Reactors => MAX_REACTORS,
            Limit::Subscriptions => MAX_SUBSCRIPTIONS,
            Limit::Messages => MAX_MESSAGES,
            Limit::Name => MAX_NAME,
            Limit::ValueArgs => MAX_VALUE_ARGS,
            Limit::BookGoals => MAX_BOOK_GOALS,
            Limit::WorldObjects => MAX_WORLD_OBJECTS,
            Limit::WorldFacts => MAX_WORLD_FACTS,
            Limit::WorldValues => MAX_WORLD_VALUES,
            Limit::WorldTimed => MAX_WORLD_TIMED,
            Limit::ModelRules => MAX_MODEL_RULES,
            Limit::ModelAtoms => MAX_MODEL_ATOMS,
            Limit::ProblemText => MAX_PROBLEM_TEXT,
            Limit::TcFile => MAX_TC_FILE,
            Limit::Program => MAX_PROGRAM,
            Limit::Telecommands => MAX_TELECOMMANDS,
            Limit::MapSide => MAX_MAP_SIDE,
            Limit::SimWindows => MAX_SIM_WINDOWS,
            Limit::SimFaults => MAX_SIM_FAULTS,
        }
    }
}

impl fmt::Display for Limit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {}", self.name(), self.capacity())
    }
}

// Ids are u8/u16 in the AST; the profiles must fit them.
const _: () = assert!(MAX_TYPES <= u8::MAX as usize);
const _: () = assert!(MAX_PREDICATES <= u8::MAX as usize);
const _: () = assert!(MAX_FUNCTIONS <= u8::MAX as usize);
const _: () = assert!(MAX_ACTIONS <= u8::MAX as usize);
const _: () = assert!(MAX_PREFERENCES <= u8::MAX as usize);
const _: () = assert!(MAX_OBJECTS < 0x8000);
const _: () = assert!(MAX_DOMAIN_TERMS <= u16::MAX as usize);
const _: () = assert!(MAX_PROBLEM_TERMS <= u16::MAX as usize);
const _: () = assert!(MAX_CONDITIONS <= u16::MAX as usize);
const _: () = assert!(MAX_EFFECTS <= u16::MAX as usize);
const _: () = assert!(MAX_DOMAIN_EXPRS <= u16::MAX as usize);
const _: () = assert!(MAX_PROBLEM_EXPRS <= u16::MAX as usize);
const _: () = assert!(MAX_DOMAIN_PARAMS <= u16::MAX as usize);
const _: () = assert!(MAX_FACTS < 0x8000);
const _: () = assert!(MAX_VARS < u16::MAX as usize);
const _: () = assert!(MAX_GROUND_ACTIONS < u16::MAX as usize);
const _: () = assert!(MAX_GROUND_ARGS <= u16::MAX as usize);
const _: () = assert!(MAX_TASK_LITS <= u16::MAX as usize);
const _: () = assert!(MAX_NUM_CONDITIONS <= u16::MAX as usize);
const _: () = assert!(MAX_NUM_EFFECTS <= u16::MAX as usize);
const _: () = assert!(MAX_LINEARS <= u16::MAX as usize);
const _: () = assert!(MAX_LINEAR_TERMS <= u16::MAX as usize);
const _: () = assert!(MAX_PLAN_STEPS <= u16::MAX as usize);
const _: () = assert!(MAX_STATE_ATOMS < u16::MAX as usize);
const _: () = assert!(MAX_STATE_FLUENTS < u16::MAX as usize);
const _: () = assert!(MAX_TIME_POINTS < u16::MAX as usize);
const _: () = assert!(MAX_MAP_SIDE <= u32::BITS as usize);
