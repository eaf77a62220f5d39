//! The required functions the integrator implements in C, and the core port traits over them: one
//! [`CDevice`] per executive timeline (its state is what the functional layer last delivered with
//! `gotcha_observe`) and [`CFunctions`], the external function interface.

use crate::text::CText;
use core::cell::RefCell;
use core::ffi::c_char;
use gotcha_core::limits::MAX_ARITY;
use gotcha_core::num::Fixed;
use gotcha_core::port::{Device, DeviceError, ExternalFunctions};
use gotcha_core::time::Time;
use gotcha_core::value::Value;

/// `gotcha_platform_command` started the activity.
pub const GOTCHA_COMMAND_ACCEPTED: u32 = 0;
/// The device is busy with another activity; nothing started.
pub const GOTCHA_COMMAND_BUSY: u32 = 1;
/// Not a command this device knows; nothing started.
pub const GOTCHA_COMMAND_UNKNOWN: u32 = 2;
/// A hardware fault; nothing started. Any other return value is read as a fault too.
pub const GOTCHA_COMMAND_FAULT: u32 = 3;

/// The `GOTCHA_COMMAND_` code of what a [`Device`] answered: for integrators (and tests) whose
/// functional layer behind `gotcha_platform_command` is a Rust `Device`.
pub fn command_code(answer: Result<(), DeviceError>) -> u32 {
    match answer {
        Ok(()) => GOTCHA_COMMAND_ACCEPTED,
        Err(DeviceError::Busy) => GOTCHA_COMMAND_BUSY,
        Err(DeviceError::Unknown) => GOTCHA_COMMAND_UNKNOWN,
        Err(DeviceError::Fault) => GOTCHA_COMMAND_FAULT,
    }
}

// cbindgen emits these declarations into the header: they are the contract the C side implements.
unsafe extern "C" {
    /// REQUIRED. Starts activity `value` (`GoingTo(w4-5)`, `PointingTo(h35-45)`, or `Stop`: stop safely
    /// now) on the device behind `timeline` (`RobotBase`), at agent time `now_us` (microseconds since the
    /// first tick). Both strings are NUL-terminated and valid only during the call. It MUST return at
    /// once (the activity runs on; report its end with `gotcha_observe`) and MUST NOT call any `gotcha_`
    /// function. Returns one of the `GOTCHA_COMMAND_` codes; the return value of `Stop` is ignored.
    pub fn gotcha_platform_command(timeline: *const c_char, value: *const c_char, now_us: i64) -> u32;

    /// REQUIRED. One telemetry event of tick `tick`: `id` is its number (the `Event` ids of
    /// gotcha-core, never reused, 25 for a token of the plan adopted in the tick, or
    /// `GOTCHA_EVENT_LOAD_ERROR`), `json` a one-line JSON object,
    /// NUL-terminated, valid only during the call: `{"tick":71,"id":3,"event":"Observed",...}`, then the
    /// event's fields, each always present with one JSON type or `null` (the schema: gotcha-core's
    /// `core/src/agent/telemetry.rs`, the same lines as the ground downlink's `telemetry.jsonl`), or
    /// `{"tick":71,"id":3,"truncated":true}` when the line would not fit `GOTCHA_TELEMETRY_LINE`.
    /// MUST NOT call any `gotcha_` function.
    pub fn gotcha_platform_telemetry(tick: u32, id: u16, json: *const c_char);

    /// REQUIRED. The same telemetry event as one CCSDS space packet with a PUS-C secondary header, for
    /// the downlink to mission control: `len` bytes (at most `GOTCHA_MAX_PACKET`) at `bytes`, valid only
    /// during the call, sent right after its `gotcha_platform_telemetry` line. Packet type TM, APID 100,
    /// unsegmented, a sequence count from 0 at `gotcha_load`; service 1 verification reports for the
    /// telecommand files' verdicts, service 5 event reports for the rest; the data ends with the JSON
    /// line; a CRC-16 packet error control (the format: gotcha-core's `core/src/agent/pus.rs`, the same
    /// packets as the ground downlink's `tm.bin`). MUST NOT call any `gotcha_` function.
    pub fn gotcha_platform_packet(bytes: *const u8, len: usize);

    /// REQUIRED. The external function or predicate `name` (`pathplanner_time`) for the `nargs`
    /// NUL-terminated object names in `args` (`w0-0`, `w4-5`), valid only during the call. Returns true
    /// and writes `*value` in millionths (fixed point with 6 decimals: 90 s is 90000000) when it is
    /// defined; returns false when it is not (a predicate that is false, a traverse with no path). It
    /// MUST be deterministic and MUST NOT call any `gotcha_` function.
    pub fn gotcha_platform_evaluate(
        name: *const c_char,
        args: *const *const c_char,
        nargs: usize,
        value: *mut i64,
    ) -> bool;

    /// REQUIRED by the static library. Called by the panic handler, with a NUL-terminated message of
    /// `len` bytes (which code panicked, where): a controller bug or a broken invariant. This is the
    /// FDIR hook: reset, safe mode. It should not return; if it does, the controller spins forever.
    pub fn gotcha_platform_panic(message: *const c_char, len: usize);
}

