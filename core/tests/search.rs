//! The search's horizon: no plan it keeps ends later, and within a horizon that allows it the best plan
//! is the unbounded search's.
#![allow(clippy::unwrap_used, clippy::indexing_slicing)]

mod common;

use common::{s, seed_task};
use gotcha_core::plan::search::{Planner, Progress, Solution};
use gotcha_core::time::Time;

/// The seed mission's best plan when the search, exhausted, keeps none ending after `horizon`.
fn best_within(horizon: Option<Time>) -> Option<Solution> {
    let task = seed_task();
    let mut planner = Box::new(Planner::new());
    planner.start_within(&task, horizon).unwrap();
    while !matches!(planner.step(&task, 64), Progress::Done(_)) {}
    planner.polish(&task);
    planner.best().cloned()
}

#[test]
fn no_plan_ends_after_the_horizon_and_a_horizon_that_allows_the_best_keeps_it() {
    let unbounded = best_within(None).unwrap();
    let at_makespan = best_within(Some(unbounded.makespan)).unwrap();
    assert_eq!((at_makespan.metric, at_makespan.makespan), (unbounded.metric, unbounded.makespan));
    // A second shorter: the soft goal (G2, w5-2) is left out and paid for, G1 still reached.
    let shorter = Time(unbounded.makespan.0 - s(1).0);
    let within = best_within(Some(shorter)).unwrap();
    assert!(within.makespan <= shorter, "{:?} > {shorter:?}", within.makespan);
    assert!(within.metric > unbounded.metric);
    // Too short for the hard goal's 90 s drive: no plan at all.
    assert!(best_within(Some(s(60))).is_none());
}
