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
    /// Back to its rest state with its failed state cleared (`CINIT`, the paper's "initialise robot"):
    /// what runs is stopped, and the next [`Device::state`] reports the rest state, not `Failed`. The
    /// default stops it, for a device whose failure a stop clears.
    fn init(&mut self, now: Time) {
        self.stop(now);
    }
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
    /// A cheap optimistic estimate of [`Self::evaluate`] (sufficient planning, paper section 4.6: a
    /// straight-line traverse for the path planner), for the functions the domain's model declares
    /// estimated. Optimistic means no plan it allows is cheaper than the truth: a function's estimate is at
    /// most its exact value (a time, an energy), a predicate's is true wherever the exact one may be, and
    /// `None` only where the exact value is surely `None`. A plan step that used one is refined with
    /// [`Self::evaluate`] before it runs. The default is the exact value.
    fn estimate(&mut self, name: &str, args: &[&str]) -> Option<Fixed> {
        self.evaluate(name, args)
    }
}

/// Non-volatile memory for the checkpoint (`agent::checkpoint`): two slots of the same size that keep
/// their bytes across a processor reset (MRAM, EEPROM, a flash sector pair, a file on the host). Slot
/// size [`MAX_CHECKPOINT`](crate::limits::MAX_CHECKPOINT) holds the largest checkpoint of the profile.
pub trait Nvm {
    /// The bytes of slot `slot` (0 or 1) as they are now; empty for another slot.
    fn slot(&self, slot: usize) -> &[u8];
    /// Writes `bytes` at `offset` in slot `slot`. Once it returns they survive a reset; a reset during
    /// the call may leave any of them written or not.
    ///
    /// # Errors
    /// The memory failed, or the bytes do not fit the slot: the slot's content is then unknown.
    fn write(&mut self, slot: usize, offset: usize, bytes: &[u8]) -> Result<(), NvmError>;
}

/// Why the non-volatile memory refused a write.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum NvmError {
    /// Past the end of the slot.
    OutOfRange,
    Fault,
}

/// [`Nvm`] over memory the caller keeps across resets (a buffer in a non-volatile or uninitialised
/// RAM region, the C ABI's caller-owned NVM buffer, a test's array): its two halves are the slots.
pub struct NvmMemory<'a> {
    bytes: &'a mut [u8],
}

impl<'a> NvmMemory<'a> {
    /// Slots of `bytes.len() / 2` bytes each.
    pub fn new(bytes: &'a mut [u8]) -> Self {
        NvmMemory { bytes }
    }

    fn range(&self, slot: usize) -> core::ops::Range<usize> {
        let half = self.bytes.len() / 2;
        match slot {
            0 => 0..half,
            1 => half..half.saturating_mul(2),
            _ => 0..0,
        }
    }
}

impl Nvm for NvmMemory<'_> {
    fn slot(&self, slot: usize) -> &[u8] {
        self.bytes.get(self.range(slot)).unwrap_or_default()
    }

    fn write(&mut self, slot: usize, offset: usize, bytes: &[u8]) -> Result<(), NvmError> {
        let range = self.range(slot);
        let start = range.start.checked_add(offset).ok_or(NvmError::OutOfRange)?;
        let end = start.checked_add(bytes.len()).filter(|&e| e <= range.end).ok_or(NvmError::OutOfRange)?;
        self.bytes.get_mut(start..end).ok_or(NvmError::OutOfRange)?.copy_from_slice(bytes);
        Ok(())
    }
}
