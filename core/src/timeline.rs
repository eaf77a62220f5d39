//! Timelines and tokens: each step of a flexible plan becomes a token on the timeline of the reactor
//! that owns it, with its start, end and duration windows.
//!
//! Which action maps to which timeline and state is declared per domain in a small text (for the rover,
//! `domains/rover/timelines.txt`), parsed here without copying (names borrow the text):
//!
//! ```text
//! # action                       timeline       state          arguments shown (0-based)
//! camera_takingpicture           Camera         TakingPicture  1
//! ```
//!
//! One mapping a line: `ACTION TIMELINE STATE [ARG-INDEX ...]`, fields separated by blanks, `#` starting
//! a comment. Steps of actions the mapping does not name have no token.

use crate::flex::{FlexError, FlexiblePlan, StepWindow};
use crate::limits::{Limit, MAX_ARITY, MAX_PLAN_STEPS, MAX_TIMELINE_ENTRIES};
use crate::pddl::Domain;
use crate::pddl::ast::ObjectId;
use crate::plan::{Plan, Step};
use crate::stn::Stn;
use core::fmt;
use heapless::Vec;

/// Why a mapping could not be parsed or applied. Lines are 1-based.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[non_exhaustive]
pub enum TimelineError {
    /// A line with fewer than three fields.
    MissingField {
        line: u32,
    },
    /// An argument index that is not a number, or past the action's parameters.
    BadArgument {
        line: u32,
    },
    /// An action the domain does not have.
    UnknownAction {
        line: u32,
    },
    /// The same action mapped twice.
    Duplicate {
        line: u32,
    },
    LimitReached(Limit),
    Flex(FlexError),
}

impl From<FlexError> for TimelineError {
    fn from(e: FlexError) -> Self {
        TimelineError::Flex(e)
    }
}

impl fmt::Display for TimelineError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TimelineError::MissingField { line } => {
                write!(f, "line {line}: expected ACTION TIMELINE STATE [ARG-INDEX ...]")
            }
            TimelineError::BadArgument { line } => write!(f, "line {line}: bad argument index"),
            TimelineError::UnknownAction { line } => write!(f, "line {line}: the domain has no such action"),
            TimelineError::Duplicate { line } => write!(f, "line {line}: action mapped twice"),
            TimelineError::LimitReached(l) => write!(f, "capacity exceeded: {l}"),
            TimelineError::Flex(e) => write!(f, "{e}"),
        }
    }
}

/// One line of a mapping.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Entry<'s> {
    pub action: &'s str,
    pub timeline: &'s str,
    pub state: &'s str,
    /// The action's parameters shown as the state's arguments, 0-based.
    pub args: Vec<u8, MAX_ARITY>,
    /// The line it was declared on.
    pub line: u32,
}

/// A parsed mapping from actions to timelines and states.
#[derive(Clone, PartialEq, Eq, Debug, Default)]
pub struct Mapping<'s> {
    pub entries: Vec<Entry<'s>, MAX_TIMELINE_ENTRIES>,
}

impl<'s> Mapping<'s> {
    /// Parses a mapping text (see the module documentation).
    ///
    /// # Errors
    /// [`TimelineError`] naming the line, or [`Limit::TimelineEntries`].
    pub fn parse(text: &'s str) -> Result<Self, TimelineError> {
        let mut mapping = Mapping::default();
        for (n, raw) in text.lines().enumerate() {
            let line = u32::try_from(n + 1).unwrap_or(u32::MAX);
            let content = raw.split('#').next().unwrap_or_default();
            let mut fields = content.split_whitespace();
            let Some(action) = fields.next() else { continue };
            let (Some(timeline), Some(state)) = (fields.next(), fields.next()) else {
                return Err(TimelineError::MissingField { line });
            };
            let mut args = Vec::new();
            for field in fields {
                let index = field.parse::<u8>().map_err(|_| TimelineError::BadArgument { line })?;
                args.push(index).map_err(|_| TimelineError::LimitReached(Limit::Arity))?;
            }
            if mapping.find(action).is_some() {
                return Err(TimelineError::Duplicate { line });
            }
            let entry = Entry { action, timeline, state, args, line };
            mapping.entries.push(entry).map_err(|_| TimelineError::LimitReached(Limit::TimelineEntries))?;
        }
        Ok(mapping)
    }

