//! The ground side of the link: sealing telecommand files, the uplink folder the rover takes files from,
//! and the downlink folder its telemetry goes to.
//!
//! A run's folder `DIR` (`gotcha run --uplink DIR`) holds:
//!
//! | path | what |
//! |---|---|
//! | `inbox/` | files to uplink; ground drops `*.tc` files here |
//! | `accepted/` | files the rover accepted, moved out of the inbox after the tick that logged the verdict |
//! | `rejected/` | files it rejected, each with `NAME.reason` beside it (line, reason, sequence number) |
//! | `downlink/telemetry.jsonl` | every log entry as one JSON line, as it happens, and after a tick that adopted a plan its tokens (schema: `gotcha_core::agent::telemetry`) |
//! | `downlink/tm.bin` | the same entries as CCSDS space packets with PUS-C headers, one per JSON line and in their order, concatenated (format: `gotcha_core::agent::pus`) |
//! | `downlink/plan-N.txt` | each adopted plan, in IPC format |
//! | `downlink/gantt.svg` | the timelines, planned against executed ([`crate::gantt`]) |
//!
//! **When a file is taken.** [`Inbox::poll`] lists `inbox/` each tick and takes a `*.tc` file once its
//! size is the same as at the previous poll: a file renamed into the inbox (write `NAME.part` or
//! `.NAME`, then rename to `NAME.tc`: atomic) is taken at the poll after it appears; one written in place
//! is taken once its size has held still for a poll, which is safe only if the writer never pauses
//! longer than a tick (at `--speed`). Dot-files, `*.part` and other names are never taken. One file per
//! tick, in name order; the next waits for the verdict on the one before.

use crate::mission::{PlanRecord, Station};
use gotcha_core::agent::log::Entry;
use gotcha_core::agent::pus::{MAX_PACKET, PacketWriter};
use gotcha_core::agent::telemetry::{PlanEntry, Record};
use gotcha_core::agent::{Event, Tick, telemetry};
use gotcha_core::limits::MAX_TC_FILE;
use gotcha_core::tc::auth::MacTrailer;
use gotcha_core::tc::{self, Key, Keyring, Level, Reason, Rejection, Signer, Staging, trailer};
use std::collections::BTreeMap;
use std::fs;
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};

/// `body` (header and telecommands) with its `CRC32` trailer, ready to uplink.
pub fn sealed(body: &str) -> String {
    let mut text = body.to_string();
    if !text.is_empty() && !text.ends_with('\n') {
        text.push('\n');
    }
    let trailer = trailer(text.as_bytes());
    text.push_str(&format!("{trailer}\n"));
    text
}

/// `file` without its last line if that is a trailer (`CRC32 ...`, `HMAC-SHA256 ...`).
pub fn without_trailer(file: &str) -> String {
    let mut lines: Vec<&str> = file.lines().collect();
    if lines.last().is_some_and(|l| l.starts_with("CRC32") || l.starts_with("HMAC-SHA256")) {
        lines.pop();
    }
    lines.iter().map(|l| format!("{l}\n")).collect()
}

/// `file` authenticated with `key`, ready to uplink: its header names the key (`TCFILE SEQUENCE KIND KEY
/// ID`, replacing a `KEY` it named), and its trailer is the `HMAC-SHA256` under the key (replacing a
/// `CRC32` or `HMAC-SHA256` trailer it had). A file without a `TCFILE` header is sealed as it is, and the
/// rover rejects it for its header.
pub fn authenticated(file: &str, key: &Key) -> String {
    let mut text = String::new();
    let mut header_seen = false;
    for line in without_trailer(file).lines() {
        let (code, comment) = line.split_once('#').map_or((line, None), |(c, rest)| (c, Some(rest)));
        let words: Vec<&str> = code.split_whitespace().collect();
        match words.as_slice() {
            ["TCFILE", sequence, kind, rest @ ..] if !header_seen && matches!(rest, [] | ["KEY", _]) => {
                text.push_str(&format!("TCFILE {sequence} {kind} KEY {}", key.id));
                if let Some(comment) = comment {
                    text.push_str(&format!("  #{comment}"));
                }
            }
            _ => text.push_str(line),
        }
        header_seen |= !words.is_empty();
        text.push('\n');
    }
    let trailer = MacTrailer(key.mac(text.as_bytes()));
    text.push_str(&format!("{trailer}\n"));
    text
}

/// What a rover with `ring` would make of `text` as its first file, at the level the file is written
/// for: the accepted file's sequence number, kind, signer and telecommand count.
///
/// # Errors
/// The [`Rejection`], as the rover's telemetry would report it.
pub fn verdict(text: &str, ring: &Keyring) -> Result<String, Rejection> {
    let mut staging = Box::new(Staging::new());
    let mut verdict = Err(Rejection { line: 0, reason: Reason::WrongLevel, sequence: None });
    for level in [Level::E1, Level::E2, Level::E3, Level::E4] {
        verdict = tc::decode(text, level, ring, &mut staging).map(|a| {
            let signer = match a.signer {
                Signer::Key(id) => format!("key {id}"),
                Signer::Unauthenticated => "no key (CRC only)".into(),
            };
            format!("file {} ({}) accepted, {signer}, {} telecommands", a.sequence, a.kind, a.commands.len())
        });
        if !matches!(verdict, Err(r) if r.reason == Reason::WrongLevel) {
            break;
        }
    }
    verdict
}

