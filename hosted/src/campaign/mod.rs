//! `gotcha campaign`: one generated mission per seed ([`generate`]), each checked by invariants that need
//! no expected result ([`check`]), run by worker child processes so that a panic (the workspace aborts
//! on panic) is a violation of its seed, not the end of the campaign; one JSON line per mission and a
//! summary by fault class.

pub mod check;
pub mod generate;

use crate::cli;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Write};
use std::process::{ChildStdin, ChildStdout, Command, ExitCode, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

/// One mission's result: what was generated, what came of it, what was violated.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Line {
    pub seed: u64,
    /// Width, height.
    pub map: (i64, i64),
    /// Goals generated (posted directly or in E4 files), of which hard.
    pub goals: usize,
    pub hard: usize,
    /// Telecommand files uplinked, of which rejected on board.
    pub files: usize,
    pub rejected: usize,
    /// The faults' classes, in the scenario's order, then `Reset` for each processor reset.
    pub faults: Vec<String>,
    /// The generator's simple bound says the hard goals can be achieved.
    pub recoverable: bool,
    /// Mission goals achieved, of how many (hard, soft).
    pub hard_achieved: (usize, usize),
    pub soft_achieved: (usize, usize),
    pub battery: i64,
    /// The autonomy level at the end.
    pub level: String,
    pub replans: usize,
    /// The capacities that ran out on board (`CapacityExceeded` events), by limit name.
    pub capacity: Vec<String>,
    /// `ProblemError` events: the Planning Reactor could not write or ground a problem (a capacity).
    pub problem_errors: usize,
    /// Restarts from a checkpoint after a reset (`Restored` events).
    #[serde(default)]
    pub restored: usize,
    /// Violations of invariants 1 to 8, each `N: what`.
    pub violations: Vec<String>,
    /// Recoverable, yet a hard goal was not achieved.
    pub hard_missed_recoverable: bool,
    pub worst_tick_ms: f64,
}

/// Runs the campaign, or a worker, or merges, as `args` says.
pub fn run(args: &cli::Campaign) -> ExitCode {
    if args.worker {
        return worker();
    }
    let lines = if args.merge.is_empty() {
        let Some((first, last)) = args.seeds else {
            eprintln!("campaign: --seeds A..B or --merge FILES");
            return ExitCode::FAILURE;
        };
        if args.verbose && first == last {
            eprint!("{}", check::story(first));
        }
        let lines = match parent(first, last, args.jobs.max(1), args.verbose) {
            Ok(lines) => lines,
            Err(e) => {
                eprintln!("campaign: {e}");
                return ExitCode::FAILURE;
            }
        };
        if let Some(out) = &args.out {
            let text: String = lines.iter().map(|l| format!("{}\n", json(l))).collect();
            if let Err(e) = std::fs::write(out, text) {
                eprintln!("{}: {e}", out.display());
                return ExitCode::FAILURE;
            }
        }
        lines
    } else {
        let mut lines = Vec::new();
        for path in &args.merge {
            match read_lines(path) {
                Ok(mut l) => lines.append(&mut l),
                Err(e) => {
                    eprintln!("{}: {e}", path.display());
                    return ExitCode::FAILURE;
                }
            }
        }
        lines
    };
    print!("{}", summary(&lines));
    for l in lines.iter().filter(|l| !l.violations.is_empty()) {
        println!("seed {}: {}", l.seed, l.violations.join("; "));
    }
    let missed: Vec<String> = lines.iter().filter(|l| l.hard_missed_recoverable).map(|l| l.seed.to_string()).collect();
    if !missed.is_empty() {
        println!("hard goal missed (recoverable), {} seeds: {}", missed.len(), missed.join(" "));
    }
    if lines.iter().any(|l| !l.violations.is_empty()) { ExitCode::FAILURE } else { ExitCode::SUCCESS }
}

fn json(line: &Line) -> String {
    serde_json::to_string(line).unwrap_or_default()
}

/// The lines of a `--out` file.
///
/// # Errors
/// The file cannot be read, or a line is not a mission's.
pub fn read_lines(path: &std::path::Path) -> Result<Vec<Line>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(n, l)| serde_json::from_str(l).map_err(|e| format!("line {}: {e}", n + 1)))
        .collect()
}

/// The seed the worker is running, for its panic hook.
static CURRENT: AtomicU64 = AtomicU64::new(0);

/// Reads seeds from stdin, one a line, and writes each mission's [`Line`] to stdout. A panic writes
/// the seed's line with the panic as violation 1 before the process aborts.
fn worker() -> ExitCode {
    std::panic::set_hook(Box::new(|info| {
        let seed = CURRENT.load(Ordering::SeqCst);
        let line = Line { seed, violations: vec![format!("1: panic: {info}")], ..Line::default() };
        let mut out = std::io::stdout().lock();
        let _ = writeln!(out, "{}", json(&line));
        let _ = out.flush();
    }));
    let stdin = std::io::stdin();
    for text in stdin.lock().lines() {
        let Ok(seed) = text.unwrap_or_default().trim().parse::<u64>() else { return ExitCode::FAILURE };
        CURRENT.store(seed, Ordering::SeqCst);
        let line = check::mission(seed);
        let mut out = std::io::stdout().lock();
        if writeln!(out, "{}", json(&line)).and_then(|()| out.flush()).is_err() {
            return ExitCode::FAILURE;
        }
    }
    ExitCode::SUCCESS
}

