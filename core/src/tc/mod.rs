//! Telecommand files: how ground commands the rover, all or nothing (paper section 5.2).
//!
//! A planetary rover is commanded by uploading files during communication windows, not by real-time
//! telecommands. A file is transactional: [`decode`] checks the whole of it, its integrity, header,
//! sequence number, autonomy level and every line, before anything is handed on; one bad byte rejects
//! the whole file and changes nothing on board.
//!
//! # Format
//!
//! Text, one telecommand per line. `#` starts a comment that runs to the end of the line; blank lines
//! and indentation are allowed; keywords are upper case. Then, in order:
//!
//! 1. **Header**, the first line that is not blank or a comment: `TCFILE SEQUENCE KIND`. `SEQUENCE` is
//!    a decimal `u32`, strictly greater than the last accepted file's (any kind), so a file is never
//!    executed twice. `KIND` is the ECSS-E-70-11 autonomy level the file is written for (`E1` to `E4`),
//!    or `LEVEL` for the file that changes the level.
//! 2. **Telecommands** of that kind (below).
//! 3. **Trailer**, the last line, exactly `CRC32 XXXXXXXX` (no comment): eight hexadecimal digits (either
//!    case) of the CRC-32/ISO-HDLC ([`crc32`]) of every byte before it, from the file's first byte to the
//!    line end before the trailer, comments and line ends (`\n` or `\r\n`) included. Only the trailer's
//!    own line end may follow it. A file cut short has no trailer (or the wrong CRC) and is rejected.
//!
//! Times are seconds of mission time (the agent's clock origin), with at most 6 decimals, read exactly
//! into a [`Time`] (`12.5`, `100.000001`). Names and values are the timelines' syntax ([`Value::parse`]):
//! `RobotBase`, `At(w4-5)`, `Communicating(f1, w4-5, h35-45)` (blanks inside the parentheses allowed).
//!
//! ```text
//! # G1 by hand: drive to w4-5, point, shoot, send.
//! TCFILE 1 E1
//! CINIT
//! CMOV 4 5          # absolute grid position X Y
//! CPTU 35 45        # pan, tilt in degrees
//! CCAM 1
//! CCOM 1
//! CLSTP
//! CRC32 351000F9
//! ```
//!
//! # Telecommands by level
//!
//! | kind | lines allowed | decoded into |
//! |---|---|---|
//! | `E1` | direct commands, executed in order: `CINIT`, `CMOV X Y` (`i32`), `CPTU PAN TILT` (whole degrees, pan -180..=180, tilt -90..=90), `CCOM ID`, `CCAM ID` (file id, `u16`), `CLSTP` | [`Telecommand::Direct`] |
//! | `E2` | `AT T COMMAND`: an E1 command at mission time `T`; times MUST be non-decreasing (not sorted on board: a file out of order is a mistake ground should see, and the file then reads as the schedule it is) | [`Telecommand::At`] |
//! | `E3` | blocks `WHEN TIMELINE VALUE`, one or more E1 commands, `END`: run the commands in order when `TIMELINE` is observed holding `VALUE` (meant once: the first such observation after the file is accepted) | one [`Telecommand::When`] per command, carrying its trigger |
//! | `E4` | `GOAL TIMELINE VALUE PRIORITY P [DEADLINE T]`: a goal token (`P`: `u8`, >= 10 hard), achieved by `T` at the latest | [`Telecommand::Goal`] |
//! | `LEVEL` | exactly one `LEVEL E1`..`LEVEL E4` | [`Telecommand::Level`] |
//!
//! Goals use the timeline syntax, `GOAL Mission Communicating(f1, w4-5, h35-45) PRIORITY 10`, not the
//! PDDL atom `(mission_communicating f1 w4-5 h35-45)`: it is what the agent posts ([`crate::agent::Goal`]
//! is a timeline and a [`Value`]), the same syntax as E3's triggers, and the Planning Reactor's model
//! (`domains/rover/reactor.txt`) already turns it into the atom.
//!
//! A file is accepted only at its own level: a command file whose kind is not the controller's current
//! level is rejected ([`Reason::WrongLevel`]); `LEVEL` files are accepted at every level. Each kind
//! holds only its own telecommands, higher levels do not include lower ones: at E4 the Planning Reactor
//! owns the timelines and a direct or time-tagged command would fight its plan, and at E2 a direct
//! command would bypass the schedule. To command at another level, ground uploads a `LEVEL` file first,
//! a decision that is explicit and logged. E1 commands appear in E2 and E3 files only inside `AT` and
//! `WHEN` blocks.
//!
//! One example per kind (`domains/rover/tc/` holds these as files):
//!
//! ```text
//! TCFILE 2 E2
//! AT 0 CINIT
//! AT 10.5 CMOV 4 5
//! AT 100 CPTU 35 45
//! CRC32 ...
//!
//! TCFILE 3 E3
//! WHEN RobotBase At(w4-5)
//!   CPTU 35 45
//!   CCAM 1
//! END
//! CRC32 ...
//!
//! TCFILE 4 E4
//! GOAL Mission Communicating(f1, w4-5, h35-45) PRIORITY 10
//! GOAL Mission Communicating(f2, w5-2, h55-45) PRIORITY 8 DEADLINE 900
//! CRC32 ...
//!
//! TCFILE 5 LEVEL
//! LEVEL E4
//! CRC32 ...
//! ```
//!
//! # Transactions
//!
//! [`decode`] reads the file twice: once to check every line and count its telecommands, then, only if
//! all is well, again to fill the caller's [`Staging`] area. A rejected file leaves the staging area
//! exactly as it was (the previous file's commands, not yet consumed, survive a bad upload); an accepted
//! one replaces its contents. The caller records the accepted sequence number and passes it to the next
//! `decode`. [`seal`] and [`encode`] write files with their trailer, for ground tools and tests.
//!
//! ```
//! use gotcha_core::tc::{self, Command, Level, Staging, Telecommand};
//! let mut text = heapless::String::<128>::new();
//! text.push_str("TCFILE 7 E1\nCMOV 4 5\n")?;
//! tc::seal(&mut text)?;
//! let mut staging = Staging::new();
//! let accepted = tc::decode(&text, Level::E1, Some(6), &mut staging).unwrap();
//! assert_eq!(accepted.commands, &[Telecommand::Direct(Command::Move { x: 4, y: 5 })]);
//! // The same file again is a replay.
//! let replay = tc::decode(&text, Level::E1, Some(7), &mut staging).unwrap_err();
//! assert_eq!(replay.reason, tc::Reason::Replayed);
//! # Ok::<(), heapless::CapacityError>(())
//! ```

use crate::limits::{Limit, MAX_TELECOMMANDS};
use crate::num::Fixed;
use crate::time::Time;
use crate::value::{Name, Value, ValueError};
use core::fmt::{self, Write};
use heapless::{CapacityError, String, Vec};

/// An ECSS-E-70-11 mission-execution autonomy level.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
#[repr(u8)]
pub enum Level {
    /// Execution under ground control: direct commands.
    E1 = 1,
    /// Pre-planned operations: time-tagged commands in an on-board schedule.
    E2 = 2,
    /// Adaptive operations: event-based procedures.
    E3 = 3,
    /// Goal-oriented operations: on-board planning and re-planning.
    E4 = 4,
}

