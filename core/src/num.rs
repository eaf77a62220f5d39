//! Fixed-point decimal numbers: the one numeric type of the core.
//!
//! PDDL numbers (fluent values, durations, penalties) are decimals. Floats would make plans depend on the
//! target's rounding; a scaled `i64` is exact for every number in the benchmarks (at most 5 decimals),
//! deterministic on every target, and cheap on a core without an FPU.

use core::fmt;

/// A decimal with [`Fixed::DIGITS`] fractional digits, stored as an integer count of `10^-DIGITS`.
///
/// ```
/// use gotcha_core::num::Fixed;
/// let x = Fixed::parse("2.098")?;
/// assert_eq!(x.raw(), 2_098_000);
/// assert_eq!(format!("{x}"), "2.098");
/// # Ok::<(), gotcha_core::num::NumError>(())
/// ```
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Debug, serde::Serialize, serde::Deserialize)]
pub struct Fixed(i64);

/// Why a number could not be read or computed.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[non_exhaustive]
pub enum NumError {
    /// Not a decimal number (`12`, `-3.5`, `.5`).
    Malformed,
    /// More fractional digits than [`Fixed::DIGITS`]: rounding would silently change the model.
    TooPrecise,
    /// Outside the representable range (about ±9.2e12).
    OutOfRange,
    /// Division by zero.
    DivisionByZero,
}

impl fmt::Display for NumError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            NumError::Malformed => "malformed number",
            NumError::TooPrecise => "number has more than 6 decimal places",
            NumError::OutOfRange => "number out of range",
            NumError::DivisionByZero => "division by zero",
        })
    }
}

impl Fixed {
    /// Fractional decimal digits kept.
    pub const DIGITS: u32 = 6;
    /// Raw units per 1.0.
    pub const SCALE: i64 = 10i64.pow(Self::DIGITS);
    pub const ZERO: Fixed = Fixed(0);
    pub const ONE: Fixed = Fixed(Self::SCALE);
    pub const MAX: Fixed = Fixed(i64::MAX);
    pub const MIN: Fixed = Fixed(i64::MIN);

    /// From raw units of `10^-DIGITS`.
    pub const fn from_raw(raw: i64) -> Fixed {
        Fixed(raw)
    }

    /// Raw units of `10^-DIGITS`.
    pub const fn raw(self) -> i64 {
        self.0
    }

    /// An integer value, saturating at the range ends.
    pub const fn from_int(n: i64) -> Fixed {
        Fixed(n.saturating_mul(Self::SCALE))
    }

    /// Reads a decimal such as `42`, `-3.5` or `0.03874`.
    ///
    /// # Errors
    /// [`NumError::Malformed`] unless the text is `[-]digits[.digits]`; [`NumError::TooPrecise`] when
    /// more than [`Fixed::DIGITS`] significant fractional digits are given; [`NumError::OutOfRange`].
    pub fn parse(text: &str) -> Result<Fixed, NumError> {
        let (negative, body) = match text.strip_prefix('-') {
            Some(rest) => (true, rest),
            None => (false, text),
        };
        let (int, frac) = match body.split_once('.') {
            Some((i, f)) => (i, f),
            None => (body, ""),
        };
        if int.is_empty() || !int.bytes().all(|b| b.is_ascii_digit()) {
            return Err(NumError::Malformed);
        }
        if body.contains('.') && (frac.is_empty() || !frac.bytes().all(|b| b.is_ascii_digit())) {
            return Err(NumError::Malformed);
        }
        let frac = frac.trim_end_matches('0');
        if frac.len() > Self::DIGITS as usize {
            return Err(NumError::TooPrecise);
        }
        let mut raw: i64 = 0;
        for b in int.bytes() {
            raw = raw.checked_mul(10).and_then(|r| r.checked_add(i64::from(b - b'0'))).ok_or(NumError::OutOfRange)?;
        }
        raw = raw.checked_mul(Self::SCALE).ok_or(NumError::OutOfRange)?;
        let mut unit = Self::SCALE;
        for b in frac.bytes() {
            unit /= 10;
            raw += i64::from(b - b'0') * unit;
        }
        Ok(Fixed(if negative { -raw } else { raw }))
    }

