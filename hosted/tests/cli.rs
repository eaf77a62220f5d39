//! The `gotcha` binary as a user runs it: its exit codes, help, completions and error messages.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use gotcha_core::limits::Limit;
use gotcha_core::pddl::{Domain, Problem};
use gotcha_core::plan::Plan;
use gotcha_core::plan::validate::{Validator, validate};
use std::path::PathBuf;
use std::process::{Command, Output};

/// The repository root, where the commands of the README run.
const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

fn gotcha(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gotcha")).args(args).current_dir(ROOT).output().unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8(bytes.to_vec()).unwrap()
}

/// A fresh directory for one test's files.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gotcha-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn prints_its_version() {
    let out = gotcha(&["--version"]);
    assert_eq!(out.status.code(), Some(0));
    assert_eq!(text(&out.stdout), format!("gotcha {}\n", env!("CARGO_PKG_VERSION")));
}

#[test]
fn each_subcommand_has_its_help() {
    let out = gotcha(&["plan", "--help"]);
    assert_eq!(out.status.code(), Some(0));
    let help = text(&out.stdout);
    for option in ["--time-limit <S>", "[default: 10]", "--first", "--trace", "--timelines <MAPFILE>", "<DOMAIN>"] {
        assert!(help.contains(option), "plan --help lacks {option}:\n{help}");
    }
    let help = text(&gotcha(&["bench", "--help"]).stdout);
    for option in
        ["--time-limit <S>", "[default: 1]", "--bench <DIR>", "[default: tests/bench]", "--only", "--no-peers"]
    {
        assert!(help.contains(option), "bench --help lacks {option}:\n{help}");
    }
    let help = text(&gotcha(&["run", "--help"]).stdout);
    for option in ["[SCENARIO]", "--uplink <DIR>", "--speed <X>", "--quiet", "--ros2", "--domain <ID>"] {
        assert!(help.contains(option), "run --help lacks {option}:\n{help}");
    }
}

#[test]
fn prints_a_bash_completion_script() {
    let out = gotcha(&["completions", "bash"]);
    assert_eq!(out.status.code(), Some(0));
    let script = text(&out.stdout);
    assert!(script.contains("complete -F _gotcha"), "{script}");
    for sub in ["check", "plan", "validate", "run", "sim-node", "bench", "completions"] {
        assert!(script.contains(&format!("gotcha,{sub})")), "no completion for {sub}:\n{script}");
    }
    assert!(script.contains("--time-limit"), "{script}");
}

