//! `gotcha bench`: every benchmark problem, planned, validated and compared with `PEERS.md` and a peer.
//!
//! For each problem under the bench directory (`ipc2002/<suite>/domain.pddl` with
//! `instances/instance-N.pddl`, and `gotcha/domain.pddl` with the problem files beside it) it parses, runs
//! [`planning::run`] improving the metric until the time limit, and checks the best plan with the
//! independent validator ([`validate`]): a plan the validator rejects counts as not solved and is reported
//! on stderr with the reason and the plan. The metric shown is the validator's. Times include parsing
//! (microseconds), so that they compare with a peer's process wall time.
//!
//! With Kairos installed (`kairos` on `PATH`, or `.venv/bin/kairos`) each problem is then given to it as
//! `PEERS.md` does (first plan, 60 s, one thread) and its plan goes through the same reader and validator.

use crate::planning;
use gotcha_core::num::Fixed;
use gotcha_core::pddl::{Domain, Problem};
use gotcha_core::plan::Plan;
use gotcha_core::plan::validate::{Validator, validate};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

/// The usage line of `gotcha bench` (main.rs prints it with the others).
pub const USAGE: &str = "gotcha bench [--time-limit S] [--bench DIR] [--only SUBSTRING] [--no-peers]";

/// Kairos's own time limit, as in `PEERS.md`.
const PEER_TIMEOUT_S: u64 = 60;
/// Kairos is killed if it overruns its own limit by this much.
const PEER_GRACE: Duration = Duration::from_secs(30);

/// The planner's default-profile sizes, for the memory line of the summary.
const MEMORY_BUDGET: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../memory-budget.md"));

/// What `gotcha bench` was asked to do.
#[derive(Clone, Debug)]
pub struct Args {
    /// Our planner's time limit per problem (default 1 s).
    pub time_limit: Duration,
    /// The bench directory (default `tests/bench`).
    pub dir: PathBuf,
    /// Only problems whose `suite/name` contains this.
    pub only: Option<String>,
    /// Run Kairos too when it is installed.
    pub peers: bool,
}

impl Args {
    /// Reads the arguments after `bench`; `None` on anything unknown.
    pub fn parse(args: &[&str]) -> Option<Args> {
        let mut out =
            Args { time_limit: Duration::from_secs(1), dir: PathBuf::from("tests/bench"), only: None, peers: true };
        let mut rest = args.iter();
        while let Some(&arg) = rest.next() {
            match arg {
                "--time-limit" => {
                    let secs: f64 = rest.next()?.parse().ok().filter(|s: &f64| *s > 0.0 && s.is_finite())?;
                    out.time_limit = Duration::from_secs_f64(secs);
                }
                "--bench" => out.dir = PathBuf::from(rest.next()?),
                "--only" => out.only = Some((*rest.next()?).to_string()),
                "--no-peers" => out.peers = false,
                _ => return None,
            }
        }
        Some(out)
    }
}

/// One benchmark problem.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Case {
    /// The directory holding `domain.pddl`: `rovers-time`, ..., `gotcha`.
    pub suite: String,
    /// The problem file's stem: `instance-7`, `p00-seed`.
    pub name: String,
    pub domain: PathBuf,
    pub problem: PathBuf,
}

impl Case {
    /// The instance column: `7` for `instance-7`, else the stem.
    pub fn instance(&self) -> &str {
        self.name.strip_prefix("instance-").unwrap_or(&self.name)
    }

    /// `suite/name`, what `--only` matches.
    pub fn id(&self) -> String {
        format!("{}/{}", self.suite, self.name)
    }
}

/// Sort key putting `instance-2` before `instance-10`.
fn natural_key(name: &str) -> (String, u64, String) {
    let head = name.trim_end_matches(|c: char| c.is_ascii_digit());
    let number = name[head.len()..].parse().unwrap_or(0);
    (head.to_string(), number, name.to_string())
}

fn sorted_entries(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)?.map(|e| e.map(|e| e.path())).collect::<Result<_, _>>()?;
    entries.sort();
    Ok(entries)
}

fn stem(path: &Path) -> String {
    path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
}

fn pddl_files(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = sorted_entries(dir)?
        .into_iter()
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e == "pddl") && !stem(p).starts_with("domain"))
        .collect();
    files.sort_by_key(|p| natural_key(&stem(p)));
    Ok(files)
}

