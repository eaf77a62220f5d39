//! The default (flight) profile holds what limits.rs promises (the on-board problems up to five goals at
//! once, IPC-2002 rovers-time 1 to 7 and rovers-time-simple 1 to 12), and says which limit a bigger file hits.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use gotcha_core::ground::{GroundError, Grounder};
use gotcha_core::limits::Limit;
use gotcha_core::pddl::{Domain, ErrorKind, PddlError, Problem};
use gotcha_core::task::Task;

fn root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[derive(Debug)]
#[allow(dead_code)] // read through Debug in failure messages
enum Failure {
    Parse(PddlError),
    Ground(GroundError),
}

/// Parses and grounds in the default profile.
fn parse(domain: &str, problem: &str) -> Result<(), Failure> {
    let dsrc = std::fs::read_to_string(root().join(domain)).unwrap();
    let psrc = std::fs::read_to_string(root().join(problem)).unwrap();
    let mut d = Box::new(Domain::new());
    d.parse(&dsrc).unwrap();
    let mut p = Box::new(Problem::new());
    p.parse(&psrc, &d).map_err(Failure::Parse)?;
    let mut task = Box::new(Task::new());
    let mut grounder = Box::new(Grounder::new());
    grounder.ground(&d, &p, &mut task).map_err(Failure::Ground)
}

#[test]
fn default_profile_fits_the_on_board_problems_and_small_rovers() {
    for (suite, last) in [("rovers-time", 7), ("rovers-time-simple", 12)] {
        for i in 1..=last {
            let dir = format!("tests/bench/ipc2002/{suite}");
            parse(&format!("{dir}/domain.pddl"), &format!("{dir}/instances/instance-{i}.pddl"))
                .unwrap_or_else(|e| panic!("{suite} {i}: {e:?}"));
        }
    }
    for p in [
        "domains/rover/seed.pddl",
        "domains/rover/online-g4.pddl",
        "tests/bench/gotcha/p01-g5.pddl",
        "tests/bench/gotcha/p01-g5-hard.pddl",
    ] {
        parse("domains/rover/domain.pddl", p).unwrap_or_else(|e| panic!("{p}: {e:?}"));
    }
}

/// What no longer fits the flight profile since it was sized for the 256 KiB images (limits.rs): IPC
/// rovers-time 8 to 12 (ground actions) and both rovers suites from 13 (initial facts), the full
/// 49-waypoint seed grid. Each says its limit.
#[test]
fn bigger_problems_need_the_large_profile_and_say_which_limit() {
    for (suite, first) in [("rovers-time", 8), ("rovers-time-simple", 13)] {
        for i in first..=20 {
            let dir = format!("tests/bench/ipc2002/{suite}");
            let err = parse(&format!("{dir}/domain.pddl"), &format!("{dir}/instances/instance-{i}.pddl")).unwrap_err();
            let limit = match err {
                Failure::Ground(GroundError::LimitReached(limit)) => limit,
                Failure::Parse(PddlError { kind: ErrorKind::Capacity(limit), .. }) => limit,
                _ => panic!("{suite} {i}: {err:?}"),
            };
            let expected = if i < 13 { Limit::GroundActions } else { Limit::InitFacts };
            assert_eq!(limit, expected, "{suite} {i}");
        }
    }
}

#[test]
fn the_full_seed_grid_needs_the_large_profile_and_says_which_limit() {
    let Failure::Parse(err) = parse("domains/rover/domain.pddl", "tests/bench/gotcha/p00-seed.pddl").unwrap_err()
    else {
        panic!("expected a parse error")
    };
    assert_eq!(err.kind, ErrorKind::Capacity(Limit::InitValues));
    assert_eq!(
        err.to_string(),
        "capacity exceeded: MAX_INIT_VALUES = 128 (flight profile; the ground profile of gotcha-core-ground, which the hosted tools use, holds 8192)"
    );
}

/// The largest on-board problem the profile is sized for, four goals at once, plans within its search
/// pools (the search may end on a full pool: the best plan so far stands), the plan is valid, and its
/// flexible plan fits the network.
#[test]
fn four_goals_at_once_plan_in_the_default_profile() {
    use gotcha_core::flex::{self, FlexScratch};
    use gotcha_core::plan::search::{Planner, Progress};
    use gotcha_core::plan::validate::{Validator, validate};
    use gotcha_core::stn::Stn;
    let dsrc = std::fs::read_to_string(root().join("domains/rover/domain.pddl")).unwrap();
    let psrc = std::fs::read_to_string(root().join("domains/rover/online-g4.pddl")).unwrap();
    let mut d = Box::new(Domain::new());
    d.parse(&dsrc).unwrap();
    let mut p = Box::new(Problem::new());
    p.parse(&psrc, &d).unwrap();
    let mut task = Box::new(Task::new());
    Grounder::new().ground(&d, &p, &mut task).unwrap();
    assert_eq!((task.facts.len(), task.actions.len()), (26, 48), "goal relevance: no picture no goal names");
    let mut planner = Box::new(Planner::new());
    planner.start(&task).unwrap();
    while !matches!(planner.step(&task, 64), Progress::Done(_)) {}
    planner.polish(&task);
    let best = planner.best().unwrap();
    // Every goal, the soft ones too: no preference is violated.
    assert_eq!(best.steps.len(), 16);
    let plan = gotcha_core::plan::Plan::from_solution(&task, best);
    let report = validate(&d, &p, &plan, &mut Box::new(Validator::new())).unwrap();
    assert_eq!(report.metric, Some(best.metric));
    assert!(report.violated.is_empty());
    let (mut stn, mut scratch) = (Box::new(Stn::new()), Box::new(FlexScratch::new()));
    flex::build(&task, best, best.makespan, &mut stn, &mut scratch).unwrap();
}

#[test]
fn the_on_board_seed_mission_plans_in_the_default_profile() {
    use gotcha_core::plan::search::{Outcome, Planner, Progress};
    use gotcha_core::plan::validate::{Validator, validate};
    let dsrc = std::fs::read_to_string(root().join("domains/rover/domain.pddl")).unwrap();
    let psrc = std::fs::read_to_string(root().join("domains/rover/seed.pddl")).unwrap();
    let mut d = Box::new(Domain::new());
    d.parse(&dsrc).unwrap();
    let mut p = Box::new(Problem::new());
    p.parse(&psrc, &d).unwrap();
    let mut task = Box::new(Task::new());
    let mut grounder = Box::new(Grounder::new());
    grounder.ground(&d, &p, &mut task).unwrap();
    let mut planner = Box::new(Planner::new());
    planner.start(&task).unwrap();
    // Small slices, as the agent gives it between ticks.
    let mut slices = 0;
    let outcome = loop {
        slices += 1;
        if let Progress::Done(outcome) = planner.step(&task, 4) {
            break outcome;
        }
    };
    assert_eq!(outcome, Outcome::Exhausted);
    assert!(slices > 1, "the search is sliced");
    let best = planner.best().unwrap();
    assert_eq!(best.metric.to_string(), "119.001");
    let plan = gotcha_core::plan::Plan::from_solution(&task, best);
    let report = validate(&d, &p, &plan, &mut Box::new(Validator::new())).unwrap();
    assert_eq!(report.metric, Some(best.metric));
}
