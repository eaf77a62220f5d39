//! A generated mission run and checked: the invariants below need no expected result.
//!
//! 1. no panic;
//! 2. every command lies in its plan token's start window, or the Commanding reactor issued it below E4;
//! 3. no command of a rejected file runs;
//! 4. every mission goal has at most one final feedback (Achieved, Dropped, Failed);
//! 5. an Achieved goal's picture was taken at its waypoint and heading and its file sent (the
//!    simulator's ground truth);
//! 6. the battery never goes below zero;
//! 7. the accepted sequence numbers only rise, across resets too;
//! 8. after each processor reset the controller restarts from its checkpoint (`Restored`: one is
//!    written after the first tick, which logs the cold start), not from its initial state.
//!
//! Separately: a recoverable mission achieves its hard goals.

use super::Line;
use super::generate::{self, File, Mission};
use crate::mission::{Outcome, Station, TICK, run_with};
use gotcha_core::agent::log::Entry;
use gotcha_core::agent::{Event, Feedback, Tick};
use gotcha_core::sim::{Cell, CellName};
use gotcha_core::tc::Level;
use gotcha_core::time::Time;
use gotcha_core::value::Value;
use std::collections::VecDeque;

/// The campaign's ground segment: uplinks the generated files at their ticks, one at a time, learns
/// each one's verdict, and checks invariants 6 and 7 on each tick's entries.
struct Ground<'a> {
    files: &'a [File],
    next: usize,
    /// Files uplinked, waiting for their verdict (verdicts come in uplink order).
    awaiting: VecDeque<usize>,
    /// Accepted (`Some(true)`), rejected, or no verdict yet.
    verdicts: Vec<Option<bool>>,
    last_sequence: Option<u32>,
    violations: Vec<String>,
}

impl Station for Ground<'_> {
    fn uplink(&mut self, tick: Tick) -> Option<Vec<u8>> {
        let file = self.files.get(self.next).filter(|f| f.tick <= tick)?;
        self.awaiting.push_back(self.next);
        self.next += 1;
        Some(file.text.as_bytes().to_vec())
    }

    fn downlink(&mut self, tick: Tick, entries: &[Entry], timelines: &[String]) {
        for e in entries {
            match e.event {
                Event::TcAccepted { sequence, .. } => {
                    if self.last_sequence.is_some_and(|last| sequence <= last) {
                        self.violations.push(format!(
                            "7: tick {tick}: sequence {sequence} accepted after {:?}",
                            self.last_sequence
                        ));
                    }
                    self.last_sequence = Some(sequence);
                    self.verdict(true);
                }
                Event::TcRejected(_) => self.verdict(false),
                Event::Observed { timeline, value }
                    if timelines.get(usize::from(timeline.0)).is_some_and(|t| t == "Power") =>
                {
                    let level = value.args().first().and_then(|a| a.as_str().parse::<i64>().ok());
                    if level.is_some_and(|l| l < 0) {
                        self.violations.push(format!("6: tick {tick}: battery {value}"));
                    }
                }
                _ => {}
            }
        }
    }
}

impl<'a> Ground<'a> {
    /// A ground segment that will uplink `files`, none sent yet.
    fn new(files: &'a [File]) -> Self {
        let verdicts = vec![None; files.len()];
        Ground { files, next: 0, awaiting: VecDeque::new(), verdicts, last_sequence: None, violations: Vec::new() }
    }

    fn verdict(&mut self, accepted: bool) {
        if let Some(i) = self.awaiting.pop_front()
            && let Some(v) = self.verdicts.get_mut(i)
        {
            *v = Some(accepted);
        }
    }
}

