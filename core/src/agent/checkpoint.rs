//! Processor-reset recovery: what must survive a reset, kept in non-volatile memory the platform provides
//! ([`Nvm`]), and restored on start.
//!
//! # What is kept
//! After every tick when anything was logged since the last checkpoint (a quiet tick changes nothing that
//! is kept; the first tick after the start always writes one), the agent writes a checkpoint: its clock (the next tick) and the last goal id given, then each reactor's part, in the
//! agent's order ([`Reactor::save`](super::Reactor::save)):
//! - the Planning Reactor: its goal book (each goal's id, atom, priority, deadline and whether no plan
//!   reached it), whether it is suspended below E4, and its world, the state it believes holds, with the
//!   start effects of the steps still running undone (a step a reset interrupts has not happened; the
//!   resources it spent stay spent, and the first observations after the restart say where things are);
//! - the Commanding reactor: the autonomy level, the last accepted telecommand sequence number of each
//!   signer (each key, and the CRC-sealed files where they are taken: `crate::tc::auth`), and the
//!   accepted E2 time-tagged commands and armed E3 procedures not yet run. The rest of an E1 sequence, and
//!   of an E3 procedure that had begun, is not kept: the reset interrupted the command under way, and ground,
//!   seeing the reset in telemetry, decides what follows.
//!
//! A file counts as accepted once the checkpoint of the tick that accepted it is written, before any of its
//! commands reaches a device (they run from the next tick on). A reset before then loses the file whole
//! and changes nothing; ground, which saw no `TcAccepted`, sends it again. The sequence number therefore
//! never goes back: every sequence number a command ran under is in the checkpoint.
//!
//! # Layout
//! The memory holds two slots. A slot is a 24-byte header, then the payload:
//!
//! | offset | bytes | field |
//! |---:|---:|---|
//! | 0 | 4 | magic `GCKP` |
//! | 4 | 2 | [`VERSION`] of this layout (little-endian, as every field) |
//! | 6 | 2 | 0 |
//! | 8 | 4 | generation: one more than the previous checkpoint's |
//! | 12 | 4 | fingerprint of the controller's texts (domain, mapping, model, initial state) |
//! | 16 | 4 | payload length |
//! | 20 | 4 | CRC-32 ([`crate::tc::crc32`]) of the payload, then of header bytes 0 to 19 |
//! | 24 | length | the payload: [`postcard`] (varints, length-prefixed names and lists) |
//!
//! # Writing and restoring
//! A checkpoint goes into the slot that does not hold the newest one: the payload first, then the header.
//! A reset during the write leaves that slot without a valid header (an old one whose CRC no longer
//! matches, or a torn one), and the other slot, untouched, still holds the previous checkpoint: a restart
//! never restores a half-written state, only the newest complete one.
//!
//! On start ([`Agent::recover`](super::Agent::recover)) both slots are checked (magic, version,
//! fingerprint, length, CRC) and the valid one with the higher generation is decoded twice: once without
//! changing anything, then for real, so that even a payload that does not decode changes nothing. The
//! agent then resumes at the later of the platform's clock and the checkpoint's, and logs `Restored`; or
//! it cold-starts from its initial state and logs `ColdStart` with the reason. Either way the Planning
//! Reactor plans again from what the executives then report.

use crate::port::{Nvm, NvmError};
use crate::tc::Crc32;
use postcard::ser_flavors::Flavor;
use serde::{Deserialize, Serialize};

/// The layout version: a checkpoint of another version is not restored. 2: sequence numbers per key;
/// 3: a book goal says whether it is planned and whether a plan left it out.
pub const VERSION: u16 = 3;
/// Bytes of a slot's header.
pub const HEADER: usize = 24;
const MAGIC: [u8; 4] = *b"GCKP";

/// Why the controller started without a checkpoint.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[repr(u8)]
pub enum Cold {
    /// No slot holds a checkpoint: the first start, or no memory was given.
    Empty = 0,
    /// A slot holds a checkpoint whose CRC or length is wrong, and the other none that is valid.
    Corrupt = 1,
    /// The newest checkpoint was written by a controller with other texts (domain, mapping, model,
    /// initial state): its world's objects and atoms would mean something else.
    OtherTexts = 2,
    /// The checkpoint has another layout version.
    OtherVersion = 3,
    /// A valid checkpoint whose payload did not decode (this version's bug, or a capacity that shrank).
    Undecodable = 4,
}