/// Timelines of executive reactors one controller may have (the core builder's).
pub use gotcha_core::agent::controller::MAX_EXECUTIVES;

/// What the functional layer last delivered on one executive timeline.
#[derive(Clone, Copy, Default)]
pub struct Reported {
    /// Its last `gotcha_observe` (or the activity last accepted, until it reports).
    pub last: Value,
    /// An accepted activity not yet shown to its executive: the next `state` reports it (the port's
    /// contract: an activity that takes no time is still seen to start).
    pub pending: bool,
    pub activity: Value,
}

/// Every executive timeline's latest report, shared between `gotcha_observe` and the devices.
pub struct Board {
    pub slots: [Reported; MAX_EXECUTIVES],
}

impl Board {
    /// Every timeline `undefined` until the functional layer reports.
    pub fn new() -> Board {
        let undefined = Value::new("undefined", &[]).unwrap_or_default();
        Board { slots: [Reported { last: undefined, pending: false, activity: undefined }; MAX_EXECUTIVES] }
    }
}

impl Default for Board {
    fn default() -> Self {
        Board::new()
    }
}

/// The device behind one executive timeline: commands go to `gotcha_platform_command`, the state is
/// what `gotcha_observe` delivered.
pub struct CDevice {
    pub index: usize,
    pub timeline: &'static str,
    pub board: &'static RefCell<Board>,
}

impl CDevice {
    /// No activity reported as just started any more (after a stop or an initialisation).
    fn forget_pending(&self) {
        if let Ok(mut board) = self.board.try_borrow_mut()
            && let Some(slot) = board.slots.get_mut(self.index)
        {
            slot.pending = false;
        }
    }

    fn send(&self, value: &Value, now: Time) -> u32 {
        let (Ok(timeline), Ok(text)) = (CText::<24>::of(self.timeline), CText::<96>::display(value)) else {
            return GOTCHA_COMMAND_UNKNOWN;
        };
        // SAFETY: both pointers are NUL-terminated buffers on this frame that outlive the call; the
        // integrator's function follows the contract above (no re-entry, no keeping the pointers).
        unsafe { gotcha_platform_command(timeline.as_ptr(), text.as_ptr(), now.0) }
    }
}

impl Device for CDevice {
    fn command(&mut self, value: &Value, now: Time) -> Result<(), DeviceError> {
        match self.send(value, now) {
            GOTCHA_COMMAND_ACCEPTED => {
                let mut board = self.board.try_borrow_mut().map_err(|_| DeviceError::Fault)?;
                let slot = board.slots.get_mut(self.index).ok_or(DeviceError::Fault)?;
                // Until the functional layer says otherwise, the device is doing what it accepted.
                *slot = Reported { last: *value, pending: true, activity: *value };
                Ok(())
            }
            GOTCHA_COMMAND_BUSY => Err(DeviceError::Busy),
            GOTCHA_COMMAND_UNKNOWN => Err(DeviceError::Unknown),
            _ => Err(DeviceError::Fault),
        }
    }

    fn init(&mut self, now: Time) {
        // The platform's layer brings the device to rest and clears its fault (`CINIT`).
        if let Ok(init) = Value::new(gotcha_core::agent::executive::INIT, &[]) {
            let _ = self.send(&init, now);
        }
        self.forget_pending();
    }

    fn stop(&mut self, now: Time) {
        if let Ok(stop) = Value::new(gotcha_core::agent::executive::STOP, &[]) {
            let _ = self.send(&stop, now);
        }
        self.forget_pending();
    }

    fn state(&mut self, _now: Time) -> Value {
        let Ok(mut board) = self.board.try_borrow_mut() else { return Value::default() };
        let Some(slot) = board.slots.get_mut(self.index) else { return Value::default() };
        if core::mem::take(&mut slot.pending) {
            return slot.activity;
        }
        slot.last
    }
}

/// The external functions, evaluated by `gotcha_platform_evaluate`.
pub struct CFunctions;

impl ExternalFunctions for CFunctions {
    fn evaluate(&mut self, name: &str, args: &[&str]) -> Option<Fixed> {
        let name = CText::<48>::of(name).ok()?;
        let mut texts: [CText<24>; MAX_ARITY] = [CText::EMPTY; MAX_ARITY];
        let mut ptrs: [*const c_char; MAX_ARITY] = [core::ptr::null(); MAX_ARITY];
        for ((a, t), p) in args.iter().zip(texts.iter_mut()).zip(ptrs.iter_mut()) {
            *t = CText::of(a).ok()?;
            *p = t.as_ptr();
        }
        let nargs = args.len().min(MAX_ARITY);
        let mut value = 0i64;
        // SAFETY: `name` and the first `nargs` pointers of `ptrs` point to NUL-terminated buffers of
        // this frame (`texts` is not touched again until the call returns); `value` is a local.
        let defined = unsafe { gotcha_platform_evaluate(name.as_ptr(), ptrs.as_ptr(), nargs, &mut value) };
        defined.then_some(Fixed::from_raw(value))
    }
}
