//! `gotcha`: the controller's ground and lab tool.

use gotcha_core::ground::Grounder;
use gotcha_core::pddl::{Domain, PddlError, Problem};
use gotcha_core::task::Task;
use gotcha_hosted::{check, diagnostic};
use std::process::ExitCode;
use std::time::Instant;

const USAGE: &str = "usage:
  gotcha check DOMAIN [PROBLEM]   parse PDDL and print a summary, or the error with its file:line:col";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    match args.as_slice() {
        ["check", domain] => run_check(domain, None),
        ["check", domain, problem] => run_check(domain, Some(problem)),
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