impl Cold {
    /// Its stable telemetry name.
    pub const fn name(self) -> &'static str {
        match self {
            Cold::Empty => "Empty",
            Cold::Corrupt => "Corrupt",
            Cold::OtherTexts => "OtherTexts",
            Cold::OtherVersion => "OtherVersion",
            Cold::Undecodable => "Undecodable",
        }
    }
}

/// Why a checkpoint could not be written (the previous one stays the newest).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[repr(u8)]
pub enum SaveError {
    /// The memory refused a write.
    Nvm = 0,
    /// The checkpoint is larger than a slot: the platform's slots must hold
    /// [`MAX_CHECKPOINT`](crate::limits::MAX_CHECKPOINT) bytes.
    TooLarge = 1,
    /// A reactor's state could not be encoded (a world that its own undo does not fit).
    Encode = 2,
}

impl SaveError {
    /// Its stable telemetry name.
    pub const fn name(self) -> &'static str {
        match self {
            SaveError::Nvm => "Nvm",
            SaveError::TooLarge => "TooLarge",
            SaveError::Encode => "Encode",
        }
    }
}

/// A slot's header.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
struct Header {
    generation: u32,
    fingerprint: u32,
    length: u32,
}

impl Header {
    /// Bytes 0 to 19 (everything the CRC covers after the payload).
    fn bytes(&self) -> [u8; HEADER - 4] {
        let mut b = [0; HEADER - 4];
        let fields: [&[u8]; 6] = [
            &MAGIC,
            &VERSION.to_le_bytes(),
            &[0, 0],
            &self.generation.to_le_bytes(),
            &self.fingerprint.to_le_bytes(),
            &self.length.to_le_bytes(),
        ];
        let mut at = 0;
        for f in fields {
            if let Some(dst) = b.get_mut(at..at + f.len()) {
                dst.copy_from_slice(f);
            }
            at += f.len();
        }
        b
    }
}

fn word(bytes: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes(bytes.get(at..at + 4)?.try_into().ok()?))
}

/// The checkpoint in `slot`, if it is valid for `fingerprint`: its header and payload.
fn check(slot: &[u8], fingerprint: u32) -> Result<(Header, &[u8]), Cold> {
    if slot.get(..4) != Some(&MAGIC[..]) {
        return Err(Cold::Empty);
    }
    if slot.get(4..6) != Some(&VERSION.to_le_bytes()[..]) {
        return Err(Cold::OtherVersion);
    }
    let field = |at| word(slot, at).ok_or(Cold::Corrupt);
    let header = Header { generation: field(8)?, fingerprint: field(12)?, length: field(16)? };
    let length = usize::try_from(header.length).map_err(|_| Cold::Corrupt)?;
    let payload = slot.get(HEADER..HEADER.saturating_add(length)).ok_or(Cold::Corrupt)?;
    let covered = slot.get(..HEADER - 4).ok_or(Cold::Corrupt)?;
    if Crc32::new().update(payload).update(covered).value() != field(20)? {
        return Err(Cold::Corrupt);
    }
    if header.fingerprint != fingerprint {
        return Err(Cold::OtherTexts);
    }
    Ok((header, payload))
}

/// Whether generation `a` is newer than `b` (serial number arithmetic: it wraps).
fn newer(a: u32, b: u32) -> bool {
    (a.wrapping_sub(b) as i32) > 0
}

/// The newest valid checkpoint: its slot, header and payload, or why there is none (the more telling
/// reason of the two slots').
pub(super) fn newest(nvm: &dyn Nvm, fingerprint: u32) -> Result<(usize, u32, &[u8]), Cold> {
    let (a, b) = (check(nvm.slot(0), fingerprint), check(nvm.slot(1), fingerprint));
    match (a, b) {
        (Ok((ha, pa)), Ok((hb, _))) if !newer(hb.generation, ha.generation) => Ok((0, ha.generation, pa)),
        (_, Ok((hb, pb))) => Ok((1, hb.generation, pb)),
        (Ok((ha, pa)), Err(_)) => Ok((0, ha.generation, pa)),
        (Err(ea), Err(eb)) => Err(if (ea as u8) >= (eb as u8) { ea } else { eb }),
    }
}

