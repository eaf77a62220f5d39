//! Authenticated telecommand files: who may command the rover.
//!
//! A CRC detects noise, not a forger. A file sealed for flight names a key in its header
//! (`TCFILE SEQUENCE KIND KEY ID`) and ends with `HMAC-SHA256 xxxx..` (64 lower-case hexadecimal
//! digits): the
//! HMAC-SHA256 (RFC 2104, FIPS 180-4) under that key of every byte before the trailer line, as for the
//! CRC. The keys are provisioned when the controller is loaded ([`Keyring`]); the comparison of MACs is
//! constant-time. A [`Keyring::new`] requires a MAC on every file (the flight configuration);
//! [`Keyring::unauthenticated`] also takes `CRC32` files, for the laboratory and the ground tests.
//!
//! # Threat model
//!
//! The attacker can put bytes in the uplink path (a rogue or compromised ground station, a relay), read
//! every file ever sent and replay any of them, and cut or corrupt files; the attacker does not hold a
//! provisioned key. What each attempt meets (each has a test below, the replay after a reset in
//! `agent::checkpoint`):
//!
//! | attempt | rejected as |
//! |---|---|
//! | a forged file: a CRC32 trailer, or a made-up MAC | [`Reason::Unauthenticated`], [`Reason::BadMac`] |
//! | a bit flipped anywhere in a sealed file | [`Reason::BadMac`] (or the trailer unreadable) |
//! | a truncated file | [`Reason::MissingTrailer`] |
//! | a file sent again (replay) | [`Reason::Replayed`]: the sequence number is kept per key |
//! | a replay after a processor reset | [`Reason::Replayed`]: the sequence numbers are in the checkpoint |
//! | a file sealed with another secret under a provisioned key id | [`Reason::BadMac`] |
//! | a key id nobody provisioned | [`Reason::UnknownKey`] |
//! | a key id whose key was revoked | [`Reason::RevokedKey`] |
//!
//! Out of scope: an attacker holding a key (revoke it), denial of service by flooding the uplink (each
//! rejected file costs one decode and one telemetry event), and secrecy (files are not encrypted).
//! Sequence numbers are per key so that two ground stations with their own keys never reject each
//! other's files; a key whose sequence numbers are exhausted (`u32::MAX`) must be replaced.

use super::Reason;
use crate::limits::{Limit, MAX_KEYS};
use core::fmt;
use heapless::Vec;
use sha2::block_api::compress256;

/// Bytes of a key's secret: 256 bits, the hash's block strength.
pub const SECRET_BYTES: usize = 32;
/// Bytes of an HMAC-SHA256 tag.
pub const MAC_BYTES: usize = 32;

/// A provisioned key. `Debug` shows its id only: secrets do not go to logs.
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct Key {
    pub id: u16,
    pub secret: [u8; SECRET_BYTES],
    /// Kept so that its files get their own reason ([`Reason::RevokedKey`]), not accepted.
    pub revoked: bool,
}

impl fmt::Debug for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Key").field("id", &self.id).field("revoked", &self.revoked).finish_non_exhaustive()
    }
}

impl Key {
    pub const fn new(id: u16, secret: [u8; SECRET_BYTES]) -> Key {
        Key { id, secret, revoked: false }
    }

    /// The HMAC-SHA256 of `content` under this key.
    pub fn mac(&self, content: &[u8]) -> [u8; MAC_BYTES] {
        Pads::of(&self.secret).mac(content)
    }

    /// Whether `tag` is the MAC of `content`, compared in constant time.
    pub fn verify(&self, content: &[u8], tag: &[u8; MAC_BYTES]) -> bool {
        Pads::of(&self.secret).verify(content, tag)
    }
}

/// What is wrong with a key line.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum KeyLineError {
    /// Not `KEY ID SECRET [REVOKED]`.
    Syntax,
    /// The id is not a decimal `u16`.
    Id,
    /// The secret is not 64 hexadecimal digits.
    Secret,
}

