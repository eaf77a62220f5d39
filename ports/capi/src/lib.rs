//! The C ABI of the gotcha controller, for flight software (TASTE-wrappable): the `extern "C"`
//! functions of `include/gotcha.h`, in this rlib so that they are unit-tested; `staticlib/` wraps them
//! into `libgotcha.a` with the panic handler.
//!
//! # Design
//! - **Caller-owned memory.** `gotcha_init(mem, len)` takes a buffer of at least [`GOTCHA_MEM_SIZE`]
//!   bytes aligned to [`GOTCHA_MEM_ALIGN`] (`struct gotcha_mem` is such a buffer, for a `static`):
//!   the whole controller lives there, no allocator, no globals, several controllers possible. The
//!   sizes are `size_of`/`align_of` of the Rust controller, checked at compile time against
//!   [`gotcha_mem`]; `gotcha_layout.h` gives their values per data model. The buffer MUST NOT be
//!   moved, copied or freed while the controller is in use: the agent borrows its own parts there.
//! - **The domain texts are the caller's.** `gotcha_load` parses the PDDL domain, the timeline mapping,
//!   the Planning Reactor's model and the initial state in place, without copying: the texts MUST
//!   stay alive and unchanged as long as the controller is used (for flight software, `const` data).
//! - **Reset recovery.** `config->nvm` is caller-owned memory that survives a processor reset: the two
//!   slots of the core's checkpoint (`gotcha_core::agent::checkpoint`), written after every tick that
//!   logged anything. After a reset the caller `gotcha_init`s the controller's buffer again and loads the
//!   same texts with the same NVM buffer: `gotcha_load` restores the newest checkpoint (telemetry
//!   `Restored`) or starts from the initial state (`ColdStart` and why). That line, sent during
//!   `gotcha_load`, is the only answer (the result is `OK` either way, and there is no query function):
//!   ground needs it anyway, and the integrator goes on the same way (reports every executive
//!   timeline's state). Without NVM (`nvm_len` 0) nothing is kept and nothing of it is told: recovering
//!   from an empty memory would log a `ColdStart` at every load and a `CheckpointFailed` after every
//!   tick, alarms for a memory the platform chose not to have.
//! - **Provided functions** (`gotcha_init`, `gotcha_load`, `gotcha_uplink`, `gotcha_observe`,
//!   `gotcha_post_goal`, `gotcha_tick`) each null-check, convert, call the core and map the result to a
//!   [`gotcha_result`]. They are not thread-safe: one controller, one thread (a TASTE function).
//! - **Required functions** (`gotcha_platform_*`, declared here, defined by the integrator): send a
//!   command to the functional layer, emit one telemetry line and its space packet, evaluate an external
//!   function, and the panic/FDIR hook. They MUST NOT call a provided function: such a call returns
//!   `GOTCHA_RESULT_REENTERED`.
//! - **No clock function.** The agent's time is its tick counter times the tick length given to
//!   `gotcha_load` (T-REX: the tick is the unit of time): the integrator calls `gotcha_tick` once per
//!   period, and the time of a command is passed to `gotcha_platform_command`. Reading a clock inside
//!   would make the controller's time differ from the one its plans and their STN are built on, and a
//!   run could not be replayed from its telemetry.
//! - **Observations.** Each executive timeline (one per timeline of the mapping, then one per timeline
//!   the model observes that the mapping does not name: `RobotBase`, `PTU`, `Camera`, `Communication`
//!   and `Power`, the battery's `Level(N)`, for the rover) holds what the functional layer last delivered with
//!   `gotcha_observe` (`At(w4-5)`, `Idle`, `Failed`): report a change when it happens, an activity's end
//!   at least. After an accepted command the timeline holds the activity until the next report, and
//!   the activity is always shown to the executive once, even if its end is reported before the next
//!   tick (the port contract of `gotcha_core::port::Device::state`).
//! - **Telemetry.** After each tick (and each load with NVM) every new transaction-log entry goes to
//!   `gotcha_platform_telemetry` as one JSON line with its event id, then to `gotcha_platform_packet` as
//!   one CCSDS space packet with a PUS-C secondary header (`gotcha_core::agent::pus`); a telecommand
//!   file's verdict (`TcAccepted`, `TcRejected`), a goal's fate (`GoalFeedback`) and the checkpoint's
//!   (`Restored`, `ColdStart`, `CheckpointFailed`) come that way. After a tick that logged `PlanReady`,
//!   each token of the plan in force follows the same way (`PlanToken`, id 25: step, timeline, value
//!   and its start and end windows), so ground sees every adopted plan. A load error is a JSON line only.
//!
//! # Result codes
//! In bands: `0` ok; `1xx` what planning and execution came to during a tick (not a failure of the
//! call); `2xx` a fixed capacity ran out; `3xx` the caller's error (nothing was changed); `4xx` an
//! internal error (a bug: please report).
#![no_std]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing))]

pub mod controller;
pub mod platform;
pub mod telemetry;
pub mod text;

use controller::{Access, Handle, Setup, State};
use core::ffi::{c_char, c_void};
use gotcha_core::agent::controller::{LoadError, Texts};
use gotcha_core::agent::pus::PacketWriter;
use gotcha_core::agent::telemetry::{PlanEntry, Record};
use gotcha_core::agent::{Agent, AgentError, Event, Goal, Timelines};
use gotcha_core::limits::{Limit, MAX_CHECKPOINT, MAX_TC_FILE};
use gotcha_core::pddl::ErrorKind;
use gotcha_core::tc::{Keyring, Level};
use gotcha_core::time::{Duration, Time};
use gotcha_core::value::{Value, ValueError};
use text::{BadText, JsonLine};

