//! The fault campaign (`gotcha campaign`): a small one holds every invariant, a seed is one mission on
//! every run, and the checks do catch what they look for.

use gotcha_hosted::campaign::{Line, check, generate, read_lines, summary};

/// Seeds 0 to 19 (twenty generated missions) violate none of invariants 1 to 8.
#[test]
fn a_small_campaign_holds_every_invariant() {
    let lines: Vec<Line> = (0..20).map(check::mission).collect();
    let bad: Vec<(u64, &Vec<String>)> =
        lines.iter().filter(|l| !l.violations.is_empty()).map(|l| (l.seed, &l.violations)).collect();
    assert!(bad.is_empty(), "violations: {bad:?}");
    // The campaign exercises what it claims: faults, rejected files, goals achieved.
    assert!(lines.iter().any(|l| !l.faults.is_empty()), "no mission with a fault");
    assert!(lines.iter().any(|l| l.rejected > 0), "no rejected file");
    assert!(lines.iter().any(|l| l.hard_achieved.0 > 0), "no hard goal achieved");
    assert!(lines.iter().any(|l| l.restored > 0), "no mission restarted from its checkpoint");
}

/// The seeds the campaign once found violating an invariant hold them now: 4465, a hard goal told
/// `Failed` when no plan reached it, achieved after all when ground raised the level again, got a second
/// final feedback (`Achieved`); it now leaves the book without one (and no longer fails: its deadlines
/// bind the search). 9774: a drive an E1 file started at
/// the start of tick 71, the tick a `LEVEL E4` file was accepted, was taken for a command at E4 outside
/// any plan token (the check read the level at the end of the tick; the controller was right).
#[test]
fn the_seeds_that_once_failed_hold_every_invariant() {
    let line = check::mission(4465);
    assert!(line.violations.is_empty(), "{:?}", line.violations);
    // Since the search itself keeps the goals' deadlines, the first plan reaches all four: no `Failed`.
    assert_eq!(line.hard_achieved, (4, 4));
    let line = check::mission(9774);
    assert!(line.violations.is_empty(), "{:?}", line.violations);
}

/// The same seed twice gives the same line, timings aside.
#[test]
fn a_seed_is_one_mission() {
    for seed in [3, 11] {
        let (mut a, mut b) = (check::mission(seed), check::mission(seed));
        (a.worst_tick_ms, b.worst_tick_ms) = (0.0, 0.0);
        assert_eq!(a, b, "seed {seed}");
    }
    let (a, b) = (generate::mission(5), generate::mission(6));
    assert_ne!(a.scenario.map.width() * 100 + a.scenario.map.height(), 0);
    let texts = |m: &generate::Mission| m.files.iter().map(|f| f.text.clone()).collect::<Vec<_>>();
    assert_ne!((texts(&a), a.targets.len()), (texts(&b), b.targets.len()), "seeds 5 and 6 differ");
}

/// `--merge` reads the `--out` lines back: the summary of the merged lines counts each mission once.
#[test]
fn merged_lines_sum_up() {
    let lines: Vec<Line> = (0..2).map(check::mission).collect();
    let dir = std::env::temp_dir().join(format!("gotcha-campaign-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("a.jsonl");
    let text: String = lines.iter().map(|l| format!("{}\n", serde_json::to_string(l).unwrap())).collect();
    std::fs::write(&path, text).unwrap();
    let read = read_lines(&path).unwrap();
    assert_eq!(read, lines);
    let table = summary(&read);
    let all = table.lines().find(|l| l.starts_with("all")).unwrap();
    assert_eq!(all.split_whitespace().nth(1), Some("2"), "{table}");
    std::fs::remove_dir_all(&dir).unwrap();
}
