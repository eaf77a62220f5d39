//! The table and its summary: one row per problem, then what the rows add up to.

use super::peers::{Known, at_or_below, to_f64};
use super::problems::Case;
use gotcha_core::num::Fixed;
use std::fmt::Write as _;
use std::time::Duration;

/// The planner's default-profile sizes, for the memory line of the summary.
pub(super) const MEMORY_BUDGET: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../memory-budget.md"));

/// How a planner did on one problem.
#[derive(Clone, Debug, Default)]
pub struct Outcome {
    /// A plan the validator accepted.
    pub solved: bool,
    /// A plan was found but the validator rejected it (or the peer's plan could not be read).
    pub invalid: bool,
    /// Time to the first and to the best plan (for a peer: its wall time, both).
    pub first: Option<Duration>,
    pub best: Option<Duration>,
    /// The validator's metric of the plan.
    pub metric: Option<Fixed>,
    /// Why it is not solved, or anything odd.
    pub note: String,
    /// For our plans: the flexible plan's network, its time points and the time to build and close it.
    pub network: Option<(usize, Duration)>,
}

/// One row of the table.
#[derive(Clone, Debug)]
pub struct Row {
    pub case: Case,
    pub ours: Outcome,
    pub best_known: Option<Known>,
    /// `None` without a peer run.
    pub kairos: Option<Outcome>,
    /// `Run::memory` of our run.
    pub memory: usize,
}

fn secs(d: Option<Duration>) -> String {
    d.map_or("-".to_string(), |d| format!("{:.3}", d.as_secs_f64()))
}

fn metric(m: Option<Fixed>) -> String {
    m.map_or("-".to_string(), |m| m.to_string())
}

fn verdict(o: &Outcome) -> &'static str {
    if o.solved {
        "yes"
    } else if o.invalid {
        "INVALID"
    } else {
        "no"
    }
}

/// The table's header.
pub fn header() -> String {
    format!(
        "{:<21} {:<13} {:<7} {:>8} {:>8} {:>11} {:>10} {:<6} {:<7} {:>9} {:>11} {:>7} {:>8}",
        "suite",
        "instance",
        "ours",
        "first(s)",
        "best(s)",
        "metric",
        "best-known",
        "<=best",
        "kairos",
        "k-time(s)",
        "k-metric",
        "stn-pts",
        "stn(us)"
    )
}

impl Row {
    /// Ours at or below the best known (2 decimals).
    pub fn at_best(&self) -> Option<bool> {
        match (self.ours.solved, self.ours.metric, self.best_known) {
            (true, Some(m), Some(b)) => Some(at_or_below(m, b)),
            (_, _, Some(_)) => Some(false),
            _ => None,
        }
    }

    /// The row of the table.
    pub fn line(&self) -> String {
        let at_best = match self.at_best() {
            Some(true) => "yes",
            Some(false) => "no",
            None => "-",
        };
        let (k_solved, k_time, k_metric) = match &self.kairos {
            Some(k) => (verdict(k), secs(k.first), metric(k.metric)),
            None => ("-", "-".to_string(), "-".to_string()),
        };
        let (points, build) = match self.ours.network {
            Some((p, t)) => (p.to_string(), t.as_micros().to_string()),
            None => ("-".to_string(), "-".to_string()),
        };
        format!(
            "{:<21} {:<13} {:<7} {:>8} {:>8} {:>11} {:>10} {:<6} {:<7} {:>9} {:>11} {:>7} {:>8}",
            self.case.suite,
            self.case.instance(),
            verdict(&self.ours),
            secs(self.ours.first),
            secs(self.ours.best),
            metric(self.ours.metric),
            self.best_known.map_or("-".to_string(), |k| k.to_string()),
            at_best,
            k_solved,
            k_time,
            k_metric,
            points,
            build
        )
    }
}

