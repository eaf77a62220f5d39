//! Reading telecommand files, all or nothing: integrity and header first, then every line, staged as it is checked.

use super::auth::{Keyring, Seal, Signer, hex_tag};
use super::{Accepted, Command, GoalSpec, Kind, Level, Reason, Recall, Rejection, Staging, Telecommand, crc32};
use crate::limits::Limit;
use crate::num::Fixed;
use crate::time::Time;
use crate::value::{Name, Value, ValueError};

/// Decodes a whole telecommand file for a controller at level `current` whose keys, and the last
/// sequence number accepted under each, are `keys`. The staging area is emptied first; on success it
/// holds the file's telecommands, and on failure nothing: no telecommand of a rejected file is staged.
///
/// # Errors
/// A [`Rejection`] naming the first fault's line and [`Reason`]: integrity (trailer, CRC) first, then
/// the header, its authentication (key, MAC), sequence number and level, then the lines in order.
pub fn decode<'s>(
    text: &str,
    current: Level,
    keys: &Keyring,
    staging: &'s mut Staging,
) -> Result<Accepted<'s>, Rejection> {
    staging.clear();
    let file = check(text, current, keys)?;
    // One pass: each line is staged as it is checked, and a fault anywhere empties the staging area.
    let filled = walk(&file, |tc| staging.items.push(tc).map_err(|_| Reason::TooManyCommands));
    if let Err(rejection) = filled {
        staging.clear();
        return Err(rejection);
    }
    staging.file = Some((file.sequence, file.kind));
    Ok(Accepted { signer: file.signer, sequence: file.sequence, kind: file.kind, commands: &staging.items })
}

/// A file whose integrity, header, authentication, sequence number and level were checked.
struct File<'a> {
    /// Everything before the trailer.
    content: &'a str,
    /// The lines after the header's.
    body: Lines<'a>,
    signer: Signer,
    sequence: u32,
    kind: Kind,
}

impl File<'_> {
    fn reject(&self, line: u32, reason: Reason) -> Rejection {
        Rejection { line, reason, sequence: Some(self.sequence) }
    }

    fn trailer_line(&self) -> u32 {
        trailer_line(self.content)
    }
}

/// The trailer's line number, after the lines of `content` (counted only for a rejection's message).
fn trailer_line(content: &str) -> u32 {
    u32::try_from(content.bytes().filter(|&b| b == b'\n').count()).unwrap_or(u32::MAX).saturating_add(1)
}

/// Whether the header of `text` names a `STOP` file. A peek, neither checked nor authenticated: it
/// only spares the start of a tick from decoding a file that cannot be an emergency stop (the
/// synchronisation decodes every file).
pub fn claims_stop(text: &str) -> bool {
    Lines::new(text).find_map(|(_, mut words)| words.next().map(|_| words.nth(1) == Some("STOP"))).unwrap_or(false)
}