/// The uplink folder: `inbox/`, `accepted/`, `rejected/`.
pub struct Inbox {
    dir: PathBuf,
    /// Each candidate's size at the previous poll.
    sizes: BTreeMap<String, u64>,
    /// The file handed to the rover, waiting for its verdict.
    pending: Option<String>,
}

impl Inbox {
    /// Opens `dir`, creating its folders.
    ///
    /// # Errors
    /// A folder cannot be created.
    pub fn open(dir: &Path) -> io::Result<Inbox> {
        for sub in ["inbox", "accepted", "rejected"] {
            fs::create_dir_all(dir.join(sub))?;
        }
        Ok(Inbox { dir: dir.to_path_buf(), sizes: BTreeMap::new(), pending: None })
    }

    /// The next complete file's bytes, unless one is still waiting for its verdict. Every file goes to
    /// the rover, which rejects one it cannot read (not UTF-8, longer than `MAX_TC_FILE`: read no
    /// further than one byte past it) with a `TcRejected` event like any other.
    ///
    /// # Errors
    /// The inbox cannot be listed, or a file read.
    pub fn poll(&mut self) -> io::Result<Option<Vec<u8>>> {
        let mut sizes = BTreeMap::new();
        for entry in fs::read_dir(self.dir.join("inbox"))? {
            let entry = entry?;
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.starts_with('.') || !name.ends_with(".tc") || !entry.file_type()?.is_file() {
                continue;
            }
            sizes.insert(name, entry.metadata()?.len());
        }
        let complete: Vec<String> =
            sizes.iter().filter(|(name, size)| self.sizes.get(*name) == Some(size)).map(|(n, _)| n.clone()).collect();
        self.sizes = sizes;
        if self.pending.is_some() {
            return Ok(None);
        }
        let Some(name) = complete.into_iter().next() else { return Ok(None) };
        self.sizes.remove(&name);
        let mut bytes = Vec::new();
        fs::File::open(self.dir.join("inbox").join(&name))?.take(MAX_TC_FILE as u64 + 1).read_to_end(&mut bytes)?;
        self.pending = Some(name);
        Ok(Some(bytes))
    }

    /// After a tick: moves the pending file to `accepted/` or `rejected/` if the tick logged its verdict.
    ///
    /// # Errors
    /// The file cannot be moved.
    pub fn settle(&mut self, entries: &[Entry]) -> io::Result<()> {
        let Some(name) = self.pending.clone() else { return Ok(()) };
        for e in entries {
            match e.event {
                Event::TcAccepted { .. } => {
                    fs::rename(self.dir.join("inbox").join(&name), self.dir.join("accepted").join(&name))?;
                }
                Event::TcRejected(r) => {
                    let sequence = r.sequence.map_or(String::new(), |s| format!(", sequence {s}"));
                    self.reject(&name, &format!("{r} ({}{sequence})", r.reason.name()))?;
                }
                _ => continue,
            }
            self.pending = None;
            break;
        }
        Ok(())
    }

    fn reject(&self, name: &str, reason: &str) -> io::Result<()> {
        fs::rename(self.dir.join("inbox").join(name), self.dir.join("rejected").join(name))?;
        fs::write(self.dir.join("rejected").join(format!("{name}.reason")), format!("{reason}\n"))
    }
}

/// The downlink folder: telemetry as JSON lines and as space packets, the plans, the Gantt chart.
pub struct Downlink {
    pub dir: PathBuf,
    telemetry: io::BufWriter<fs::File>,
    packets: io::BufWriter<fs::File>,
    writer: PacketWriter,
}

impl Downlink {
    /// Creates `dir`, an empty `dir/telemetry.jsonl` and an empty `dir/tm.bin`.
    ///
    /// # Errors
    /// The folder or a file cannot be created.
    pub fn create(dir: &Path) -> io::Result<Downlink> {
        fs::create_dir_all(dir)?;
        let telemetry = io::BufWriter::new(fs::File::create(dir.join("telemetry.jsonl"))?);
        let packets = io::BufWriter::new(fs::File::create(dir.join("tm.bin"))?);
        Ok(Downlink { dir: dir.to_path_buf(), telemetry, packets, writer: PacketWriter::new(crate::mission::TICK) })
    }