fn median(mut xs: Vec<f64>) -> Option<f64> {
    if xs.is_empty() {
        return None;
    }
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    Some(if n % 2 == 1 { xs[n / 2] } else { f64::midpoint(xs[n / 2 - 1], xs[n / 2]) })
}

fn geomean(xs: &[f64]) -> Option<f64> {
    if xs.is_empty() {
        return None;
    }
    #[allow(clippy::cast_precision_loss)]
    let n = xs.len() as f64;
    Some((xs.iter().map(|x| x.ln()).sum::<f64>() / n).exp())
}

fn ratio_to_best(rows: &[Row], pick: impl Fn(&Row) -> Option<Fixed>) -> Vec<f64> {
    rows.iter()
        .filter_map(|r| {
            let (m, b) = (pick(r)?, r.best_known?.value);
            (b.raw() > 0 && m.raw() > 0).then(|| to_f64(m) / to_f64(b))
        })
        .collect()
}

/// `Planner` + `Task` of the default (flight) profile, from the `memory-budget.md` table.
pub fn default_profile_memory(budget: &str) -> Option<(usize, usize)> {
    let bytes = |ty: &str| {
        budget.lines().find(|l| l.contains(&format!("`{ty}`"))).and_then(|l| l.split('|').nth(3)?.trim().parse().ok())
    };
    Some((bytes("plan::search::Planner")?, bytes("task::Task")?))
}

/// The process's peak resident set (`VmHWM`), in bytes.
pub fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

fn percent(n: usize, of: usize) -> String {
    if of == 0 {
        return "-".to_string();
    }
    #[allow(clippy::cast_precision_loss)]
    let share = 100.0 * n as f64 / of as f64;
    format!("{share:.0}%")
}

fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or("-".to_string(), |x| format!("{x:.digits$}"))
}

