//! The peer: Kairos run on one problem as `PEERS.md` runs it, its plan read and validated as ours are.

use super::problems::{Case, Sources};
use super::report::Outcome;
use crate::planning;
use gotcha_core::plan::Plan;
use gotcha_core::plan::validate::Validator;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Kairos's own time limit, as in `PEERS.md`.
pub(super) const TIMEOUT_S: u64 = 60;
/// Kairos is killed if it overruns its own limit by this much.
const GRACE: Duration = Duration::from_secs(30);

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
pub(super) fn run(kairos: &Path, case: &Case, work: &Path, scratch: &mut Validator) -> Outcome {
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
        .args(["--timeout", &TIMEOUT_S.to_string(), "--threads", "1", "--no-anytime", "--output"])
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
    let cap = Duration::from_secs(TIMEOUT_S) + GRACE;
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
    match planning::validated(&domain, &problem, &plan, scratch) {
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