/// Every problem under `dir`: each directory with a `domain.pddl` is a suite, whose problems are
/// `instances/*.pddl` when it has that directory, else the other `.pddl` files beside the domain (the
/// `domain*` ones excepted). Suites in path order, problems in natural order.
///
/// # Errors
/// A directory that cannot be read.
pub fn discover(dir: &Path) -> std::io::Result<Vec<Case>> {
    let mut cases = Vec::new();
    let domain = dir.join("domain.pddl");
    if domain.is_file() {
        let suite = dir.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let instances = dir.join("instances");
        let problems = if instances.is_dir() { pddl_files(&instances)? } else { pddl_files(dir)? };
        for problem in problems {
            cases.push(Case { suite: suite.clone(), name: stem(&problem), domain: domain.clone(), problem });
        }
        return Ok(cases);
    }
    for entry in sorted_entries(dir)? {
        if entry.is_dir() {
            cases.extend(discover(&entry)?);
        }
    }
    Ok(cases)
}

/// A best-known metric as `PEERS.md` prints it: its value and how many decimals it is given with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Known {
    pub value: Fixed,
    pub decimals: u32,
}

impl Known {
    /// `57.01` (2 decimals), `119` (none).
    pub fn parse(text: &str) -> Option<Known> {
        let value = Fixed::parse(text).ok()?;
        let decimals = text.split_once('.').map_or(0, |(_, f)| u32::try_from(f.len()).unwrap_or(u32::MAX));
        Some(Known { value, decimals: decimals.min(Fixed::DIGITS) })
    }
}

impl std::fmt::Display for Known {
    /// As `PEERS.md` prints it (`219.10`, `119`).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let digits = self.decimals as usize;
        f.pad(&format!("{:.digits$}", to_f64(self.value)))
    }
}

/// The best-known metrics of `PEERS.md`.
#[derive(Clone, Debug, Default)]
pub struct BestKnown {
    /// `- suite: v1 v2 ...`: instance N is index N-1.
    pub suites: BTreeMap<String, Vec<Known>>,
    /// Table rows `| name | metric ... |`.
    pub problems: BTreeMap<String, Known>,
}

impl BestKnown {
    /// Reads the `- suite: v1 v2 ...` lines (every value a number) and the rows of the tables whose header's
    /// second column is `best known metric`: a one-word first cell and a second cell starting with a number
    /// (`| p00-seed | 119 (optimal; ...) | ... |`).
    pub fn parse(text: &str) -> BestKnown {
        let mut out = BestKnown::default();
        // Inside a table: whether it is a best-known one. The first row of a table is its header.
        let mut table: Option<bool> = None;
        for line in text.lines() {
            let line = line.trim();
            let Some(row) = line.strip_prefix('|') else {
                table = None;
                if let Some(item) = line.strip_prefix("- ")
                    && let Some((suite, values)) = item.split_once(':')
                    && !suite.trim().is_empty()
                    && !suite.trim().contains(char::is_whitespace)
                {
                    let values: Option<Vec<Known>> = values.split_whitespace().map(Known::parse).collect();
                    if let Some(values) = values.filter(|v| !v.is_empty()) {
                        out.suites.insert(suite.trim().to_string(), values);
                    }
                }
                continue;
            };
            let mut cells = row.split('|').map(str::trim);
            let (Some(name), Some(value)) = (cells.next(), cells.next()) else { continue };
            let Some(best_known) = table else {
                table = Some(value.to_ascii_lowercase().starts_with("best known"));
                continue;
            };
            if best_known
                && !name.is_empty()
                && !name.contains(char::is_whitespace)
                && let Some(value) = value.split_whitespace().next().and_then(Known::parse)
            {
                out.problems.insert(name.to_string(), value);
            }
        }
        out
    }

    /// The best-known metric of `name` (`instance-N` or a table row) in `suite`.
    pub fn get(&self, suite: &str, name: &str) -> Option<Known> {
        if let Some(n) = name.strip_prefix("instance-").and_then(|n| n.parse::<usize>().ok()) {
            return self.suites.get(suite)?.get(n.checked_sub(1)?).copied();
        }
        self.problems.get(name).copied()
    }
}

