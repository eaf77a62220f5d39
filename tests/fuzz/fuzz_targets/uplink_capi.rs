//! Uplinked bytes through the C ABI, as the integrator passes them: a controller loaded with the rover
//! (a fresh one per input, at the autonomy level the input picks) takes the bytes with `gotcha_uplink`
//! and runs two ticks. No result may be a controller bug (`INTERNAL`, `AGENT_INIT`), every telemetry
//! line is a UTF-8 JSON object and every space packet a TM packet of APID 100 whose length field is its
//! length.
//!
//! The required `gotcha_platform_*` functions are defined here over the core's simulated rover (an open
//! 7x7 grid), as ports/capi/src/tests.rs does; the rover starts afresh for each input.
//!
//! Input: one control byte (bits 0-1: the level at load, E1 .. E4), then the file.
#![no_main]

use core::ffi::{CStr, c_char};
use gotcha_capi::*;
use gotcha_core::port::{Device, ExternalFunctions};
use gotcha_core::sim::{Map, PathPlanner, Sim, SimDevice, device};
use gotcha_core::time::Time;
use gotcha_core::value::Value;
use gotcha_fuzz::{DOMAIN, INITIAL, MAPPING, MODEL};
use libfuzzer_sys::fuzz_target;
use std::alloc::{Layout, alloc_zeroed, dealloc};
use std::cell::RefCell;

/// A provisioned key, so that files naming it (and resealed by libFuzzer's mutations) reach the MAC check.
const KEY: gotcha_key = gotcha_key { id: 1, revoked: false, secret: [0x5A; 32] };

fn rover() -> Sim {
    Sim::new(Map::open(7, 7).unwrap(), 100)
}

thread_local! {
    /// The simulated rover behind the required functions, reset for each input.
    static SIM: &'static RefCell<Sim> = Box::leak(Box::new(RefCell::new(rover())));
}

fn sim_device(timeline: &str) -> Option<SimDevice<'static>> {
    device(timeline).map(|device| SimDevice { sim: SIM.with(|s| *s), device })
}

/// SAFETY (all five): the controller passes NUL-terminated strings, `nargs` of them in `args`, a
/// writable `value` and `len` readable bytes, valid during the call.
#[unsafe(no_mangle)]
extern "C" fn gotcha_platform_command(timeline: *const c_char, value: *const c_char, now_us: i64) -> u32 {
    let (timeline, value) =
        unsafe { (CStr::from_ptr(timeline).to_str().unwrap(), CStr::from_ptr(value).to_str().unwrap()) };
    let Some(mut d) = sim_device(timeline) else { return GOTCHA_COMMAND_UNKNOWN };
    let now = Time(now_us);
    if value == "Stop" {
        d.stop(now);
        return GOTCHA_COMMAND_ACCEPTED;
    }
    let Ok(value) = Value::parse(value) else { return GOTCHA_COMMAND_UNKNOWN };
    command_code(d.command(&value, now))
}

#[unsafe(no_mangle)]
extern "C" fn gotcha_platform_telemetry(_tick: u32, _id: u16, json: *const c_char) {
    let json = unsafe { CStr::from_ptr(json) }.to_str().expect("telemetry is UTF-8");
    assert!(json.starts_with('{') && json.ends_with('}'), "not a JSON object: {json}");
}

#[unsafe(no_mangle)]
extern "C" fn gotcha_platform_packet(bytes: *const u8, len: usize) {
    let p = unsafe { core::slice::from_raw_parts(bytes, len) };
    assert!(len <= GOTCHA_MAX_PACKET && p.len() > 7 && p[..2] == [0x08, 0x64], "not a TM packet: {p:02x?}");
    assert_eq!(usize::from(u16::from_be_bytes([p[4], p[5]])) + 7, len, "packet data length: {p:02x?}");
}

#[unsafe(no_mangle)]
extern "C" fn gotcha_platform_evaluate(
    name: *const c_char,
    args: *const *const c_char,
    nargs: usize,
    value: *mut i64,
) -> bool {
    let (name, args) = unsafe {
        let args: Vec<&str> = (0..nargs).map(|i| CStr::from_ptr(*args.add(i)).to_str().unwrap()).collect();
        (CStr::from_ptr(name).to_str().unwrap(), args)
    };
    let Some(v) = (PathPlanner { sim: SIM.with(|s| *s) }).evaluate(name, &args) else { return false };
    unsafe { *value = v.raw() };
    true
}

#[unsafe(no_mangle)]
extern "C" fn gotcha_platform_panic(message: *const c_char, len: usize) {
    let message = unsafe { core::slice::from_raw_parts(message.cast::<u8>(), len) };
    panic!("gotcha_platform_panic: {}", String::from_utf8_lossy(message));
}

fn text(s: &'static str) -> gotcha_text {
    gotcha_text { ptr: s.as_ptr(), len: s.len() }
}

fn layout() -> Layout {
    Layout::from_size_align(GOTCHA_MEM_SIZE, GOTCHA_MEM_ALIGN).unwrap()
}

fn is_bug(r: gotcha_result) -> bool {
    matches!(r, gotcha_result::Internal | gotcha_result::AgentInit)
}

fuzz_target!(|data: &[u8]| {
    let Some((&control, file)) = data.split_first() else { return };
    SIM.with(|s| *s.borrow_mut() = rover());
    let domain =
        gotcha_domain { pddl: text(DOMAIN), timelines: text(MAPPING), reactor: text(MODEL), initial: text(INITIAL) };
    let config = gotcha_config {
        tick_us: 1_000_000,
        level: u32::from(control & 3) + 1,
        validate: true,
        nvm: core::ptr::null_mut(),
        nvm_len: 0,
        now_tick: 0,
        // Both trailers reach the decoder: the CRC files of the corpus, and MACs under key 1.
        keys: &KEY,
        keys_len: 1,
        accept_unauthenticated: true,
    };
    // SAFETY: a zeroed buffer of the controller's size and alignment; `'static` texts; `file` readable.
    unsafe {
        let m: *mut gotcha_mem = alloc_zeroed(layout()).cast();
        assert_eq!(gotcha_init(m.cast(), GOTCHA_MEM_SIZE), gotcha_result::Ok);
        assert_eq!(gotcha_load(m, &domain, &config), gotcha_result::Ok);
        for (t, v) in
            [(c"RobotBase", c"At(w0-0)"), (c"PTU", c"At(h0-0)"), (c"Camera", c"Idle"), (c"Communication", c"Idle")]
        {
            assert_eq!(gotcha_observe(m, t.as_ptr(), v.as_ptr()), gotcha_result::Ok);
        }
        let r = gotcha_uplink(m, file.as_ptr(), file.len());
        let expected = if file.len() > gotcha_core::limits::MAX_TC_FILE {
            gotcha_result::TcFileTooLong
        } else {
            gotcha_result::Ok
        };
        assert_eq!(r, expected);
        for tick in 0..2 {
            let r = gotcha_tick(m, 16);
            assert!(!is_bug(r), "tick {tick}: {r:?}");
        }
        dealloc(m.cast(), layout());
    }
});
