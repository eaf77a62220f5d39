//! `gotcha plan`: ground, search in slices until the time limit (or the first plan), keep the best.

use crate::boxed;
use gotcha_core::ground::{GroundError, Grounder};
use gotcha_core::num::Fixed;
use gotcha_core::pddl::{Domain, Problem};
use gotcha_core::plan::Plan;
use gotcha_core::plan::search::{Outcome, Planner, Progress, Solution};
use gotcha_core::plan::validate::{Validator, validate};
use gotcha_core::task::Task;
use std::time::{Duration, Instant};

/// How long and how hard to plan.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    pub time_limit: Duration,
    /// Stop at the first plan instead of improving it.
    pub first: bool,
    /// Nodes expanded per `step` (the agent's per-tick slice; here only the granularity of the clock).
    pub slice: u32,
    /// Print search progress to stderr.
    pub trace: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options { time_limit: Duration::from_secs(10), first: false, slice: 16, trace: false }
    }
}

/// What a planning run produced.
#[derive(Debug)]
pub struct Run {
    /// The best plan and its metric.
    pub best: Option<(Plan, Fixed)>,
    /// When the first plan and the best plan were found (from the start, grounding included).
    pub first_at: Option<Duration>,
    pub best_at: Option<Duration>,
    /// How the search ended; `None` if the time limit stopped it.
    pub outcome: Option<Outcome>,
    pub ground_time: Duration,
    pub expanded: u32,
    pub generated: u32,
    /// Bytes of the planner's and task's working memory (fixed by the capacity profile).
    pub memory: usize,
    /// The grounded task and the best solution in its terms (for the flexible plan).
    pub task: Box<Task>,
    pub solution: Option<Solution>,
}

/// Plans `problem` of `domain`.
///
/// # Errors
/// The grounding error.
pub fn run(domain: &Domain<'_>, problem: &Problem<'_>, options: Options) -> Result<Run, GroundError> {
    let started = Instant::now();
    let mut task: Box<Task> = boxed();
    boxed::<Grounder>().ground(domain, problem, &mut task)?;
    let ground_time = started.elapsed();
    let mut planner: Box<Planner> = boxed();
    let mut run = Run {
        best: None,
        first_at: None,
        best_at: None,
        outcome: None,
        ground_time,
        expanded: 0,
        generated: 0,
        memory: size_of::<Planner>() + size_of::<Task>(),
        task: boxed(),
        solution: None,
    };
    let mut best_metric: Option<Fixed> = None;
    let mut track = |planner: &Planner, run: &mut Run| {
        if let Some(sol) = planner.best()
            && best_metric.is_none_or(|m| sol.metric < m)
        {
            best_metric = Some(sol.metric);
            let now = started.elapsed();
            run.first_at.get_or_insert(now);
            run.best_at = Some(now);
            run.best = Some((Plan::from_solution(&task, sol), sol.metric));
        }
    };
    match planner.start(&task) {
        Ok(()) => {}
        Err(limit) => run.outcome = Some(Outcome::LimitReached(limit)),
    }
    track(&planner, &mut run);
    while run.outcome.is_none() && started.elapsed() < options.time_limit && !(options.first && run.best.is_some()) {
        if options.trace && planner.expanded % 1024 < options.slice {
            eprintln!("trace {:?} expanded {} best h {}", started.elapsed(), planner.expanded, planner.best_estimate());
        }
        if let Progress::Done(outcome) = planner.step(&task, options.slice) {
            run.outcome = Some(outcome);
        }
        track(&planner, &mut run);
    }
    planner.polish(&task);
    if let Some(sol) = planner.best() {
        run.best = Some((Plan::from_solution(&task, sol), sol.metric));
        run.solution = Some(sol.clone());
    }
    run.expanded = planner.expanded;
    run.generated = planner.generated;
    run.task = task;
    Ok(run)
}

/// The independent validator's verdict on `plan` (`gotcha plan` and `gotcha bench` check every plan with it):
/// its metric, the makespan when the problem has no `:metric`, or why the plan is invalid.
///
/// # Errors
/// The validator's reason, naming the step and the condition.
pub fn validated(
    domain: &Domain<'_>,
    problem: &Problem<'_>,
    plan: &Plan,
    scratch: &mut Validator,
) -> Result<Fixed, String> {
    match validate(domain, problem, plan, scratch) {
        Ok(report) => Ok(report.metric.unwrap_or(report.makespan.seconds())),
        Err(e) => Err(e.display(domain, problem, plan).to_string()),
    }
}

