//! Plans as text: the IPC format that planners print and VAL reads.
//!
//! One step a line, `TIME: (ACTION ARG...) [DURATION]`; the duration may be left out for an
//! instantaneous (`:action`) step. `;` starts a comment, blank lines are skipped, names ignore ASCII case.
//! Other planners print times with more than 6 decimals (`0.0010000000`, `2.7272727272`): they are
//! rounded half away from zero to the microsecond here, because plan text is an observation, not a model
//! (a model number with more digits than [`Fixed`](crate::num::Fixed) holds is an error instead).

use super::{Plan, Step};
use crate::limits::Limit;
use crate::pddl::ast::ObjectId;
use crate::pddl::{Domain, Problem, SourceSpan};
use crate::time::{Duration, Time, UNITS_PER_SECOND};
use core::fmt;
use heapless::Vec;

/// Why a line of plan text was refused, and where.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct PlanTextError {
    /// 1-based line number.
    pub line: u32,
    /// The offending text, as a byte range of the whole plan text (see [`PlanTextError::text`]).
    pub span: SourceSpan,
    pub kind: PlanTextErrorKind,
}

/// What was wrong with a line.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[non_exhaustive]
pub enum PlanTextErrorKind {
    /// The line is not `TIME: (ACTION ARG...) [DURATION]`; the text says what was expected.
    Syntax(&'static str),
    /// A time or duration that is not a non-negative decimal within range.
    BadNumber,
    UnknownAction,
    UnknownObject,
    WrongArity {
        expected: u8,
        found: u8,
    },
    /// An argument whose type is not the parameter's (or a subtype of it).
    ArgumentType,
    /// A durative action without `[DURATION]`.
    MissingDuration,
    /// More steps than [`crate::limits::MAX_PLAN_STEPS`].
    Capacity(Limit),
}

impl fmt::Display for PlanTextErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlanTextErrorKind::Syntax(expected) => write!(f, "expected {expected}"),
            PlanTextErrorKind::BadNumber => f.write_str("not a non-negative decimal number of seconds"),
            PlanTextErrorKind::UnknownAction => f.write_str("unknown action"),
            PlanTextErrorKind::UnknownObject => f.write_str("unknown object"),
            PlanTextErrorKind::WrongArity { expected, found } => {
                write!(f, "expected {expected} arguments, given {found}")
            }
            PlanTextErrorKind::ArgumentType => f.write_str("argument of the wrong type"),
            PlanTextErrorKind::MissingDuration => f.write_str("durative action without [duration]"),
            PlanTextErrorKind::Capacity(limit) => write!(f, "too many steps: {limit}"),
        }
    }
}

impl fmt::Display for PlanTextError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.kind.fmt(f)
    }
}

impl PlanTextError {
    /// The plan text the error points at (empty at the end of a line).
    pub fn text<'t>(&self, plan_text: &'t str) -> &'t str {
        plan_text.get(self.span.start as usize..self.span.end as usize).unwrap_or("")
    }
}

impl Plan {
    /// Reads a plan in IPC format, resolving names against `domain` and `problem`.
    ///
    /// # Errors
    /// [`PlanTextError`] with the line and text of the first problem found.
    pub fn parse(text: &str, domain: &Domain<'_>, problem: &Problem<'_>) -> Result<Plan, PlanTextError> {
        let mut plan = Plan::new();
        plan.parse_into(text, domain, problem)?;
        Ok(plan)
    }

    /// [`Plan::parse`] into `self` (replacing its steps), for a plan that lives in static memory.
    ///
    /// # Errors
    /// [`PlanTextError`]; `self` then holds the steps of the lines before the failing one.
    pub fn parse_into(&mut self, text: &str, domain: &Domain<'_>, problem: &Problem<'_>) -> Result<(), PlanTextError> {
        self.steps.clear();
        let mut offset = 0usize;
        for (index, raw) in text.split('\n').enumerate() {
            let line = Line { text: raw, offset, number: u32::try_from(index + 1).unwrap_or(u32::MAX) };
            offset += raw.len() + 1;
            if let Some(step) = line.step(domain, problem)? {
                self.steps
                    .push(step)
                    .map_err(|_| line.error(0, raw.len(), PlanTextErrorKind::Capacity(Limit::PlanSteps)))?;
            }
        }
        Ok(())
    }
}

/// One line of plan text, with its position in the whole text.
struct Line<'t> {
    text: &'t str,
    offset: usize,
    number: u32,
}

