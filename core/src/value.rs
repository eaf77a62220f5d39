//! What a timeline holds: a state name with a few object arguments, `GoingTo(w4-5)`, stored inline.

use crate::limits::{Limit, MAX_NAME, MAX_VALUE_ARGS};
use core::fmt;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A name of at most [`MAX_NAME`] bytes, stored inline (`Copy`, no borrow, no allocator). Word-aligned
/// (its 16 bytes take no padding): names and values are copied every tick, and on a 32-bit target an
/// unaligned copy goes byte by byte, five times the instructions of a word copy.
#[derive(Clone, Copy, Eq, Default)]
#[repr(align(4))]
pub struct Name {
    len: u8,
    bytes: [u8; MAX_NAME],
}

impl core::hash::Hash for Name {
    fn hash<H: core::hash::Hasher>(&self, state: &mut H) {
        self.used().hash(state);
    }
}

impl PartialEq for Name {
    /// By the used bytes only: names are compared every tick (a timeline's value against the plan's),
    /// and most are a few bytes of the fifteen.
    fn eq(&self, other: &Name) -> bool {
        self.len == other.len && self.used() == other.used()
    }
}

impl Name {
    pub const EMPTY: Name = Name { len: 0, bytes: [0; MAX_NAME] };

    /// # Errors
    /// [`Limit::Name`] when `text` is longer than [`MAX_NAME`] bytes.
    pub fn new(text: &str) -> Result<Name, Limit> {
        let mut bytes = [0; MAX_NAME];
        bytes.get_mut(..text.len()).ok_or(Limit::Name)?.copy_from_slice(text.as_bytes());
        Ok(Name { len: text.len() as u8, bytes })
    }

    fn used(&self) -> &[u8] {
        self.bytes.get(..usize::from(self.len)).unwrap_or_default()
    }

    pub fn as_str(&self) -> &str {
        core::str::from_utf8(self.used()).unwrap_or("?")
    }

    /// PDDL names are case-insensitive. Compared as bytes (ASCII case folding leaves every other byte
    /// alone), with no UTF-8 check: `text` is a `&str` or another name.
    pub fn is(&self, text: impl AsRef<[u8]>) -> bool {
        self.used().eq_ignore_ascii_case(text.as_ref())
    }
}

/// The used bytes.
impl AsRef<[u8]> for Name {
    fn as_ref(&self) -> &[u8] {
        self.used()
    }
}

impl fmt::Debug for Name {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.as_str(), f)
    }
}

impl fmt::Display for Name {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A state with its arguments: `At(w4-5)`, `Idle`, `Communicating(f1, w4-5, h35-45)`.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Value {
    pub state: Name,
    arity: u8,
    args: [Name; MAX_VALUE_ARGS],
}

/// Why a value could not be read from text.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum ValueError {
    /// Not `State` or `State(arg, ...)`.
    Syntax,
    LimitReached(Limit),
}

impl From<Limit> for ValueError {
    fn from(l: Limit) -> Self {
        ValueError::LimitReached(l)
    }
}

impl Value {
    /// The value every timeline holds when something went wrong with its owner (T-REX's `Failed`).
    pub const FAILED: &'static str = "Failed";

    /// # Errors
    /// [`Limit::Name`] or [`Limit::ValueArgs`].
    pub fn new(state: &str, args: &[&str]) -> Result<Value, Limit> {
        let mut v = Value { state: Name::new(state)?, ..Value::default() };
        for a in args {
            v.push(Name::new(a)?)?;
        }
        Ok(v)
    }

    /// Adds an argument.
    ///
    /// # Errors
    /// [`Limit::ValueArgs`].
    pub fn push(&mut self, arg: Name) -> Result<(), Limit> {
        *self.args.get_mut(usize::from(self.arity)).ok_or(Limit::ValueArgs)? = arg;
        self.arity += 1;
        Ok(())
    }

    pub fn args(&self) -> &[Name] {
        self.args.get(..usize::from(self.arity)).unwrap_or_default()
    }

    pub fn is_failed(&self) -> bool {
        self.state.is(Self::FAILED)
    }