/// The mission of `seed` as generated and its whole log, as text: what `--verbose` prints to replay one
/// seed.
pub fn story(seed: u64) -> String {
    let generated = generate::mission(seed);
    let s = &generated.scenario;
    let mut text = format!(
        "seed {seed}: {}x{} map, start {}, battery {}, recoverable {}\n",
        s.map.width(),
        s.map.height(),
        CellName('w', s.start),
        s.battery,
        generated.recoverable
    );
    for t in &generated.targets {
        let goal = goal_value(&t.file, t.at, t.ptu);
        text.push_str(&format!("  goal {goal} priority {} deadline {}\n", t.priority, t.deadline));
    }
    for f in &generated.files {
        text.push_str(&format!(
            "  file at {} ({:?}):\n    {}\n",
            f.tick,
            f.shape,
            f.text.trim_end().replace('\n', "\n    ")
        ));
    }
    text.push_str(&format!("  faults {:?}, resets {:?}, windows {:?}\n", s.faults, s.resets, s.windows));
    let mut ground = Ground::new(&generated.files);
    let out = run_with(s, &mut ground);
    for e in &out.log {
        text.push_str(&crate::mission::describe(e, &out.timelines));
        text.push('\n');
    }
    for (n, p) in out.plans.iter().enumerate() {
        text.push_str(&format!("plan {} (origin {} s):\n{}", n + 1, p.origin.0 / TICK.0, p.text));
    }
    text
}

/// Runs and checks the mission of `seed`. A panic (where panics unwind: tests) is violation 1.
pub fn mission(seed: u64) -> Line {
    let generated = generate::mission(seed);
    let scenario = &generated.scenario;
    let mut line = Line {
        seed,
        map: (scenario.map.width(), scenario.map.height()),
        goals: generated.targets.len(),
        hard: generated.targets.iter().filter(|t| gotcha_core::agent::is_hard(t.priority)).count(),
        files: generated.files.len(),
        faults: scenario
            .faults
            .iter()
            .map(|f| generate::class(f).to_string())
            .chain(scenario.resets.iter().map(|_| "Reset".to_string()))
            .collect(),
        recoverable: generated.recoverable,
        ..Line::default()
    };
    let mut ground = Ground::new(&generated.files);
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run_with(scenario, &mut ground)));
    let outcome = match outcome {
        Ok(o) => o,
        Err(payload) => {
            let message = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| (*s).to_string()))
                .unwrap_or_default();
            line.violations.push(format!("1: panic: {message}"));
            return line;
        }
    };
    line.rejected = ground.verdicts.iter().filter(|v| **v == Some(false)).count();
    line.hard_achieved = outcome.achieved(true);
    line.soft_achieved = outcome.achieved(false);
    line.battery = outcome.battery;
    line.level = outcome.level.map(|l| format!("{l:?}")).unwrap_or_default();
    line.replans = outcome.log.iter().filter(|e| matches!(e.event, Event::Replanning { .. })).count();
    line.capacity = outcome
        .log
        .iter()
        .filter_map(
            |e| if let Event::CapacityExceeded { limit } = e.event { Some(limit.name().to_string()) } else { None },
        )
        .collect();
    line.problem_errors = outcome.log.iter().filter(|e| matches!(e.event, Event::ProblemError)).count();
    line.restored = outcome.log.iter().filter(|e| matches!(e.event, Event::Restored { .. })).count();
    line.worst_tick_ms = outcome.ticks.iter().map(|t| t.0.as_secs_f64() * 1e3).fold(0.0, f64::max);
    line.violations = ground.violations.clone();
    line.violations.extend(violations(&generated, &outcome, &ground.verdicts));
    line.hard_missed_recoverable = generated.recoverable && line.hard_achieved.0 < line.hard_achieved.1;
    line
}