#[test]
fn bad_usage_exits_2_with_the_reason() {
    let out = gotcha(&["plan", "domain.pddl", "problem.pddl", "--time-limt", "3"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("unexpected argument '--time-limt'"), "{}", text(&out.stderr));
    let out = gotcha(&["plan", "domain.pddl", "problem.pddl", "--time-limit", "0"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("'0' is not above zero"), "{}", text(&out.stderr));
    assert_eq!(gotcha(&[]).status.code(), Some(2));
    assert_eq!(gotcha(&["frobnicate"]).status.code(), Some(2));
}

#[test]
fn check_points_at_the_error_in_a_tab_indented_file() {
    let dir = scratch("check");
    let path = dir.join("domain.pddl");
    let src = "(define (domain d)\n\t(:predicates (p ?x))\n\t(:action a\n\t\t:parameters (?x)\n\t\t:effect\t(and (p ?x) (robot_at ?x))))\n";
    std::fs::write(&path, src).unwrap();
    let out = gotcha(&["check", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines[0], format!("{}:5:24: error: undeclared predicate, found 'robot_at'", path.display()), "{err}");
    let source = lines[2].strip_prefix("5 | ").expect(&err);
    let carets = lines[3].strip_prefix("  | ").expect(&err);
    assert_eq!(carets.find('^'), source.find("robot_at"), "the caret is not under the token:\n{err}");
    assert_eq!(carets.trim(), "^^^^^^^^", "{err}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_grounding_capacity_error_is_a_sentence_with_the_limit_and_its_value() {
    let dir = scratch("ground");
    // Every pair of objects is a reachable fact, and every pairing serves the goal: more pairs than the
    // profile's facts.
    let n = (Limit::Facts.capacity() as f64).sqrt() as usize + 1;
    let domain =
        "(define (domain pairs) (:requirements :typing) (:types thing) (:predicates (paired ?a ?b - thing) (done))
  (:action pair :parameters (?a ?b - thing) :precondition () :effect (and (paired ?a ?b) (done))))";
    let objects: Vec<String> = (0..n).map(|i| format!("o{i}")).collect();
    let problem = format!(
        "(define (problem many) (:domain pairs) (:objects {} - thing) (:init) (:goal (done)))",
        objects.join(" ")
    );
    std::fs::write(dir.join("domain.pddl"), domain).unwrap();
    std::fs::write(dir.join("problem.pddl"), problem).unwrap();
    let (d, p) = (dir.join("domain.pddl"), dir.join("problem.pddl"));
    for command in ["check", "plan"] {
        let out = gotcha(&[command, d.to_str().unwrap(), p.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(1), "{command}");
        let err = text(&out.stderr);
        let sentence = format!(
            "{}: grounding stopped: the task has more ground facts than the profile holds ({})",
            p.display(),
            Limit::Facts
        );
        assert!(err.contains(&sentence), "{command}: expected\n{sentence}\ngot\n{err}");
        assert!(err.contains(Limit::Facts.name()) && err.contains(&Limit::Facts.capacity().to_string()), "{err}");
        assert!(!err.contains("LimitReached"), "{command} printed Debug:\n{err}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn plan_prints_a_plan_the_validator_accepts() {
    let domain_path = "tests/bench/ipc2002/rovers-time/domain.pddl";
    let problem_path = "tests/bench/ipc2002/rovers-time/instances/instance-1.pddl";
    let out = gotcha(&["plan", domain_path, problem_path, "--time-limit", "1"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.lines().any(|l| l.starts_with("; metric ")), "{stdout}");
    let read = |p: &str| std::fs::read_to_string(PathBuf::from(ROOT).join(p)).unwrap();
    let (domain_src, problem_src) = (read(domain_path), read(problem_path));
    let (mut domain, mut problem) = (Box::new(Domain::new()), Box::new(Problem::new()));
    domain.parse(&domain_src).unwrap();
    problem.parse(&problem_src, &domain).unwrap();
    let plan = Plan::parse(&stdout, &domain, &problem).unwrap();
    assert!(!plan.steps.is_empty(), "{stdout}");
    let mut scratch: Box<Validator> = gotcha_hosted::boxed();
    if let Err(e) = validate(&domain, &problem, &plan, &mut scratch) {
        panic!("the printed plan is invalid: {}\n{stdout}", e.display(&domain, &problem, &plan));
    }
}

/// The sim-node process, killed when the test ends, however it ends.
struct Served(std::process::Child);

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn the_seed_mission_runs_across_two_processes_over_ros2() {
    use std::io::Read;
    // A DDS domain of this run's own (tests/ros2.rs takes 100 to 219), away from ROS 2 systems on 0.
    let domain = (220 + std::process::id() % 12).to_string();
    let mut node = Served(
        Command::new(env!("CARGO_BIN_EXE_gotcha"))
            .args(["sim-node", "--domain", &domain, "--seconds", "60"])
            .current_dir(ROOT)
            .stdout(std::process::Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let dir = scratch("ros2");
    let out =
        gotcha(&["run", "--ros2", "--domain", &domain, "--speed", "40", "--quiet", "--uplink", dir.to_str().unwrap()]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains(&format!("functional layer: ROS 2 nodes on DDS domain {domain}")), "{stdout}");
    assert!(stdout.contains("goals achieved: 1 of 1 hard, 1 of 1 soft"), "{stdout}");
    assert!(stdout.contains("rover at w4-5, battery 89"), "{stdout}");
    let _ = node.0.kill();
    let mut served = String::new();
    node.0.stdout.take().unwrap().read_to_string(&mut served).unwrap();
    // What the rover did, on the far side of the middleware.
    for line in [
        "picture f2 taken at w5-2 with the PTU at h55-45",
        "picture f1 taken at w4-5 with the PTU at h35-45",
        "f2 sent to ground",
        "f1 sent to ground",
    ] {
        assert!(served.contains(line), "sim-node did not print {line}:\n{served}");
    }
}