/// Writes a checkpoint into slot `slot` with `generation`: the payload `payload` encodes, then the
/// header. (How the agent writes; public for the tools that make checkpoints, such as the fuzz target's.)
///
/// # Errors
/// [`SaveError`]: the payload could not be encoded or does not fit, or the memory failed.
pub fn write(
    nvm: &mut dyn Nvm,
    slot: usize,
    generation: u32,
    fingerprint: u32,
    payload: impl FnOnce(&mut Writer<'_>) -> Result<(), SaveError>,
) -> Result<(), SaveError> {
    let capacity = nvm.slot(slot).len().saturating_sub(HEADER);
    let mut out = Writer {
        ser: postcard::Serializer {
            output: Sink { nvm, slot, capacity, length: 0, crc: Crc32::new(), buf: [0; 64], fill: 0, error: None },
        },
    };
    let encoded = payload(&mut out);
    let sink = &mut out.ser.output;
    let flushed = sink.flush();
    encoded?;
    flushed?;
    let header =
        Header { generation, fingerprint, length: u32::try_from(sink.length).map_err(|_| SaveError::TooLarge)? };
    let crc = sink.crc.update(&header.bytes()).value();
    let mut bytes = [0; HEADER];
    bytes.get_mut(..HEADER - 4).unwrap_or_default().copy_from_slice(&header.bytes());
    bytes.get_mut(HEADER - 4..).unwrap_or_default().copy_from_slice(&crc.to_le_bytes());
    sink.nvm.write(slot, 0, &bytes).map_err(|_| SaveError::Nvm)
}

/// The checkpoint being written: reactors [`put`](Writer::put) their state into it.
pub struct Writer<'a> {
    ser: postcard::Serializer<Sink<'a>>,
}

impl Writer<'_> {
    /// Appends `value`'s encoding.
    ///
    /// # Errors
    /// The slot is full, or the memory refused a write.
    pub fn put<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), SaveError> {
        let result = value.serialize(&mut self.ser);
        match (result, self.ser.output.error) {
            (_, Some(e)) => Err(e),
            (Err(_), None) => Err(SaveError::Encode),
            (Ok(()), None) => Ok(()),
        }
    }
}

/// Streams the payload into the slot through a small buffer, computing its CRC.
struct Sink<'a> {
    nvm: &'a mut dyn Nvm,
    slot: usize,
    capacity: usize,
    /// Payload bytes written to the memory.
    length: usize,
    crc: Crc32,
    buf: [u8; 64],
    fill: usize,
    error: Option<SaveError>,
}

impl Sink<'_> {
    fn flush(&mut self) -> Result<(), SaveError> {
        if let Some(e) = self.error {
            return Err(e);
        }
        let chunk = self.buf.get(..self.fill).unwrap_or_default();
        let end = self.length.saturating_add(chunk.len());
        let result = if end > self.capacity {
            Err(SaveError::TooLarge)
        } else {
            self.nvm.write(self.slot, HEADER + self.length, chunk).map_err(|_: NvmError| SaveError::Nvm)
        };
        self.crc = self.crc.update(chunk);
        self.length = end;
        self.fill = 0;
        self.error = result.err();
        result
    }
}

impl Flavor for Sink<'_> {
    type Output = ();

    fn try_push(&mut self, data: u8) -> postcard::Result<()> {
        if self.fill == self.buf.len() && self.flush().is_err() {
            return Err(postcard::Error::SerializeBufferFull);
        }
        *self.buf.get_mut(self.fill).ok_or(postcard::Error::SerializeBufferFull)? = data;
        self.fill += 1;
        Ok(())
    }

    fn finalize(self) -> postcard::Result<()> {
        Ok(())
    }
}

/// The checkpoint being restored: reactors [`take`](Reader::take) their state from it, in the order they
/// put it, and change themselves only when [`commit`](Reader::commit) says so (the first pass only checks
/// that everything decodes).
pub struct Reader<'de> {
    de: postcard::Deserializer<'de, postcard::de_flavors::Slice<'de>>,
    commit: bool,
}

