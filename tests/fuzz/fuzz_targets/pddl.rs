//! PDDL from outside: a domain, and a problem for it, parsed; when both parse, grounded, planned with a
//! small budget and every plan found checked by the independent validator, which must accept it.
//!
//! Input: `DOMAIN \0 PROBLEM`. Without a NUL byte the input is read both as a domain and as a problem
//! for the rover domain.
#![no_main]

use gotcha_core::ground::Grounder;
use gotcha_core::pddl::{Domain, Problem};
use gotcha_core::plan::Plan;
use gotcha_core::plan::search::{Planner, Progress};
use gotcha_core::plan::validate::{Validator, validate};
use gotcha_core::task::Task;
use gotcha_fuzz::{boxed, rover_domain};
use libfuzzer_sys::fuzz_target;
use std::cell::RefCell;

/// Work units of search per input: enough for small problems, bounded for speed.
const BUDGET: u32 = 300;
/// Units per `Planner::step`, as the Planning Reactor slices its search.
const SLICE: u32 = 50;

struct Memory {
    grounder: Box<Grounder>,
    task: Box<Task>,
    planner: Box<Planner>,
    validator: Box<Validator>,
}

thread_local! {
    static MEMORY: RefCell<Memory> = RefCell::new(Memory {
        grounder: boxed(),
        task: boxed(),
        planner: boxed(),
        validator: boxed(),
    });
}

fuzz_target!(|data: &[u8]| {
    match data.iter().position(|&b| b == 0) {
        Some(split) => {
            let (domain, problem) =
                (String::from_utf8_lossy(&data[..split]), String::from_utf8_lossy(&data[split + 1..]));
            let mut d = Box::new(Domain::new());
            if d.parse(&domain).is_ok() {
                let mut p = Box::new(Problem::new());
                if p.parse(&problem, &d).is_ok() {
                    plan_and_validate(&d, &p);
                }
            }
        }
        None => {
            let text = String::from_utf8_lossy(data);
            let mut d = Box::new(Domain::new());
            let _ = d.parse(&text);
            let rover = rover_domain();
            let mut p = Box::new(Problem::new());
            if p.parse(&text, rover).is_ok() {
                plan_and_validate(rover, &p);
            }
        }
    }
});

fn plan_and_validate(domain: &Domain<'_>, problem: &Problem<'_>) {
    MEMORY.with(|m| {
        let m = &mut *m.borrow_mut();
        if m.grounder.ground(domain, problem, &mut m.task).is_err() || m.planner.start(&m.task).is_err() {
            return;
        }
        let mut spent = 0;
        while spent < BUDGET {
            spent += SLICE;
            if let Progress::Done(_) = m.planner.step(&m.task, SLICE) {
                break;
            }
        }
        m.planner.polish(&m.task);
        let Some(solution) = m.planner.best() else { return };
        let plan = Plan::from_solution(&m.task, solution);
        let report = match validate(domain, problem, &plan, &mut m.validator) {
            Ok(report) => report,
            Err(e) => panic!(
                "the validator rejects the planner's plan: {}\n{}",
                e.display(domain, problem, &plan),
                plan.display(domain, problem)
            ),
        };
        // Without a :metric the planner minimises the makespan.
        let metric = report.metric.unwrap_or(report.makespan.seconds());
        assert_eq!(
            metric,
            solution.metric,
            "the planner's metric is the validator's\n{}",
            plan.display(domain, problem)
        );
    });
}
