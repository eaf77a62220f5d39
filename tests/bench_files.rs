//! Every benchmark file parses, prints as PDDL that parses back to an equal AST, and holds what its
//! text says (spot checks on the constructs each suite is known for).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use gotcha_core::pddl::ast::{EffectKind, Expr, Literal, Timing, UpdateOp};
use gotcha_core::pddl::{Domain, Problem};
use gotcha_hosted::diagnostic::render;
use std::path::{Path, PathBuf};

fn bench() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("bench")
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// (domain file, problem files) for every suite.
fn suites() -> Vec<(PathBuf, Vec<PathBuf>)> {
    let mut suites = Vec::new();
    let ipc2002 =
        ["rovers-time-simple", "rovers-time", "satellite-time-simple", "satellite-time"].map(|s| ("ipc2002", s));
    let ipc2008 = [
        "crew-planning-strips",
        "elevator-numeric-fluents",
        "elevator-strips",
        "peg-solitaire-strips",
        "sokoban-strips",
        "transport-numeric-fluents",
        "woodworking-numeric-fluents",
    ]
    .map(|s| ("ipc2008", s));
    for (competition, suite) in ipc2002.into_iter().chain(ipc2008) {
        let dir = bench().join(competition).join(suite);
        let mut problems: Vec<PathBuf> =
            std::fs::read_dir(dir.join("instances")).unwrap().map(|e| e.unwrap().path()).collect();
        problems.sort();
        suites.push((dir.join("domain.pddl"), problems));
    }
    let gotcha = bench().join("gotcha");
    let problems = ["p00-seed", "p00-seed-hard", "p01-g5", "p01-g5-hard", "p02-g10", "p03-g20"]
        .map(|p| gotcha.join(format!("{p}.pddl")));
    suites.push((gotcha.join("domain.pddl"), problems.to_vec()));
    let hard = ["p00-seed-hard", "p01-g5-hard"].map(|p| gotcha.join(format!("{p}.pddl")));
    suites.push((gotcha.join("domain-nopref.pddl"), hard.to_vec()));
    suites
}

fn parse_domain<'s>(path: &Path, src: &'s str) -> Box<Domain<'s>> {
    let mut d = Box::new(Domain::new());
    if let Err(e) = d.parse(src) {
        panic!("{}", render(&path.display().to_string(), src, &e));
    }
    d
}

fn parse_problem<'s>(path: &Path, src: &'s str, domain: &Domain<'s>) -> Box<Problem<'s>> {
    let mut p = Box::new(Problem::new());
    if let Err(e) = p.parse(src, domain) {
        panic!("{}", render(&path.display().to_string(), src, &e));
    }
    p
}

#[test]
fn every_bench_file_parses_and_round_trips() {
    let mut problems_checked = 0;
    for (domain_path, problems) in suites() {
        let src = read(&domain_path);
        let domain = parse_domain(&domain_path, &src);
        let printed = domain.to_string();
        let again = parse_domain(Path::new("printed domain"), &printed);
        assert_eq!(*domain, *again, "{} does not round-trip:\n{printed}", domain_path.display());
        for problem_path in problems {
            let src = read(&problem_path);
            let problem = parse_problem(&problem_path, &src, &domain);
            let printed = problem.display(&domain).to_string();
            let reparsed = parse_problem(Path::new("printed problem"), &printed, &again);
            // The pools' layout follows the source's interleaving of facts and values, so the problems
            // are compared through their canonical (name-resolved) print, and by their counts.
            assert_eq!(printed, reparsed.display(&again).to_string(), "{} does not round-trip", problem_path.display());
            let counts =
                |p: &Problem<'_>| (p.objects.len(), p.init.len(), p.values.len(), p.goals.len(), p.terms.len());
            assert_eq!(counts(&problem), counts(&reparsed));
            problems_checked += 1;
        }
    }
    assert_eq!(problems_checked, 80 + 35 + 6 + 2);
}