pub use controller::{GOTCHA_MEM_ALIGN, GOTCHA_MEM_SIZE, GOTCHA_MEM_WORDS, gotcha_mem};
pub use platform::{
    GOTCHA_COMMAND_ACCEPTED, GOTCHA_COMMAND_BUSY, GOTCHA_COMMAND_FAULT, GOTCHA_COMMAND_UNKNOWN, MAX_EXECUTIVES,
    command_code, gotcha_platform_command, gotcha_platform_evaluate, gotcha_platform_packet, gotcha_platform_panic,
    gotcha_platform_telemetry,
};
pub use telemetry::{GOTCHA_EVENT_LOAD_ERROR, GOTCHA_MAX_PACKET, GOTCHA_TELEMETRY_LINE};

// libgotcha.a is flight software: it never links the ground capacities, whatever else is built with it.
const _: () = assert!(matches!(gotcha_core::limits::PROFILE, gotcha_core::limits::Profile::Flight));

/// What a provided function did. Numbered in bands, never reused: 0 ok, 1xx planning and execution
/// outcome of a tick, 2xx resource limit, 3xx caller error, 4xx internal error.
#[repr(u32)]
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[allow(non_camel_case_types)]
pub enum gotcha_result {
    /// Done.
    Ok = 0,
    /// 1xx. No plan reaches the hard goals: nothing is dispatched, the Commanding reactor lowers the
    /// autonomy to E3 and stops the rover (telemetry `NoPlan`, `AutonomyChanged`).
    NoPlan = 100,
    /// 1xx. A reactor failed to synchronise and was isolated; its timelines hold `Failed`.
    ReactorFailed = 101,
    /// 1xx. The independent validator refused a plan, which was not run.
    PlanInvalid = 102,
    /// 1xx. A telecommand file was rejected whole (telemetry `TcRejected` says why).
    TcRejected = 103,
    /// 1xx. A telecommand could not be run (its device refused it).
    CommandFailed = 104,
    /// 1xx. The Planning Reactor deliberated past its latency without a plan yet (a larger budget helps).
    LatencyExceeded = 105,
    /// 2xx. A capacity of the core ran out (`gotcha_core::limits`); telemetry may say which.
    Limit = 200,
    /// 2xx. A telecommand file is already waiting for the next tick: uplink again after it.
    MailboxFull = 201,
    /// 2xx. A telecommand file longer than `MAX_TC_FILE` bytes.
    TcFileTooLong = 202,
    /// 2xx. A name (state, object, timeline) longer than `MAX_NAME` bytes.
    NameTooLong = 203,
    /// 2xx. A value with more than `MAX_VALUE_ARGS` arguments.
    TooManyArguments = 204,
    /// 2xx. A text of `gotcha_load` does not fit a capacity of the parser or the initial world
    /// (telemetry `LoadError` names it).
    DomainTooLarge = 205,
    /// 2xx. The mapping names more executive timelines than the controller has reactors for.
    TooManyTimelines = 206,
    /// 2xx. The agent's goal queue is full.
    GoalQueueFull = 207,
    /// 2xx. The Planning Reactor could not write or ground a problem (a capacity ran out): no plan.
    ProblemTooLarge = 208,
    /// 2xx. Telemetry entries were lost: the log ring filled within one tick.
    TelemetryLost = 209,
    /// 3xx. A required pointer is null.
    NullPointer = 300,
    /// 3xx. The buffer is smaller than `GOTCHA_MEM_SIZE`.
    BufferTooSmall = 301,
    /// 3xx. The buffer is not aligned to `GOTCHA_MEM_ALIGN`.
    Misaligned = 302,
    /// 3xx. The buffer was never given to `gotcha_init` (or was overwritten).
    NotInitialised = 303,
    /// 3xx. `gotcha_load` has not succeeded yet.
    NotLoaded = 304,
    /// 3xx. A domain is already loaded: `gotcha_init` again to start over.
    AlreadyLoaded = 305,
    /// 3xx. A text is not UTF-8, or a string has no NUL within its bound.
    BadText = 306,
    /// 3xx. The PDDL domain does not parse (telemetry `LoadError`: line, column, why).
    BadDomain = 307,
    /// 3xx. The initial-state problem does not parse against the domain.
    BadInitialState = 308,
    /// 3xx. The timeline mapping does not parse.
    BadTimelines = 309,
    /// 3xx. The Planning Reactor's model does not parse against the domain.
    BadModel = 310,
    /// 3xx. A value is not `State` or `State(arg, ...)`.
    BadValue = 311,
    /// 3xx. No such timeline (for `gotcha_observe`: no executive timeline of that name).
    UnknownTimeline = 312,
    /// 3xx. A configuration field out of range (tick length <= 0, level not 1..4, `nvm` null with an
    /// `nvm_len`).
    BadConfig = 313,
    /// 3xx. A provided function was called from a required one (or from another thread).
    Reentered = 314,
    /// 4xx. The controller is inconsistent: a bug.
    Internal = 400,
    /// 4xx. The reactors could not be assembled (a timeline owned twice, a dependency cycle, a reactor
    /// that failed to initialise): the mapping and model contradict each other or the controller is
    /// wrong.
    AgentInit = 401,
}

