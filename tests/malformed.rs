#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]
//! The malformed-PDDL corpus in `malformed/`: every file there has exactly one defect, and says in its
//! first comment lines which error it must produce:
//!
//! ```text
//! ; what this file checks
//! ; domain: ok-domain.pddl            (problem files only: the domain to parse first)
//! ; expect: 12:5: error: undeclared predicate, found 'q'
//! ```
//!
//! The `expect` value is the first line of [`gotcha_hosted::diagnostic::render`] without its `PATH:`.
//! Files without `; expect:` are valid helper domains and must parse cleanly.

use gotcha_core::pddl::{Domain, Problem};
use gotcha_hosted::diagnostic::render;
use std::fs;
use std::path::Path;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/malformed");
/// The corpus must not shrink below this many expectation files.
const MIN_EXPECTATIONS: usize = 30;

/// One `.pddl` file of the corpus.
struct Case {
    name: String,
    src: String,
    /// The header's `; expect:` value; `None` for a helper domain.
    expect: Option<String>,
    /// The header's `; domain:` value: this file is a problem for that helper domain.
    domain: Option<String>,
}

/// The value of `; KEY: value` in the leading comment block of `src` (comment and blank lines only).
fn header(src: &str, key: &str) -> Option<String> {
    src.lines()
        .map(str::trim)
        .take_while(|l| l.is_empty() || l.starts_with(';'))
        .filter_map(|l| l.trim_start_matches(';').trim_start().strip_prefix(key))
        .filter_map(|rest| rest.strip_prefix(':'))
        .map(|v| v.trim().to_string())
        .next()
}

/// Every `*.pddl` file of the corpus, sorted by name.
fn corpus() -> Vec<Case> {
    let mut paths: Vec<_> = fs::read_dir(DIR)
        .unwrap_or_else(|e| panic!("{DIR}: {e}"))
        .map(|entry| entry.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "pddl"))
        .collect();
    paths.sort();
    paths
        .iter()
        .map(|path| {
            let src = fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            Case { expect: header(&src, "expect"), domain: header(&src, "domain"), name, src }
        })
        .collect()
}

fn helper<'c>(cases: &'c [Case], name: &str) -> Option<&'c Case> {
    cases.iter().find(|c| c.name == name && c.expect.is_none())
}

/// Whether a domain holds nothing at all, as after a failed parse.
fn domain_is_empty(d: &Domain<'_>) -> bool {
    d.name.is_empty()
        && d.requirements.0 == 0
        && d.types.is_empty()
        && d.constants.is_empty()
        && d.predicates.is_empty()
        && d.functions.is_empty()
        && d.actions.is_empty()
        && d.params.is_empty()
        && d.terms.is_empty()
        && d.conditions.is_empty()
        && d.effects.is_empty()
        && d.exprs.is_empty()
}

/// Whether a problem holds nothing at all, as after a failed parse.
fn problem_is_empty(p: &Problem<'_>) -> bool {
    p.name.is_empty()
        && p.domain_name.is_empty()
        && p.requirements.0 == 0
        && p.first_object == 0
        && p.objects.is_empty()
        && p.init.is_empty()
        && p.values.is_empty()
        && p.timed.is_empty()
        && p.goals.is_empty()
        && p.preferences.is_empty()
        && p.metric.is_none()
        && p.terms.is_empty()
        && p.exprs.is_empty()
}

#[test]
fn every_malformed_file_gives_its_expected_error() {
    let cases = corpus();
    let mut domain = Box::new(Domain::new());
    let mut problem = Box::new(Problem::new());
    // (file, expected, got)
    let mut mismatches: Vec<(String, String, String)> = Vec::new();
    let mut mismatch = |case: &Case, got: String| {
        let expected = case.expect.clone().unwrap_or_default();
        mismatches.push((case.name.clone(), expected, got));
    };
    for case in cases.iter().filter(|c| c.expect.is_some()) {
        let result = match &case.domain {
            None => {
                let result = domain.parse(&case.src);
                if result.is_err() && !domain_is_empty(&domain) {
                    mismatch(case, "the domain is not empty after the failed parse".into());
                    continue;
                }
                result
            }
            Some(domain_name) => {
                let Some(dom) = helper(&cases, domain_name) else {
                    mismatch(case, format!("no helper domain {domain_name} (without '; expect:') next to it"));
                    continue;
                };
                if let Err(e) = domain.parse(&dom.src) {
                    mismatch(case, format!("its domain does not parse: {}", render(&dom.name, &dom.src, &e)));
                    continue;
                }
                let result = problem.parse(&case.src, &domain);
                if result.is_err() && !problem_is_empty(&problem) {
                    mismatch(case, "the problem is not empty after the failed parse".into());
                    continue;
                }
                result
            }
        };
        let got = match result {
            Ok(()) => "parsed without error".to_string(),
            Err(e) => {
                let rendered = render(&case.name, &case.src, &e);
                let first = rendered.lines().next().unwrap_or_default();
                first.strip_prefix(&format!("{}:", case.name)).unwrap_or(first).to_string()
            }
        };
        if Some(&got) != case.expect.as_ref() {
            mismatch(case, got);
        }
    }
    let report: String = mismatches
        .iter()
        .map(|(file, expected, got)| format!("\n  {file}\n    expected: {expected}\n    got:      {got}"))
        .collect();
    assert!(mismatches.is_empty(), "{} of the malformed files did not give their error:{report}", mismatches.len());
}

#[test]
fn helper_domains_parse_cleanly() {
    let cases = corpus();
    let helpers: Vec<&Case> = cases.iter().filter(|c| c.expect.is_none()).collect();
    assert!(!helpers.is_empty(), "{DIR} holds no helper domain (a file without '; expect:')");
    let mut domain = Box::new(Domain::new());
    for case in helpers {
        assert!(case.domain.is_none(), "{}: a helper (no '; expect:') cannot name a '; domain:'", case.name);
        if let Err(e) = domain.parse(&case.src) {
            panic!("helper domain does not parse:\n{}", render(&case.name, &case.src, &e));
        }
        assert!(!domain.name.is_empty() && !domain.actions.is_empty(), "{}: parsed to an empty domain", case.name);
    }
}

#[test]
fn corpus_is_large_and_well_formed() {
    let cases = corpus();
    let expectations = cases.iter().filter(|c| c.expect.is_some()).count();
    assert!(
        expectations >= MIN_EXPECTATIONS,
        "{DIR} holds {expectations} expectation files, fewer than {MIN_EXPECTATIONS}"
    );
    for case in &cases {
        // First line: what the file checks, in a few words.
        let first = case.src.lines().next().unwrap_or_default();
        let what = first.strip_prefix(';').map(str::trim).unwrap_or_default();
        assert!(
            !what.is_empty() && !what.starts_with("expect:") && !what.starts_with("domain:"),
            "{}: the first line must be a comment saying what the file checks",
            case.name
        );
        if let Some(expect) = &case.expect {
            let mut parts = expect.splitn(3, ':');
            let numeric = |s: Option<&str>| s.is_some_and(|s| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()));
            assert!(
                numeric(parts.next())
                    && numeric(parts.next())
                    && parts.next().is_some_and(|r| r.starts_with(" error: ")),
                "{}: '; expect: {expect}' is not 'LINE:COL: error: MESSAGE'",
                case.name
            );
        }
        if let Some(dom) = &case.domain {
            assert!(Path::new(DIR).join(dom).is_file(), "{}: its domain {dom} is missing", case.name);
        }
    }
}
