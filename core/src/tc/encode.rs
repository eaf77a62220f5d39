//! Writing telecommand files: the trailer that seals them, whole files from telecommands.

use super::auth::{Key, MacTrailer};
use super::{Kind, Recall, Telecommand, trailer};
use crate::value::{Name, Value};
use core::fmt::{self, Write};
use heapless::{CapacityError, String};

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

/// Appends the `HMAC-SHA256` trailer under `key` to the file content in `out` (and a line end before
/// it if the content lacks one). The header must name the key (`TCFILE SEQUENCE KIND KEY ID`).
///
/// # Errors
/// [`CapacityError`] when `out` cannot hold it; `out` then holds part of the trailer.
pub fn authenticate<const N: usize>(out: &mut String<N>, key: &Key) -> Result<(), CapacityError> {
    if !out.is_empty() && !out.ends_with('\n') {
        out.push('\n')?;
    }
    let trailer = MacTrailer(key.mac(out.as_bytes()));
    writeln!(out, "{trailer}").map_err(|_| CapacityError::default())
}

/// Writes a whole sealed file into `out` (cleared first): the header (naming `key`, if any), one line
/// per telecommand (E3 commands with the same trigger in a row share one `WHEN` block), the trailer
/// (the MAC under `key`, or else the CRC).
///
/// # Errors
/// [`CapacityError`] when `out` cannot hold it.
pub fn encode<const N: usize>(
    sequence: u32,
    kind: Kind,
    key: Option<&Key>,
    commands: &[Telecommand],
    out: &mut String<N>,
) -> Result<(), CapacityError> {
    out.clear();
    write_body(sequence, kind, key, commands, out).map_err(|_| CapacityError::default())?;
    match key {
        Some(key) => authenticate(out, key),
        None => seal(out),
    }
}

fn write_body(
    sequence: u32,
    kind: Kind,
    key: Option<&Key>,
    commands: &[Telecommand],
    out: &mut impl Write,
) -> fmt::Result {
    write!(out, "TCFILE {sequence} {kind}")?;
    if let Some(key) = key {
        write!(out, " KEY {}", key.id)?;
    }
    out.write_str("\n")?;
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
            Telecommand::Recall(Recall::Goal(id)) => writeln!(out, "RECALL {id}")?,
            Telecommand::Recall(Recall::Value { timeline, value }) => writeln!(out, "RECALL {timeline} {value}")?,
            Telecommand::Level(level) => writeln!(out, "LEVEL {level}")?,
        }
        block = trigger;
    }
    if block.is_some() {
        out.write_str("END\n")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::examples::*;
    use super::super::{GoalSpec, Level, Staging, decode};
    use super::*;

    #[test]
    fn encoded_files_decode_to_the_same_telecommands() {
        for (text, level) in EXAMPLES {
            let mut staging = Staging::new();
            let accepted = decode(text, level, &open(), &mut staging).unwrap();
            let (sequence, kind) = (accepted.sequence, accepted.kind);
            let mut encoded = Text::new();
            encode(sequence, kind, None, staging.commands(), &mut encoded).unwrap();
            let mut again = Staging::new();
            decode(&encoded, level, &open(), &mut again).unwrap();
            assert_eq!(again, staging, "{encoded}");
            let mut twice = Text::new();
            encode(sequence, kind, None, again.commands(), &mut twice).unwrap();
            assert_eq!(twice, encoded);
        }
        let mut e3 = Text::new();
        let mut staging = Staging::new();
        decode(E3, Level::E3, &open(), &mut staging).unwrap();
        encode(3, Kind::Commands(Level::E3), None, staging.commands(), &mut e3).unwrap();
        assert!(e3.starts_with("TCFILE 3 E3\nWHEN RobotBase At(w0-0)\n  CMOV 4 5\nEND\nWHEN RobotBase At(w4-5)\n"));
        let goal = GoalSpec { timeline: n("Mission"), value: v("Done"), priority: 3, deadline: Some(t("1.5")) };
        let mut e4 = Text::new();
        encode(9, Kind::Commands(Level::E4), None, &[Telecommand::Goal(goal)], &mut e4).unwrap();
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
        assert!(encode(1, Kind::SetLevel, None, &[Telecommand::Level(Level::E1)], &mut tiny).is_err());
    }
}
