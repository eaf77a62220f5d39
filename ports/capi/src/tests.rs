//! The C ABI driven as C drives it, with the required functions defined here (per test thread) over the
//! core's simulated rover (`gotcha_core::sim`, an open 7x7 grid): the seed mission, the caller errors,
//! re-entry, load errors, reset recovery, the telemetry's space packets.

extern crate std;
use super::*;
use core::cell::RefCell;
use core::ffi::CStr;
use gotcha_core::port::{Device, ExternalFunctions};
use gotcha_core::sim::{DEVICES, Map, PathPlanner, Sim, SimDevice, device};
use std::alloc::{Layout, alloc_zeroed, dealloc};
use std::boxed::Box;
use std::string::{String, ToString};
use std::vec::Vec;

const DOMAIN: &str = include_str!("../../../domains/rover/domain.pddl");
const INITIAL: &str = include_str!("../../../domains/rover/initial.pddl");
const MAPPING: &str = include_str!("../../../domains/rover/timelines.txt");
const MODEL: &str = include_str!("../../../domains/rover/reactor.txt");
/// The seed goals authenticated with key 1 of the laboratory's key file.
const E4_GOALS: &str = include_str!("../../../domains/rover/tc/e4-goals-authenticated.tc");
const E4_GOALS_CRC: &str = include_str!("../../../domains/rover/tc/e4-goals.tc");
const LAB_KEYS: &str = include_str!("../../../domains/rover/keys/lab.keys");

/// Key 1 of [`LAB_KEYS`].
fn lab_key() -> &'static gotcha_key {
    static KEY: std::sync::LazyLock<gotcha_key> = std::sync::LazyLock::new(|| {
        let line = LAB_KEYS.lines().find(|l| l.starts_with("KEY 1 ")).unwrap();
        let key = gotcha_core::tc::Key::parse(line).unwrap();
        gotcha_key { id: key.id, revoked: key.revoked, secret: key.secret }
    });
    &KEY
}

/// The functional layer of one test thread: the simulated rover behind the required functions.
struct Layer {
    sim: &'static RefCell<Sim>,
    /// One per device of [`DEVICES`], by index.
    devices: Vec<SimDevice<'static>>,
    commands: Vec<(String, String)>,
    telemetry: Vec<(u32, u16, String)>,
    /// What `gotcha_platform_packet` got.
    packets: Vec<Vec<u8>>,
    /// When set, the command callback calls `gotcha_observe` on it (a forbidden re-entry).
    reenter: Option<*mut gotcha_mem>,
    reentered: Option<gotcha_result>,
    refuse: bool,
}

impl Layer {
    fn new() -> Layer {
        // The thread's rover lives as long as the thread's tests.
        let sim: &'static RefCell<Sim> = Box::leak(Box::new(RefCell::new(Sim::new(Map::open(7, 7).unwrap(), 100))));
        let devices = (0..DEVICES.len()).map(|device| SimDevice { sim, device }).collect();
        Layer {
            sim,
            devices,
            commands: Vec::new(),
            telemetry: Vec::new(),
            packets: Vec::new(),
            reenter: None,
            reentered: None,
            refuse: false,
        }
    }
}

std::thread_local! {
    static LAYER: RefCell<Layer> = RefCell::new(Layer::new());
}

#[unsafe(no_mangle)]
extern "C" fn gotcha_platform_command(timeline: *const c_char, value: *const c_char, now_us: i64) -> u32 {
    // SAFETY: the controller passes NUL-terminated strings.
    let (timeline, value) =
        unsafe { (CStr::from_ptr(timeline).to_str().unwrap(), CStr::from_ptr(value).to_str().unwrap()) };
    let reenter = LAYER.with(|l| l.borrow().reenter);
    if let Some(ctl) = reenter {
        // SAFETY: the test's controller; the call must be refused before touching it.
        let r = unsafe { gotcha_observe(ctl, c"RobotBase".as_ptr(), c"At(w1-1)".as_ptr()) };
        LAYER.with(|l| l.borrow_mut().reentered = Some(r));
    }
    LAYER.with(|l| {
        let mut l = l.borrow_mut();
        l.commands.push((timeline.to_string(), value.to_string()));
        let Some(d) = device(timeline) else { return GOTCHA_COMMAND_UNKNOWN };
        let now = Time(now_us);
        if value == "Stop" {
            l.devices[d].stop(now);
            return GOTCHA_COMMAND_ACCEPTED;
        }
        if l.refuse {
            return GOTCHA_COMMAND_FAULT;
        }
        let Ok(value) = Value::parse(value) else { return GOTCHA_COMMAND_UNKNOWN };
        command_code(l.devices[d].command(&value, now))
    })
}

#[unsafe(no_mangle)]
extern "C" fn gotcha_platform_telemetry(tick: u32, id: u16, json: *const c_char) {
    // SAFETY: the controller passes a NUL-terminated string.
    let json = unsafe { CStr::from_ptr(json) }.to_str().unwrap().to_string();
    LAYER.with(|l| l.borrow_mut().telemetry.push((tick, id, json)));
}

