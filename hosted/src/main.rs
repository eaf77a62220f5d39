//! `gotcha`: the controller's ground and lab tool.

use gotcha_core::ground::Grounder;
use gotcha_core::pddl::{Domain, PddlError, Problem};
use gotcha_core::task::Task;
use gotcha_hosted::{check, diagnostic, planning};
use std::process::ExitCode;
use std::time::Instant;

const USAGE: &str = "usage:
  gotcha check DOMAIN [PROBLEM]   parse PDDL and print a summary, or the error with its file:line:col
  gotcha plan DOMAIN PROBLEM [--time-limit S] [--first] [--trace] [--timelines MAPFILE]
                                  plan (improving the metric until S seconds, default 10, or stop at the
                                  first plan) and print it in IPC format with its metric; with a mapping
                                  (e.g. domains/rover/timelines.txt), also the flexible timeline plan
  gotcha validate DOMAIN PROBLEM PLAN
                                  check a plan in IPC format as VAL does (-t 0.001) and print its
                                  makespan, metric and violated preferences, or why it is invalid
  gotcha run                      run the seed mission (the paper's 7x7 grid, G1 hard, G2 soft) on the
                                  simulated rover, printing the transaction log as it goes
  gotcha bench [--time-limit S] [--bench DIR] [--only SUBSTRING] [--no-peers]
                                  plan and validate every problem under DIR (default tests/bench) with S
                                  seconds each (default 1), run Kairos too if installed, and print the
                                  table and summary against PEERS.md";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    match args.as_slice() {
        ["check", domain] => run_check(domain, None),
        ["check", domain, problem] => run_check(domain, Some(problem)),
        ["plan", domain, problem, rest @ ..] => match plan_options(rest) {
            Some((options, timelines)) => run_plan(domain, problem, options, timelines),
            None => {
                eprintln!("{USAGE}");
                ExitCode::from(2)
            }
        },
        ["validate", domain, problem, plan] => run_validate(domain, problem, plan),
        ["bench", rest @ ..] => gotcha_hosted::bench::main(rest),
        ["run"] => run_mission(),
        ["help" | "--help" | "-h"] => {
            println!("{USAGE}");
            ExitCode::SUCCESS
        }
        _ => {
            eprintln!("{USAGE}");
            ExitCode::from(2)
        }
    }
}

fn read(path: &str) -> Result<String, ExitCode> {
    std::fs::read_to_string(path).map_err(|e| {
        eprintln!("{path}: {e}");
        ExitCode::FAILURE
    })
}

fn report(path: &str, src: &str, err: &PddlError) -> ExitCode {
    eprintln!("{}", diagnostic::render(path, src, err));
    ExitCode::FAILURE
}

fn run_check(domain_path: &str, problem_path: Option<&str>) -> ExitCode {
    let domain_src = match read(domain_path) {
        Ok(s) => s,
        Err(code) => return code,
    };
    let problem_src = match problem_path.map(read).transpose() {
        Ok(s) => s,
        Err(code) => return code,
    };
    let mut domain = Box::new(Domain::new());
    let mut problem = Box::new(Problem::new());
    let started = Instant::now();
    if let Err(e) = domain.parse(&domain_src) {
        return report(domain_path, &domain_src, &e);
    }
    if let (Some(path), Some(src)) = (problem_path, problem_src.as_deref())
        && let Err(e) = problem.parse(src, &domain)
    {
        return report(path, src, &e);
    }
    let elapsed = started.elapsed();
    print!("{}", check::summary(&domain, problem_path.map(|_| &*problem)));
    println!("parsed in {:.3} ms", elapsed.as_secs_f64() * 1e3);
    if problem_path.is_some() {
        let mut task: Box<Task> = gotcha_hosted::boxed();
        let started = Instant::now();
        if let Err(e) = gotcha_hosted::boxed::<Grounder>().ground(&domain, &problem, &mut task) {
            eprintln!("grounding failed: {e:?}");
            return ExitCode::FAILURE;
        }
        let elapsed = started.elapsed();
        print!("{}", check::task_summary(&task));
        println!("grounded in {:.3} ms", elapsed.as_secs_f64() * 1e3);
    }
    ExitCode::SUCCESS
}

fn plan_options<'a>(args: &[&'a str]) -> Option<(planning::Options, Option<&'a str>)> {
    let mut options = planning::Options::default();
    let mut timelines = None;
    let mut rest = args.iter();
    while let Some(&arg) = rest.next() {
        match arg {
            "--first" => options.first = true,
            "--trace" => options.trace = true,
            "--timelines" => timelines = Some(*rest.next()?),
            "--time-limit" => {
                let secs: f64 = rest.next()?.parse().ok().filter(|s: &f64| *s > 0.0)?;
                options.time_limit = std::time::Duration::from_secs_f64(secs);
            }
            _ => return None,
        }
    }
    Some((options, timelines))
}

/// Parses a domain and a problem, or renders the first error.
fn parse_pair<'s>(
    domain_path: &str,
    domain_src: &'s str,
    problem_path: &str,
    problem_src: &'s str,
) -> Result<(Box<Domain<'s>>, Box<Problem<'s>>), ExitCode> {
    let mut domain = Box::new(Domain::new());
    let mut problem = Box::new(Problem::new());
    domain.parse(domain_src).map_err(|e| report(domain_path, domain_src, &e))?;
    problem.parse(problem_src, &domain).map_err(|e| report(problem_path, problem_src, &e))?;
    Ok((domain, problem))
}

