//! Each transaction-log entry as one JSON line for `gotcha_platform_telemetry`, as gotcha-core's
//! telemetry writes it (`gotcha_core::agent::telemetry`, which lists every event's fields and their JSON
//! types): `{"tick":12,"id":2,"event":"GoalFeedback","goal":1,"feedback":"Achieved"}`. The id is the
//! event's telemetry id (`Event::id`, never reused); timelines are named, values written as text. And as
//! one space packet for `gotcha_platform_packet` (`gotcha_core::agent::pus`).

use crate::text::CText;
use gotcha_core::agent::pus::{self, PacketWriter};
use gotcha_core::agent::telemetry::{self, Record, TimelineNames};

/// Bytes of one telemetry line, its NUL included (the longest, a plan token with names of the longest
/// and extreme times, takes 316). A line that does not fit is sent as
/// `{"tick":12,"id":4,"truncated":true}`.
pub const GOTCHA_TELEMETRY_LINE: usize = 316;

/// Bytes of the longest space packet `gotcha_platform_packet` gets: 19 of headers, 6 of report fields,
/// a JSON line (`GOTCHA_TELEMETRY_LINE` without its NUL), 2 of CRC.
pub const GOTCHA_MAX_PACKET: usize = 342;

// The core cuts the lines and sizes the packets: the header's numbers are its.
const _: () = assert!(GOTCHA_TELEMETRY_LINE == telemetry::MAX_LINE + 1 && GOTCHA_MAX_PACKET == pus::MAX_PACKET);

/// Telemetry id of a load error (`gotcha_load`): the file and why, outside gotcha-core's event ids.
pub const GOTCHA_EVENT_LOAD_ERROR: u16 = 0x100;

/// `record` (a log entry, a plan's token) as a JSON line, and its telemetry id.
pub fn render<R: Record, N: TimelineNames + ?Sized>(record: &R, timelines: &N) -> (u16, CText<GOTCHA_TELEMETRY_LINE>) {
    // A line of at most MAX_LINE bytes, without NUL: it fits.
    let line = CText::of(&telemetry::line(record, timelines)).unwrap_or(CText::EMPTY);
    (record.id(), line)
}

/// `record` as its space packet, written into `out` by the controller's `writer`.
pub fn packet<'o, R: Record, N: TimelineNames + ?Sized>(
    writer: &mut PacketWriter,
    record: &R,
    timelines: &N,
    out: &'o mut [u8; GOTCHA_MAX_PACKET],
) -> &'o [u8] {
    // MAX_PACKET bytes hold every packet: never empty.
    writer.write(record, timelines, out).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use gotcha_core::agent::log::Entry;
    use gotcha_core::agent::{Event, GoalId, TimelineId};
    use gotcha_core::limits::{MAX_NAME, MAX_VALUE_ARGS};
    use gotcha_core::tc::{Reason, Rejection};
    use gotcha_core::value::Value;
    use std::string::String;
    use std::vec::Vec;

    #[test]
    fn the_longest_lines_fit_and_a_line_that_does_not_is_marked_truncated() {
        let long = "n".repeat(MAX_NAME);
        let args: Vec<&str> = (0..MAX_VALUE_ARGS).map(|_| long.as_str()).collect();
        let value = Value::new(&long, &args).unwrap();
        let names = [long.clone()];
        let goal = Event::GoalPosted { goal: GoalId(u16::MAX), timeline: TimelineId(0), value, from: Some(u8::MAX) };
        let rejections =
            Reason::ALL.map(|reason| Event::TcRejected(Rejection { line: u32::MAX, reason, sequence: Some(u32::MAX) }));
        for event in rejections.into_iter().chain([goal]) {
            let (id, line) = render(&Entry { tick: u32::MAX, event }, &names[..]);
            assert_eq!(id, event.id());
            assert!(!line.as_str().contains(r#""truncated":true"#), "{}", line.as_str());
            assert!(line.as_str().ends_with('}'), "{}", line.as_str());
        }
        // A timeline name longer than any the agent allows, to force the cut.
        let names = [String::from("x").repeat(GOTCHA_TELEMETRY_LINE)];
        let event = Event::Observed { timeline: TimelineId(0), value: Value::default() };
        let (id, line) = render(&Entry { tick: 12, event }, &names[..]);
        assert_eq!((id, line.as_str()), (3, r#"{"tick":12,"id":3,"truncated":true}"#));
    }
}
