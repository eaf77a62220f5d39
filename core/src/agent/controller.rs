//! The controller assembled the one way for every user: the hosted missions (heap boxes), the bare-metal
//! images (zeroed or in-place `static` slots) and the C ABI (a buffer the caller owns).
//!
//! The caller owns all the storage and the builder only borrows it, so the same code serves the three
//! placements. Two steps:
//!
//! 1. [`planning`] parses the texts into the caller's [`Parsed`] (the domain, mapping and model, which
//!    borrow the texts) and returns the Planning Reactor over them, the caller's external functions and
//!    memory, its world loaded from the initial problem. It is not inlined, and each large value it
//!    builds (an empty `Domain`, a `Mapping`, a `Model`, the initial `Problem`) is a temporary of a frame
//!    of its own: the stack holds the largest of them, never their sum, and none stays under the
//!    caller's tick loop. The caller adds the optional validator and plan observer
//!    (`PlanningReactor::with_validator`, `with_observer`) and may wrap the reactor (the images do, for
//!    their stage marks): step 2 takes any `dyn Reactor`.
//! 2. [`Reactors`] holds one [`Executive`] per executive timeline, each over a `Device` of the caller,
//!    and the Commanding reactor over the caller's [`Mailbox`]. [`Reactors::attach`] adds the Planning
//!    Reactor, the executives and the Commanding reactor to an agent, in that order (the reactors'
//!    indices, which the log names), initialises the agent and finds the [`MISSION`] timeline.
//!
//! The caller keeps the storage in place as long as the agent lives (a `static`, heap boxes or locals,
//! the C caller's buffer that must not move).

pub use super::commanding::MISSION;
use super::commanding::{Commanding, Mailbox};
use super::executive::Executive;
use super::model::{Model, ModelError};
use super::planning::{Config, PlanningMemory, PlanningReactor};
use super::{Agent, AgentError, Reactor, TimelineId};
use crate::limits::{Limit, MAX_REACTORS};
use crate::pddl::{Domain, PddlError, Problem};
use crate::port::{Device, ExternalFunctions};
use crate::tc::{Keyring, Level};
use crate::timeline::{Mapping, TimelineError};
use core::cell::RefCell;
use core::fmt;
use core::mem::MaybeUninit;
use heapless::Vec;

/// Executive reactors one agent may have: every reactor slot but the Planning and Commanding reactors'.
pub const MAX_EXECUTIVES: usize = MAX_REACTORS - 2;

/// The texts of a domain: PDDL domain, timeline mapping, Planning Reactor model, initial state.
#[derive(Clone, Copy, Debug)]
pub struct Texts<'t> {
    pub domain: &'t str,
    pub timelines: &'t str,
    pub model: &'t str,
    /// A PDDL problem whose goals are ignored: the Planning Reactor's initial world.
    pub initial: &'t str,
}

impl Texts<'_> {
    /// What a checkpoint is valid for ([`Agent::recover`]): the CRC-32 of the four texts, each followed by
    /// a NUL. A checkpoint of other texts names other objects and atoms, and is not restored.
    pub fn fingerprint(&self) -> u32 {
        [self.domain, self.timelines, self.model, self.initial]
            .iter()
            .fold(crate::tc::Crc32::new(), |crc, text| crc.update(text.as_bytes()).update(&[0]))
            .value()
    }
}

/// Why a controller could not be built.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum LoadError {
    Domain(PddlError),
    Initial(PddlError),
    Timelines(TimelineError),
    Model(ModelError),
    /// The initial world does not fit the Planning Reactor.
    World(Limit),
    /// More executive timelines than [`MAX_EXECUTIVES`].
    TooManyTimelines,
    Agent(AgentError),
}

