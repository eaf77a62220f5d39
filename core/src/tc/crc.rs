//! The CRC-32 that seals a telecommand file, and its trailer line.

use core::fmt;

/// CRC-32/ISO-HDLC (the CRC of zlib, PNG and Ethernet): polynomial 0x04C11DB7 reflected, initial value
/// and final xor 0xFFFFFFFF; check value `crc32(b"123456789") == 0xCBF43926`. Bitwise, without a
/// table: files are a few hundred bytes, and this saves 1 KiB.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            // All ones when the low bit is set: xor the polynomial in without a branch.
            let mask = (crc & 1).wrapping_neg();
            crc = (crc >> 1) ^ (0xEDB8_8320 & mask);
        }
    }
    !crc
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
    }
}
