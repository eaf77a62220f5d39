//! An SVG Gantt chart of a mission: one row per timeline, each adopted plan's tokens as planned (a light
//! band from the earliest start to the latest end, an outline from the planned start to the planned end)
//! against what was executed (a solid bar, labelled, for each busy value the timeline was observed
//! holding), with re-plans, plans, goals achieved and lost as markers, over a time axis in seconds.

use crate::mission::Outcome;
use gotcha_core::agent::log::Entry;
use gotcha_core::agent::{Event, Feedback, Tick};
use gotcha_core::time::Time;
use std::fmt::Write;

/// The rows, top to bottom.
pub const ROWS: [&str; 6] = ["RobotBase", "PTU", "Camera", "Communication", "Mission", "Autonomy"];

const LEFT: f64 = 110.0;
const TOP: f64 = 30.0;
const ROW: f64 = 44.0;

/// A value an executive timeline holds at rest: not drawn as executed.
fn resting(value: &str) -> bool {
    ["At(", "Idle", "undefined"].iter().any(|r| value.starts_with(r))
}

/// What a timeline was observed holding: `(from, to, value)` in ticks.
pub fn executed(out: &Outcome, timeline: &str) -> Vec<(Tick, Tick, String)> {
    let end = out.ticks.len() as Tick;
    let mut spans: Vec<(Tick, Tick, String)> = Vec::new();
    for e in &out.log {
        if let Event::Observed { timeline: t, value } = e.event
            && out.timeline(t) == timeline
        {
            if let Some(last) = spans.last_mut() {
                last.1 = e.tick;
            }
            spans.push((e.tick, end, value.to_string()));
        }
    }
    spans.retain(|(from, to, _)| from < to);
    spans
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The chart of `out`, titled `title`.
pub fn svg(out: &Outcome, title: &str) -> String {
    let seconds = |t: Time| t.0 as f64 / 1e6;
    // Up to the last thing that happened or was planned to, and a little more.
    let last_event = out.log.iter().filter(|e| !matches!(e.event, Event::Observed { .. })).map(|e| e.tick).max();
    let last_plan = out.plans.iter().flat_map(|p| p.tokens.iter().map(|t| seconds(t.end.0)));
    let horizon = last_plan.fold(f64::from(last_event.unwrap_or(0)), f64::max).max(10.0) + 10.0;
    let horizon = horizon.min(out.ticks.len().max(1) as f64);
    let scale = (1000.0 / horizon).max(1.0);
    let x = |s: f64| LEFT + s.clamp(0.0, horizon) * scale;
    let width = x(horizon) + 100.0;
    let row_y = |name: &str| ROWS.iter().position(|r| *r == name).map(|i| TOP + i as f64 * ROW);
    let height = TOP + ROWS.len() as f64 * ROW + 60.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" font-family="sans-serif" font-size="10">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(s, r#"<text x="{LEFT}" y="16" font-size="13">{}</text>"#, escape(title));
    // Rows and the time axis.
    for (i, name) in ROWS.iter().enumerate() {
        let y = TOP + i as f64 * ROW;
        let fill = if i % 2 == 0 { "#f6f6f6" } else { "#ffffff" };
        let _ =
            writeln!(s, r#"<rect x="{LEFT}" y="{y}" width="{:.1}" height="{ROW}" fill="{fill}"/>"#, x(horizon) - LEFT);
        let _ = writeln!(s, r#"<text x="6" y="{:.1}" font-size="11">{name}</text>"#, y + ROW / 2.0 + 4.0);
    }
    let axis = TOP + ROWS.len() as f64 * ROW;
    let step =
        [5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0].into_iter().find(|st| horizon / st <= 15.0).unwrap_or(1000.0);
    let mut t = 0.0;
    while t <= horizon {
        let _ = writeln!(
            s,
            r##"<line x1="{0:.1}" y1="{TOP}" x2="{0:.1}" y2="{1:.1}" stroke="#ddd"/><text x="{0:.1}" y="{2:.1}" text-anchor="middle">{t}</text>"##,
            x(t),
            axis + 4.0,
            axis + 16.0
        );
        t += step;
    }
    let _ = writeln!(s, r#"<text x="{:.1}" y="{:.1}" text-anchor="end">seconds</text>"#, x(horizon), axis + 30.0);
    // Planned: every adopted plan's tokens.
    for (n, plan) in out.plans.iter().enumerate() {
        for gotcha_core::agent::planning::PlanToken { timeline, value, start, end, .. } in &plan.tokens {
            let Some(y) = row_y(out.timeline(*timeline)) else { continue };
            let (from, to) = (x(seconds(start.0)), x(seconds(end.1)));
            let (planned_from, planned_to) = (x(seconds(start.0)), x(seconds(end.0)));
            let tip = format!(
                "plan {}: {value}, start [{}, {}] s, end [{}, {}] s",
                n + 1,
                seconds(start.0),
                seconds(start.1),
                seconds(end.0),
                seconds(end.1)
            );
            let _ = writeln!(
                s,
                r##"<g class="planned"><title>{}</title><rect x="{from:.1}" y="{:.1}" width="{:.1}" height="16" fill="#cfe0f5" opacity="0.6"/><rect x="{planned_from:.1}" y="{:.1}" width="{:.1}" height="12" fill="none" stroke="#3b6fb6"/></g>"##,
                escape(&tip),
                y + 4.0,
                (to - from).max(1.0),
                y + 6.0,
                (planned_to - planned_from).max(1.0)
            );
        }
    }
    // Executed: what the timelines were observed holding.
    for name in ROWS {
        let Some(y) = row_y(name) else { continue };
        let state_row = matches!(name, "Mission" | "Autonomy");
        for (from, to, value) in executed(out, name) {
            if !state_row && resting(&value) {
                continue;
            }
            let (class, fill) = match value.as_str() {
                _ if value.starts_with("Failed") || value == "NoPlan" => ("failed", "#c0392b"),
                _ if state_row => ("state", "#8e9aaf"),
                _ => ("exec", "#2e7d32"),
            };
            let (a, b) = (x(f64::from(from)), x(f64::from(to)));
            // Labelled inside when the label fits (about 5.5 px a character), else just after the bar.
            let (at, color) = if (b - a) >= 5.5 * value.len() as f64 { (a + 2.0, "white") } else { (b + 2.0, "black") };
            let label = format!(r#"<text x="{at:.1}" y="{:.1}" fill="{color}">{}</text>"#, y + 32.5, escape(&value));
            let _ = writeln!(
                s,
                r#"<g class="{class}"><title>{} from {from} s to {to} s</title><rect x="{a:.1}" y="{:.1}" width="{:.1}" height="14" fill="{fill}"/>{label}</g>"#,
                escape(&value),
                y + 22.0,
                (b - a).max(1.5),
            );
        }
    }
    markers(&mut s, out, &x, axis);
    let legend = axis + 46.0;
    let _ = writeln!(
        s,
        r##"<g font-size="10"><rect x="{LEFT}" y="{0}" width="14" height="8" fill="#cfe0f5"/><text x="{1}" y="{2}">planned window (earliest start to latest end)</text><rect x="{3}" y="{0}" width="14" height="8" fill="none" stroke="#3b6fb6"/><text x="{4}" y="{2}">planned start to end</text><rect x="{5}" y="{0}" width="14" height="8" fill="#2e7d32"/><text x="{6}" y="{2}">executed</text><line x1="{7}" y1="{0}" x2="{7}" y2="{8}" stroke="#e67e22" stroke-width="2"/><text x="{9}" y="{2}">re-plan</text><text x="{10}" y="{2}" fill="#1b5e20">&#9670; goal achieved</text></g>"##,
        legend - 7.0,
        LEFT + 18.0,
        legend + 1.0,
        LEFT + 260.0,
        LEFT + 278.0,
        LEFT + 390.0,
        LEFT + 408.0,
        LEFT + 470.0,
        legend + 1.0,
        LEFT + 476.0,
        LEFT + 530.0
    );
    s.push_str("</svg>\n");
    s
}

/// Re-plans (orange lines), plans (blue ticks), goals achieved (green diamonds on the Mission row) and
/// no plan (red lines).
fn markers(s: &mut String, out: &Outcome, x: &dyn Fn(f64) -> f64, axis: f64) {
    let mission_y = TOP + 4.0 * ROW;
    for Entry { tick, event } in &out.log {
        let at = x(f64::from(*tick));
        match event {
            Event::Replanning { reason } => {
                let _ = writeln!(
                    s,
                    r##"<g class="replan"><title>re-planning at {tick} s: {}</title><line x1="{at:.1}" y1="{TOP}" x2="{at:.1}" y2="{axis}" stroke="#e67e22" stroke-width="2" opacity="0.8"/></g>"##,
                    reason.name()
                );
            }
            Event::NoPlan => {
                let _ = writeln!(
                    s,
                    r##"<g class="noplan"><title>no plan at {tick} s</title><line x1="{at:.1}" y1="{TOP}" x2="{at:.1}" y2="{axis}" stroke="#c0392b" stroke-width="2"/></g>"##
                );
            }
            Event::PlanReady { steps, metric } => {
                let _ = writeln!(
                    s,
                    r##"<g class="plan"><title>plan ready at {tick} s: {steps} steps, metric {metric}</title><path d="M{at:.1} {TOP:.1} l-4 -7 h8 z" fill="#3b6fb6"/></g>"##
                );
            }
            Event::GoalFeedback { goal, feedback: Feedback::Achieved } => {
                let Some(g) = out.mission.iter().find(|g| g.id == *goal) else { continue };
                let _ = writeln!(
                    s,
                    r##"<g class="achieved"><title>goal {} achieved at {tick} s: {}</title><path d="M{at:.1} {y:.1} l6 6 l-6 6 l-6 -6 z" fill="#1b5e20"/></g>"##,
                    goal.0,
                    escape(&g.value.to_string()),
                    y = mission_y + 2.0
                );
            }
            _ => {}
        }
    }
}