impl Level {
    /// Reads `E1` .. `E4`.
    pub fn parse(text: &str) -> Option<Level> {
        match text {
            "E1" => Some(Level::E1),
            "E2" => Some(Level::E2),
            "E3" => Some(Level::E3),
            "E4" => Some(Level::E4),
            _ => None,
        }
    }

    pub const fn as_str(self) -> &'static str {
        match self {
            Level::E1 => "E1",
            Level::E2 => "E2",
            Level::E3 => "E3",
            Level::E4 => "E4",
        }
    }
}

impl fmt::Display for Level {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// What a file holds, from its header.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Kind {
    /// Telecommands of this level (header `E1` .. `E4`).
    Commands(Level),
    /// A change of autonomy level (header `LEVEL`).
    SetLevel,
}

impl Kind {
    /// As in the header: `E1` .. `E4`, `LEVEL` (its stable telemetry name).
    pub const fn as_str(self) -> &'static str {
        match self {
            Kind::Commands(level) => level.as_str(),
            Kind::SetLevel => "LEVEL",
        }
    }
}

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A direct (E1) command, paper Fig. 5; the name in the file is in brackets.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Command {
    /// Initialise the robot (`CINIT`).
    Init,
    /// Go to an absolute grid position (`CMOV X Y`).
    Move { x: i32, y: i32 },
    /// Point the pan-tilt unit, whole degrees (`CPTU PAN TILT`).
    Ptu { pan: i16, tilt: i16 },
    /// Send a picture file to ground (`CCOM ID`).
    Communicate { file: u16 },
    /// Take a picture into a file (`CCAM ID`).
    Picture { file: u16 },
    /// Stop the robot (`CLSTP`).
    Stop,
}

impl fmt::Display for Command {
    /// As in a file.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Command::Init => f.write_str("CINIT"),
            Command::Move { x, y } => write!(f, "CMOV {x} {y}"),
            Command::Ptu { pan, tilt } => write!(f, "CPTU {pan} {tilt}"),
            Command::Communicate { file } => write!(f, "CCOM {file}"),
            Command::Picture { file } => write!(f, "CCAM {file}"),
            Command::Stop => f.write_str("CLSTP"),
        }
    }
}

/// An E4 goal as ground wrote it; the agent turns it into a [`crate::agent::Goal`] on `timeline` whose
/// end window closes at `deadline`.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct GoalSpec {
    pub timeline: Name,
    /// `Communicating(f1, w4-5, h35-45)`: the state and its arguments.
    pub value: Value,
    /// >= 10 hard, <= 9 soft (paper section 4.3).
    pub priority: u8,
    pub deadline: Option<Time>,
}

/// One decoded telecommand.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Telecommand {
    /// E1: execute now, in file order.
    Direct(Command),
    /// E2: execute at `time`.
    At { time: Time, command: Command },
    /// E3: execute when `timeline` is observed holding `value`. The commands of one `WHEN` block are
    /// consecutive and in file order.
    When { timeline: Name, value: Value, command: Command },
    /// E4: a goal for the Planning Reactor.
    Goal(GoalSpec),
    /// A `LEVEL` file's new autonomy level.
    Level(Level),
}

/// Why a file was rejected. The numbers are telemetry ids: explicit, never reused.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
#[repr(u16)]
#[non_exhaustive]
pub enum Reason {
    /// The last line is not a `CRC32` trailer: the file is truncated.
    MissingTrailer = 1,
    /// The trailer is unreadable or its CRC does not match the content.
    BadCrc = 2,
    /// No `TCFILE SEQUENCE KIND` header.
    BadHeader = 3,
    /// The sequence number is not newer than the last accepted file's.
    Replayed = 4,
    /// A command file for another level than the current one.
    WrongLevel = 5,
    UnknownCommand = 6,
    /// A telecommand this kind of file may not hold (or outside its `WHEN` block, or a second `LEVEL`).
    NotAllowed = 7,
    /// An argument missing, extra, malformed or out of range.
    BadArgument = 8,
    /// An `AT` time earlier than the one before it.
    TimeOrder = 9,
    /// `WHEN` inside a block, `END` outside one, an empty block, or a block without its `END`.
    BadBlock = 10,
    /// A `LEVEL` file without its `LEVEL` line.
    MissingLevel = 11,
    /// More telecommands than [`MAX_TELECOMMANDS`].
    TooManyCommands = 12,
    /// A name longer than [`crate::limits::MAX_NAME`].
    NameTooLong = 13,
    /// A value with more arguments than [`crate::limits::MAX_VALUE_ARGS`].
    TooManyArguments = 14,
    /// A goal or trigger on a timeline the controller does not have (checked on board once the file is
    /// decoded, against the agent's timelines; line 0: the file).
    UnknownTimeline = 15,
}

impl Reason {
    /// Every reason, in id order.
    pub const ALL: [Reason; 15] = [
        Reason::MissingTrailer,
        Reason::BadCrc,
        Reason::BadHeader,
        Reason::Replayed,
        Reason::WrongLevel,
        Reason::UnknownCommand,
        Reason::NotAllowed,
        Reason::BadArgument,
        Reason::TimeOrder,
        Reason::BadBlock,
        Reason::MissingLevel,
        Reason::TooManyCommands,
        Reason::NameTooLong,
        Reason::TooManyArguments,
        Reason::UnknownTimeline,
    ];

    /// The telemetry id.
    pub const fn code(self) -> u16 {
        self as u16
    }

    /// The stable telemetry name: the variant's, `BadCrc` ...
    pub const fn name(self) -> &'static str {
        match self {
            Reason::MissingTrailer => "MissingTrailer",
            Reason::BadCrc => "BadCrc",
            Reason::BadHeader => "BadHeader",
            Reason::Replayed => "Replayed",
            Reason::WrongLevel => "WrongLevel",
            Reason::UnknownCommand => "UnknownCommand",
            Reason::NotAllowed => "NotAllowed",
            Reason::BadArgument => "BadArgument",
            Reason::TimeOrder => "TimeOrder",
            Reason::BadBlock => "BadBlock",
            Reason::MissingLevel => "MissingLevel",
            Reason::TooManyCommands => "TooManyCommands",
            Reason::NameTooLong => "NameTooLong",
            Reason::TooManyArguments => "TooManyArguments",
            Reason::UnknownTimeline => "UnknownTimeline",
        }
    }

    /// The capacity that ran out, if that is the reason.
    pub const fn limit(self) -> Option<Limit> {
        match self {
            Reason::TooManyCommands => Some(Limit::Telecommands),
            Reason::NameTooLong => Some(Limit::Name),
            Reason::TooManyArguments => Some(Limit::ValueArgs),
            _ => None,
        }
    }

    pub const fn text(self) -> &'static str {
        match self {
            Reason::MissingTrailer => "no CRC32 trailer as the last line (truncated file)",
            Reason::BadCrc => "CRC mismatch or unreadable trailer",
            Reason::BadHeader => "expected the header TCFILE SEQUENCE E1|E2|E3|E4|LEVEL",
            Reason::Replayed => "sequence number not newer than the last accepted file's",
            Reason::WrongLevel => "file written for another autonomy level",
            Reason::UnknownCommand => "unknown telecommand",
            Reason::NotAllowed => "telecommand not allowed in this file",
            Reason::BadArgument => "missing, extra or bad argument",
            Reason::TimeOrder => "time earlier than the previous AT",
            Reason::BadBlock => "WHEN ... END block not well formed",
            Reason::MissingLevel => "LEVEL file without a LEVEL line",
            Reason::TooManyCommands => "too many telecommands",
            Reason::NameTooLong => "name too long",
            Reason::TooManyArguments => "value with too many arguments",
            Reason::UnknownTimeline => "goal or trigger on a timeline the controller does not have",
        }
    }
}