/// A worker child process of this binary.
struct Worker {
    child: std::process::Child,
    stdin: ChildStdin,
    stdout: BufReader<ChildStdout>,
}

impl Worker {
    fn spawn() -> Result<Worker, String> {
        let exe = std::env::current_exe().map_err(|e| format!("this binary: {e}"))?;
        let mut child = Command::new(exe)
            .args(["campaign", "--worker"])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| format!("a worker: {e}"))?;
        let (Some(stdin), Some(stdout)) = (child.stdin.take(), child.stdout.take()) else {
            return Err("a worker without pipes".into());
        };
        Ok(Worker { child, stdin, stdout: BufReader::new(stdout) })
    }

    /// The seed's line, or why the worker gave none (it then is dead).
    fn mission(&mut self, seed: u64) -> Result<Line, String> {
        writeln!(self.stdin, "{seed}").and_then(|()| self.stdin.flush()).map_err(|e| e.to_string())?;
        let mut text = String::new();
        self.stdout.read_line(&mut text).map_err(|e| e.to_string())?;
        if text.is_empty() {
            let status = self.child.wait().map(|s| s.to_string()).unwrap_or_else(|e| e.to_string());
            return Err(format!("worker died ({status})"));
        }
        let line: Line = serde_json::from_str(&text).map_err(|e| format!("worker wrote {text:?}: {e}"))?;
        if line.violations.iter().any(|v| v.starts_with("1: panic")) {
            let _ = self.child.wait();
            return Err(line.violations.join("; "));
        }
        Ok(line)
    }
}

/// Seeds `first..=last` on `jobs` workers; a worker that dies is replaced.
fn parent(first: u64, last: u64, jobs: usize, verbose: bool) -> Result<Vec<Line>, String> {
    let next = AtomicU64::new(first);
    let done = AtomicUsize::new(0);
    let lines = Mutex::new(Vec::new());
    let error = Mutex::new(None);
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                let mut worker = None;
                loop {
                    let seed = next.fetch_add(1, Ordering::SeqCst);
                    if seed > last {
                        break;
                    }
                    if worker.is_none() {
                        match Worker::spawn() {
                            Ok(w) => worker = Some(w),
                            Err(e) => {
                                *error.lock().unwrap_or_else(std::sync::PoisonError::into_inner) = Some(e);
                                break;
                            }
                        }
                    }
                    let Some(w) = worker.as_mut() else { break };
                    let line = w.mission(seed).unwrap_or_else(|e| {
                        worker = None;
                        Line { seed, violations: vec![format!("1: {e}")], ..Line::default() }
                    });
                    let n = done.fetch_add(1, Ordering::SeqCst) + 1;
                    if verbose {
                        eprintln!("[{n}] {}", json(&line));
                    }
                    lines.lock().unwrap_or_else(std::sync::PoisonError::into_inner).push(line);
                }
                if let Some(mut w) = worker {
                    drop(w.stdin);
                    let _ = w.child.wait();
                }
            });
        }
    });
    if let Some(e) = error.into_inner().unwrap_or_else(std::sync::PoisonError::into_inner) {
        return Err(e);
    }
    let mut lines = lines.into_inner().unwrap_or_else(std::sync::PoisonError::into_inner);
    lines.sort_by_key(|l| l.seed);
    Ok(lines)
}

/// One summary row's sums.
#[derive(Default)]
struct Row {
    missions: usize,
    hard: (usize, usize),
    soft: (usize, usize),
    replans: usize,
    violations: usize,
    missed: usize,
    worst_ms: f64,
}

impl Row {
    fn add(&mut self, l: &Line) {
        self.missions += 1;
        self.hard = (self.hard.0 + l.hard_achieved.0, self.hard.1 + l.hard_achieved.1);
        self.soft = (self.soft.0 + l.soft_achieved.0, self.soft.1 + l.soft_achieved.1);
        self.replans += l.replans;
        self.violations += usize::from(!l.violations.is_empty());
        self.missed += usize::from(l.hard_missed_recoverable);
        self.worst_ms = self.worst_ms.max(l.worst_tick_ms);
    }
}

/// The table by fault class (a mission counts in the row of each class it has; `none`: no fault), and
/// the total.
pub fn summary(lines: &[Line]) -> String {
    let mut rows: BTreeMap<String, Row> = BTreeMap::new();
    let mut all = Row::default();
    for l in lines {
        let mut classes: Vec<&str> = l.faults.iter().map(String::as_str).collect();
        classes.sort_unstable();
        classes.dedup();
        if classes.is_empty() {
            classes.push("none");
        }
        for c in classes {
            rows.entry(c.to_string()).or_default().add(l);
        }
        all.add(l);
    }
    let mut out = format!(
        "{:<12} {:>8} {:>13} {:>13} {:>8} {:>10} {:>12} {:>13}\n",
        "fault", "missions", "hard ach.", "soft ach.", "replans", "violations", "hard missed", "worst tick ms"
    );
    let ratio = |(a, n): (usize, usize)| format!("{a}/{n}");
    for (name, r) in rows.iter().chain([(&"all".to_string(), &all)]) {
        out.push_str(&format!(
            "{name:<12} {:>8} {:>13} {:>13} {:>8} {:>10} {:>12} {:>13.1}\n",
            r.missions,
            ratio(r.hard),
            ratio(r.soft),
            r.replans,
            r.violations,
            r.missed,
            r.worst_ms
        ));
    }
    out
}