/// The summary under the table.
pub fn summary(rows: &[Row], time_limit: Duration, peers: bool) -> String {
    let mut s = String::new();
    let n = rows.len();
    let ours_solved = rows.iter().filter(|r| r.ours.solved).count();
    let kairos_rows: Vec<&Outcome> = rows.iter().filter_map(|r| r.kairos.as_ref()).collect();
    let kairos_solved = kairos_rows.iter().filter(|k| k.solved).count();
    let first = |o: &Outcome| o.first.filter(|_| o.solved).map(|d| d.as_secs_f64());
    let ours_median = median(rows.iter().filter_map(|r| first(&r.ours)).collect());
    let kairos_median = median(kairos_rows.iter().filter_map(|k| first(k)).collect());
    let _ = writeln!(s, "\nsummary ({n} problems, our time limit {} s)", time_limit.as_secs_f64());
    let _ = writeln!(s, "  solved (valid plan): ours {ours_solved}/{n}");
    if peers {
        let _ = writeln!(s, "  solved (valid plan): Kairos {kairos_solved}/{}", kairos_rows.len());
    }
    let _ = writeln!(s, "  median time to first plan over solved: ours {} s", opt(ours_median, 4));
    if peers {
        let ratio = ours_median.zip(kairos_median).map(|(o, k)| k / o);
        let _ = writeln!(
            s,
            "  median time to first plan over solved: Kairos {} s (wall time of the process); Kairos/ours = {}",
            opt(kairos_median, 4),
            opt(ratio, 2)
        );
        let both: Vec<f64> = rows
            .iter()
            .filter_map(|r| Some((first(&r.ours)?, first(r.kairos.as_ref()?)?)))
            .map(|(o, k)| k / o.max(1e-6))
            .collect();
        let _ = writeln!(
            s,
            "  on the {} solved by both: median per-problem Kairos/ours first-plan time = {}",
            both.len(),
            opt(median(both), 2)
        );
    }
    let with_best = rows.iter().filter(|r| r.best_known.is_some()).count();
    let at_best = rows.iter().filter(|r| r.at_best() == Some(true)).count();
    let _ = writeln!(
        s,
        "  metric at or below best known (PEERS.md precision): {at_best}/{n} ({}; {with_best} have one)",
        percent(at_best, n)
    );
    if let Some(r) = rows.iter().filter(|r| r.ours.network.is_some()).max_by_key(|r| r.ours.network.map(|n| n.0)) {
        let (points, build) = r.ours.network.unwrap_or_default();
        let _ = writeln!(
            s,
            "  largest flexible plan: {} ({points} time points, matrix {} bytes), network built and closed in {} us; planning took {} s",
            r.case.id(),
            8 * points * points,
            build.as_micros(),
            secs(r.ours.best)
        );
    }
    let ours_ratio = ratio_to_best(rows, |r| r.ours.metric.filter(|_| r.ours.solved));
    let _ = writeln!(
        s,
        "  geometric mean metric / best known: ours {} over {} problems",
        opt(geomean(&ours_ratio), 3),
        ours_ratio.len()
    );
    if peers {
        let kairos_ratio = ratio_to_best(rows, |r| r.kairos.as_ref().filter(|k| k.solved)?.metric);
        let _ = writeln!(
            s,
            "  geometric mean metric / best known: Kairos {} over {} problems",
            opt(geomean(&kairos_ratio), 3),
            kairos_ratio.len()
        );
    }
    let memory = rows.iter().map(|r| r.memory).max().unwrap_or(0);
    match default_profile_memory(MEMORY_BUDGET) {
        Some((planner, task)) => {
            let _ = writeln!(
                s,
                "  planner memory, default profile: {} bytes (Planner {planner} + Task {task}, memory-budget.md)",
                planner + task
            );
        }
        None => {
            let _ = writeln!(s, "  planner working memory, default (flight) profile: see memory-budget.md");
        }
    }
    #[allow(clippy::cast_precision_loss)]
    let mib = |b: u64| b as f64 / (1024.0 * 1024.0);
    let _ = writeln!(
        s,
        "  planner working memory, ground profile (this build, Run::memory): {memory} bytes ({:.1} MiB)",
        mib(memory as u64)
    );
    let _ = writeln!(
        s,
        "  peak RSS of this process (VmHWM): {}",
        peak_rss().map_or("unknown".to_string(), |b| format!("{:.1} MiB", mib(b)))
    );
    let unsolved: Vec<&Row> = rows.iter().filter(|r| !r.ours.solved).collect();
    let _ = writeln!(s, "\nnot solved by ours ({}):", unsolved.len());
    for r in &unsolved {
        let _ = writeln!(s, "  {}: {}", r.case.id(), r.ours.note);
    }
    if peers {
        let unsolved: Vec<(&Row, &Outcome)> =
            rows.iter().filter_map(|r| Some((r, r.kairos.as_ref()?))).filter(|(_, k)| !k.solved).collect();
        let _ = writeln!(s, "not solved by Kairos ({}):", unsolved.len());
        for (r, k) in unsolved {
            let _ = writeln!(s, "  {}: {}", r.case.id(), k.note);
        }
    }
    let notes: Vec<&Row> = rows.iter().filter(|r| r.ours.solved && !r.ours.note.is_empty()).collect();
    if !notes.is_empty() {
        let _ = writeln!(s, "notes on ours:");
        for r in notes {
            let _ = writeln!(s, "  {}: {}", r.case.id(), r.ours.note);
        }
    }
    let invalid: Vec<&Row> = rows.iter().filter(|r| r.ours.invalid).collect();
    if !invalid.is_empty() {
        let _ = writeln!(s, "\n!!! {} OF OUR PLANS FAILED VALIDATION:", invalid.len());
        for r in invalid {
            let _ = writeln!(s, "!!!   {}: {}", r.case.id(), r.ours.note);
        }
    }
    s
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;

    #[test]
    fn reads_the_default_profile_from_the_budget() {
        let (planner, task) = default_profile_memory(MEMORY_BUDGET).unwrap();
        assert!(planner > 0 && task > 0);
    }
}