    /// `self + rhs`.
    ///
    /// # Errors
    /// [`NumError::OutOfRange`] on overflow.
    pub fn checked_add(self, rhs: Fixed) -> Result<Fixed, NumError> {
        self.0.checked_add(rhs.0).map(Fixed).ok_or(NumError::OutOfRange)
    }

    /// `self - rhs`.
    ///
    /// # Errors
    /// [`NumError::OutOfRange`] on overflow.
    pub fn checked_sub(self, rhs: Fixed) -> Result<Fixed, NumError> {
        self.0.checked_sub(rhs.0).map(Fixed).ok_or(NumError::OutOfRange)
    }

    /// `self * rhs`, rounded half away from zero to the last digit.
    ///
    /// # Errors
    /// [`NumError::OutOfRange`] on overflow.
    pub fn checked_mul(self, rhs: Fixed) -> Result<Fixed, NumError> {
        // Most products in planning are by 1 (`total-time`, unit coefficients) or fit 64 bits: the
        // 128-bit path is a long software routine on 32-bit flight processors. Same result either way.
        if rhs == Fixed::ONE {
            return Ok(self);
        }
        if self == Fixed::ONE {
            return Ok(rhs);
        }
        if let Some(product) = self.0.checked_mul(rhs.0)
            && let Some(q) = round_div64(product, Self::SCALE)
        {
            return Ok(Fixed(q));
        }
        let wide = i128::from(self.0) * i128::from(rhs.0);
        Self::narrow(round_div(wide, i128::from(Self::SCALE)))
    }

    /// `self / rhs`, rounded half away from zero to the last digit.
    ///
    /// # Errors
    /// [`NumError::DivisionByZero`], [`NumError::OutOfRange`].
    pub fn checked_div(self, rhs: Fixed) -> Result<Fixed, NumError> {
        if rhs.0 == 0 {
            return Err(NumError::DivisionByZero);
        }
        // As in `checked_mul`: by one (a linear form's usual divisor) or in 64 bits when they hold the
        // scaled dividend; the 128-bit division took 1,700 instructions a call on the Cortex-M4.
        if rhs == Fixed::ONE {
            return Ok(self);
        }
        if let Some(scaled) = self.0.checked_mul(Self::SCALE)
            && let Some(q) = round_div64(scaled, rhs.0)
        {
            return Ok(Fixed(q));
        }
        let wide = i128::from(self.0) * i128::from(Self::SCALE);
        Self::narrow(round_div(wide, i128::from(rhs.0)))
    }

    /// `-self`.
    ///
    /// # Errors
    /// [`NumError::OutOfRange`] for [`Fixed::MIN`].
    pub fn checked_neg(self) -> Result<Fixed, NumError> {
        self.0.checked_neg().map(Fixed).ok_or(NumError::OutOfRange)
    }

    fn narrow(wide: i128) -> Result<Fixed, NumError> {
        i64::try_from(wide).map(Fixed).map_err(|_| NumError::OutOfRange)
    }
}

/// [`round_div`] in 64 bits; `None` for a zero divisor or a quotient beyond `i64` (`MIN / -1`).
fn round_div64(n: i64, d: i64) -> Option<i64> {
    let (q, r) = (n.checked_div(d)?, n.checked_rem(d)?);
    // A remainder rounds only for |d| >= 2, so |q| < 2^62 and the step cannot overflow.
    Some(if r.unsigned_abs() * 2 >= d.unsigned_abs() { if (n < 0) == (d < 0) { q + 1 } else { q - 1 } } else { q })
}

/// Integer division rounding half away from zero; `d != 0`.
fn round_div(n: i128, d: i128) -> i128 {
    let q = n / d;
    let r = n % d;
    if r.unsigned_abs() * 2 >= d.unsigned_abs() { if (n < 0) == (d < 0) { q + 1 } else { q - 1 } } else { q }
}