fn check<'a>(text: &'a str, current: Level, keys: &Keyring) -> Result<File<'a>, Rejection> {
    // The trailer is the last line; only its own line end may follow.
    let body = text.strip_suffix('\n').unwrap_or(text);
    let (content, trailer) = match body.rfind('\n') {
        Some(i) => body.split_at_checked(i + 1).unwrap_or((body, "")),
        None => ("", body),
    };
    let reject = |line, reason| Rejection { line, reason, sequence: None };

    // Integrity before anything else: the lines of a corrupted file would give misleading faults. The
    // trailer is exactly `CRC32 XXXXXXXX` or `HMAC-SHA256 X..` (its line end `\n` or `\r\n`): no blank
    // more or less. A MAC is checked once the header has named its key.
    let trailer = trailer.strip_suffix('\r').unwrap_or(trailer);
    let seal = if let Some(digits) = trailer.strip_prefix("CRC32") {
        let crc =
            digits.strip_prefix(' ').and_then(hex32).ok_or_else(|| reject(trailer_line(content), Reason::BadCrc))?;
        if crc != crc32(content.as_bytes()) {
            return Err(reject(trailer_line(content), Reason::BadCrc));
        }
        Seal::Crc
    } else if let Some(digits) = trailer.strip_prefix("HMAC-SHA256") {
        Seal::Mac(
            digits.strip_prefix(' ').and_then(hex_tag).ok_or_else(|| reject(trailer_line(content), Reason::BadMac))?,
        )
    } else {
        return Err(reject(trailer_line(content), Reason::MissingTrailer));
    };

    // `TCFILE SEQUENCE KIND [KEY ID]`.
    let mut lines = Lines::new(content);
    let Some((header_line, first, mut rest)) =
        lines.by_ref().find_map(|(n, mut words)| words.next().map(|first| (n, first, words)))
    else {
        return Err(reject(1, Reason::BadHeader));
    };
    let body = lines;
    let sequence = rest.next().and_then(decimal);
    let kind = match rest.next() {
        Some("LEVEL") => Some(Kind::SetLevel),
        Some("STOP") => Some(Kind::Stop),
        Some(level) => Level::parse(level).map(Kind::Commands),
        None => None,
    };
    let key = match (rest.next(), rest.next()) {
        (None, _) => Ok(None),
        (Some("KEY"), Some(id)) => decimal(id).map(Some).ok_or(()),
        _ => Err(()),
    };
    let (Some(sequence), Some(kind), "TCFILE", Ok(key), None) = (sequence, kind, first, key, rest.next()) else {
        return Err(reject(header_line, Reason::BadHeader));
    };
    let signer = keys.signer(key, content.as_bytes(), seal).map_err(|reason| {
        // A MAC is the trailer's; the rest is the header's.
        let line = if reason == Reason::BadMac { trailer_line(content) } else { header_line };
        reject(line, reason)
    })?;

    let file = File { content, body, signer, sequence, kind };
    if keys.last(signer).is_some_and(|last| sequence <= last) {
        return Err(file.reject(header_line, Reason::Replayed));
    }
    if matches!(kind, Kind::Commands(level) if level != current) {
        return Err(file.reject(header_line, Reason::WrongLevel));
    }
    Ok(file)
}

/// A decimal number of digits only (no sign, no blank).
fn decimal<T: core::str::FromStr>(word: &str) -> Option<T> {
    word.bytes().all(|b| b.is_ascii_digit()).then(|| word.parse().ok()).flatten()
}

/// Where a walk over the lines is.
#[derive(Default)]
struct Walk {
    /// The open `WHEN` block: its line, trigger and commands so far.
    block: Option<(u32, Name, Value, usize)>,
    last_time: Time,
    /// `LEVEL` lines of a `LEVEL` file, `CLSTP` lines of a `STOP` file.
    levels: usize,
}

