//! Telemetry as CCSDS space packets with PUS-C secondary headers, the form mission control systems
//! read: each transaction-log [`Entry`] (and each token of an adopted plan) becomes one TM packet ([`PacketWriter::write`]), for the hosted
//! downlink's `tm.bin` and the C ABI's `gotcha_platform_packet` alike. The headers and the packet error
//! control are written here, field by field as the table says (the `spacepackets` crate did it first,
//! but its proc-macro dependencies doubled the flight core's build time); an independent implementation,
//! the PyPI `spacepackets` package, decodes them in `tests/pus/`. The data ends with the entry's JSON line
//! ([`telemetry::line`], the schema of [`super::telemetry`]), so that every packet describes itself.
//!
//! # Packet
//! Every field is big-endian.
//!
//! | bytes | field | value |
//! |---|---|---|
//! | 0-5 | CCSDS primary header | version 0, packet type TM (0), secondary header flag 1, APID [`APID`] (100: the rover's controller), sequence flags `11` (unsegmented), sequence count (14 bits: 0 for the writer's first packet, then +1 per packet, wrapping), packet data length (the packet's bytes - 7) |
//! | 6 | PUS version, time reference status | `0x20`: PUS-C (2), spacecraft time reference status 0 |
//! | 7, 8 | service type, message subtype | the report's, below |
//! | 9-10 | message type counter | one counter per message type (service type and subtype): 0 for its first packet, then +1, wrapping |
//! | 11-12 | destination ID | 0 (ground) |
//! | 13-18 | time | CUC 4+2 without P-field: whole seconds (32 bits) and the fraction in 2^-16 s (16 bits, rounded down) since the agent's time origin, the start of tick 0 (the entry's tick times the tick length) |
//! | 19-... | source data | the report's fields, below, then the entry's JSON line ([`MAX_LINE`] bytes at most, no newline) |
//! | last 2 | packet error control | CRC-16/CCITT-FALSE (polynomial 0x1021, initial value 0xFFFF) of every byte before it |
//!
//! A packet has [`MAX_PACKET`] bytes at most. The counts start at 0 with the writer: at every
//! `gotcha_load` on board (after a processor reset too: ground sees the `Restored` or `ColdStart`
//! report), once per run on the ground (`gotcha run`).
//!
//! # Reports
//! | event | service, subtype | fields before the JSON line |
//! |---|---|---|
//! | `TcAccepted` | 1,1 successful acceptance verification | request ID |
//! | `TcRejected` | 1,2 failed acceptance verification | request ID, failure code (16 bits: the reason's code, [`Reason::code`]); the JSON line is the failure data |
//! | `TcStarted` | 1,3 successful start of execution | request ID |
//! | `TcCompleted` | 1,7 successful completion of execution | request ID |
//! | `TcFailed` | 1,8 failed completion of execution | request ID, failure code (16 bits: the cause's, [`TcFailure::code`]: `Refused` 0, `Failed` 1, `Dropped` 2, `Aborted` 3); the JSON line is the failure data |
//! | `GoalPosted`, `GoalFeedback`, `GoalDeferred`, `Observed`, `Dispatched`, `PlanReady`, `PlanToken` (each token of an adopted plan, [`super::telemetry::PlanEntry`]), `Replanning`, `AutonomyChanged`, `Restored`, `ColdStart` | 5,1 informative event | event ID (16 bits: the event's telemetry id, [`Event::id`]) |
//! | `LatencyExceeded`, `Lost`, `DeadlineMissed`, `GoalImpossible` | 5,2 low-severity anomaly | event ID |
//! | `NoPlan`, `ProblemError`, `CommandFailed`, `CapacityExceeded`, `CheckpointFailed` | 5,3 medium-severity anomaly | event ID |
//! | `ReactorFailed`, `PlanInvalid` | 5,4 high-severity anomaly | event ID |
//!
//! The **request ID** names the telecommand file the report verifies, as the packet ID and sequence
//! control of a telecommand packet carrying it would: 4 bytes, version 0, packet type TC (1), secondary
//! header flag 1, APID 100 (the file's destination, this controller), sequence flags `11`, sequence count
//! the file's sequence number modulo 2^14 (0 for a file rejected before its sequence number was read;
//! the JSON line has the whole number, or `null`). A file's telecommands share its request ID: the
//! execution reports tell them apart by the `index` of their JSON line (PUS has no step field in 1,3,
//! 1,7 and 1,8).

