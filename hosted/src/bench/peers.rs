//! `PEERS.md`: the best-known metrics, and how ours compare with them at the precision they are given.

use gotcha_core::num::Fixed;
use std::collections::BTreeMap;

/// A best-known metric as `PEERS.md` prints it: its value and how many decimals it is given with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Known {
    pub value: Fixed,
    pub decimals: u32,
}

impl Known {
    /// `57.01` (2 decimals), `119` (none).
    pub fn parse(text: &str) -> Option<Known> {
        let value = Fixed::parse(text).ok()?;
        let decimals = text.split_once('.').map_or(0, |(_, f)| u32::try_from(f.len()).unwrap_or(u32::MAX));
        Some(Known { value, decimals: decimals.min(Fixed::DIGITS) })
    }
}

impl std::fmt::Display for Known {
    /// As `PEERS.md` prints it (`219.10`, `119`).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let digits = self.decimals as usize;
        f.pad(&format!("{:.digits$}", to_f64(self.value)))
    }
}

/// The best-known metrics of `PEERS.md`.
#[derive(Clone, Debug, Default)]
pub struct BestKnown {
    /// `- suite: v1 v2 ...`: instance N is index N-1; `-` where no planner found a plan.
    pub suites: BTreeMap<String, Vec<Option<Known>>>,
    /// Table rows `| name | metric ... |`.
    pub problems: BTreeMap<String, Known>,
}

impl BestKnown {
    /// Reads the `- suite: v1 v2 ...` lines (every value a number or `-`) and the rows of the tables whose header's
    /// second column is `best known metric`: a one-word first cell and a second cell starting with a number
    /// (`| p00-seed | 119 (optimal; ...) | ... |`).
    pub fn parse(text: &str) -> BestKnown {
        let mut out = BestKnown::default();
        // Inside a table: whether it is a best-known one. The first row of a table is its header.
        let mut table: Option<bool> = None;
        for line in text.lines() {
            let line = line.trim();
            let Some(row) = line.strip_prefix('|') else {
                table = None;
                if let Some(item) = line.strip_prefix("- ")
                    && let Some((suite, values)) = item.split_once(':')
                    && !suite.trim().is_empty()
                    && !suite.trim().contains(char::is_whitespace)
                {
                    let value = |v: &str| if v == "-" { Some(None) } else { Known::parse(v).map(Some) };
                    let values: Option<Vec<Option<Known>>> = values.split_whitespace().map(value).collect();
                    if let Some(values) = values.filter(|v| !v.is_empty()) {
                        out.suites.insert(suite.trim().to_string(), values);
                    }
                }
                continue;
            };
            let mut cells = row.split('|').map(str::trim);
            let (Some(name), Some(value)) = (cells.next(), cells.next()) else { continue };
            let Some(best_known) = table else {
                table = Some(value.to_ascii_lowercase().starts_with("best known"));
                continue;
            };
            if best_known
                && !name.is_empty()
                && !name.contains(char::is_whitespace)
                && let Some(value) = value.split_whitespace().next().and_then(Known::parse)
            {
                out.problems.insert(name.to_string(), value);
            }
        }
        out
    }

    /// The best-known metric of `name` (`instance-N` or a table row) in `suite`.
    pub fn get(&self, suite: &str, name: &str) -> Option<Known> {
        if let Some(n) = name.strip_prefix("instance-").and_then(|n| n.parse::<usize>().ok()) {
            return self.suites.get(suite)?.get(n.checked_sub(1)?).copied().flatten();
        }
        self.problems.get(name).copied()
    }
}

/// `x` in units of `10^-decimals`, rounded half away from zero (53.005 is 5301 hundredths).
pub fn rounded(x: Fixed, decimals: u32) -> i64 {
    let unit = 10i64.pow(Fixed::DIGITS - decimals.min(Fixed::DIGITS));
    let (q, r) = (x.raw() / unit, x.raw() % unit);
    if r.abs() * 2 >= unit { q + x.raw().signum() } else { q }
}

/// `x` in hundredths, rounded half away from zero.
pub fn hundredths(x: Fixed) -> i64 {
    rounded(x, 2)
}