impl From<AgentError> for LoadError {
    fn from(e: AgentError) -> Self {
        LoadError::Agent(e)
    }
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LoadError::Domain(e) => write!(f, "domain: {e}"),
            LoadError::Initial(e) => write!(f, "initial state: {e}"),
            LoadError::Timelines(e) => write!(f, "timeline mapping: {e}"),
            LoadError::Model(e) => write!(f, "reactor model: {e}"),
            LoadError::World(limit) => write!(f, "the initial world does not fit: {limit}"),
            LoadError::TooManyTimelines => write!(f, "more than {MAX_EXECUTIVES} executive timelines"),
            LoadError::Agent(e) => write!(f, "agent: {e}"),
        }
    }
}

/// Where the parsed texts live, in the caller's storage. Every field is written by [`planning`] before
/// it is borrowed; all-zero bytes are a valid (unwritten) value.
pub struct Parsed<'t> {
    domain: MaybeUninit<Domain<'t>>,
    mapping: MaybeUninit<Mapping<'t>>,
    model: MaybeUninit<Model<'t>>,
}

// SAFETY: every field is a `MaybeUninit`, for which any bytes, zeros included, are valid.
unsafe impl crate::Zeroable for Parsed<'_> {}

impl Parsed<'_> {
    /// Unwritten slots.
    pub const fn new() -> Self {
        Parsed { domain: MaybeUninit::uninit(), mapping: MaybeUninit::uninit(), model: MaybeUninit::uninit() }
    }
}

impl Default for Parsed<'_> {
    fn default() -> Self {
        Parsed::new()
    }
}

/// The Planning Reactor [`planning`] built, and the parsed domain and mapping it runs on.
pub struct Planning<'r> {
    pub reactor: PlanningReactor<'r>,
    pub domain: &'r Domain<'r>,
    pub mapping: &'r Mapping<'r>,
    pub model: &'r Model<'r>,
}

/// Writes `make()`'s value into `slot`, in a frame of its own: a large value is a temporary of this
/// call only.
#[inline(never)]
fn put<T, E>(slot: &mut MaybeUninit<T>, make: impl FnOnce() -> Result<T, E>) -> Result<&mut T, E> {
    Ok(slot.write(make()?))
}

/// Parses `texts` into `parsed` and builds the Planning Reactor over them, `functions` and `mem`, with
/// `config`, its world loaded from `texts.initial`. A failed load leaves nothing borrowed: the caller
/// may try again with the same storage.
///
/// # Errors
/// [`LoadError`]: a text that does not parse, an initial world that does not fit.
#[inline(never)]
pub fn planning<'r, 't: 'r>(
    texts: &Texts<'t>,
    parsed: &'r mut Parsed<'t>,
    functions: &'r mut dyn ExternalFunctions,
    mem: &'r mut PlanningMemory,
    config: Config,
) -> Result<Planning<'r>, LoadError> {
    let Parsed { domain, mapping, model } = parsed;
    // Parsed in place: the parser's frames never sit on an empty domain's temporary.
    let domain = put(domain, || Ok::<_, LoadError>(Domain::new()))?;
    domain.parse(texts.domain).map_err(LoadError::Domain)?;
    let domain: &'r Domain<'t> = domain;
    let mapping: &'r Mapping<'t> = put(mapping, || Mapping::parse(texts.timelines)).map_err(LoadError::Timelines)?;
    let model: &'r Model<'t> = put(model, || Model::parse(texts.model, domain)).map_err(LoadError::Model)?;
    let reactor = reactor(domain, mapping, model, functions, mem, texts.initial, config)?;
    Ok(Planning { reactor, domain, mapping, model })
}

/// The Planning Reactor with its world loaded from `initial`. Not inlined: the initial `Problem` is a
/// stack temporary of this call only.
#[inline(never)]
fn reactor<'r>(
    domain: &'r Domain<'r>,
    mapping: &'r Mapping<'r>,
    model: &'r Model<'r>,
    functions: &'r mut dyn ExternalFunctions,
    mem: &'r mut PlanningMemory,
    initial: &'r str,
    config: Config,
) -> Result<PlanningReactor<'r>, LoadError> {
    let mut problem = Problem::new();
    problem.parse(initial, domain).map_err(LoadError::Initial)?;
    PlanningReactor::new(domain, mapping, model, functions, mem, &problem, config).map_err(LoadError::World)
}