/// A rejected file: what a telemetry event reports.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Rejection {
    /// 1-based line of the fault (the trailer's line for integrity faults).
    pub line: u32,
    pub reason: Reason,
    /// The file's sequence number, once its integrity and header were checked.
    pub sequence: Option<u32>,
}

impl fmt::Display for Rejection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.line, self.reason.text())?;
        // The limit and its value; what lifts it is for the ground tools' messages, not a telemetry line.
        if let Some(limit) = self.reason.limit() {
            write!(f, " (capacity exceeded: {} = {})", limit.name(), limit.capacity())?;
        }
        Ok(())
    }
}

/// An accepted file; its telecommands are in the staging area it borrows.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Accepted<'a> {
    pub sequence: u32,
    pub kind: Kind,
    pub commands: &'a [Telecommand],
}

impl Accepted<'_> {
    /// The new autonomy level, for a `LEVEL` file.
    pub fn new_level(&self) -> Option<Level> {
        match self.commands {
            [Telecommand::Level(level)] => Some(*level),
            _ => None,
        }
    }
}

/// The caller's area for the last accepted file, until the agent takes its telecommands.
#[derive(Clone, PartialEq, Eq, Debug, Default)]
pub struct Staging {
    file: Option<(u32, Kind)>,
    items: Vec<Telecommand, MAX_TELECOMMANDS>,
}

impl Staging {
    pub const fn new() -> Staging {
        Staging { file: None, items: Vec::new() }
    }

    /// The sequence number of the file held, if any.
    pub fn sequence(&self) -> Option<u32> {
        self.file.map(|(s, _)| s)
    }

    pub fn kind(&self) -> Option<Kind> {
        self.file.map(|(_, k)| k)
    }

    pub fn commands(&self) -> &[Telecommand] {
        &self.items
    }

    /// Empties it, once the telecommands are taken.
    pub fn clear(&mut self) {
        self.file = None;
        self.items.clear();
    }
}

/// Decodes a whole telecommand file for a controller at level `current` whose last accepted file had
/// sequence number `last_accepted`. On success the staging area holds the file's telecommands, and
/// nothing else; on failure it is left unchanged.
///
/// # Errors
/// A [`Rejection`] naming the first fault's line and [`Reason`]: integrity (trailer, CRC) first, then
/// header, sequence number and level, then the lines in order.
pub fn decode<'s>(
    text: &str,
    current: Level,
    last_accepted: Option<u32>,
    staging: &'s mut Staging,
) -> Result<Accepted<'s>, Rejection> {
    let file = check(text, current, last_accepted)?;
    // First pass: validate everything and count, touching nothing.
    let mut count = 0usize;
    walk(&file, |_| {
        if count >= MAX_TELECOMMANDS {
            return Err(Reason::TooManyCommands);
        }
        count += 1;
        Ok(())
    })?;
    // Second pass over the same text cannot fail; if it ever did, an empty staging area is safer than
    // half a file.
    staging.clear();
    let filled = walk(&file, |tc| staging.items.push(tc).map_err(|_| Reason::TooManyCommands));
    if let Err(rejection) = filled {
        staging.clear();
        return Err(rejection);
    }
    staging.file = Some((file.sequence, file.kind));
    Ok(Accepted { sequence: file.sequence, kind: file.kind, commands: &staging.items })
}

/// CRC-32/ISO-HDLC (the CRC of zlib, PNG and Ethernet): polynomial 0x04C11DB7 reflected, initial value
/// and final xor 0xFFFFFFFF; check value `crc32(b"123456789") == 0xCBF43926`. Bitwise, without a
/// table: files are a few hundred bytes, and this saves 1 KiB.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            // All ones when the low bit is set: xor the polynomial in without a branch.
            let mask = (crc & 1).wrapping_neg();
            crc = (crc >> 1) ^ (0xEDB8_8320 & mask);
        }
    }
    !crc
}

/// The trailer line of `content` (without its line end): `CRC32 XXXXXXXX`.
pub fn trailer(content: &[u8]) -> Trailer {
    Trailer(crc32(content))
}

/// A file's trailer, the CRC it displays as.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Trailer(pub u32);

impl fmt::Display for Trailer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "CRC32 {:08X}", self.0)
    }
}

/// Appends the trailer to the file content in `out` (and a line end before it if the content lacks
/// one).
///
/// # Errors
/// [`CapacityError`] when `out` cannot hold it; `out` then holds part of the trailer.
pub fn seal<const N: usize>(out: &mut String<N>) -> Result<(), CapacityError> {
    if !out.is_empty() && !out.ends_with('\n') {
        out.push('\n')?;
    }
    let trailer = trailer(out.as_bytes());
    writeln!(out, "{trailer}").map_err(|_| CapacityError::default())
}

/// Writes a whole sealed file into `out` (cleared first): the header, one line per telecommand (E3
/// commands with the same trigger in a row share one `WHEN` block), the trailer.
///
/// # Errors
/// [`CapacityError`] when `out` cannot hold it.
pub fn encode<const N: usize>(
    sequence: u32,
    kind: Kind,
    commands: &[Telecommand],
    out: &mut String<N>,
) -> Result<(), CapacityError> {
    out.clear();
    write_body(sequence, kind, commands, out).map_err(|_| CapacityError::default())?;
    seal(out)
}

fn write_body(sequence: u32, kind: Kind, commands: &[Telecommand], out: &mut impl Write) -> fmt::Result {
    writeln!(out, "TCFILE {sequence} {kind}")?;
    let mut block: Option<(&Name, &Value)> = None;
    for tc in commands {
        let trigger = match tc {
            Telecommand::When { timeline, value, .. } => Some((timeline, value)),
            _ => None,
        };
        if block.is_some() && block != trigger {
            out.write_str("END\n")?;
        }
        match tc {
            Telecommand::Direct(c) => writeln!(out, "{c}")?,
            Telecommand::At { time, command } => writeln!(out, "AT {time} {command}")?,
            Telecommand::When { timeline, value, command } => {
                if block != trigger {
                    writeln!(out, "WHEN {timeline} {value}")?;
                }
                writeln!(out, "  {command}")?;
            }
            Telecommand::Goal(g) => {
                write!(out, "GOAL {} {} PRIORITY {}", g.timeline, g.value, g.priority)?;
                if let Some(t) = g.deadline {
                    write!(out, " DEADLINE {t}")?;
                }
                out.write_str("\n")?;
            }
            Telecommand::Level(level) => writeln!(out, "LEVEL {level}")?,
        }
        block = trigger;
    }
    if block.is_some() {
        out.write_str("END\n")?;
    }
    Ok(())
}

