//! `gotcha bench`: every benchmark problem, planned, validated and compared with `PEERS.md` and a peer.
//!
//! For each problem under the bench directory (`ipc2002/<suite>/domain.pddl` with
//! `instances/instance-N.pddl`, and `gotcha/domain.pddl` with the problem files beside it) it parses, runs
//! [`crate::planning::run`] improving the metric until the time limit, and checks the best plan with the
//! independent validator ([`crate::planning::validated`]): a plan the validator rejects counts as not
//! solved and is reported on stderr with the reason and the plan. The metric shown is the validator's. Times
//! include parsing (microseconds), so that they compare with a peer's process wall time.
//!
//! With Kairos installed (`kairos` on `PATH`, or `.venv/bin/kairos`) each problem is then given to it as
//! `PEERS.md` does (first plan, 60 s, one thread) and its plan goes through the same reader and validator.
//!
//! Its parts: [`problems`] finds and reads them, [`ours`] and [`kairos`] run the two planners, [`peers`]
//! reads `PEERS.md`, [`report`] prints the table and the summary.

mod kairos;
mod ours;
mod peers;
mod problems;
mod report;

pub use kairos::find_kairos;
pub use peers::{BestKnown, Known, at_or_below, hundredths, rounded};
pub use problems::{Case, discover};
pub use report::{Outcome, Row, default_profile_memory, header, peak_rss, summary};

use gotcha_core::plan::validate::Validator;
use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// What `gotcha bench` was asked to do.
#[derive(Clone, Debug, clap::Args)]
pub struct Args {
    /// Our planner's time limit per problem, in seconds
    #[arg(long = "time-limit", value_name = "S", default_value = "1", value_parser = crate::cli::seconds)]
    pub time_limit: Duration,
    /// The bench directory: each directory under it with a domain.pddl is a suite
    #[arg(long = "bench", value_name = "DIR", default_value = "tests/bench")]
    pub dir: PathBuf,
    /// Only the problems whose suite/name contains SUBSTRING
    #[arg(long, value_name = "SUBSTRING")]
    pub only: Option<String>,
    /// Do not run Kairos, even when it is installed
    #[arg(long = "no-peers", action = clap::ArgAction::SetFalse)]
    pub peers: bool,
}

/// `gotcha bench`: the table, one row per problem as it is done, then the summary. Exit status 1 if a
/// plan of ours failed validation.
pub fn run(args: &Args) -> ExitCode {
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
        (Some(k), _) => eprintln!("peer: {} (first plan, {} s, 1 thread)", k.display(), kairos::TIMEOUT_S),
        (None, true) => eprintln!("peer: no kairos on PATH or at .venv/bin/kairos; peers skipped"),
        (None, false) => {}
    }
    let mut scratch: Box<Validator> = crate::boxed();
    let mut rows = Vec::with_capacity(cases.len());
    println!("{}", header());
    for case in cases {
        let (ours, memory) = ours::run(&case, args.time_limit, &mut scratch);
        let kairos = kairos.as_deref().map(|k| kairos::run(k, &case, &work, &mut scratch));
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
