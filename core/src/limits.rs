//! Every capacity of the core, in one place.
//!
//! The default profile is the flight profile: the whole on-board controller (the rows of
//! `memory-budget.md` marked `static` or `stack`) fits the 256 KiB of RAM of the bare-metal images
//! (`ports/cortex-m4`, `ports/leon3`) with its painted stack high-water mark, the plan validator included.
//! It is sized for what the Planning Reactor generates on board (only the relevant objects, paper section
//! 4.2), with the largest case being **four goals pending at once at distinct places**
//! (`domains/rover/online-g4.pddl`: a 16-step plan of 33 time points, a 3.3 KB problem text). Grounding
//! keeps only the instances relevant to the goals (`ground::relevance`), so that case grounds to 26 facts
//! and 48 actions (220 ground arguments, 300 literals; 218 facts and 240 actions before the relevance
//! analysis), five goals at once (`p01-g5`) to 31 and 70, the seed mission to 16 and 16. From that case:
//!
//! - grounding: 256 facts and 256 ground actions, 2048 ground arguments and literals, 256 numeric
//!   conditions and effects (IPC rovers-time 5 to 7 need more than 128), 128 linear expressions, 32
//!   state variables, 64 relevance patterns;
//! - problem: 64 objects (`MAX_WORLD_OBJECTS`: a generated problem has no more than the world), 192
//!   initial facts and 128 initial values (4 goals: 34 and 63; IPC rovers 7: 96 facts), 1024 terms;
//!   domain: 128 parameters, conditions, effects and expression nodes, 512 terms (the rover domain uses
//!   38, 14, 16, 7 and 52);
//! - search: 256 nodes and 1024 open-list entries. The seed search (27 expanded, 61 generated) is
//!   exhausted well within them and finds what the ground profile finds; for four goals the open list
//!   fills after 141 expansions and the best plan so far stands (`Outcome::LimitReached`: metric 243,
//!   where the ground profile's exhausted search reaches 203);
//! - plan and network: 24 plan steps and 40 time points (19 durative steps; 4 goals: 16 steps, 33
//!   points), whose 8 N^2 distance matrix is 12.8 KiB; validator: 256 atoms and 128 fluents;
//! - agent: a 32-entry log (the busiest tick of the seed mission logs 12), models of 16 rules and 32
//!   atoms, a 6 KiB problem text.
//!
//! What no longer fits: the IPC-2002 rovers-time instances 8 to 12 (`MAX_GROUND_ACTIONS`; 1 to 7 fit, and
//! rovers-time-simple 1 to 12), both rovers suites from instance 13 (`MAX_INIT_FACTS`), the
//! standalone `p00-seed` grid. The ground profile ([`Profile::Ground`], package `gotcha-core-ground`) holds every benchmark file, including
//! the standalone `p00-seed` files that list a fully connected 49-waypoint grid (7074 initial facts and
//! values); the hosted tools and the benchmark use it. Running out of any capacity is a [`Limit`] in a
//! typed error, never a crash.

use core::fmt;

/// Which capacities a build of the core has: the crate decides, never a feature. `gotcha-core` (this
/// package, `core/`) is always the flight profile; `gotcha-core-ground` (`core/ground/`) compiles the same
/// sources with the ground profile, selected by its build script (`cfg(gotcha_profile = "ground")`).
///
/// Why two packages rather than a cargo feature: features are unified across everything one cargo
/// command builds, so a `large` feature asked for by the hosted tools silently gave the flight crates
/// (`libgotcha.a`, the C ABI's tests) the ground profile in any workspace build. A build script's `cfg`
/// belongs to its own package and cannot leak; the two profiles are two crates with distinct types, so a
/// flight structure can never be handed to ground code or the other way round. (A profile type parameter
/// would need `generic_const_exprs` for the heapless capacities.) The C ABI and the images assert the
/// flight profile at compile time.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Profile {
    /// Sized for the Planning Reactor's online problems on board (256 KiB of RAM).
    Flight,
    /// Sized for every benchmark file and the hosted tools (megabytes, on the heap).
    Ground,
}

impl Profile {
    pub const fn name(self) -> &'static str {
        match self {
            Profile::Flight => "flight",
            Profile::Ground => "ground",
        }
    }
}

/// The profile this build was compiled with.
#[cfg(not(gotcha_profile = "ground"))]
pub const PROFILE: Profile = Profile::Flight;
/// The profile this build was compiled with.
#[cfg(gotcha_profile = "ground")]
pub const PROFILE: Profile = Profile::Ground;

