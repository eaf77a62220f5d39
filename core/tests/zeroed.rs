//! Every `Zeroable` type's all-zero bytes are the value `Default` builds. The controller places its large
//! structures in zeroed memory (`.bss`, the C caller's buffer, a zeroed heap block) instead of building
//! them on a small stack, which relies on this for the `heapless` containers inside them, something
//! `heapless` does not promise. CI runs this test under Miri too (tests/run), which checks that the
//! zeroed bytes are a valid value of the type, byte for byte, and not only that they print the same.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use core::fmt::Debug;
use gotcha_core::Zeroable;
use gotcha_core::agent::planning::PlanningMemory;
use gotcha_core::agent::world::World;
use gotcha_core::flex::FlexScratch;
use gotcha_core::ground::Grounder;
use gotcha_core::plan::heuristic::Heuristic;
use gotcha_core::plan::search::Planner;
use gotcha_core::plan::validate::Validator;
use gotcha_core::stn::Stn;
use gotcha_core::task::Task;

/// A `T` in zeroed heap memory, as the controller makes them.
fn zeroed<T: Zeroable>() -> Box<T> {
    // SAFETY: what this test checks.
    unsafe { Box::<T>::new_zeroed().assume_init() }
}

/// The zeroed `T` and `T::default()` are the same value, field by field (their `Debug` shows every
/// field, and every element of a container).
fn zeroed_is_default<T: Zeroable + Default + Debug>() -> Option<String> {
    let (zeroed, built) = (format!("{:?}", zeroed::<T>()), format!("{:?}", Box::<T>::default()));
    let at = zeroed.bytes().zip(built.bytes()).position(|(a, b)| a != b).or((zeroed != built).then_some(0))?;
    let around = |s: &str| s.get(at.saturating_sub(120)..(at + 80).min(s.len())).unwrap_or_default().to_string();
    Some(format!("{}:\n  zeroed  ...{}\n  default ...{}", core::any::type_name::<T>(), around(&zeroed), around(&built)))
}

#[test]
fn every_zeroable_type_zeroed_is_its_default() {
    let differ: Vec<String> = [
        zeroed_is_default::<Grounder>(),
        zeroed_is_default::<World>(),
        zeroed_is_default::<PlanningMemory>(),
        zeroed_is_default::<Heuristic>(),
        zeroed_is_default::<Planner>(),
        zeroed_is_default::<Validator>(),
        zeroed_is_default::<FlexScratch>(),
        zeroed_is_default::<Stn>(),
        zeroed_is_default::<Task>(),
    ]
    .into_iter()
    .flatten()
    .collect();
    assert!(differ.is_empty(), "zeroed memory is not the default value:\n{}", differ.join("\n"));
}
