//! The missions both bare-metal images run, end to end through the whole agent, as `gotcha run` does
//! on the host (`hosted/src/mission.rs`), assembled by the same builder
//! (`gotcha_core::agent::controller`): the Planning Reactor (the rover domain, initial state, timeline
//! mapping and reactor model embedded from `domains/rover/`), the five executive reactors over the core's
//! simulated rover (`gotcha_core::sim`, an open 7x7 grid) and the Commanding reactor, one-second ticks.
//! Ground's E4 file `domains/rover/tc/e4-goals-authenticated.tc` (the seed goals with a MAC under key 1
//! of the laboratory's `domains/rover/keys/lab.keys`, which the Commanding reactor is provisioned with:
//! authentication on, as in flight) is uplinked through the mailbox before tick 0 (as the C ABI's
//! `tests/c/seed_mission.c` and the host's `authenticated` scenario do); the Commanding reactor posts
//! its goals G1 `Communicating(f1, w4-5, h35-45)` priority 10 and G2 `Communicating(f2, w5-2, h55-45)`
//! priority 8 on the Mission timeline, and the mission runs until both are `Achieved` or [`MAX_TICKS`].
//! Then the twelve goals of `domains/rover/tc/e4-twelve-goals-authenticated.tc` are uplinked at once, more
//! than the flight profile plans in detail at a time (`MAX_BATCH_GOALS`), until all are achieved or
//! [`MAX_TWELVE_TICKS`] more ticks.
//! Every plan the reactor adopts is printed in IPC format with its FNV-1a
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
use gotcha_core::agent::commanding::{Commanding, Mailbox};
use gotcha_core::agent::controller::{self, Parsed, Reactors, Texts};
use gotcha_core::agent::executive::Executive;
use gotcha_core::agent::model::Model;
use gotcha_core::agent::planning::{Config, Phase, PlanningMemory, PlanningReactor};
use gotcha_core::agent::{Agent, Context, Event, Feedback, Goal, GoalId, Reactor, ReactorError, Tick, TimelineId};
use gotcha_core::agent::telemetry;
use gotcha_core::value::Value;
use gotcha_core::flex::FlexScratch;
use gotcha_core::ground::Grounder;
use gotcha_core::pddl::{Domain, Problem};
use gotcha_core::plan::search::{Planner, Solution};
use gotcha_core::plan::validate::Validator;
use gotcha_core::plan::{Plan, Seconds};
use gotcha_core::sim::{DEVICES, Map, PathPlanner, Record, Sim, SimDevice};
use gotcha_core::stn::Stn;
use gotcha_core::task::Task;
use gotcha_core::tc::{Key, Keyring, Level};
use gotcha_core::time::Duration;
use gotcha_core::timeline::Mapping;
use gotcha_core::limits::{MAX_BATCH_GOALS, MAX_CHECKPOINT};
use gotcha_core::port::NvmMemory;

// The images are flight software: the flight capacities, whatever else is built.
const _: () = assert!(matches!(gotcha_core::limits::PROFILE, gotcha_core::limits::Profile::Flight));

const DOMAIN_SRC: &str = include_str!("../../domains/rover/domain.pddl");
const INITIAL_SRC: &str = include_str!("../../domains/rover/initial.pddl");
const MAPPING_SRC: &str = include_str!("../../domains/rover/timelines.txt");
const MODEL_SRC: &str = include_str!("../../domains/rover/reactor.txt");
/// Ground's E4 file with the seed mission's two goals, authenticated with key 1 of [`KEYS`].
const E4_GOALS: &str = include_str!("../../domains/rover/tc/e4-goals-authenticated.tc");
/// The second mission's file: twelve goals at once, more than a plan details at a time.
const E4_TWELVE_GOALS: &str = include_str!("../../domains/rover/tc/e4-twelve-goals-authenticated.tc");
/// The laboratory's telecommand keys (a flight image is provisioned with its own).
const KEYS: &str = include_str!("../../domains/rover/keys/lab.keys");
/// The simulated grid: 7 x 7 cells, no obstacles (the host's seed scenario), and the battery at start.
const GRID: i64 = 7;
const BATTERY: i64 = 100;