use super::log::Event;
use super::telemetry::{self, MAX_LINE, Record, TimelineNames};
use crate::time::{Duration, Time, UNITS_PER_SECOND};
use heapless::Vec;
#[cfg(doc)]
use {
    super::log::{Entry, TcFailure},
    crate::tc::Reason,
};

/// The application process ID of the rover's controller: the source of every packet and the
/// destination of the telecommand files ([`request_id`]).
pub const APID: u16 = 100;
// An APID has 11 bits (2047 is the idle packets').
const _: () = assert!(APID < 0x7FF);

/// Secondary header flag, in the first 16 bits of the primary header.
const SECONDARY_HEADER: u16 = 0x0800;
/// Packet type TC, in the same bits.
const TC: u16 = 0x1000;
/// Sequence flags `11` (unsegmented) above the 14-bit sequence count.
const UNSEGMENTED: u16 = 0xC000;
/// The 14 bits of a sequence count.
const COUNT: u16 = 0x3FFF;
/// PUS version 2 (PUS-C) and spacecraft time reference status 0.
const PUS_C: u8 = 0x20;

/// The destination ID of every packet: ground.
pub const DESTINATION: u16 = 0;

/// Bytes before the source data: the primary header (6), the PUS-C secondary header (7) and its time
/// field (6).
pub const HEADERS: usize = 19;

/// The report's fields before the JSON line, at most: a request ID and a failure code.
const MAX_FIELDS: usize = 6;

/// Bytes of the packet error control.
const CRC: usize = 2;

/// Bytes of the longest packet: a failure report with a JSON line of [`MAX_LINE`] bytes.
pub const MAX_PACKET: usize = HEADERS + MAX_FIELDS + MAX_LINE + CRC;

/// Message type counters: service 1's subtypes 1 to 8, then service 5's 1 to 4.
const COUNTERS: usize = 12;

/// The severity of an event report: its service 5 subtype.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[repr(u8)]
pub enum Severity {
    Informative = 1,
    Low = 2,
    Medium = 3,
    High = 4,
}

/// What an entry is reported as (the module's table).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Report {
    /// TM[1,1]: the telecommand file of sequence number `file` was accepted.
    Accepted { file: u32 },
    /// TM[1,2]: a telecommand file was rejected (`file`: its sequence number, if it was read), for the
    /// reason of failure code `code`.
    Rejected { file: Option<u32>, code: u16 },
    /// TM[1,3]: a telecommand of file `file` started.
    Started { file: u32 },
    /// TM[1,7]: a telecommand of file `file` completed.
    Completed { file: u32 },
    /// TM[1,8]: a telecommand of file `file` did not complete, for the cause of failure code `code`.
    Failed { file: u32, code: u16 },
    /// TM[5,severity]: an event report.
    Event(Severity),
}

impl Report {
    /// Its service type and message subtype.
    pub const fn message_type(self) -> (u8, u8) {
        match self {
            Report::Accepted { .. } => (1, 1),
            Report::Rejected { .. } => (1, 2),
            Report::Started { .. } => (1, 3),
            Report::Completed { .. } => (1, 7),
            Report::Failed { .. } => (1, 8),
            Report::Event(severity) => (5, severity as u8),
        }
    }
}

/// How `event` is reported.
pub fn report(event: &Event) -> Report {
    use Severity::{High, Informative, Low, Medium};
    match event {
        Event::TcAccepted { sequence, .. } => Report::Accepted { file: *sequence },
        Event::TcRejected(r) => Report::Rejected { file: r.sequence, code: r.reason.code() },
        Event::TcStarted { sequence, .. } => Report::Started { file: *sequence },
        Event::TcCompleted { sequence, .. } => Report::Completed { file: *sequence },
        Event::TcFailed { sequence, cause, .. } => Report::Failed { file: *sequence, code: cause.code() },
        Event::GoalPosted { .. }
        | Event::GoalFeedback { .. }
        | Event::GoalDeferred { .. }
        | Event::Observed { .. }
        | Event::Dispatched { .. }
        | Event::PlanReady { .. }
        | Event::Replanning { .. }
        | Event::AutonomyChanged { .. }
        | Event::Restored { .. }
        | Event::ColdStart { .. } => Report::Event(Informative),
        Event::LatencyExceeded { .. }
        | Event::Lost { .. }
        | Event::DeadlineMissed { .. }
        | Event::GoalImpossible { .. } => Report::Event(Low),
        Event::NoPlan
        | Event::ProblemError
        | Event::CommandFailed { .. }
        | Event::CapacityExceeded { .. }
        | Event::CheckpointFailed { .. } => Report::Event(Medium),
        Event::ReactorFailed { .. } | Event::PlanInvalid => Report::Event(High),
    }
}