#[unsafe(no_mangle)]
extern "C" fn gotcha_platform_packet(bytes: *const u8, len: usize) {
    // SAFETY: the controller passes `len` readable bytes.
    let packet = unsafe { core::slice::from_raw_parts(bytes, len) }.to_vec();
    LAYER.with(|l| l.borrow_mut().packets.push(packet));
}

#[unsafe(no_mangle)]
extern "C" fn gotcha_platform_evaluate(
    name: *const c_char,
    args: *const *const c_char,
    nargs: usize,
    value: *mut i64,
) -> bool {
    // SAFETY: the controller passes `nargs` NUL-terminated strings and a writable `value`.
    let (name, args) = unsafe {
        let args: Vec<&str> = (0..nargs).map(|i| CStr::from_ptr(*args.add(i)).to_str().unwrap()).collect::<Vec<_>>();
        (CStr::from_ptr(name).to_str().unwrap(), args)
    };
    let sim = LAYER.with(|l| l.borrow().sim);
    let Some(v) = (PathPlanner { sim }).evaluate(name, &args) else { return false };
    // SAFETY: writable, by the contract.
    unsafe { *value = v.raw() };
    true
}

/// A zeroed, aligned controller buffer on the heap.
struct Mem(*mut gotcha_mem);

impl Mem {
    fn new() -> Mem {
        let layout = Layout::from_size_align(GOTCHA_MEM_SIZE, GOTCHA_MEM_ALIGN).unwrap();
        // SAFETY: a non-zero size.
        Mem(unsafe { alloc_zeroed(layout) }.cast())
    }
}

impl Drop for Mem {
    fn drop(&mut self) {
        let layout = Layout::from_size_align(GOTCHA_MEM_SIZE, GOTCHA_MEM_ALIGN).unwrap();
        // SAFETY: allocated with this layout.
        unsafe { dealloc(self.0.cast(), layout) };
    }
}

fn text(s: &'static str) -> gotcha_text {
    gotcha_text { ptr: s.as_ptr(), len: s.len() }
}

fn rover() -> gotcha_domain {
    gotcha_domain { pddl: text(DOMAIN), timelines: text(MAPPING), reactor: text(MODEL), initial: text(INITIAL) }
}

/// The flight configuration: authentication on, the laboratory's key 1 provisioned.
fn config() -> gotcha_config {
    gotcha_config {
        tick_us: 1_000_000,
        level: 4,
        validate: true,
        nvm: core::ptr::null_mut(),
        nvm_len: 0,
        now_tick: 0,
        keys: lab_key(),
        keys_len: 1,
        accept_unauthenticated: false,
    }
}

fn loaded() -> Mem {
    let m = Mem::new();
    load_into(&m, &config());
    m
}

/// Initialises `m` (again, as after a processor reset) and loads the rover with `config`.
fn load_into(m: &Mem, config: &gotcha_config) {
    // SAFETY: a buffer of the right size and alignment; the texts are `'static`; the NVM buffer, if
    // any, outlives the controller.
    unsafe {
        assert_eq!(gotcha_init(m.0.cast(), GOTCHA_MEM_SIZE), gotcha_result::Ok);
        assert_eq!(gotcha_load(m.0, &rover(), config), gotcha_result::Ok);
    }
}

/// [`config`] with `nvm` as the NVM buffer, loaded at tick `now`.
fn with_nvm(nvm: &mut [u8], now: i64) -> gotcha_config {
    gotcha_config { nvm: nvm.as_mut_ptr(), nvm_len: nvm.len(), now_tick: u32::try_from(now).unwrap(), ..config() }
}

/// Reports what every executive timeline's device is doing at `now_us` (its state, `Power` aside: the
/// mapping gives it no executive), as the C functional layer does between ticks.
fn report(m: &Mem, now_us: i64) {
    let states: Vec<(&str, String)> = LAYER.with(|l| {
        let mut l = l.borrow_mut();
        let now = Time(now_us);
        l.devices
            .iter_mut()
            .zip(DEVICES)
            .filter(|(_, t)| *t != "Power")
            .map(|(d, t)| (t, d.state(now).to_string()))
            .collect()
    });
    for (t, v) in states {
        let (t, v) = (std::ffi::CString::new(t).unwrap(), std::ffi::CString::new(v).unwrap());
        // SAFETY: a loaded controller, NUL-terminated strings.
        assert_eq!(unsafe { gotcha_observe(m.0, t.as_ptr(), v.as_ptr()) }, gotcha_result::Ok);
    }
}

fn telemetry_with(s: &str) -> Vec<String> {
    LAYER.with(|l| l.borrow().telemetry.iter().filter(|t| t.2.contains(s)).map(|t| t.2.clone()).collect())
}

/// The band each code belongs in, decided code by code: a new code does not compile until it is placed.
fn band_of(r: gotcha_result) -> u32 {
    use gotcha_result::*;
    match r {
        Ok => 0,
        NoPlan | ReactorFailed | PlanInvalid | TcRejected | CommandFailed | LatencyExceeded => 1,
        Limit | MailboxFull | TcFileTooLong | NameTooLong | TooManyArguments | DomainTooLarge | TooManyTimelines
        | GoalQueueFull | ProblemTooLarge | TelemetryLost => 2,
        NullPointer | BufferTooSmall | Misaligned | NotInitialised | NotLoaded | AlreadyLoaded | BadText
        | BadDomain | BadInitialState | BadTimelines | BadModel | BadValue | UnknownTimeline | BadConfig
        | Reentered => 3,
        Internal | AgentInit => 4,
    }
}