/// One simulated second per tick.
const TICK: Duration = Duration(1_000_000);
/// Deliberation steps per tick, as the host's seed scenario gives (`Scenario::seed`).
const BUDGET: u32 = 16;
/// The host's seed scenario runs 300 ticks; with the goals uplinked as an E4 file both are achieved at
/// tick 125 (the host's `e4-goals` scenario; posted directly, at 124).
pub const MAX_TICKS: Tick = 300;
/// Ticks the twelve-goal mission may take after the seed mission.
pub const MAX_TWELVE_TICKS: Tick = 1500;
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

/// The parsed domain, mapping and model (zeroed: unwritten slots the builder fills).
static PARSED: Slot<Parsed<'static>> = Slot::zeroed();
static MEMORY: Slot<PlanningMemory> = Slot::zeroed();
static VALIDATOR: Slot<Validator> = Slot::zeroed();
static SIM: Slot<RefCell<Sim>> = Slot::zeroed();
static PATHS: Slot<PathPlanner<'static>> = Slot::zeroed();
static WATCHED: Slot<Watched<'static>> = Slot::zeroed();
static SIM_DEVICES: Slot<[SimDevice<'static>; DEVICES.len()]> = Slot::zeroed();
static MAILBOX: Slot<RefCell<Mailbox>> = Slot::zeroed();
static REACTORS: Slot<Reactors<'static>> = Slot::zeroed();
static AGENT: Slot<Agent<'static>> = Slot::zeroed();
static PLAN_OUT: Slot<RefCell<PlanOut>> = Slot::zeroed();
static NVM: Slot<NvmMemory<'static>> = Slot::zeroed();

/// The checkpoint's non-volatile memory: two slots in the linker's `.nvm` region, outside the RAM
/// budget as a rover's MRAM is (`memory.x`, `link.ld`); not loaded or zeroed at boot, so a checkpoint
/// would survive a reset of the processor (QEMU starts it zeroed: the image cold-starts).
#[unsafe(link_section = ".nvm")]
static NVM_BYTES: Slot<[u8; 2 * MAX_CHECKPOINT]> = Slot::zeroed();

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
    let rows: [(&str, usize); 20] = [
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
        ("agent::commanding::Commanding", size_of::<Commanding<'static>>()),
        ("agent::commanding::Mailbox", size_of::<RefCell<Mailbox>>()),
        ("agent::controller::Reactors", size_of::<Reactors<'static>>()),
        ("sim::Sim", size_of::<Sim>()),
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

/// What `setup` leaves for the mission loop.
struct Setup {
    agent: &'static mut Agent<'static>,
    mission: TimelineId,
    plans: &'static RefCell<PlanOut>,
    sim: &'static RefCell<Sim>,
    mailbox: &'static RefCell<Mailbox>,
}

/// Builds the simulated rover and the whole agent in their statics (`gotcha_core::agent::controller`:
/// the embedded texts parsed in place, the Planning Reactor in its stage-mark wrapper, an executive per
/// device, the Commanding reactor); `Ok(None)` (after saying why) when something does not fit. Not
/// inlined: the values built here before they are moved into their statics are stack temporaries (an
/// `Agent`, the `Reactors`), which must not stay in the mission loop's frame under every tick.
///
/// # Safety
/// Call once: it takes the unique references to the static structures.
#[inline(never)]
unsafe fn setup<const VALIDATE: bool>(out: &mut impl Write) -> Result<Option<Setup>, fmt::Error> {
    let texts = Texts { domain: DOMAIN_SRC, timelines: MAPPING_SRC, model: MODEL_SRC, initial: INITIAL_SRC };
    let Ok(map) = Map::open(GRID, GRID) else {
        writeln!(out, "a {GRID}x{GRID} grid does not fit")?;
        return Ok(None);
    };
    // SAFETY: `setup` is called once, so each slot is taken once; the types are `Zeroable` or written.
    let sim: &'static RefCell<Sim> = unsafe { put(&SIM, || RefCell::new(Sim::new(map, BATTERY))) };
    // SAFETY: as above.
    let (parsed, mem) = unsafe { (zeroed_mut(&PARSED), zeroed_mut(&MEMORY)) };
    // SAFETY: as above.
    let paths = unsafe { init_mut(&PATHS, PathPlanner { sim }) };
    let planning = match controller::planning(&texts, parsed, paths, mem, Config::default()) {
        Ok(p) => p,
        Err(e) => {
            writeln!(out, "load error: {e}")?;
            return Ok(None);
        }
    };
    let reactor = match VALIDATE {
        // SAFETY: as above.
        true => planning.reactor.with_validator(unsafe { zeroed_mut(&VALIDATOR) }),
        false => planning.reactor,
    };
    // SAFETY: as above.
    let plans = unsafe { init_mut(&PLAN_OUT, RefCell::new(PlanOut { text: Buf::new(), plans: 0 })) };
    let plans: &'static RefCell<PlanOut> = plans;
    // SAFETY: as above.
    let watched = unsafe { init_mut(&WATCHED, Watched { inner: reactor, domain: planning.domain, out: plans }) };
    // SAFETY: as above.
    let devices = unsafe { init_mut(&SIM_DEVICES, core::array::from_fn(|device| SimDevice { sim, device })) };
    // SAFETY: as above.
    let mailbox: &'static RefCell<Mailbox> = unsafe { put(&MAILBOX, || RefCell::new(Mailbox::new())) };
    let mut keys = Keyring::new();
    for line in KEYS.lines().filter(|l| l.starts_with("KEY")) {
        match Key::parse(line).map(|key| keys.provision(key)) {
            Ok(Ok(())) => {}
            _ => {
                writeln!(out, "bad key line: {line}")?;
                return Ok(None);
            }
        }
    }
    // SAFETY: as above.
    let reactors = unsafe { put(&REACTORS, || Reactors::new(mailbox, Level::E4, keys)) };
    for (device, name) in devices.iter_mut().zip(DEVICES) {
        if let Err(e) = reactors.executive(name, device) {
            writeln!(out, "agent error {e}")?;
            return Ok(None);
        }
    }
    // SAFETY: as above.
    let agent = unsafe { put(&AGENT, || Agent::new(TICK)) };
    let mission = match reactors.attach(watched, agent) {
        Ok(Some(mission)) => mission,
        Ok(None) => {
            writeln!(out, "no Mission timeline")?;
            return Ok(None);
        }
        Err(e) => {
            writeln!(out, "agent error {e}")?;
            return Ok(None);
        }
    };
    // SAFETY: as above (the bytes of a `.nvm` that was never written are any bytes: valid `u8`s, which
    // the checkpoint's CRC tells from a checkpoint).
    let nvm = unsafe { init_mut(&NVM, NvmMemory::new((*NVM_BYTES.ptr()).assume_init_mut())) };
    agent.recover(nvm, texts.fingerprint());
    Ok(Some(Setup { agent, mission, plans, sim, mailbox }))
}

/// Runs the seed mission, then the twelve-goal one, and prints their log, their plans and the plans'
/// hashes; `Ok(true)` when every goal of both was achieved. With `VALIDATE` every plan is checked by the
/// independent validator before it runs (`PlanningReactor::with_validator`); without it the validator is
/// not linked (no RAM). `stack` reads the image's stack high-water mark, printed after the setup and after
/// tick 0.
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
    let Some(mut setup) = (unsafe { setup::<VALIDATE>(out) })? else {
        return Ok(false);
    };
    mark(Mark::Ready);
    writeln!(out, "stack after setup {}", stack())?;
    let mut ticks = 0;
    writeln!(
        out,
        "seed mission: 7x7 grid, rover at w0-0; G1 f1 at w4-5 h35-45 (hard), G2 f2 at w5-2 h55-45 (soft, priority 8), \
         uplinked as an E4 file"
    )?;
    if phase::<2>(out, &mut setup, E4_GOALS, MAX_TICKS, &mut ticks, stack)? != 2 {
        return Ok(false);
    }
    writeln!(
        out,
        "twelve-goal mission: 12 goals at 6 waypoints (8 hard, 4 soft) uplinked at once as an E4 file, more than \
         the flight profile plans in detail at a time ({MAX_BATCH_GOALS})"
    )?;
    Ok(phase::<12>(out, &mut setup, E4_TWELVE_GOALS, ticks + MAX_TWELVE_TICKS, &mut ticks, stack)? == 12)
}

/// Uplinks the E4 `file` of `N` goals and ticks until the Commanding reactor's `N` goals are `Achieved` or
/// the tick count reaches `until`, printing each tick's log, adopted plans and stage marks; prints and
/// returns how many were achieved.
fn phase<const N: usize>(
    out: &mut impl Write,
    setup: &mut Setup,
    file: &str,
    until: Tick,
    ticks: &mut Tick,
    stack: fn() -> usize,
) -> Result<usize, fmt::Error> {
    let Setup { agent, mission, plans, sim, mailbox } = setup;
    if let Err(limit) = mailbox.borrow_mut().submit(file.as_bytes()) {
        writeln!(out, "the E4 file does not fit the mailbox: {limit}")?;
        return Ok(0);
    }
    // The mission goals, as the Commanding reactor posts them from the file.
    let mut goals: [Option<GoalId>; N] = [None; N];
    let (mut pictures, mut sent) = (0, 0);
    let mut achieved = [false; N];
    // SAFETY: as for `MARKS` in `mark_with`.
    let marks = unsafe { (*MARKS.ptr()).assume_init_ref() };
    while *ticks < until && !achieved.iter().all(|&a| a) {
        mark(Mark::TickStart);
        agent.tick(BUDGET);
        mark(Mark::TickEnd);
        *ticks += 1;
        while let Some(e) = agent.log.pop() {
            // As the host prints it (`gotcha run`).
            writeln!(out, "{}", telemetry::text(&e, agent.timelines()))?;
            match e.event {
                Event::GoalPosted { goal, timeline, from: Some(_), .. } if timeline == *mission => {
                    if let Some(slot) = goals.iter_mut().find(|g| g.is_none()) {
                        *slot = Some(goal);
                    }
                }
                Event::GoalFeedback { goal, feedback: Feedback::Achieved } => {
                    if let Some(i) = goals.iter().position(|&g| g == Some(goal))
                        && let Some(a) = achieved.get_mut(i)
                    {
                        *a = true;
                    }
                }
                _ => {}
            }
        }
        while let Some(r) = sim.borrow_mut().pop_record() {
            match r {
                Record::Picture(..) => pictures += 1,
                Record::Sent(_) => sent += 1,
                Record::Command(..) => {}
            }
        }
        let mut p = plans.borrow_mut();
        if !p.text.as_str().is_empty() || p.text.overflow {
            out.write_str(p.text.as_str())?;
            if p.text.overflow {
                writeln!(out, "plan text overflow")?;
                return Ok(0);
            }
            p.text.clear();
        }
        let mut m = marks.borrow_mut();
        writeln!(out, "; marks {}", m.as_str())?;
        if *ticks == 1 {
            writeln!(out, "stack after tick 0 {}", stack())?;
        }
        m.clear();
    }
    let done = achieved.iter().filter(|&&a| a).count();
    let r = sim.borrow();
    writeln!(out)?;
    writeln!(out, "goals achieved: {done} of {N}")?;
    let (at, battery) = (r.at, r.battery);
    writeln!(out, "rover at w{}-{}, battery {battery}; {pictures} pictures taken, {sent} files sent", at.0, at.1)?;
    writeln!(out, "{ticks} ticks, {} plans adopted", plans.borrow().plans)?;
    Ok(done)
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