impl gotcha_result {
    /// Every code, in order.
    pub const ALL: [gotcha_result; 34] = {
        use gotcha_result::*;
        [
            Ok,
            NoPlan,
            ReactorFailed,
            PlanInvalid,
            TcRejected,
            CommandFailed,
            LatencyExceeded,
            Limit,
            MailboxFull,
            TcFileTooLong,
            NameTooLong,
            TooManyArguments,
            DomainTooLarge,
            TooManyTimelines,
            GoalQueueFull,
            ProblemTooLarge,
            TelemetryLost,
            NullPointer,
            BufferTooSmall,
            Misaligned,
            NotInitialised,
            NotLoaded,
            AlreadyLoaded,
            BadText,
            BadDomain,
            BadInitialState,
            BadTimelines,
            BadModel,
            BadValue,
            UnknownTimeline,
            BadConfig,
            Reentered,
            Internal,
            AgentInit,
        ]
    };

    /// The code's name as in the header, NUL-terminated.
    pub const fn name(self) -> &'static core::ffi::CStr {
        use gotcha_result::*;
        match self {
            Ok => c"GOTCHA_RESULT_OK",
            NoPlan => c"GOTCHA_RESULT_NO_PLAN",
            ReactorFailed => c"GOTCHA_RESULT_REACTOR_FAILED",
            PlanInvalid => c"GOTCHA_RESULT_PLAN_INVALID",
            TcRejected => c"GOTCHA_RESULT_TC_REJECTED",
            CommandFailed => c"GOTCHA_RESULT_COMMAND_FAILED",
            LatencyExceeded => c"GOTCHA_RESULT_LATENCY_EXCEEDED",
            Limit => c"GOTCHA_RESULT_LIMIT",
            MailboxFull => c"GOTCHA_RESULT_MAILBOX_FULL",
            TcFileTooLong => c"GOTCHA_RESULT_TC_FILE_TOO_LONG",
            NameTooLong => c"GOTCHA_RESULT_NAME_TOO_LONG",
            TooManyArguments => c"GOTCHA_RESULT_TOO_MANY_ARGUMENTS",
            DomainTooLarge => c"GOTCHA_RESULT_DOMAIN_TOO_LARGE",
            TooManyTimelines => c"GOTCHA_RESULT_TOO_MANY_TIMELINES",
            GoalQueueFull => c"GOTCHA_RESULT_GOAL_QUEUE_FULL",
            ProblemTooLarge => c"GOTCHA_RESULT_PROBLEM_TOO_LARGE",
            TelemetryLost => c"GOTCHA_RESULT_TELEMETRY_LOST",
            NullPointer => c"GOTCHA_RESULT_NULL_POINTER",
            BufferTooSmall => c"GOTCHA_RESULT_BUFFER_TOO_SMALL",
            Misaligned => c"GOTCHA_RESULT_MISALIGNED",
            NotInitialised => c"GOTCHA_RESULT_NOT_INITIALISED",
            NotLoaded => c"GOTCHA_RESULT_NOT_LOADED",
            AlreadyLoaded => c"GOTCHA_RESULT_ALREADY_LOADED",
            BadText => c"GOTCHA_RESULT_BAD_TEXT",
            BadDomain => c"GOTCHA_RESULT_BAD_DOMAIN",
            BadInitialState => c"GOTCHA_RESULT_BAD_INITIAL_STATE",
            BadTimelines => c"GOTCHA_RESULT_BAD_TIMELINES",
            BadModel => c"GOTCHA_RESULT_BAD_MODEL",
            BadValue => c"GOTCHA_RESULT_BAD_VALUE",
            UnknownTimeline => c"GOTCHA_RESULT_UNKNOWN_TIMELINE",
            BadConfig => c"GOTCHA_RESULT_BAD_CONFIG",
            Reentered => c"GOTCHA_RESULT_REENTERED",
            Internal => c"GOTCHA_RESULT_INTERNAL",
            AgentInit => c"GOTCHA_RESULT_AGENT_INIT",
        }
    }

    /// The band: 0 ok, 1 outcome, 2 limit, 3 caller error, 4 internal.
    pub const fn band(self) -> u32 {
        self as u32 / 100
    }
}

impl From<Access> for gotcha_result {
    fn from(a: Access) -> Self {
        match a {
            Access::Null => gotcha_result::NullPointer,
            Access::Misaligned => gotcha_result::Misaligned,
            Access::TooSmall => gotcha_result::BufferTooSmall,
            Access::NotInitialised => gotcha_result::NotInitialised,
            Access::NotLoaded => gotcha_result::NotLoaded,
            Access::AlreadyLoaded => gotcha_result::AlreadyLoaded,
            Access::Reentered => gotcha_result::Reentered,
        }
    }
}

impl From<BadText> for gotcha_result {
    fn from(b: BadText) -> Self {
        match b {
            BadText::Null => gotcha_result::NullPointer,
            BadText::Invalid => gotcha_result::BadText,
        }
    }
}

impl From<Limit> for gotcha_result {
    fn from(l: Limit) -> Self {
        match l {
            Limit::Name => gotcha_result::NameTooLong,
            Limit::ValueArgs => gotcha_result::TooManyArguments,
            Limit::Messages => gotcha_result::GoalQueueFull,
            Limit::TcFile => gotcha_result::TcFileTooLong,
            _ => gotcha_result::Limit,
        }
    }
}