impl Key {
    /// Reads a key file line, `KEY ID SECRET [REVOKED]` (blanks between words, `SECRET` 64 hexadecimal
    /// digits): the format of the ground's key files (`gotcha tc keygen`), also what an image or a test
    /// provisions its laboratory key from.
    ///
    /// # Errors
    /// [`KeyLineError`]: which word is wrong.
    pub fn parse(line: &str) -> Result<Key, KeyLineError> {
        let mut words = line.split_ascii_whitespace();
        let (Some("KEY"), Some(id), Some(secret)) = (words.next(), words.next(), words.next()) else {
            return Err(KeyLineError::Syntax);
        };
        let revoked = match (words.next(), words.next()) {
            (None, _) => false,
            (Some("REVOKED"), None) => true,
            _ => return Err(KeyLineError::Syntax),
        };
        let id = id.parse().map_err(|_| KeyLineError::Id)?;
        if secret.len() != 2 * SECRET_BYTES || !secret.bytes().all(|b| b.is_ascii_hexdigit()) {
            return Err(KeyLineError::Secret);
        }
        let mut key = Key { id, secret: [0; SECRET_BYTES], revoked };
        for (byte, pair) in key.secret.iter_mut().zip(secret.as_bytes().chunks_exact(2)) {
            let digits = core::str::from_utf8(pair).map_err(|_| KeyLineError::Secret)?;
            *byte = u8::from_str_radix(digits, 16).map_err(|_| KeyLineError::Secret)?;
        }
        Ok(key)
    }
}

/// SHA-256's initial state (FIPS 180-4, 5.3.3).
const SHA256_IV: [u32; 8] =
    [0x6a09_e667, 0xbb67_ae85, 0x3c6e_f372, 0xa54f_f53a, 0x510e_527f, 0x9b05_688c, 0x1f83_d9ab, 0x5be0_cd19];

/// A key's HMAC (RFC 2104) half-way: the SHA-256 states after its inner (`K ^ ipad`) and outer
/// (`K ^ opad`) key blocks. The keyring computes them when a key is provisioned, so that a file's MAC
/// costs the blocks of its content and one outer block: two compressions fewer per file. Key material:
/// `Debug` does not show it.
#[derive(Clone, Copy, PartialEq, Eq, Default)]
struct Pads {
    inner: [u32; 8],
    outer: [u32; 8],
}

impl fmt::Debug for Pads {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Pads(..)")
    }
}

impl Pads {
    fn of(secret: &[u8; SECRET_BYTES]) -> Pads {
        // A key shorter than the 64-byte block is padded with zeros (RFC 2104).
        let keyed = |pad: u8| {
            let mut block = [pad; 64];
            for (b, s) in block.iter_mut().zip(secret) {
                *b ^= s;
            }
            let mut state = SHA256_IV;
            compress256(&mut state, &[block]);
            state
        };
        Pads { inner: keyed(0x36), outer: keyed(0x5c) }
    }

    fn mac(&self, content: &[u8]) -> [u8; MAC_BYTES] {
        finish(self.outer, &finish(self.inner, content))
    }

    /// Whether `tag` is the MAC of `content`: every byte compared, whatever the first difference.
    fn verify(&self, content: &[u8], tag: &[u8; MAC_BYTES]) -> bool {
        let diff = self.mac(content).iter().zip(tag).fold(0u8, |d, (a, b)| d | (a ^ b));
        core::hint::black_box(diff) == 0
    }
}