#[test]
fn result_codes_are_named_and_in_their_bands() {
    for r in gotcha_result::ALL {
        // SAFETY: a static NUL-terminated string.
        let name = unsafe { CStr::from_ptr(gotcha_result_name(r as u32)) }.to_str().unwrap();
        assert_eq!(name, r.name().to_str().unwrap());
        assert_eq!(r.band(), band_of(r), "{name} is outside its band");
        assert!(name.starts_with("GOTCHA_RESULT_"), "{name}");
    }
    // Every code is listed in ALL once (ALL is what gotcha_result_name and the header's table walk).
    let codes: Vec<u32> = gotcha_result::ALL.iter().map(|r| *r as u32).collect();
    assert!(codes.windows(2).all(|w| w[0] < w[1]), "ALL lists the codes in order, each once: {codes:?}");
    // SAFETY: a static NUL-terminated string.
    assert_eq!(unsafe { CStr::from_ptr(gotcha_result_name(999)) }, c"GOTCHA_RESULT_UNKNOWN");
}

#[test]
fn the_buffer_is_checked_before_anything_is_written() {
    let m = Mem::new();
    // SAFETY: every pointer is null, or the test's buffer, or inside it.
    unsafe {
        assert_eq!(gotcha_init(core::ptr::null_mut(), GOTCHA_MEM_SIZE), gotcha_result::NullPointer);
        assert_eq!(gotcha_init(m.0.cast(), GOTCHA_MEM_SIZE - 1), gotcha_result::BufferTooSmall);
        let odd = m.0.cast::<u8>().add(1);
        assert_eq!(gotcha_init(odd.cast(), GOTCHA_MEM_SIZE - 8), gotcha_result::Misaligned);
        // Zeroed but never initialised.
        assert_eq!(gotcha_tick(m.0, 1), gotcha_result::NotInitialised);
        assert_eq!(gotcha_init(m.0.cast(), GOTCHA_MEM_SIZE), gotcha_result::Ok);
        assert_eq!(gotcha_tick(m.0, 1), gotcha_result::NotLoaded);
        let goal = c"Communicating(f1, w4-5, h35-45)";
        assert_eq!(
            gotcha_post_goal(m.0, c"Mission".as_ptr(), goal.as_ptr(), 10, -1, core::ptr::null_mut()),
            gotcha_result::NotLoaded
        );
        assert_eq!(gotcha_load(m.0, core::ptr::null(), &config()), gotcha_result::NullPointer);
        let bad = gotcha_config { tick_us: 0, ..config() };
        assert_eq!(gotcha_load(m.0, &rover(), &bad), gotcha_result::BadConfig);
        let bad = gotcha_config { level: 5, ..config() };
        assert_eq!(gotcha_load(m.0, &rover(), &bad), gotcha_result::BadConfig);
        let bad = gotcha_config { nvm_len: GOTCHA_CHECKPOINT_SIZE, ..config() };
        assert_eq!(gotcha_load(m.0, &rover(), &bad), gotcha_result::BadConfig);
        let bad = gotcha_config { keys: core::ptr::null(), ..config() };
        assert_eq!(gotcha_load(m.0, &rover(), &bad), gotcha_result::BadConfig);
        let many: [gotcha_key; GOTCHA_MAX_KEYS + 1] =
            core::array::from_fn(|i| gotcha_key { id: i as u16, ..*lab_key() });
        let bad = gotcha_config { keys: many.as_ptr(), keys_len: many.len(), ..config() };
        assert_eq!(gotcha_load(m.0, &rover(), &bad), gotcha_result::BadConfig);
        assert_eq!(gotcha_load(m.0, &rover(), &config()), gotcha_result::Ok);
        assert_eq!(gotcha_load(m.0, &rover(), &config()), gotcha_result::AlreadyLoaded);
    }
    assert_eq!(gotcha_mem_size(), GOTCHA_MEM_SIZE);
    assert_eq!(gotcha_mem_align(), 16);
}