#[test]
fn seed_problem_holds_the_grid_the_goals_and_the_metric() {
    let dir = bench().join("gotcha");
    let dsrc = read(&dir.join("domain.pddl"));
    let psrc = read(&dir.join("p00-seed.pddl"));
    let d = parse_domain(&dir, &dsrc);
    let p = parse_problem(&dir, &psrc, &d);
    // 49 waypoints, fully connected: 49 * 48 edges, each with a time and a battery value.
    assert_eq!(p.objects.len(), 1 + 49 + 3 + 2);
    assert_eq!(p.init.iter().filter(|a| d.predicate_name(a.predicate) == "connected").count(), 49 * 48);
    assert_eq!(p.values.len(), 2 * 49 * 48 + 1 + 2 + 6);
    let hard: Vec<_> = p.goals.iter().filter(|g| g.preference.is_none()).collect();
    assert_eq!(hard.len(), 1);
    let Literal::Atom { atom, positive: true } = hard[0].literal else { panic!("{:?}", hard[0]) };
    let args = atom.args.of(&p.terms).iter().map(|t| match t.kind() {
        gotcha_core::pddl::ast::TermKind::Object(o) => p.object_name(&d, o),
        other => panic!("{other:?}"),
    });
    assert_eq!(
        (d.predicate_name(atom.predicate), args.collect::<Vec<_>>()),
        ("mission_communicating", vec!["f1", "w4-5", "h35-45"])
    );
    assert_eq!(p.preferences.name(0), Some("g0"));
    assert_eq!(p.metric_display(&d).to_string(), "minimize (+ (total-time) (* 500 (is-violated g0)))");
    let battery = p.values.iter().find(|v| d.function_name(v.fluent.function) == "battery").unwrap();
    assert_eq!(battery.value.to_string(), "100");
}

#[test]
fn rovers_time_reads_duration_dependent_effects_and_state_dependent_durations() {
    let dir = bench().join("ipc2002/rovers-time");
    let src = read(&dir.join("domain.pddl"));
    let d = parse_domain(&dir, &src);
    let i = d.actions.find("recharge").unwrap();
    let recharge = d.actions.get(i).unwrap();
    assert!(recharge.durative);
    // (= ?duration (/ (- 80 (energy ?x)) (recharge-rate ?x)))
    let bound = recharge.duration[0];
    assert!(matches!(
        d.exprs[usize::from(bound.value.0)],
        Expr::Binary { op: gotcha_core::pddl::ast::BinaryOp::Div, .. }
    ));
    // (at end (increase (energy ?x) (* ?duration (recharge-rate ?x))))
    let effects = recharge.effects.of(&d.effects);
    assert_eq!(effects.len(), 1);
    let EffectKind::Update { op: UpdateOp::Increase, value, .. } = effects[0].kind else { panic!("{:?}", effects[0]) };
    assert_eq!(effects[0].timing, Timing::AtEnd);
    let Expr::Binary { lhs, .. } = d.exprs[usize::from(value.0)] else { panic!() };
    assert_eq!(d.exprs[usize::from(lhs.0)], Expr::Duration);
    // over all (at ?x ?w), at start (<= (energy ?x) 80)
    let conds = recharge.conditions.of(&d.conditions);
    assert_eq!(conds.iter().filter(|c| c.timing == Timing::OverAll).count(), 1);
    assert!(conds.iter().any(|c| matches!(c.literal, Literal::Compare { .. }) && c.timing == Timing::AtStart));
}

#[test]
fn satellite_reads_negated_equality_and_shared_parameter_types() {
    let dir = bench().join("ipc2002/satellite-time");
    let src = read(&dir.join("domain.pddl"));
    let d = parse_domain(&dir, &src);
    let turn = d.actions.get(d.actions.find("turn_to").unwrap()).unwrap();
    let conds = turn.conditions.of(&d.conditions);
    assert!(
        conds
            .iter()
            .any(|c| c.timing == Timing::OverAll && matches!(c.literal, Literal::Equal { positive: false, .. }))
    );
    // (slew_time ?a ?b - direction): both parameters typed direction.
    let f = gotcha_core::pddl::ast::FunctionId(d.functions.find("slew_time").unwrap() as u8);
    let types: Vec<_> = d.function_params(f).iter().map(|p| d.type_name(p.ty)).collect();
    assert_eq!(types, ["direction", "direction"]);
}
