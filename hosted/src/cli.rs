//! The `gotcha` command line: its subcommands, their arguments and help texts (main.rs carries them out).

use crate::bench;
use clap::{Parser, Subcommand};
use std::time::Duration;

/// gotcha: the controller's ground and lab tool
#[derive(Debug, Parser)]
#[command(name = "gotcha", version)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// What `gotcha` is asked to do.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Parse PDDL and print a summary, or the error with its file:line:col
    Check {
        /// The PDDL domain file
        domain: String,
        /// A PDDL problem file of that domain: parsed and grounded too
        problem: Option<String>,
    },
    /// Plan and print the plan in IPC format with its metric, once the independent validator accepts it
    Plan(Plan),
    /// Check a plan in IPC format as VAL does (-t 0.001) and print its makespan, metric and violated
    /// preferences, or why it is invalid
    Validate {
        /// The PDDL domain file
        domain: String,
        /// The PDDL problem file
        problem: String,
        /// The plan, in IPC format (`0.000: (action args) [duration]` per line)
        plan: String,
    },
    /// Run a scenario file on the simulated rover, printing its progress and each adopted plan
    Run(Run),
    /// Serve a scenario's simulated rover as ROS 2 nodes (the topics of domains/rover/ros2.txt) for
    /// `gotcha run --ros2`, printing what the rover does
    SimNode(SimNode),
    /// Plan and validate every benchmark problem, run Kairos too if installed, and print the table and the
    /// summary against PEERS.md
    Bench(bench::Args),
    /// Run one generated mission per seed (map, goals, windows, telecommand files, faults) and check
    /// invariants on each; one JSON line per mission and a summary by fault class
    Campaign(Campaign),
    /// Seal and check telecommand files, make keys
    #[command(subcommand)]
    Tc(Tc),
    /// Print the shell completion script of gotcha for SHELL
    Completions {
        /// The shell the script is for
        shell: clap_complete::Shell,
    },
}

/// `gotcha tc`'s subcommands.
#[derive(Debug, Subcommand)]
pub enum Tc {
    /// Seal FILE for uplink: with --key, its header names the key and its trailer is the HMAC-SHA256
    /// under it; without, a CRC32 trailer (taken only by a rover without keys: the laboratory)
    Seal {
        /// The telecommand file (header and telecommands; a trailer it has is replaced)
        file: std::path::PathBuf,
        /// The key file (KEY ID SECRET lines) holding the key to seal with
        #[arg(long, value_name = "KEYFILE")]
        key: Option<std::path::PathBuf>,
        /// The key of KEYFILE to seal with (default: its only key not revoked)
        #[arg(long, value_name = "ID", requires = "key")]
        id: Option<u16>,
        /// Write the sealed file to OUT instead of standard output
        #[arg(long, short, value_name = "OUT")]
        out: Option<std::path::PathBuf>,
    },
    /// Check FILE as a rover provisioned with the keys of KEYFILE would (without --key: a rover that
    /// takes CRC files); exits 1 with the line and reason when it would reject it
    Check {
        /// The telecommand file
        file: std::path::PathBuf,
        /// The key file the rover is provisioned with
        #[arg(long, value_name = "KEYFILE")]
        key: Option<std::path::PathBuf>,
    },
    /// Print a key file line (KEY ID SECRET) with a fresh random 256-bit secret
    Keygen {
        /// The key id
        #[arg(long)]
        id: u16,
    },
}

/// `gotcha plan`'s arguments.
#[derive(Debug, clap::Args)]
pub struct Plan {
    /// The PDDL domain file
    pub domain: String,
    /// The PDDL problem file
    pub problem: String,
    /// Improve the metric until S seconds have passed
    #[arg(long = "time-limit", value_name = "S", default_value = "10", value_parser = seconds)]
    pub time_limit: Duration,
    /// Stop at the first plan instead of improving it
    #[arg(long)]
    pub first: bool,
    /// Print search progress to stderr
    #[arg(long)]
    pub trace: bool,
    /// With a mapping of actions to timelines (e.g. domains/rover/timelines.txt), also print the flexible
    /// timeline plan
    #[arg(long, value_name = "MAPFILE")]
    pub timelines: Option<String>,
}

