//! The CRC-32 that seals a telecommand file (and the checkpoint, `agent::checkpoint`), and the file's
//! trailer line.

use core::fmt;

/// CRC-32/ISO-HDLC (the CRC of zlib, PNG and Ethernet): polynomial 0x04C11DB7 reflected, initial value
/// and final xor 0xFFFFFFFF; check value `crc32(b"123456789") == 0xCBF43926`. Bitwise, without a
/// table: files are a few hundred bytes, and this saves 1 KiB.
pub fn crc32(bytes: &[u8]) -> u32 {
    Crc32::new().update(bytes).value()
}

/// [`crc32`] of bytes given in pieces: `Crc32::new().update(a).update(b).value() == crc32(a ++ b)`.
#[derive(Clone, Copy, Debug)]
pub struct Crc32(u32);

impl Default for Crc32 {
    fn default() -> Self {
        Crc32::new()
    }
}

impl Crc32 {
    pub const fn new() -> Crc32 {
        Crc32(!0)
    }

    #[must_use]
    pub fn update(mut self, bytes: &[u8]) -> Crc32 {
        for &b in bytes {
            self.0 ^= u32::from(b);
            for _ in 0..8 {
                // All ones when the low bit is set: xor the polynomial in without a branch.
                let mask = (self.0 & 1).wrapping_neg();
                self.0 = (self.0 >> 1) ^ (0xEDB8_8320 & mask);
            }
        }
        self
    }

    /// The CRC of the bytes so far.
    #[must_use]
    pub const fn value(self) -> u32 {
        !self.0
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc_is_crc32_iso_hdlc() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
        assert_eq!(crc32(b"a"), 0xE8B7_BE43);
        assert_eq!(Crc32::new().update(b"1234").update(b"").update(b"56789").value(), 0xCBF4_3926);
    }
}