/// The SHA-256 digest of a message whose first block left the hash in `state` and whose other bytes
/// are `rest`.
fn finish(mut state: [u32; 8], rest: &[u8]) -> [u8; 32] {
    let mut blocks = rest.chunks_exact(64);
    for block in &mut blocks {
        if let Ok(block) = <&[u8; 64]>::try_from(block) {
            compress256(&mut state, core::slice::from_ref(block));
        }
    }
    // The last bytes, 0x80, zeros, and the message's length in bits (the first block's included) at the
    // end of one block, or of two when they do not fit in one.
    let tail = blocks.remainder();
    let mut last = [[0u8; 64]; 2];
    let bytes = last.as_flattened_mut();
    for (b, t) in bytes.iter_mut().zip(tail.iter().chain(&[0x80])) {
        *b = *t;
    }
    let used = if tail.len() < 56 { 1 } else { 2 };
    let bits = (64 + rest.len() as u64) * 8;
    if let Some(length) = bytes.get_mut(64 * used - 8..64 * used) {
        length.copy_from_slice(&bits.to_be_bytes());
    }
    compress256(&mut state, last.get(..used).unwrap_or_default());
    let mut digest = [0u8; 32];
    for (out, word) in digest.chunks_exact_mut(4).zip(state) {
        out.copy_from_slice(&word.to_be_bytes());
    }
    digest
}

/// Whose files a file is: a key's, or nobody's (a `CRC32` file, where the keyring allows it).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug, serde::Serialize, serde::Deserialize)]
pub enum Signer {
    Unauthenticated,
    Key(u16),
}

/// The keys ground seals files with, and the last sequence number accepted under each: what decides
/// whether a file may command the rover ([`super::decode`]).
#[derive(Clone, PartialEq, Eq, Debug, Default)]
pub struct Keyring {
    /// Each key with its HMAC pads, hashed once here rather than for every file.
    keys: Vec<(Key, Pads), MAX_KEYS>,
    /// Whether `CRC32` files are taken too.
    unauthenticated: bool,
    /// The last accepted sequence number of each signer that has had a file accepted.
    last: Vec<(Signer, u32), { MAX_KEYS + 1 }>,
}

impl Keyring {
    /// No keys yet, and a MAC required on every file: until a key is provisioned, every file is
    /// rejected.
    pub const fn new() -> Keyring {
        Keyring { keys: Vec::new(), unauthenticated: false, last: Vec::new() }
    }

    /// Files sealed with a CRC only are taken too (their own sequence numbers), beside any key
    /// provisioned: for the laboratory and the ground tests, not for flight.
    pub const fn unauthenticated() -> Keyring {
        Keyring { keys: Vec::new(), unauthenticated: true, last: Vec::new() }
    }

    /// Adds `key`, or replaces the key of its id.
    ///
    /// # Errors
    /// [`Limit::Keys`] when [`MAX_KEYS`] keys are provisioned already: nothing changed.
    pub fn provision(&mut self, key: Key) -> Result<(), Limit> {
        let entry = (key, Pads::of(&key.secret));
        match self.keys.iter_mut().find(|(k, _)| k.id == key.id) {
            Some(k) => *k = entry,
            None => self.keys.push(entry).map_err(|_| Limit::Keys)?,
        }
        Ok(())
    }

    pub fn keys(&self) -> impl Iterator<Item = &Key> {
        self.keys.iter().map(|(k, _)| k)
    }

    pub fn takes_unauthenticated(&self) -> bool {
        self.unauthenticated
    }

    /// Who signed a file whose header names `key` and whose trailer is `seal`, or why it is refused.
    pub(super) fn signer(&self, key: Option<u16>, content: &[u8], seal: Seal) -> Result<Signer, Reason> {
        match (key, seal) {
            (None, Seal::Crc) if self.unauthenticated => Ok(Signer::Unauthenticated),
            (_, Seal::Crc) => Err(Reason::Unauthenticated),
            // A MAC names its key in the header.
            (None, Seal::Mac(_)) => Err(Reason::BadHeader),
            (Some(id), Seal::Mac(tag)) => {
                let (key, pads) = self.keys.iter().find(|(k, _)| k.id == id).ok_or(Reason::UnknownKey)?;
                if key.revoked {
                    return Err(Reason::RevokedKey);
                }
                if pads.verify(content, &tag) { Ok(Signer::Key(id)) } else { Err(Reason::BadMac) }
            }
        }
    }

    /// The last sequence number accepted from `signer`.
    pub fn last(&self, signer: Signer) -> Option<u32> {
        self.last.iter().find(|(s, _)| *s == signer).map(|&(_, n)| n)
    }