/// `gotcha run`'s arguments.
#[derive(Debug, clap::Args)]
pub struct Run {
    /// The scenario file (domains/rover/scenarios/*.toml); default the seed mission: the paper's 7x7 grid,
    /// G1 hard, G2 soft
    pub scenario: Option<String>,
    /// Take telecommand files from DIR/inbox/ and downlink to DIR/downlink/, instead of writing the telemetry,
    /// plans and Gantt chart to target/gotcha-run/
    #[arg(long, value_name = "DIR")]
    pub uplink: Option<String>,
    /// Simulated seconds per wall second (default: as fast as it goes, 10 with an uplink folder, 20 with
    /// --ros2)
    #[arg(long, value_name = "X", value_parser = positive)]
    pub speed: Option<f64>,
    /// Reach the rover's devices over ROS 2, as nodes in another process (`gotcha sim-node`, or the
    /// rover's own), on the topics of domains/rover/ros2.txt
    #[arg(long)]
    pub ros2: bool,
    /// The DDS domain of --ros2 (default: ROS_DOMAIN_ID, else 0)
    #[arg(long, value_name = "ID", requires = "ros2", value_parser = crate::ros2::domain_id)]
    pub domain: Option<u16>,
    /// Print only the outcome, not the progress and the plans
    #[arg(long)]
    pub quiet: bool,
    /// Evaluate every external function exactly for every tuple of the problem, without sufficient
    /// planning (the model's `estimate` rules), to compare
    #[arg(long)]
    pub eager: bool,
}

/// `gotcha sim-node`'s arguments.
#[derive(Debug, clap::Args)]
pub struct SimNode {
    /// The scenario file whose rover to serve (its map, start, battery, windows and faults); default the
    /// seed mission's
    pub scenario: Option<String>,
    /// The DDS domain (default: ROS_DOMAIN_ID, else 0)
    #[arg(long, value_name = "ID", value_parser = crate::ros2::domain_id)]
    pub domain: Option<u16>,
    /// Stop after S seconds of wall time (default: serve until interrupted)
    #[arg(long, value_name = "S", value_parser = seconds)]
    pub seconds: Option<Duration>,
}

/// `gotcha campaign`'s arguments.
#[derive(Debug, clap::Args)]
pub struct Campaign {
    /// The seeds, inclusive: `0..199` runs 200 missions, `7..7` (or `7`) replays seed 7
    #[arg(long, value_name = "A..B", value_parser = seed_range, required_unless_present_any = ["merge", "worker"])]
    pub seeds: Option<(u64, u64)>,
    /// Missions run at once, each worker a child process of this binary
    #[arg(long, value_name = "N", default_value = "1")]
    pub jobs: usize,
    /// Write one JSON line per mission to FILE
    #[arg(long, value_name = "FILE")]
    pub out: Option<std::path::PathBuf>,
    /// Print each mission's line to stderr as it ends; with one seed, first its mission and whole log
    #[arg(long)]
    pub verbose: bool,
    /// Print the combined summary of these --out files instead of running missions
    #[arg(long, value_name = "FILES", num_args = 1.., conflicts_with = "seeds")]
    pub merge: Vec<std::path::PathBuf>,
    /// Internal: run the seeds read from stdin, one JSON line each to stdout
    #[arg(long, hide = true)]
    pub worker: bool,
}

/// `A..B` (inclusive, A <= B) or `N` (`N..N`).
///
/// # Errors
/// Why `text` is not one.
pub fn seed_range(text: &str) -> Result<(u64, u64), String> {
    let number = |t: &str| t.trim().parse::<u64>().map_err(|e| format!("'{t}' is not a seed: {e}"));
    let (first, last) = match text.split_once("..") {
        Some((a, b)) => (number(a)?, number(b)?),
        None => (number(text)?, number(text)?),
    };
    if first > last {
        return Err(format!("'{text}': the first seed is after the last"));
    }
    Ok((first, last))
}

