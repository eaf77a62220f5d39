//! The flexible plan in the default (flight) profile: the seed mission's windows, and a plan too big for
//! the network named by its limit.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

mod common;
use common::s;
use gotcha_core::flex::{self, FlexError, FlexScratch};
use gotcha_core::limits::{Limit, MAX_TIME_POINTS};
use gotcha_core::plan::search::Solution;
use gotcha_core::stn::Stn;
use gotcha_core::time::{Duration, Time};

#[test]
fn the_seed_plan_has_a_movable_pointing_and_too_many_steps_name_the_limit() {
    let (task, solution) = common::seed_plan(true);
    let mut stn = Box::new(Stn::new());
    let mut scratch = Box::new(FlexScratch::new());
    let plan = flex::build(&task, &solution, solution.makespan, &mut stn, &mut scratch).unwrap();
    assert_eq!(stn.points(), 1 + 2 * solution.steps.len());
    assert!(stn.is_closed());
    // The pointing (4 s) may start anywhere before the picture at 90 s; the drive (90 s) may not move.
    let pointing = (0..plan.steps.len()).find(|&i| solution.steps[i].1.duration == Duration(4_000_000)).unwrap();
    let w = plan.window(&stn, pointing).unwrap();
    assert_eq!((w.start, w.end), ((s(0), s(86)), (s(4), s(90))));
    let drive = (0..plan.steps.len()).find(|&i| solution.steps[i].1.duration == Duration(90_000_000)).unwrap();
    assert_eq!(plan.window(&stn, drive).unwrap().start, (s(0), s(0)));
    assert_eq!(plan.window(&stn, 99), Err(FlexError::UnknownStep));
    // A horizon before the makespan is inconsistent.
    let early = Time(solution.makespan.0 - 1);
    assert!(matches!(flex::build(&task, &solution, early, &mut stn, &mut scratch), Err(FlexError::Stn(_))));

    // More durative steps than the network has points.
    let mut big = Solution::default();
    let step = solution.steps[drive];
    for _ in 0..MAX_TIME_POINTS / 2 {
        big.steps.push(step).unwrap();
    }
    let err = flex::build(&task, &big, s(10_000), &mut stn, &mut scratch).unwrap_err();
    assert_eq!(err, FlexError::LimitReached(Limit::TimePoints));
    assert_eq!(
        err.to_string(),
        "capacity exceeded: MAX_TIME_POINTS = 40 (flight profile; the ground profile of gotcha-core-ground, which the hosted tools use, holds 512)"
    );
}