/// The flexible timeline plan of a run's best solution, one line per token, sorted by timeline then
/// earliest start: `Camera.TakingPicture(f2) start [70.000, 70.000] end [72.000, 72.000] duration [2.000, 2.000]`.
/// The network's horizon is the plan's makespan; durations are the planned ones.
///
/// # Errors
/// The mapping's error (with its line), or why the network could not be built.
pub fn timelines(domain: &Domain<'_>, problem: &Problem<'_>, run: &Run, mapping: &str) -> Result<String, String> {
    use gotcha_core::flex::{self, FlexScratch};
    use gotcha_core::plan::Seconds;
    use gotcha_core::stn::Stn;
    use gotcha_core::timeline::{self, Mapping, Tokens};
    use std::fmt::Write;
    let mapping = Mapping::parse(mapping).map_err(|e| e.to_string())?;
    mapping.check(domain).map_err(|e| e.to_string())?;
    let (Some(solution), Some((plan, _))) = (&run.solution, &run.best) else { return Ok(String::new()) };
    let mut stn: Box<Stn> = boxed();
    let flexible = flex::build(&run.task, solution, solution.makespan, &mut stn, &mut boxed::<FlexScratch>())
        .map_err(|e| e.to_string())?;
    let mut tokens: Box<Tokens> = Box::default();
    timeline::tokens(&mapping, domain, plan, &flexible, &stn, &mut tokens).map_err(|e| e.to_string())?;
    let mut out = String::new();
    for t in tokens.iter() {
        let Some(entry) = mapping.entries.get(usize::from(t.entry)) else { continue };
        let args: Vec<&str> = t.args.iter().map(|&o| problem.object_name(domain, o)).collect();
        let w = &t.window;
        let _ = writeln!(
            out,
            "{}.{}({}) start [{}, {}] end [{}, {}] duration [{}, {}]",
            entry.timeline,
            entry.state,
            args.join(", "),
            Seconds(w.start.0.0),
            Seconds(w.start.1.0),
            Seconds(w.end.0.0),
            Seconds(w.end.1.0),
            Seconds(w.duration.0.0),
            Seconds(w.duration.1.0),
        );
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    const DOMAIN: &str = "(define (domain lamp) (:requirements :durative-actions)
  (:predicates (plugged) (lit))
  (:durative-action switch-on :parameters () :duration (= ?duration 2)
    :condition (at start (plugged)) :effect (at end (lit))))";
    const PROBLEM: &str = "(define (problem p) (:domain lamp) (:init (plugged)) (:goal (lit)))";

    #[test]
    fn the_validator_accepts_the_plan_found_and_refuses_a_broken_one() {
        let (mut domain, mut problem) = (Box::new(Domain::new()), Box::new(Problem::new()));
        domain.parse(DOMAIN).unwrap();
        problem.parse(PROBLEM, &domain).unwrap();
        let mut scratch: Box<Validator> = boxed();
        let run = run(&domain, &problem, Options { first: true, ..Options::default() }).unwrap();
        let (plan, _) = run.best.as_ref().unwrap();
        assert_eq!(plan.display(&domain, &problem).to_string(), "0.000: (switch-on) [2.000]\n");
        assert_eq!(validated(&domain, &problem, plan, &mut scratch), Ok(Fixed::parse("2").unwrap()));
        // Too short: the goal is not reached when the plan ends.
        let empty = Plan::parse("", &domain, &problem).unwrap();
        let why = validated(&domain, &problem, &empty, &mut scratch).unwrap_err();
        assert!(why.contains("lit"), "{why}");
        // Without (plugged) at the start of the step, its condition fails.
        let text = PROBLEM.replace("(:init (plugged))", "(:init)");
        let mut unplugged = Box::new(Problem::new());
        unplugged.parse(&text, &domain).unwrap();
        let why = validated(&domain, &unplugged, plan, &mut scratch).unwrap_err();
        assert!(why.contains("plugged"), "{why}");
    }
}