/// The request ID of the telecommand file of sequence number `file` (the module doc says how it is made).
pub fn request_id(file: Option<u32>) -> [u8; 4] {
    let count = (file.unwrap_or(0) & u32::from(COUNT)) as u16;
    let ([a, b], [c, d]) = ((TC | SECONDARY_HEADER | APID).to_be_bytes(), (UNSEGMENTED | count).to_be_bytes());
    [a, b, c, d]
}

/// CRC-16/CCITT-FALSE: polynomial 0x1021, initial value 0xFFFF, no reflection, no final xor; check value
/// `crc16(b"123456789") == 0x29B1`. Bitwise: packets are a few hundred bytes.
fn crc16(bytes: &[u8]) -> u16 {
    let mut crc = 0xFFFF_u16;
    for &b in bytes {
        crc ^= u16::from(b) << 8;
        for _ in 0..8 {
            crc = if crc & 0x8000 != 0 { (crc << 1) ^ 0x1021 } else { crc << 1 };
        }
    }
    crc
}

/// `time` as CUC 4+2: whole seconds, then the fraction in 2^-16 s, rounded down (a time before the
/// origin is 0; seconds saturate at 2^32 - 1).
fn cuc(time: Time) -> [u8; 6] {
    let micros = time.0.max(0);
    let seconds = u32::try_from(micros / UNITS_PER_SECOND).unwrap_or(u32::MAX);
    let fraction = u16::try_from(((micros % UNITS_PER_SECOND) << 16) / UNITS_PER_SECOND).unwrap_or(u16::MAX);
    let ([a, b, c, d], [e, f]) = (seconds.to_be_bytes(), fraction.to_be_bytes());
    [a, b, c, d, e, f]
}

/// The caller's buffer is shorter than the packet ([`MAX_PACKET`] bytes always suffice).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct BufferTooSmall {
    /// The packet's bytes.
    pub needed: usize,
}

/// Makes the packets of one source, counting them: the sequence count of [`APID`] and a counter per
/// message type. All zero is a writer that has made no packet yet (with a tick length of 0).
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub struct PacketWriter {
    tick_length: Duration,
    /// The next packet's sequence count (14 bits).
    sequence: u16,
    counters: [u16; COUNTERS],
}

impl PacketWriter {
    /// A writer whose first packet has sequence count 0, for an agent ticking every `tick_length`.
    pub fn new(tick_length: Duration) -> PacketWriter {
        PacketWriter { tick_length, ..PacketWriter::default() }
    }