impl<'t> Line<'t> {
    fn error(&self, start: usize, end: usize, kind: PlanTextErrorKind) -> PlanTextError {
        let at = |i: usize| u32::try_from(self.offset + i).unwrap_or(u32::MAX);
        PlanTextError { line: self.number, span: SourceSpan { start: at(start), end: at(end) }, kind }
    }

    /// The step this line describes, or `None` for a blank or comment line.
    fn step(&self, domain: &Domain<'_>, problem: &Problem<'_>) -> Result<Option<Step>, PlanTextError> {
        let body = self.text.split(';').next().unwrap_or("");
        let mut cur = Cursor { text: body, pos: 0 };
        cur.skip_space();
        if cur.at_end() {
            return Ok(None);
        }
        let (time_at, time) = cur.word(|b| b == b':');
        if time.is_empty() {
            return Err(self.error(cur.pos, cur.pos, PlanTextErrorKind::Syntax("'TIME:' before the action")));
        }
        let start = seconds(time).ok_or(self.error(time_at, time_at + time.len(), PlanTextErrorKind::BadNumber))?;
        cur.skip_space();
        if !cur.eat(b':') {
            return Err(self.error(cur.pos, cur.pos, PlanTextErrorKind::Syntax("':' after the time")));
        }
        cur.skip_space();
        if !cur.eat(b'(') {
            return Err(self.error(cur.pos, cur.pos, PlanTextErrorKind::Syntax("'(' before the action")));
        }
        cur.skip_space();
        let (name_at, name) = cur.word(is_delimiter);
        if name.is_empty() {
            return Err(self.error(cur.pos, cur.pos, PlanTextErrorKind::Syntax("action name")));
        }
        let action_index = domain.actions.find(name).ok_or(self.error(
            name_at,
            name_at + name.len(),
            PlanTextErrorKind::UnknownAction,
        ))?;
        let action = domain.actions.get(action_index).ok_or(self.error(
            name_at,
            name_at + name.len(),
            PlanTextErrorKind::UnknownAction,
        ))?;
        let params = action.params.of(&domain.params);
        let mut args: Vec<ObjectId, { crate::limits::MAX_ARITY }> = Vec::new();
        let mut found: usize = 0;
        // Each pass reads one argument or the closing parenthesis, so the line's length bounds the loop.
        for _ in 0..=body.len() {
            cur.skip_space();
            if cur.eat(b')') {
                break;
            }
            let (arg_at, arg) = cur.word(is_delimiter);
            if arg.is_empty() {
                return Err(self.error(cur.pos, cur.pos, PlanTextErrorKind::Syntax("argument or ')'")));
            }
            let span = (arg_at, arg_at + arg.len());
            let id =
                object(domain, problem, arg).ok_or(self.error(span.0, span.1, PlanTextErrorKind::UnknownObject))?;
            if let Some(param) = params.get(found) {
                if !domain.is_subtype(problem.object_type(domain, id), param.ty) {
                    return Err(self.error(span.0, span.1, PlanTextErrorKind::ArgumentType));
                }
                // `params` has at most MAX_ARITY entries, so this push cannot fail.
                let _ = args.push(id);
            }
            found += 1;
        }
        if found != params.len() {
            let expected = u8::try_from(params.len()).unwrap_or(u8::MAX);
            let found = u8::try_from(found).unwrap_or(u8::MAX);
            return Err(self.error(name_at, name_at + name.len(), PlanTextErrorKind::WrongArity { expected, found }));
        }
        cur.skip_space();
        let duration = if cur.eat(b'[') {
            cur.skip_space();
            let (dur_at, dur) = cur.word(|b| b == b']' || b.is_ascii_whitespace());
            let d = seconds(dur).ok_or(self.error(dur_at, dur_at + dur.len(), PlanTextErrorKind::BadNumber))?;
            cur.skip_space();
            if !cur.eat(b']') {
                return Err(self.error(cur.pos, cur.pos, PlanTextErrorKind::Syntax("']' after the duration")));
            }
            Some(d)
        } else {
            None
        };
        cur.skip_space();
        if !cur.at_end() {
            return Err(self.error(cur.pos, body.len(), PlanTextErrorKind::Syntax("end of line")));
        }
        let duration = match (action.durative, duration) {
            (true, Some(d)) => Duration(d),
            (true, None) => {
                return Err(self.error(name_at, name_at + name.len(), PlanTextErrorKind::MissingDuration));
            }
            // VAL ignores a duration given to an instantaneous action; so does this reader.
            (false, _) => Duration::ZERO,
        };
        let action = u8::try_from(action_index)
            .map_err(|_| self.error(name_at, name_at + name.len(), PlanTextErrorKind::UnknownAction))?;
        Ok(Some(Step { start: Time(start), duration, action, args }))
    }
}

