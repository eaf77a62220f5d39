//! The C ABI driven as C drives it, with the required functions defined here (per test thread): the
//! seed mission on a small functional layer with the numbers of `hosted/src/sim.rs`, the caller errors,
//! re-entry, load errors.

extern crate std;
use super::*;
use core::ffi::CStr;
use std::alloc::{Layout, alloc_zeroed, dealloc};
use std::cell::RefCell;
use std::string::{String, ToString};
use std::vec::Vec;

const DOMAIN: &str = include_str!("../../../domains/rover/domain.pddl");
const INITIAL: &str = include_str!("../../../domains/rover/initial.pddl");
const MAPPING: &str = include_str!("../../../domains/rover/timelines.txt");
const MODEL: &str = include_str!("../../../domains/rover/reactor.txt");
const E4_GOALS: &str = include_str!("../../../domains/rover/tc/e4-goals.tc");

/// A running activity on one device: its value, end (µs) and where it leaves the base or the PTU.
#[derive(Clone)]
struct Activity {
    timeline: String,
    end: i64,
    rest: String,
}

/// The functional layer of one test thread.
#[derive(Default)]
struct Layer {
    at: (i64, i64),
    ptu: (i64, i64),
    battery: i64,
    running: Vec<Activity>,
    commands: Vec<(String, String)>,
    telemetry: Vec<(u32, u16, String)>,
    /// When set, the command callback calls `gotcha_observe` on it (a forbidden re-entry).
    reenter: Option<*mut gotcha_mem>,
    reentered: Option<gotcha_result>,
    refuse: bool,
}

std::thread_local! {
    static LAYER: RefCell<Layer> = RefCell::new(Layer { battery: 100, ..Layer::default() });
}

fn cell(name: &str) -> Option<(i64, i64)> {
    let (a, b) = name.get(1..)?.split_once('-')?;
    Some((a.parse().ok()?, b.parse().ok()?))
}

fn arg(value: &str) -> &str {
    value.split_once('(').map_or("", |(_, r)| r.trim_end_matches(')').split(',').next().unwrap_or("").trim())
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
        if value == "Stop" {
            l.running.retain(|a| a.timeline != timeline);
            return GOTCHA_COMMAND_ACCEPTED;
        }
        if l.refuse {
            return GOTCHA_COMMAND_FAULT;
        }
        if l.running.iter().any(|a| a.timeline == timeline) {
            return GOTCHA_COMMAND_BUSY;
        }
        let target = cell(arg(value));
        let (seconds, rest) = match (timeline, value.split('(').next().unwrap()) {
            ("RobotBase", "GoingTo") => {
                let Some(to) = target else { return GOTCHA_COMMAND_UNKNOWN };
                let steps = (l.at.0 - to.0).abs() + (l.at.1 - to.1).abs();
                l.battery -= steps;
                l.at = to;
                (steps * 10, std::format!("At({})", arg(value)))
            }
            ("PTU", "PointingTo") => {
                let Some(to) = target else { return GOTCHA_COMMAND_UNKNOWN };
                let s = ((l.ptu.0 - to.0).abs() + (l.ptu.1 - to.1).abs()) / 20;
                l.ptu = to;
                (s, std::format!("At({})", arg(value)))
            }
            ("Camera", "TakingPicture") => (2, "Idle".to_string()),
            ("Communication", "Communicating") => (5, "Idle".to_string()),
            _ => return GOTCHA_COMMAND_UNKNOWN,
        };
        l.running.push(Activity { timeline: timeline.to_string(), end: now_us + seconds * 1_000_000, rest });
        GOTCHA_COMMAND_ACCEPTED
    })
}

