//! Key files: the telecommand keys ground seals files with and the rover is provisioned with
//! (`gotcha_core::tc::auth`).
//!
//! ```text
//! # one key per line: KEY ID SECRET [REVOKED]; SECRET is 64 hexadecimal digits (32 bytes)
//! KEY 1 0f1e2d3c4b5a69788796a5b4c3d2e1f00f1e2d3c4b5a69788796a5b4c3d2e1f0
//! KEY 2 00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff REVOKED
//! ```
//!
//! `#` starts a comment. The file is as secret as its keys: keep it out of the uplink path.
//! `gotcha tc keygen --id N` prints a line with a fresh random secret.

use gotcha_core::limits::Limit;
use gotcha_core::tc::auth::{KeyLineError, SECRET_BYTES};
use gotcha_core::tc::{Key, Keyring};
use std::fmt::Write;
use std::path::Path;

/// Reads a key file.
///
/// # Errors
/// `FILE:LINE: ...` naming what is wrong, or the I/O error.
pub fn load(path: &Path) -> Result<Vec<Key>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    parse(&text).map_err(|(line, e)| format!("{}:{line}: {e}", path.display()))
}

/// Reads the keys of a key file's `text`.
///
/// # Errors
/// The 1-based line and what is wrong with it.
pub fn parse(text: &str) -> Result<Vec<Key>, (usize, String)> {
    let mut keys: Vec<Key> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let code = raw.split_once('#').map_or(raw, |(code, _)| code);
        if code.trim().is_empty() {
            continue;
        }
        let key = Key::parse(code).map_err(|e| {
            let id = code.split_whitespace().nth(1).unwrap_or("");
            let says = match e {
                KeyLineError::Syntax => "expected KEY ID SECRET [REVOKED]".to_string(),
                KeyLineError::Id => format!("key id '{id}' is not a number 0..=65535"),
                KeyLineError::Secret => format!("key {id}: the secret is not {} hexadecimal digits", 2 * SECRET_BYTES),
            };
            (line, says)
        })?;
        if keys.iter().any(|k| k.id == key.id) {
            return Err((line, format!("key {} is given twice", key.id)));
        }
        keys.push(key);
    }
    if keys.is_empty() {
        return Err((1, "no KEY line".into()));
    }
    Ok(keys)
}

/// The rover's keyring holding `keys`, a MAC then required on every file; without keys, the
/// laboratory's, which takes files sealed with a CRC only.
///
/// # Errors
/// [`Limit::Keys`]: more keys than the rover holds.
pub fn keyring(keys: &[Key]) -> Result<Keyring, Limit> {
    let mut ring = if keys.is_empty() { Keyring::unauthenticated() } else { Keyring::new() };
    keys.iter().try_for_each(|key| ring.provision(*key))?;
    Ok(ring)
}

/// The key ground seals with: the one of `id`, or the only key not revoked.
///
/// # Errors
/// Why there is no such key.
pub fn signing_key(keys: &[Key], id: Option<u16>) -> Result<Key, String> {
    let active: Vec<&Key> = keys.iter().filter(|k| !k.revoked).collect();
    match id {
        Some(id) => match keys.iter().find(|k| k.id == id) {
            Some(k) if k.revoked => Err(format!("key {id} is revoked")),
            Some(k) => Ok(*k),
            None => Err(format!("no key {id} in the key file")),
        },
        None => match active.as_slice() {
            [k] => Ok(**k),
            [] => Err("every key of the key file is revoked".into()),
            _ => Err(format!("{} keys are not revoked: choose one with --id", active.len())),
        },
    }
}

/// A key file line for key `id` with a random secret from the operating system.
///
/// # Errors
/// `/dev/urandom` cannot be read.
pub fn generate(id: u16) -> Result<String, String> {
    use std::io::Read;
    let mut secret = [0u8; SECRET_BYTES];
    std::fs::File::open("/dev/urandom")
        .and_then(|mut f| f.read_exact(&mut secret))
        .map_err(|e| format!("/dev/urandom: {e}"))?;
    let mut line = format!("KEY {id} ");
    for b in secret {
        let _ = write!(line, "{b:02x}");
    }
    Ok(line)
}

#[cfg(test)]
mod tests {
    use super::*;

    const ONE: &str = "0f1e2d3c4b5a69788796a5b4c3d2e1f00f1e2d3c4b5a69788796a5b4c3d2e1f0";

    #[test]
    fn a_key_file_reads_into_keys() {
        let keys = parse(&format!("# ground\n\nKEY 1 {ONE}\nKEY 7 {} REVOKED # old\n", "ab".repeat(32))).unwrap();
        assert_eq!(keys.len(), 2);
        assert_eq!((keys[0].id, keys[0].revoked, keys[0].secret[..2].to_vec()), (1, false, vec![0x0f, 0x1e]));
        assert_eq!((keys[1].id, keys[1].revoked, keys[1].secret), (7, true, [0xab; 32]));
        assert_eq!(signing_key(&keys, None).unwrap().id, 1);
        assert_eq!(signing_key(&keys, Some(7)).unwrap_err(), "key 7 is revoked");
        assert_eq!(signing_key(&keys, Some(3)).unwrap_err(), "no key 3 in the key file");
    }

    #[test]
    fn a_bad_key_file_names_its_line() {
        for (text, line, says) in [
            (format!("KEY 1 {ONE}\nKEY 1 {ONE}\n"), 2, "key 1 is given twice"),
            (format!("KEY x {ONE}\n"), 1, "key id 'x' is not a number 0..=65535"),
            ("\nKEY 2 abcd\n".into(), 2, "key 2: the secret is not 64 hexadecimal digits"),
            (format!("KEY 2 {}\n", "g".repeat(64)), 1, "key 2: the secret is not 64 hexadecimal digits"),
            (format!("KEY 2 {ONE} OLD\n"), 1, "expected KEY ID SECRET [REVOKED]"),
            ("# nothing\n".into(), 1, "no KEY line"),
        ] {
            assert_eq!(parse(&text).unwrap_err(), (line, says.to_string()), "{text}");
        }
    }

    #[test]
    fn generated_lines_are_key_file_lines_with_fresh_secrets() {
        let (a, b) = (generate(4).unwrap(), generate(4).unwrap());
        let keys = parse(&format!("{a}\n")).unwrap();
        assert_eq!(keys[0].id, 4);
        assert_ne!(a, b, "two secrets drawn alike");
    }
}