/// Checks every telecommand line after the header, giving each telecommand to `emit` in order.
fn walk(file: &File<'_>, mut emit: impl FnMut(Telecommand) -> Result<(), Reason>) -> Result<(), Rejection> {
    let mut at = Walk::default();
    for (line, mut words) in file.body.clone() {
        let Some(first) = words.next() else { continue };
        telecommand(file.kind, &mut at, line, first, words, &mut emit).map_err(|r| file.reject(line, r))?;
    }
    if let Some((line, ..)) = at.block {
        return Err(file.reject(line, Reason::BadBlock));
    }
    match (file.kind, at.levels) {
        (Kind::SetLevel, 0) => return Err(file.reject(file.trailer_line(), Reason::MissingLevel)),
        (Kind::Stop, 0) => return Err(file.reject(file.trailer_line(), Reason::MissingStop)),
        _ => {}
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
    Recall,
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
            "RECALL" => Keyword::Recall,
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
        Kind::Commands(Level::E4) => match key {
            Keyword::Goal => emit(Telecommand::Goal(goal(args)?)),
            Keyword::Recall => emit(Telecommand::Recall(recall(args)?)),
            _ => Err(Reason::NotAllowed),
        },
        Kind::Stop => {
            if key != Keyword::Clstp || at.levels > 0 {
                return Err(Reason::NotAllowed);
            }
            no_more(args)?;
            at.levels += 1;
            emit(Telecommand::Direct(Command::Stop))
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

/// `ID` or `TIMELINE VALUE`.
fn recall(mut args: Tokens<'_>) -> Result<Recall, Reason> {
    let first = args.next().ok_or(Reason::BadArgument)?;
    let recall = match args.next() {
        None => Recall::Goal(decimal(first).ok_or(Reason::BadArgument)?),
        Some(v) => Recall::Value { timeline: name(Some(first))?, value: value(Some(v))? },
    };
    no_more(args)?;
    Ok(recall)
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

/// The lines of a text, numbered from 1, as words with comments removed; where it is, the rest of the
/// text (the lines after the header are walked from there).
#[derive(Clone)]
struct Lines<'a> {
    rest: &'a str,
    number: u32,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Self {
        Lines { rest: text, number: 0 }
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = (u32, Tokens<'a>);

    /// Split at `\n` (none after the last line), cut at `#`.
    fn next(&mut self) -> Option<(u32, Tokens<'a>)> {
        if self.rest.is_empty() {
            return None;
        }
        let (raw, rest) = self.rest.split_once('\n').unwrap_or((self.rest, ""));
        self.rest = rest;
        self.number = self.number.saturating_add(1);
        let code = raw.split_once('#').map_or(raw, |(code, _)| code);
        Some((self.number, Tokens(code)))
    }
}

/// The words of a line, split at blanks except inside parentheses: `At(w4-5)`,
/// `Communicating(f1, w4-5, h35-45)`.
#[derive(Clone)]
struct Tokens<'a>(&'a str);

impl<'a> Iterator for Tokens<'a> {
    type Item = &'a str;

    fn next(&mut self) -> Option<&'a str> {
        let blanks = self.0.bytes().position(|b| !b.is_ascii_whitespace()).unwrap_or(self.0.len());
        let rest = self.0.get(blanks..)?;
        let mut depth = 0u32;
        // By bytes, not characters: every delimiter is ASCII, so every split falls on a character
        // boundary, and no character needs decoding.
        let end = rest
            .bytes()
            .position(|b| {
                match b {
                    b'(' => depth = depth.saturating_add(1),
                    b')' => depth = depth.saturating_sub(1),
                    _ => {}
                }
                depth == 0 && b.is_ascii_whitespace()
            })
            .unwrap_or(rest.len());
        let (word, tail) = rest.split_at_checked(end)?;
        self.0 = tail;
        (!word.is_empty()).then_some(word)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::super::examples::*;
    use super::super::{Key, seal};
    use super::*;
    use crate::limits::MAX_TELECOMMANDS;
    use std::format;
    use std::string::String as StdString;

    fn sealed(content: &str) -> Text {
        let mut text = Text::new();
        text.push_str(content).unwrap();
        seal(&mut text).unwrap();
        text
    }

    /// A staging area holding an accepted file (sequence 10), to show that a rejection empties it.
    fn primed() -> Staging {
        let mut staging = Staging::new();
        decode(&sealed("TCFILE 10 LEVEL\nLEVEL E2\n"), Level::E1, &open(), &mut staging).unwrap();
        staging
    }

    /// `text` is rejected at `line` for `reason`, and the staging area it found full is left empty.
    #[track_caller]
    fn rejected_by(keys: &Keyring, text: &str, current: Level, line: u32, reason: Reason) {
        let mut staging = primed();
        let got = decode(text, current, keys, &mut staging).unwrap_err();
        assert_eq!((got.line, got.reason), (line, reason), "{text}");
        assert_eq!(staging, Staging::new(), "a rejected file left telecommands staged");
    }

    #[track_caller]
    fn rejected_raw(text: &str, current: Level, line: u32, reason: Reason) {
        rejected_by(&after(10), text, current, line, reason);
    }

    #[track_caller]
    fn rejected(content: &str, current: Level, line: u32, reason: Reason) {
        rejected_raw(&sealed(content), current, line, reason);
    }

    #[test]
    fn the_trailer_is_exactly_crc32_and_eight_digits() {
        let file = sealed("TCFILE 11 LEVEL\nLEVEL E4\n");
        let trailer = file.as_str().lines().last().unwrap();
        let content = file.as_str().strip_suffix(&std::format!("{trailer}\n")).unwrap();
        let with = |t: &str| std::format!("{content}{t}");
        let mut staging = Staging::new();
        assert!(decode(&with(&std::format!("{trailer}\r\n")), Level::E4, &open(), &mut staging).is_ok());
        assert!(decode(&with(trailer), Level::E4, &open(), &mut staging).is_ok(), "no line end after it");
        let digits = trailer.strip_prefix("CRC32 ").unwrap();
        for (bad, reason) in [
            (std::format!("{trailer} \n"), Reason::BadCrc),
            (std::format!("{trailer}\t\n"), Reason::BadCrc),
            (std::format!("CRC32  {digits}\n"), Reason::BadCrc),
            (std::format!(" {trailer}\n"), Reason::MissingTrailer),
            (std::format!("crc32 {digits}\n"), Reason::MissingTrailer),
        ] {
            rejected_raw(&with(&bad), Level::E4, 3, reason);
        }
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
            let accepted = decode(text, Level::E1, &open(), &mut staging).unwrap();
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
        let accepted = decode(E2, Level::E2, &after(1), &mut staging).unwrap();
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
        let exact = decode(&sealed("TCFILE 3 E2\nAT 0.000001 CLSTP\n"), Level::E2, &open(), &mut staging).unwrap();
        assert_eq!(exact.commands, &[Telecommand::At { time: Time(1), command: Command::Stop }]);
    }

    #[test]
    fn e3_file_decodes_to_triggered_commands() {
        let mut staging = Staging::new();
        let accepted = decode(E3, Level::E3, &after(2), &mut staging).unwrap();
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
        let accepted = decode(E4, Level::E4, &after(3), &mut staging).unwrap();
        let goal = |value, priority| {
            Telecommand::Goal(GoalSpec { timeline: n("Mission"), value: v(value), priority, deadline: None })
        };
        let expected = [goal("Communicating(f1, w4-5, h35-45)", 10), goal("Communicating(f2, w5-2, h55-45)", 8)];
        assert_eq!((accepted.sequence, accepted.commands), (4, &expected[..]));

        let text = sealed("TCFILE 5 E4\nGOAL Mission Communicating(f1,w4-5,h35-45) PRIORITY 9 DEADLINE 900.25\n");
        let accepted = decode(&text, Level::E4, &after(4), &mut staging).unwrap();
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
            let accepted = decode(LEVEL_E4, current, &after(4), &mut staging).unwrap();
            assert_eq!((accepted.sequence, accepted.kind), (5, Kind::SetLevel));
            assert_eq!(accepted.commands, &[Telecommand::Level(Level::E4)]);
            assert_eq!(accepted.new_level(), Some(Level::E4));
        }
    }

    #[test]
    fn an_accepted_file_replaces_the_staged_one() {
        let mut staging = primed();
        let accepted = decode(&sealed("TCFILE 11 E1\nCLSTP\n"), Level::E1, &after(10), &mut staging).unwrap();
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
        assert!(decode(good.trim_end(), Level::E1, &open(), &mut staging).is_ok());
        // A file cut anywhere is rejected.
        for cut in 0..good.len() - 1 {
            let r = decode(good.get(..cut).unwrap(), Level::E1, &open(), &mut staging).unwrap_err();
            assert!(matches!(r.reason, Reason::MissingTrailer | Reason::BadCrc), "cut at {cut}: {r}");
        }
    }

    #[test]
    fn crlf_files_decode() {
        let mut text = sealed("TCFILE 11 E1\r\nCINIT\r\nCMOV 4 5  # comment\r\n");
        text.pop();
        text.push_str("\r\n").unwrap();
        let mut staging = Staging::new();
        let accepted = decode(&text, Level::E1, &open(), &mut staging).unwrap();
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
        let r = decode(&sealed("TCFILE 9 E1\n"), Level::E1, &after(10), &mut staging).unwrap_err();
        assert_eq!(r.sequence, Some(9));
        assert!(decode(&sealed("TCFILE 11 E1\n"), Level::E1, &after(10), &mut staging).is_ok());
        assert!(decode(&sealed("TCFILE 0 E1\n"), Level::E1, &open(), &mut staging).is_ok());
    }

    /// Ground's key 1 and the flight keyring holding it, a revoked key 2 and the key 3 of a second
    /// station; no CRC files.
    fn flight() -> (Keyring, Key) {
        let key = Key::new(1, [0x5A; 32]);
        let mut keys = Keyring::new();
        keys.provision(key).unwrap();
        keys.provision(Key { revoked: true, ..Key::new(2, [0x33; 32]) }).unwrap();
        keys.provision(Key::new(3, [0x77; 32])).unwrap();
        (keys, key)
    }

    /// `content` with its MAC trailer under `key`.
    fn signed(content: &str, key: &Key) -> Text {
        let mut text = Text::new();
        text.push_str(content).unwrap();
        super::super::authenticate(&mut text, key).unwrap();
        text
    }

    #[track_caller]
    fn refused(text: &str, keys: &Keyring, line: u32, reason: Reason) {
        rejected_by(keys, text, Level::E1, line, reason);
    }

    #[test]
    fn an_authenticated_file_is_accepted_under_its_key() {
        let (keys, key) = flight();
        let file = signed("TCFILE 5 E1 KEY 1\nCMOV 4 5\n", &key);
        assert!(file.lines().last().unwrap().starts_with("HMAC-SHA256 "), "{file}");
        let mut staging = Staging::new();
        let accepted = decode(&file, Level::E1, &keys, &mut staging).unwrap();
        assert_eq!((accepted.signer, accepted.sequence), (Signer::Key(1), 5));
        assert_eq!(accepted.commands, &[Telecommand::Direct(Command::Move { x: 4, y: 5 })]);
        // Lower-case digits only: one form per MAC, so that every flipped bit is seen.
        let digits = file.lines().last().unwrap().strip_prefix("HMAC-SHA256 ").unwrap().to_uppercase();
        let upper = format!("TCFILE 5 E1 KEY 1\nCMOV 4 5\nHMAC-SHA256 {digits}\n");
        assert_eq!(decode(&upper, Level::E1, &keys, &mut staging).unwrap_err().reason, Reason::BadMac);
        let mut encoded = Text::new();
        let commands = [Telecommand::Direct(Command::Move { x: 4, y: 5 })];
        super::super::encode(5, Kind::Commands(Level::E1), Some(&key), &commands, &mut encoded).unwrap();
        assert_eq!(encoded, file);
    }

    #[test]
    fn threat_model_forged_files_are_rejected() {
        let (keys, _) = flight();
        // No MAC at all: what anyone can write.
        refused(&sealed("TCFILE 11 E1\nCMOV 9 9\n"), &keys, 1, Reason::Unauthenticated);
        refused(&sealed("TCFILE 11 E1 KEY 1\nCMOV 9 9\n"), &keys, 1, Reason::Unauthenticated);
        // A made-up MAC, and one under a guessed secret.
        let zeros = format!("TCFILE 11 E1 KEY 1\nCMOV 9 9\nHMAC-SHA256 {}\n", "0".repeat(64));
        refused(&zeros, &keys, 3, Reason::BadMac);
        refused(&signed("TCFILE 11 E1 KEY 1\nCMOV 9 9\n", &Key::new(1, [0; 32])), &keys, 3, Reason::BadMac);
        // A MAC must name its key; an unreadable MAC is a bad one.
        refused(&signed("TCFILE 11 E1\nCMOV 9 9\n", &Key::new(1, [0x5A; 32])), &keys, 1, Reason::BadHeader);
        refused("TCFILE 11 E1 KEY 1\nHMAC-SHA256 12ab\n", &keys, 2, Reason::BadMac);
        refused("TCFILE 11 E1 KEY 1\nHMAC-SHA256\n", &keys, 2, Reason::BadMac);
        for header in ["TCFILE 11 E1 KEY", "TCFILE 11 E1 KEY x", "TCFILE 11 E1 KEY 1 2", "TCFILE 11 E1 ID 1"] {
            refused(&signed(&format!("{header}\n"), &Key::new(1, [0x5A; 32])), &keys, 1, Reason::BadHeader);
        }
    }

    #[test]
    fn threat_model_a_bit_flipped_anywhere_is_rejected() {
        let (keys, key) = flight();
        let file = signed("TCFILE 11 E1 KEY 1\nCINIT\nCMOV 4 5\n", &key);
        let mut staging = Staging::new();
        for at in 0..file.len() {
            for bit in 0..8 {
                let mut bytes = file.as_bytes().to_vec();
                bytes[at] ^= 1 << bit;
                let Ok(text) = core::str::from_utf8(&bytes) else { continue };
                let verdict = decode(text, Level::E1, &keys, &mut staging);
                assert!(verdict.is_err(), "bit {bit} of byte {at} flipped, accepted: {text}");
            }
        }
    }

    #[test]
    fn threat_model_a_truncated_file_is_rejected() {
        let (keys, key) = flight();
        let file = signed("TCFILE 11 E1 KEY 1\nCINIT\nCMOV 4 5\n", &key);
        let mut staging = Staging::new();
        for cut in 0..file.len() - 1 {
            let r = decode(file.get(..cut).unwrap(), Level::E1, &keys, &mut staging).unwrap_err();
            assert!(matches!(r.reason, Reason::MissingTrailer | Reason::BadMac), "cut at {cut}: {r}");
        }
    }

    #[test]
    fn threat_model_replays_are_rejected_per_key() {
        let (mut keys, key) = flight();
        let file = signed("TCFILE 11 E1 KEY 1\nCINIT\n", &key);
        let mut staging = Staging::new();
        let accepted = decode(&file, Level::E1, &keys, &mut staging).unwrap();
        keys.accepted(accepted.signer, accepted.sequence).unwrap();
        refused(&file, &keys, 1, Reason::Replayed);
        refused(&signed("TCFILE 3 E1 KEY 1\nCINIT\n", &key), &keys, 1, Reason::Replayed);
        // Another station's key has its own numbers.
        let station = Key::new(3, [0x77; 32]);
        assert!(decode(&signed("TCFILE 3 E1 KEY 3\nCINIT\n", &station), Level::E1, &keys, &mut staging).is_ok());
    }

    #[test]
    fn threat_model_unknown_and_revoked_keys_are_rejected() {
        let (keys, _) = flight();
        refused(&signed("TCFILE 11 E1 KEY 9\nCINIT\n", &Key::new(9, [1; 32])), &keys, 1, Reason::UnknownKey);
        // Even with the right secret, a revoked key commands nothing.
        let revoked = Key::new(2, [0x33; 32]);
        refused(&signed("TCFILE 11 E1 KEY 2\nCINIT\n", &revoked), &keys, 1, Reason::RevokedKey);
        // A keyring with no key refuses everything.
        refused(
            &signed("TCFILE 11 E1 KEY 1\nCINIT\n", &Key::new(1, [0x5A; 32])),
            &Keyring::new(),
            1,
            Reason::UnknownKey,
        );
        refused(&sealed("TCFILE 11 E1\nCINIT\n"), &Keyring::new(), 1, Reason::Unauthenticated);
    }

    #[test]
    fn a_stop_file_is_one_clstp_at_every_level() {
        for level in [Level::E1, Level::E2, Level::E3, Level::E4] {
            let mut staging = Staging::new();
            let accepted = decode(&sealed("TCFILE 11 STOP\nCLSTP\n"), level, &after(10), &mut staging).unwrap();
            assert_eq!((accepted.kind, accepted.commands), (Kind::Stop, &[Telecommand::Direct(Command::Stop)][..]));
        }
        rejected("TCFILE 11 STOP\n", Level::E4, 2, Reason::MissingStop);
        rejected("TCFILE 11 STOP\nCLSTP\nCLSTP\n", Level::E4, 3, Reason::NotAllowed);
        rejected("TCFILE 11 STOP\nCMOV 1 1\n", Level::E1, 2, Reason::NotAllowed);
        rejected("TCFILE 11 STOP\nCLSTP now\n", Level::E1, 2, Reason::BadArgument);
        // The peek at the start of a tick: the header's kind, after comments and blank lines.
        assert!(claims_stop(&sealed("# stop it\n\nTCFILE 11 STOP\nCLSTP\n")));
        assert!(claims_stop("TCFILE 11 STOP KEY 1\n"));
        assert!(!claims_stop(&sealed("TCFILE 11 E1\nCLSTP\n")));
        assert!(!claims_stop("TCFILE STOP\n") && !claims_stop(""));
    }

    #[test]
    fn an_e4_file_recalls_goals_by_id_or_by_value() {
        let mut staging = Staging::new();
        let text = sealed("TCFILE 11 E4\nRECALL 7\nRECALL Mission Communicating(f2, w5-2, h55-45)\n");
        let accepted = decode(&text, Level::E4, &after(10), &mut staging).unwrap();
        let by_value = Recall::Value { timeline: n("Mission"), value: v("Communicating(f2, w5-2, h55-45)") };
        assert_eq!(accepted.commands, &[Telecommand::Recall(Recall::Goal(7)), Telecommand::Recall(by_value)]);
        rejected("TCFILE 11 E4\nRECALL\n", Level::E4, 2, Reason::BadArgument);
        rejected("TCFILE 11 E4\nRECALL x\n", Level::E4, 2, Reason::BadArgument);
        rejected("TCFILE 11 E4\nRECALL 70000\n", Level::E4, 2, Reason::BadArgument);
        rejected("TCFILE 11 E4\nRECALL Mission Done extra\n", Level::E4, 2, Reason::BadArgument);
        rejected("TCFILE 11 E1\nRECALL 7\n", Level::E1, 2, Reason::NotAllowed);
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
        let full = decode(&sealed(&content), Level::E1, &after(10), &mut staging).unwrap();
        assert_eq!(full.commands.len(), MAX_TELECOMMANDS);
        content.push_str("CLSTP\n");
        let line = MAX_TELECOMMANDS as u32 + 2;
        rejected(&content, Level::E1, line, Reason::TooManyCommands);
        assert_eq!(Reason::TooManyCommands.limit(), Some(Limit::Telecommands));
        let shown = format!("{}", Rejection { line, reason: Reason::TooManyCommands, sequence: Some(11) });
        assert_eq!(shown, format!("line {line}: too many telecommands (capacity exceeded: MAX_TELECOMMANDS = 32)"));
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
                    let _ = decode(s, level, &open(), &mut staging);
                    let content = s.split("CRC32").next().unwrap();
                    let _ = decode(&sealed(content), level, &open(), &mut staging);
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
            let _ = decode(&sealed(&s), Level::E3, &open(), &mut staging);
        }
    }
}