/// A file whose integrity, header, sequence number and level were checked.
struct File<'a> {
    /// Everything before the trailer.
    content: &'a str,
    header_line: u32,
    trailer_line: u32,
    sequence: u32,
    kind: Kind,
}

impl File<'_> {
    fn reject(&self, line: u32, reason: Reason) -> Rejection {
        Rejection { line, reason, sequence: Some(self.sequence) }
    }
}

fn check(text: &str, current: Level, last_accepted: Option<u32>) -> Result<File<'_>, Rejection> {
    // The trailer is the last line; only its own line end may follow.
    let body = text.strip_suffix('\n').unwrap_or(text);
    let (content, trailer) = match body.rfind('\n') {
        Some(i) => body.split_at_checked(i + 1).unwrap_or((body, "")),
        None => ("", body),
    };
    let trailer_line = count_lines(content).saturating_add(1);
    let reject = |line, reason| Rejection { line, reason, sequence: None };

    // Integrity before anything else: the lines of a corrupted file would give misleading faults.
    let mut words = Tokens(trailer);
    if words.next() != Some("CRC32") {
        return Err(reject(trailer_line, Reason::MissingTrailer));
    }
    let crc = words.next().and_then(hex32).ok_or(reject(trailer_line, Reason::BadCrc))?;
    if words.next().is_some() || crc != crc32(content.as_bytes()) {
        return Err(reject(trailer_line, Reason::BadCrc));
    }

    let mut significant = lines(content).filter_map(|(n, mut words)| words.next().map(|first| (n, first, words)));
    let Some((header_line, first, mut rest)) = significant.next() else {
        return Err(reject(1, Reason::BadHeader));
    };
    let sequence = rest.next().filter(|s| s.bytes().all(|b| b.is_ascii_digit())).and_then(|s| s.parse().ok());
    let kind = match rest.next() {
        Some("LEVEL") => Some(Kind::SetLevel),
        Some(level) => Level::parse(level).map(Kind::Commands),
        None => None,
    };
    let (Some(sequence), Some(kind), "TCFILE", None) = (sequence, kind, first, rest.next()) else {
        return Err(reject(header_line, Reason::BadHeader));
    };
    let file = File { content, header_line, trailer_line, sequence, kind };
    if last_accepted.is_some_and(|last| sequence <= last) {
        return Err(file.reject(header_line, Reason::Replayed));
    }
    if matches!(kind, Kind::Commands(level) if level != current) {
        return Err(file.reject(header_line, Reason::WrongLevel));
    }
    Ok(file)
}

/// Where a walk over the lines is.
#[derive(Default)]
struct Walk {
    /// The open `WHEN` block: its line, trigger and commands so far.
    block: Option<(u32, Name, Value, usize)>,
    last_time: Time,
    levels: usize,
}

/// Checks every telecommand line after the header, giving each telecommand to `emit` in order.
fn walk(file: &File<'_>, mut emit: impl FnMut(Telecommand) -> Result<(), Reason>) -> Result<(), Rejection> {
    let mut at = Walk::default();
    for (line, mut words) in lines(file.content).skip_while(|(n, _)| *n <= file.header_line) {
        let Some(first) = words.next() else { continue };
        telecommand(file.kind, &mut at, line, first, words, &mut emit).map_err(|r| file.reject(line, r))?;
    }
    if let Some((line, ..)) = at.block {
        return Err(file.reject(line, Reason::BadBlock));
    }
    if file.kind == Kind::SetLevel && at.levels == 0 {
        return Err(file.reject(file.trailer_line, Reason::MissingLevel));
    }
    Ok(())
}

/// The telecommand keywords.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Keyword {
    Cinit,
    Cmov,
    Cptu,
    Ccom,
    Ccam,
    Clstp,
    At,
    When,
    End,
    Goal,
    Level,
}

impl Keyword {
    fn parse(word: &str) -> Option<Keyword> {
        Some(match word {
            "CINIT" => Keyword::Cinit,
            "CMOV" => Keyword::Cmov,
            "CPTU" => Keyword::Cptu,
            "CCOM" => Keyword::Ccom,
            "CCAM" => Keyword::Ccam,
            "CLSTP" => Keyword::Clstp,
            "AT" => Keyword::At,
            "WHEN" => Keyword::When,
            "END" => Keyword::End,
            "GOAL" => Keyword::Goal,
            "LEVEL" => Keyword::Level,
            _ => return None,
        })
    }
}

/// Line `line`, starting with `first`, of a file of `kind`.
fn telecommand(
    kind: Kind,
    at: &mut Walk,
    line: u32,
    first: &str,
    mut args: Tokens<'_>,
    emit: &mut impl FnMut(Telecommand) -> Result<(), Reason>,
) -> Result<(), Reason> {
    let key = Keyword::parse(first).ok_or(Reason::UnknownCommand)?;
    match kind {
        Kind::Commands(Level::E1) => emit(Telecommand::Direct(direct(key, args)?)),
        Kind::Commands(Level::E2) => {
            if key != Keyword::At {
                return Err(Reason::NotAllowed);
            }
            let time = time(args.next())?;
            if time < at.last_time {
                return Err(Reason::TimeOrder);
            }
            let word = args.next().ok_or(Reason::BadArgument)?;
            let command = direct(Keyword::parse(word).ok_or(Reason::UnknownCommand)?, args)?;
            at.last_time = time;
            emit(Telecommand::At { time, command })
        }
        Kind::Commands(Level::E3) => match (key, &mut at.block) {
            (Keyword::When, None) => {
                let timeline = name(args.next())?;
                let value = value(args.next())?;
                no_more(args)?;
                at.block = Some((line, timeline, value, 0));
                Ok(())
            }
            (Keyword::End, Some((.., commands))) => {
                no_more(args)?;
                if *commands == 0 {
                    return Err(Reason::BadBlock);
                }
                at.block = None;
                Ok(())
            }
            (Keyword::When | Keyword::End, _) => Err(Reason::BadBlock),
            (_, Some((_, timeline, value, commands))) => {
                let command = direct(key, args)?;
                *commands += 1;
                emit(Telecommand::When { timeline: *timeline, value: *value, command })
            }
            (_, None) => Err(Reason::NotAllowed),
        },
        Kind::Commands(Level::E4) => {
            if key != Keyword::Goal {
                return Err(Reason::NotAllowed);
            }
            emit(Telecommand::Goal(goal(args)?))
        }
        Kind::SetLevel => {
            if key != Keyword::Level || at.levels > 0 {
                return Err(Reason::NotAllowed);
            }
            let level = args.next().and_then(Level::parse).ok_or(Reason::BadArgument)?;
            no_more(args)?;
            at.levels += 1;
            emit(Telecommand::Level(level))
        }
    }
}