/// The capacities that differ between the profiles (the `MAX_` constants below document each).
struct Capacities {
    types: usize,
    objects: usize,
    predicates: usize,
    functions: usize,
    actions: usize,
    domain_params: usize,
    domain_terms: usize,
    conditions: usize,
    effects: usize,
    domain_exprs: usize,
    init_facts: usize,
    init_values: usize,
    timed_literals: usize,
    goals: usize,
    preferences: usize,
    problem_terms: usize,
    problem_exprs: usize,
    facts: usize,
    relevant: usize,
    vars: usize,
    ground_args: usize,
    ground_actions: usize,
    task_lits: usize,
    num_conditions: usize,
    num_effects: usize,
    linears: usize,
    linear_terms: usize,
    plan_steps: usize,
    nodes: usize,
    open: usize,
    state_atoms: usize,
    state_fluents: usize,
    time_points: usize,
    log: usize,
    model_rules: usize,
    model_atoms: usize,
    problem_text: usize,
    book_goals: usize,
    batch_goals: usize,
    world_objects: usize,
    world_facts: usize,
    world_values: usize,
    world_timed: usize,
    checkpoint: usize,
}

/// The flight profile.
const FLIGHT: Capacities = Capacities {
    types: 32,
    objects: 64,
    predicates: 64,
    functions: 32,
    actions: 32,
    domain_params: 128,
    domain_terms: 512,
    conditions: 128,
    effects: 128,
    domain_exprs: 128,
    init_facts: 192,
    init_values: 128,
    timed_literals: 32,
    goals: 32,
    preferences: 16,
    problem_terms: 1024,
    problem_exprs: 64,
    facts: 256,
    relevant: 64,
    vars: 32,
    ground_args: 2048,
    ground_actions: 256,
    task_lits: 2048,
    num_conditions: 256,
    num_effects: 256,
    linears: 128,
    linear_terms: 256,
    plan_steps: 24,
    nodes: 256,
    open: 1024,
    state_atoms: 256,
    state_fluents: 128,
    time_points: 40,
    // Twelve goals posted in one tick log about 30 entries (each posted and accepted, the observations,
    // the plan of the first batch; a twelve-goal E4 file logs 25 in its tick, then 16). More would not
    // leave the images their stack reserve.
    log: 40,
    model_rules: 16,
    model_atoms: 32,
    problem_text: 6144,
    book_goals: 16,
    // The case the plan and network capacities are sized for: four goals, 16 steps, 33 time points.
    batch_goals: 4,
    world_objects: 64,
    world_facts: 128,
    world_values: 64,
    world_timed: 16,
    checkpoint: 9216,
};

/// The ground profile.
const GROUND: Capacities = Capacities {
    types: 64,
    objects: 1024,
    predicates: 128,
    functions: 64,
    actions: 64,
    domain_params: 512,
    domain_terms: 2048,
    conditions: 512,
    effects: 512,
    domain_exprs: 512,
    init_facts: 8192,
    init_values: 8192,
    timed_literals: 256,
    goals: 512,
    preferences: 128,
    problem_terms: 32768,
    problem_exprs: 256,
    facts: 16384,
    relevant: 1024,
    vars: 1024,
    ground_args: 65535,
    ground_actions: 32768,
    task_lits: 65535,
    num_conditions: 32768,
    num_effects: 32768,
    linears: 16384,
    linear_terms: 32768,
    plan_steps: 1024,
    nodes: 1 << 20,
    open: 1 << 23,
    state_atoms: 16384,
    state_fluents: 16384,
    time_points: 512,
    log: 64,
    model_rules: 32,
    model_atoms: 64,
    problem_text: 131072,
    book_goals: 64,
    batch_goals: 64,
    // A world symbol is a `u8` (`agent::world::Sym`).
    world_objects: 256,
    world_facts: 2048,
    world_values: 1024,
    world_timed: 64,
    // The largest ground checkpoint is 52217 bytes.
    checkpoint: 65536,
};

const CAPACITIES: Capacities = match PROFILE {
    Profile::Flight => FLIGHT,
    Profile::Ground => GROUND,
};

