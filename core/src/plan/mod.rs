//! Timed plans: what search produces and the validator checks.
//!
//! A plan is a list of steps, each a domain action with its arguments, a start time and a duration, in
//! IPC format: `0.000: (robotbase_goingto r1 w0-0 w4-5) [90.000]`.

pub mod heuristic;
pub mod schedule;
pub mod search;
pub mod text;
pub mod trail;
pub mod validate;

use crate::limits::{MAX_ARITY, MAX_PLAN_STEPS};
use crate::pddl::ast::ObjectId;
use crate::pddl::{Domain, Problem};
use crate::time::{Duration, Time};
use core::fmt;
use heapless::Vec;

/// One action of a plan.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Step {
    pub start: Time,
    /// Zero for an instantaneous (`:action`) step.
    pub duration: Duration,
    /// The action's index in `domain.actions`.
    pub action: u8,
    pub args: Vec<ObjectId, MAX_ARITY>,
}

impl Step {
    pub fn end(&self) -> Time {
        self.start.plus(self.duration)
    }
}

/// A timed plan, steps in the order they were given (not necessarily sorted by time).
#[derive(Clone, PartialEq, Eq, Default, Debug)]
pub struct Plan {
    pub steps: Vec<Step, MAX_PLAN_STEPS>,
}

impl Plan {
    pub const fn new() -> Self {
        Plan { steps: Vec::new() }
    }

    /// The plan of a search solution, in domain terms.
    pub fn from_solution(task: &crate::task::Task, solution: &search::Solution) -> Plan {
        let mut plan = Plan::new();
        for &(a, placement) in &solution.steps {
            let Some(act) = task.action(a) else { continue };
            let args = act.args.of(&task.args).iter().copied().collect();
            let step = Step { start: placement.start, duration: placement.duration, action: act.schema, args };
            if plan.steps.push(step).is_err() {
                break;
            }
        }
        plan
    }

    /// The end of the last step (0 for an empty plan).
    pub fn makespan(&self) -> Time {
        self.steps.iter().map(Step::end).max().unwrap_or(Time::ZERO)
    }

    /// Prints in IPC format with names from `domain` and `problem`, times with 3 decimals at least and
    /// as many as needed to be exact (a duration is never rounded).
    pub fn display<'a, 's>(&'a self, domain: &'a Domain<'s>, problem: &'a Problem<'s>) -> PlanDisplay<'a, 's> {
        PlanDisplay { plan: self, domain, problem }
    }
}

/// A plan printed in IPC format.
pub struct PlanDisplay<'a, 's> {
    plan: &'a Plan,
    domain: &'a Domain<'s>,
    problem: &'a Problem<'s>,
}

/// Seconds with at least 3 decimals, exactly: `90.000`, `2.727273`.
pub struct Seconds(pub i64);

impl fmt::Display for Seconds {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let per = crate::time::UNITS_PER_SECOND;
        let sign = if self.0 < 0 { "-" } else { "" };
        let abs = self.0.unsigned_abs();
        let (int, frac) = (abs / per.unsigned_abs(), abs % per.unsigned_abs());
        let mut text = [b'0'; 6];
        let mut rest = frac;
        for d in text.iter_mut().rev() {
            *d = b'0' + (rest % 10) as u8;
            rest /= 10;
        }
        let mut len = 6;
        while len > 3 && text.get(len - 1) == Some(&b'0') {
            len -= 1;
        }
        let digits = core::str::from_utf8(text.get(..len).unwrap_or_default()).unwrap_or("000");
        write!(f, "{sign}{int}.{digits}")
    }
}

impl fmt::Display for PlanDisplay<'_, '_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for step in &self.plan.steps {
            let name = self.domain.actions.name(usize::from(step.action)).unwrap_or("?");
            write!(f, "{}: ({name}", Seconds(step.start.0))?;
            for &o in &step.args {
                write!(f, " {}", self.problem.object_name(self.domain, o))?;
            }
            writeln!(f, ") [{}]", Seconds(step.duration.0))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::format;

    #[test]
    fn seconds_print_exactly_with_three_decimals_at_least() {
        assert_eq!(format!("{}", Seconds(90_000_000)), "90.000");
        assert_eq!(format!("{}", Seconds(2_727_273)), "2.727273");
        assert_eq!(format!("{}", Seconds(38_740)), "0.03874");
        assert_eq!(format!("{}", Seconds(1_000)), "0.001");
        assert_eq!(format!("{}", Seconds(-1_500_000)), "-1.500");
    }
}
