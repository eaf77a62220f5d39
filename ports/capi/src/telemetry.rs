//! Each transaction-log entry as one JSON line for `gotcha_platform_telemetry`:
//! `{"tick":12,"id":2,"event":"GoalFeedback","goal":1,"feedback":"Achieved"}`. The id is the event's
//! telemetry id (gotcha-core's `Event::id`, never reused); timelines are named, values written as text.

use crate::text::JsonLine;
use gotcha_core::agent::{Event, Timelines};

/// Bytes of one telemetry line, its NUL included (the longest event, a dispatch with a three-argument
/// value, takes about 160).
pub const GOTCHA_TELEMETRY_LINE: usize = 256;

/// Telemetry id of a load error (`gotcha_load`): the file and why, outside gotcha-core's event ids.
pub const GOTCHA_EVENT_LOAD_ERROR: u16 = 0x100;

/// `entry` of tick `tick` as a JSON line, and its telemetry id.
pub fn render(tick: u32, event: &Event, timelines: &Timelines) -> (u16, JsonLine<GOTCHA_TELEMETRY_LINE>) {
    let id = event.id();
    let mut l = JsonLine::new();
    let name = |t| timelines.name(t).unwrap_or("?");
    l.raw(format_args!("{{\"tick\":{tick},\"id\":{id}"));
    match *event {
        Event::GoalPosted { goal, timeline, value, from } => {
            l.string("event", &"GoalPosted");
            l.field("goal", &goal.0);
            l.string("timeline", &name(timeline));
            l.string("value", &value);
            match from {
                Some(r) => l.field("reactor", &r),
                None => l.string("from", &"ground"),
            }
        }
        Event::GoalFeedback { goal, feedback } => {
            l.string("event", &"GoalFeedback");
            l.field("goal", &goal.0);
            l.string("feedback", &format_args!("{feedback:?}"));
        }
        Event::Observed { timeline, value } => {
            l.string("event", &"Observed");
            l.string("timeline", &name(timeline));
            l.string("value", &value);
        }
        Event::Dispatched { step, goal, timeline, value } => {
            l.string("event", &"Dispatched");
            l.field("step", &step);
            l.field("goal", &goal.0);
            l.string("timeline", &name(timeline));
            l.string("value", &value);
        }
        Event::PlanReady { steps, metric } => {
            l.string("event", &"PlanReady");
            l.field("steps", &steps);
            l.field("metric", &metric);
        }
        Event::Replanning { reason } => {
            l.string("event", &"Replanning");
            l.string("reason", &format_args!("{reason:?}"));
        }
        Event::NoPlan => l.string("event", &"NoPlan"),
        Event::ReactorFailed { reactor } => {
            l.string("event", &"ReactorFailed");
            l.field("reactor", &reactor);
        }
        Event::LatencyExceeded { reactor } => {
            l.string("event", &"LatencyExceeded");
            l.field("reactor", &reactor);
        }
        Event::Lost { entries } => {
            l.string("event", &"Lost");
            l.field("entries", &entries);
        }
        Event::ProblemError => l.string("event", &"ProblemError"),
        Event::PlanInvalid => l.string("event", &"PlanInvalid"),
        Event::TcAccepted { sequence, kind } => {
            l.string("event", &"TcAccepted");
            l.field("sequence", &sequence);
            l.string("kind", &kind);
        }
        Event::TcRejected(r) => {
            l.string("event", &"TcRejected");
            l.field("line", &r.line);
            l.field("reason", &r.reason.code());
            l.string("text", &r);
            match r.sequence {
                Some(s) => l.field("sequence", &s),
                None => l.field("sequence", &"null"),
            }
        }
        Event::AutonomyChanged { from, to, automatic } => {
            l.string("event", &"AutonomyChanged");
            l.string("from", &from);
            l.string("to", &to);
            l.field("automatic", &automatic);
        }
        Event::CommandFailed { goal } => {
            l.string("event", &"CommandFailed");
            l.field("goal", &goal.0);
        }
        Event::DeadlineMissed { goal } => {
            l.string("event", &"DeadlineMissed");
            l.field("goal", &goal.0);
        }
        // An event added to the core later: its id, and its debug text.
        other => {
            l.string("event", &"Other");
            l.string("debug", &format_args!("{other:?}"));
        }
    }
    if l.truncated {
        // Cut short: a parser still gets a closed object and knows it was cut.
        return (id, truncated(tick, id));
    }
    l.raw(format_args!("}}"));
    if l.truncated {
        return (id, truncated(tick, id));
    }
    (id, l)
}

fn truncated(tick: u32, id: u16) -> JsonLine<GOTCHA_TELEMETRY_LINE> {
    let mut l = JsonLine::new();
    l.raw(format_args!("{{\"tick\":{tick},\"id\":{id},\"truncated\":true}}"));
    l
}
