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
//! 1. **Header**, the first line that is not blank or a comment: `TCFILE SEQUENCE KIND [KEY ID]`.
//!    `SEQUENCE` is a decimal `u32`, strictly greater than the last accepted file's of the same signer
//!    (the same key, or the CRC files: any kind), so a file is never executed twice. `KIND` is the
//!    ECSS-E-70-11 autonomy level the file is written for (`E1` to `E4`), `LEVEL` for the file that
//!    changes the level, or `STOP` for the emergency stop (`crate::agent::commanding`). `KEY ID` (a decimal `u16`) names the key the file is authenticated with; a file
//!    with a MAC trailer must name it, a file with a CRC trailer must not.
//! 2. **Telecommands** of that kind (below).
//! 3. **Trailer**, the last line, over every byte before it, from the file's first byte to the line end
//!    before the trailer, comments and line ends (`\n` or `\r\n`) included; exactly one of:
//!    - `HMAC-SHA256 xxxx..`: 64 lower-case hexadecimal digits of the HMAC-SHA256 under the header's key
//!      ([`auth`]: the flight configuration requires it, and says who may command);
//!    - `CRC32 XXXXXXXX`: eight hexadecimal digits (either case) of the CRC-32/ISO-HDLC ([`crc32`]),
//!      where the controller takes unauthenticated files ([`Keyring::unauthenticated`]: the laboratory,
//!      the ground tests).
//!
//!    No comment, no blank more or less; only the trailer's own line end may follow it. A file cut short
//!    has no trailer (or the wrong CRC or MAC) and is rejected.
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
//! | `E4` | `GOAL TIMELINE VALUE PRIORITY P [DEADLINE T]`: a goal token (`P`: `u8`, >= 10 hard), achieved by `T` at the latest; `RECALL ID` or `RECALL TIMELINE VALUE`: withdraw a pending goal, by the id telemetry gave it or by its value | [`Telecommand::Goal`], [`Telecommand::Recall`] |
//! | `LEVEL` | exactly one `LEVEL E1`..`LEVEL E4` | [`Telecommand::Level`] |
//! | `STOP` | exactly one `CLSTP`: the emergency stop | [`Telecommand::Direct`] of [`Command::Stop`] |
//!
//! Goals use the timeline syntax, `GOAL Mission Communicating(f1, w4-5, h35-45) PRIORITY 10`, not the
//! PDDL atom `(mission_communicating f1 w4-5 h35-45)`: it is what the agent posts ([`crate::agent::Goal`]
//! is a timeline and a [`Value`]), the same syntax as E3's triggers, and the Planning Reactor's model
//! (`domains/rover/reactor.txt`) already turns it into the atom.
//!
//! A file is accepted only at its own level: a command file whose kind is not the controller's current
//! level is rejected ([`Reason::WrongLevel`]); `LEVEL` and `STOP` files are accepted at every level. Each kind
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
//! [`decode`] checks the trailer (the CRC at once, a MAC once the header named its key), then the header
//! against the [`Keyring`] (key known and not revoked, MAC right, sequence number newer than the signer's
//! last) and the level. It then reads the file twice: once to check every line and count its telecommands, then, only if
//! all is well, again to fill the caller's [`Staging`] area. A rejected file leaves the staging area
//! exactly as it was (the previous file's commands, not yet consumed, survive a bad upload); an accepted
//! one replaces its contents. The caller records the accepted sequence number in the keyring
//! ([`Keyring::accepted`]) for the next `decode`. [`seal`], [`authenticate`] and [`encode`] write files
//! with their trailer, for ground tools and tests.
//!
//! ```
//! use gotcha_core::tc::{self, Command, Keyring, Level, Staging, Telecommand};
//! let mut text = heapless::String::<128>::new();
//! text.push_str("TCFILE 7 E1\nCMOV 4 5\n")?;
//! tc::seal(&mut text)?;
//! let mut staging = Staging::new();
//! let mut keys = Keyring::unauthenticated();
//! let accepted = tc::decode(&text, Level::E1, &keys, &mut staging).unwrap();
//! assert_eq!(accepted.commands, &[Telecommand::Direct(Command::Move { x: 4, y: 5 })]);
//! keys.accepted(accepted.signer, accepted.sequence).unwrap();
//! // The same file again is a replay.
//! let replay = tc::decode(&text, Level::E1, &keys, &mut staging).unwrap_err();
//! assert_eq!(replay.reason, tc::Reason::Replayed);
//! // In flight a MAC is required: the CRC file commands nothing.
//! let mut flight = Keyring::new();
//! flight.provision(tc::Key::new(1, [0x5A; 32])).unwrap();
//! let unauthenticated = tc::decode(&text, Level::E1, &flight, &mut staging).unwrap_err();
//! assert_eq!(unauthenticated.reason, tc::Reason::Unauthenticated);
//! # Ok::<(), heapless::CapacityError>(())
//! ```