impl fmt::Display for Fixed {
    /// Prints exactly, without trailing zeros: `5.2`, `0.03874`, `42`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let sign = if self.0 < 0 { "-" } else { "" };
        let abs = self.0.unsigned_abs();
        let scale = Self::SCALE.unsigned_abs();
        let (int, mut frac) = (abs / scale, abs % scale);
        if frac == 0 {
            return write!(f, "{sign}{int}");
        }
        let mut digits = Self::DIGITS as usize;
        while frac % 10 == 0 {
            frac /= 10;
            digits -= 1;
        }
        write!(f, "{sign}{int}.{frac:0digits$}")
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::format;

    #[test]
    fn products_and_quotients_in_64_bits_are_the_128_bit_ones() {
        let raw = [0, 1, -1, 2, -2, 3, 499_999, 500_000, -500_000, 1_000_000, -1_000_000, 1_500_001, 7_777_777_777];
        let big = [i64::MAX, i64::MIN, i64::MAX / 3, i64::MIN / 7, -9_223_372_036_854];
        for &a in raw.iter().chain(&big) {
            for &b in raw.iter().chain(&big) {
                let (x, y) = (Fixed(a), Fixed(b));
                let wide = |n: i128, d: i128| Fixed::narrow(round_div(n, d));
                let product = wide(i128::from(a) * i128::from(b), i128::from(Fixed::SCALE));
                assert_eq!(x.checked_mul(y), product, "{a} * {b}");
                if b != 0 {
                    let quotient = wide(i128::from(a) * i128::from(Fixed::SCALE), i128::from(b));
                    assert_eq!(x.checked_div(y), quotient, "{a} / {b}");
                }
            }
        }
    }

    #[test]
    fn parses_and_prints_exactly() {
        for text in ["0", "42", "-3.5", "0.03874", "18.17", "2.098", "123456.000001", "-0.5"] {
            let x = Fixed::parse(text).unwrap();
            assert_eq!(format!("{x}"), text);
        }
        assert_eq!(Fixed::parse("5.20").unwrap(), Fixed::parse("5.2").unwrap());
        assert_eq!(Fixed::parse("7.0000000").unwrap(), Fixed::from_int(7));
    }

    #[test]
    fn rejects_what_it_cannot_represent() {
        assert_eq!(Fixed::parse("1.2345678"), Err(NumError::TooPrecise));
        assert_eq!(Fixed::parse("1e5"), Err(NumError::Malformed));
        assert_eq!(Fixed::parse(".5"), Err(NumError::Malformed));
        assert_eq!(Fixed::parse("5."), Err(NumError::Malformed));
        assert_eq!(Fixed::parse("-"), Err(NumError::Malformed));
        assert_eq!(Fixed::parse("99999999999999"), Err(NumError::OutOfRange));
    }

    #[test]
    fn arithmetic_rounds_half_away_from_zero() {
        let n = |s| Fixed::parse(s).unwrap();
        assert_eq!(n("30").checked_div(n("11")).unwrap(), n("2.727273"));
        assert_eq!(n("-30").checked_div(n("11")).unwrap(), n("-2.727273"));
        assert_eq!(n("2.727273").checked_mul(n("11")).unwrap(), n("30.000003"));
        assert_eq!(n("1").checked_div(n("0")), Err(NumError::DivisionByZero));
        assert_eq!(Fixed::MAX.checked_add(Fixed::ONE), Err(NumError::OutOfRange));
    }

    #[test]
    fn the_64_bit_product_is_the_128_bit_one() {
        let wide = |a: Fixed, b: Fixed| Fixed::narrow(round_div(i128::from(a.0) * i128::from(b.0), 1_000_000));
        let mut x: i64 = 0x2545_f491_4f6c_dd1d;
        for _ in 0..10_000 {
            // xorshift: operands of every size, both signs, halves on the rounding boundary
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let (a, b) = (Fixed(x >> (x & 31)), Fixed((x >> 32) >> ((x >> 8) & 31)));
            assert_eq!(a.checked_mul(b), wide(a, b), "{a} * {b}");
        }
        let n = |s| Fixed::parse(s).unwrap();
        assert_eq!(n("0.5").checked_mul(n("0.000001")).unwrap(), n("0.000001"));
        assert_eq!(n("-0.5").checked_mul(n("0.000001")).unwrap(), n("-0.000001"));
        assert_eq!(Fixed::MAX.checked_mul(n("2")), Err(NumError::OutOfRange));
    }
}