/// `x` in units of `10^-decimals`, rounded half away from zero (53.005 is 5301 hundredths).
pub fn rounded(x: Fixed, decimals: u32) -> i64 {
    let unit = 10i64.pow(Fixed::DIGITS - decimals.min(Fixed::DIGITS));
    let (q, r) = (x.raw() / unit, x.raw() % unit);
    if r.abs() * 2 >= unit { q + x.raw().signum() } else { q }
}

/// `x` in hundredths, rounded half away from zero.
pub fn hundredths(x: Fixed) -> i64 {
    rounded(x, 2)
}

/// Whether `ours` is at or below `best` once rounded to the decimals `PEERS.md` gives `best` with: 2 for
/// the IPC suites (53.006 is 53.01, at the best known 53.01), none for the GOTCHA table (219.006 is 219).
pub fn at_or_below(ours: Fixed, best: Known) -> bool {
    rounded(ours, best.decimals) <= rounded(best.value, best.decimals)
}

fn to_f64(x: Fixed) -> f64 {
    // Metrics are far below 2^53 raw units.
    #[allow(clippy::cast_precision_loss)]
    let raw = x.raw() as f64;
    raw / 1e6
}

/// How a planner did on one problem.
#[derive(Clone, Debug, Default)]
pub struct Outcome {
    /// A plan the validator accepted.
    pub solved: bool,
    /// A plan was found but the validator rejected it (or the peer's plan could not be read).
    pub invalid: bool,
    /// Time to the first and to the best plan (for a peer: its wall time, both).
    pub first: Option<Duration>,
    pub best: Option<Duration>,
    /// The validator's metric of the plan.
    pub metric: Option<Fixed>,
    /// Why it is not solved, or anything odd.
    pub note: String,
    /// For our plans: the flexible plan's network, its time points and the time to build and close it.
    pub network: Option<(usize, Duration)>,
}

/// One row of the table.
#[derive(Clone, Debug)]
pub struct Row {
    pub case: Case,
    pub ours: Outcome,
    pub best_known: Option<Known>,
    /// `None` without a peer run.
    pub kairos: Option<Outcome>,
    /// `Run::memory` of our run.
    pub memory: usize,
}

struct Sources {
    domain: String,
    problem: String,
}

impl Sources {
    fn read(case: &Case) -> Result<Sources, String> {
        let read = |p: &Path| std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()));
        Ok(Sources { domain: read(&case.domain)?, problem: read(&case.problem)? })
    }

    fn parse<'s>(&'s self, case: &Case) -> Result<(Box<Domain<'s>>, Box<Problem<'s>>), String> {
        let mut domain = Box::new(Domain::new());
        let mut problem = Box::new(Problem::new());
        let path = |p: &Path| p.display().to_string();
        domain.parse(&self.domain).map_err(|e| crate::diagnostic::render(&path(&case.domain), &self.domain, &e))?;
        problem
            .parse(&self.problem, &domain)
            .map_err(|e| crate::diagnostic::render(&path(&case.problem), &self.problem, &e))?;
        Ok((domain, problem))
    }
}

/// The validator's metric of `plan` (its makespan when the problem has no `:metric`), or why it is invalid.
fn check(domain: &Domain<'_>, problem: &Problem<'_>, plan: &Plan, scratch: &mut Validator) -> Result<Fixed, String> {
    match validate(domain, problem, plan, scratch) {
        Ok(report) => Ok(report.metric.unwrap_or(report.makespan.seconds())),
        Err(e) => Err(e.display(domain, problem, plan).to_string()),
    }
}

/// Plans one problem with our planner and validates the best plan.
fn run_ours(case: &Case, time_limit: Duration, scratch: &mut Validator) -> (Outcome, usize) {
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
            out.note = format!("grounding failed: {e:?}");
            return (out, 0);
        }
    };
    out.first = run.first_at.map(|t| t + parse_time);
    out.best = run.best_at.map(|t| t + parse_time);
    let Some((plan, planner_metric)) = &run.best else {
        out.note = run.outcome.map_or("no plan within the time limit".to_string(), |o| format!("no plan: {o:?}"));
        return (out, run.memory);
    };
    if let Some(solution) = &run.solution {
        out.network = network(&run.task, solution);
    }
    match check(&domain, &problem, plan, scratch) {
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

/// The Kairos command: `kairos` on `PATH`, else `.venv/bin/kairos`.
pub fn find_kairos() -> Option<PathBuf> {
    use std::os::unix::fs::PermissionsExt;
    let executable = |p: &Path| std::fs::metadata(p).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0);
    let on_path = std::env::var_os("PATH")
        .and_then(|paths| std::env::split_paths(&paths).map(|d| d.join("kairos")).find(|p| executable(p)));
    on_path.or_else(|| Some(PathBuf::from(".venv/bin/kairos")).filter(|p| executable(p)))
}