impl<'de> Reader<'de> {
    pub(super) fn new(payload: &'de [u8], commit: bool) -> Self {
        Reader { de: postcard::Deserializer::from_bytes(payload), commit }
    }

    /// The next value.
    ///
    /// # Errors
    /// [`Cold::Undecodable`].
    pub fn take<T: Deserialize<'de>>(&mut self) -> Result<T, Cold> {
        T::deserialize(&mut self.de).map_err(|_| Cold::Undecodable)
    }

    /// Whether this pass restores (else it only decodes).
    pub fn commit(&self) -> bool {
        self.commit
    }

    /// Whether every byte was taken (a payload with bytes left over is not this layout).
    pub(super) fn finished(self) -> bool {
        self.de.finalize().is_ok_and(|rest| rest.is_empty())
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::agent::commanding::Mailbox;
    use crate::agent::controller::tests::{TEXTS, zeroed};
    use crate::agent::controller::{self, Parsed, Reactors};
    use crate::agent::planning::{Config, PlanningMemory};
    use crate::agent::{Agent, Event, Feedback, GoalId, TimelineId};
    use crate::limits::MAX_CHECKPOINT;
    use crate::port::NvmMemory;
    use crate::sim::{DEVICES, Map, PathPlanner, Sim, SimDevice};
    use crate::tc::{Keyring, Level, Reason};
    use crate::time::Duration;
    use core::cell::RefCell;
    use std::boxed::Box;
    use std::vec;
    use std::vec::Vec as StdVec;

    const E4: &str = include_str!("../../../domains/rover/tc/e4-goals.tc");

    /// What a run of the controller left: its log, the book and world of the Planning Reactor.
    struct Run {
        events: StdVec<Event>,
        book: super::super::planning::GoalBook,
        world: crate::agent::world::World,
        restored: bool,
    }

    /// Boots the whole rover controller over `sim` with `nvm` as its non-volatile memory at tick `now`,
    /// uplinks `file` at its first tick, and runs `ticks` ticks.
    fn boot(sim: &RefCell<Sim>, nvm: &mut [u8], now: u32, file: Option<&str>, ticks: u32) -> Run {
        boot_with(Keyring::unauthenticated(), sim, nvm, now, file, ticks)
    }

    /// [`boot`], the Commanding reactor taking the files `keys` authenticate.
    fn boot_with(keys: Keyring, sim: &RefCell<Sim>, nvm: &mut [u8], now: u32, file: Option<&str>, ticks: u32) -> Run {
        let (mut parsed, mut mem) = (zeroed::<Parsed<'static>>(), zeroed::<PlanningMemory>());
        let mut paths = PathPlanner { sim };
        let mut planning = controller::planning(&TEXTS, &mut parsed, &mut paths, &mut mem, Config::default()).unwrap();
        let mut devices: StdVec<SimDevice> = (0..DEVICES.len()).map(|device| SimDevice { sim, device }).collect();
        let mailbox = RefCell::new(Mailbox::new());
        let mut reactors = Reactors::new(&mailbox, Level::E4, keys);
        for (d, name) in devices.iter_mut().zip(DEVICES) {
            reactors.executive(name, d).unwrap();
        }
        let mut agent = Box::new(Agent::new(Duration(1_000_000)));
        agent.start_at(now);
        reactors.attach(&mut planning.reactor, &mut agent).unwrap();
        let mut nvm = NvmMemory::new(nvm);
        let restored = agent.recover(&mut nvm, 7);
        if let Some(f) = file {
            mailbox.borrow_mut().submit(f.as_bytes()).unwrap();
        }
        let mut events = StdVec::new();
        for _ in 0..ticks {
            agent.tick(16);
            while let Some(e) = agent.log.pop() {
                events.push(e.event);
            }
        }
        while let Some(e) = agent.log.pop() {
            events.push(e.event);
        }
        drop(agent);
        Run { events, book: planning.reactor.mem.book.clone(), world: planning.reactor.mem.world.clone(), restored }
    }

    fn value(text: &str) -> crate::value::Value {
        crate::value::Value::parse(text).unwrap()
    }

    fn rover() -> RefCell<Sim> {
        RefCell::new(Sim::new(Map::open(7, 7).unwrap(), 100))
    }

    #[test]
    fn a_reset_keeps_the_goals_the_world_and_the_last_sequence_number() {
        let (sim, mut nvm) = (rover(), vec![0u8; 2 * MAX_CHECKPOINT]);
        let first = boot(&sim, &mut nvm, 0, Some(E4), 10);
        assert!(!first.restored);
        assert!(first.events.contains(&Event::ColdStart { reason: Cold::Empty }));
        assert_eq!(first.book.len(), 2, "{:?}", first.events);
        // The first drive runs (to w5-2, 70 s): the reset stops it.
        sim.borrow_mut().reset(crate::time::Time(10_000_000));
        let second = boot(&sim, &mut nvm, 15, None, 0);
        assert!(second.restored);
        assert!(second.events.iter().any(|e| matches!(e, Event::Restored { saved, .. } if *saved < 10)));
        assert_eq!(second.book, first.book);
        // The world of before the drive: the rover at w0-0 and stopped again (its start effects undone),
        // the battery as spent.
        let (before, after) = (&first.world, &second.world);
        assert_eq!(after.objects, before.objects);
        assert_eq!(after.values, before.values);
        assert!(before.facts.iter().all(|f| after.facts.contains(f)));
        assert_eq!(after.facts.len(), before.facts.len() + 2, "robot_at r1 w0-0 and robot_stopped r1");
        // The same file again after the reset: a replay, rejected.
        let third = boot(&sim, &mut nvm, 16, Some(E4), 1);
        let replayed = third.events.iter().any(|e| matches!(e, Event::TcRejected(r) if r.reason == Reason::Replayed));
        assert!(replayed, "{:?}", third.events);
    }

    #[test]
    fn an_authenticated_file_replayed_after_a_reset_is_rejected() {
        let key = crate::tc::Key::new(1, [0x5A; 32]);
        let flight = || {
            let mut keys = Keyring::new();
            keys.provision(key).unwrap();
            keys
        };
        let mut file = heapless::String::<{ crate::limits::MAX_TC_FILE }>::new();
        file.push_str("TCFILE 4 E4 KEY 1\nGOAL Mission Communicating(f1, w4-5, h35-45) PRIORITY 10\n").unwrap();
        crate::tc::authenticate(&mut file, &key).unwrap();
        let (sim, mut nvm) = (rover(), vec![0u8; 2 * MAX_CHECKPOINT]);
        let first = boot_with(flight(), &sim, &mut nvm, 0, Some(&file), 5);
        assert!(first.events.iter().any(|e| matches!(e, Event::TcAccepted { sequence: 4, .. })), "{:?}", first.events);
        sim.borrow_mut().reset(crate::time::Time(5_000_000));
        let second = boot_with(flight(), &sim, &mut nvm, 6, Some(&file), 1);
        assert!(second.restored);
        let replayed = second.events.iter().any(|e| matches!(e, Event::TcRejected(r) if r.reason == Reason::Replayed));
        assert!(replayed, "{:?}", second.events);
        assert_eq!(second.book, first.book, "the replay posted nothing");
    }

    #[test]
    fn a_mission_reset_in_the_middle_of_a_drive_still_achieves_its_goals() {
        let (sim, mut nvm) = (rover(), vec![0u8; 2 * MAX_CHECKPOINT]);
        boot(&sim, &mut nvm, 0, Some(E4), 30);
        sim.borrow_mut().reset(crate::time::Time(30_000_000));
        let after = boot(&sim, &mut nvm, 35, None, 300);
        assert!(after.restored);
        // The drive stopped part of the way, and the new plan went on from there.
        assert!(after.events.contains(&Event::Observed { timeline: TimelineId(2), value: value("At(w2-0)") }));
        for goal in [GoalId(1), GoalId(2)] {
            assert!(after.events.contains(&Event::GoalFeedback { goal, feedback: Feedback::Achieved }), "{goal:?}");
        }
        assert!(after.book.is_empty());
    }

    /// Writes checkpoint `generation` whose payload is `payload`'s bytes.
    fn put(nvm: &mut dyn Nvm, slot: usize, generation: u32, payload: &[u8]) -> Result<(), SaveError> {
        write(nvm, slot, generation, 7, |out| payload.iter().try_for_each(|b| out.put(b)))
    }

    /// The generation and payload bytes of the newest checkpoint.
    fn newest_of(nvm: &dyn Nvm) -> Result<(u32, StdVec<u8>), Cold> {
        let (_, generation, payload) = newest(nvm, 7)?;
        let mut input = Reader::new(payload, false);
        let bytes = core::iter::from_fn(|| input.take::<u8>().ok()).collect();
        Ok((generation, bytes))
    }

    /// Memory that a reset cuts after `budget` more bytes: what was written before stays, the rest of
    /// the write is lost.
    struct Cut<'a> {
        nvm: NvmMemory<'a>,
        budget: usize,
    }

    impl Nvm for Cut<'_> {
        fn slot(&self, slot: usize) -> &[u8] {
            self.nvm.slot(slot)
        }
        fn write(&mut self, slot: usize, offset: usize, bytes: &[u8]) -> Result<(), NvmError> {
            let n = bytes.len().min(self.budget);
            self.budget -= n;
            self.nvm.write(slot, offset, bytes.get(..n).unwrap())?;
            if n < bytes.len() { Err(NvmError::Fault) } else { Ok(()) }
        }
    }

    #[test]
    fn a_reset_at_any_byte_of_a_write_restores_the_previous_checkpoint_or_the_new_one() {
        let (old, new) = ([1u8; 100], [2u8; 150]);
        let mut bytes = vec![0xFFu8; 2 * 512];
        put(&mut NvmMemory::new(&mut bytes), 0, 1, &old).unwrap();
        let mut total = 0;
        for budget in 0.. {
            let mut copy = bytes.clone();
            let mut cut = Cut { nvm: NvmMemory::new(&mut copy), budget };
            let done = put(&mut cut, 1, 2, &new).is_ok();
            let (generation, payload) = newest_of(&cut).unwrap();
            if done {
                total = budget;
                assert_eq!((generation, payload), (2, new.to_vec()));
                break;
            }
            assert_eq!((generation, payload), (1, old.to_vec()), "cut after {budget} bytes");
        }
        assert_eq!(total, HEADER + new.len());
    }

    #[test]
    fn a_flipped_bit_anywhere_falls_back_to_the_other_slot() {
        let mut bytes = vec![0u8; 2 * 256];
        let mut nvm = NvmMemory::new(&mut bytes);
        put(&mut nvm, 0, 8, b"older").unwrap();
        put(&mut nvm, 1, 9, b"newer").unwrap();
        assert_eq!(newest_of(&nvm).unwrap(), (9, b"newer".to_vec()));
        for byte in 256..256 + HEADER + 5 {
            for bit in 0..8 {
                let mut flipped = bytes.clone();
                *flipped.get_mut(byte).unwrap() ^= 1 << bit;
                let nvm = NvmMemory::new(&mut flipped);
                assert_eq!(newest_of(&nvm).unwrap(), (8, b"older".to_vec()), "byte {byte} bit {bit}");
            }
        }
        // Both slots broken: nothing is restored, and the reason says so.
        *bytes.get_mut(20).unwrap() ^= 1;
        *bytes.get_mut(256 + 20).unwrap() ^= 1;
        assert_eq!(newest_of(&NvmMemory::new(&mut bytes)), Err(Cold::Corrupt));
    }

    #[test]
    fn generations_wrap_and_the_reasons_for_a_cold_start_are_told_apart() {
        let mut bytes = vec![0u8; 2 * 256];
        assert_eq!(newest_of(&NvmMemory::new(&mut bytes)), Err(Cold::Empty));
        let mut nvm = NvmMemory::new(&mut bytes);
        put(&mut nvm, 0, u32::MAX, b"a").unwrap();
        put(&mut nvm, 1, 0, b"b").unwrap();
        assert_eq!(newest_of(&nvm).unwrap(), (0, b"b".to_vec()), "0 follows u32::MAX");
        assert_eq!(newest(&nvm, 8).err(), Some(Cold::OtherTexts));
        *bytes.get_mut(4).unwrap() = 9;
        *bytes.get_mut(256 + 4).unwrap() = 9;
        assert_eq!(newest_of(&NvmMemory::new(&mut bytes)), Err(Cold::OtherVersion));
    }

    #[test]
    fn a_slot_too_small_is_a_failed_checkpoint_that_names_the_slot_and_leaves_the_older() {
        let mut bytes = vec![0u8; 2 * 64];
        let mut nvm = NvmMemory::new(&mut bytes);
        put(&mut nvm, 0, 1, b"fits").unwrap();
        assert_eq!(put(&mut nvm, 1, 2, &[7; 60]), Err(SaveError::TooLarge));
        assert_eq!(newest_of(&nvm).unwrap(), (1, b"fits".to_vec()));
        // The agent logs it and runs on.
        let sim = rover();
        let run = boot(&sim, &mut [0u8; 2 * 64], 0, Some(E4), 30);
        let failed = Event::CheckpointFailed { reason: SaveError::TooLarge, slot: 64 };
        // Told once per change, not every tick: the quiet ticks of the first drive tell nothing.
        let told = run.events.iter().filter(|e| **e == failed).count();
        assert!((1..=5).contains(&told), "{:?}", run.events);
        assert_eq!(run.book.len(), 2);
    }

    #[test]
    fn the_largest_checkpoint_fits_max_checkpoint() {
        use crate::agent::commanding::{Item, Origin};
        use crate::agent::planning::BookGoal;
        use crate::agent::world::{Ground, Object, Sym, Timed, World};
        use crate::limits::{MAX_ARITY, MAX_BOOK_GOALS, MAX_NAME, MAX_PROGRAM, MAX_VALUE_ARGS};
        use crate::num::Fixed;
        use crate::tc::Command;
        use crate::time::Time;
        let long = "x".repeat(MAX_NAME);
        let name = crate::value::Name::new(&long).unwrap();
        let value = crate::value::Value::new(&long, &[long.as_str(); MAX_VALUE_ARGS]).unwrap();
        let ground = Ground::new(u8::MAX, &[Sym(u8::MAX); MAX_ARITY]).unwrap();
        let mut world = World::default();
        while world.objects.push(Object { name, ty: crate::pddl::ast::TypeId(u8::MAX) }).is_ok() {}
        while world.facts.push(ground).is_ok() {}
        while world.values.push((ground, Fixed::from_raw(i64::MIN))).is_ok() {}
        while world.timed.push(Timed { at: Time(i64::MIN), fact: ground, positive: true }).is_ok() {}
        let goal = BookGoal {
            id: GoalId(u16::MAX),
            fact: ground,
            priority: u8::MAX,
            deadline: Some(Time(i64::MIN)),
            failed: true,
            told_failed: true,
            planned: true,
            left_out: true,
        };
        let book: heapless::Vec<BookGoal, MAX_BOOK_GOALS> = core::iter::repeat_n(goal, MAX_BOOK_GOALS).collect();
        let origin = Origin { sequence: u32::MAX, index: u16::MAX };
        let item = Item::When(origin, name, value, Command::Move { x: i32::MIN, y: i32::MIN });
        let mut bytes = vec![0u8; 2 * MAX_CHECKPOINT];
        let mut nvm = NvmMemory::new(&mut bytes);
        write(&mut nvm, 0, 1, 7, |out| {
            out.put(&(u32::MAX, u16::MAX))?;
            out.put(&(true, &book, &world))?;
            let sequences = [(crate::tc::Signer::Key(u16::MAX), u32::MAX); crate::limits::MAX_KEYS + 1];
            out.put(&(Level::E4, &sequences[..]))?;
            out.put(&(MAX_PROGRAM as u8))?;
            (0..MAX_PROGRAM).try_for_each(|_| out.put(&item))
        })
        .unwrap();
        let (_, _, payload) = newest(&nvm, 7).unwrap();
        std::println!("largest checkpoint: {} bytes of {MAX_CHECKPOINT}", HEADER + payload.len());
        assert!(HEADER + payload.len() > MAX_CHECKPOINT * 3 / 4, "MAX_CHECKPOINT is not needlessly large");
    }
}