#[test]
fn a_domain_that_does_not_parse_is_reported_with_its_position_and_may_be_loaded_again() {
    let m = Mem::new();
    let broken = gotcha_domain {
        pddl: text("(define (domain d)\n  (:predicates (p)) (:action a :parameters () :effect (q)))"),
        ..rover()
    };
    let bad_model = gotcha_domain { reactor: text("goal Mission Nothing no_such_predicate\n"), ..rover() };
    // SAFETY: the test's buffer; `'static` texts.
    unsafe {
        assert_eq!(gotcha_init(m.0.cast(), GOTCHA_MEM_SIZE), gotcha_result::Ok);
        assert_eq!(gotcha_load(m.0, &broken, &config()), gotcha_result::BadDomain);
        assert_eq!(gotcha_load(m.0, &bad_model, &config()), gotcha_result::BadModel);
        let bytes = gotcha_domain { initial: gotcha_text { ptr: [0xffu8, 0xfe].as_ptr(), len: 2 }, ..rover() };
        assert_eq!(gotcha_load(m.0, &bytes, &config()), gotcha_result::BadText);
        assert_eq!(gotcha_load(m.0, &rover(), &config()), gotcha_result::Ok);
    }
    let errors = telemetry_with("LoadError");
    assert_eq!(errors.len(), 2, "{errors:?}");
    assert!(errors[0].contains(r#""file":"pddl","line":2,"col":"#), "{}", errors[0]);
    assert!(errors[1].contains(r#""file":"reactor""#), "{}", errors[1]);
}

#[test]
fn observations_and_goals_are_checked() {
    let m = loaded();
    // SAFETY: a loaded controller; NUL-terminated literals.
    unsafe {
        assert_eq!(gotcha_observe(m.0, c"Nowhere".as_ptr(), c"Idle".as_ptr()), gotcha_result::UnknownTimeline);
        assert_eq!(gotcha_observe(m.0, c"RobotBase".as_ptr(), c"At(w1".as_ptr()), gotcha_result::BadValue);
        let long = c"At(a-name-longer-than-fifteen)";
        assert_eq!(gotcha_observe(m.0, c"RobotBase".as_ptr(), long.as_ptr()), gotcha_result::NameTooLong);
        assert_eq!(gotcha_observe(m.0, core::ptr::null(), c"Idle".as_ptr()), gotcha_result::NullPointer);
        assert_eq!(gotcha_observe(m.0, c"robotbase".as_ptr(), c"At(w0-0)".as_ptr()), gotcha_result::Ok);
        let mut id = 0u16;
        let goal = c"Communicating(f1, w4-5, h35-45)";
        assert_eq!(
            gotcha_post_goal(m.0, c"Nowhere".as_ptr(), goal.as_ptr(), 10, -1, &mut id),
            gotcha_result::UnknownTimeline
        );
        assert_eq!(gotcha_post_goal(m.0, c"Mission".as_ptr(), goal.as_ptr(), 10, -1, &mut id), gotcha_result::Ok);
        assert_eq!(id, 1);
        let file = E4_GOALS.as_bytes();
        assert_eq!(gotcha_uplink(m.0, file.as_ptr(), file.len()), gotcha_result::Ok);
        assert_eq!(gotcha_uplink(m.0, file.as_ptr(), file.len()), gotcha_result::MailboxFull);
        assert_eq!(gotcha_tick(m.0, 1), gotcha_result::Ok);
        // The same file again: replayed sequence number.
        assert_eq!(gotcha_uplink(m.0, file.as_ptr(), file.len()), gotcha_result::Ok);
        assert_eq!(gotcha_tick(m.0, 1), gotcha_result::TcRejected);
        // Files the controller cannot read reach telemetry too, with their reason.
        let long = std::vec![b'x'; MAX_TC_FILE + 7];
        assert_eq!(gotcha_uplink(m.0, long.as_ptr(), long.len()), gotcha_result::TcFileTooLong);
        assert_eq!(gotcha_tick(m.0, 1), gotcha_result::TcRejected);
        let binary = [b'T', 0xff, 0xfe, b'\n'];
        assert_eq!(gotcha_uplink(m.0, binary.as_ptr(), binary.len()), gotcha_result::Ok);
        assert_eq!(gotcha_tick(m.0, 1), gotcha_result::TcRejected);
    }
    assert_eq!(telemetry_with("TcAccepted").len(), 1);
    let rejected = telemetry_with("TcRejected");
    assert_eq!(rejected.len(), 3, "{rejected:?}");
    assert!(rejected[0].contains(r#""reason":"Replayed","code":4,"#), "{rejected:?}");
    assert!(rejected[1].contains(r#""line":0,"reason":"TooLong","code":16,"#), "{rejected:?}");
    assert!(rejected[2].contains(r#""line":0,"reason":"NotText","code":17,"#), "{rejected:?}");
}

#[test]
fn a_required_function_that_calls_back_in_is_refused() {
    let m = loaded();
    LAYER.with(|l| l.borrow_mut().reenter = Some(m.0));
    let goal = c"Communicating(f1, w1-0, h0-0)";
    // SAFETY: a loaded controller; NUL-terminated literals.
    unsafe {
        assert_eq!(gotcha_observe(m.0, c"RobotBase".as_ptr(), c"At(w0-0)".as_ptr()), gotcha_result::Ok);
        assert_eq!(
            gotcha_post_goal(m.0, c"Mission".as_ptr(), goal.as_ptr(), 10, -1, core::ptr::null_mut()),
            gotcha_result::Ok
        );
        for _ in 0..10 {
            gotcha_tick(m.0, 16);
        }
    }
    let r = LAYER.with(|l| l.borrow().reentered);
    assert_eq!(r, Some(gotcha_result::Reentered));
}

/// Reports where everything is at the start of the seed mission and uplinks its E4 goals file.
fn start_seed_mission(m: &Mem) {
    // SAFETY: a loaded controller; NUL-terminated literals.
    unsafe {
        for (t, v) in
            [("RobotBase", c"At(w0-0)"), ("PTU", c"At(h0-0)"), ("Camera", c"Idle"), ("Communication", c"Idle")]
        {
            let t = std::ffi::CString::new(t).unwrap();
            assert_eq!(gotcha_observe(m.0, t.as_ptr(), v.as_ptr()), gotcha_result::Ok);
        }
    }
    assert_eq!(uplink(m, E4_GOALS), gotcha_result::Ok);
}

fn uplink(m: &Mem, file: &str) -> gotcha_result {
    // SAFETY: a loaded controller; `len` readable bytes.
    unsafe { gotcha_uplink(m.0, file.as_ptr(), file.len()) }
}

/// Whether telemetry from its line `since` on has told goal `id` achieved.
fn achieved(since: usize, id: u16) -> bool {
    let feedback = std::format!(r#""goal":{id},"feedback":"Achieved""#);
    all_telemetry().iter().skip(since).any(|l| l.contains(&feedback))
}

/// Ticks from tick `from` (the agent's clock) until `done` or tick `until`, the functional layer
/// reporting each activity's end after each tick; the tick reached.
fn run(m: &Mem, from: i64, until: i64, done: impl Fn() -> bool) -> i64 {
    let mut tick = from;
    while tick < until && !done() {
        // SAFETY: a loaded controller.
        let r = unsafe { gotcha_tick(m.0, 16) };
        assert!(matches!(r, gotcha_result::Ok | gotcha_result::LatencyExceeded), "tick {tick}: {r:?}");
        tick += 1;
        report(m, tick * 1_000_000);
    }
    tick
}

/// The goals posted to the Mission timeline (ground's; the Planning Reactor's dispatches aside).
fn mission_goals() -> Vec<String> {
    telemetry_with(r#""event":"GoalPosted""#).into_iter().filter(|l| l.contains(r#""timeline":"Mission""#)).collect()
}

fn all_telemetry() -> Vec<String> {
    LAYER.with(|l| l.borrow().telemetry.iter().map(|t| t.2.clone()).collect())
}

/// The seed mission through the C ABI: the E4 goals file uplinked at tick 0, one-second ticks, the
/// functional layer reporting each activity's end; both goals achieved, as on the host.
#[test]
fn the_seed_mission_achieves_both_goals_through_the_c_abi() {
    let m = loaded();
    start_seed_mission(&m);
    let ticks = run(&m, 0, 300, || achieved(0, 1) && achieved(0, 2));
    let posted = telemetry_with("GoalPosted");
    assert!(
        posted[0].contains(r#""goal":1,"timeline":"Mission","value":"Communicating(f1, w4-5, h35-45)""#),
        "{posted:?}"
    );
    assert!(achieved(0, 1) && achieved(0, 2), "after {ticks} ticks: {:?}", all_telemetry());
    let (at, battery, commands) = LAYER.with(|l| {
        let l = l.borrow();
        let sim = l.sim.borrow();
        (sim.at, sim.battery, l.commands.clone())
    });
    assert!(commands.contains(&("Communication".to_string(), "Communicating(f1)".to_string())), "{commands:?}");
    assert!(commands.contains(&("Communication".to_string(), "Communicating(f2)".to_string())), "{commands:?}");
    assert!(at == (4, 5) || at == (5, 2), "{at:?}");
    assert!(battery < 100);
}

/// Each adopted plan is downlinked token by token right after the entries of the tick that adopted it,
/// as many as `PlanReady` has steps, in step order; each step dispatched later is its token, on the same
/// timeline with the same value, in the tick of an agent time inside its start window.
#[test]
fn each_adopted_plan_is_downlinked_token_by_token_after_its_tick() {
    let since = LAYER.with(|l| l.borrow().telemetry.len());
    let m = loaded();
    start_seed_mission(&m);
    run(&m, 0, 300, || achieved(since, 1) && achieved(since, 2));
    let lines: Vec<(u32, u16, serde_json::Value)> = LAYER.with(|l| {
        l.borrow().telemetry[since..].iter().map(|(t, id, j)| (*t, *id, serde_json::from_str(j).unwrap())).collect()
    });
    let (mut plans, mut dispatched) = (0, 0);
    for (i, (tick, _, ready)) in lines.iter().enumerate().filter(|(_, l)| l.1 == 5) {
        plans += 1;
        let steps = ready["steps"].as_u64().unwrap() as usize;
        let first = i + lines[i..].iter().position(|l| l.0 != *tick || l.1 == 25).unwrap();
        let tokens = &lines[first..first + steps];
        for (step, (t, id, token)) in tokens.iter().enumerate() {
            assert_eq!((*t, *id, token["step"].as_u64()), (*tick, 25, Some(step as u64)), "{token}");
        }
        assert!(lines.get(first + steps).is_none_or(|l| l.0 > *tick), "tokens after the tick's entries");
        let next = lines[first..].iter().position(|l| l.1 == 5).map_or(lines.len(), |n| first + n);
        for (at, _, d) in lines[first + steps..next].iter().filter(|l| l.1 == 4) {
            let token = &tokens[d["step"].as_u64().unwrap() as usize].2;
            assert_eq!((&token["timeline"], &token["value"]), (&d["timeline"], &d["value"]), "{d}");
            let (min, max) = (token["start_min"].as_f64().unwrap(), token["start_max"].as_f64().unwrap());
            assert!(min <= f64::from(*at) && f64::from(*at) <= max, "{d} at {at} s outside {token}");
            dispatched += 1;
        }
    }
    assert!(plans > 0 && dispatched > 0, "{plans} plans, {dispatched} dispatches");
}

/// Stops the rover as a processor reset at tick `tick` does; where its base then is.
fn reset_rover(tick: i64) -> (i64, i64) {
    LAYER.with(|l| {
        let l = l.borrow();
        let mut sim = l.sim.borrow_mut();
        sim.reset(Time(tick * 1_000_000));
        sim.at
    })
}

/// Runs the seed mission with `config` into its first drive (to w5-2, 70 s), then resets the rover
/// there; the tick reached.
fn seed_mission_until_reset(m: &Mem, config: &gotcha_config) -> i64 {
    load_into(m, config);
    start_seed_mission(m);
    let reached = run(m, 0, 30, || false);
    let at = reset_rover(reached);
    assert!(![(0, 0), (5, 2), (4, 5)].contains(&at), "the reset stops the first drive part of the way: {at:?}");
    reached
}

/// A processor reset in the middle of the first drive: the controller's buffer initialised and loaded
/// again with the same NVM buffer, at the tick the clock reached, restores the checkpoint (the goals,
/// the world, the last sequence number), plans again from where the drive stopped and achieves both
/// goals; the E4 file uplinked again is a replay.
#[test]
fn a_controller_reset_in_the_middle_of_a_drive_restores_its_checkpoint_and_achieves_both_goals() {
    let (m, mut nvm) = (Mem::new(), std::vec![0u8; GOTCHA_CHECKPOINT_SIZE]);
    let reached = seed_mission_until_reset(&m, &with_nvm(&mut nvm, 0));
    assert_eq!(telemetry_with("ColdStart"), [r#"{"tick":0,"id":20,"event":"ColdStart","reason":"Empty"}"#]);
    let before = all_telemetry().len();
    let now = reached + 3;
    load_into(&m, &with_nvm(&mut nvm, now));
    let restored = telemetry_with(r#""event":"Restored""#);
    assert_eq!(restored.len(), 1, "{restored:?}");
    assert!(restored[0].starts_with(&std::format!(r#"{{"tick":{now},"id":19,"#)), "{restored:?}");
    let saved: i64 = restored[0].split(r#""saved":"#).nth(1).unwrap().trim_end_matches('}').parse().unwrap();
    assert!(saved < reached, "{restored:?}");
    report(&m, now * 1_000_000);

    // The sequence number was kept: the same file again is a replay.
    assert_eq!(uplink(&m, E4_GOALS), gotcha_result::Ok);
    // SAFETY: a loaded controller.
    assert_eq!(unsafe { gotcha_tick(m.0, 16) }, gotcha_result::TcRejected);
    report(&m, (now + 1) * 1_000_000);
    let rejected = telemetry_with("TcRejected");
    assert!(rejected.len() == 1 && rejected[0].contains(r#""reason":"Replayed""#), "{rejected:?}");

    let ticks = run(&m, now + 1, 400, || achieved(before, 1) && achieved(before, 2));
    assert!(achieved(before, 1) && achieved(before, 2), "after {ticks} ticks: {:?}", all_telemetry());
    // The goals came from the restored goal book, not posted again.
    assert_eq!(mission_goals().len(), 2);
    assert!(telemetry_with("CheckpointFailed").is_empty());
}

/// Without NVM nothing is kept and nothing of recovery is told: after a reset the controller starts
/// from its initial state at tick 0, and the same E4 file is accepted again and its goals posted anew.
#[test]
fn without_nvm_a_reset_starts_over_and_no_recovery_is_told() {
    let m = Mem::new();
    seed_mission_until_reset(&m, &config());
    load_into(&m, &config());
    report(&m, 0);
    assert_eq!(uplink(&m, E4_GOALS), gotcha_result::Ok);
    run(&m, 0, 1, || false);
    assert_eq!(telemetry_with("TcAccepted").len(), 2);
    let posted = mission_goals();
    assert_eq!(posted.len(), 4, "{posted:?}");
    assert!(posted[2].starts_with(r#"{"tick":0,"id":1,"event":"GoalPosted","goal":1,"#), "{posted:?}");
    for event in ["Restored", "ColdStart", "CheckpointFailed"] {
        assert!(telemetry_with(event).is_empty(), "{event}");
    }
}

/// An NVM buffer whose two checkpoints were both damaged (a payload byte flipped in each slot) restores
/// nothing: `ColdStart` with reason `Corrupt`, and the mission runs again from the initial state.
#[test]
fn a_corrupted_nvm_buffer_is_a_cold_start_and_the_mission_runs_from_the_initial_state() {
    let (m, mut nvm) = (Mem::new(), std::vec![0u8; GOTCHA_CHECKPOINT_SIZE]);
    let reached = seed_mission_until_reset(&m, &with_nvm(&mut nvm, 0));
    let half = nvm.len() / 2;
    for slot in [0, half] {
        assert_eq!(&nvm[slot..slot + 4], b"GCKP", "both slots hold a checkpoint");
        nvm[slot + 24] ^= 0x10;
    }
    let (now, before) = (reached + 3, all_telemetry().len());
    load_into(&m, &with_nvm(&mut nvm, now));
    let cold = telemetry_with("ColdStart");
    assert_eq!(cold.len(), 2, "{cold:?}");
    assert_eq!(cold[1], std::format!(r#"{{"tick":{now},"id":20,"event":"ColdStart","reason":"Corrupt"}}"#));
    assert!(telemetry_with("Restored").is_empty());
    report(&m, now * 1_000_000);
    // Nothing was kept: the file is new to this controller, its goals posted anew (ids from 1 again),
    // and achieved.
    assert_eq!(uplink(&m, E4_GOALS), gotcha_result::Ok);
    let ticks = run(&m, now, 400, || achieved(before, 1) && achieved(before, 2));
    assert_eq!(telemetry_with("TcAccepted").len(), 2);
    let posted = mission_goals();
    assert!(posted.len() == 4 && posted[2].contains(r#""goal":1,"#), "{posted:?}");
    assert!(achieved(before, 1) && achieved(before, 2), "after {ticks} ticks: {:?}", all_telemetry());
}

/// Slots smaller than a checkpoint: each checkpoint not written is told, and the controller runs on.
#[test]
fn nvm_slots_too_small_are_told_and_the_controller_runs_on() {
    let (m, mut nvm) = (Mem::new(), std::vec![0u8; 2 * 64]);
    load_into(&m, &with_nvm(&mut nvm, 0));
    start_seed_mission(&m);
    run(&m, 0, 2, || false);
    let failed = telemetry_with("CheckpointFailed");
    assert!(!failed.is_empty(), "{:?}", all_telemetry());
    assert!(failed.iter().all(|l| l.ends_with(r#""event":"CheckpointFailed","reason":"TooLarge","slot":64}"#)));
    assert_eq!(mission_goals().len(), 2);
}

#[test]
fn authentication_is_on_by_default_and_a_crc_file_commands_nothing() {
    for (config, verdict) in [
        (config(), gotcha_result::TcRejected),
        (gotcha_config { keys: core::ptr::null(), keys_len: 0, ..config() }, gotcha_result::TcRejected),
        (gotcha_config { accept_unauthenticated: true, ..config() }, gotcha_result::Ok),
    ] {
        LAYER.with(|l| l.borrow_mut().telemetry.clear());
        let m = Mem::new();
        load_into(&m, &config);
        assert_eq!(uplink(&m, E4_GOALS_CRC), gotcha_result::Ok);
        // SAFETY: a loaded controller.
        assert_eq!(unsafe { gotcha_tick(m.0, 1) }, verdict);
        let rejected = telemetry_with("TcRejected");
        if verdict == gotcha_result::TcRejected {
            assert!(rejected.len() == 1 && rejected[0].contains(r#""reason":"Unauthenticated""#), "{rejected:?}");
            assert!(telemetry_with("GoalPosted").is_empty(), "a goal of the rejected file was posted");
        } else {
            assert!(rejected.is_empty(), "{rejected:?}");
        }
    }
}

/// Every telemetry line comes as a space packet too, right after it: a TM packet of APID 100 stamped with
/// the line's tick, whose data ends with the line, the file verdicts and their telecommands' execution
/// service 1 reports and the rest service 5's; the sequence count runs from 0 at each load, a reset's too.
#[test]
fn every_telemetry_line_comes_as_a_space_packet_too_counted_from_each_load() {
    let (m, mut nvm) = (Mem::new(), std::vec![0u8; GOTCHA_CHECKPOINT_SIZE]);
    let reached = seed_mission_until_reset(&m, &with_nvm(&mut nvm, 0));
    let before_reset = LAYER.with(|l| l.borrow().packets.len());
    let now = reached + 3;
    load_into(&m, &with_nvm(&mut nvm, now));
    run(&m, now, now + 5, || false);
    let (lines, packets) = LAYER.with(|l| (l.borrow().telemetry.clone(), l.borrow().packets.clone()));
    assert_eq!(lines.len(), packets.len());
    assert!(lines[before_reset..].iter().any(|l| l.2.contains(r#""event":"Restored""#)));
    for (n, ((tick, id, line), p)) in lines.iter().zip(&packets).enumerate() {
        let count = if n < before_reset { n } else { n - before_reset };
        assert_eq!(p[..4], [0x08, 0x64, 0xC0 | (count >> 8) as u8, count as u8], "{line}");
        assert_eq!(usize::from(u16::from_be_bytes([p[4], p[5]])), p.len() - 7, "{line}");
        assert_eq!(p[13..19], [tick.to_be_bytes().as_slice(), &[0, 0]].concat(), "{line}: one-second ticks");
        assert_eq!(p[7], if matches!(id, 13 | 14 | 22..=24) { 1 } else { 5 }, "{line}");
        assert!(p.len() <= GOTCHA_MAX_PACKET && p[..p.len() - 2].ends_with(line.as_bytes()), "{line}");
    }
    for (event, message) in [("TcAccepted", [1, 1]), ("TcStarted", [1, 3])] {
        let at = lines.iter().position(|l| l.2.contains(event)).unwrap_or_else(|| panic!("no {event}"));
        assert_eq!(packets[at][7..9], message, "{event}");
    }
}

#[test]
fn a_goal_posted_through_the_c_abi_can_be_recalled() {
    LAYER.with(|l| l.borrow_mut().telemetry.clear());
    let m = loaded();
    let mut id = 0u16;
    let goal = c"Communicating(f1, w4-5, h35-45)";
    // SAFETY: a loaded controller; NUL-terminated literals; a writable id.
    unsafe {
        assert_eq!(gotcha_post_goal(m.0, c"Mission".as_ptr(), goal.as_ptr(), 10, -1, &mut id), gotcha_result::Ok);
        assert_eq!(gotcha_recall_goal(m.0, id), gotcha_result::Ok);
        assert_eq!(gotcha_recall_goal(core::ptr::null_mut(), id), gotcha_result::NullPointer);
        assert_eq!(gotcha_tick(m.0, 16), gotcha_result::Ok);
    }
    let dropped = std::format!(r#""goal":{id},"feedback":"Dropped""#);
    assert_eq!(telemetry_with(&dropped).len(), 1, "{:?}", telemetry_with("GoalFeedback"));
    assert!(telemetry_with("\"PlanReady\"").is_empty(), "a plan was made for the recalled goal");
}

/// Twelve hard goals at once, more than the flight profile plans in detail at a time (`MAX_BATCH_GOALS`
/// of them): each plan takes the most urgent batch, the others wait in the book, and every goal is
/// achieved, its picture taken where it says and sent, each told once.
#[test]
fn twelve_goals_posted_at_once_are_planned_batch_by_batch_and_all_achieved() {
    use gotcha_core::limits::MAX_BATCH_GOALS;
    LAYER.with(|l| {
        let l = l.borrow_mut();
        *l.sim.borrow_mut() = Sim::new(Map::open(7, 7).unwrap(), 1000);
    });
    let since = all_telemetry().len();
    let m = loaded();
    start_seed_mission(&m);
    // The seed file's two goals arrive in tick 0, ten more posted directly after it: twelve pending.
    run(&m, 0, 1, || false);
    let goals: Vec<String> =
        (3..=12).map(|i| std::format!("Communicating(f{i}, w{}-{}, h{}-{})", i % 7, (3 * i) % 7, 10 * i, i)).collect();
    for goal in &goals {
        let value = std::ffi::CString::new(goal.as_str()).unwrap();
        // SAFETY: a loaded controller; NUL-terminated strings; no id wanted.
        let r = unsafe { gotcha_post_goal(m.0, c"Mission".as_ptr(), value.as_ptr(), 10, -1, core::ptr::null_mut()) };
        assert_eq!(r, gotcha_result::Ok, "{goal}");
    }
    // The seed file's two and the ten posted directly.
    let ids: Vec<u16> = (1..=12).collect();
    let ticks = run(&m, 1, 3000, || ids.iter().all(|&id| achieved(since, id)));
    let telemetry: Vec<String> = all_telemetry().into_iter().skip(since).collect();
    let unachieved: Vec<u16> = ids.iter().copied().filter(|&id| !achieved(since, id)).collect();
    assert!(unachieved.is_empty(), "after {ticks} ticks, not achieved: {unachieved:?}");
    for id in &ids {
        let feedback = std::format!(r#""goal":{id},"feedback""#);
        let finals = telemetry.iter().filter(|l| l.contains(&feedback) && !l.contains("Accepted")).count();
        assert_eq!(finals, 1, "goal {id}");
    }
    let trouble = ["CapacityExceeded", "NoPlan", r#""event":"Lost""#];
    let limits = telemetry.iter().filter(|l| trouble.iter().any(|t| l.contains(t))).count();
    assert_eq!(limits, 0, "{telemetry:?}");
    // Every picture the goals name was taken and sent: the ground truth agrees with the feedback.
    let commands = LAYER.with(|l| l.borrow().commands.clone());
    for i in 1..=12 {
        let sent = ("Communication".to_string(), std::format!("Communicating(f{i})"));
        assert!(commands.contains(&sent), "f{i} never sent: {commands:?}");
    }
    // The first plan holds a batch, not every goal: at most four goals of four steps each.
    let first = telemetry.iter().find(|l| l.contains(r#""event":"PlanReady""#)).unwrap();
    let steps: usize = first.split(r#""steps":"#).nth(1).unwrap().split([',', '}']).next().unwrap().parse().unwrap();
    assert!(steps <= 4 * MAX_BATCH_GOALS, "{first}");
    assert!(telemetry.iter().filter(|l| l.contains(r#""event":"PlanReady""#)).count() >= ids.len() / MAX_BATCH_GOALS);
}