/// The plan Kairos wrote: `FILE`, or the last `FILE.N` of its anytime mode.
fn kairos_plan(path: &Path) -> Option<String> {
    if let Ok(text) = std::fs::read_to_string(path) {
        return Some(text);
    }
    let name = path.file_name()?.to_string_lossy().into_owned();
    let last = std::fs::read_dir(path.parent()?)
        .ok()?
        .filter_map(|e| {
            let n = e.ok()?.file_name().to_string_lossy().strip_prefix(&format!("{name}."))?.parse::<u32>().ok()?;
            Some(n)
        })
        .max()?;
    std::fs::read_to_string(path.with_file_name(format!("{name}.{last}"))).ok()
}

fn clear_plans(path: &Path) {
    let _ = std::fs::remove_file(path);
    if let (Some(dir), Some(name)) = (path.parent(), path.file_name()) {
        let prefix = format!("{}.", name.to_string_lossy());
        for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
            if entry.file_name().to_string_lossy().starts_with(&prefix) {
                let _ = std::fs::remove_file(entry.path());
            }
        }
    }
}

fn exit_meaning(code: i32) -> &'static str {
    match code {
        0 => "solved",
        10 => "unsolvable",
        11 => "timeout",
        12 => "memory",
        13 => "unsupported",
        14 => "no plan found",
        2 => "invalid input",
        _ => "error",
    }
}

/// Runs Kairos on one problem (first plan) and validates its plan with our reader and validator.
fn run_kairos(kairos: &Path, case: &Case, work: &Path, scratch: &mut Validator) -> Outcome {
    let mut out = Outcome::default();
    let plan_path = work.join("kairos.plan");
    clear_plans(&plan_path);
    let stderr_path = work.join("kairos.stderr");
    let stderr = std::fs::File::create(&stderr_path).map(Stdio::from).unwrap_or_else(|_| Stdio::null());
    let started = Instant::now();
    let child = Command::new(kairos)
        .arg("solve")
        .arg(&case.domain)
        .arg(&case.problem)
        .args(["--timeout", &PEER_TIMEOUT_S.to_string(), "--threads", "1", "--no-anytime", "--output"])
        .arg(&plan_path)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(stderr)
        .spawn();
    let mut child = match child {
        Ok(c) => c,
        Err(e) => {
            out.note = format!("cannot run {}: {e}", kairos.display());
            return out;
        }
    };
    let cap = Duration::from_secs(PEER_TIMEOUT_S) + PEER_GRACE;
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break Some(status),
            Ok(None) if started.elapsed() > cap => {
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
            Ok(None) => std::thread::sleep(Duration::from_micros(500)),
            Err(_) => break None,
        }
    };
    let wall = started.elapsed();
    out.first = Some(wall);
    out.best = Some(wall);
    let code = status.and_then(|s| s.code());
    let exit = match code {
        Some(0) => String::new(),
        Some(c) => format!("exit {c} ({}) ", exit_meaning(c)),
        None => "killed ".to_string(),
    };
    let Some(text) = kairos_plan(&plan_path) else {
        let err = std::fs::read_to_string(&stderr_path).unwrap_or_default();
        let last = err.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("").trim();
        out.note = format!("{exit}no plan{}", if last.is_empty() { String::new() } else { format!(": {last}") });
        return out;
    };
    let sources = match Sources::read(case) {
        Ok(s) => s,
        Err(e) => {
            out.note = e;
            return out;
        }
    };
    let Ok((domain, problem)) = sources.parse(case) else {
        out.note = "parse error".to_string();
        return out;
    };
    let plan = match Plan::parse(&text, &domain, &problem) {
        Ok(plan) => Box::new(plan),
        Err(e) => {
            out.invalid = true;
            out.note = format!("{exit}unreadable plan: line {}: {} '{}'", e.line, e.kind, e.text(&text));
            return out;
        }
    };
    match check(&domain, &problem, &plan, scratch) {
        Ok(metric) => {
            out.solved = true;
            out.metric = Some(metric);
            out.note = exit.trim_end().to_string();
        }
        Err(why) => {
            out.invalid = true;
            out.note = format!("{exit}invalid plan: {why}");
        }
    }
    out
}