/// Invariants 2 to 6 on the outcome (6: the battery at the end; the ground checks it each tick).
fn violations(generated: &Mission, out: &Outcome, verdicts: &[Option<bool>]) -> Vec<String> {
    let mut found = Vec::new();
    // 2: each command in a start window of a plan token of the same value, or from Commanding below E4.
    for (at, value) in &out.commands {
        if value.state.as_str() == "Stop" {
            // Stops end activities (a re-plan, CLSTP): they have no token.
            continue;
        }
        let planned = out
            .plans
            .iter()
            .any(|p| p.tokens.iter().any(|t| t.value == *value && t.start.0 <= *at && *at <= t.start.1));
        if !planned && level_at(out, *at, generated.scenario.level) == Level::E4 {
            found.push(format!("2: {value} at {} s outside its token's start window", at.0 / TICK.0));
        }
    }
    // 3: a rejected file's marks (file ids) never reach a command, a picture, a transmission or a goal.
    for (file, verdict) in generated.files.iter().zip(verdicts) {
        if *verdict != Some(false) {
            continue;
        }
        for mark in &file.marks {
            let mentions = |v: &Value| v.args().first().is_some_and(|a| a.as_str() == mark);
            let commanded = out.commands.iter().any(|(_, v)| mentions(v));
            let posted = out.mission.iter().any(|g| mentions(&g.value));
            let done = out.pictures.iter().any(|p| &p.0 == mark) || out.sent.contains(mark);
            if commanded || posted || done {
                found.push(format!("3: {mark} of a rejected {} file ran", file.kind));
            }
        }
    }
    for g in &out.mission {
        // 4: at most one final feedback.
        let finals: Vec<String> = out
            .log
            .iter()
            .filter_map(|e| match e.event {
                Event::GoalFeedback {
                    goal,
                    feedback: f @ (Feedback::Achieved | Feedback::Dropped | Feedback::Failed),
                } if goal == g.id => Some(format!("{} at {}", f.name(), e.tick)),
                _ => None,
            })
            .collect();
        if finals.len() > 1 {
            found.push(format!("4: {} got {} final feedbacks ({})", g.value, finals.len(), finals.join(", ")));
        }
        // 5: Achieved in the ground truth.
        if out.fate(g.id) == Some(Feedback::Achieved) {
            let target = generated.targets.iter().find(|t| goal_value(&t.file, t.at, t.ptu) == g.value);
            let true_ = target.is_some_and(|t| {
                out.pictures.iter().any(|p| p.0 == t.file && p.1 == t.at && p.2 == t.ptu) && out.sent.contains(&t.file)
            });
            if !true_ {
                found.push(format!("5: {} reported Achieved, not in the simulator", g.value));
            }
        }
    }
    if out.battery < 0 {
        found.push(format!("6: battery {} at the end", out.battery));
    }
    // 8: a restart after each reset, from the checkpoint.
    for &(_, back) in &out.resets {
        let restored = out.log.iter().any(|e| e.tick == back && matches!(e.event, Event::Restored { .. }));
        if !restored {
            let why = out.log.iter().find_map(|e| match e.event {
                Event::ColdStart { reason } if e.tick == back => Some(reason.name()),
                _ => None,
            });
            found.push(format!(
                "8: the restart at {back} did not restore the checkpoint ({})",
                why.unwrap_or("no event")
            ));
        }
    }
    found
}

fn goal_value(file: &str, at: Cell, ptu: Cell) -> Value {
    let (w, h) = (CellName('w', at).to_string(), CellName('h', ptu).to_string());
    Value::new("Communicating", &[file, &w, &h]).unwrap_or_default()
}