    /// Records that `signer`'s file `sequence` was accepted (`sequence` is newer: [`super::decode`]
    /// checked it).
    ///
    /// # Errors
    /// [`Limit::Keys`] if the signer is neither a provisioned key nor the CRC files (room is kept for
    /// each of those): nothing changed.
    pub fn accepted(&mut self, signer: Signer, sequence: u32) -> Result<(), Limit> {
        match self.last.iter_mut().find(|(s, _)| *s == signer) {
            Some((_, n)) => *n = sequence,
            None => self.last.push((signer, sequence)).map_err(|_| Limit::Keys)?,
        }
        Ok(())
    }

    /// The sequence numbers, for the checkpoint.
    pub fn sequences(&self) -> &[(Signer, u32)] {
        &self.last
    }

    /// Puts back the sequence numbers of a checkpoint, those of the signers this keyring knows (a key
    /// no longer provisioned takes no room).
    pub fn restore(&mut self, sequences: &[(Signer, u32)]) {
        let known = |s: &Signer| match s {
            Signer::Unauthenticated => self.unauthenticated,
            Signer::Key(id) => self.keys().any(|k| k.id == *id),
        };
        self.last = sequences.iter().filter(|(s, _)| known(s)).copied().take(MAX_KEYS + 1).collect();
    }
}

/// A file's trailer: how it is sealed.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(super) enum Seal {
    /// `CRC32 XXXXXXXX`, checked already.
    Crc,
    /// `HMAC-SHA256 ...`: the tag, to check against the key the header names.
    Mac([u8; MAC_BYTES]),
}

/// The trailer line of a file sealed with `key`: `HMAC-SHA256` and the MAC of `content` in hexadecimal.
pub struct MacTrailer(pub [u8; MAC_BYTES]);

impl fmt::Display for MacTrailer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("HMAC-SHA256 ")?;
        self.0.iter().try_for_each(|b| write!(f, "{b:02x}"))
    }
}

