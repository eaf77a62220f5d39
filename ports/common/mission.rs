//! The seed mission both bare-metal images run, end to end through the agent, as `gotcha run` does on
//! the host (`hosted/src/mission.rs`): the T-REX agent with the Planning Reactor (the rover domain,
//! initial state, timeline mapping and reactor model embedded from `domains/rover/`) and the four
//! executive reactors over a minimal simulated functional layer (an open 7x7 grid, the numbers of
//! `hosted/src/sim.rs`), one-second ticks, G1 `Communicating(f1, w4-5, h35-45)` priority 10 and G2
//! `Communicating(f2, w5-2, h55-45)` priority 8 posted on the Mission timeline at tick 0, until both are
//! `Achieved` or [`MAX_TICKS`]. Every plan the reactor adopts is printed in IPC format with its FNV-1a
//! 64 hash, which `ports/run-images` compares with the host's. Included by each port with `#[path]`
//! (no crate of its own, so the ports stay out of the main workspace and share no build state).
//!
//! Every large structure lives in a zeroed or in-place initialised static (`.bss`), never on the stack:
//! the stacks of the targets are a few tens of KiB. Only what the core itself builds on the stack while
//! it writes, grounds and validates a problem (a `Problem`, a `Grounder`) is there, and the stack
//! high-water mark the images print covers it.

use core::cell::{RefCell, UnsafeCell};
use core::fmt::{self, Write};
use core::mem::{MaybeUninit, size_of};
use gotcha_core::Zeroable;
use gotcha_core::agent::executive::Executive;
use gotcha_core::agent::model::Model;
use gotcha_core::agent::planning::{Config, Phase, PlanningMemory, PlanningReactor};
use gotcha_core::agent::{Agent, Context, Event, Feedback, Goal, GoalId, Reactor, ReactorError, Tick, TimelineId};
use gotcha_core::agent::telemetry;
use gotcha_core::value::Value;
use gotcha_core::flex::FlexScratch;
use gotcha_core::ground::Grounder;
use gotcha_core::num::Fixed;
use gotcha_core::pddl::{Domain, Problem};
use gotcha_core::plan::search::{Planner, Solution};
use gotcha_core::plan::validate::Validator;
use gotcha_core::plan::{Plan, Seconds};
use gotcha_core::port::{Device, DeviceError, ExternalFunctions};
use gotcha_core::stn::Stn;
use gotcha_core::task::Task;
use gotcha_core::time::{Duration, Time};
use gotcha_core::timeline::Mapping;

const DOMAIN_SRC: &str = include_str!("../../domains/rover/domain.pddl");
const INITIAL_SRC: &str = include_str!("../../domains/rover/initial.pddl");
const MAPPING_SRC: &str = include_str!("../../domains/rover/timelines.txt");
const MODEL_SRC: &str = include_str!("../../domains/rover/reactor.txt");

/// One simulated second per tick.
const TICK: Duration = Duration(1_000_000);
/// Deliberation steps per tick, as the host's seed scenario gives (`Scenario::seed`).
const BUDGET: u32 = 16;
/// The host's seed scenario runs 300 ticks; both goals are achieved at tick 124.
pub const MAX_TICKS: Tick = 300;
/// Whether the images check every plan with the independent validator before running it (the
/// `Validator` then takes its place in `.bss`).
pub const VALIDATE: bool = true;
/// Bytes of the text of one adopted plan (the seed mission's is about 420).
const PLAN_TEXT: usize = 2048;

/// Statically allocated, zero-initialised storage for one `T` (in `.bss`: costs RAM, no flash).
pub struct Slot<T>(UnsafeCell<MaybeUninit<T>>);

// SAFETY: the images are single-threaded without interrupts touching these; each slot is borrowed
// mutably once, by `run`, which the image calls once.
unsafe impl<T> Sync for Slot<T> {}

impl<T> Slot<T> {
    pub const fn zeroed() -> Self {
        Slot(UnsafeCell::new(MaybeUninit::zeroed()))
    }
    fn ptr(&'static self) -> *mut MaybeUninit<T> {
        self.0.get()
    }
}

