//! The telemetry JSON lines are the same bytes from the hosted downlink (`telemetry.jsonl`, written by
//! `gotcha_hosted::uplink::Downlink`) and from the C ABI (`gotcha_capi::telemetry::render`, the lines
//! `gotcha_platform_telemetry` gets) for the same log, and each line is the schema that
//! `gotcha_core::agent::telemetry` documents; so are the space packets of the downlink's `tm.bin` and
//! the C ABI's (`gotcha_capi::telemetry::packet`, what `gotcha_platform_packet` gets), one per line,
//! each ending with its line (`gotcha_core::agent::pus`). The runs: the seed mission, its goals uplinked
//! as an E4 file, the malformed files, the impossible goal and a reset (between them most events,
//! rejections with and without a sequence number). The C ABI's renderer and packet writer run here on the hosted mission's log, each entry carried over
//! to the flight profile's types (the C ABI is flight code: its core is another crate than the hosted
//! tools' ground profile, with the same sources).

use gotcha_capi::telemetry::{GOTCHA_MAX_PACKET, packet, render};
use gotcha_core::agent::log::Entry;
use gotcha_hosted::mission::{self, Scenario};
use gotcha_hosted::scenario;
use gotcha_hosted::uplink::Downlink;
use serde_json::Value;
use std::collections::BTreeSet;
use std::fs;
use std::path::Path;

