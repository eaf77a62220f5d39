//! The benchmark problems: where they are found under the bench directory, and their files read and parsed.

use gotcha_core::pddl::{Domain, Problem};
use std::path::{Path, PathBuf};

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

/// A problem's domain and problem files, read.
pub(super) struct Sources {
    domain: String,
    problem: String,
}

impl Sources {
    pub(super) fn read(case: &Case) -> Result<Sources, String> {
        let read = |p: &Path| std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()));
        Ok(Sources { domain: read(&case.domain)?, problem: read(&case.problem)? })
    }

    pub(super) fn parse<'s>(&'s self, case: &Case) -> Result<(Box<Domain<'s>>, Box<Problem<'s>>), String> {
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

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;

    fn bench_dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/bench")
    }

    #[test]
    fn discovers_the_121_problems_in_order() {
        let cases = discover(&bench_dir()).unwrap();
        // 80 IPC-2002, 6 GOTCHA, 35 IPC-2008 (seven domains, five instances each).
        assert_eq!(cases.len(), 121);
        let suites_2008 = cases.iter().filter(|c| c.domain.to_string_lossy().contains("ipc2008")).count();
        assert_eq!(suites_2008, 35);
        let first = cases.iter().find(|c| c.suite == "rovers-time").unwrap();
        assert_eq!(first.name, "instance-1");
        let names: Vec<&str> = cases.iter().filter(|c| c.suite == "satellite-time").map(|c| c.instance()).collect();
        let expected: Vec<String> = (1..=20).map(|n| n.to_string()).collect();
        assert_eq!(names, expected);
        let gotcha: Vec<&str> = cases.iter().filter(|c| c.suite == "gotcha").map(|c| c.name.as_str()).collect();
        assert_eq!(gotcha, ["p00-seed", "p00-seed-hard", "p01-g5", "p01-g5-hard", "p02-g10", "p03-g20"]);
        assert!(cases.iter().filter(|c| c.suite == "gotcha").all(|c| c.domain.ends_with("gotcha/domain.pddl")));
    }
}
