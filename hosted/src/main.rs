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
  gotcha run [SCENARIO] [--uplink DIR] [--speed X] [--quiet]
                                  run a scenario file (domains/rover/scenarios/*.toml; default the seed
                                  mission: the paper's 7x7 grid, G1 hard, G2 soft) on the simulated rover,
                                  printing its progress and each adopted plan; with DIR, take telecommand
                                  files from DIR/inbox/ and downlink to DIR/downlink/, else write the
                                  telemetry, plans and Gantt chart to target/gotcha-run/; X simulated
                                  seconds per wall second (default: as fast as it goes, 10 with DIR)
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
        ["run", rest @ ..] => match run_options(rest) {
            Some(options) => run_mission(&options),
            None => {
                eprintln!("{USAGE}");
                ExitCode::from(2)
            }
        },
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

/// `gotcha run`'s arguments.
#[derive(Default)]
struct RunOptions<'a> {
    scenario: Option<&'a str>,
    uplink: Option<&'a str>,
    speed: Option<f64>,
    quiet: bool,
}

fn run_options<'a>(args: &[&'a str]) -> Option<RunOptions<'a>> {
    let mut options = RunOptions::default();
    let mut rest = args.iter();
    while let Some(&arg) = rest.next() {
        match arg {
            "--quiet" => options.quiet = true,
            "--uplink" => options.uplink = Some(*rest.next()?),
            "--speed" => options.speed = Some(rest.next()?.parse().ok().filter(|s: &f64| *s > 0.0)?),
            _ if arg.starts_with('-') || options.scenario.is_some() => return None,
            _ => options.scenario = Some(arg),
        }
    }
    Some(options)
}

/// The ground segment of `gotcha run`: the folders, the progress lines, the pace.
struct Ground {
    link: gotcha_hosted::uplink::Link,
    quiet: bool,
    /// When the run started, and simulated seconds per wall second.
    pace: Option<(Instant, f64)>,
    /// Each timeline's value, for the progress lines.
    values: std::collections::BTreeMap<String, String>,
    /// Goals the Planning Reactor dispatched: their posts and acceptances are not shown.
    dispatched: std::collections::BTreeSet<u16>,
}

impl Ground {
    /// The tick's log lines, then one line with every timeline's value if one changed.
    fn progress(&mut self, entries: &[gotcha_core::agent::log::Entry], timelines: &[String]) {
        use gotcha_core::agent::{Event, Feedback};
        use gotcha_hosted::mission::describe;
        let mut changed = None;
        for e in entries {
            match e.event {
                Event::Observed { timeline, value } => {
                    let name = timelines.get(usize::from(timeline.0)).cloned().unwrap_or_default();
                    self.values.insert(name, value.to_string());
                    changed = Some(e.tick);
                    continue;
                }
                Event::Dispatched { goal, .. } => {
                    self.dispatched.insert(goal.0);
                }
                Event::GoalPosted { goal, from: Some(_), .. }
                    if entries.iter().any(|d| matches!(d.event, Event::Dispatched { goal: g, .. } if g == goal)) =>
                {
                    continue;
                }
                Event::GoalFeedback { goal, feedback: Feedback::Accepted } if self.dispatched.contains(&goal.0) => {
                    continue;
                }
                _ => {}
            }
            println!("{}", describe(e, timelines));
        }
        if let Some(tick) = changed {
            let all: Vec<String> = gotcha_hosted::gantt::ROWS
                .iter()
                .chain(&["Power"])
                .filter_map(|t| self.values.get(*t).map(|v| format!("{t} {v}")))
                .collect();
            println!("{tick:5}  | {}", all.join(" | "));
        }
    }
}

/// FNV-1a of a plan's text, as the bare-metal images print it (ports/run-images compares the two).
fn plan_hash(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3))
}

impl gotcha_hosted::mission::Station for Ground {
    fn uplink(&mut self, tick: u32) -> Option<String> {
        self.link.uplink(tick)
    }

    fn downlink(&mut self, tick: u32, entries: &[gotcha_core::agent::log::Entry], timelines: &[String]) {
        self.link.downlink(tick, entries, timelines);
        if !self.quiet {
            self.progress(entries, timelines);
        }
        if let Some((started, speed)) = self.pace {
            let due = std::time::Duration::from_secs_f64(f64::from(tick + 1) / speed);
            std::thread::sleep(due.saturating_sub(started.elapsed()));
        }
    }

    fn plan(&mut self, number: usize, plan: &gotcha_hosted::mission::PlanRecord) {
        self.link.plan(number, plan);
        if !self.quiet {
            println!("\nplan {number}, time 0 at {} s:", gotcha_core::plan::Seconds(plan.origin.0));
            print!("{}", plan.text);
            println!("plan-hash {:016x}\n", plan_hash(&plan.text));
        }
    }
}

/// `gotcha run`: a scenario on the simulated rover, its progress as it happens, then the goals' fate,
/// what the ticks cost and where the outputs went. Exit status 0 iff the scenario's expectation is met.
fn run_mission(options: &RunOptions<'_>) -> ExitCode {
    use gotcha_hosted::scenario::{self, Expect, Loaded};
    use gotcha_hosted::uplink::Link;
    use gotcha_hosted::{gantt, mission};
    use std::path::{Path, PathBuf};
    let loaded = match options.scenario.map(|p| scenario::load(Path::new(p))).transpose() {
        Ok(loaded) => loaded.unwrap_or_else(Loaded::seed),
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    let dir = options.uplink.map(PathBuf::from).or_else(|| loaded.uplink.clone());
    let link = match Link::open(dir.as_deref(), Path::new("target/gotcha-run")) {
        Ok(link) => link,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    };
    println!("{}: {}", loaded.path.display(), loaded.description);
    if let Some(dir) = &dir {
        println!("taking telecommand files from {}", dir.join("inbox").display());
    }
    let speed = options.speed.or(dir.as_ref().map(|_| 10.0));
    let started = Instant::now();
    let mut ground = Ground {
        link,
        quiet: options.quiet,
        pace: speed.map(|s| (started, s)),
        values: Default::default(),
        dispatched: Default::default(),
    };
    let out = mission::run_with(&loaded.scenario, &mut ground);
    let wall = started.elapsed();
    let title = format!("gotcha run: {}", loaded.description);
    let link = &mut ground.link;
    if let Err(e) = link.downlink.write("gantt.svg", &gantt::svg(&out, &title)) {
        link.error.get_or_insert(format!("gantt: {e}"));
    }
    let worst = |deliberating: bool| {
        out.ticks.iter().filter(|(_, steps)| (*steps > 0) == deliberating).map(|(d, _)| *d).max().unwrap_or_default()
    };
    let ((hard, hards), (soft, softs)) = (out.achieved(true), out.achieved(false));
    println!();
    println!("goals achieved: {hard} of {hards} hard, {soft} of {softs} soft");
    println!(
        "rover at w{}-{}, battery {}, autonomy {}",
        out.at.0,
        out.at.1,
        out.battery,
        out.level.map_or("?", |l| l.as_str())
    );
    println!(
        "{} ticks in {:.3} s wall; worst tick {:.3} ms with deliberation, {:.3} ms without",
        out.ticks.len(),
        wall.as_secs_f64(),
        worst(true).as_secs_f64() * 1e3,
        worst(false).as_secs_f64() * 1e3
    );
    println!("telemetry, {} plan(s) and the Gantt chart written to {}/", out.plans.len(), link.downlink.dir.display());
    if let Some(e) = &link.error {
        eprintln!("error: {e}");
        return ExitCode::FAILURE;
    }
    let met = loaded.expect.met(&out);
    let expected = match loaded.expect {
        Expect::Goals => "every hard goal achieved",
        Expect::AutonomyLowered => "autonomy lowered on board",
    };
    println!("expected {expected}: {}", if met { "yes" } else { "NO" });
    if met { ExitCode::SUCCESS } else { ExitCode::FAILURE }
}
