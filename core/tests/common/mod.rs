//! What several core integration tests share: the seed mission, grounded and planned in the default
//! profile.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use gotcha_core::ground::Grounder;
use gotcha_core::pddl::{Domain, Problem};
use gotcha_core::plan::search::{Planner, Progress, Solution};
use gotcha_core::task::Task;
use gotcha_core::time::Time;

/// A file of the workspace.
pub fn read(rel: &str) -> String {
    std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)).unwrap()
}

/// `x` seconds.
pub fn s(x: i64) -> Time {
    Time(x * 1_000_000)
}

/// The on-board seed mission, grounded.
pub fn seed_task() -> Box<Task> {
    let (dsrc, psrc) = (read("domains/rover/domain.pddl"), read("domains/rover/seed.pddl"));
    let mut d = Box::new(Domain::new());
    d.parse(&dsrc).unwrap();
    let mut p = Box::new(Problem::new());
    p.parse(&psrc, &d).unwrap();
    let mut task = Box::new(Task::new());
    let mut grounder = Box::new(Grounder::new());
    grounder.ground(&d, &p, &mut task).unwrap();
    task
}

/// The on-board seed mission's task and a plan of it: the first plan found when `first`, else the
/// polished best once the search is exhausted.
pub fn seed_plan(first: bool) -> (Box<Task>, Solution) {
    let task = seed_task();
    let mut planner = Box::new(Planner::new());
    planner.start(&task).unwrap();
    loop {
        let done = matches!(planner.step(&task, 16), Progress::Done(_));
        if done || (first && planner.best().is_some()) {
            break;
        }
    }
    if !first {
        planner.polish(&task);
    }
    let solution = planner.best().unwrap().clone();
    (task, solution)
}
