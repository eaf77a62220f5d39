//! The seed-mission pipeline both bare-metal images run: parse the embedded domain and problem, ground,
//! plan to the end of the search, polish, build the flexible plan and its STN, print the plan in IPC
//! format with its FNV-1a hash. Included by each port with `#[path]` (no crate of its own, so the
//! ports stay out of the main workspace and share no build state).
//!
//! Every large structure lives in a zeroed static (`.bss`), never on the stack: the stacks of the
//! targets are a few KiB, the structures tens of KiB.

use core::cell::UnsafeCell;
use core::fmt::{self, Write};
use core::mem::{MaybeUninit, size_of};
use gotcha_core::Zeroable;
use gotcha_core::flex::{self, FlexScratch};
use gotcha_core::ground::Grounder;
use gotcha_core::pddl::{Domain, Problem};
use gotcha_core::plan::search::{Planner, Progress, Solution};

use gotcha_core::plan::{Plan, Seconds};
use gotcha_core::stn::Stn;
use gotcha_core::task::Task;

const DOMAIN_SRC: &str = include_str!("../../domains/rover/domain.pddl");
const PROBLEM_SRC: &str = include_str!("../../domains/rover/seed.pddl");

/// Nodes expanded per `step` call, as the host does (the agent's per-tick slice).
const SLICE: u32 = 16;
/// Bound on `step` calls: the seed search is exhausted after ~53 expansions (4 slices); a bug that
/// never finishes must still end the run.
const MAX_STEPS: u32 = 4096;

/// Statically allocated, zero-initialised storage for one `T` (in `.bss`: costs RAM, no flash).
pub struct Slot<T>(UnsafeCell<MaybeUninit<T>>);

// SAFETY: the images are single-threaded without interrupts touching these; each slot is borrowed
// mutably once, by `Slots::take`, which `run` calls once.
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
static PROBLEM: Slot<Problem<'static>> = Slot::zeroed();
static GROUNDER: Slot<Grounder> = Slot::zeroed();
static TASK: Slot<Task> = Slot::zeroed();
static PLANNER: Slot<Planner> = Slot::zeroed();
static PLAN: Slot<Plan> = Slot::zeroed();
static STN: Slot<Stn> = Slot::zeroed();
static SCRATCH: Slot<FlexScratch> = Slot::zeroed();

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

/// FNV-1a, 64 bits, over bytes written through it: the plan's fingerprint, computed the same way by
/// the host check in `ports/run-images`.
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

