//! Traits the platform implements: the functional layer under the executive reactors, and the expert
//! systems the Planning Reactor asks for numbers (external functions, paper section 4.6). The flight
//! build implements them over its drivers (or the C ABI), the hosted simulation over a simulated rover.

use crate::num::Fixed;
use crate::time::Time;
use crate::value::Value;

/// One component of the functional layer behind one timeline (the base, the PTU, the camera, the radio).
pub trait Device {
    /// Starts the activity `value` (`GoingTo(w4-5)`, `PointingTo(h35-45)`, `TakingPicture(f1)`) at `now`.
    /// It MUST return at once: progress is read with [`Device::state`].
    ///
    /// # Errors
    /// The device cannot start it (busy, unknown value, hardware fault); nothing started.
    fn command(&mut self, value: &Value, now: Time) -> Result<(), DeviceError>;
    /// Stops what runs, safely (`CLSTP`).
    fn stop(&mut self, now: Time);
    /// What the device is doing or where it is at `now`: the activity while it runs, then its rest state
    /// (`At(w4-5)`, `Idle`), or `Failed`. Called once per tick; it MUST be monotonic in `now`. After a
    /// command it accepted, the next call MUST report the activity, even one that takes no time (a PTU
    /// already pointing there): that is how the executive sees it start.
    fn state(&mut self, now: Time) -> Value;
}

/// Why a device refused a command.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum DeviceError {
    Busy,
    /// Not a command this device knows.
    Unknown,
    Fault,
}

/// The external function interface: numbers (or truth values) the planner cannot compute itself, such
/// as the path planner's traverse time and energy between two waypoints.
pub trait ExternalFunctions {
    /// The value of function or predicate `name` for `args`; `None` when undefined (for a predicate:
    /// false; a traverse the path planner finds no way for). It MUST be deterministic.
    fn evaluate(&mut self, name: &str, args: &[&str]) -> Option<Fixed>;
}
