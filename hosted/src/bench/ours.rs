//! Our planner on one problem: parse, plan until the time limit, validate the best plan, build its network.

use super::problems::{Case, Sources};
use super::report::Outcome;
use crate::planning;
use gotcha_core::plan::validate::Validator;
use std::time::{Duration, Instant};

/// Plans one problem with our planner and validates the best plan.
pub(super) fn run(case: &Case, time_limit: Duration, scratch: &mut Validator) -> (Outcome, usize) {
    let mut out = Outcome::default();
    let sources = match Sources::read(case) {
        Ok(s) => s,
        Err(e) => {
            out.note = e;
            return (out, 0);
        }
    };
    let started = Instant::now();
    let (domain, problem) = match sources.parse(case) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("{}: parse error\n{e}", case.id());
            out.note = "parse error".to_string();
            return (out, 0);
        }
    };
    let parse_time = started.elapsed();
    let options = planning::Options { time_limit, first: false, ..planning::Options::default() };
    let run = match planning::run(&domain, &problem, options) {
        Ok(run) => run,
        Err(e) => {
            out.note = e.to_string();
            return (out, 0);
        }
    };
    out.first = run.first_at.map(|t| t + parse_time);
    out.best = run.best_at.map(|t| t + parse_time);
    let Some((plan, planner_metric)) = &run.best else {
        out.note = run.outcome.map_or("no plan within the time limit".to_string(), |o| format!("no plan: {o}"));
        return (out, run.memory);
    };
    if let Some(solution) = &run.solution {
        out.network = network(&run.task, solution);
    }
    match planning::validated(&domain, &problem, plan, scratch) {
        Ok(metric) => {
            out.solved = true;
            out.metric = Some(metric);
            if metric != *planner_metric {
                out.note = format!("planner says metric {planner_metric}, validator {metric}");
                eprintln!("!!! {}: {}", case.id(), out.note);
            }
        }
        Err(why) => {
            out.invalid = true;
            out.note = format!("INVALID plan (planner metric {planner_metric}): {why}");
            eprintln!(
                "\n!!!!!!!! {}: OUR PLAN IS INVALID: {why}\n!!!!!!!! the plan (planner metric {planner_metric}):\n{}",
                case.id(),
                plan.display(&domain, &problem)
            );
        }
    }
    (out, run.memory)
}

/// Builds and closes the flexible plan's network: its time points and the time it took (`None` when the
/// plan does not fit the network).
fn network(
    task: &gotcha_core::task::Task,
    solution: &gotcha_core::plan::search::Solution,
) -> Option<(usize, Duration)> {
    let mut stn: Box<gotcha_core::stn::Stn> = crate::boxed();
    let mut scratch: Box<gotcha_core::flex::FlexScratch> = crate::boxed();
    let started = Instant::now();
    gotcha_core::flex::build(task, solution, solution.makespan, &mut stn, &mut scratch).ok()?;
    Some((stn.points(), started.elapsed()))
}