    /// Writes `record`'s packet at the start of `out` (timelines named by `names`, as in its JSON line)
    /// and returns it; the counts advance.
    ///
    /// # Errors
    /// [`BufferTooSmall`]: nothing is counted.
    pub fn write<'o, R: Record, N: TimelineNames + ?Sized>(
        &mut self,
        record: &R,
        names: &N,
        out: &'o mut [u8],
    ) -> Result<&'o [u8], BufferTooSmall> {
        // A plan's token is an informative event report, as `PlanReady`.
        let report = record.event().map_or(Report::Event(Severity::Informative), report);
        let fields = fields(report, record.id());
        let line = telemetry::line(record, names);
        let data_len = fields.len() + line.len();
        let too_small = BufferTooSmall { needed: HEADERS + data_len + CRC };
        let (service, subtype) = report.message_type();
        let slot = usize::from(subtype.saturating_sub(1)) + if service == 1 { 0 } else { 8 };
        let counter = self.counters.get(slot).copied().unwrap_or(0);
        let time = cuc(Time::ZERO.plus(self.tick_length.times(record.tick())));
        let len = HEADERS + data_len + CRC;
        let packet = out.get_mut(..len).ok_or(too_small)?;
        // The packet data length field is the bytes after the primary header, minus one.
        let length = u16::try_from(len - 7).map_err(|_| too_small)?;
        let headers = [
            &(SECONDARY_HEADER | APID).to_be_bytes()[..],
            &(UNSEGMENTED | (self.sequence & COUNT)).to_be_bytes(),
            &length.to_be_bytes(),
            &[PUS_C, service, subtype],
            &counter.to_be_bytes(),
            &DESTINATION.to_be_bytes(),
            &time,
        ];
        let body = headers.into_iter().flatten().chain(fields.iter()).chain(line.as_bytes());
        for (byte, value) in packet.iter_mut().zip(body) {
            *byte = *value;
        }
        let (content, crc) = packet.split_at_mut(len - CRC);
        crc.copy_from_slice(&crc16(content).to_be_bytes());
        self.sequence = (self.sequence + 1) & COUNT;
        if let Some(c) = self.counters.get_mut(slot) {
            *c = c.wrapping_add(1);
        }
        Ok(packet)
    }
}