fn secs(d: Option<Duration>) -> String {
    d.map_or("-".to_string(), |d| format!("{:.3}", d.as_secs_f64()))
}

fn metric(m: Option<Fixed>) -> String {
    m.map_or("-".to_string(), |m| m.to_string())
}

fn verdict(o: &Outcome) -> &'static str {
    if o.solved {
        "yes"
    } else if o.invalid {
        "INVALID"
    } else {
        "no"
    }
}

/// The table's header.
pub fn header() -> String {
    format!(
        "{:<21} {:<13} {:<7} {:>8} {:>8} {:>11} {:>10} {:<6} {:<7} {:>9} {:>11} {:>7} {:>8}",
        "suite",
        "instance",
        "ours",
        "first(s)",
        "best(s)",
        "metric",
        "best-known",
        "<=best",
        "kairos",
        "k-time(s)",
        "k-metric",
        "stn-pts",
        "stn(us)"
    )
}

impl Row {
    /// Ours at or below the best known (2 decimals).
    pub fn at_best(&self) -> Option<bool> {
        match (self.ours.solved, self.ours.metric, self.best_known) {
            (true, Some(m), Some(b)) => Some(at_or_below(m, b)),
            (_, _, Some(_)) => Some(false),
            _ => None,
        }
    }

    /// The row of the table.
    pub fn line(&self) -> String {
        let at_best = match self.at_best() {
            Some(true) => "yes",
            Some(false) => "no",
            None => "-",
        };
        let (k_solved, k_time, k_metric) = match &self.kairos {
            Some(k) => (verdict(k), secs(k.first), metric(k.metric)),
            None => ("-", "-".to_string(), "-".to_string()),
        };
        let (points, build) = match self.ours.network {
            Some((p, t)) => (p.to_string(), t.as_micros().to_string()),
            None => ("-".to_string(), "-".to_string()),
        };
        format!(
            "{:<21} {:<13} {:<7} {:>8} {:>8} {:>11} {:>10} {:<6} {:<7} {:>9} {:>11} {:>7} {:>8}",
            self.case.suite,
            self.case.instance(),
            verdict(&self.ours),
            secs(self.ours.first),
            secs(self.ours.best),
            metric(self.ours.metric),
            self.best_known.map_or("-".to_string(), |k| k.to_string()),
            at_best,
            k_solved,
            k_time,
            k_metric,
            points,
            build
        )
    }
}

fn median(mut xs: Vec<f64>) -> Option<f64> {
    if xs.is_empty() {
        return None;
    }
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    Some(if n % 2 == 1 { xs[n / 2] } else { f64::midpoint(xs[n / 2 - 1], xs[n / 2]) })
}

fn geomean(xs: &[f64]) -> Option<f64> {
    if xs.is_empty() {
        return None;
    }
    #[allow(clippy::cast_precision_loss)]
    let n = xs.len() as f64;
    Some((xs.iter().map(|x| x.ln()).sum::<f64>() / n).exp())
}

fn ratio_to_best(rows: &[Row], pick: impl Fn(&Row) -> Option<Fixed>) -> Vec<f64> {
    rows.iter()
        .filter_map(|r| {
            let (m, b) = (pick(r)?, r.best_known?.value);
            (b.raw() > 0 && m.raw() > 0).then(|| to_f64(m) / to_f64(b))
        })
        .collect()
}

/// `Planner` + `Task` of the default (flight) profile, from the `memory-budget.md` table.
pub fn default_profile_memory(budget: &str) -> Option<(usize, usize)> {
    let bytes = |ty: &str| {
        budget.lines().find(|l| l.contains(&format!("`{ty}`"))).and_then(|l| l.split('|').nth(3)?.trim().parse().ok())
    };
    Some((bytes("plan::search::Planner")?, bytes("task::Task")?))
}

/// The process's peak resident set (`VmHWM`), in bytes.
pub fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

fn percent(n: usize, of: usize) -> String {
    if of == 0 {
        return "-".to_string();
    }
    #[allow(clippy::cast_precision_loss)]
    let share = 100.0 * n as f64 / of as f64;
    format!("{share:.0}%")
}

fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or("-".to_string(), |x| format!("{x:.digits$}"))
}

/// The summary under the table.
pub fn summary(rows: &[Row], time_limit: Duration, peers: bool) -> String {
    let mut s = String::new();
    let n = rows.len();
    let ours_solved = rows.iter().filter(|r| r.ours.solved).count();
    let kairos_rows: Vec<&Outcome> = rows.iter().filter_map(|r| r.kairos.as_ref()).collect();
    let kairos_solved = kairos_rows.iter().filter(|k| k.solved).count();
    let first = |o: &Outcome| o.first.filter(|_| o.solved).map(|d| d.as_secs_f64());
    let ours_median = median(rows.iter().filter_map(|r| first(&r.ours)).collect());
    let kairos_median = median(kairos_rows.iter().filter_map(|k| first(k)).collect());
    let _ = writeln!(s, "\nsummary ({n} problems, our time limit {} s)", time_limit.as_secs_f64());
    let _ = writeln!(s, "  solved (valid plan): ours {ours_solved}/{n}");
    if peers {
        let _ = writeln!(s, "  solved (valid plan): Kairos {kairos_solved}/{}", kairos_rows.len());
    }
    let _ = writeln!(s, "  median time to first plan over solved: ours {} s", opt(ours_median, 4));
    if peers {
        let ratio = ours_median.zip(kairos_median).map(|(o, k)| k / o);
        let _ = writeln!(
            s,
            "  median time to first plan over solved: Kairos {} s (wall time of the process); Kairos/ours = {}",
            opt(kairos_median, 4),
            opt(ratio, 2)
        );
        let both: Vec<f64> = rows
            .iter()
            .filter_map(|r| Some((first(&r.ours)?, first(r.kairos.as_ref()?)?)))
            .map(|(o, k)| k / o.max(1e-6))
            .collect();
        let _ = writeln!(
            s,
            "  on the {} solved by both: median per-problem Kairos/ours first-plan time = {}",
            both.len(),
            opt(median(both), 2)
        );
    }
    let with_best = rows.iter().filter(|r| r.best_known.is_some()).count();
    let at_best = rows.iter().filter(|r| r.at_best() == Some(true)).count();
    let _ = writeln!(
        s,
        "  metric at or below best known (PEERS.md precision): {at_best}/{n} ({}; {with_best} have one)",
        percent(at_best, n)
    );
    if let Some(r) = rows.iter().filter(|r| r.ours.network.is_some()).max_by_key(|r| r.ours.network.map(|n| n.0)) {
        let (points, build) = r.ours.network.unwrap_or_default();
        let _ = writeln!(
            s,
            "  largest flexible plan: {} ({points} time points, matrix {} bytes), network built and closed in {} us; planning took {} s",
            r.case.id(),
            8 * points * points,
            build.as_micros(),
            secs(r.ours.best)
        );
    }
    let ours_ratio = ratio_to_best(rows, |r| r.ours.metric.filter(|_| r.ours.solved));
    let _ = writeln!(
        s,
        "  geometric mean metric / best known: ours {} over {} problems",
        opt(geomean(&ours_ratio), 3),
        ours_ratio.len()
    );
    if peers {
        let kairos_ratio = ratio_to_best(rows, |r| r.kairos.as_ref().filter(|k| k.solved)?.metric);
        let _ = writeln!(
            s,
            "  geometric mean metric / best known: Kairos {} over {} problems",
            opt(geomean(&kairos_ratio), 3),
            kairos_ratio.len()
        );
    }
    let memory = rows.iter().map(|r| r.memory).max().unwrap_or(0);
    match default_profile_memory(MEMORY_BUDGET) {
        Some((planner, task)) => {
            let _ = writeln!(
                s,
                "  planner memory, default profile: {} bytes (Planner {planner} + Task {task}, memory-budget.md)",
                planner + task
            );
        }
        None => {
            let _ = writeln!(s, "  planner working memory, default (flight) profile: see memory-budget.md");
        }
    }
    #[allow(clippy::cast_precision_loss)]
    let mib = |b: u64| b as f64 / (1024.0 * 1024.0);
    let _ = writeln!(
        s,
        "  planner working memory, ground profile (this build, Run::memory): {memory} bytes ({:.1} MiB)",
        mib(memory as u64)
    );
    let _ = writeln!(
        s,
        "  peak RSS of this process (VmHWM): {}",
        peak_rss().map_or("unknown".to_string(), |b| format!("{:.1} MiB", mib(b)))
    );
    let unsolved: Vec<&Row> = rows.iter().filter(|r| !r.ours.solved).collect();
    let _ = writeln!(s, "\nnot solved by ours ({}):", unsolved.len());
    for r in &unsolved {
        let _ = writeln!(s, "  {}: {}", r.case.id(), r.ours.note);
    }
    if peers {
        let unsolved: Vec<(&Row, &Outcome)> =
            rows.iter().filter_map(|r| Some((r, r.kairos.as_ref()?))).filter(|(_, k)| !k.solved).collect();
        let _ = writeln!(s, "not solved by Kairos ({}):", unsolved.len());
        for (r, k) in unsolved {
            let _ = writeln!(s, "  {}: {}", r.case.id(), k.note);
        }
    }
    let notes: Vec<&Row> = rows.iter().filter(|r| r.ours.solved && !r.ours.note.is_empty()).collect();
    if !notes.is_empty() {
        let _ = writeln!(s, "notes on ours:");
        for r in notes {
            let _ = writeln!(s, "  {}: {}", r.case.id(), r.ours.note);
        }
    }
    let invalid: Vec<&Row> = rows.iter().filter(|r| r.ours.invalid).collect();
    if !invalid.is_empty() {
        let _ = writeln!(s, "\n!!! {} OF OUR PLANS FAILED VALIDATION:", invalid.len());
        for r in invalid {
            let _ = writeln!(s, "!!!   {}: {}", r.case.id(), r.ours.note);
        }
    }
    s
}

