//! Text across the C boundary without an allocator: NUL-terminated fixed buffers going out, bounded
//! reads of C strings coming in.

use core::ffi::{CStr, c_char};
use core::fmt::{self, Write};
use gotcha_core::agent::telemetry::JsonString;

/// A NUL-terminated text of at most `N - 1` bytes, on the stack.
#[derive(Clone, Copy)]
pub struct CText<const N: usize> {
    bytes: [u8; N],
    len: usize,
}

/// The text did not fit (or held a NUL byte).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct TooLong;

impl<const N: usize> CText<N> {
    pub const EMPTY: Self = CText { bytes: [0; N], len: 0 };

    /// A copy of `text`.
    ///
    /// # Errors
    /// [`TooLong`] when it has `N` bytes or more, or a NUL byte.
    pub fn of(text: &str) -> Result<Self, TooLong> {
        let mut t = Self::EMPTY;
        t.write_str(text).map_err(|_| TooLong)?;
        Ok(t)
    }

    /// `value` as it displays.
    ///
    /// # Errors
    /// [`TooLong`].
    pub fn display(value: &impl fmt::Display) -> Result<Self, TooLong> {
        let mut t = Self::EMPTY;
        write!(t, "{value}").map_err(|_| TooLong)?;
        Ok(t)
    }

    pub fn as_ptr(&self) -> *const c_char {
        self.bytes.as_ptr().cast()
    }

    pub fn as_str(&self) -> &str {
        core::str::from_utf8(self.bytes.get(..self.len).unwrap_or_default()).unwrap_or_default()
    }
}

impl<const N: usize> Write for CText<N> {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let end = self.len + s.len();
        // One byte stays for the terminating NUL, which the zeroed tail already is.
        if end >= N || s.as_bytes().contains(&0) {
            return Err(fmt::Error);
        }
        self.bytes.get_mut(self.len..end).ok_or(fmt::Error)?.copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// A JSON line being written field by field (the `LoadError` line; log entries are written whole by
/// [`crate::telemetry::render`]): what does not fit is cut and flagged.
pub struct JsonLine<const N: usize> {
    pub text: CText<N>,
    pub truncated: bool,
}

impl<const N: usize> JsonLine<N> {
    pub fn new() -> Self {
        JsonLine { text: CText::EMPTY, truncated: false }
    }

    /// Writes `"key":` then `value` as a JSON string (gotcha-core's [`JsonString`]: quotes, backslashes
    /// and control characters escaped).
    pub fn string(&mut self, key: &str, value: &impl fmt::Display) {
        self.raw(format_args!(",\"{key}\":{}", JsonString(value)));
    }

    /// Writes `"key":value` with `value` as it displays (a number, `true`, `null`).
    pub fn field(&mut self, key: &str, value: &impl fmt::Display) {
        self.raw(format_args!(",\"{key}\":{value}"));
    }

    pub fn raw(&mut self, args: fmt::Arguments<'_>) {
        if !self.truncated && self.text.write_fmt(args).is_err() {
            self.truncated = true;
        }
    }
}

impl<const N: usize> Default for JsonLine<N> {
    fn default() -> Self {
        Self::new()
    }
}

/// Why a C string could not be read.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum BadText {
    Null,
    /// Not UTF-8, or no NUL within the bound.
    Invalid,
}

/// The NUL-terminated C string at `p`, read at most `max` bytes far.
///
/// # Safety
/// `p` is null or points to readable memory up to its NUL or `max` bytes, whichever comes first, which
/// stays unchanged for `'a`.
pub unsafe fn c_str<'a>(p: *const c_char, max: usize) -> Result<&'a str, BadText> {
    if p.is_null() {
        return Err(BadText::Null);
    }
    let mut len = 0;
    // SAFETY: every byte read is before the NUL or within `max`, readable by the caller's promise.
    while len < max && unsafe { *p.add(len) } != 0 {
        len += 1;
    }
    if len == max {
        return Err(BadText::Invalid);
    }
    // SAFETY: the `len + 1` bytes at `p` end in the NUL just found, readable by the caller's promise.
    let s = unsafe { CStr::from_ptr(p) };
    s.to_str().map_err(|_| BadText::Invalid)
}

/// The `len` bytes at `p` as text.
///
/// # Safety
/// `p` is null or points to `len` readable bytes that stay unchanged for `'a`.
pub unsafe fn bytes_str<'a>(p: *const u8, len: usize) -> Result<&'a str, BadText> {
    if p.is_null() {
        return Err(BadText::Null);
    }
    // SAFETY: `len` readable bytes at `p`, by the caller's promise.
    let bytes = unsafe { core::slice::from_raw_parts(p, len) };
    core::str::from_utf8(bytes).map_err(|_| BadText::Invalid)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn texts_are_nul_terminated_and_bounded() {
        let t = CText::<8>::of("w4-5").unwrap();
        assert_eq!(t.as_str(), "w4-5");
        // SAFETY: `t` is NUL-terminated.
        assert_eq!(unsafe { c_str(t.as_ptr(), 8) }, Ok("w4-5"));
        assert_eq!(CText::<8>::of("12345678").err(), Some(TooLong));
        assert!(CText::<8>::of("1234567").is_ok());
        assert_eq!(CText::<8>::of("a\0b").err(), Some(TooLong));
        // SAFETY: a null pointer is refused before any read; the literal is NUL-terminated.
        unsafe {
            assert_eq!(c_str(core::ptr::null(), 8), Err(BadText::Null));
            assert_eq!(c_str(c"too long".as_ptr(), 4), Err(BadText::Invalid));
        }
    }

    #[test]
    fn json_strings_are_escaped_and_long_lines_flagged() {
        let mut line = JsonLine::<64>::new();
        line.raw(format_args!("{{\"a\":1"));
        line.string("v", &"say \"hi\"\\\n");
        line.raw(format_args!("}}"));
        assert_eq!(line.text.as_str(), r#"{"a":1,"v":"say \"hi\"\\\u000a"}"#);
        assert!(!line.truncated);
        let mut short = JsonLine::<8>::new();
        short.string("key", &"a long value");
        assert!(short.truncated && short.text.as_str().len() < 8);
    }
}
