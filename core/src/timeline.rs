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
//! One mapping a line: `ACTION TIMELINE STATE [ARG-INDEX ...] [late=P%+Ss]`, fields separated by blanks,
//! `#` starting a comment. Steps of actions the mapping does not name have no token.
//!
//! `late=` is how much longer than planned a step of the action may run on board before its end counts
//! as a missed bound: P percent of its planned duration plus S seconds (`late=50%+10s`, `late=15s`,
//! `late=20%`; none by default). The real functional layer is slower or faster than the planner's
//! models; the flexible plan's duration bound grows by this tolerance (the plan itself is unchanged), so
//! a late drive is awaited and what follows it waits too.

use crate::flex::{FlexError, FlexiblePlan, StepWindow};
use crate::limits::{Limit, MAX_ARITY, MAX_PLAN_STEPS, MAX_TIMELINE_ENTRIES};
use crate::pddl::Domain;
use crate::pddl::ast::ObjectId;
use crate::plan::{Plan, Step};
use crate::stn::Stn;
use crate::time::{Duration, UNITS_PER_SECOND};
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
    /// A `late=` field that is not `P%`, `Ss` or `P%+Ss`.
    BadTolerance {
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
            TimelineError::BadTolerance { line } => {
                write!(f, "line {line}: expected late=P%, late=Ss or late=P%+Ss (whole numbers)")
            }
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
    /// How much longer than planned its steps may run.
    pub late: Tolerance,
    /// The line it was declared on.
    pub line: u32,
}

/// How much longer than planned a step may run: `percent` of its planned duration plus `seconds`.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub struct Tolerance {
    pub percent: u16,
    pub seconds: u16,
}

impl Tolerance {
    /// `50%+10s`, `15s`, `20%`.
    fn parse(text: &str) -> Option<Tolerance> {
        let (percent, seconds) = match text.split_once('+') {
            Some((p, s)) => (Some(p), Some(s)),
            None if text.ends_with('%') => (Some(text), None),
            None => (None, Some(text)),
        };
        let number = |t: Option<&str>, unit: char| t.map_or(Some(0), |t| t.strip_suffix(unit)?.parse::<u16>().ok());
        Some(Tolerance { percent: number(percent, '%')?, seconds: number(seconds, 's')? })
    }

    /// The extra time a step planned to take `planned` may run.
    pub fn of(self, planned: Duration) -> Duration {
        let share = planned.0.saturating_mul(i64::from(self.percent)) / 100;
        Duration(share.saturating_add(i64::from(self.seconds).saturating_mul(UNITS_PER_SECOND)))
    }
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
            let (mut args, mut late) = (Vec::new(), Tolerance::default());
            for field in fields {
                if let Some(t) = field.strip_prefix("late=") {
                    late = Tolerance::parse(t).ok_or(TimelineError::BadTolerance { line })?;
                    continue;
                }
                let index = field.parse::<u8>().map_err(|_| TimelineError::BadArgument { line })?;
                args.push(index).map_err(|_| TimelineError::LimitReached(Limit::Arity))?;
            }
            if mapping.find(action).is_some() {
                return Err(TimelineError::Duplicate { line });
            }
            let entry = Entry { action, timeline, state, args, late, line };
            mapping.entries.push(entry).map_err(|_| TimelineError::LimitReached(Limit::TimelineEntries))?;
        }
        Ok(mapping)
    }

    /// How much longer than planned `step` may run on board (its action's `late=`).
    pub fn late(&self, domain: &Domain<'_>, step: &Step) -> Duration {
        let entry = domain.actions.name(usize::from(step.action)).and_then(|name| self.find(name));
        entry.map_or(Duration::ZERO, |e| e.late.of(step.duration))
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
    extern crate std;
    use super::*;

    const ROVER: &str = "# action  timeline  state  args\n\
        robotbase_goingto  RobotBase  GoingTo  2\n\
        \n\
        camera_takingpicture Camera TakingPicture 1 # the file\n\
        idle Base Idle\n";

    #[test]
    fn a_tolerance_is_a_share_of_the_planned_duration_plus_seconds() {
        let m = Mapping::parse("go Base GoingTo 2 late=50%+10s\nlook PTU At late=15s\nshot Camera Shot 1 late=20%\n")
            .unwrap();
        let s = |n: i64| Duration(n * UNITS_PER_SECOND);
        let late: std::vec::Vec<Duration> = m.entries.iter().map(|e| e.late.of(s(70))).collect();
        assert_eq!(late, [s(45), s(15), s(14)]);
        assert_eq!(m.entries[0].args.as_slice(), [2], "the argument indices around it stay");
        assert_eq!(Mapping::parse(ROVER).unwrap().entries[0].late, Tolerance::default());
        for bad in ["late=", "late=10", "late=%", "late=5%+", "late=+5s", "late=1.5s", "late=-5s", "late=5s+5%"] {
            let text = std::format!("go Base GoingTo {bad}\n");
            assert_eq!(Mapping::parse(&text), Err(TimelineError::BadTolerance { line: 1 }), "{bad}");
        }
    }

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