impl From<ValueError> for gotcha_result {
    fn from(e: ValueError) -> Self {
        match e {
            ValueError::Syntax => gotcha_result::BadValue,
            ValueError::LimitReached(l) => l.into(),
        }
    }
}

/// A text and its length in bytes (not NUL-terminated).
#[repr(C)]
#[derive(Clone, Copy)]
pub struct gotcha_text {
    pub ptr: *const u8,
    pub len: usize,
}

/// The texts of a domain (for the rover, `domains/rover/{domain.pddl,timelines.txt,reactor.txt,
/// initial.pddl}`). The controller borrows them: they MUST outlive it, unchanged.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct gotcha_domain {
    /// The PDDL domain.
    pub pddl: gotcha_text,
    /// Which action runs on which timeline (`gotcha_core::timeline`).
    pub timelines: gotcha_text,
    /// The Planning Reactor's model (`gotcha_core::agent::model`).
    pub reactor: gotcha_text,
    /// The initial state, as a PDDL problem whose goal is ignored.
    pub initial: gotcha_text,
}

/// How the controller runs.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct gotcha_config {
    /// The length of a tick, microseconds (> 0): the period at which the integrator calls `gotcha_tick`.
    pub tick_us: i64,
    /// The ECSS-E-70-11 autonomy level at start, 1 to 4 (E1 .. E4).
    pub level: u32,
    /// Whether every plan is checked by the independent validator before it runs (recommended).
    pub validate: bool,
    /// Memory that survives a processor reset, for reset recovery: MRAM, a non-volatile or no-init RAM
    /// region, or RAM the platform copies to non-volatile memory and back. It holds two checkpoint
    /// slots of `nvm_len / 2` bytes; `GOTCHA_CHECKPOINT_SIZE` bytes hold every checkpoint (in smaller
    /// slots a checkpoint that does not fit is not written: telemetry `CheckpointFailed`, `TooLarge`).
    /// `gotcha_load` restores its newest checkpoint (telemetry `Restored`) or starts from the initial
    /// state (`ColdStart` and why), and a checkpoint is written there after every tick that logged
    /// anything. Apart from the controller's buffer, it MUST NOT be moved, freed or written by the
    /// caller while the controller is loaded; zeroing it before `gotcha_load` forgets the checkpoint.
    /// `nvm_len` 0 (`nvm` may then be NULL): nothing is kept or restored, and no recovery telemetry is
    /// sent.
    pub nvm: *mut u8,
    /// Bytes at `nvm`: `GOTCHA_CHECKPOINT_SIZE`, or 0 for none (with NULL `nvm`, anything else is
    /// `BAD_CONFIG`).
    pub nvm_len: usize,
    /// The tick the platform's clock is at when loading: 0 on the first start; after a reset, the tick
    /// the mission's clock has reached. A restored controller resumes there (or right after the tick of
    /// its checkpoint, if that is later); without `nvm` the controller starts from its initial state at
    /// this tick.
    pub now_tick: u32,
    /// The keys telecommand files are authenticated with (HMAC-SHA256: the file format in the README):
    /// `keys_len` of them at `keys`, copied at `gotcha_load` (the caller may then wipe its copy).
    /// A file must carry a valid MAC under one of these keys, not revoked; with none, every file is
    /// rejected (telemetry `TcRejected`, `Unauthenticated` or `UnknownKey`). At most `GOTCHA_MAX_KEYS`
    /// (else `BAD_CONFIG`); `keys_len` 0 (`keys` may then be NULL).
    pub keys: *const gotcha_key,
    pub keys_len: usize,
    /// Also take files sealed with a CRC only, beside the keys: for the laboratory, never in flight.
    /// False in a zeroed configuration: authentication is on by default.
    pub accept_unauthenticated: bool,
}

/// A telecommand key.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct gotcha_key {
    /// The key id telecommand file headers name (`TCFILE SEQUENCE KIND KEY ID`).
    pub id: u16,
    /// A revoked key's files are rejected with their own reason (`RevokedKey`).
    pub revoked: bool,
    /// The 256-bit secret.
    pub secret: [u8; 32],
}

/// Keys a configuration may provision.
pub const GOTCHA_MAX_KEYS: usize = 4;
const _: () = assert!(GOTCHA_MAX_KEYS == gotcha_core::limits::MAX_KEYS);

/// Bytes of `gotcha_config.nvm` that hold every checkpoint: two slots of the core's `MAX_CHECKPOINT`.
pub const GOTCHA_CHECKPOINT_SIZE: usize = 18432;
const _: () = assert!(GOTCHA_CHECKPOINT_SIZE == 2 * MAX_CHECKPOINT);

fn result(r: Result<(), gotcha_result>) -> gotcha_result {
    r.err().unwrap_or(gotcha_result::Ok)
}

/// Bytes of the controller this library was built with: `GOTCHA_MEM_SIZE` of the matching header
/// (check it at start-up to catch a header and a library that do not match).
#[unsafe(no_mangle)]
pub extern "C" fn gotcha_mem_size() -> usize {
    GOTCHA_MEM_SIZE
}

/// Alignment of the controller this library was built with: `GOTCHA_MEM_ALIGN`.
#[unsafe(no_mangle)]
pub extern "C" fn gotcha_mem_align() -> usize {
    GOTCHA_MEM_ALIGN
}