pub mod auth;
mod crc;
mod decode;
mod encode;
#[cfg(test)]
mod examples;

pub use auth::{Key, Keyring, Signer};
pub use crc::{Crc32, Trailer, crc32, trailer};
pub use decode::{claims_stop, decode};
pub use encode::{authenticate, encode, seal};

use crate::limits::{Limit, MAX_TELECOMMANDS};
use crate::time::Time;
use crate::value::{Name, Value};
use core::fmt;
use heapless::Vec;

/// An ECSS-E-70-11 mission-execution autonomy level.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug, serde::Serialize, serde::Deserialize)]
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
    /// The emergency stop (header `STOP`): taken at every level, at the start of the tick it arrives in.
    Stop,
}

impl Kind {
    /// As in the header: `E1` .. `E4`, `LEVEL` (its stable telemetry name).
    pub const fn as_str(self) -> &'static str {
        match self {
            Kind::Commands(level) => level.as_str(),
            Kind::SetLevel => "LEVEL",
            Kind::Stop => "STOP",
        }
    }
}

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A direct (E1) command, paper Fig. 5; the name in the file is in brackets.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, serde::Serialize, serde::Deserialize)]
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
    /// Hard from `agent::HARD_PRIORITY` (10) on, soft below (paper section 4.3).
    pub priority: u8,
    pub deadline: Option<Time>,
}

/// A pending goal ground withdraws (`RECALL`).
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Recall {
    /// By the id telemetry gave it (`GoalPosted`).
    Goal(u16),
    /// By its timeline and value, as it was posted.
    Value { timeline: Name, value: Value },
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
    /// E4: a goal withdrawn; the Planning Reactor plans again without it.
    Recall(Recall),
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
    /// Longer than [`crate::limits::MAX_TC_FILE`] bytes: not read at all (line 0).
    TooLong = 16,
    /// Not UTF-8 text: not read at all (line 0).
    NotText = 17,
    /// Sealed with a CRC only, where a MAC is required (or a header naming a key above a CRC trailer).
    Unauthenticated = 18,
    /// The header's key id is not provisioned.
    UnknownKey = 19,
    /// The header's key was revoked.
    RevokedKey = 20,
    /// The MAC is unreadable or is not the MAC of the content under the header's key: forged, corrupted
    /// or sealed with another secret.
    BadMac = 21,
    /// A `STOP` file without its `CLSTP` line.
    MissingStop = 22,
}

impl Reason {
    /// Every reason, in id order.
    pub const ALL: [Reason; 22] = [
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
        Reason::TooLong,
        Reason::NotText,
        Reason::Unauthenticated,
        Reason::UnknownKey,
        Reason::RevokedKey,
        Reason::BadMac,
        Reason::MissingStop,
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
            Reason::TooLong => "TooLong",
            Reason::NotText => "NotText",
            Reason::Unauthenticated => "Unauthenticated",
            Reason::UnknownKey => "UnknownKey",
            Reason::RevokedKey => "RevokedKey",
            Reason::BadMac => "BadMac",
            Reason::MissingStop => "MissingStop",
        }
    }

    /// The capacity that ran out, if that is the reason.
    pub const fn limit(self) -> Option<Limit> {
        match self {
            Reason::TooManyCommands => Some(Limit::Telecommands),
            Reason::TooLong => Some(Limit::TcFile),
            Reason::NameTooLong => Some(Limit::Name),
            Reason::TooManyArguments => Some(Limit::ValueArgs),
            _ => None,
        }
    }

    pub const fn text(self) -> &'static str {
        match self {
            Reason::MissingTrailer => "no CRC32 or HMAC-SHA256 trailer as the last line (truncated file)",
            Reason::BadCrc => "CRC mismatch or unreadable trailer",
            Reason::BadHeader => "expected the header TCFILE SEQUENCE E1|E2|E3|E4|LEVEL|STOP [KEY ID] (KEY with a MAC)",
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
            Reason::TooLong => "file longer than the mailbox holds",
            Reason::NotText => "not UTF-8 text",
            Reason::Unauthenticated => "no MAC: the file is sealed with a CRC only",
            Reason::UnknownKey => "the header's key id is not provisioned",
            Reason::RevokedKey => "the header's key is revoked",
            Reason::BadMac => "MAC mismatch or unreadable MAC trailer",
            Reason::MissingStop => "STOP file without its CLSTP line",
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
    /// Whose file it is: record its sequence number with [`Keyring::accepted`] once it is taken.
    pub signer: Signer,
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

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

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
    fn staging_is_small() {
        // Reported in memory-budget.md; a jump here should be deliberate.
        assert!(core::mem::size_of::<Staging>() <= 4096, "{}", core::mem::size_of::<Staging>());
        std::println!("size_of::<Staging>() = {}", core::mem::size_of::<Staging>());
        std::println!("size_of::<Telecommand>() = {}", core::mem::size_of::<Telecommand>());
    }
}