static DOMAIN: Slot<Domain<'static>> = Slot::zeroed();
static MAPPING_PARSED: Slot<Result<Mapping<'static>, gotcha_core::timeline::TimelineError>> = Slot::zeroed();
/// The parsed model, or why it does not parse (the `Result` `Model::parse` returns, kept where it was
/// built rather than moved out of a stack temporary).
static MODEL_PARSED: Slot<Result<Model<'static>, gotcha_core::agent::model::ModelError>> = Slot::zeroed();
static MEMORY: Slot<PlanningMemory> = Slot::zeroed();
static VALIDATOR: Slot<Validator> = Slot::zeroed();
static PATHS: Slot<Paths> = Slot::zeroed();
static WATCHED: Slot<Watched<'static>> = Slot::zeroed();
static ROVER: Slot<RefCell<Rover>> = Slot::zeroed();
static PARTS: Slot<[Part; 4]> = Slot::zeroed();
static EXECUTIVES: Slot<[Executive<'static>; 4]> = Slot::zeroed();
static AGENT: Slot<Agent<'static>> = Slot::zeroed();
static PLAN_OUT: Slot<RefCell<PlanOut>> = Slot::zeroed();

/// A zeroed slot as a `T`.
///
/// # Safety
/// Call at most once per slot (the reference is unique), and `T`'s all-zero bit pattern must be valid.
// The slot is an `UnsafeCell`: handing out `&mut` from `&` is the point, uniqueness the caller's duty.
#[allow(clippy::mut_from_ref)]
unsafe fn zeroed_mut<T: Zeroable>(slot: &'static Slot<T>) -> &'static mut T {
    // SAFETY: `T: Zeroable` makes the zeroed bytes a valid `T`; uniqueness is the caller's promise.
    unsafe { (*slot.ptr()).assume_init_mut() }
}

/// A slot initialised in place with `value` (for types with references, not `Zeroable`).
///
/// # Safety
/// Call at most once per slot.
#[allow(clippy::mut_from_ref)]
unsafe fn init_mut<T>(slot: &'static Slot<T>, value: T) -> &'static mut T {
    // SAFETY: uniqueness is the caller's promise; `write` initialises the slot.
    unsafe { (*slot.ptr()).write(value) }
}

/// A slot initialised in place with what `make` returns, in a frame of its own: a large value that
/// `make` builds on the stack (`Domain::new`, `Agent::new`) is a temporary of this call only, so the
/// stack high-water mark is the largest of them, not their sum.
///
/// # Safety
/// Call at most once per slot.
#[inline(never)]
unsafe fn put<T>(slot: &'static Slot<T>, make: impl FnOnce() -> T) -> &'static mut T {
    // SAFETY: uniqueness is the caller's promise.
    unsafe { init_mut(slot, make()) }
}

/// FNV-1a, 64 bits, over bytes written through it: a plan's fingerprint, computed the same way by
/// `ports/run-images` over the host's plan lines.
pub struct Fnv<'w, W: Write> {
    pub hash: u64,
    out: &'w mut W,
}

impl<'w, W: Write> Fnv<'w, W> {
    pub fn new(out: &'w mut W) -> Self {
        Fnv { hash: 0xcbf2_9ce4_8422_2325, out }
    }
}

impl<W: Write> Write for Fnv<'_, W> {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        for &b in s.as_bytes() {
            self.hash = (self.hash ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
        self.out.write_str(s)
    }
}

/// A fixed text buffer; what does not fit is dropped and flagged.
pub struct Buf<const N: usize> {
    len: usize,
    bytes: [u8; N],
    overflow: bool,
}

impl<const N: usize> Buf<N> {
    pub const fn new() -> Self {
        Buf { len: 0, bytes: [0; N], overflow: false }
    }
    pub fn as_str(&self) -> &str {
        core::str::from_utf8(self.bytes.get(..self.len).unwrap_or_default()).unwrap_or("?")
    }
    pub fn clear(&mut self) {
        self.len = 0;
        self.overflow = false;
    }
}

impl<const N: usize> Write for Buf<N> {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        match self.bytes.get_mut(self.len..self.len + s.len()) {
            Some(dst) => {
                dst.copy_from_slice(s.as_bytes());
                self.len += s.len();
            }
            None => self.overflow = true,
        }
        Ok(())
    }
}

/// The structure sizes on this target, printed so the budget can be checked against the real image.
pub fn print_sizes(out: &mut impl Write) -> fmt::Result {
    let rows: [(&str, usize); 16] = [
        ("pddl::Domain", size_of::<Domain<'static>>()),
        ("pddl::Problem", size_of::<Problem<'static>>()),
        ("ground::Grounder", size_of::<Grounder>()),
        ("task::Task", size_of::<Task>()),
        ("plan::search::Planner", size_of::<Planner>()),
        ("plan::search::Solution", size_of::<Solution>()),
        ("plan::Plan", size_of::<Plan>()),
        ("plan::validate::Validator", size_of::<Validator>()),
        ("stn::Stn", size_of::<Stn>()),
        ("flex::FlexScratch", size_of::<FlexScratch>()),
        ("timeline::Mapping", size_of::<Mapping<'static>>()),
        ("agent::model::Model", size_of::<Model<'static>>()),
        ("agent::planning::PlanningMemory", size_of::<PlanningMemory>()),
        ("agent::planning::PlanningReactor", size_of::<PlanningReactor<'static>>()),
        ("agent::executive::Executive", size_of::<Executive<'static>>()),
        ("agent::Agent", size_of::<Agent<'static>>()),
    ];
    for (name, bytes) in rows {
        writeln!(out, "size {name} {bytes}")?;
    }
    Ok(())
}

/// What the image is doing when it calls the stage marker (`gotcha_stage`, which the instruction counter
/// watches). The kinds of one tick's marks are printed after it (`; marks TSsRrt`), so that
/// `ports/run-images` can attribute the counts.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Mark {
    /// Before the domain, mapping, model and initial state are parsed.
    Boot = b'B' as isize,
    /// The agent is initialised; the goals are about to be posted.
    Ready = b'I' as isize,
    TickStart = b'T' as isize,
    TickEnd = b't' as isize,
    /// Around the Planning Reactor's `synchronize` (where it writes, parses and grounds a problem and
    /// starts the planner when it deliberates).
    SyncStart = b'S' as isize,
    SyncEnd = b's' as isize,
    /// Around one deliberation step (`resume`: a search slice; the last one polishes, validates and
    /// builds the flexible plan and its STN).
    ResumeStart = b'R' as isize,
    ResumeEnd = b'r' as isize,
    /// Around the image's own printing of an adopted plan into a buffer (not the controller's work).
    RenderStart = b'P' as isize,
    RenderEnd = b'p' as isize,
}

/// The kinds of the marks of the current tick, printed after it.
static MARKS: Slot<RefCell<Buf<64>>> = Slot::zeroed();

/// The text of the plans adopted during the current tick, printed after it.
pub struct PlanOut {
    text: Buf<PLAN_TEXT>,
    plans: u32,
}

/// The grid's cell of a waypoint or a PTU position: `w4-5` -> (4, 5), `h35-45` -> (35, 45).
fn cell(name: &str) -> Option<(i64, i64)> {
    let (a, b) = name.get(1..)?.split_once('-')?;
    Some((a.parse().ok()?, b.parse().ok()?))
}

/// The simulated grid: 7 x 7 cells, no obstacles (the host's `Map::open(7, 7)`).
const GRID: i64 = 7;
const STEP_SECONDS: i64 = 10;
const STEP_ENERGY: i64 = 1;
const PTU_DEGREES_PER_SECOND: i64 = 20;
const PICTURE_SECONDS: i64 = 2;
const COMM_SECONDS: i64 = 5;

/// Grid steps between two cells: on an open grid, the Manhattan distance; `None` off the grid.
fn steps(a: (i64, i64), b: (i64, i64)) -> Option<i64> {
    let on = |c: (i64, i64)| (0..GRID).contains(&c.0) && (0..GRID).contains(&c.1);
    (on(a) && on(b)).then(|| (a.0 - b.0).abs() + (a.1 - b.1).abs())
}

fn ptu_seconds(a: (i64, i64), b: (i64, i64)) -> i64 {
    ((a.0 - b.0).abs() + (a.1 - b.1).abs()) / PTU_DEGREES_PER_SECOND
}

/// A running activity: its value, its end, and where it leaves the base or the PTU.
#[derive(Clone, Copy)]
struct Activity {
    value: Value,
    end: Time,
    target: (i64, i64),
}

/// The simulated rover (`hosted/src/sim.rs` without faults): base, PTU, camera, radio, battery.
pub struct Rover {
    at: (i64, i64),
    ptu: (i64, i64),
    battery: i64,
    running: [Option<Activity>; 4],
}

impl Rover {
    fn command(&mut self, device: usize, value: &Value, now: Time) -> Result<(), DeviceError> {
        let slot = self.running.get_mut(device).ok_or(DeviceError::Unknown)?;
        if slot.is_some() {
            return Err(DeviceError::Busy);
        }
        let arg = value.args().first().map(|a| a.as_str()).unwrap_or_default();
        let (seconds, target) = match (device, value.state.as_str()) {
            (0, "GoingTo") => {
                let to = cell(arg).ok_or(DeviceError::Unknown)?;
                let n = steps(self.at, to).ok_or(DeviceError::Fault)?;
                self.battery -= n * STEP_ENERGY;
                (n * STEP_SECONDS, to)
            }
            (1, "PointingTo") => {
                let to = cell(arg).ok_or(DeviceError::Unknown)?;
                (ptu_seconds(self.ptu, to), to)
            }
            (2, "TakingPicture") => (PICTURE_SECONDS, (0, 0)),
            (3, "Communicating") => (COMM_SECONDS, (0, 0)),
            _ => return Err(DeviceError::Unknown),
        };
        let end = now.plus(Duration(seconds * 1_000_000));
        if let Some(slot) = self.running.get_mut(device) {
            *slot = Some(Activity { value: *value, end, target });
        }
        Ok(())
    }

    fn state(&mut self, device: usize, now: Time) -> Value {
        if let Some(slot) = self.running.get_mut(device)
            && let Some(a) = *slot
        {
            if now < a.end {
                return a.value;
            }
            *slot = None;
            match device {
                0 => self.at = a.target,
                1 => self.ptu = a.target,
                _ => {}
            }
        }
        let mut name: Buf<16> = Buf::new();
        let value = match device {
            0 => write!(name, "w{}-{}", self.at.0, self.at.1).map(|()| Value::new("At", &[name.as_str()])),
            1 => write!(name, "h{}-{}", self.ptu.0, self.ptu.1).map(|()| Value::new("At", &[name.as_str()])),
            _ => Ok(Value::new("Idle", &[])),
        };
        value.ok().and_then(Result::ok).unwrap_or_default()
    }
}

/// One device of the shared simulated rover: the functional layer under one executive reactor.
pub struct Part {
    rover: Option<&'static RefCell<Rover>>,
    index: usize,
}

impl Device for Part {
    fn command(&mut self, value: &Value, now: Time) -> Result<(), DeviceError> {
        let rover = self.rover.ok_or(DeviceError::Fault)?;
        rover.borrow_mut().command(self.index, value, now)
    }

    fn stop(&mut self, _now: Time) {
        if let Some(rover) = self.rover
            && let Some(slot) = rover.borrow_mut().running.get_mut(self.index)
        {
            *slot = None;
        }
    }

    fn state(&mut self, now: Time) -> Value {
        self.rover.map(|r| r.borrow_mut().state(self.index, now)).unwrap_or_default()
    }
}

/// The path planner and PTU model of the open grid: the rover domain's external functions.
pub struct Paths;

impl ExternalFunctions for Paths {
    fn evaluate(&mut self, name: &str, args: &[&str]) -> Option<Fixed> {
        let (a, b) = (cell(args.first()?)?, cell(args.get(1)?)?);
        if a == b {
            return None;
        }
        let value = match name {
            "connected" => steps(a, b).map(|_| 1),
            "pathplanner_time" => steps(a, b).map(|s| s * STEP_SECONDS),
            "pathplanner_battery" => steps(a, b).map(|s| s * STEP_ENERGY),
            "ptu_time" => Some(ptu_seconds(a, b)),
            _ => None,
        };
        value.map(Fixed::from_int)
    }
}

/// The Planning Reactor, with the stage marks around its synchronisation and deliberation steps, and
/// each plan it adopts printed (IPC format, with the names of the problem's objects) into [`PlanOut`]
/// once the deliberation step that adopted it is over (so that its cost is not the reactor's).
pub struct Watched<'a> {
    inner: PlanningReactor<'a>,
    domain: &'a Domain<'a>,
    out: &'a RefCell<PlanOut>,
}

/// Records the kind of a mark and calls the image's marker.
fn mark_with(stage: fn(u32), kind: Mark) {
    stage(kind as u32);
    // SAFETY: `MARKS` is only ever used through this shared reference to its `RefCell` (whose zeroed
    // bytes are a valid, unborrowed, empty buffer: a zero borrow flag, zero length, no overflow).
    let marks = unsafe { &*MARKS.ptr() };
    // SAFETY: as above, the zeroed bytes are a valid value.
    let _ = write!(unsafe { marks.assume_init_ref() }.borrow_mut(), "{}", kind as u8 as char);
}

/// The image's stage marker, set once by `run`.
static STAGE: Slot<Option<fn(u32)>> = Slot::zeroed();

fn mark(kind: Mark) {
    // SAFETY: written once by `run` before any mark, then only read (single-threaded); a zeroed
    // `Option<fn>` is `None`.
    if let Some(stage) = unsafe { *(*STAGE.ptr()).assume_init_ref() } {
        mark_with(stage, kind);
    }
}

impl Watched<'_> {
    /// Prints the plan just adopted into the plan buffer, as `gotcha run` prints it on the host: a
    /// header, the steps in IPC format with the objects' names, the FNV-1a hash of the step lines.
    fn render(&mut self) {
        mark(Mark::RenderStart);
        let mem = &*self.inner.mem;
        let mut out = self.out.borrow_mut();
        let out = &mut *out;
        out.plans += 1;
        let _ = writeln!(out.text, "plan {}, time 0 at {} s:", out.plans, Seconds(self.inner.origin().0));
        let mut fnv = Fnv::new(&mut out.text);
        for step in &mem.plan.steps {
            let name = self.domain.actions.name(usize::from(step.action)).unwrap_or("?");
            let _ = write!(fnv, "{}: ({name}", Seconds(step.start.0));
            for &o in &step.args {
                let _ = write!(fnv, " {}", mem.object_name(o));
            }
            let _ = writeln!(fnv, ") [{}]", Seconds(step.duration.0));
        }
        let hash = fnv.hash;
        let _ = writeln!(out.text, "plan-hash {hash:016x}");
        mark(Mark::RenderEnd);
    }
}

impl Reactor for Watched<'_> {
    fn latency(&self) -> u32 {
        self.inner.latency()
    }
    fn look_ahead(&self) -> u32 {
        self.inner.look_ahead()
    }
    fn handle_init(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
        self.inner.handle_init(cx)
    }
    fn handle_tick_start(&mut self, cx: &mut Context<'_>) {
        self.inner.handle_tick_start(cx);
    }
    fn notify(&mut self, timeline: TimelineId, value: &Value) {
        self.inner.notify(timeline, value);
    }
    fn synchronize(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
        mark(Mark::SyncStart);
        let result = self.inner.synchronize(cx);
        mark(Mark::SyncEnd);
        result
    }
    fn has_work(&self) -> bool {
        self.inner.has_work()
    }
    fn resume(&mut self, cx: &mut Context<'_>) {
        let before = self.inner.phase();
        mark(Mark::ResumeStart);
        self.inner.resume(cx);
        mark(Mark::ResumeEnd);
        if before == Phase::Deliberating && self.inner.phase() == Phase::Executing {
            self.render();
        }
    }
    fn handle_request(&mut self, cx: &mut Context<'_>, goal: &Goal) -> Result<(), ReactorError> {
        self.inner.handle_request(cx, goal)
    }
    fn handle_recall(&mut self, cx: &mut Context<'_>, goal: GoalId) {
        self.inner.handle_recall(cx, goal);
    }
}

/// The Planning Reactor over the static memory, its world loaded from the embedded initial state. Not
/// inlined: the initial `Problem` is a stack temporary that must not stay in `run`'s frame.
#[inline(never)]
fn planning_reactor(
    domain: &'static Domain<'static>,
    mapping: &'static Mapping<'static>,
    model: &'static Model<'static>,
    paths: &'static mut Paths,
    mem: &'static mut PlanningMemory,
) -> Result<PlanningReactor<'static>, &'static str> {
    let mut initial = Problem::new();
    initial.parse(INITIAL_SRC, domain).map_err(|_| "domains/rover/initial.pddl does not parse")?;
    PlanningReactor::new(domain, mapping, model, paths, mem, &initial, Config::default())
        .map_err(|_| "the initial world does not fit")
}

/// What `setup` leaves for the mission loop.
struct Setup {
    agent: &'static mut Agent<'static>,
    mission: TimelineId,
    plans: &'static RefCell<PlanOut>,
    rover: &'static RefCell<Rover>,
}

/// Parses the embedded domain, mapping, model and initial state into their statics and builds the agent
/// with its five reactors; `Ok(None)` (after saying why) when something does not fit. Not inlined: the
/// values built here before they are moved into their statics are stack temporaries (an `Agent`, a
/// `Domain`), which must not stay in the mission loop's frame under every tick.
///
/// # Safety
/// Call once: it takes the unique references to the static structures.
#[inline(never)]
unsafe fn setup<const VALIDATE: bool>(out: &mut impl Write) -> Result<Option<Setup>, fmt::Error> {
    // SAFETY: `setup` is called once, so each slot is taken once; the types are `Zeroable` or written.
    let domain = unsafe { put(&DOMAIN, Domain::new) };
    if let Err(e) = domain.parse(DOMAIN_SRC) {
        writeln!(out, "domain error {e}")?;
        return Ok(None);
    }
    let domain: &'static Domain<'static> = domain;
    // SAFETY: as above.
    let mapping = unsafe { put(&MAPPING_PARSED, || Mapping::parse(MAPPING_SRC)) };
    let mapping = match mapping {
        Ok(m) => &*m,
        Err(e) => {
            writeln!(out, "mapping error {e:?}")?;
            return Ok(None);
        }
    };
    // SAFETY: as above.
    let model = unsafe { put(&MODEL_PARSED, || Model::parse(MODEL_SRC, domain)) };
    let model = match model {
        Ok(m) => &*m,
        Err(e) => {
            writeln!(out, "model error {e:?}")?;
            return Ok(None);
        }
    };
    // SAFETY: as above.
    let (mem, paths) = unsafe { (zeroed_mut(&MEMORY), init_mut(&PATHS, Paths)) };
    let reactor = match planning_reactor(domain, mapping, model, paths, mem) {
        Ok(r) if VALIDATE => {
            // SAFETY: as above.
            r.with_validator(unsafe { zeroed_mut(&VALIDATOR) })
        }
        Ok(r) => r,
        Err(e) => {
            writeln!(out, "{e}")?;
            return Ok(None);
        }
    };
    // SAFETY: as above.
    let plans = unsafe { init_mut(&PLAN_OUT, RefCell::new(PlanOut { text: Buf::new(), plans: 0 })) };
    let plans: &'static RefCell<PlanOut> = plans;
    // SAFETY: as above.
    let watched = unsafe { init_mut(&WATCHED, Watched { inner: reactor, domain, out: plans }) };
    let rover = Rover { at: (0, 0), ptu: (0, 0), battery: 100, running: [None; 4] };
    // SAFETY: as above.
    let rover: &'static RefCell<Rover> = unsafe { init_mut(&ROVER, RefCell::new(rover)) };
    let part = |index| Part { rover: Some(rover), index };
    // SAFETY: as above.
    let [p0, p1, p2, p3] = unsafe { init_mut(&PARTS, [part(0), part(1), part(2), part(3)]) };
    let executives = [
        Executive::new("RobotBase", p0),
        Executive::new("PTU", p1),
        Executive::new("Camera", p2),
        Executive::new("Communication", p3),
    ];
    // SAFETY: as above.
    let executives = unsafe { init_mut(&EXECUTIVES, executives) };
    // SAFETY: as above.
    let agent = unsafe { put(&AGENT, || Agent::new(TICK)) };
    let mut added = agent.add(watched).map(|_| ());
    for e in executives.iter_mut() {
        added = added.and_then(|()| agent.add(e).map(|_| ()));
    }
    if let Err(e) = added.and_then(|()| agent.init()) {
        writeln!(out, "agent error {e}")?;
        return Ok(None);
    }
    let Some(mission) = agent.timelines().find("Mission") else {
        writeln!(out, "no Mission timeline")?;
        return Ok(None);
    };
    Ok(Some(Setup { agent, mission, plans, rover }))
}

/// Runs the seed mission and prints its log, its plans and their hashes; `Ok(true)` when both goals
/// were achieved. With `VALIDATE` every plan is checked by the independent validator before it runs
/// (`PlanningReactor::with_validator`); without it the validator is not linked (no RAM). `stack` reads
/// the image's stack high-water mark, printed after the setup and after tick 0.
///
/// # Safety
/// Call once: it takes the unique references to the static structures.
pub unsafe fn run<const VALIDATE: bool>(
    out: &mut impl Write,
    stage: fn(u32),
    stack: fn() -> usize,
) -> Result<bool, fmt::Error> {
    // SAFETY: `run` is called once, so `STAGE` is written once, before any mark reads it.
    unsafe { init_mut(&STAGE, Some(stage)) };
    mark(Mark::Boot);
    // SAFETY: `run` is called once, so `setup` is.
    let Some(Setup { agent, mission, plans, rover }) = (unsafe { setup::<VALIDATE>(out) })? else {
        return Ok(false);
    };
    mark(Mark::Ready);
    writeln!(out, "stack after setup {}", stack())?;
    let goal = |file, waypoint, heading, priority| {
        Value::new("Communicating", &[file, waypoint, heading]).map(|v| Goal::new(mission, v, priority))
    };
    let mut goals: [Option<GoalId>; 2] = [None; 2];
    for (slot, g) in goals.iter_mut().zip([goal("f1", "w4-5", "h35-45", 10), goal("f2", "w5-2", "h55-45", 8)]) {
        *slot = g.ok().and_then(|g| agent.post_goal(g).ok());
    }
    writeln!(
        out,
        "seed mission: 7x7 grid, rover at w0-0; G1 f1 at w4-5 h35-45 (hard), G2 f2 at w5-2 h55-45 (soft, priority 8)"
    )?;
    let mut achieved = [false; 2];
    // SAFETY: as for `MARKS` in `mark_with`.
    let marks = unsafe { (*MARKS.ptr()).assume_init_ref() };
    let mut ticks = 0;
    while ticks < MAX_TICKS && !achieved.iter().all(|&a| a) {
        mark(Mark::TickStart);
        agent.tick(BUDGET);
        mark(Mark::TickEnd);
        ticks += 1;
        while let Some(e) = agent.log.pop() {
            // As the host prints it (`gotcha run`).
            writeln!(out, "{}", telemetry::text(&e, agent.timelines()))?;
            if let Event::GoalFeedback { goal, feedback: Feedback::Achieved } = e.event
                && let Some(i) = goals.iter().position(|&g| g == Some(goal))
                && let Some(a) = achieved.get_mut(i)
            {
                *a = true;
            }
        }
        let mut p = plans.borrow_mut();
        if !p.text.as_str().is_empty() || p.text.overflow {
            out.write_str(p.text.as_str())?;
            if p.text.overflow {
                writeln!(out, "plan text overflow")?;
                return Ok(false);
            }
            p.text.clear();
        }
        let mut m = marks.borrow_mut();
        writeln!(out, "; marks {}", m.as_str())?;
        if ticks == 1 {
            writeln!(out, "stack after tick 0 {}", stack())?;
        }
        m.clear();
    }
    let done = achieved.iter().filter(|&&a| a).count();
    let r = rover.borrow();
    writeln!(out)?;
    writeln!(out, "goals achieved: {done} of {}", achieved.len())?;
    writeln!(out, "rover at w{}-{}, battery {}", r.at.0, r.at.1, r.battery)?;
    writeln!(out, "{ticks} ticks, {} plans adopted", plans.borrow().plans)?;
    Ok(done == achieved.len())
}

/// Fills `[lo, hi)` (the free stack below the current frame) with a pattern, so [`stack_used`] can find
/// the deepest word ever written.
///
/// # Safety
/// `[lo, hi)` must be word-aligned memory no live data occupies (stack below the caller's frame).
pub unsafe fn paint(lo: *mut u32, hi: *mut u32) {
    let mut p = lo;
    while p < hi {
        // SAFETY: `p` is in `[lo, hi)`, free stack by the caller's promise; volatile so the loop is kept.
        unsafe { p.write_volatile(PAINT) };
        p = p.wrapping_add(1);
    }
}

pub const PAINT: u32 = 0xDEAD_BEEF;

/// Bytes of the stack `[lo, top)` ever used: from the top down to the lowest word no longer painted.
///
/// # Safety
/// `[lo, top)` is the stack region, readable.
pub unsafe fn stack_used(lo: *const u32, top: *const u32) -> usize {
    let mut p = lo;
    // SAFETY: `p` stays within `[lo, top)`, readable by the caller's promise.
    while p < top && unsafe { p.read_volatile() } == PAINT {
        p = p.wrapping_add(1);
    }
    top as usize - p as usize
}
