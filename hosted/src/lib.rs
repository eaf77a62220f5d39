//! gotcha on Linux: what the `gotcha` command does, as a library the tests drive directly.

pub mod bench;
pub mod campaign;
pub mod check;
pub mod cli;
pub mod diagnostic;
pub mod gantt;
pub mod keys;
pub mod mission;
pub mod planning;
pub mod ros2;
pub mod scenario;
pub mod uplink;

use gotcha_core::Zeroable;

/// A core structure on the heap, empty, without building it on the stack first: the ground profile's
/// pools are megabytes, more than a test thread's stack.
pub fn boxed<T: Zeroable>() -> Box<T> {
    // SAFETY: `Zeroable` guarantees that all-zero memory is a valid, empty `T`.
    unsafe { Box::<T>::new_zeroed().assume_init() }
}