    /// Appends a tick's entries (or an adopted plan's tokens), one JSON line each ([`telemetry::json`],
    /// whose module documents the schema) and one space packet each ([`PacketWriter::write`]).
    ///
    /// # Errors
    /// Writing fails.
    pub fn entries<R: Record>(&mut self, entries: &[R], timelines: &[String]) -> io::Result<()> {
        let mut packet = [0; MAX_PACKET];
        for e in entries {
            writeln!(self.telemetry, "{}", telemetry::json(e, timelines))?;
            let written =
                self.writer.write(e, timelines, &mut packet).map_err(|short| io::Error::other(format!("{short:?}")))?;
            self.packets.write_all(written)?;
        }
        self.telemetry.flush()?;
        self.packets.flush()
    }

    /// Writes a file of the folder (`plan-1.txt`, `gantt.svg`); its path.
    ///
    /// # Errors
    /// Writing fails.
    pub fn write(&self, name: &str, contents: &str) -> io::Result<PathBuf> {
        let path = self.dir.join(name);
        fs::write(&path, contents)?;
        Ok(path)
    }
}

/// A run's ground segment on folders: the inbox, if any, and the downlink. The run goes on after an I/O
/// error; the first one is kept in `error`.
pub struct Link {
    pub inbox: Option<Inbox>,
    pub downlink: Downlink,
    pub error: Option<String>,
}

impl Link {
    /// With `dir`: `dir/inbox/` ... and `dir/downlink/`; without, only the downlink, in `downlink`.
    ///
    /// # Errors
    /// `PATH: error` when a folder cannot be created.
    pub fn open(dir: Option<&Path>, downlink: &Path) -> Result<Link, String> {
        let at = |p: &Path, e: io::Error| format!("{}: {e}", p.display());
        let inbox = dir.map(|d| Inbox::open(d).map_err(|e| at(d, e))).transpose()?;
        let downlink = dir.map_or(downlink.to_path_buf(), |d| d.join("downlink"));
        let downlink = Downlink::create(&downlink).map_err(|e| at(&downlink, e))?;
        Ok(Link { inbox, downlink, error: None })
    }

    fn keep(&mut self, what: &str, result: io::Result<()>) {
        if let Err(e) = result
            && self.error.is_none()
        {
            self.error = Some(format!("{what}: {e}"));
        }
    }
}

impl Station for Link {
    fn uplink(&mut self, _tick: Tick) -> Option<Vec<u8>> {
        let polled = self.inbox.as_mut()?.poll();
        match polled {
            Ok(file) => file,
            Err(e) => {
                self.keep("inbox", Err(e));
                None
            }
        }
    }

    fn downlink(&mut self, _tick: Tick, entries: &[Entry], timelines: &[String]) {
        let written = self.downlink.entries(entries, timelines);
        self.keep("telemetry", written);
        if let Some(inbox) = &mut self.inbox {
            let settled = inbox.settle(entries);
            self.keep("inbox", settled);
        }
    }

    fn plan(&mut self, tick: Tick, number: usize, plan: &PlanRecord, timelines: &[String]) {
        let written = self.downlink.write(&format!("plan-{number}.txt"), &plan.text).map(|_| ());
        self.keep("plan", written);
        let tokens: Vec<PlanEntry> = plan.tokens.iter().map(|&token| PlanEntry { tick, token }).collect();
        let sent = self.downlink.entries(&tokens, timelines);
        self.keep("telemetry", sent);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const KEY: Key = Key::new(3, [7; 32]);

    #[test]
    fn authenticating_names_the_key_in_the_header_and_replaces_the_trailer() {
        let crc = sealed("# goals\nTCFILE 9 E4   # the header\nGOAL Mission Done PRIORITY 3\n");
        let signed = authenticated(&crc, &KEY);
        let lines: Vec<&str> = signed.lines().collect();
        assert_eq!(lines[..3], ["# goals", "TCFILE 9 E4 KEY 3  # the header", "GOAL Mission Done PRIORITY 3"]);
        assert!(lines[3].starts_with("HMAC-SHA256 ") && lines.len() == 4, "{signed}");
        // Sealing again, with another key, replaces both.
        let other = Key::new(4, [8; 32]);
        let again = authenticated(&signed, &other);
        assert_eq!(again.lines().nth(1), Some("TCFILE 9 E4 KEY 4  # the header"));
        let mut ring = Keyring::new();
        ring.provision(other).unwrap();
        assert_eq!(verdict(&again, &ring).unwrap(), "file 9 (E4) accepted, key 4, 1 telecommands");
        assert_eq!(verdict(&signed, &ring).unwrap_err().reason, Reason::UnknownKey);
        assert_eq!(verdict(&crc, &ring).unwrap_err().reason, Reason::Unauthenticated);
        assert_eq!(
            verdict(&crc, &Keyring::unauthenticated()).unwrap(),
            "file 9 (E4) accepted, no key (CRC only), 1 telecommands"
        );
        assert_eq!(without_trailer(&crc), "# goals\nTCFILE 9 E4   # the header\nGOAL Mission Done PRIORITY 3\n");
    }
}
