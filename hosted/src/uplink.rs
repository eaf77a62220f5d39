//! Telecommand files on the ground side: sealing a file's content with its CRC trailer.

use gotcha_core::tc::crc32;

/// `body` (header and telecommands) with its `CRC32` trailer, ready to uplink.
pub fn sealed(body: &str) -> String {
    let mut text = body.to_string();
    if !text.is_empty() && !text.ends_with('\n') {
        text.push('\n');
    }
    let crc = crc32(text.as_bytes());
    text.push_str(&format!("CRC32 {crc:08X}\n"));
    text
}