fn is_delimiter(b: u8) -> bool {
    b.is_ascii_whitespace() || matches!(b, b'(' | b')' | b'[' | b']')
}

/// A position in one line's text.
struct Cursor<'t> {
    text: &'t str,
    pos: usize,
}

impl<'t> Cursor<'t> {
    fn at_end(&self) -> bool {
        self.pos >= self.text.len()
    }

    fn peek(&self) -> Option<u8> {
        self.text.as_bytes().get(self.pos).copied()
    }

    fn skip_space(&mut self) {
        while self.peek().is_some_and(|b| b.is_ascii_whitespace()) {
            self.pos += 1;
        }
    }

    fn eat(&mut self, b: u8) -> bool {
        let hit = self.peek() == Some(b);
        if hit {
            self.pos += 1;
        }
        hit
    }

    /// The run of bytes from here up to a whitespace or a byte `stop` accepts, and where it starts.
    fn word(&mut self, stop: impl Fn(u8) -> bool) -> (usize, &'t str) {
        let start = self.pos;
        while self.peek().is_some_and(|b| !b.is_ascii_whitespace() && !stop(b)) {
            self.pos += 1;
        }
        // Both ends sit at ASCII bytes or the end of the text, so they are char boundaries.
        (start, self.text.get(start..self.pos).unwrap_or(""))
    }
}

/// The object (problem object or domain constant) named `name`, ignoring ASCII case.
fn object(domain: &Domain<'_>, problem: &Problem<'_>, name: &str) -> Option<ObjectId> {
    if let Some(i) = problem.objects.find(name) {
        return u16::try_from(i).ok().and_then(|i| i.checked_add(problem.first_object)).map(ObjectId);
    }
    domain.constants.find(name).and_then(|i| u16::try_from(i).ok()).map(ObjectId)
}

/// Microseconds in `text`, a non-negative decimal (`12`, `0.5`, `.5`, `5.`, `+1.25`), rounded half away
/// from zero to the microsecond; `None` if malformed or beyond the range of [`Time`].
fn seconds(text: &str) -> Option<i64> {
    let body = text.strip_prefix('+').unwrap_or(text);
    let (int, frac) = body.split_once('.').unwrap_or((body, ""));
    if (int.is_empty() && frac.is_empty()) || !int.bytes().chain(frac.bytes()).all(|b| b.is_ascii_digit()) {
        return None;
    }
    let mut units: i64 = 0;
    for b in int.bytes() {
        units = units.checked_mul(10)?.checked_add(i64::from(b - b'0'))?;
    }
    units = units.checked_mul(UNITS_PER_SECOND)?;
    let mut scale = UNITS_PER_SECOND;
    let mut digits = frac.bytes();
    for b in digits.by_ref().take(6) {
        scale /= 10;
        units += i64::from(b - b'0') * scale;
    }
    // The seventh decimal alone decides rounding half away from zero (the value is non-negative).
    if digits.next().is_some_and(|b| b >= b'5') {
        units = units.checked_add(1)?;
    }
    Some(units)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_round_half_away_to_the_microsecond() {
        assert_eq!(seconds("0.000"), Some(0));
        assert_eq!(seconds("90"), Some(90_000_000));
        assert_eq!(seconds("2.727273"), Some(2_727_273));
        assert_eq!(seconds("2.7272727272"), Some(2_727_273));
        assert_eq!(seconds("2.7272724999"), Some(2_727_272));
        assert_eq!(seconds("0.0000005"), Some(1));
        assert_eq!(seconds(".5"), Some(500_000));
        assert_eq!(seconds("5."), Some(5_000_000));
        assert_eq!(seconds("+1.25"), Some(1_250_000));
        assert_eq!(seconds("-1"), None);
        assert_eq!(seconds("1e3"), None);
        assert_eq!(seconds("."), None);
        assert_eq!(seconds(""), None);
        assert_eq!(seconds("99999999999999"), None);
    }
}