/// The executives and the Commanding reactor of one agent.
pub struct Reactors<'r> {
    /// In the order added: the order the agent ticks them in among equals.
    pub executives: Vec<Executive<'r>, MAX_EXECUTIVES>,
    pub commanding: Commanding<'r>,
}

/// The executive timelines a domain needs, once each: the mapping's (where plan steps run), then those
/// the model observes that the mapping does not name (what the functional layer only reports, such as
/// the battery on `Power`). For the rover: RobotBase, PTU, Camera, Communication, Power.
///
/// # Errors
/// [`LoadError::TooManyTimelines`].
pub fn executive_timelines<'s>(
    mapping: &Mapping<'s>,
    model: &Model<'s>,
) -> Result<Vec<&'s str, MAX_EXECUTIVES>, LoadError> {
    let mut timelines: Vec<&'s str, MAX_EXECUTIVES> = Vec::new();
    let named = mapping.entries.iter().map(|e| e.timeline).chain(model.observe.iter().map(|o| o.timeline));
    for timeline in named {
        if !timelines.iter().any(|t| t.eq_ignore_ascii_case(timeline)) {
            timelines.push(timeline).map_err(|_| LoadError::TooManyTimelines)?;
        }
    }
    Ok(timelines)
}

impl<'r> Reactors<'r> {
    /// No executive yet, the Commanding reactor at `level` over `mailbox`, taking the files `keys`
    /// authenticate.
    pub fn new(mailbox: &'r RefCell<Mailbox>, level: Level, keys: Keyring) -> Self {
        Reactors { executives: Vec::new(), commanding: Commanding::new(mailbox, level, keys) }
    }

    /// An executive reactor owning `timeline`, over `device`.
    ///
    /// # Errors
    /// [`LoadError::TooManyTimelines`].
    pub fn executive(&mut self, timeline: &'r str, device: &'r mut dyn Device) -> Result<(), LoadError> {
        self.executives.push(Executive::new(timeline, device)).map_err(|_| LoadError::TooManyTimelines)
    }

    /// Adds `planning`, the executives and the Commanding reactor to `agent`, in that order, and
    /// initialises it. Returns the [`MISSION`] timeline, if the model has one.
    ///
    /// # Errors
    /// [`LoadError::Agent`]: no reactor slot left, or a reactor that fails to initialise.
    pub fn attach<'a>(
        &'a mut self,
        planning: &'a mut dyn Reactor,
        agent: &mut Agent<'a>,
    ) -> Result<Option<TimelineId>, LoadError>
    where
        'r: 'a,
    {
        agent.add(planning)?;
        for e in &mut self.executives {
            agent.add(e)?;
        }
        agent.add(&mut self.commanding)?;
        agent.init()?;
        Ok(agent.timelines().find(MISSION))
    }
}

#[cfg(test)]
pub(crate) mod tests {
    extern crate std;
    use super::*;
    use crate::sim::{DEVICES, Map, PathPlanner, Sim, SimDevice};
    use std::boxed::Box;

