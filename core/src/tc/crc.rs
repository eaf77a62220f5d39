//! The CRC-32 that seals a telecommand file (and the checkpoint, `agent::checkpoint`), and the file's
//! trailer line.

use core::fmt;

/// CRC-32/ISO-HDLC (the CRC of zlib, PNG and Ethernet): polynomial 0x04C11DB7 reflected, initial value
/// and final xor 0xFFFFFFFF; check value `crc32(b"123456789") == 0xCBF43926`. A byte at a time from a
/// 1 KiB table in flash: the checkpoint is sealed after every tick, and the bitwise loop cost about 35
/// instructions per byte.
pub fn crc32(bytes: &[u8]) -> u32 {
    Crc32::new().update(bytes).value()
}

/// The CRC of each byte value alone: eight steps of the bitwise division, done at compile time (an
/// index out of bounds would fail the build, not panic on board).
#[allow(clippy::indexing_slicing)]
const TABLE: [u32; 256] = {
    let mut table = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut bit = 0;
        while bit < 8 {
            // All ones when the low bit is set: xor the polynomial in without a branch.
            let mask = (c & 1).wrapping_neg();
            c = (c >> 1) ^ (0xEDB8_8320 & mask);
            bit += 1;
        }
        table[i] = c;
        i += 1;
    }
    table
};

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
            let index = (self.0 ^ u32::from(b)) & 0xFF;
            self.0 = (self.0 >> 8) ^ TABLE.get(index as usize).copied().unwrap_or(0);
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