    /// Reads `State` or `State(arg, arg)` (ASCII blanks around names ignored). Read by bytes: every
    /// delimiter is ASCII, so every cut falls on a character boundary.
    ///
    /// # Errors
    /// [`ValueError::Syntax`], or a name or argument list too long.
    pub fn parse(text: &str) -> Result<Value, ValueError> {
        let text = text.trim_ascii();
        let (state, rest) = match text.bytes().position(|b| b == b'(') {
            None => (text, None),
            Some(open) => {
                let (s, r) = (text.get(..open).unwrap_or_default(), text.get(open + 1..).unwrap_or_default());
                (s.trim_ascii_end(), Some(r.strip_suffix(')').ok_or(ValueError::Syntax)?))
            }
        };
        if state.is_empty() || !state.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-') {
            return Err(ValueError::Syntax);
        }
        let mut v = Value { state: Name::new(state)?, ..Value::default() };
        let mut args = rest.filter(|r| !r.trim_ascii().is_empty());
        while let Some(list) = args {
            let (a, tail) = match list.bytes().position(|b| b == b',') {
                Some(comma) => (list.get(..comma).unwrap_or_default(), list.get(comma + 1..)),
                None => (list, None),
            };
            args = tail;
            let a = a.trim_ascii();
            let delimiter = |b: u8| b.is_ascii_whitespace() || b == b'(' || b == b')';
            // Beyond ASCII, any blank (a no-break space) is refused too.
            if a.is_empty() || a.bytes().any(delimiter) || (!a.is_ascii() && a.contains(char::is_whitespace)) {
                return Err(ValueError::Syntax);
            }
            v.push(Name::new(a)?)?;
        }
        Ok(v)
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.state.as_str())?;
        if self.arity > 0 {
            f.write_str("(")?;
            for (i, a) in self.args().iter().enumerate() {
                if i > 0 {
                    f.write_str(", ")?;
                }
                f.write_str(a.as_str())?;
            }
            f.write_str(")")?;
        }
        Ok(())
    }
}

/// A name as its text, a value as its state and arguments (the checkpoint's encoding).
impl Serialize for Name {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

impl<'de> Deserialize<'de> for Name {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Name, D::Error> {
        Name::new(<&str>::deserialize(d)?).map_err(serde::de::Error::custom)
    }
}

impl Serialize for Value {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        (self.state, self.args()).serialize(s)
    }
}

impl<'de> Deserialize<'de> for Value {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Value, D::Error> {
        let (state, args) = <(Name, heapless::Vec<Name, MAX_VALUE_ARGS>)>::deserialize(d)?;
        let mut value = Value { state, ..Value::default() };
        for a in args {
            value.push(a).map_err(serde::de::Error::custom)?;
        }
        Ok(value)
    }
}

impl fmt::Debug for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::string::ToString;

    #[test]
    fn values_print_and_parse_back() {
        let v = Value::new("Communicating", &["f1", "w4-5", "h35-45"]).unwrap();
        assert_eq!(v.to_string(), "Communicating(f1, w4-5, h35-45)");
        assert_eq!(Value::parse("Communicating( f1,w4-5 , h35-45)").unwrap(), v);
        assert_eq!(Value::parse("Idle").unwrap().to_string(), "Idle");
        assert_eq!(Value::parse("Idle()").unwrap(), Value::parse("Idle").unwrap());
    }

    #[test]
    fn bad_values_are_errors() {
        assert_eq!(Value::parse("At(w1"), Err(ValueError::Syntax));
        assert_eq!(Value::parse("(w1)"), Err(ValueError::Syntax));
        assert_eq!(Value::parse("At(a b)"), Err(ValueError::Syntax));
        assert_eq!(Value::parse("At(a,,b)"), Err(ValueError::Syntax));
        assert_eq!(Value::parse("At(a,b,c,d,e)"), Err(ValueError::LimitReached(Limit::ValueArgs)));
        assert_eq!(Name::new("a-name-longer-than-fifteen"), Err(Limit::Name));
    }
}