/// The report's fields before the JSON line.
fn fields(report: Report, id: u16) -> Vec<u8, MAX_FIELDS> {
    let mut fields = Vec::new();
    let (file, code) = match report {
        Report::Accepted { file } | Report::Started { file } | Report::Completed { file } => (Some(file), None),
        Report::Rejected { file, code } => (file, Some(code)),
        Report::Failed { file, code } => (Some(file), Some(code)),
        Report::Event(_) => {
            let _ = fields.extend_from_slice(&id.to_be_bytes());
            return fields;
        }
    };
    // At most MAX_FIELDS bytes: nothing is cut.
    let _ = fields.extend_from_slice(&request_id(file));
    if let Some(code) = code {
        let _ = fields.extend_from_slice(&code.to_be_bytes());
    }
    fields
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::agent::log::Entry;
    use crate::agent::telemetry::tests::every_event;
    use crate::agent::{GoalId, TcFailure, TimelineId};
    use crate::tc::{Kind, Level, Reason, Rejection};
    use crate::value::Value;
    use std::string::String;
    use std::vec::Vec;

    const NAMES: [&str; 2] = ["Mission", "RobotBase"];

    #[test]
    fn the_packet_error_control_is_crc16_ccitt_false() {
        assert_eq!(crc16(b"123456789"), 0x29B1);
        assert_eq!(crc16(b""), 0xFFFF);
    }

    fn packet(writer: &mut PacketWriter, tick: u32, event: Event) -> Vec<u8> {
        let mut out = [0; MAX_PACKET];
        writer.write(&Entry { tick, event }, &NAMES[..], &mut out).unwrap().to_vec()
    }

    /// Checks the packet error control and the data length, and returns the packet's source data.
    fn source_data(p: &[u8]) -> &[u8] {
        let (body, crc) = p.split_at(p.len() - 2);
        assert_eq!(crc16(body).to_be_bytes(), crc, "packet error control");
        assert_eq!(usize::from(u16::from_be_bytes([p[4], p[5]])), p.len() - 7, "packet data length");
        &body[HEADERS..]
    }

    #[test]
    fn a_plan_token_is_an_informative_event_report_counted_with_the_events() {
        use crate::agent::planning::PlanToken;
        use crate::agent::telemetry::PlanEntry;
        let mut writer = PacketWriter::new(Duration(1_000_000));
        let _ = packet(&mut writer, 9, Event::PlanReady { steps: 1, metric: crate::num::Fixed::ONE });
        let value = Value::parse("GoingTo(w5-2)").unwrap();
        let (start, end) = ((Time(10_000_000), Time(12_000_000)), (Time(80_000_000), Time(90_000_000)));
        let entry = PlanEntry { tick: 9, token: PlanToken { step: 0, timeline: TimelineId(1), value, start, end } };
        let mut out = [0; MAX_PACKET];
        let p = writer.write(&entry, &NAMES[..], &mut out).unwrap();
        // Sequence count 1; TM[5,1], its counter 1 (after PlanReady's).
        assert_eq!((&p[2..4], &p[7..11]), (&[0xC0, 0x01][..], &[5, 1, 0, 1][..]));
        let data = source_data(p);
        assert_eq!(data[..2], 25u16.to_be_bytes());
        assert_eq!(&data[2..], telemetry::line(&entry, &NAMES[..]).as_bytes());
    }

    #[test]
    fn an_accepted_file_is_a_successful_acceptance_report_on_its_request_id() {
        let mut writer = PacketWriter::new(Duration(250_000));
        let event = Event::TcAccepted { sequence: 16_389, kind: Kind::Commands(Level::E4) };
        let p = packet(&mut writer, 6, event);
        #[rustfmt::skip]
        assert_eq!(p[..HEADERS], [
            0x08, 0x64, 0xC0, 0x00, // TM, secondary header, APID 100; unsegmented, count 0
            p[4], p[5],
            0x20, 1, 1, 0, 0, 0, 0, // PUS-C, time reference 0; TM[1,1]; counter 0; destination 0
            0, 0, 0, 1, 0x80, 0x00, // tick 6 of 0.25 s: 1.5 s
        ]);
        let data = source_data(&p);
        // A TC packet of APID 100 with sequence count 16389 mod 16384.
        assert_eq!(data[..4], [0x18, 0x64, 0xC0, 0x05]);
        assert_eq!(&data[4..], br#"{"tick":6,"id":13,"event":"TcAccepted","sequence":16389,"kind":"E4"}"#);
    }

    #[test]
    fn a_rejected_file_is_a_failed_acceptance_report_with_the_reason_code_and_its_line() {
        let mut writer = PacketWriter::new(Duration(1_000_000));
        let rejection = |sequence| Rejection { line: 4, reason: Reason::BadCrc, sequence };
        let first = packet(&mut writer, 2, Event::TcRejected(rejection(None)));
        let second = packet(&mut writer, 3, Event::TcRejected(rejection(Some(7))));
        for (p, count) in [(&first, 0), (&second, 1)] {
            assert_eq!(p[2..4], [0xC0, count], "sequence count");
            assert_eq!(p[7..11], [1, 2, 0, count], "TM[1,2] and its counter");
        }
        assert_eq!(first[13..19], [0, 0, 0, 2, 0, 0]);
        let data = source_data(&first);
        assert_eq!(data[..6], [0x18, 0x64, 0xC0, 0x00, 0, Reason::BadCrc.code() as u8]);
        assert_eq!(Reason::BadCrc.code(), 2);
        let line = String::from_utf8(data[6..].to_vec()).unwrap();
        assert_eq!(
            line,
            telemetry::line(&Entry { tick: 2, event: Event::TcRejected(rejection(None)) }, &NAMES[..]).as_str()
        );
        assert!(line.contains(r#""code":2"#) && line.contains(r#""sequence":null"#), "{line}");
        assert_eq!(source_data(&second)[..6], [0x18, 0x64, 0xC0, 0x07, 0, 2]);
    }

    #[test]
    fn a_telecommand_is_reported_on_its_file_s_request_id_with_the_cause_of_its_failure() {
        let mut writer = PacketWriter::new(Duration(1_000_000));
        let started = packet(&mut writer, 9, Event::TcStarted { sequence: 7, index: 2 });
        let failed = packet(&mut writer, 12, Event::TcFailed { sequence: 7, index: 2, cause: TcFailure::Dropped });
        assert_eq!((&started[7..9], &failed[7..9]), (&[1, 3][..], &[1, 8][..]));
        assert_eq!(source_data(&started)[..4], [0x18, 0x64, 0xC0, 0x07]);
        assert_eq!(source_data(&failed)[..6], [0x18, 0x64, 0xC0, 0x07, 0, 2]);
        assert!(source_data(&failed).ends_with(br#""sequence":7,"index":2,"cause":"Dropped"}"#));
    }

    /// The report each event must get, decided event by event (the module's table).
    fn declared(event: &Event) -> (u8, u8) {
        match event {
            Event::TcAccepted { .. } => (1, 1),
            Event::TcRejected(_) => (1, 2),
            Event::TcStarted { .. } => (1, 3),
            Event::TcCompleted { .. } => (1, 7),
            Event::TcFailed { .. } => (1, 8),
            Event::LatencyExceeded { .. }
            | Event::Lost { .. }
            | Event::DeadlineMissed { .. }
            | Event::GoalImpossible { .. } => (5, 2),
            Event::NoPlan
            | Event::ProblemError
            | Event::CommandFailed { .. }
            | Event::CapacityExceeded { .. }
            | Event::CheckpointFailed { .. } => (5, 3),
            Event::ReactorFailed { .. } | Event::PlanInvalid => (5, 4),
            _ => (5, 1),
        }
    }

    #[test]
    fn every_event_is_reported_as_the_table_says_with_its_json_line_last() {
        let mut writer = PacketWriter::new(Duration(1_000_000));
        let mut counters = std::collections::BTreeMap::new();
        let events = every_event();
        for (sequence, (event, ..)) in events.iter().enumerate() {
            let p = packet(&mut writer, 71, *event);
            let message = (p[7], p[8]);
            assert_eq!(message, declared(event), "{event:?}");
            assert_eq!(message, report(event).message_type());
            let counter = counters.entry(message).or_insert(0_u16);
            assert_eq!(u16::from_be_bytes([p[9], p[10]]), *counter, "{event:?}: its message type's counter");
            *counter += 1;
            assert_eq!(u16::from_be_bytes([p[2], p[3]]), 0xC000 | sequence as u16);
            let data = source_data(&p);
            let fields = match event {
                Event::TcAccepted { sequence, .. }
                | Event::TcStarted { sequence, .. }
                | Event::TcCompleted { sequence, .. } => request_id(Some(*sequence)).to_vec(),
                Event::TcRejected(r) => [&request_id(r.sequence)[..], &r.reason.code().to_be_bytes()].concat(),
                Event::TcFailed { sequence, cause, .. } => {
                    [&request_id(Some(*sequence))[..], &cause.code().to_be_bytes()].concat()
                }
                _ => event.id().to_be_bytes().to_vec(),
            };
            assert_eq!(data[..fields.len()], fields[..], "{event:?}");
            let line = telemetry::line(&Entry { tick: 71, event: *event }, &NAMES[..]);
            assert_eq!(&data[fields.len()..], line.as_bytes());
        }
        assert_eq!(counters.len(), 9, "{counters:?}");
    }

    #[test]
    fn the_sequence_count_wraps_at_14_bits_and_a_long_line_is_cut() {
        let mut writer = PacketWriter::new(Duration(1_000_000));
        writer.sequence = 0x3FFF;
        let observed = Event::Observed { timeline: TimelineId(0), value: Value::default() };
        let names = [String::from("x").repeat(MAX_LINE)];
        let mut out = [0; MAX_PACKET];
        let p = writer.write(&Entry { tick: 12, event: observed }, &names[..], &mut out).unwrap().to_vec();
        assert_eq!(p[2..4], [0xFF, 0xFF]);
        assert_eq!(&source_data(&p)[2..], br#"{"tick":12,"id":3,"truncated":true}"#);
        let p = packet(&mut writer, 12, Event::CommandFailed { goal: GoalId(3) });
        assert_eq!(p[2..4], [0xC0, 0x00]);
        // A buffer one byte short: an error, and nothing counted.
        let event = Event::NoPlan;
        let needed = HEADERS + 2 + telemetry::line(&Entry { tick: 12, event }, &NAMES[..]).len() + CRC;
        let mut short = [0; MAX_PACKET];
        let result = writer.write(&Entry { tick: 12, event }, &NAMES[..], &mut short[..needed - 1]);
        assert_eq!(result, Err(BufferTooSmall { needed }));
        assert_eq!(packet(&mut writer, 12, event)[2..4], [0xC0, 0x01]);
    }

    #[test]
    fn time_is_cuc_seconds_and_fractions_of_the_tick() {
        assert_eq!(cuc(Time(0)), [0; 6]);
        assert_eq!(cuc(Time(71_000_000)), [0, 0, 0, 71, 0, 0]);
        assert_eq!(cuc(Time(1_000_001)), [0, 0, 0, 1, 0, 0]);
        assert_eq!(cuc(Time(999_999)), [0, 0, 0, 0, 0xFF, 0xFF]);
        assert_eq!(cuc(Time(-5)), [0; 6]);
        assert_eq!(cuc(Time::MAX)[..4], [0xFF; 4]);
    }
}