/// Declared types, `object` included.
pub const MAX_TYPES: usize = CAPACITIES.types;
/// Domain constants plus problem objects.
pub const MAX_OBJECTS: usize = CAPACITIES.objects;
pub const MAX_PREDICATES: usize = CAPACITIES.predicates;
pub const MAX_FUNCTIONS: usize = CAPACITIES.functions;
pub const MAX_ACTIONS: usize = CAPACITIES.actions;
/// Typed parameters of all predicates, functions and actions of a domain together.
pub const MAX_DOMAIN_PARAMS: usize = CAPACITIES.domain_params;
/// Arguments of all atoms written in a domain.
pub const MAX_DOMAIN_TERMS: usize = CAPACITIES.domain_terms;
/// Condition literals of all actions together.
pub const MAX_CONDITIONS: usize = CAPACITIES.conditions;
/// Effects of all actions together.
pub const MAX_EFFECTS: usize = CAPACITIES.effects;
/// Numeric expression nodes of a domain (durations, comparisons, effect values).
pub const MAX_DOMAIN_EXPRS: usize = CAPACITIES.domain_exprs;
/// Initial facts of a problem.
pub const MAX_INIT_FACTS: usize = CAPACITIES.init_facts;
/// Initial fluent values of a problem.
pub const MAX_INIT_VALUES: usize = CAPACITIES.init_values;
pub const MAX_TIMED_LITERALS: usize = CAPACITIES.timed_literals;
/// Goal literals, hard and preferred.
pub const MAX_GOALS: usize = CAPACITIES.goals;
pub const MAX_PREFERENCES: usize = CAPACITIES.preferences;
/// Arguments of all atoms written in a problem.
pub const MAX_PROBLEM_TERMS: usize = CAPACITIES.problem_terms;
/// Numeric expression nodes of a problem (metric, numeric goals).
pub const MAX_PROBLEM_EXPRS: usize = CAPACITIES.problem_exprs;

/// Ground facts (non-static atoms) of a task.
pub const MAX_FACTS: usize = CAPACITIES.facts;
/// Atom patterns the grounder's relevance analysis holds (`ground::relevance`): about three per goal of
/// the rover domain. Past it the analysis keeps every action instance, which is sound but grounds more.
pub const MAX_RELEVANT: usize = CAPACITIES.relevant;
/// Numeric state variables (non-static ground fluents) of a task.
pub const MAX_VARS: usize = CAPACITIES.vars;
/// Arguments of all ground facts, variables and actions of a task.
pub const MAX_GROUND_ARGS: usize = CAPACITIES.ground_args;
pub const MAX_GROUND_ACTIONS: usize = CAPACITIES.ground_actions;
/// Fact literals of all ground actions' conditions and effects, goals and preferences.
pub const MAX_TASK_LITS: usize = CAPACITIES.task_lits;
/// Ground numeric conditions of a task.
pub const MAX_NUM_CONDITIONS: usize = CAPACITIES.num_conditions;
/// Ground numeric effects of a task.
pub const MAX_NUM_EFFECTS: usize = CAPACITIES.num_effects;
/// Ground linear expressions (durations, conditions, effect values) of a task.
pub const MAX_LINEARS: usize = CAPACITIES.linears;
/// `(variable, coefficient)` terms of all linear expressions of a task.
pub const MAX_LINEAR_TERMS: usize = CAPACITIES.linear_terms;

/// Search nodes (each a few dozen bytes: parent, action, placement, hash); also the open list's size.
pub const MAX_NODES: usize = CAPACITIES.nodes;
/// Open-list entries (a parent node and an action, 16 bytes each).
pub const MAX_OPEN: usize = CAPACITIES.open;
/// Steps of a plan.
pub const MAX_PLAN_STEPS: usize = CAPACITIES.plan_steps;
/// Ground atoms the plan validator tracks: the initial facts and every atom a happening adds.
pub const MAX_STATE_ATOMS: usize = CAPACITIES.state_atoms;
/// Ground fluents the plan validator tracks: the initial values and every fluent an effect assigns.
pub const MAX_STATE_FLUENTS: usize = CAPACITIES.state_fluents;

/// Time points of a simple temporal network, its origin included. The network stores an N x N distance
/// matrix of `i64`, so it costs 8 N^2 bytes (32 KiB at 64, 2 MiB at 512) and a closure O(N^3) time.
pub const MAX_TIME_POINTS: usize = CAPACITIES.time_points;
/// Accesses to facts and variables a flexible plan is built from (`crate::flex`): 16 per time point on
/// average (a plan's steps have at most `MAX_TIME_POINTS - 1` points), plus the timed literals.
pub const MAX_PLAN_ACCESSES: usize = plan_accesses(MAX_TIME_POINTS, MAX_TIMED_LITERALS);

const fn plan_accesses(time_points: usize, timed_literals: usize) -> usize {
    16 * time_points + timed_literals
}
/// Lines of a timeline mapping (`crate::timeline`): actions mapped to a timeline and state.
pub const MAX_TIMELINE_ENTRIES: usize = MAX_ACTIONS;

