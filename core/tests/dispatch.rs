//! Dispatching the seed mission's flexible plan: what is due, what an observation moves, and what a
//! violated or missed bound looks like (the Planning Reactor's cues to re-plan).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

mod common;
use common::s;
use gotcha_core::dispatch::{DispatchError, Dispatcher, Happening, Status};
use gotcha_core::flex::{self, FlexScratch};
use gotcha_core::stn::Stn;
use gotcha_core::time::{Duration, Time};

#[test]
fn observations_tighten_the_plan_and_late_ones_are_refused() {
    let (task, solution) = common::seed_plan(false);
    assert_eq!(solution.metric.to_string(), "119.001");
    let mut stn = Box::new(Stn::new());
    let plan = flex::build(&task, &solution, solution.makespan, &mut stn, &mut Box::new(FlexScratch::new())).unwrap();
    let mut dispatcher = Dispatcher::new(&plan);
    let with = |d: Duration| (0..plan.steps.len()).filter(|&i| solution.steps[i].1.duration == d).collect::<Vec<_>>();
    let drive = with(Duration(70_000_000))[0]; // w0-0 -> w5-2, fixed at 0
    // The PTU's first move, at 0 beside the drive (h0-0 -> h55-45 in the plan found today).
    let first_pointing = (0..plan.steps.len()).find(|&i| i != drive && solution.steps[i].1.start == s(0)).unwrap();
    let pointing = solution.steps[first_pointing].1.duration;

    // At 0 both the drive and the first pointing are due, nothing else.
    let due: Vec<u16> = dispatcher.due(&plan, &stn, s(0)).unwrap().to_vec();
    assert!(due.contains(&(drive as u16)) && due.contains(&(first_pointing as u16)), "{due:?}");
    assert!(due.iter().all(|&i| plan.window(&stn, usize::from(i)).unwrap().start.0 == s(0)));

    // The pointing must end before the picture at w5-2 (70 s): starting after its latest start is
    // refused and changes nothing; starting 10 s late is inside its window and fixes its end.
    let latest = plan.window(&stn, first_pointing).unwrap().start.1;
    assert_eq!(latest, Time(s(70).0 - pointing.0));
    let too_late = dispatcher.observe_start(&plan, &mut stn, first_pointing, Time(latest.0 + 1_000_000));
    assert!(matches!(too_late, Err(DispatchError::Violated { happening: Happening::Start, .. })), "{too_late:?}");
    assert_eq!(dispatcher.status(first_pointing), Some(Status::Pending));
    dispatcher.observe_start(&plan, &mut stn, first_pointing, s(10)).unwrap();
    let end = Time(s(10).0 + pointing.0);
    assert_eq!(plan.window(&stn, first_pointing).unwrap().end, (end, end));
    assert_eq!(dispatcher.status(first_pointing), Some(Status::Started(s(10))));

    // The drive starts on time; arriving 5 s late is outside its end window: refused, nothing changed.
    dispatcher.observe_start(&plan, &mut stn, drive, s(0)).unwrap();
    let before = plan.window(&stn, drive).unwrap();
    let late = dispatcher.observe_end(&plan, &mut stn, drive, s(75));
    assert_eq!(late, Err(DispatchError::Violated { step: drive, happening: Happening::End, window: (s(70), s(70)) }));
    assert_eq!(plan.window(&stn, drive).unwrap(), before);
    assert_eq!(dispatcher.status(drive), Some(Status::Started(s(0))));

    // At 71 s with no arrival observed, the drive's end bound is missed.
    let missed = dispatcher.missed(&plan, &stn, s(71)).unwrap();
    assert!(missed.contains(&(drive as u16, Happening::End)), "{missed:?}");
    // Observing a start twice is out of order.
    assert_eq!(dispatcher.observe_start(&plan, &mut stn, drive, s(0)), Err(DispatchError::OutOfOrder { step: drive }));
}