/// The arguments of an E1 command.
fn direct(key: Keyword, mut args: Tokens<'_>) -> Result<Command, Reason> {
    let command = match key {
        Keyword::Cinit => Command::Init,
        Keyword::Cmov => Command::Move { x: int(args.next())?, y: int(args.next())? },
        Keyword::Cptu => Command::Ptu { pan: degrees(args.next(), 180)?, tilt: degrees(args.next(), 90)? },
        Keyword::Ccom => Command::Communicate { file: int(args.next())? },
        Keyword::Ccam => Command::Picture { file: int(args.next())? },
        Keyword::Clstp => Command::Stop,
        _ => return Err(Reason::NotAllowed),
    };
    no_more(args)?;
    Ok(command)
}

/// `TIMELINE VALUE PRIORITY P [DEADLINE T]`.
fn goal(mut args: Tokens<'_>) -> Result<GoalSpec, Reason> {
    let timeline = name(args.next())?;
    let value = value(args.next())?;
    if args.next() != Some("PRIORITY") {
        return Err(Reason::BadArgument);
    }
    let priority = int(args.next())?;
    let deadline = match args.next() {
        None => None,
        Some("DEADLINE") => Some(time(args.next())?),
        Some(_) => return Err(Reason::BadArgument),
    };
    no_more(args)?;
    Ok(GoalSpec { timeline, value, priority, deadline })
}

fn no_more(mut args: Tokens<'_>) -> Result<(), Reason> {
    if args.next().is_some() { Err(Reason::BadArgument) } else { Ok(()) }
}

fn int<T: core::str::FromStr>(word: Option<&str>) -> Result<T, Reason> {
    word.and_then(|w| w.parse().ok()).ok_or(Reason::BadArgument)
}

/// Whole degrees within `-max..=max`.
fn degrees(word: Option<&str>, max: i16) -> Result<i16, Reason> {
    let d: i16 = int(word)?;
    if d.unsigned_abs() > max.unsigned_abs() { Err(Reason::BadArgument) } else { Ok(d) }
}

/// Non-negative seconds with at most 6 decimals, exactly.
fn time(word: Option<&str>) -> Result<Time, Reason> {
    let seconds = word.and_then(|w| Fixed::parse(w).ok()).ok_or(Reason::BadArgument)?;
    if seconds < Fixed::ZERO {
        return Err(Reason::BadArgument);
    }
    Ok(Time::from_seconds(seconds))
}

/// A timeline name: a value's state alone, without parentheses.
fn name(word: Option<&str>) -> Result<Name, Reason> {
    let word = word.filter(|w| !w.contains('(')).ok_or(Reason::BadArgument)?;
    Ok(value(Some(word))?.state)
}

fn value(word: Option<&str>) -> Result<Value, Reason> {
    Value::parse(word.ok_or(Reason::BadArgument)?).map_err(|e| match e {
        ValueError::LimitReached(Limit::Name) => Reason::NameTooLong,
        ValueError::LimitReached(Limit::ValueArgs) => Reason::TooManyArguments,
        _ => Reason::BadArgument,
    })
}

/// Eight hexadecimal digits.
fn hex32(word: &str) -> Option<u32> {
    if word.len() != 8 || !word.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    u32::from_str_radix(word, 16).ok()
}

fn count_lines(text: &str) -> u32 {
    u32::try_from(text.bytes().filter(|&b| b == b'\n').count()).unwrap_or(u32::MAX)
}

/// The lines of `content`, numbered from 1, as words with comments removed.
fn lines(content: &str) -> impl Iterator<Item = (u32, Tokens<'_>)> {
    content.split_terminator('\n').enumerate().map(|(i, raw)| {
        let line = u32::try_from(i).unwrap_or(u32::MAX).saturating_add(1);
        let code = raw.split_once('#').map_or(raw, |(code, _)| code);
        (line, Tokens(code))
    })
}

/// The words of a line, split at blanks except inside parentheses: `At(w4-5)`,
/// `Communicating(f1, w4-5, h35-45)`.
#[derive(Clone)]
struct Tokens<'a>(&'a str);

impl<'a> Iterator for Tokens<'a> {
    type Item = &'a str;

    fn next(&mut self) -> Option<&'a str> {
        let rest = self.0.trim_start_matches(|c: char| c.is_ascii_whitespace());
        let mut depth = 0u32;
        let end = rest
            .char_indices()
            .find(|&(_, c)| {
                match c {
                    '(' => depth = depth.saturating_add(1),
                    ')' => depth = depth.saturating_sub(1),
                    _ => {}
                }
                depth == 0 && c.is_ascii_whitespace()
            })
            .map_or(rest.len(), |(i, _)| i);
        let (word, tail) = rest.split_at_checked(end)?;
        self.0 = tail;
        (!word.is_empty()).then_some(word)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::format;
    use std::string::String as StdString;

    type Text = String<4096>;

    fn sealed(content: &str) -> Text {
        let mut text = Text::new();
        text.push_str(content).unwrap();
        seal(&mut text).unwrap();
        text
    }

    fn v(text: &str) -> Value {
        Value::parse(text).unwrap()
    }

    fn n(text: &str) -> Name {
        Name::new(text).unwrap()
    }

    fn t(seconds: &str) -> Time {
        Time::from_seconds(Fixed::parse(seconds).unwrap())
    }

    /// A staging area holding an accepted file (sequence 10), to show that rejections leave it alone.
    fn primed() -> Staging {
        let mut staging = Staging::new();
        decode(&sealed("TCFILE 10 LEVEL\nLEVEL E2\n"), Level::E1, None, &mut staging).unwrap();
        staging
    }

    #[track_caller]
    fn rejected_raw(text: &str, current: Level, line: u32, reason: Reason) {
        let mut staging = primed();
        let before = staging.clone();
        let got = decode(text, current, Some(10), &mut staging).unwrap_err();
        assert_eq!((got.line, got.reason), (line, reason), "{text}");
        assert_eq!(staging, before, "a rejected file changed the staging area");
    }

    #[track_caller]
    fn rejected(content: &str, current: Level, line: u32, reason: Reason) {
        rejected_raw(&sealed(content), current, line, reason);
    }

    const DOC_EXAMPLE: &str = "# G1 by hand: drive to w4-5, point, shoot, send.
TCFILE 1 E1
CINIT
CMOV 4 5          # absolute grid position X Y
CPTU 35 45        # pan, tilt in degrees
CCAM 1
CCOM 1
CLSTP
CRC32 351000F9
";

    const E1: &str = include_str!("../../../domains/rover/tc/e1-drive.tc");
    const E2: &str = include_str!("../../../domains/rover/tc/e2-schedule.tc");
    const E3: &str = include_str!("../../../domains/rover/tc/e3-procedure.tc");
    const E4: &str = include_str!("../../../domains/rover/tc/e4-goals.tc");
    const LEVEL_E4: &str = include_str!("../../../domains/rover/tc/level-e4.tc");
    const EXAMPLES: [(&str, Level); 6] = [
        (DOC_EXAMPLE, Level::E1),
        (E1, Level::E1),
        (E2, Level::E2),
        (E3, Level::E3),
        (E4, Level::E4),
        (LEVEL_E4, Level::E1),
    ];