/// The name of a result code (`"GOTCHA_RESULT_NO_PLAN"`), or `"GOTCHA_RESULT_UNKNOWN"`; a static
/// NUL-terminated string.
#[unsafe(no_mangle)]
pub extern "C" fn gotcha_result_name(code: u32) -> *const c_char {
    gotcha_result::ALL.iter().find(|r| **r as u32 == code).map_or(c"GOTCHA_RESULT_UNKNOWN", |r| r.name()).as_ptr()
}

/// Makes the `len` bytes at `mem` a controller: checks the size and alignment, zeroes them and
/// prepares the mailbox. Call it once before any other function (again to start over, when no other
/// call runs). The buffer MUST NOT be moved, copied or freed while the controller is in use.
///
/// # Errors
/// `NULL_POINTER`, `BUFFER_TOO_SMALL` (`len` < `GOTCHA_MEM_SIZE`), `MISALIGNED`.
///
/// # Safety
/// `mem` is null or points to `len` writable bytes used by nothing else while the controller lives.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gotcha_init(mem: *mut c_void, len: usize) -> gotcha_result {
    // SAFETY: forwarded from the caller's promise.
    result(unsafe { controller::init(mem, len) }.map_err(gotcha_result::from))
}

/// Loads a domain and builds the agent: the Planning Reactor (world from the initial state), one
/// executive reactor per executive timeline (the mapping's, then those the model observes), the Commanding reactor at `config->level`. The
/// texts are borrowed, not copied. A failed load emits a `LoadError` telemetry line and may be tried
/// again.
///
/// With `config->nvm`, the controller then restores the newest checkpoint there that these texts wrote
/// (their world, goals, autonomy level, last telecommand sequence number and waiting commands) and
/// resumes at `config->now_tick`, or starts from the initial state: one telemetry line, sent before this
/// returns, says which (`Restored`, or `ColdStart` with the reason: `Empty`, `Corrupt`, `OtherTexts`,
/// ...). The result is `OK` either way. After a processor reset: `gotcha_init` the controller's buffer,
/// then `gotcha_load` the same texts with the same NVM buffer, then report every executive timeline's
/// state with `gotcha_observe` (a drive the reset stopped ended part of the way): the Planning Reactor
/// plans again from there.
///
/// # Errors
/// `NULL_POINTER`, `NOT_INITIALISED`, `ALREADY_LOADED`, `BAD_CONFIG`, `BAD_TEXT` (not UTF-8),
/// `BAD_DOMAIN`, `BAD_INITIAL_STATE`, `BAD_TIMELINES`, `BAD_MODEL`, `DOMAIN_TOO_LARGE`,
/// `TOO_MANY_TIMELINES`, `AGENT_INIT`.
///
/// # Safety
/// `ctl` is null or a buffer given to `gotcha_init`; `domain` and `config` are null or valid; each text
/// is `len` readable bytes that stay alive and unchanged as long as the controller is used; `config->nvm`
/// is null or `config->nvm_len` writable bytes outside the controller's buffer, which stay there and
/// which nothing else writes as long as the controller is used.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gotcha_load(
    ctl: *mut gotcha_mem,
    domain: *const gotcha_domain,
    config: *const gotcha_config,
) -> gotcha_result {
    // SAFETY: forwarded from the caller's promise.
    result(unsafe { load(ctl, domain, config) })
}

unsafe fn load(
    ctl: *mut gotcha_mem,
    domain: *const gotcha_domain,
    config: *const gotcha_config,
) -> Result<(), gotcha_result> {
    // SAFETY: `ctl` is null or a controller's buffer, by the caller's promise.
    let mut h = unsafe { Handle::enter(ctl.cast(), Some(State::Initialised)) }?;
    // SAFETY: null or valid, by the caller's promise.
    let (domain, config) = unsafe { (domain.as_ref(), config.as_ref()) };
    let (Some(d), Some(c)) = (domain, config) else { return Err(gotcha_result::NullPointer) };
    let level = match c.level {
        1 => Level::E1,
        2 => Level::E2,
        3 => Level::E3,
        4 => Level::E4,
        _ => return Err(gotcha_result::BadConfig),
    };
    if c.tick_us <= 0 {
        return Err(gotcha_result::BadConfig);
    }
    let nvm = match (c.nvm.is_null(), c.nvm_len) {
        (_, 0) => None,
        (true, _) => return Err(gotcha_result::BadConfig),
        // SAFETY: `nvm_len` writable bytes that stay where they are and that nothing else writes while
        // the controller is loaded (the caller's promise), hence `'static` and the controller's alone.
        (false, len) => Some(unsafe { core::slice::from_raw_parts_mut(c.nvm, len) }),
    };
    // SAFETY: each text is `len` readable bytes alive and unchanged while the controller is used
    // (the caller's promise), hence `'static` for the controller.
    let texts = unsafe {
        Texts {
            domain: text::bytes_str(d.pddl.ptr, d.pddl.len)?,
            timelines: text::bytes_str(d.timelines.ptr, d.timelines.len)?,
            model: text::bytes_str(d.reactor.ptr, d.reactor.len)?,
            initial: text::bytes_str(d.initial.ptr, d.initial.len)?,
        }
    };
    let mut keys = if c.accept_unauthenticated { Keyring::unauthenticated() } else { Keyring::new() };
    let provided = match (c.keys.is_null(), c.keys_len) {
        (_, 0) => &[][..],
        (true, _) => return Err(gotcha_result::BadConfig),
        // SAFETY: `keys_len` readable keys at `keys` for the duration of the call (the caller's promise).
        (false, len) => unsafe { core::slice::from_raw_parts(c.keys, len) },
    };
    for k in provided {
        let key = gotcha_core::tc::Key { id: k.id, secret: k.secret, revoked: k.revoked };
        keys.provision(key).map_err(|_| gotcha_result::BadConfig)?;
    }
    let setup = Setup { tick: Duration(c.tick_us), level, validate: c.validate, nvm, now: c.now_tick, keys };
    h.load(&texts, setup).map_err(|e| {
        load_error(&texts, &e);
        match e {
            LoadError::Domain(p) | LoadError::Initial(p) if matches!(p.kind, ErrorKind::Capacity(_)) => {
                gotcha_result::DomainTooLarge
            }
            LoadError::Domain(_) => gotcha_result::BadDomain,
            LoadError::Initial(_) => gotcha_result::BadInitialState,
            LoadError::Timelines(gotcha_core::timeline::TimelineError::LimitReached(_))
            | LoadError::Model(gotcha_core::agent::model::ModelError::LimitReached(_))
            | LoadError::World(_) => gotcha_result::DomainTooLarge,
            LoadError::Timelines(_) => gotcha_result::BadTimelines,
            LoadError::Model(_) => gotcha_result::BadModel,
            LoadError::TooManyTimelines | LoadError::Agent(AgentError::LimitReached(Limit::Reactors)) => {
                gotcha_result::TooManyTimelines
            }
            LoadError::Agent(AgentError::LimitReached(_)) => gotcha_result::DomainTooLarge,
            LoadError::Agent(_) => gotcha_result::AgentInit,
        }
    })?;
    // The recovery's `Restored` or `ColdStart`, now rather than with the first tick's lines.
    let (agent, packets) = h.agent_and_packets().ok_or(gotcha_result::Internal)?;
    emit(agent, packets);
    Ok(())
}

