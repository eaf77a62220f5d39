//! `gotcha`: the controller's ground and lab tool.

use clap::{CommandFactory, Parser};
use gotcha_core::ground::Grounder;
use gotcha_core::pddl::{Domain, PddlError, Problem};
use gotcha_core::sim::CellName;
use gotcha_core::task::Task;
use gotcha_hosted::cli::{self, Cli, Command};
use gotcha_hosted::{check, diagnostic, keys, planning, uplink};
use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    match Cli::parse().command {
        Command::Check { domain, problem } => run_check(&domain, problem.as_deref()),
        Command::Plan(args) => run_plan(&args),
        Command::Validate { domain, problem, plan } => run_validate(&domain, &problem, &plan),
        Command::Run(args) => run_mission(&args),
        Command::SimNode(args) => run_sim_node(&args),
        Command::Bench(args) => gotcha_hosted::bench::run(&args),
        Command::Campaign(args) => gotcha_hosted::campaign::run(&args),
        Command::Tc(command) => run_tc(command).unwrap_or_else(|e| {
            eprintln!("{e}");
            ExitCode::FAILURE
        }),
        Command::Completions { shell } => {
            // Into a buffer first: clap_complete panics when its writer fails (`| head` closes the pipe).
            let mut script = Vec::new();
            clap_complete::generate(shell, &mut Cli::command(), "gotcha", &mut script);
            match std::io::Write::write_all(&mut std::io::stdout(), &script) {
                Ok(()) => ExitCode::SUCCESS,
                Err(_) => ExitCode::FAILURE,
            }
        }
    }
}

fn run_tc(command: cli::Tc) -> Result<ExitCode, String> {
    let text = |path: &std::path::Path| std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()));
    let keys = |path: Option<&std::path::Path>| path.map_or(Ok(Vec::new()), keys::load);
    match command {
        cli::Tc::Seal { file, key, id, out } => {
            let body = text(&file)?;
            let sealed = match key {
                Some(path) => uplink::authenticated(&body, &keys::signing_key(&keys(Some(&path))?, id)?),
                None => uplink::sealed(&uplink::without_trailer(&body)),
            };
            match out {
                Some(out) => std::fs::write(&out, sealed).map_err(|e| format!("{}: {e}", out.display()))?,
                None => print!("{sealed}"),
            }
        }
        cli::Tc::Check { file, key } => {
            let keys = keys(key.as_deref())?;
            let ring =
                keys::keyring(&keys).map_err(|l| format!("{} keys, more than the rover holds: {l}", keys.len()))?;
            match uplink::verdict(&text(&file)?, &ring) {
                Ok(verdict) => println!("{}: {verdict}", file.display()),
                Err(r) => {
                    let reason = r.reason;
                    eprintln!(
                        "{}:{}: rejected: {} ({}, telemetry id {})",
                        file.display(),
                        r.line,
                        reason.text(),
                        reason.name(),
                        reason.code()
                    );
                    return Ok(ExitCode::FAILURE);
                }
            }
        }
        cli::Tc::Keygen { id } => println!("{}", keys::generate(id)?),
    }
    Ok(ExitCode::SUCCESS)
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
    if let Some(problem_path) = problem_path {
        let mut task: Box<Task> = gotcha_hosted::boxed();
        let started = Instant::now();
        if let Err(e) = gotcha_hosted::boxed::<Grounder>().ground(&domain, &problem, &mut task) {
            eprintln!("{problem_path}: {e}");
            return ExitCode::FAILURE;
        }
        let elapsed = started.elapsed();
        print!("{}", check::task_summary(&task));
        println!("grounded in {:.3} ms", elapsed.as_secs_f64() * 1e3);
    }
    ExitCode::SUCCESS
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

