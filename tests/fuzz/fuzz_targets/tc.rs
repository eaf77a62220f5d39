//! Telecommand files from outside (the uplink), decoded at every autonomy level. A rejected file leaves
//! the staging area empty (nothing of it staged, nor of the file staged before); an accepted one fills
//! it with what `decode` returned, and those
//! telecommands encoded again decode to the same.
//!
//! The keyring holds [`KEY`] (id 1) and takes CRC files too, so that both trailers are reached.
//!
//! Input: one control byte, then the file. Control bits 0-1: the controller's level (E1 .. E4); bit 2:
//! reseal (drop a last `CRC32` or `HMAC-SHA256` line and append the right trailer: the MAC under key 1
//! when the file names `KEY`, else the CRC, so that mutations get past the integrity check); bit 3: a
//! file was accepted before from each signer, with the sequence number in bits 4-7.
#![no_main]

use gotcha_core::agent::commanding::Mailbox;
use gotcha_core::limits::{Limit, MAX_TC_FILE};
use gotcha_core::tc::auth::MacTrailer;
use gotcha_core::tc::{Key, Keyring, Kind, Level, Signer, Staging, decode, encode, trailer};
use libfuzzer_sys::fuzz_target;

/// A file accepted before the fuzzed one: the staging area is full when a file is rejected.
const BEFORE: &str = include_str!("../../../domains/rover/tc/e1-drive.tc");
const KEY: Key = Key::new(1, [0x5A; 32]);

fuzz_target!(|data: &[u8]| {
    let Some((&control, file)) = data.split_first() else { return };
    let level = [Level::E1, Level::E2, Level::E3, Level::E4][usize::from(control & 3)];
    let last_accepted = (control & 8 != 0).then_some(u32::from(control >> 4));
    let mut keys = Keyring::unauthenticated();
    keys.provision(KEY).unwrap();
    if let Some(last) = last_accepted {
        keys.accepted(Signer::Unauthenticated, last).unwrap();
        keys.accepted(Signer::Key(KEY.id), last).unwrap();
    }

    // The mailbox takes any bytes, one file per tick.
    let mut mailbox = Mailbox::new();
    assert_eq!(mailbox.submit(file), Ok(()));
    assert_eq!(mailbox.submit(file), Err(Limit::TcFile));

    let Ok(text) = std::str::from_utf8(file) else { return };
    let text = if control & 4 != 0 { reseal(text) } else { text.to_string() };

    let mut staging = Staging::new();
    decode(BEFORE, Level::E1, &Keyring::unauthenticated(), &mut staging).unwrap();
    let accepted = match decode(&text, level, &keys, &mut staging) {
        Ok(accepted) => (accepted.signer, accepted.sequence, accepted.kind, accepted.commands.to_vec()),
        Err(_) => {
            assert_eq!(staging, Staging::new(), "a rejected file left telecommands staged");
            return;
        }
    };
    let (signer, sequence, kind, commands) = accepted;
    assert!(last_accepted.is_none_or(|last| sequence > last), "sequence {sequence} after {last_accepted:?}");
    assert_eq!((staging.sequence(), staging.kind(), staging.commands()), (Some(sequence), Some(kind), &commands[..]));
    if let Kind::Commands(of) = kind {
        assert_eq!(of, level, "a command file accepted at another level");
    }

    let mut again = heapless::String::<{ 4 * MAX_TC_FILE }>::new();
    let key = (signer == Signer::Key(KEY.id)).then_some(&KEY);
    if encode(sequence, kind, key, &commands, &mut again).is_ok() {
        let mut staging = Staging::new();
        let decoded = decode(&again, level, &keys, &mut staging)
            .unwrap_or_else(|r| panic!("the encoded file is rejected: {r}\n{again}"));
        let got = (decoded.signer, decoded.sequence, decoded.kind, decoded.commands);
        assert_eq!(got, (signer, sequence, kind, &commands[..]), "{again}");
    }
});

/// `text` without a last trailer line, with the trailer of what is left: the MAC under [`KEY`] when it
/// names a `KEY`, else the CRC.
fn reseal(text: &str) -> String {
    let body = text.trim_end_matches(['\r', '\n']);
    let is_trailer = |line: &str| line.starts_with("CRC32") || line.starts_with("HMAC-SHA256");
    let body = match body.rfind('\n') {
        Some(end) if is_trailer(&body[end + 1..]) => &body[..=end],
        None if is_trailer(body) => "",
        _ => text,
    };
    let mut sealed = body.to_string();
    if !sealed.is_empty() && !sealed.ends_with('\n') {
        sealed.push('\n');
    }
    if sealed.contains("KEY") {
        let trailer = MacTrailer(KEY.mac(sealed.as_bytes()));
        sealed.push_str(&format!("{trailer}\n"));
    } else {
        let trailer = trailer(sealed.as_bytes());
        sealed.push_str(&format!("{trailer}\n"));
    }
    sealed
}