/// The structure sizes on this target, printed so the budget can be checked against the real image.
pub fn print_sizes(out: &mut impl Write) -> fmt::Result {
    let rows: [(&str, usize); 9] = [
        ("pddl::Domain", size_of::<Domain<'static>>()),
        ("pddl::Problem", size_of::<Problem<'static>>()),
        ("ground::Grounder", size_of::<Grounder>()),
        ("task::Task", size_of::<Task>()),
        ("plan::search::Planner", size_of::<Planner>()),
        ("plan::search::Solution", size_of::<Solution>()),
        ("plan::Plan", size_of::<Plan>()),
        ("stn::Stn", size_of::<Stn>()),
        ("flex::FlexScratch", size_of::<FlexScratch>()),
    ];
    let mut total = 0;
    for (name, bytes) in rows {
        writeln!(out, "size {name} {bytes}")?;
        total += bytes;
    }
    writeln!(out, "size total {total}")
}

/// Where the pipeline has got to: the images call `stage` at each boundary, a symbol the
/// instruction-counting plugin watches (`gotcha_stage`).
#[derive(Clone, Copy)]
pub enum Stage {
    Start = 0,
    Parsed = 1,
    Grounded = 2,
    /// `Planner::start`: heuristic and successor preparation, initial state.
    Started = 3,
    /// `step` until the search is exhausted.
    Searched = 4,
    /// `polish` (action elimination).
    Planned = 5,
    /// `flex::build`: the flexible plan and its closed STN.
    Networked = 6,
}

/// Runs the seed mission and prints it; `Ok(true)` when the plan reaches the hard goal and the
/// preference (its metric is its makespan: no `is-violated` penalty).
///
/// # Safety
/// Call once: it takes the unique references to the static structures.
pub unsafe fn run(out: &mut impl Write, stage: fn(Stage)) -> Result<bool, fmt::Error> {
    // SAFETY: `run` is called once, so each slot is taken once; the types are `Zeroable` or written.
    let (domain, problem, grounder, task, planner, plan, stn, scratch) = unsafe {
        (
            init_mut(&DOMAIN, Domain::new()),
            init_mut(&PROBLEM, Problem::new()),
            zeroed_mut(&GROUNDER),
            zeroed_mut(&TASK),
            zeroed_mut(&PLANNER),
            init_mut(&PLAN, Plan::new()),
            zeroed_mut(&STN),
            zeroed_mut(&SCRATCH),
        )
    };
    stage(Stage::Start);
    if let Err(e) = domain.parse(DOMAIN_SRC) {
        writeln!(out, "domain error {e:?}")?;
        return Ok(false);
    }
    if let Err(e) = problem.parse(PROBLEM_SRC, domain) {
        writeln!(out, "problem error {e:?}")?;
        return Ok(false);
    }
    stage(Stage::Parsed);
    if let Err(e) = grounder.ground(domain, problem, task) {
        writeln!(out, "grounding error {e:?}")?;
        return Ok(false);
    }
    stage(Stage::Grounded);
    // How much of each pool the seed mission fills: what a smaller flight profile must keep.
    writeln!(
        out,
        "; used: domain {} actions {} params {} terms {} conditions {} effects {} exprs; problem {} objects \
         {} init {} values {} terms; task {} facts {} vars {} actions {} args {} lits {} conditions {} effects \
         {} linears {} terms",
        domain.actions.len(),
        domain.params.len(),
        domain.terms.len(),
        domain.conditions.len(),
        domain.effects.len(),
        domain.exprs.len(),
        problem.objects.len(),
        problem.init.len(),
        problem.values.len(),
        problem.terms.len(),
        task.facts.len(),
        task.vars.len(),
        task.actions.len(),
        task.args.len(),
        task.lits.len(),
        task.conditions.len(),
        task.effects.len(),
        task.linears.len(),
        task.terms.len(),
    )?;
    let mut outcome = None;
    if let Err(limit) = planner.start(task) {
        writeln!(out, "planner limit {limit}")?;
        return Ok(false);
    }
    stage(Stage::Started);
    let mut steps = 0;
    while outcome.is_none() && steps < MAX_STEPS {
        if let Progress::Done(o) = planner.step(task, SLICE) {
            outcome = Some(o);
        }
        steps += 1;
    }
    stage(Stage::Searched);
    planner.polish(task);
    // Borrowed from the planner, not copied: a `Solution` is 3 KiB, too much for a stack temporary.
    let Some(solution) = planner.best() else {
        writeln!(out, "no plan ({outcome:?})")?;
        return Ok(false);
    };
    stage(Stage::Planned);
    let flexible = match flex::build(task, solution, solution.makespan, stn, scratch) {
        Ok(f) => f,
        Err(e) => {
            writeln!(out, "flexible plan error {e:?}")?;
            return Ok(false);
        }
    };
    stage(Stage::Networked);
    writeln!(
        out,
        "; search: {outcome:?}, {} expanded, {} generated, {} steps, stn {} points",
        planner.expanded,
        planner.generated,
        flexible.steps.len(),
        stn.points()
    )?;
    // `Plan::from_solution` returns a 5 KiB plan by value (a stack temporary); fill the static one.
    plan.steps.clear();
    for &(a, placement) in &solution.steps {
        let Some(act) = task.action(a) else { continue };
        let step = gotcha_core::plan::Step {
            start: placement.start,
            duration: placement.duration,
            action: act.schema,
            args: act.args.of(&task.args).iter().copied().collect(),
        };
        if plan.steps.push(step).is_err() {
            writeln!(out, "plan too long")?;
            return Ok(false);
        }
    }
    let mut fnv = Fnv::new(out);
    write!(fnv, "{}", plan.display(domain, problem))?;
    let hash = fnv.hash;
    writeln!(out, "; metric {}", solution.metric)?;
    writeln!(out, "; makespan {}", Seconds(solution.makespan.0))?;
    writeln!(out, "plan-hash {hash:016x}")?;
    Ok(!solution.steps.is_empty() && solution.metric.raw() == solution.makespan.0)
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