/// Says why a load failed, as a `LoadError` telemetry line.
fn load_error(texts: &Texts, e: &LoadError) {
    let mut l: JsonLine<{ telemetry::GOTCHA_TELEMETRY_LINE }> = JsonLine::new();
    l.raw(format_args!("{{\"tick\":0,\"id\":{GOTCHA_EVENT_LOAD_ERROR}"));
    l.string("event", &"LoadError");
    let pddl = |l: &mut JsonLine<{ telemetry::GOTCHA_TELEMETRY_LINE }>,
                file: &str,
                src: &str,
                p: &gotcha_core::pddl::PddlError| {
        let (line, col) = gotcha_core::pddl::line_col(src, p.span.start);
        l.string("file", &file);
        l.field("line", &line);
        l.field("col", &col);
        l.string("error", p);
    };
    match e {
        LoadError::Domain(p) => pddl(&mut l, "pddl", texts.domain, p),
        LoadError::Initial(p) => pddl(&mut l, "initial", texts.initial, p),
        LoadError::Timelines(t) => {
            l.string("file", &"timelines");
            l.string("error", t);
        }
        LoadError::Model(m) => {
            l.string("file", &"reactor");
            l.string("error", m);
        }
        LoadError::World(limit) => {
            l.string("file", &"initial");
            l.string("error", &format_args!("capacity exceeded: {limit}"));
        }
        LoadError::TooManyTimelines => {
            l.string("file", &"timelines");
            l.string("error", &format_args!("more than {MAX_EXECUTIVES} executive timelines"));
        }
        LoadError::Agent(a) => {
            l.string("file", &"agent");
            l.string("error", a);
        }
    }
    l.raw(format_args!("}}"));
    // SAFETY: a NUL-terminated buffer of this frame; the integrator's function follows its contract.
    unsafe { gotcha_platform_telemetry(0, GOTCHA_EVENT_LOAD_ERROR, l.text.as_ptr()) };
}

/// Uplinks a telecommand file (`domains/rover/tc/*.tc`: header, telecommands, CRC32 trailer): copied
/// into the mailbox, decoded at the next tick whole or not at all; its verdict is telemetry
/// (`TcAccepted` or `TcRejected`), for every file, one the controller cannot read included (longer
/// than `MAX_TC_FILE` bytes, not UTF-8: `TcRejected` with reason `TooLong` or `NotText`). One file per
/// tick.
///
/// # Errors
/// `NULL_POINTER`, `NOT_INITIALISED`, `NOT_LOADED`, `MAILBOX_FULL` (a file is waiting: nothing
/// changed), `TC_FILE_TOO_LONG` (taken, and rejected at the next tick).
///
/// # Safety
/// `ctl` is null or a controller's buffer; `file` is null or `len` readable bytes (copied at once).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gotcha_uplink(ctl: *mut gotcha_mem, file: *const u8, len: usize) -> gotcha_result {
    // SAFETY: `ctl` is null or a controller's buffer, by the caller's promise.
    let h = match unsafe { Handle::enter(ctl.cast(), Some(State::Loaded)) } {
        Ok(h) => h,
        Err(e) => return e.into(),
    };
    if file.is_null() {
        return gotcha_result::NullPointer;
    }
    let Ok(mut mailbox) = h.mailbox().try_borrow_mut() else { return gotcha_result::Internal };
    if mailbox.is_full() {
        return gotcha_result::MailboxFull;
    }
    // Ground sees only telemetry: a file too long or not UTF-8 goes in all the same, to be rejected at
    // the next tick with its reason (`TcRejected`); only its first MAX_TC_FILE + 1 bytes are read.
    // SAFETY: `len` readable bytes, by the caller's promise; only read during this call.
    let bytes = unsafe { core::slice::from_raw_parts(file, len.min(MAX_TC_FILE + 1)) };
    if let Err(e) = mailbox.submit(bytes) {
        return e.into();
    }
    if len > MAX_TC_FILE { gotcha_result::TcFileTooLong } else { gotcha_result::Ok }
}

