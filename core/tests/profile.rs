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
    Box::new(Grounder::new()).ground(&d, &p, &mut task).map_err(Failure::Ground)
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
