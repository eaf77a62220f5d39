//! The default (flight) profile holds what limits.rs promises, and says which limit a bigger file hits.
#![cfg(not(feature = "large"))]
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
fn default_profile_fits_the_rover_missions_and_rovers_up_to_10() {
    for suite in ["rovers-time", "rovers-time-simple"] {
        for i in 1..=10 {
            let dir = format!("tests/bench/ipc2002/{suite}");
            parse(&format!("{dir}/domain.pddl"), &format!("{dir}/instances/instance-{i}.pddl"))
                .unwrap_or_else(|e| panic!("{suite} {i}: {e:?}"));
        }
    }
    for p in ["tests/bench/gotcha/p01-g5.pddl", "tests/bench/gotcha/p01-g5-hard.pddl", "domains/rover/seed.pddl"] {
        parse("domains/rover/domain.pddl", p).unwrap_or_else(|e| panic!("{p}: {e:?}"));
    }
}

#[test]
fn the_full_seed_grid_needs_the_large_profile_and_says_which_limit() {
    let Failure::Parse(err) = parse("domains/rover/domain.pddl", "tests/bench/gotcha/p00-seed.pddl").unwrap_err()
    else {
        panic!("expected a parse error")
    };
    assert_eq!(err.kind, ErrorKind::Capacity(Limit::InitValues));
    assert_eq!(err.to_string(), "capacity exceeded: MAX_INIT_VALUES = 768");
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
