//! Integer time. No floats touch time arithmetic, so every target computes the same schedule.
//!
//! One unit is a microsecond, the resolution of [`Fixed`]: a PDDL duration such as `0.03874` converts
//! exactly, and a plan prints durations exactly (VAL rejects a state-dependent duration printed rounded).
//! `i64` microseconds span about 292 000 years; arithmetic saturates instead of wrapping.

use crate::num::Fixed;
use core::fmt;

/// Time units per second.
pub const UNITS_PER_SECOND: i64 = Fixed::SCALE;

/// An instant, in microseconds from the origin of the timeline it belongs to (plan start or mission start).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Debug, serde::Serialize, serde::Deserialize)]
pub struct Time(pub i64);

/// A signed span of time, in microseconds.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Debug)]
pub struct Duration(pub i64);

/// The separation between two interfering happenings: 1 ms, accepted by VAL at `-t 0.001`.
pub const EPSILON: Duration = Duration(UNITS_PER_SECOND / 1000);

impl Time {
    pub const ZERO: Time = Time(0);
    pub const MAX: Time = Time(i64::MAX);

    /// `self + d`, saturating.
    pub const fn plus(self, d: Duration) -> Time {
        Time(self.0.saturating_add(d.0))
    }

    /// `self - earlier`, saturating.
    pub const fn since(self, earlier: Time) -> Duration {
        Duration(self.0.saturating_sub(earlier.0))
    }

    /// The instant `x` seconds after the origin.
    pub const fn from_seconds(x: Fixed) -> Time {
        Time(x.raw())
    }

    /// Seconds after the origin.
    pub const fn seconds(self) -> Fixed {
        Fixed::from_raw(self.0)
    }
}

impl Duration {
    pub const ZERO: Duration = Duration(0);

    /// A span of `x` seconds.
    pub const fn from_seconds(x: Fixed) -> Duration {
        Duration(x.raw())
    }

    /// A span of whole milliseconds.
    pub const fn from_millis(ms: i64) -> Duration {
        Duration(ms.saturating_mul(UNITS_PER_SECOND / 1000))
    }

    /// The span in seconds.
    pub const fn seconds(self) -> Fixed {
        Fixed::from_raw(self.0)
    }

    /// `self + other`, saturating.
    pub const fn plus(self, other: Duration) -> Duration {
        Duration(self.0.saturating_add(other.0))
    }

    /// `n` spans of `self` (`n` ticks of this length), saturating.
    pub const fn times(self, n: u32) -> Duration {
        Duration(self.0.saturating_mul(n as i64))
    }
}

impl fmt::Display for Time {
    /// Seconds, exactly.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.seconds().fmt(f)
    }
}

impl fmt::Display for Duration {
    /// Seconds, exactly.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.seconds().fmt(f)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::format;

    #[test]
    fn converts_pddl_numbers_exactly_and_saturates() {
        let d = Duration::from_seconds(Fixed::parse("0.03874").unwrap());
        assert_eq!(d, Duration(38_740));
        assert_eq!(format!("{}", Time::ZERO.plus(d)), "0.03874");
        assert_eq!(Time::MAX.plus(EPSILON), Time::MAX);
        assert_eq!(Time(5).since(Time(i64::MIN)), Duration(i64::MAX));
        assert_eq!(EPSILON, Duration::from_millis(1));
        assert_eq!(
            (Duration(250_000).times(6), Duration(i64::MAX / 2).times(3)),
            (Duration(1_500_000), Duration(i64::MAX))
        );
    }
}