#[unsafe(no_mangle)]
extern "C" fn gotcha_platform_telemetry(tick: u32, id: u16, json: *const c_char) {
    // SAFETY: the controller passes a NUL-terminated string.
    let json = unsafe { CStr::from_ptr(json) }.to_str().unwrap().to_string();
    LAYER.with(|l| l.borrow_mut().telemetry.push((tick, id, json)));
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
    let (Some(a), Some(b)) = (args.first().and_then(|a| cell(a)), args.get(1).and_then(|b| cell(b))) else {
        return false;
    };
    if a == b {
        return false;
    }
    let d = (a.0 - b.0).abs() + (a.1 - b.1).abs();
    let v = match name {
        "connected" => 1,
        "pathplanner_time" => d * 10,
        "pathplanner_battery" => d,
        "ptu_time" => d / 20,
        _ => return false,
    };
    // SAFETY: writable, by the contract.
    unsafe { *value = v * 1_000_000 };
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

const CONFIG: gotcha_config = gotcha_config { tick_us: 1_000_000, level: 4, validate: true };

fn loaded() -> Mem {
    let m = Mem::new();
    // SAFETY: a buffer of the right size and alignment; the texts are `'static`.
    unsafe {
        assert_eq!(gotcha_init(m.0.cast(), GOTCHA_MEM_SIZE), gotcha_result::Ok);
        assert_eq!(gotcha_load(m.0, &rover(), &CONFIG), gotcha_result::Ok);
    }
    m
}

/// Reports every activity that ended by `now_us`, as the C functional layer does between ticks.
fn report(m: &Mem, now_us: i64) {
    let ended: Vec<Activity> = LAYER.with(|l| {
        let mut l = l.borrow_mut();
        let (done, running) = l.running.drain(..).partition(|a| a.end <= now_us);
        l.running = running;
        done
    });
    for a in ended {
        let (t, v) = (std::ffi::CString::new(a.timeline).unwrap(), std::ffi::CString::new(a.rest).unwrap());
        // SAFETY: a loaded controller, NUL-terminated strings.
        assert_eq!(unsafe { gotcha_observe(m.0, t.as_ptr(), v.as_ptr()) }, gotcha_result::Ok);
    }
}

fn telemetry_with(s: &str) -> Vec<String> {
    LAYER.with(|l| l.borrow().telemetry.iter().filter(|t| t.2.contains(s)).map(|t| t.2.clone()).collect())
}

#[test]
fn result_codes_are_unique_named_and_in_their_bands() {
    for (i, r) in gotcha_result::ALL.iter().enumerate() {
        assert!(gotcha_result::ALL.iter().skip(i + 1).all(|o| *o as u32 != *r as u32), "{r:?} reused");
        // SAFETY: a static NUL-terminated string.
        let name = unsafe { CStr::from_ptr(gotcha_result_name(*r as u32)) }.to_str().unwrap();
        assert_eq!(name, r.name().to_str().unwrap());
        let band = match r.band() {
            0 => *r == gotcha_result::Ok,
            1 => {
                matches!(r, gotcha_result::NoPlan | gotcha_result::ReactorFailed | gotcha_result::PlanInvalid)
                    || matches!(
                        r,
                        gotcha_result::TcRejected | gotcha_result::CommandFailed | gotcha_result::LatencyExceeded
                    )
            }
            2 => name.contains("LIMIT") || name.contains("TOO_") || name.contains("FULL") || name.contains("LOST"),
            3 | 4 => true,
            _ => false,
        };
        assert!(band, "{name} is outside its band");
    }
    // SAFETY: a static NUL-terminated string.
    assert_eq!(unsafe { CStr::from_ptr(gotcha_result_name(999)) }, c"GOTCHA_RESULT_UNKNOWN");
    assert_eq!(gotcha_result::ALL.iter().filter(|r| r.band() == 3).count(), 15);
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
        assert_eq!(gotcha_load(m.0, core::ptr::null(), &CONFIG), gotcha_result::NullPointer);
        let bad = gotcha_config { tick_us: 0, ..CONFIG };
        assert_eq!(gotcha_load(m.0, &rover(), &bad), gotcha_result::BadConfig);
        let bad = gotcha_config { level: 5, ..CONFIG };
        assert_eq!(gotcha_load(m.0, &rover(), &bad), gotcha_result::BadConfig);
        assert_eq!(gotcha_load(m.0, &rover(), &CONFIG), gotcha_result::Ok);
        assert_eq!(gotcha_load(m.0, &rover(), &CONFIG), gotcha_result::AlreadyLoaded);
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
        assert_eq!(gotcha_load(m.0, &broken, &CONFIG), gotcha_result::BadDomain);
        assert_eq!(gotcha_load(m.0, &bad_model, &CONFIG), gotcha_result::BadModel);
        let bytes = gotcha_domain { initial: gotcha_text { ptr: [0xffu8, 0xfe].as_ptr(), len: 2 }, ..rover() };
        assert_eq!(gotcha_load(m.0, &bytes, &CONFIG), gotcha_result::BadText);
        assert_eq!(gotcha_load(m.0, &rover(), &CONFIG), gotcha_result::Ok);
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
        assert_eq!(gotcha_uplink(m.0, file.as_ptr(), MAX_TC_FILE + 1), gotcha_result::TcFileTooLong);
        assert_eq!(gotcha_tick(m.0, 1), gotcha_result::Ok);
        // The same file again: replayed sequence number.
        assert_eq!(gotcha_uplink(m.0, file.as_ptr(), file.len()), gotcha_result::Ok);
        assert_eq!(gotcha_tick(m.0, 1), gotcha_result::TcRejected);
    }
    assert_eq!(telemetry_with("TcAccepted").len(), 1);
    let rejected = telemetry_with("TcRejected");
    assert!(rejected.len() == 1 && rejected[0].contains(r#""reason":"Replayed","code":4,"#), "{rejected:?}");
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

/// The seed mission through the C ABI: the E4 goals file uplinked at tick 0, one-second ticks, the
/// functional layer reporting each activity's end; both goals achieved, as on the host.
#[test]
fn the_seed_mission_achieves_both_goals_through_the_c_abi() {
    let m = loaded();
    // SAFETY: a loaded controller; NUL-terminated literals.
    unsafe {
        for (t, v) in
            [("RobotBase", c"At(w0-0)"), ("PTU", c"At(h0-0)"), ("Camera", c"Idle"), ("Communication", c"Idle")]
        {
            let t = std::ffi::CString::new(t).unwrap();
            assert_eq!(gotcha_observe(m.0, t.as_ptr(), v.as_ptr()), gotcha_result::Ok);
        }
        let file = E4_GOALS.as_bytes();
        assert_eq!(gotcha_uplink(m.0, file.as_ptr(), file.len()), gotcha_result::Ok);
    }
    let achieved = |id: &str| !telemetry_with(&std::format!(r#""goal":{id},"feedback":"Achieved""#)).is_empty();
    let mut ticks = 0;
    while ticks < 300 && !(achieved("1") && achieved("2")) {
        // SAFETY: a loaded controller.
        let r = unsafe { gotcha_tick(m.0, 16) };
        assert!(matches!(r, gotcha_result::Ok | gotcha_result::LatencyExceeded), "tick {ticks}: {r:?}");
        ticks += 1;
        report(&m, ticks * 1_000_000);
    }
    let posted = telemetry_with("GoalPosted");
    assert!(
        posted[0].contains(r#""goal":1,"timeline":"Mission","value":"Communicating(f1, w4-5, h35-45)""#),
        "{posted:?}"
    );
    assert!(achieved("1") && achieved("2"), "after {ticks} ticks: {:?}", LAYER.with(|l| l.borrow().telemetry.clone()));
    let (at, battery, commands) = LAYER.with(|l| {
        let l = l.borrow();
        (l.at, l.battery, l.commands.clone())
    });
    assert!(commands.contains(&("Communication".to_string(), "Communicating(f1)".to_string())), "{commands:?}");
    assert!(commands.contains(&("Communication".to_string(), "Communicating(f2)".to_string())), "{commands:?}");
    assert!(at == (4, 5) || at == (5, 2), "{at:?}");
    assert!(battery < 100);
}