/// 64 lower-case hexadecimal digits: one spelling per MAC, so that no flipped bit goes unseen.
pub(super) fn hex_tag(word: &str) -> Option<[u8; MAC_BYTES]> {
    if word.len() != 2 * MAC_BYTES || !word.bytes().all(|b| matches!(b, b'0'..=b'9' | b'a'..=b'f')) {
        return None;
    }
    // The digits are checked above: each is its value's ASCII code.
    let nibble = |b: u8| if b.is_ascii_digit() { b - b'0' } else { b - b'a' + 10 };
    let mut tag = [0u8; MAC_BYTES];
    for (byte, pair) in tag.iter_mut().zip(word.as_bytes().chunks_exact(2)) {
        if let [high, low] = *pair {
            *byte = nibble(high) << 4 | nibble(low);
        }
    }
    Some(tag)
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    #[test]
    fn hmac_sha256_is_rfc_4231() {
        // RFC 4231 test case 2 has a 4-byte key; HMAC pads every key to the block, so a 32-byte key
        // made of "Jefe" and zeros gives the same MAC.
        let mut secret = [0u8; SECRET_BYTES];
        secret[..4].copy_from_slice(b"Jefe");
        let tag = Key::new(1, secret).mac(b"what do ya want for nothing?");
        let expected = hex_tag("5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843").unwrap();
        assert_eq!(tag, expected);
        assert!(Key::new(1, secret).verify(b"what do ya want for nothing?", &expected));
        assert!(!Key::new(1, secret).verify(b"what do ya want for nothing!", &expected));
    }

    #[test]
    fn hmac_sha256_is_the_reference_implementations_at_every_length_around_the_blocks() {
        use hmac::{KeyInit, Mac};
        let secret: [u8; SECRET_BYTES] = core::array::from_fn(|i| (i as u8).wrapping_mul(37) ^ 0xa5);
        let message: std::vec::Vec<u8> = (0..200u32).map(|i| (i * 7 + 3) as u8).collect();
        let mut ring = Keyring::new();
        ring.provision(Key::new(9, secret)).unwrap();
        for len in 0..=message.len() {
            let content = &message[..len];
            let mut reference = hmac::Hmac::<sha2::Sha256>::new_from_slice(&secret).unwrap();
            reference.update(content);
            let expected: [u8; MAC_BYTES] = reference.finalize().into_bytes().into();
            assert_eq!(Key::new(9, secret).mac(content), expected, "{len} bytes");
            assert_eq!(ring.signer(Some(9), content, Seal::Mac(expected)), Ok(Signer::Key(9)), "{len} bytes");
            let mut flipped = expected;
            flipped[len % MAC_BYTES] ^= 1;
            assert_eq!(ring.signer(Some(9), content, Seal::Mac(flipped)), Err(Reason::BadMac), "{len} bytes");
        }
    }

    #[test]
    fn key_lines_read_into_keys() {
        let hex = "0f1e2d3c4b5a69788796a5b4c3d2e1f00f1e2d3c4b5a69788796a5b4c3d2e1f0";
        let key = Key::parse(&std::format!("KEY 7 {hex}")).unwrap();
        assert_eq!((key.id, key.revoked, key.secret[0], key.secret[31]), (7, false, 0x0f, 0xf0));
        assert!(Key::parse(&std::format!(" KEY  7\t{} REVOKED", hex.to_uppercase())).unwrap().revoked);
        for (line, error) in [
            (std::format!("KEY x {hex}"), KeyLineError::Id),
            (std::format!("KEY 65536 {hex}"), KeyLineError::Id),
            (std::format!("KEY 7 {}", &hex[1..]), KeyLineError::Secret),
            (std::format!("KEY 7 {}g", &hex[1..]), KeyLineError::Secret),
            (std::format!("KEY 7 {hex} OLD"), KeyLineError::Syntax),
            (std::format!("KEY 7 {hex} REVOKED x"), KeyLineError::Syntax),
            ("KEY 7".into(), KeyLineError::Syntax),
            (std::format!("key 7 {hex}"), KeyLineError::Syntax),
        ] {
            assert_eq!(Key::parse(&line), Err(error), "{line}");
        }
    }

    #[test]
    fn a_key_shows_its_id_not_its_secret() {
        let shown = std::format!("{:?}", Key::new(7, [0xAB; SECRET_BYTES]));
        assert!(shown.contains("id: 7") && !shown.contains("171") && !shown.contains("ab"), "{shown}");
    }

    #[test]
    fn a_keyring_holds_max_keys_and_replaces_by_id() {
        let mut ring = Keyring::new();
        for id in 0..MAX_KEYS as u16 {
            ring.provision(Key::new(id, [1; SECRET_BYTES])).unwrap();
        }
        assert_eq!(ring.provision(Key::new(99, [1; SECRET_BYTES])), Err(Limit::Keys));
        ring.provision(Key { revoked: true, ..Key::new(0, [2; SECRET_BYTES]) }).unwrap();
        assert_eq!(ring.keys().count(), MAX_KEYS);
        assert!(ring.keys().next().is_some_and(|k| k.revoked && k.secret == [2; SECRET_BYTES]));
    }

    #[test]
    fn sequence_numbers_are_kept_per_signer() {
        let mut ring = Keyring::unauthenticated();
        ring.provision(Key::new(3, [1; SECRET_BYTES])).unwrap();
        ring.accepted(Signer::Key(3), 7).unwrap();
        ring.accepted(Signer::Unauthenticated, 2).unwrap();
        ring.accepted(Signer::Key(3), 9).unwrap();
        assert_eq!(ring.last(Signer::Key(3)), Some(9));
        assert_eq!(ring.last(Signer::Unauthenticated), Some(2));
        assert_eq!(ring.last(Signer::Key(4)), None);
        let mut fresh = Keyring::new();
        fresh.provision(Key::new(3, [1; SECRET_BYTES])).unwrap();
        fresh.restore(ring.sequences());
        assert_eq!(fresh.sequences(), &[(Signer::Key(3), 9)], "CRC files are not taken by this keyring");
    }
}