    /// The rover's texts (the agent's tests share them).
    pub(crate) const TEXTS: Texts<'static> = Texts {
        domain: include_str!("../../../domains/rover/domain.pddl"),
        timelines: include_str!("../../../domains/rover/timelines.txt"),
        model: include_str!("../../../domains/rover/reactor.txt"),
        initial: include_str!("../../../domains/rover/initial.pddl"),
    };

    #[test]
    fn the_rovers_executive_timelines_are_the_simulated_devices() {
        let mut domain = Box::new(Domain::new());
        domain.parse(TEXTS.domain).unwrap();
        let mapping = Mapping::parse(TEXTS.timelines).unwrap();
        let model = Model::parse(TEXTS.model, &domain).unwrap();
        assert_eq!(executive_timelines(&mapping, &model).unwrap().as_slice(), DEVICES);
    }

    pub(crate) fn zeroed<T: crate::Zeroable>() -> Box<T> {
        // SAFETY: `Zeroable`: all-zero memory is a valid `T`.
        unsafe { Box::<T>::new_zeroed().assume_init() }
    }

    #[test]
    fn the_rover_is_assembled_in_the_canonical_order() {
        let sim = RefCell::new(Sim::new(Map::open(7, 7).unwrap(), 100));
        let (mut parsed, mut mem) = (zeroed::<Parsed<'static>>(), zeroed::<PlanningMemory>());
        let mut paths = PathPlanner { sim: &sim };
        let mut planning = planning(&TEXTS, &mut parsed, &mut paths, &mut mem, Config::default()).unwrap();
        assert_eq!(planning.mapping.entries.len(), 4);
        let mut devices: std::vec::Vec<SimDevice> =
            (0..DEVICES.len()).map(|device| SimDevice { sim: &sim, device }).collect();
        let mailbox = RefCell::new(Mailbox::new());
        let mut reactors = Reactors::new(&mailbox, Level::E4, Keyring::unauthenticated());
        for (d, name) in devices.iter_mut().zip(DEVICES) {
            reactors.executive(name, d).unwrap();
        }
        let mut agent = Box::new(Agent::new(crate::time::Duration(1_000_000)));
        let mission = reactors.attach(&mut planning.reactor, &mut agent).unwrap();
        let names: std::vec::Vec<&str> = (0..=u8::MAX)
            .map_while(|i| agent.timelines().name(TimelineId(i)).map(crate::value::Name::as_str))
            .collect();
        // The Planning Reactor's timelines first (it owns Mission, subscribes to Autonomy), then the
        // executives' in the order added.
        assert_eq!(names, ["Mission", "Autonomy", "RobotBase", "PTU", "Camera", "Communication", "Power"]);
        assert_eq!(mission, Some(TimelineId(0)));
    }

    #[test]
    fn a_text_that_does_not_parse_is_reported_and_the_storage_may_be_used_again() {
        let sim = RefCell::new(Sim::new(Map::open(7, 7).unwrap(), 100));
        let (mut parsed, mut mem) = (zeroed::<Parsed<'static>>(), zeroed::<PlanningMemory>());
        let mut paths = PathPlanner { sim: &sim };
        let broken = Texts { model: "goal Mission Nothing no_such_predicate\n", ..TEXTS };
        let r = planning(&broken, &mut parsed, &mut paths, &mut mem, Config::default());
        assert!(matches!(r, Err(LoadError::Model(_))), "{:?}", r.err());
        let broken = Texts { initial: "(define (problem p", ..TEXTS };
        let r = planning(&broken, &mut parsed, &mut paths, &mut mem, Config::default());
        assert!(matches!(r, Err(LoadError::Initial(_))), "{:?}", r.err());
        assert!(planning(&TEXTS, &mut parsed, &mut paths, &mut mem, Config::default()).is_ok());
    }

    #[test]
    fn more_executives_than_reactor_slots_are_refused() {
        let sim = RefCell::new(Sim::new(Map::open(7, 7).unwrap(), 100));
        let mailbox = RefCell::new(Mailbox::new());
        let mut devices: std::vec::Vec<SimDevice> =
            (0..=MAX_EXECUTIVES).map(|_| SimDevice { sim: &sim, device: 0 }).collect();
        let mut reactors = Reactors::new(&mailbox, Level::E4, Keyring::unauthenticated());
        let mut added = std::vec::Vec::new();
        for d in &mut devices {
            added.push(reactors.executive("RobotBase", d));
        }
        assert_eq!(added.pop(), Some(Err(LoadError::TooManyTimelines)));
        assert!(added.iter().all(Result::is_ok));
    }
}