/// A number above zero (and finite).
///
/// # Errors
/// Why `text` is not one.
pub fn positive(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(x) if x > 0.0 && x.is_finite() => Ok(x),
        Ok(_) => Err(format!("'{text}' is not above zero")),
        Err(e) => Err(format!("'{text}' is not a number: {e}")),
    }
}

/// A duration in seconds, above zero.
///
/// # Errors
/// Why `text` is not one.
pub fn seconds(text: &str) -> Result<Duration, String> {
    positive(text).and_then(|s| Duration::try_from_secs_f64(s).map_err(|e| format!("'{text}' seconds: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn the_command_line_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn options_and_defaults() {
        let plan = |args: &[&str]| match Cli::try_parse_from(args).map(|c| c.command) {
            Ok(Command::Plan(p)) => Some(p),
            _ => None,
        };
        let p = plan(&["gotcha", "plan", "d.pddl", "p.pddl"]).unwrap_or_else(|| panic!("plan did not parse"));
        assert_eq!((p.time_limit, p.first, p.trace, p.timelines), (Duration::from_secs(10), false, false, None));
        let p = plan(&["gotcha", "plan", "d", "p", "--time-limit", "0.5", "--first", "--timelines", "m.txt"]);
        let p = p.unwrap_or_else(|| panic!("plan with options did not parse"));
        assert_eq!((p.time_limit, p.first, p.timelines.as_deref()), (Duration::from_millis(500), true, Some("m.txt")));
        for bad in ["0", "-1", "inf", "x"] {
            assert!(plan(&["gotcha", "plan", "d", "p", "--time-limit", bad]).is_none(), "--time-limit {bad}");
        }
        match Cli::try_parse_from(["gotcha", "bench"]).map(|c| c.command) {
            Ok(Command::Bench(b)) => {
                assert_eq!(
                    (b.time_limit, b.dir.to_str(), b.only, b.peers),
                    (Duration::from_secs(1), Some("tests/bench"), None, true)
                );
            }
            other => panic!("bench: {other:?}"),
        }
        match Cli::try_parse_from(["gotcha", "bench", "--no-peers", "--only", "rovers-time/"]).map(|c| c.command) {
            Ok(Command::Bench(b)) => assert_eq!((b.only.as_deref(), b.peers), (Some("rovers-time/"), false)),
            other => panic!("bench: {other:?}"),
        }
        match Cli::try_parse_from(["gotcha", "run", "s.toml", "--speed", "4", "--quiet"]).map(|c| c.command) {
            Ok(Command::Run(r)) => {
                assert_eq!(
                    (r.scenario.as_deref(), r.uplink, r.speed, r.quiet),
                    (Some("s.toml"), None, Some(4.0), true)
                );
            }
            other => panic!("run: {other:?}"),
        }
        assert!(Cli::try_parse_from(["gotcha", "run", "a.toml", "b.toml"]).is_err(), "one scenario at most");
        assert!(Cli::try_parse_from(["gotcha", "run", "--speed", "0"]).is_err());
        assert!(Cli::try_parse_from(["gotcha", "check"]).is_err(), "check needs a domain");
        match Cli::try_parse_from(["gotcha", "tc", "seal", "f.tc", "--key", "k.keys", "--id", "2", "-o", "s.tc"]) {
            Ok(Cli { command: Command::Tc(Tc::Seal { id: Some(2), out: Some(_), key: Some(_), .. }) }) => {}
            other => panic!("tc seal: {other:?}"),
        }
        assert!(Cli::try_parse_from(["gotcha", "tc", "seal", "f.tc", "--id", "2"]).is_err(), "--id needs --key");
        assert!(Cli::try_parse_from(["gotcha", "tc", "keygen"]).is_err(), "keygen needs --id");
    }
}