/// A field's name and the JSON types it may have.
type Field = (&'static str, &'static [&'static str]);

/// The documented fields of each event, in order.
const SCHEMA: [(u16, &str, &[Field]); 26] = [
    (1, "GoalPosted", &[("goal", N), ("timeline", S), ("value", S), ("from", S), ("reactor", N_OR_NULL)]),
    (2, "GoalFeedback", &[("goal", N), ("feedback", S)]),
    (3, "Observed", &[("timeline", S), ("value", S)]),
    (4, "Dispatched", &[("step", N), ("goal", N), ("timeline", S), ("value", S)]),
    (5, "PlanReady", &[("steps", N), ("metric", N)]),
    (6, "Replanning", &[("reason", S)]),
    (7, "NoPlan", &[]),
    (8, "ReactorFailed", &[("reactor", N)]),
    (9, "LatencyExceeded", &[("reactor", N)]),
    (10, "Lost", &[("entries", N)]),
    (11, "ProblemError", &[]),
    (12, "PlanInvalid", &[]),
    (13, "TcAccepted", &[("sequence", N), ("kind", S)]),
    (14, "TcRejected", &[("line", N), ("reason", S), ("code", N), ("text", S), ("sequence", N_OR_NULL)]),
    (15, "AutonomyChanged", &[("from", S), ("to", S), ("automatic", B)]),
    (16, "CommandFailed", &[("goal", N)]),
    (17, "DeadlineMissed", &[("goal", N)]),
    (18, "CapacityExceeded", &[("limit", S), ("capacity", N)]),
    (19, "Restored", &[("generation", N), ("saved", N)]),
    (20, "ColdStart", &[("reason", S)]),
    (21, "CheckpointFailed", &[("reason", S), ("slot", N)]),
    (22, "TcStarted", &[("sequence", N), ("index", N)]),
    (23, "TcCompleted", &[("sequence", N), ("index", N)]),
    (24, "TcFailed", &[("sequence", N), ("index", N), ("cause", S)]),
    (26, "GoalDeferred", &[("goal", N)]),
    (27, "GoalImpossible", &[("goal", N)]),
];
const N: &[&str] = &["number"];
const S: &[&str] = &["string"];
const B: &[&str] = &["bool"];
const N_OR_NULL: &[&str] = &["number", "null"];

fn json_type(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "bool",
        Value::Number(_) => "number",
        Value::String(_) => "string",
        Value::Array(_) => "array",
        Value::Object(_) => "object",
    }
}

/// Runs `scenario`, downlinks its log as `gotcha run` does and renders it through the C ABI; checks
/// each line and returns them parsed.
fn lines_of(name: &str, scenario: &Scenario) -> Vec<Value> {
    let out = mission::run(scenario, |_, _, _| {});
    let dir = std::env::temp_dir().join(format!("gotcha-telemetry-{}-{name}", std::process::id()));
    let mut downlink = Downlink::create(&dir).unwrap();
    downlink.entries(&out.log, &out.timelines).unwrap();
    drop(downlink);
    let hosted = fs::read_to_string(dir.join("telemetry.jsonl")).unwrap();
    let tm = fs::read(dir.join("tm.bin")).unwrap();
    fs::remove_dir_all(&dir).unwrap();
    let hosted: Vec<&str> = hosted.lines().collect();
    assert_eq!(hosted.len(), out.log.len(), "{name}: one line per entry");
    let packets = split_packets(&tm);
    assert_eq!(packets.len(), out.log.len(), "{name}: one packet per entry");
    let mut writer = flight::agent::pus::PacketWriter::new(flight::time::Duration(mission::TICK.0));
    let mut parsed = Vec::new();
    for ((entry, line), hosted_packet) in out.log.iter().zip(hosted).zip(packets) {
        let (id, c) = render(&flight_entry(entry), out.timelines.as_slice());
        assert_eq!(c.as_str(), line, "{name}: the C ABI's line differs from the downlink's");
        assert_eq!(id, entry.event.id());
        let mut buffer = [0; GOTCHA_MAX_PACKET];
        let c_packet = packet(&mut writer, &flight_entry(entry), out.timelines.as_slice(), &mut buffer);
        assert_eq!(c_packet, hosted_packet, "{name}: the C ABI's packet differs from the downlink's: {line}");
        assert!(hosted_packet[..hosted_packet.len() - 2].ends_with(line.as_bytes()), "{name}: {line}");
        let v: Value = serde_json::from_str(line).unwrap_or_else(|e| panic!("{name}: {e}: {line}"));
        let (_, event, fields) = SCHEMA.iter().find(|(i, ..)| *i == id).unwrap_or_else(|| panic!("id {id}: {line}"));
        let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
        let documented: Vec<&str> = ["tick", "id", "event"].into_iter().chain(fields.iter().map(|(k, _)| *k)).collect();
        assert_eq!(keys, documented, "{line}");
        assert!(v["tick"].as_u64() == Some(u64::from(entry.tick)) && v["id"].as_u64() == Some(u64::from(id)));
        assert_eq!(v["event"], *event);
        for (key, types) in *fields {
            assert!(types.contains(&json_type(&v[key])), "{key} of {line}");
        }
        parsed.push(v);
    }
    parsed
}

/// The space packets of a `tm.bin`, each as long as its primary header's data length says.
fn split_packets(mut tm: &[u8]) -> Vec<&[u8]> {
    let mut packets = Vec::new();
    while tm.len() >= 6 {
        let (packet, rest) = tm.split_at(usize::from(u16::from_be_bytes([tm[4], tm[5]])) + 7);
        packets.push(packet);
        tm = rest;
    }
    assert!(tm.is_empty(), "tm.bin ends with {} bytes of no packet", tm.len());
    packets
}

/// `entry` as the flight profile's type, field by field.
fn flight_entry(entry: &Entry) -> flight::agent::log::Entry {
    use flight::agent::{Event as F, Feedback, GoalId, Replan, TimelineId};
    use gotcha_core::agent::Event as G;
    let value = |v: gotcha_core::value::Value| flight::value::Value::parse(&v.to_string()).unwrap();
    let goal = |g: gotcha_core::agent::GoalId| GoalId(g.0);
    let timeline = |t: gotcha_core::agent::TimelineId| TimelineId(t.0);
    let level = |l: gotcha_core::tc::Level| flight::tc::Level::parse(l.as_str()).unwrap();
    let feedback = |f: gotcha_core::agent::Feedback| {
        [Feedback::Accepted, Feedback::Rejected, Feedback::Achieved, Feedback::Dropped, Feedback::Failed][f as usize]
    };
    let replan = |r: gotcha_core::agent::Replan| {
        [Replan::Goals, Replan::Unexpected, Replan::MissedBound, Replan::ActionFailed, Replan::Refined][r as usize]
    };
    let event = match entry.event {
        G::GoalPosted { goal: g, timeline: t, value: v, from } => {
            F::GoalPosted { goal: goal(g), timeline: timeline(t), value: value(v), from }
        }
        G::GoalFeedback { goal: g, feedback: f } => F::GoalFeedback { goal: goal(g), feedback: feedback(f) },
        G::Observed { timeline: t, value: v } => F::Observed { timeline: timeline(t), value: value(v) },
        G::Dispatched { step, goal: g, timeline: t, value: v } => {
            F::Dispatched { step, goal: goal(g), timeline: timeline(t), value: value(v) }
        }
        G::PlanReady { steps, metric } => {
            F::PlanReady { steps, metric: flight::num::Fixed::parse(&metric.to_string()).unwrap() }
        }
        G::Replanning { reason } => F::Replanning { reason: replan(reason) },
        G::NoPlan => F::NoPlan,
        G::ReactorFailed { reactor } => F::ReactorFailed { reactor },
        G::LatencyExceeded { reactor } => F::LatencyExceeded { reactor },
        G::Lost { entries } => F::Lost { entries },
        G::ProblemError => F::ProblemError,
        G::PlanInvalid => F::PlanInvalid,
        G::TcAccepted { sequence, kind } => F::TcAccepted {
            sequence,
            kind: match kind {
                gotcha_core::tc::Kind::Commands(l) => flight::tc::Kind::Commands(level(l)),
                gotcha_core::tc::Kind::SetLevel => flight::tc::Kind::SetLevel,
                gotcha_core::tc::Kind::Stop => flight::tc::Kind::Stop,
            },
        },
        G::TcRejected(r) => {
            let at = gotcha_core::tc::Reason::ALL.iter().position(|x| *x == r.reason).unwrap();
            let reason = flight::tc::Reason::ALL[at];
            F::TcRejected(flight::tc::Rejection { line: r.line, reason, sequence: r.sequence })
        }
        G::AutonomyChanged { from, to, automatic } => {
            F::AutonomyChanged { from: level(from), to: level(to), automatic }
        }
        G::CommandFailed { goal: g } => F::CommandFailed { goal: goal(g) },
        G::DeadlineMissed { goal: g } => F::DeadlineMissed { goal: goal(g) },
        G::GoalDeferred { goal: g } => F::GoalDeferred { goal: goal(g) },
        G::GoalImpossible { goal: g } => F::GoalImpossible { goal: goal(g) },
        G::Restored { generation, saved } => F::Restored { generation, saved },
        G::TcStarted { sequence, index } => F::TcStarted { sequence, index },
        G::TcCompleted { sequence, index } => F::TcCompleted { sequence, index },
        G::TcFailed { sequence, index, cause } => {
            use flight::agent::TcFailure;
            let all = [TcFailure::Refused, TcFailure::Failed, TcFailure::Dropped, TcFailure::Aborted];
            F::TcFailed { sequence, index, cause: all[cause as usize] }
        }
        G::ColdStart { reason } => {
            use flight::agent::checkpoint::Cold;
            let all = [Cold::Empty, Cold::Corrupt, Cold::OtherTexts, Cold::OtherVersion, Cold::Undecodable];
            F::ColdStart { reason: all[reason as usize] }
        }
        other => panic!("no flight counterpart written for {other:?}"),
    };
    flight::agent::log::Entry { tick: entry.tick, event }
}

#[test]
fn the_downlink_and_the_c_abi_write_the_same_documented_lines() {
    let file = |name: &str| {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../domains/rover/scenarios/{name}.toml"));
        scenario::load(&path).unwrap_or_else(|e| panic!("{e}")).scenario
    };
    let mut lines = lines_of("seed", &Scenario::seed());
    for name in ["e4-goals", "malformed", "impossible", "reset-drive"] {
        lines.extend(lines_of(name, &file(name)));
    }
    // What the runs covered: every event but the faults they do not have, both forms of the optional
    // fields.
    let seen: BTreeSet<&str> = lines.iter().map(|l| l["event"].as_str().unwrap()).collect();
    for event in [
        "GoalPosted",
        "GoalFeedback",
        "Observed",
        "Dispatched",
        "PlanReady",
        "Replanning",
        "NoPlan",
        "TcAccepted",
        "TcRejected",
        "AutonomyChanged",
        "ColdStart",
        "Restored",
        "TcStarted",
        "TcCompleted",
        "TcFailed",
    ] {
        assert!(seen.contains(event), "no {event} line");
    }
    let has = |event: &str, key: &str, v: Value| lines.iter().any(|l| l["event"] == event && l[key] == v);
    assert!(has("GoalPosted", "from", "ground".into()) && has("GoalPosted", "reactor", Value::Null));
    assert!(has("GoalPosted", "from", "reactor".into()) && has("GoalPosted", "reactor", 0.into()));
    assert!(has("TcRejected", "sequence", Value::Null) && has("TcRejected", "sequence", 12.into()));
    assert!(has("TcRejected", "reason", "BadCrc".into()) && has("TcRejected", "code", 2.into()));
    assert!(lines.iter().any(|l| l["event"] == "PlanReady" && l["metric"].as_f64() == Some(119.001)));
}