fn run_plan(domain_path: &str, problem_path: &str, options: planning::Options, timelines: Option<&str>) -> ExitCode {
    let (domain_src, problem_src) = match (read(domain_path), read(problem_path)) {
        (Ok(d), Ok(p)) => (d, p),
        (Err(code), _) | (_, Err(code)) => return code,
    };
    let mapping = match timelines.map(read).transpose() {
        Ok(m) => m,
        Err(code) => return code,
    };
    let (domain, problem) = match parse_pair(domain_path, &domain_src, problem_path, &problem_src) {
        Ok(pair) => pair,
        Err(code) => return code,
    };
    let run = match planning::run(&domain, &problem, options) {
        Ok(run) => run,
        Err(e) => {
            eprintln!("grounding failed: {e:?}");
            return ExitCode::FAILURE;
        }
    };
    let secs = |d: Option<std::time::Duration>| d.map_or("-".to_string(), |d| format!("{:.3}", d.as_secs_f64()));
    let outcome = run.outcome.map_or("time limit".to_string(), |o| format!("{o:?}"));
    eprintln!(
        "; search: {outcome}, {} expanded, {} generated, first plan at {} s, best at {} s",
        run.expanded,
        run.generated,
        secs(run.first_at),
        secs(run.best_at)
    );
    match &run.best {
        Some((plan, metric)) => {
            print!("{}", plan.display(&domain, &problem));
            println!("; metric {metric}");
            if let (Some(path), Some(text)) = (timelines, &mapping) {
                match planning::timelines(&domain, &problem, &run, text) {
                    Ok(tokens) => print!("{tokens}"),
                    Err(e) => {
                        eprintln!("{path}: {e}");
                        return ExitCode::FAILURE;
                    }
                }
            }
            ExitCode::SUCCESS
        }
        None => {
            println!("; no plan ({outcome})");
            ExitCode::FAILURE
        }
    }
}

fn run_validate(domain_path: &str, problem_path: &str, plan_path: &str) -> ExitCode {
    use gotcha_core::plan::Plan;
    use gotcha_core::plan::validate::{Validator, validate};
    let (domain_src, problem_src, plan_src) = match (read(domain_path), read(problem_path), read(plan_path)) {
        (Ok(d), Ok(p), Ok(t)) => (d, p, t),
        (Err(code), _, _) | (_, Err(code), _) | (_, _, Err(code)) => return code,
    };
    let (domain, problem) = match parse_pair(domain_path, &domain_src, problem_path, &problem_src) {
        Ok(pair) => pair,
        Err(code) => return code,
    };
    let plan = match Plan::parse(&plan_src, &domain, &problem) {
        Ok(plan) => Box::new(plan),
        Err(e) => {
            let found = e.text(&plan_src);
            let found = if found.is_empty() { String::new() } else { format!(", found '{found}'") };
            eprintln!("{plan_path}:{}: error: {}{found}", e.line, e.kind);
            return ExitCode::FAILURE;
        }
    };
    let mut scratch: Box<Validator> = gotcha_hosted::boxed();
    match validate(&domain, &problem, &plan, &mut scratch) {
        Ok(r) => {
            let metric = r.metric.map_or("none".to_string(), |m| m.to_string());
            let violated: Vec<&str> = r.violated.iter().map(|&p| problem.preference_name(p)).collect();
            let violated =
                if violated.is_empty() { String::new() } else { format!(" (violated: {})", violated.join(" ")) };
            println!("valid, makespan {}, metric {metric}{violated}", r.makespan);
            ExitCode::SUCCESS
        }
        Err(e) => {
            println!("invalid: {}", e.display(&domain, &problem, &plan));
            ExitCode::FAILURE
        }
    }
}

/// `gotcha run`: the seed mission, its log as it happens, then the goals' fate and what ticks cost.
fn run_mission() -> ExitCode {
    use gotcha_core::agent::{Event, Feedback};
    use gotcha_hosted::mission::{self, Scenario};
    let scenario = Scenario::seed();
    println!(
        "seed mission: 7x7 grid, rover at w0-0; G1 f1 at w4-5 h35-45 (hard), G2 f2 at w5-2 h55-45 (soft, priority 8)"
    );
    let started = Instant::now();
    let out = mission::run(&scenario, |_, entries, names| {
        for e in entries {
            println!("{}", mission::describe(e, names));
        }
    });
    let wall = started.elapsed();
    let fate = |goal| {
        out.log.iter().rev().find_map(|e| match e.event {
            Event::GoalFeedback { goal: g, feedback } if g == goal => Some(feedback),
            _ => None,
        })
    };
    let achieved = out.goals.iter().filter(|&&g| fate(g) == Some(Feedback::Achieved)).count();
    let worst = |deliberating: bool| {
        out.ticks.iter().filter(|(_, steps)| (*steps > 0) == deliberating).map(|(d, _)| *d).max().unwrap_or_default()
    };
    println!();
    println!("goals achieved: {achieved} of {}", out.goals.len());
    println!("rover at w{}-{}, battery {}", out.at.0, out.at.1, out.battery);
    println!(
        "{} ticks in {:.3} s wall; worst tick {:.3} ms with deliberation, {:.3} ms without",
        out.ticks.len(),
        wall.as_secs_f64(),
        worst(true).as_secs_f64() * 1e3,
        worst(false).as_secs_f64() * 1e3
    );
    if achieved == out.goals.len() { ExitCode::SUCCESS } else { ExitCode::FAILURE }
}