/// Whether `ours` is at or below `best` once rounded to the decimals `PEERS.md` gives `best` with: 2 for
/// the IPC suites (53.006 is 53.01, at the best known 53.01), none for the GOTCHA table (219.006 is 219).
pub fn at_or_below(ours: Fixed, best: Known) -> bool {
    rounded(ours, best.decimals) <= rounded(best.value, best.decimals)
}

pub(super) fn to_f64(x: Fixed) -> f64 {
    // Metrics are far below 2^53 raw units.
    #[allow(clippy::cast_precision_loss)]
    let raw = x.raw() as f64;
    raw / 1e6
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;
    use std::path::{Path, PathBuf};

    fn bench_dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/bench")
    }

    fn fixed(s: &str) -> Fixed {
        Fixed::parse(s).unwrap()
    }

    fn known(s: &str) -> Known {
        Known::parse(s).unwrap()
    }

    #[test]
    fn reads_best_known_from_peers() {
        let text = std::fs::read_to_string(bench_dir().join("PEERS.md")).unwrap();
        let best = BestKnown::parse(&text);
        // Four IPC-2002 suites of 20 instances, seven IPC-2008 domains of 5.
        assert_eq!(best.suites.len(), 11);
        assert_eq!(best.suites.values().filter(|v| v.len() == 20).count(), 4);
        assert_eq!(best.suites.values().filter(|v| v.len() == 5).count(), 7);
        assert_eq!(best.get("crew-planning-strips", "instance-5").map(|k| k.value), Some(fixed("1440")));
        // No planner has found a plan for it.
        assert_eq!(best.get("transport-numeric-fluents", "instance-4"), None);
        assert_eq!(best.get("rovers-time-simple", "instance-1").map(|k| k.value), Some(fixed("57.01")));
        assert_eq!(best.get("rovers-time", "instance-6").map(|k| k.value), Some(fixed("219.10")));
        assert_eq!(best.get("satellite-time", "instance-20").map(|k| k.value), Some(fixed("229.61")));
        assert_eq!(best.get("satellite-time-simple", "instance-3").map(|k| k.value), Some(fixed("29")));
        assert_eq!(best.get("satellite-time", "instance-21"), None);
        assert_eq!(best.get("satellite-time", "instance-0"), None);
        assert_eq!(best.get("gotcha", "p00-seed").map(|k| k.value), Some(fixed("119")));
        assert_eq!(best.get("rovers-time-simple", "instance-1").map(|k| k.decimals), Some(2));
        assert_eq!(best.get("gotcha", "p00-seed-hard").map(|k| k.value), Some(fixed("97")));
        assert_eq!(best.get("gotcha", "p01-g5").map(|k| k.value), Some(fixed("342")));
        assert_eq!(best.get("gotcha", "p01-g5-hard").map(|k| k.value), Some(fixed("219")));
        assert_eq!(best.get("gotcha", "p03-g20").map(|k| k.value), Some(fixed("1960")));
        // The planners table is not a best-known row.
        assert_eq!(best.problems.len(), 6, "{:?}", best.problems);
    }

    #[test]
    fn compares_after_rounding_to_two_decimals() {
        assert_eq!(hundredths(fixed("53.005")), 5301);
        assert_eq!(hundredths(fixed("53.004999")), 5300);
        assert_eq!(hundredths(fixed("53.006")), 5301);
        assert_eq!(hundredths(fixed("119")), 11900);
        assert_eq!(hundredths(fixed("-0.005")), -1);
        // The IPC figures have 2 decimals.
        assert!(at_or_below(fixed("53.006"), known("53.01")));
        assert!(at_or_below(fixed("57.0149"), known("57.01")));
        assert!(!at_or_below(fixed("57.015"), known("57.01")));
        assert!(at_or_below(fixed("41.004"), known("41.00")));
        assert!(!at_or_below(fixed("41.005"), known("41.00")));
        // The GOTCHA table gives whole numbers: compare at that precision.
        assert_eq!(known("119"), Known { value: fixed("119"), decimals: 0 });
        assert!(at_or_below(fixed("219.006"), known("219")));
        assert!(at_or_below(fixed("119.4"), known("119")));
        assert!(!at_or_below(fixed("119.5"), known("119")));
        assert!(!at_or_below(fixed("120"), known("119")));
        assert_eq!(known("219.10").to_string(), "219.10");
        assert_eq!(known("97").to_string(), "97");
    }
}