/// Longest timeline or value text read from C, NUL included.
const MAX_C_TEXT: usize = 256;

/// Delivers what the functional layer reports on an executive timeline: `timeline` (`RobotBase`)
/// holds `value` (`At(w4-5)`, `Idle`, `Failed`) from now on. Both are NUL-terminated and copied. The
/// executive reads it at the next tick.
///
/// # Errors
/// `NULL_POINTER`, `NOT_INITIALISED`, `NOT_LOADED`, `BAD_TEXT`, `BAD_VALUE`, `NAME_TOO_LONG`,
/// `TOO_MANY_ARGUMENTS`, `UNKNOWN_TIMELINE`.
///
/// # Safety
/// `ctl` is null or a controller's buffer; `timeline` and `value` are null or NUL-terminated strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gotcha_observe(
    ctl: *mut gotcha_mem,
    timeline: *const c_char,
    value: *const c_char,
) -> gotcha_result {
    // SAFETY: forwarded from the caller's promise.
    result(unsafe { observe(ctl, timeline, value) })
}

unsafe fn observe(ctl: *mut gotcha_mem, timeline: *const c_char, value: *const c_char) -> Result<(), gotcha_result> {
    // SAFETY: forwarded from the caller's promise.
    let (h, timeline, value) = unsafe {
        (
            Handle::enter(ctl.cast(), Some(State::Loaded))?,
            text::c_str(timeline, MAX_C_TEXT)?,
            text::c_str(value, MAX_C_TEXT)?,
        )
    };
    let value = Value::parse(value)?;
    let index = h.timelines().and_then(|ts| ts.iter().position(|t| t.eq_ignore_ascii_case(timeline)));
    let index = index.ok_or(gotcha_result::UnknownTimeline)?;
    let mut board = h.board().try_borrow_mut().map_err(|_| gotcha_result::Internal)?;
    let slot = board.slots.get_mut(index).ok_or(gotcha_result::Internal)?;
    slot.last = value;
    Ok(())
}

/// Posts a goal from ground directly (as an E4 `GOAL` telecommand does): `value` (`Communicating(f1,
/// w4-5, h35-45)`) wanted on `timeline` (`Mission`) with `priority` (>= 10 hard, <= 9 soft) and an end
/// by `deadline_us` (agent time, microseconds; negative: none). Its id goes to `*goal` (if not null);
/// the goal's fate comes as `GoalFeedback` telemetry with that id.
///
/// # Errors
/// `NULL_POINTER`, `NOT_INITIALISED`, `NOT_LOADED`, `BAD_TEXT`, `BAD_VALUE`, `NAME_TOO_LONG`,
/// `TOO_MANY_ARGUMENTS`, `UNKNOWN_TIMELINE`, `GOAL_QUEUE_FULL`.
///
/// # Safety
/// `ctl` is null or a controller's buffer; `timeline` and `value` are null or NUL-terminated strings;
/// `goal` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gotcha_post_goal(
    ctl: *mut gotcha_mem,
    timeline: *const c_char,
    value: *const c_char,
    priority: u8,
    deadline_us: i64,
    goal: *mut u16,
) -> gotcha_result {
    // SAFETY: forwarded from the caller's promise.
    let posted = unsafe { post_goal(ctl, timeline, value, priority, deadline_us) };
    match posted {
        Ok(id) => {
            // SAFETY: null or writable, by the caller's promise.
            if let Some(out) = unsafe { goal.as_mut() } {
                *out = id;
            }
            gotcha_result::Ok
        }
        Err(e) => e,
    }
}

unsafe fn post_goal(
    ctl: *mut gotcha_mem,
    timeline: *const c_char,
    value: *const c_char,
    priority: u8,
    deadline_us: i64,
) -> Result<u16, gotcha_result> {
    // SAFETY: forwarded from the caller's promise.
    let (mut h, timeline, value) = unsafe {
        (
            Handle::enter(ctl.cast(), Some(State::Loaded))?,
            text::c_str(timeline, MAX_C_TEXT)?,
            text::c_str(value, MAX_C_TEXT)?,
        )
    };
    let value = Value::parse(value)?;
    let agent = h.agent().ok_or(gotcha_result::Internal)?;
    let id = agent.timelines().find(timeline).ok_or(gotcha_result::UnknownTimeline)?;
    let mut g = Goal::new(id, value, priority);
    if deadline_us >= 0 {
        g.end.1 = Time(deadline_us);
    }
    let posted = agent.post_goal(g).map_err(|e| match e {
        AgentError::UnknownTimeline => gotcha_result::UnknownTimeline,
        AgentError::LimitReached(l) => l.into(),
        _ => gotcha_result::Internal,
    })?;
    Ok(posted.0)
}

