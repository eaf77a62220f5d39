//! PDDL errors: what went wrong and where, as a byte range of the source. No strings are built in core;
//! a front end renders `file:line:col` with [`line_col`] and the offending text with [`PddlError::text`].

use crate::limits::Limit;
use crate::num::NumError;
use core::fmt;

/// A byte range `[start, end)` of the source text.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default, Debug)]
pub struct SourceSpan {
    pub start: u32,
    pub end: u32,
}

/// A PDDL construct this front end reads but does not implement. Never dropped silently.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[non_exhaustive]
pub enum Unsupported {
    Requirement,
    Disjunction,
    Implication,
    Quantifier,
    ConditionalEffect,
    ContinuousEffect,
    DerivedPredicate,
    Constraints,
    EitherType,
    ObjectFluent,
    NegatedConjunction,
    /// A preference outside the goal (precondition preferences).
    NonGoalPreference,
    AnonymousPreference,
    /// A `(not ...)` in `:init`: the initial state is closed-world.
    NegativeInit,
}

impl Unsupported {
    const fn what(self) -> &'static str {
        match self {
            Unsupported::Requirement => "requirement",
            Unsupported::Disjunction => "disjunction (or)",
            Unsupported::Implication => "implication (imply)",
            Unsupported::Quantifier => "quantifier (forall/exists)",
            Unsupported::ConditionalEffect => "conditional effect (when)",
            Unsupported::ContinuousEffect => "continuous effect (#t)",
            Unsupported::DerivedPredicate => "derived predicate",
            Unsupported::Constraints => "constraints section",
            Unsupported::EitherType => "either type",
            Unsupported::ObjectFluent => "object-valued function",
            Unsupported::NegatedConjunction => "negation of a compound condition",
            Unsupported::NonGoalPreference => "preference outside the goal",
            Unsupported::AnonymousPreference => "preference without a name",
            Unsupported::NegativeInit => "negative literal in :init",
        }
    }
}

/// What kind of name was declared twice or is missing.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum NameKind {
    Type,
    Object,
    Predicate,
    Function,
    Action,
    Variable,
    Preference,
}

impl NameKind {
    const fn what(self) -> &'static str {
        match self {
            NameKind::Type => "type",
            NameKind::Object => "object",
            NameKind::Predicate => "predicate",
            NameKind::Function => "function",
            NameKind::Action => "action",
            NameKind::Variable => "variable",
            NameKind::Preference => "preference",
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The input ended; `expected` says what was needed.
    UnexpectedEof {
        expected: &'static str,
    },
    /// The token at the span is not what the grammar allows here.
    Unexpected {
        expected: &'static str,
    },
    /// A requirement keyword that no PDDL version defines.
    UnknownRequirement,
    Unsupported(Unsupported),
    Undeclared(NameKind),
    Duplicate(NameKind),
    /// An atom or fluent with the wrong number of arguments.
    WrongArity {
        expected: u8,
        found: u8,
    },
    /// An argument whose type is not the declared parameter type (or a subtype of it).
    ArgumentType,
    /// A type that is its own ancestor.
    TypeCycle,
    Number(NumError),
    /// `?duration` outside a durative action.
    DurationOutsideAction,
    /// The problem names another domain than the one it is parsed against.
    DomainMismatch,
    /// Not a valid PDDL name (`[a-zA-Z][a-zA-Z0-9_-]*`).
    InvalidName,
    /// A fixed capacity ran out.
    Capacity(Limit),
    /// Text after the closing parenthesis of the definition.
    TrailingInput,
    /// A section or action keyword that may appear once appears again, or a fluent's initial value.
    Repeated,
    /// Something required is absent (`:duration` of a durative action, `:goal` of a problem).
    Missing(&'static str),
}

impl fmt::Display for ErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ErrorKind::UnexpectedEof { expected } => write!(f, "unexpected end of input, expected {expected}"),
            ErrorKind::Unexpected { expected } => write!(f, "expected {expected}"),
            ErrorKind::UnknownRequirement => f.write_str("unknown requirement"),
            ErrorKind::Unsupported(u) => write!(f, "unsupported: {}", u.what()),
            ErrorKind::Undeclared(k) => write!(f, "undeclared {}", k.what()),
            ErrorKind::Duplicate(k) => write!(f, "duplicate {}", k.what()),
            ErrorKind::WrongArity { expected, found } => write!(f, "expected {expected} arguments, given {found}"),
            ErrorKind::ArgumentType => f.write_str("argument of the wrong type"),
            ErrorKind::TypeCycle => f.write_str("type is its own ancestor"),
            ErrorKind::Number(e) => e.fmt(f),
            ErrorKind::DurationOutsideAction => f.write_str("?duration outside a durative action"),
            ErrorKind::DomainMismatch => f.write_str("problem is for another domain"),
            ErrorKind::InvalidName => f.write_str("invalid name"),
            ErrorKind::Capacity(limit) => write!(f, "capacity exceeded: {limit}"),
            ErrorKind::TrailingInput => f.write_str("text after the end of the definition"),
            ErrorKind::Repeated => f.write_str("given twice"),
            ErrorKind::Missing(what) => write!(f, "missing {what}"),
        }
    }
}

/// A PDDL error with the source range it is about.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct PddlError {
    pub kind: ErrorKind,
    pub span: SourceSpan,
}

impl PddlError {
    /// The source text the error points at (empty at end of input).
    pub fn text<'s>(&self, src: &'s str) -> &'s str {
        src.get(self.span.start as usize..self.span.end as usize).unwrap_or("")
    }
}

impl fmt::Display for PddlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.kind.fmt(f)
    }
}

/// 1-based line and column (in characters) of byte `offset` of `src`.
pub fn line_col(src: &str, offset: u32) -> (u32, u32) {
    let offset = (offset as usize).min(src.len());
    let before = src.get(..offset).unwrap_or(src);
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line = before.bytes().filter(|&b| b == b'\n').count() + 1;
    let col = before.get(line_start..).map_or(0, |s| s.chars().count()) + 1;
    (u32::try_from(line).unwrap_or(u32::MAX), u32::try_from(col).unwrap_or(u32::MAX))
}