    #[test]
    fn crc_is_crc32_iso_hdlc() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
        assert_eq!(crc32(b"a"), 0xE8B7_BE43);
    }

    #[test]
    fn e1_file_decodes_to_its_commands_in_order() {
        let mut staging = Staging::new();
        let expected = [
            Command::Init,
            Command::Move { x: 4, y: 5 },
            Command::Ptu { pan: 35, tilt: 45 },
            Command::Picture { file: 1 },
            Command::Communicate { file: 1 },
            Command::Stop,
        ]
        .map(Telecommand::Direct);
        for text in [E1, DOC_EXAMPLE] {
            let accepted = decode(text, Level::E1, None, &mut staging).unwrap();
            assert_eq!(accepted.sequence, 1);
            assert_eq!(accepted.kind, Kind::Commands(Level::E1));
            assert_eq!(accepted.commands, &expected);
            assert_eq!(accepted.new_level(), None);
        }
        assert_eq!(staging.sequence(), Some(1));
        assert_eq!(staging.commands(), &expected);
    }

    #[test]
    fn e2_file_decodes_to_its_schedule() {
        let mut staging = Staging::new();
        let accepted = decode(E2, Level::E2, Some(1), &mut staging).unwrap();
        let at = |s, command| Telecommand::At { time: t(s), command };
        let expected = [
            at("0", Command::Init),
            at("1", Command::Move { x: 4, y: 5 }),
            at("95", Command::Ptu { pan: 35, tilt: 45 }),
            at("100", Command::Picture { file: 1 }),
            at("102.5", Command::Communicate { file: 1 }),
            at("110", Command::Move { x: 5, y: 2 }),
            at("155", Command::Ptu { pan: 55, tilt: 45 }),
            at("160", Command::Picture { file: 2 }),
            at("162.5", Command::Communicate { file: 2 }),
        ];
        assert_eq!((accepted.sequence, accepted.commands), (2, &expected[..]));
        // Times are exact microseconds.
        assert_eq!(t("102.5"), Time(102_500_000));
        let exact = decode(&sealed("TCFILE 3 E2\nAT 0.000001 CLSTP\n"), Level::E2, None, &mut staging).unwrap();
        assert_eq!(exact.commands, &[Telecommand::At { time: Time(1), command: Command::Stop }]);
    }

    #[test]
    fn e3_file_decodes_to_triggered_commands() {
        let mut staging = Staging::new();
        let accepted = decode(E3, Level::E3, Some(2), &mut staging).unwrap();
        let when = |at, command| Telecommand::When { timeline: n("RobotBase"), value: v(at), command };
        let expected = [
            when("At(w0-0)", Command::Move { x: 4, y: 5 }),
            when("At(w4-5)", Command::Ptu { pan: 35, tilt: 45 }),
            when("At(w4-5)", Command::Picture { file: 1 }),
            when("At(w4-5)", Command::Communicate { file: 1 }),
            when("At(w4-5)", Command::Move { x: 5, y: 2 }),
            when("At(w5-2)", Command::Ptu { pan: 55, tilt: 45 }),
            when("At(w5-2)", Command::Picture { file: 2 }),
            when("At(w5-2)", Command::Communicate { file: 2 }),
        ];
        assert_eq!((accepted.sequence, accepted.commands), (3, &expected[..]));
    }

    #[test]
    fn e4_file_decodes_to_the_seed_goals() {
        let mut staging = Staging::new();
        let accepted = decode(E4, Level::E4, Some(3), &mut staging).unwrap();
        let goal = |value, priority| {
            Telecommand::Goal(GoalSpec { timeline: n("Mission"), value: v(value), priority, deadline: None })
        };
        let expected = [goal("Communicating(f1, w4-5, h35-45)", 10), goal("Communicating(f2, w5-2, h55-45)", 8)];
        assert_eq!((accepted.sequence, accepted.commands), (4, &expected[..]));

        let text = sealed("TCFILE 5 E4\nGOAL Mission Communicating(f1,w4-5,h35-45) PRIORITY 9 DEADLINE 900.25\n");
        let accepted = decode(&text, Level::E4, Some(4), &mut staging).unwrap();
        let spec = GoalSpec {
            timeline: n("Mission"),
            value: v("Communicating(f1, w4-5, h35-45)"),
            priority: 9,
            deadline: Some(Time(900_250_000)),
        };
        assert_eq!(accepted.commands, &[Telecommand::Goal(spec)]);
    }

    #[test]
    fn level_files_are_accepted_at_every_level() {
        for current in [Level::E1, Level::E2, Level::E3, Level::E4] {
            let mut staging = Staging::new();
            let accepted = decode(LEVEL_E4, current, Some(4), &mut staging).unwrap();
            assert_eq!((accepted.sequence, accepted.kind), (5, Kind::SetLevel));
            assert_eq!(accepted.commands, &[Telecommand::Level(Level::E4)]);
            assert_eq!(accepted.new_level(), Some(Level::E4));
        }
    }

    #[test]
    fn an_accepted_file_replaces_the_staged_one() {
        let mut staging = primed();
        let accepted = decode(&sealed("TCFILE 11 E1\nCLSTP\n"), Level::E1, Some(10), &mut staging).unwrap();
        assert_eq!(accepted.commands, &[Telecommand::Direct(Command::Stop)]);
        assert_eq!((staging.sequence(), staging.kind()), (Some(11), Some(Kind::Commands(Level::E1))));
        staging.clear();
        assert_eq!((staging.sequence(), staging.commands()), (None, &[][..]));
    }

    #[test]
    fn integrity_faults_are_rejected_before_anything_else() {
        let good = sealed("TCFILE 11 E1\nCINIT\nCMOV 4 5\n");
        // One bit flipped in the content: CMOV 4 5 -> CMOV 4 4.
        let corrupted = good.replace("CMOV 4 5", "CMOV 4 4");
        rejected_raw(&corrupted, Level::E1, 4, Reason::BadCrc);
        rejected_raw(&good.replace("CRC32 ", "CRC32 X"), Level::E1, 4, Reason::BadCrc);
        rejected_raw("TCFILE 11 E1\nCINIT\nCRC32 1234\n", Level::E1, 3, Reason::BadCrc);
        rejected_raw(&format!("{good}\n"), Level::E1, 5, Reason::MissingTrailer);
        rejected_raw("TCFILE 11 E1\nCINIT\n", Level::E1, 2, Reason::MissingTrailer);
        rejected_raw("", Level::E1, 1, Reason::MissingTrailer);
        // Even a file of the wrong level with unknown commands is first of all corrupted.
        rejected_raw("TCFILE 11 E3\nFOO\nCRC32 00000000\n", Level::E1, 3, Reason::BadCrc);
        // Without its last line end the file is still whole.
        let mut staging = Staging::new();
        assert!(decode(good.trim_end(), Level::E1, None, &mut staging).is_ok());
        // A file cut anywhere is rejected.
        for cut in 0..good.len() - 1 {
            let r = decode(good.get(..cut).unwrap(), Level::E1, None, &mut staging).unwrap_err();
            assert!(matches!(r.reason, Reason::MissingTrailer | Reason::BadCrc), "cut at {cut}: {r}");
        }
    }

    #[test]
    fn crlf_files_decode() {
        let mut text = sealed("TCFILE 11 E1\r\nCINIT\r\nCMOV 4 5  # comment\r\n");
        text.pop();
        text.push_str("\r\n").unwrap();
        let mut staging = Staging::new();
        let accepted = decode(&text, Level::E1, None, &mut staging).unwrap();
        assert_eq!(accepted.commands, &[Command::Init, Command::Move { x: 4, y: 5 }].map(Telecommand::Direct));
        // The CRC covers the line ends as sent.
        rejected_raw(&text.replacen("\r\n", "\n", 1), Level::E1, 4, Reason::BadCrc);
    }

    #[test]
    fn bad_headers_are_rejected() {
        rejected("", Level::E1, 1, Reason::BadHeader);
        rejected("# only a comment\n\n", Level::E1, 1, Reason::BadHeader);
        rejected("\n# header on line 3\nTCFILE 11\nCINIT\n", Level::E1, 3, Reason::BadHeader);
        rejected("TCFILE x E1\n", Level::E1, 1, Reason::BadHeader);
        rejected("TCFILE +11 E1\n", Level::E1, 1, Reason::BadHeader);
        rejected("TCFILE 4294967296 E1\n", Level::E1, 1, Reason::BadHeader);
        rejected("TCFILE 11 E5\n", Level::E1, 1, Reason::BadHeader);
        rejected("TCFILE 11 E1 extra\n", Level::E1, 1, Reason::BadHeader);
        rejected("TC 11 E1\n", Level::E1, 1, Reason::BadHeader);
        rejected("CINIT\nTCFILE 11 E1\n", Level::E1, 1, Reason::BadHeader);
    }

    #[test]
    fn replayed_sequence_numbers_are_rejected() {
        rejected("TCFILE 10 E1\nCINIT\n", Level::E1, 1, Reason::Replayed);
        rejected("# old\nTCFILE 3 LEVEL\nLEVEL E1\n", Level::E1, 2, Reason::Replayed);
        let mut staging = primed();
        let r = decode(&sealed("TCFILE 9 E1\n"), Level::E1, Some(10), &mut staging).unwrap_err();
        assert_eq!(r.sequence, Some(9));
        assert!(decode(&sealed("TCFILE 11 E1\n"), Level::E1, Some(10), &mut staging).is_ok());
        assert!(decode(&sealed("TCFILE 0 E1\n"), Level::E1, None, &mut staging).is_ok());
    }

    #[test]
    fn files_for_another_level_are_rejected() {
        rejected("TCFILE 11 E2\nAT 5 CINIT\n", Level::E1, 1, Reason::WrongLevel);
        rejected("TCFILE 11 E1\nCINIT\n", Level::E4, 1, Reason::WrongLevel);
        rejected("TCFILE 11 E4\n", Level::E3, 1, Reason::WrongLevel);
    }

    #[test]
    fn unknown_commands_are_rejected() {
        rejected("TCFILE 11 E1\nCINIT\nCFLY 3\n", Level::E1, 3, Reason::UnknownCommand);
        rejected("TCFILE 11 E1\ncinit\n", Level::E1, 2, Reason::UnknownCommand);
        rejected("TCFILE 11 E2\nAT 1 CJUMP\n", Level::E2, 2, Reason::UnknownCommand);
        rejected("TCFILE 11 E1\nTCFILE 12 E1\n", Level::E1, 2, Reason::UnknownCommand);
    }

    #[test]
    fn commands_of_another_level_are_not_allowed() {
        rejected("TCFILE 11 E1\nCINIT\nAT 5 CINIT\n", Level::E1, 3, Reason::NotAllowed);
        rejected("TCFILE 11 E1\nGOAL Mission Done PRIORITY 10\n", Level::E1, 2, Reason::NotAllowed);
        rejected("TCFILE 11 E2\nAT 1 CINIT\nCMOV 1 1\n", Level::E2, 3, Reason::NotAllowed);
        rejected("TCFILE 11 E2\nAT 1 AT 2 CINIT\n", Level::E2, 2, Reason::NotAllowed);
        rejected("TCFILE 11 E3\nCMOV 1 1\n", Level::E3, 2, Reason::NotAllowed);
        rejected("TCFILE 11 E3\nWHEN RobotBase At(w1)\nAT 1 CINIT\nEND\n", Level::E3, 3, Reason::NotAllowed);
        rejected("TCFILE 11 E4\nCLSTP\n", Level::E4, 2, Reason::NotAllowed);
        rejected("TCFILE 11 E4\nLEVEL E1\n", Level::E4, 2, Reason::NotAllowed);
        rejected("TCFILE 11 LEVEL\nCINIT\n", Level::E1, 2, Reason::NotAllowed);
        rejected("TCFILE 11 LEVEL\nLEVEL E2\nLEVEL E3\n", Level::E1, 3, Reason::NotAllowed);
        rejected("TCFILE 11 LEVEL\n# nothing\n", Level::E1, 3, Reason::MissingLevel);
    }

    #[test]
    fn bad_arguments_are_rejected() {
        let e1 = |line: &str| rejected(&format!("TCFILE 11 E1\n{line}\n"), Level::E1, 2, Reason::BadArgument);
        for line in [
            "CINIT now",
            "CMOV 4",
            "CMOV 4 5 6",
            "CMOV a 5",
            "CMOV 4.5 5",
            "CMOV 2147483648 0",
            "CPTU 181 0",
            "CPTU -181 0",
            "CPTU 0 91",
            "CPTU 0 -91",
            "CCAM",
            "CCAM -1",
            "CCAM 65536",
            "CCOM f1",
            "CLSTP 1",
        ] {
            e1(line);
        }
        let e2 = |line: &str| rejected(&format!("TCFILE 11 E2\n{line}\n"), Level::E2, 2, Reason::BadArgument);
        for line in ["AT", "AT 5", "AT -1 CINIT", "AT 1.0000001 CINIT", "AT 1e3 CINIT", "AT 1 CMOV 1"] {
            e2(line);
        }
        let e4 = |line: &str| rejected(&format!("TCFILE 11 E4\n{line}\n"), Level::E4, 2, Reason::BadArgument);
        for line in [
            "GOAL Mission Communicating(f1, w4-5, h35-45)",
            "GOAL Mission Communicating(f1, w4-5, h35-45) PRIORITY",
            "GOAL Mission Communicating(f1, w4-5, h35-45) PRIORITY 256",
            "GOAL Mission Communicating(f1, w4-5, h35-45) PRIORITY 10 DEADLINE",
            "GOAL Mission Communicating(f1, w4-5, h35-45) PRIORITY 10 DEADLINE soon",
            "GOAL Mission Communicating(f1, w4-5, h35-45) PRIORITY 10 DEADLINE 5 6",
            "GOAL Mission Communicating(f1, w4-5, h35-45) DEADLINE 5 PRIORITY 10",
            "GOAL Mission Communicating(f1 w4-5) PRIORITY 10",
            "GOAL Mission(x) Done PRIORITY 10",
            "GOAL Mission Communicating(f1, w4-5 PRIORITY 10",
        ] {
            e4(line);
        }
        rejected("TCFILE 11 LEVEL\nLEVEL E5\n", Level::E1, 2, Reason::BadArgument);
        rejected("TCFILE 11 LEVEL\nLEVEL E3 E4\n", Level::E1, 2, Reason::BadArgument);
        rejected("TCFILE 11 E3\nWHEN RobotBase\nCINIT\nEND\n", Level::E3, 2, Reason::BadArgument);
        rejected("TCFILE 11 E3\nWHEN RobotBase At(w1)\nCINIT\nEND now\n", Level::E3, 4, Reason::BadArgument);
    }

    #[test]
    fn names_and_values_beyond_capacity_are_named() {
        let long = "GOAL Mission Communicating(a-name-longer-than-fifteen) PRIORITY 10\n";
        rejected(&format!("TCFILE 11 E4\n{long}"), Level::E4, 2, Reason::NameTooLong);
        rejected("TCFILE 11 E4\nGOAL Mission S(a, b, c, d, e) PRIORITY 1\n", Level::E4, 2, Reason::TooManyArguments);
        assert_eq!(Reason::NameTooLong.limit(), Some(Limit::Name));
        assert_eq!(Reason::TooManyArguments.limit(), Some(Limit::ValueArgs));
    }

    #[test]
    fn schedules_out_of_order_are_rejected() {
        rejected("TCFILE 11 E2\nAT 5 CINIT\nAT 5 CMOV 1 1\nAT 4.999999 CLSTP\n", Level::E2, 4, Reason::TimeOrder);
    }

    #[test]
    fn malformed_blocks_are_rejected() {
        let when = "WHEN RobotBase At(w4-5)";
        rejected(&format!("TCFILE 11 E3\n{when}\nCPTU 1 1\n"), Level::E3, 2, Reason::BadBlock);
        rejected("TCFILE 11 E3\nEND\n", Level::E3, 2, Reason::BadBlock);
        rejected(&format!("TCFILE 11 E3\n{when}\n{when}\nCINIT\nEND\n"), Level::E3, 3, Reason::BadBlock);
        rejected(&format!("TCFILE 11 E3\n{when}\n# nothing\nEND\n"), Level::E3, 4, Reason::BadBlock);
    }

    #[test]
    fn more_telecommands_than_the_capacity_are_rejected() {
        let mut content = StdString::from("TCFILE 11 E1\n");
        for _ in 0..MAX_TELECOMMANDS {
            content.push_str("CINIT\n");
        }
        let mut staging = Staging::new();
        let full = decode(&sealed(&content), Level::E1, Some(10), &mut staging).unwrap();
        assert_eq!(full.commands.len(), MAX_TELECOMMANDS);
        content.push_str("CLSTP\n");
        let line = MAX_TELECOMMANDS as u32 + 2;
        rejected(&content, Level::E1, line, Reason::TooManyCommands);
        assert_eq!(Reason::TooManyCommands.limit(), Some(Limit::Telecommands));
        let shown = format!("{}", Rejection { line, reason: Reason::TooManyCommands, sequence: Some(11) });
        assert_eq!(shown, format!("line {line}: too many telecommands (capacity exceeded: MAX_TELECOMMANDS = 32)"));
    }

    #[test]
    fn reason_codes_are_unique_and_explicit() {
        for (i, r) in Reason::ALL.iter().enumerate() {
            assert_eq!(usize::from(r.code()), i + 1, "{r:?}: ids are 1.. in declaration order");
            assert!(Reason::ALL.iter().skip(i + 1).all(|o| o.code() != r.code()), "id {} reused", r.code());
        }
        assert_eq!(Reason::BadCrc.code(), 2);
        assert_eq!(Reason::TooManyArguments.code(), 14);
    }

    #[test]
    fn encoded_files_decode_to_the_same_telecommands() {
        for (text, level) in EXAMPLES {
            let mut staging = Staging::new();
            let accepted = decode(text, level, None, &mut staging).unwrap();
            let (sequence, kind) = (accepted.sequence, accepted.kind);
            let mut encoded = Text::new();
            encode(sequence, kind, staging.commands(), &mut encoded).unwrap();
            let mut again = Staging::new();
            decode(&encoded, level, None, &mut again).unwrap();
            assert_eq!(again, staging, "{encoded}");
            let mut twice = Text::new();
            encode(sequence, kind, again.commands(), &mut twice).unwrap();
            assert_eq!(twice, encoded);
        }
        let mut e3 = Text::new();
        let mut staging = Staging::new();
        decode(E3, Level::E3, None, &mut staging).unwrap();
        encode(3, Kind::Commands(Level::E3), staging.commands(), &mut e3).unwrap();
        assert!(e3.starts_with("TCFILE 3 E3\nWHEN RobotBase At(w0-0)\n  CMOV 4 5\nEND\nWHEN RobotBase At(w4-5)\n"));
        let goal = GoalSpec { timeline: n("Mission"), value: v("Done"), priority: 3, deadline: Some(t("1.5")) };
        let mut e4 = Text::new();
        encode(9, Kind::Commands(Level::E4), &[Telecommand::Goal(goal)], &mut e4).unwrap();
        assert_eq!(e4.lines().nth(1), Some("GOAL Mission Done PRIORITY 3 DEADLINE 1.5"));
    }

    #[test]
    fn sealing_reports_a_full_buffer() {
        let mut small = String::<16>::new();
        small.push_str("TCFILE 1 E1").unwrap();
        assert!(seal(&mut small).is_err());
        let mut empty = String::<32>::new();
        seal(&mut empty).unwrap();
        assert_eq!(empty, "CRC32 00000000\n");
        let mut tiny = String::<8>::new();
        assert!(encode(1, Kind::SetLevel, &[Telecommand::Level(Level::E1)], &mut tiny).is_err());
    }

    /// Never panics: every example with every byte replaced by a few troublesome ones, and every file
    /// of random printable bytes, sealed so that parsing gets past the CRC.
    #[test]
    fn arbitrary_input_never_panics() {
        let mut staging = Staging::new();
        for (text, level) in EXAMPLES {
            for i in 0..text.len() {
                for b in [b'(', b')', b'#', b'\n', b' ', b'-', b'9', b'\r', 0xC3] {
                    let mut bytes = std::vec::Vec::from(text.as_bytes());
                    bytes[i] = b;
                    let Ok(s) = core::str::from_utf8(&bytes) else { continue };
                    let _ = decode(s, level, None, &mut staging);
                    let content = s.split("CRC32").next().unwrap();
                    let _ = decode(&sealed(content), level, None, &mut staging);
                }
            }
        }
        let mut seed = 0x1234_5678u32;
        let alphabet = b"TCFILE 12 E1E2E3E4LEVEL\nCMOVCPTUATWHENENDGOALPRIORITYDEADLINE(),#-.0123456789 \r";
        for _ in 0..2000 {
            let mut s = StdString::from("TCFILE 1 E3\n");
            for _ in 0..(seed % 120) {
                seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12_345);
                s.push(char::from(alphabet[(seed >> 16) as usize % alphabet.len()]));
            }
            let _ = decode(&sealed(&s), Level::E3, None, &mut staging);
        }
    }

    #[test]
    fn staging_is_small() {
        // Reported in memory-budget.md; a jump here should be deliberate.
        assert!(core::mem::size_of::<Staging>() <= 4096, "{}", core::mem::size_of::<Staging>());
        std::println!("size_of::<Staging>() = {}", core::mem::size_of::<Staging>());
        std::println!("size_of::<Telecommand>() = {}", core::mem::size_of::<Telecommand>());
    }
}
