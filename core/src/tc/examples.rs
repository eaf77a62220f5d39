//! The example files the unit tests share (the module doc's and `domains/rover/tc/`), and short
//! constructors.

use super::{Keyring, Level, Signer};
use crate::num::Fixed;
use crate::time::Time;
use crate::value::{Name, Value};
use heapless::String;

pub(super) type Text = String<4096>;

pub(super) fn v(text: &str) -> Value {
    Value::parse(text).unwrap()
}

pub(super) fn n(text: &str) -> Name {
    Name::new(text).unwrap()
}

/// A keyring taking CRC files, none accepted yet.
pub(super) fn open() -> Keyring {
    Keyring::unauthenticated()
}

/// A keyring taking CRC files whose last accepted one was `sequence`.
pub(super) fn after(sequence: u32) -> Keyring {
    let mut keys = open();
    keys.accepted(Signer::Unauthenticated, sequence).unwrap();
    keys
}

pub(super) fn t(seconds: &str) -> Time {
    Time::from_seconds(Fixed::parse(seconds).unwrap())
}

pub(super) const DOC_EXAMPLE: &str = "# G1 by hand: drive to w4-5, point, shoot, send.
TCFILE 1 E1
CINIT
CMOV 4 5          # absolute grid position X Y
CPTU 35 45        # pan, tilt in degrees
CCAM 1
CCOM 1
CLSTP
CRC32 351000F9
";

pub(super) const E1: &str = include_str!("../../../domains/rover/tc/e1-drive.tc");
pub(super) const E2: &str = include_str!("../../../domains/rover/tc/e2-schedule.tc");
pub(super) const E3: &str = include_str!("../../../domains/rover/tc/e3-procedure.tc");
pub(super) const E4: &str = include_str!("../../../domains/rover/tc/e4-goals.tc");
pub(super) const LEVEL_E4: &str = include_str!("../../../domains/rover/tc/level-e4.tc");
pub(super) const EXAMPLES: [(&str, Level); 6] = [
    (DOC_EXAMPLE, Level::E1),
    (E1, Level::E1),
    (E2, Level::E2),
    (E3, Level::E3),
    (E4, Level::E4),
    (LEVEL_E4, Level::E1),
];