/// Parameters of one predicate, function or action (and so arguments of one atom).
pub const MAX_ARITY: usize = 8;
/// Supertype links besides each type's parent, which `(either a b)` types make: a parameter of type
/// `(either a b)` links `a` and `b` to it, `(:types c - (either a b))` links `c` to `a` and `b`.
pub const MAX_TYPE_LINKS: usize = 16;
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
pub const MAX_LOG: usize = CAPACITIES.log;
/// Goals the Planning Reactor keeps at once, pending and in the plan.
pub const MAX_BOOK_GOALS: usize = CAPACITIES.book_goals;
/// Goals the Planning Reactor plans in detail at once by default (`Config::batch`): the others wait in
/// the book for the next plan. On board four, the case the plan and network capacities are sized for,
/// so twelve pending goals are three plans of four; on the ground every goal of the book.
pub const MAX_BATCH_GOALS: usize = CAPACITIES.batch_goals;
/// Objects the Planning Reactor's world knows (every waypoint, heading and file it has seen).
pub const MAX_WORLD_OBJECTS: usize = CAPACITIES.world_objects;
const _: () = assert!(MAX_WORLD_OBJECTS <= 256, "a world symbol is a u8");
/// Facts of the Planning Reactor's world (the real state).
pub const MAX_WORLD_FACTS: usize = CAPACITIES.world_facts;
/// Numeric values of the Planning Reactor's world.
pub const MAX_WORLD_VALUES: usize = CAPACITIES.world_values;
/// Timed facts of the world (communication windows), at absolute times.
pub const MAX_WORLD_TIMED: usize = CAPACITIES.world_timed;
/// Lines of a domain's Planning Reactor model (`crate::agent::model`).
pub const MAX_MODEL_RULES: usize = CAPACITIES.model_rules;
/// Atoms of all rules of a model together.
pub const MAX_MODEL_ATOMS: usize = CAPACITIES.model_atoms;
/// Exact values of estimated externals the Planning Reactor keeps from its refinements
/// (`crate::agent::world::Refined`), the newest: a refinement that re-plans refines one step, a few.
pub const MAX_REFINED: usize = 8;
/// Bytes of an uplinked telecommand file waiting for the next tick.
pub const MAX_TC_FILE: usize = 4096;
/// Telecommands waiting to run: E1 sequences, the E2 schedule, armed E3 procedures.
pub const MAX_PROGRAM: usize = 32;
/// Bytes of a generated PDDL problem (the seed mission's is about 2 KB; the ground profile's 128 KiB holds
/// twenty goals at distinct places of a 20x20 grid: the fault campaign's twelve take about 24 KB).
pub const MAX_PROBLEM_TEXT: usize = CAPACITIES.problem_text;
/// Keys provisioned to authenticate telecommand files (`crate::tc::auth`), revoked ones included.
pub const MAX_KEYS: usize = 4;
/// Telecommands of one telecommand file (`crate::tc`): each command, time-tagged command, command of an
/// event procedure, goal or level line takes one.
pub const MAX_TELECOMMANDS: usize = 32;
/// Bytes of each of the two slots of the non-volatile memory that holds the checkpoint
/// (`crate::agent::checkpoint`): room for its header and the largest payload, every kept container full
/// (a world of `MAX_WORLD_OBJECTS` objects, `MAX_WORLD_FACTS` facts, ..., `MAX_BOOK_GOALS` goals,
/// `MAX_PROGRAM` armed procedures with the longest names); a test builds that checkpoint. The ground
/// profile's world and book are larger, and so is its checkpoint.
pub const MAX_CHECKPOINT: usize = CAPACITIES.checkpoint;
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
    TypeLinks,
    Refined,
    Depth,
    Timelines,
    Reactors,
    Subscriptions,
    Messages,
    Name,
    ValueArgs,
    BookGoals,
    BatchGoals,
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
    Keys,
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
            Limit::TypeLinks => "MAX_TYPE_LINKS",
            Limit::Refined => "MAX_REFINED",
            Limit::Depth => "MAX_DEPTH",
            Limit::Timelines => "MAX_TIMELINES",
            Limit::Reactors => "MAX_REACTORS",
            Limit::Subscriptions => "MAX_SUBSCRIPTIONS",
            Limit::Messages => "MAX_MESSAGES",
            Limit::Name => "MAX_NAME",
            Limit::ValueArgs => "MAX_VALUE_ARGS",
            Limit::BookGoals => "MAX_BOOK_GOALS",
            Limit::BatchGoals => "MAX_BATCH_GOALS",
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
            Limit::Keys => "MAX_KEYS",
            Limit::MapSide => "MAX_MAP_SIDE",
            Limit::SimWindows => "MAX_SIM_WINDOWS",
            Limit::SimFaults => "MAX_SIM_FAULTS",
        }
    }

    /// The capacity in the profile this build was compiled with.
    pub const fn capacity(self) -> usize {
        self.capacity_in(&CAPACITIES)
    }

    /// The capacity in a profile: the profile's own value, or the constant every profile shares.
    const fn capacity_in(self, c: &Capacities) -> usize {
        match self {
            Limit::Types => c.types,
            Limit::Objects => c.objects,
            Limit::Predicates => c.predicates,
            Limit::Functions => c.functions,
            Limit::Actions => c.actions,
            Limit::DomainParams => c.domain_params,
            Limit::DomainTerms => c.domain_terms,
            Limit::Conditions => c.conditions,
            Limit::Effects => c.effects,
            Limit::DomainExprs => c.domain_exprs,
            Limit::InitFacts => c.init_facts,
            Limit::InitValues => c.init_values,
            Limit::TimedLiterals => c.timed_literals,
            Limit::Goals => c.goals,
            Limit::Preferences => c.preferences,
            Limit::ProblemTerms => c.problem_terms,
            Limit::ProblemExprs => c.problem_exprs,
            Limit::Facts => c.facts,
            Limit::Vars => c.vars,
            Limit::GroundArgs => c.ground_args,
            Limit::GroundActions => c.ground_actions,
            Limit::TaskLits => c.task_lits,
            Limit::NumConditions => c.num_conditions,
            Limit::NumEffects => c.num_effects,
            Limit::Linears => c.linears,
            Limit::LinearTerms => c.linear_terms,
            Limit::PlanSteps => c.plan_steps,
            Limit::StateAtoms => c.state_atoms,
            Limit::StateFluents => c.state_fluents,
            Limit::TimePoints => c.time_points,
            Limit::PlanAccesses => plan_accesses(c.time_points, c.timed_literals),
            Limit::TimelineEntries => c.actions,
            Limit::Nodes => c.nodes,
            Limit::Open => c.open,
            Limit::Arity => MAX_ARITY,
            Limit::TypeLinks => MAX_TYPE_LINKS,
            Limit::Refined => MAX_REFINED,
            Limit::Depth => MAX_DEPTH,
            Limit::Timelines => MAX_TIMELINES,
            Limit::Reactors => MAX_REACTORS,
            Limit::Subscriptions => MAX_SUBSCRIPTIONS,
            Limit::Messages => MAX_MESSAGES,
            Limit::Name => MAX_NAME,
            Limit::ValueArgs => MAX_VALUE_ARGS,
            Limit::BookGoals => MAX_BOOK_GOALS,
            Limit::BatchGoals => MAX_BATCH_GOALS,
            Limit::WorldObjects => MAX_WORLD_OBJECTS,
            Limit::WorldFacts => MAX_WORLD_FACTS,
            Limit::WorldValues => MAX_WORLD_VALUES,
            Limit::WorldTimed => MAX_WORLD_TIMED,
            Limit::ModelRules => c.model_rules,
            Limit::ModelAtoms => c.model_atoms,
            Limit::ProblemText => c.problem_text,
            Limit::TcFile => MAX_TC_FILE,
            Limit::Program => MAX_PROGRAM,
            Limit::Telecommands => MAX_TELECOMMANDS,
            Limit::Keys => MAX_KEYS,
            Limit::MapSide => MAX_MAP_SIDE,
            Limit::SimWindows => MAX_SIM_WINDOWS,
            Limit::SimFaults => MAX_SIM_FAULTS,
        }
    }
}

/// The limit, its value in this build and what lifts it: `MAX_FACTS = 256 (flight profile; the ground
/// profile of gotcha-core-ground, which the hosted tools use, holds 16384)`, `MAX_ARITY = 8 (every
/// profile; raise it in core/src/limits.rs)`.
impl fmt::Display for Limit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (flight, ground) = (self.capacity_in(&FLIGHT), self.capacity_in(&GROUND));
        write!(f, "{} = {} (", self.name(), self.capacity())?;
        match PROFILE {
            _ if flight == ground => f.write_str("every profile; raise it in core/src/limits.rs)"),
            Profile::Flight => {
                write!(
                    f,
                    "flight profile; the ground profile of gotcha-core-ground, which the hosted tools use, holds {ground})"
                )
            }
            Profile::Ground => f.write_str("ground profile; raise it in core/src/limits.rs)"),
        }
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