    /// The mapping of an action, by name.
    pub fn find(&self, action: &str) -> Option<&Entry<'s>> {
        self.entries.iter().find(|e| e.action.eq_ignore_ascii_case(action))
    }

    /// Which line maps a plan step's action (its index in [`Mapping::entries`]) and the arguments the
    /// step shows; `None` for an action no timeline shows.
    ///
    /// # Errors
    /// [`TimelineError::BadArgument`] when the step has fewer arguments than its mapping shows.
    pub fn shown(
        &self,
        domain: &Domain<'_>,
        step: &Step,
    ) -> Result<Option<(u8, Vec<ObjectId, MAX_ARITY>)>, TimelineError> {
        let Some(name) = domain.actions.name(usize::from(step.action)) else { return Ok(None) };
        let Some(index) = self.entries.iter().position(|e| e.action.eq_ignore_ascii_case(name)) else {
            return Ok(None);
        };
        let Some(entry) = self.entries.get(index) else { return Ok(None) };
        let mut args = Vec::new();
        for &a in &entry.args {
            let o = step.args.get(usize::from(a)).ok_or(TimelineError::BadArgument { line: entry.line })?;
            args.push(*o).map_err(|_| TimelineError::LimitReached(Limit::Arity))?;
        }
        let index = u8::try_from(index).map_err(|_| TimelineError::LimitReached(Limit::TimelineEntries))?;
        Ok(Some((index, args)))
    }

    /// Checks every mapped action against `domain`: it exists, and shows only parameters it has.
    ///
    /// # Errors
    /// [`TimelineError::UnknownAction`], [`TimelineError::BadArgument`].
    pub fn check(&self, domain: &Domain<'_>) -> Result<(), TimelineError> {
        for e in &self.entries {
            let line = e.line;
            let index = domain.actions.find(e.action).ok_or(TimelineError::UnknownAction { line })?;
            let arity = domain.actions.get(index).map_or(0, |a| usize::from(a.params.len));
            if e.args.iter().any(|&i| usize::from(i) >= arity) {
                return Err(TimelineError::BadArgument { line });
            }
        }
        Ok(())
    }
}

/// One step of the plan on its timeline.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Token {
    /// The step's index in the plan (and the flexible plan).
    pub step: u16,
    /// Its mapping, an index of [`Mapping::entries`].
    pub entry: u8,
    /// The shown arguments.
    pub args: Vec<ObjectId, MAX_ARITY>,
    pub window: StepWindow,
}

/// Token storage: one per plan step at most.
pub type Tokens = Vec<Token, MAX_PLAN_STEPS>;

/// The tokens of `plan` (whose steps are those of `flexible`, in order) with windows read from `stn`,
/// sorted by timeline name, then earliest start, then step. `out` is cleared first.
///
/// # Errors
/// [`TimelineError::BadArgument`] when a step has fewer arguments than its mapping shows,
/// [`TimelineError::Flex`] when `plan` and `flexible` disagree.
pub fn tokens(
    mapping: &Mapping<'_>,
    domain: &Domain<'_>,
    plan: &Plan,
    flexible: &FlexiblePlan,
    stn: &Stn,
    out: &mut Tokens,
) -> Result<(), TimelineError> {
    out.clear();
    for (i, step) in plan.steps.iter().enumerate() {
        let Some((entry, args)) = mapping.shown(domain, step)? else { continue };
        let token = Token {
            step: u16::try_from(i).map_err(|_| TimelineError::LimitReached(Limit::PlanSteps))?,
            entry,
            args,
            window: flexible.window(stn, i)?,
        };
        out.push(token).map_err(|_| TimelineError::LimitReached(Limit::PlanSteps))?;
    }
    let timeline = |t: &Token| mapping.entries.get(usize::from(t.entry)).map_or("", |e| e.timeline);
    out.sort_unstable_by(|a, b| (timeline(a), a.window.start.0, a.step).cmp(&(timeline(b), b.window.start.0, b.step)));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const ROVER: &str = "# action  timeline  state  args\n\
        robotbase_goingto  RobotBase  GoingTo  2\n\
        \n\
        camera_takingpicture Camera TakingPicture 1 # the file\n\
        idle Base Idle\n";

    #[test]
    fn a_mapping_borrows_its_names_and_keeps_its_lines() {
        let m = Mapping::parse(ROVER).unwrap();
        assert_eq!(m.entries.len(), 3);
        let cam = m.find("CAMERA_TAKINGPICTURE").unwrap();
        assert_eq!((cam.timeline, cam.state, cam.args.as_slice(), cam.line), ("Camera", "TakingPicture", &[1][..], 4));
        assert_eq!(m.find("idle").unwrap().args.len(), 0);
        assert!(m.find("ptu_pointingat").is_none());
    }

    #[test]
    fn malformed_mappings_name_the_line() {
        assert_eq!(Mapping::parse("a T\n"), Err(TimelineError::MissingField { line: 1 }));
        assert_eq!(Mapping::parse("\na T S x\n"), Err(TimelineError::BadArgument { line: 2 }));
        assert_eq!(Mapping::parse("a T S\nA U V\n"), Err(TimelineError::Duplicate { line: 2 }));
        let many = "a T S 0 1 2 3 4 5 6 7 8\n";
        assert_eq!(Mapping::parse(many), Err(TimelineError::LimitReached(Limit::Arity)));
    }
}