/// `gotcha bench ARGS...`.
pub fn main(args: &[&str]) -> ExitCode {
    let Some(args) = Args::parse(args) else {
        eprintln!("usage: {USAGE}");
        return ExitCode::from(2);
    };
    let cases = match discover(&args.dir) {
        Ok(cases) => cases,
        Err(e) => {
            eprintln!("{}: {e}", args.dir.display());
            return ExitCode::FAILURE;
        }
    };
    let cases: Vec<Case> =
        cases.into_iter().filter(|c| args.only.as_deref().is_none_or(|only| c.id().contains(only))).collect();
    if cases.is_empty() {
        eprintln!("{}: no problems found", args.dir.display());
        return ExitCode::FAILURE;
    }
    let peers_path = args.dir.join("PEERS.md");
    let best_known = match std::fs::read_to_string(&peers_path) {
        Ok(text) => BestKnown::parse(&text),
        Err(e) => {
            eprintln!("{}: {e} (no best-known figures)", peers_path.display());
            BestKnown::default()
        }
    };
    let kairos = if args.peers { find_kairos() } else { None };
    let work = std::env::temp_dir().join(format!("gotcha-bench-{}", std::process::id()));
    if kairos.is_some()
        && let Err(e) = std::fs::create_dir_all(&work)
    {
        eprintln!("{}: {e}", work.display());
        return ExitCode::FAILURE;
    }
    match (&kairos, args.peers) {
        (Some(k), _) => eprintln!("peer: {} (first plan, {PEER_TIMEOUT_S} s, 1 thread)", k.display()),
        (None, true) => eprintln!("peer: no kairos on PATH or at .venv/bin/kairos; peers skipped"),
        (None, false) => {}
    }
    let mut scratch: Box<Validator> = crate::boxed();
    let mut rows = Vec::with_capacity(cases.len());
    println!("{}", header());
    for case in cases {
        let (ours, memory) = run_ours(&case, args.time_limit, &mut scratch);
        let kairos = kairos.as_deref().map(|k| run_kairos(k, &case, &work, &mut scratch));
        let best_known = best_known.get(&case.suite, &case.name);
        let row = Row { case, ours, best_known, kairos, memory };
        println!("{}", row.line());
        let _ = std::io::stdout().flush();
        rows.push(row);
    }
    if kairos.is_some() {
        let _ = std::fs::remove_dir_all(&work);
    }
    print!("{}", summary(&rows, args.time_limit, kairos.is_some()));
    if rows.iter().any(|r| r.ours.invalid) { ExitCode::FAILURE } else { ExitCode::SUCCESS }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;

    fn bench_dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/bench")
    }

    fn fixed(s: &str) -> Fixed {
        Fixed::parse(s).unwrap()
    }

    fn known(s: &str) -> Known {
        Known::parse(s).unwrap()
    }

    #[test]
    fn reads_best_known_from_peers() {
        let text = std::fs::read_to_string(bench_dir().join("PEERS.md")).unwrap();
        let best = BestKnown::parse(&text);
        assert_eq!(best.suites.len(), 4);
        assert!(best.suites.values().all(|v| v.len() == 20));
        assert_eq!(best.get("rovers-time-simple", "instance-1").map(|k| k.value), Some(fixed("57.01")));
        assert_eq!(best.get("rovers-time", "instance-6").map(|k| k.value), Some(fixed("219.10")));
        assert_eq!(best.get("satellite-time", "instance-20").map(|k| k.value), Some(fixed("229.61")));
        assert_eq!(best.get("satellite-time-simple", "instance-3").map(|k| k.value), Some(fixed("29")));
        assert_eq!(best.get("satellite-time", "instance-21"), None);
        assert_eq!(best.get("satellite-time", "instance-0"), None);
        assert_eq!(best.get("gotcha", "p00-seed").map(|k| k.value), Some(fixed("119")));
        assert_eq!(best.get("rovers-time-simple", "instance-1").map(|k| k.decimals), Some(2));
        assert_eq!(best.get("gotcha", "p00-seed-hard").map(|k| k.value), Some(fixed("97")));
        assert_eq!(best.get("gotcha", "p01-g5").map(|k| k.value), Some(fixed("342")));
        assert_eq!(best.get("gotcha", "p01-g5-hard").map(|k| k.value), Some(fixed("219")));
        // The planners table is not a best-known row.
        assert_eq!(best.problems.len(), 4, "{:?}", best.problems);
    }

    #[test]
    fn compares_after_rounding_to_two_decimals() {
        assert_eq!(hundredths(fixed("53.005")), 5301);
        assert_eq!(hundredths(fixed("53.004999")), 5300);
        assert_eq!(hundredths(fixed("53.006")), 5301);
        assert_eq!(hundredths(fixed("119")), 11900);
        assert_eq!(hundredths(fixed("-0.005")), -1);
        // The IPC figures have 2 decimals.
        assert!(at_or_below(fixed("53.006"), known("53.01")));
        assert!(at_or_below(fixed("57.0149"), known("57.01")));
        assert!(!at_or_below(fixed("57.015"), known("57.01")));
        assert!(at_or_below(fixed("41.004"), known("41.00")));
        assert!(!at_or_below(fixed("41.005"), known("41.00")));
        // The GOTCHA table gives whole numbers: compare at that precision.
        assert_eq!(known("119"), Known { value: fixed("119"), decimals: 0 });
        assert!(at_or_below(fixed("219.006"), known("219")));
        assert!(at_or_below(fixed("119.4"), known("119")));
        assert!(!at_or_below(fixed("119.5"), known("119")));
        assert!(!at_or_below(fixed("120"), known("119")));
        assert_eq!(known("219.10").to_string(), "219.10");
        assert_eq!(known("97").to_string(), "97");
    }

    #[test]
    fn discovers_the_84_problems_in_order() {
        let cases = discover(&bench_dir()).unwrap();
        assert_eq!(cases.len(), 84);
        let first = cases.iter().find(|c| c.suite == "rovers-time").unwrap();
        assert_eq!(first.name, "instance-1");
        let names: Vec<&str> = cases.iter().filter(|c| c.suite == "satellite-time").map(|c| c.instance()).collect();
        let expected: Vec<String> = (1..=20).map(|n| n.to_string()).collect();
        assert_eq!(names, expected);
        let gotcha: Vec<&str> = cases.iter().filter(|c| c.suite == "gotcha").map(|c| c.name.as_str()).collect();
        assert_eq!(gotcha, ["p00-seed", "p00-seed-hard", "p01-g5", "p01-g5-hard"]);
        assert!(cases.iter().filter(|c| c.suite == "gotcha").all(|c| c.domain.ends_with("gotcha/domain.pddl")));
    }

    #[test]
    fn reads_the_default_profile_from_the_budget() {
        let (planner, task) = default_profile_memory(MEMORY_BUDGET).unwrap();
        assert!(planner > 0 && task > 0);
    }
}