/// Withdraws the pending goal `goal` (the id `gotcha_post_goal` or `GoalPosted` telemetry gave it), as
/// an E4 `RECALL` telecommand does: its owner drops it (`GoalFeedback` `Dropped`) and the Planning
/// Reactor plans again without it. A goal no longer pending is recalled by nothing.
///
/// # Errors
/// `NULL_POINTER`, `NOT_INITIALISED`, `NOT_LOADED`.
///
/// # Safety
/// `ctl` is null or a controller's buffer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gotcha_recall_goal(ctl: *mut gotcha_mem, goal: u16) -> gotcha_result {
    // SAFETY: forwarded from the caller's promise.
    result(unsafe { recall_goal(ctl, goal) })
}

unsafe fn recall_goal(ctl: *mut gotcha_mem, goal: u16) -> Result<(), gotcha_result> {
    // SAFETY: forwarded from the caller's promise.
    let mut h = unsafe { Handle::enter(ctl.cast(), Some(State::Loaded)) }?;
    h.agent().ok_or(gotcha_result::Internal)?.recall(gotcha_core::agent::GoalId(goal));
    Ok(())
}

/// Runs one agent tick with at most `budget` deliberation steps (the seed mission uses 16; each is one
/// bounded slice of the planner), then emits the tick's telemetry. Call it once per tick period.
///
/// # Errors
/// `NULL_POINTER`, `NOT_INITIALISED`, `NOT_LOADED`. The tick itself always runs: a 1xx or 2xx code
/// says what it came to (the most severe of `REACTOR_FAILED`, `NO_PLAN`, `PROBLEM_TOO_LARGE`,
/// `PLAN_INVALID`, `TC_REJECTED`, `COMMAND_FAILED`, `TELEMETRY_LOST`, `LATENCY_EXCEEDED`), each
/// also in telemetry.
///
/// # Safety
/// `ctl` is null or a controller's buffer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gotcha_tick(ctl: *mut gotcha_mem, budget: u32) -> gotcha_result {
    // SAFETY: forwarded from the caller's promise.
    let mut h = match unsafe { Handle::enter(ctl.cast(), Some(State::Loaded)) } {
        Ok(h) => h,
        Err(e) => return e.into(),
    };
    let Some((agent, packets)) = h.agent_and_packets() else { return gotcha_result::Internal };
    let report = agent.tick(budget);
    debug_assert!(report.steps <= budget);
    emit(agent, packets)
}

/// Sends every entry of the agent's log to `gotcha_platform_telemetry`, then as a space packet to
/// `gotcha_platform_packet`, and after a `PlanReady` the tokens of the plan in force the same way; the
/// most severe outcome among them.
fn emit(agent: &mut Agent<'static>, packets: &mut PacketWriter) -> gotcha_result {
    let mut worst = gotcha_result::Ok;
    let mut adopted = None;
    while let Some(entry) = agent.log.pop() {
        let code = outcome(&entry.event);
        if severity(code) > severity(worst) {
            worst = code;
        }
        if let Event::PlanReady { .. } = entry.event {
            adopted = Some(entry.tick);
        }
        send(&entry, agent.timelines(), packets);
    }
    if let Some(tick) = adopted {
        agent.plan_tokens(|&token| send(&PlanEntry { tick, token }, agent.timelines(), packets));
    }
    worst
}

/// `record` to `gotcha_platform_telemetry` and to `gotcha_platform_packet`.
fn send<R: Record>(record: &R, timelines: &Timelines, packets: &mut PacketWriter) {
    let (id, line) = telemetry::render(record, timelines);
    // SAFETY: a NUL-terminated buffer of this frame; the integrator's function follows its contract.
    unsafe { gotcha_platform_telemetry(record.tick(), id, line.as_ptr()) };
    let mut buffer = [0; telemetry::GOTCHA_MAX_PACKET];
    let packet = telemetry::packet(packets, record, timelines, &mut buffer);
    if !packet.is_empty() {
        // SAFETY: `packet.len()` bytes of this frame; the integrator's function follows its contract.
        unsafe { gotcha_platform_packet(packet.as_ptr(), packet.len()) };
    }
}

/// What an event means for `gotcha_tick`'s result.
fn outcome(e: &Event) -> gotcha_result {
    match e {
        Event::ReactorFailed { .. } => gotcha_result::ReactorFailed,
        Event::NoPlan => gotcha_result::NoPlan,
        Event::ProblemError => gotcha_result::ProblemTooLarge,
        Event::PlanInvalid => gotcha_result::PlanInvalid,
        Event::TcRejected(_) => gotcha_result::TcRejected,
        Event::CommandFailed { .. } => gotcha_result::CommandFailed,
        Event::Lost { .. } => gotcha_result::TelemetryLost,
        Event::LatencyExceeded { .. } => gotcha_result::LatencyExceeded,
        Event::CapacityExceeded { .. } => gotcha_result::Limit,
        _ => gotcha_result::Ok,
    }
}

/// The order in which `gotcha_tick` reports the outcomes of one tick, the most severe last.
fn severity(r: gotcha_result) -> usize {
    const ORDER: [gotcha_result; 10] = [
        gotcha_result::Ok,
        gotcha_result::LatencyExceeded,
        gotcha_result::TelemetryLost,
        gotcha_result::CommandFailed,
        gotcha_result::TcRejected,
        gotcha_result::PlanInvalid,
        gotcha_result::ProblemTooLarge,
        gotcha_result::Limit,
        gotcha_result::NoPlan,
        gotcha_result::ReactorFailed,
    ];
    ORDER.iter().position(|&o| o == r).unwrap_or(0)
}

#[cfg(test)]
mod tests;
