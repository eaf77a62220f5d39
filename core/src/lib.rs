//! gotcha-core: the flight part of the gotcha autonomous controller (GOTCHA, Ocón et al.).
//!
//! `no_std`, no allocator: every capacity is a constant of [`limits`], every failure a typed error.
//! Pipeline: [`pddl`] (parse) -> [`ground`] into a [`task::Task`] -> [`plan`] (search, validate) ->
//! [`flex`] (plan -> [`stn`]) -> [`timeline`] tokens -> the [`agent`], whose timelines hold [`value`]s
//! (T-REX tick loop, Planning Reactor, executive reactors over the [`port`] traits).
#![no_std]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing))]

pub mod agent;
pub mod dispatch;
pub mod flex;
pub mod grid;
pub mod ground;
pub mod hash;
pub mod limits;
pub mod num;
pub mod pddl;
pub mod plan;
pub mod port;
pub mod sim;
pub mod stn;
pub mod task;
pub mod tc;
pub mod time;
pub mod timeline;
pub mod value;

/// Types whose all-zero bit pattern is a valid, empty value (what `new()` returns, up to fields that
/// `clear()` resets anyway). Large structures are then placed in zeroed memory (`.bss`, a buffer the C
/// caller provides, a zeroed heap block) instead of being built on a small stack and moved.
///
/// `core/tests/zeroed.rs` checks, for every implementor and under Miri in CI, that the zeroed bytes are a
/// valid value equal to the type's `Default` (which `heapless` does not promise for its containers).
///
/// # Safety
/// Implementors guarantee that every field is an integer, a bool, an array of those, a `repr(u8)` enum
/// whose first variant is the empty state (an `Option`'s `None` may be any byte pattern), or a heapless
/// container (empty at length 0), recursively; no references; and that `Default` is all zero bytes.
pub unsafe trait Zeroable {}
