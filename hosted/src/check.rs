//! `gotcha check`: parse a domain and optionally a problem, and summarise what they declare.

use gotcha_core::pddl::ast::{Goal, Literal};
use gotcha_core::pddl::{Domain, Problem};
use std::fmt::Write;

/// A short summary of a parsed domain (and problem).
pub fn summary(domain: &Domain<'_>, problem: Option<&Problem<'_>>) -> String {
    let mut out = String::new();
    let names = |it: &mut dyn Iterator<Item = &str>| it.collect::<Vec<_>>().join(" ");
    let _ = writeln!(out, "domain {}: {}", domain.name, names(&mut domain.requirements.iter()));
    let _ =
        writeln!(out, "  types       {:3}  {}", domain.types.len(), names(&mut domain.types.iter().map(|(n, _)| n)));
    let _ = writeln!(out, "  constants   {:3}", domain.constants.len());
    let _ = writeln!(out, "  predicates  {:3}", domain.predicates.len());
    let external: Vec<&str> = domain.functions.iter().filter(|(_, f)| f.external).map(|(n, _)| n).collect();
    let _ = writeln!(
        out,
        "  functions   {:3}  ({} external{}{})",
        domain.functions.len(),
        external.len(),
        if external.is_empty() { "" } else { ": " },
        external.join(" ")
    );
    let durative = domain.actions.iter().filter(|(_, a)| a.durative).count();
    let _ = writeln!(
        out,
        "  actions     {:3}  ({durative} durative)  {}",
        domain.actions.len(),
        names(&mut domain.actions.iter().map(|(n, _)| n))
    );
    if let Some(p) = problem {
        let hard = p.goals.iter().filter(|g| g.preference.is_none()).count();
        let numeric = p.goals.iter().filter(|g: &&Goal| matches!(g.literal, Literal::Compare { .. })).count();
        let _ = writeln!(out, "problem {}", p.name);
        let _ = writeln!(out, "  objects     {:3}", p.objects.len());
        let _ = writeln!(
            out,
            "  init        {:3} facts, {} values, {} timed literals",
            p.init.len(),
            p.values.len(),
            p.timed.len()
        );
        let _ =
            writeln!(out, "  goals       {:3} hard ({numeric} numeric), {} in preferences", hard, p.goals.len() - hard);
        let _ = writeln!(
            out,
            "  preferences {:3}  {}",
            p.preferences.len(),
            names(&mut p.preferences.iter().map(|(n, _)| n))
        );
        let metric = p.metric_display(domain).to_string();
        let _ = writeln!(out, "  metric      {}", if metric.is_empty() { "none" } else { &metric });
    }
    out
}

/// A short summary of a grounded task.
pub fn task_summary(task: &gotcha_core::task::Task) -> String {
    let durative = task.actions.iter().filter(|a| a.durative).count();
    let unreachable = task.preferences.iter().filter(|p| !p.reachable).count();
    format!(
        "task\n  facts       {:3}\n  variables   {:3}\n  actions     {:3}  ({durative} durative)\n  goals       {:3} facts, {} numeric; {} preferences ({unreachable} unreachable)\n",
        task.facts.len(),
        task.vars.len(),
        task.actions.len(),
        task.goal.len,
        task.goal_conditions.len,
        task.preferences.len(),
    )
}