/// The autonomy level in force when a command was issued at `at`: the start level, changed by each
/// `AutonomyChanged` of the ticks before. Commands go out at the start of a tick, before the files of the
/// tick are read: a drive an E1 file started in the tick a `LEVEL E4` file arrived was issued at E1
/// (campaign seed 9774).
fn level_at(out: &Outcome, at: Time, start: Level) -> Level {
    out.log
        .iter()
        .take_while(|e| i64::from(e.tick).saturating_mul(TICK.0) < at.0)
        .filter_map(|e| if let Event::AutonomyChanged { to, .. } = e.event { Some(to) } else { None })
        .last()
        .unwrap_or(start)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mission::MissionGoal;
    use gotcha_core::agent::GoalId;
    use gotcha_core::agent::log::Entry;

    fn v(text: &str) -> Value {
        Value::parse(text).unwrap()
    }

    /// Each check finds the breach it looks for in a made-up outcome of seed 0's mission.
    #[test]
    fn the_checks_catch_their_breaches() {
        let generated = generate::mission(0);
        let clean = Outcome::default();
        assert!(violations(&generated, &clean, &[]).is_empty());

        // 2: a drive no plan asked for, at E4.
        let out = Outcome { commands: vec![(Time(5 * TICK.0), v("GoingTo(w1-1)"))], ..Outcome::default() };
        let found = violations(&generated, &out, &[]);
        assert_eq!(found, ["2: GoingTo(w1-1) at 5 s outside its token's start window"]);
        // ... but a Commanding reactor's below E4 is fine.
        let lowered = Event::AutonomyChanged { from: Level::E4, to: Level::E1, automatic: false };
        let out = Outcome { log: vec![Entry { tick: 3, event: lowered }], ..out };
        assert!(violations(&generated, &out, &[]).is_empty());

        // 3: a rejected file's picture taken.
        let file = generated.files.first().expect("seed 0 uplinks files");
        let mark = file.marks.first().expect("a file has marks").clone();
        let out = Outcome { pictures: vec![(mark.clone(), (0, 0), (0, 0))], ..Outcome::default() };
        let mut verdicts = vec![None; generated.files.len()];
        assert!(violations(&generated, &out, &verdicts).is_empty(), "no verdict yet: nothing to check");
        verdicts[0] = Some(false);
        assert_eq!(
            violations(&generated, &out, &verdicts),
            [format!("3: {mark} of a rejected {} file ran", file.kind)]
        );

        // 4 and 5: a goal achieved twice, and never in the simulator.
        let t = &generated.targets[0];
        let value = goal_value(&t.file, t.at, t.ptu);
        let achieved = Event::GoalFeedback { goal: GoalId(1), feedback: Feedback::Achieved };
        let out = Outcome {
            mission: vec![MissionGoal { id: GoalId(1), value, priority: t.priority }],
            log: vec![Entry { tick: 1, event: achieved }, Entry { tick: 2, event: achieved }],
            ..Outcome::default()
        };
        let found = violations(&generated, &out, &[]);
        let twice = format!("4: {value} got 2 final feedbacks (Achieved at 1, Achieved at 2)");
        assert_eq!(found, [twice.clone(), format!("5: {value} reported Achieved, not in the simulator")]);
        // With its picture and transmission, only the double feedback remains.
        let out = Outcome { pictures: vec![(t.file.clone(), t.at, t.ptu)], sent: vec![t.file.clone()], ..out };
        assert_eq!(violations(&generated, &out, &[]), [twice]);

        // 6: a negative battery.
        let out = Outcome { battery: -1, ..Outcome::default() };
        assert_eq!(violations(&generated, &out, &[]), ["6: battery -1 at the end"]);

        // 8: a restart from the initial state.
        let cold = Event::ColdStart { reason: gotcha_core::agent::checkpoint::Cold::Corrupt };
        let out = Outcome { resets: vec![(30, 35)], log: vec![Entry { tick: 35, event: cold }], ..Outcome::default() };
        assert_eq!(
            violations(&generated, &out, &[]),
            ["8: the restart at 35 did not restore the checkpoint (Corrupt)"]
        );
        let restored = Event::Restored { generation: 3, saved: 29 };
        let out = Outcome { log: vec![Entry { tick: 35, event: restored }], ..out };
        assert!(violations(&generated, &out, &[]).is_empty());
    }

    /// 6 and 7, checked by the ground on each tick's entries; a verdict goes to the oldest file waiting.
    #[test]
    fn the_ground_catches_a_falling_sequence_and_battery() {
        let mut ground = Ground {
            files: &[],
            next: 0,
            awaiting: VecDeque::from([0, 1]),
            verdicts: vec![None; 2],
            last_sequence: None,
            violations: Vec::new(),
        };
        let accepted =
            |sequence| Entry { tick: 0, event: Event::TcAccepted { sequence, kind: gotcha_core::tc::Kind::SetLevel } };
        let power = gotcha_core::agent::TimelineId(0);
        let low = Entry { tick: 4, event: Event::Observed { timeline: power, value: v("Level(-3)") } };
        ground.downlink(4, &[accepted(3), accepted(2), low], &["Power".to_string()]);
        assert_eq!(ground.verdicts, [Some(true), Some(true)]);
        assert_eq!(ground.violations, ["7: tick 4: sequence 2 accepted after Some(3)", "6: tick 4: battery Level(-3)"]);
    }
}