fn run_plan(args: &cli::Plan) -> ExitCode {
    use gotcha_core::plan::validate::Validator;
    let (domain_path, problem_path) = (args.domain.as_str(), args.problem.as_str());
    let (domain_src, problem_src) = match (read(domain_path), read(problem_path)) {
        (Ok(d), Ok(p)) => (d, p),
        (Err(code), _) | (_, Err(code)) => return code,
    };
    let mapping = match args.timelines.as_deref().map(read).transpose() {
        Ok(m) => m,
        Err(code) => return code,
    };
    let (domain, problem) = match parse_pair(domain_path, &domain_src, problem_path, &problem_src) {
        Ok(pair) => pair,
        Err(code) => return code,
    };
    let options = planning::Options {
        time_limit: args.time_limit,
        first: args.first,
        trace: args.trace,
        ..planning::Options::default()
    };
    let run = match planning::run(&domain, &problem, options) {
        Ok(run) => run,
        Err(e) => {
            eprintln!("{problem_path}: {e}");
            return ExitCode::FAILURE;
        }
    };
    let secs = |d: Option<std::time::Duration>| d.map_or("-".to_string(), |d| format!("{:.3}", d.as_secs_f64()));
    let outcome = run.outcome.map_or("time limit".to_string(), |o| o.to_string());
    eprintln!(
        "; search: {outcome}, {} expanded, {} generated, first plan at {} s, best at {} s",
        run.expanded,
        run.generated,
        secs(run.first_at),
        secs(run.best_at)
    );
    let Some((plan, metric)) = &run.best else {
        println!("; no plan ({outcome})");
        return ExitCode::FAILURE;
    };
    if let Err(why) = planning::validated(&domain, &problem, plan, &mut gotcha_hosted::boxed::<Validator>()) {
        eprintln!(
            "{problem_path}: the plan found fails validation, so it is not printed as a plan: {why}\nthe plan:\n{}",
            plan.display(&domain, &problem)
        );
        return ExitCode::FAILURE;
    }
    print!("{}", plan.display(&domain, &problem));
    println!("; metric {metric}");
    if let (Some(path), Some(text)) = (&args.timelines, &mapping) {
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
    fn uplink(&mut self, tick: u32) -> Option<Vec<u8>> {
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

    fn plan(&mut self, tick: u32, number: usize, plan: &gotcha_hosted::mission::PlanRecord, timelines: &[String]) {
        self.link.plan(tick, number, plan, timelines);
        if !self.quiet {
            println!("\nplan {number}, time 0 at {} s:", gotcha_core::plan::Seconds(plan.origin.0));
            print!("{}", plan.text);
            println!("plan-hash {:016x}\n", plan_hash(&plan.text));
        }
    }
}

/// The scenario file at `path`, or the seed mission; a file that does not load is bad usage (status 2).
fn load_scenario(path: Option<&str>) -> Result<gotcha_hosted::scenario::Loaded, ExitCode> {
    use gotcha_hosted::scenario::{self, Loaded};
    match path.map(|p| scenario::load(std::path::Path::new(p))).transpose() {
        Ok(loaded) => Ok(loaded.unwrap_or_else(Loaded::seed)),
        Err(e) => {
            eprintln!("{e}");
            Err(ExitCode::from(2))
        }
    }
}

/// The DDS domain given, else `ROS_DOMAIN_ID`'s; a bad `ROS_DOMAIN_ID` is bad usage (status 2).
fn dds_domain(given: Option<u16>) -> Result<u16, ExitCode> {
    given.map_or_else(gotcha_hosted::ros2::default_domain, Ok).map_err(|e| {
        eprintln!("{e}");
        ExitCode::from(2)
    })
}

/// `gotcha sim-node`: the scenario's simulated rover served as ROS 2 nodes, printing what it does.
fn run_sim_node(options: &cli::SimNode) -> ExitCode {
    use gotcha_core::sim::Record;
    let (loaded, domain) = match (load_scenario(options.scenario.as_deref()), dds_domain(options.domain)) {
        (Ok(loaded), Ok(domain)) => (loaded, domain),
        (Err(code), _) | (_, Err(code)) => return code,
    };
    println!("serving the rover of {} on DDS domain {domain} (domains/rover/ros2.txt)", loaded.path.display());
    let started = Instant::now();
    let mut last = None;
    let mut serving = |now: Option<gotcha_core::time::Time>| {
        if now.is_some() && last.is_none() {
            println!("the controller's clock is ticking");
        }
        if now < last {
            println!("the controller's clock went back: a new mission, the rover back at its start");
        }
        last = now;
        options.seconds.is_none_or(|s| started.elapsed() < s)
    };
    let mut did = |record: Record| match record {
        Record::Command(at, value) => println!("{:>9} s  {value}", gotcha_core::plan::Seconds(at.0).to_string()),
        Record::Picture(file, at, ptu) => {
            println!("picture {file} taken at {} with the PTU at {}", CellName('w', at), CellName('h', ptu));
        }
        Record::Sent(file) => println!("{file} sent to ground"),
    };
    match gotcha_hosted::ros2::sim_node(&loaded.scenario, domain, &mut serving, &mut did) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// `gotcha run`: a scenario on the simulated rover, its progress as it happens, then the goals' fate,
/// what the ticks cost and where the outputs went. Exit status 0 iff the scenario's expectation is met.
fn run_mission(options: &cli::Run) -> ExitCode {
    use gotcha_hosted::scenario::Expect;
    use gotcha_hosted::uplink::Link;
    use gotcha_hosted::{gantt, mission};
    use std::path::{Path, PathBuf};
    let mut loaded = match load_scenario(options.scenario.as_deref()) {
        Ok(loaded) => loaded,
        Err(code) => return code,
    };
    let dir = options.uplink.as_deref().map(PathBuf::from).or_else(|| loaded.uplink.clone());
    let link = match Link::open(dir.as_deref(), Path::new("target/gotcha-run")) {
        Ok(link) => link,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    };
    loaded.scenario.eager = options.eager;
    println!("{}: {}", loaded.path.display(), loaded.description);
    if let Some(dir) = &dir {
        println!("taking telecommand files from {}", dir.join("inbox").display());
    }
    let speed = options.speed.or(dir.as_ref().map(|_| 10.0));
    let started = Instant::now();
    let mut ground = Ground {
        link,
        quiet: options.quiet,
        // Over ROS 2 the ticks keep the wall's pace themselves.
        pace: speed.filter(|_| !options.ros2).map(|s| (started, s)),
        values: Default::default(),
        dispatched: Default::default(),
    };
    let out = if options.ros2 {
        let domain = match dds_domain(options.domain) {
            Ok(domain) => domain,
            Err(code) => return code,
        };
        println!("functional layer: ROS 2 nodes on DDS domain {domain} (domains/rover/ros2.txt)");
        let period = std::time::Duration::from_secs_f64(1.0 / speed.unwrap_or(20.0));
        match gotcha_hosted::ros2::run(&loaded.scenario, &mut ground, domain, period) {
            Ok(out) => out,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::FAILURE;
            }
        }
    } else {
        mission::run_with(&loaded.scenario, &mut ground)
    };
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
        "{} ticks in {:.3} s wall; worst tick {:.3} ms of processor time with deliberation, {:.3} ms without",
        out.ticks.len(),
        wall.as_secs_f64(),
        worst(true).as_secs_f64() * 1e3,
        worst(false).as_secs_f64() * 1e3
    );
    // The first plan: the processor time of the ticks until it was adopted.
    let first = out.log.iter().find(|e| matches!(e.event, gotcha_core::agent::log::Event::PlanReady { .. }));
    if let Some(first) = first {
        let spent: std::time::Duration = out.ticks.iter().take(first.tick as usize + 1).map(|(d, _)| *d).sum();
        println!("first plan at tick {} after {:.3} ms of processor time", first.tick, spent.as_secs_f64() * 1e3);
    }
    let before = out.path_queries_first_plan.map_or(String::new(), |n| format!(", {n} before the first plan"));
    println!("path planner: {} traverses costed exactly{before}", out.path_queries);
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
