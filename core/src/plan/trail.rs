//! The search state with the actions that led to it from the initial state, each journalled as a
//! level of its own. Moving to another sequence of actions undoes down to the prefix both share and
//! applies the rest: a sibling of the last successor costs one undo and one application, and a
//! candidate of the local search replays only what follows the step it changes. The journal keeps the
//! newest levels that fit; going below them replays the prefix from the initial state.

use super::schedule::{Journal, NotApplicable, Placement, State};
use crate::limits::MAX_PLAN_STEPS;
use crate::task::{ActionId, Task};
use crate::time::Time;
use heapless::Vec;

/// An action as the search applies it: at its earliest start, or (late) after every happening so far,
/// so that the window it holds (a match lit) opens when a later action (the next fuse's mend) can use
/// it. One `u16`: the late bit above the ground action ids.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug, Default)]
pub struct Placing(u16);

const LATE: u16 = 0x8000;
const _: () = assert!(crate::limits::MAX_GROUND_ACTIONS <= LATE as usize);

impl Placing {
    pub const fn earliest(a: ActionId) -> Self {
        Placing(a.0 & !LATE)
    }

    pub const fn late(a: ActionId) -> Self {
        Placing(a.0 | LATE)
    }

    pub const fn action(self) -> ActionId {
        ActionId(self.0 & !LATE)
    }

    pub const fn is_late(self) -> bool {
        self.0 & LATE != 0
    }
}

/// Why an action was not applied.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Refused {
    NotApplicable(NotApplicable),
    /// The trail holds `MAX_PLAN_STEPS` actions already: longer than any plan of the profile.
    Full,
}

#[derive(Debug)]
pub struct Trail {
    state: State,
    journal: Journal,
    steps: Vec<(Placing, Placement), MAX_PLAN_STEPS>,
    /// Applications tried so far (wrapping): a measure of the work done on the trail.
    applications: u32,
}

impl Default for Trail {
    fn default() -> Self {
        Self::new()
    }
}

impl Trail {
    /// All zero bytes (the planner lives in zeroed memory); [`Trail::reset`] makes it a task's.
    pub const fn new() -> Self {
        Trail { state: State::new(), journal: Journal::new(), steps: Vec::new(), applications: 0 }
    }

    pub fn state(&self) -> &State {
        &self.state
    }

    /// The actions applied, oldest first, and where each was placed.
    pub fn steps(&self) -> &[(Placing, Placement)] {
        &self.steps
    }

    /// Applications tried so far (wrapping).
    pub fn applications(&self) -> u32 {
        self.applications
    }

    /// The initial state of `task`, no action applied.
    pub fn reset(&mut self, task: &Task) {
        self.state.reset(task);
        self.journal.clear();
        self.steps.clear();
    }

    /// Applies `p` as the newest step. Refused, the trail is unchanged.
    ///
    /// # Errors
    /// [`Refused`]: the action does not apply here, or the trail is full.
    pub fn push(&mut self, task: &Task, p: Placing) -> Result<Placement, Refused> {
        let placed = self.apply(task, p);
        // A refused application may have written before it failed (an end effect out of range).
        if matches!(placed, Err(Refused::NotApplicable(_))) && !self.state.undo(&mut self.journal) {
            self.rebuild(task, self.steps.len());
        }
        placed
    }

    /// [`Trail::push`] without the restoration of a refused application's writes.
    fn apply(&mut self, task: &Task, p: Placing) -> Result<Placement, Refused> {
        if self.steps.is_full() {
            return Err(Refused::Full);
        }
        self.applications = self.applications.wrapping_add(1);
        self.journal.begin(self.steps.len());
        let not_before = if p.is_late() { self.state.makespan() } else { Time::ZERO };
        let placement = self.state.apply_after(task, p.action(), not_before, &mut self.journal);
        let placement = placement.map_err(Refused::NotApplicable)?;
        let _ = self.steps.push((p, placement));
        Ok(placement)
    }

    /// Keeps the first `depth` steps: undone newest first, or replayed from the initial state when
    /// the journal no longer holds them.
    #[inline(always)] // on every move of the search and the local search (as the schedule's helpers)
    pub fn truncate(&mut self, task: &Task, depth: usize) {
        if depth >= self.steps.len() {
            return;
        }
        if depth < self.journal.floor() {
            return self.rebuild(task, depth);
        }
        while self.steps.len() > depth {
            if !self.state.undo(&mut self.journal) {
                return self.rebuild(task, depth);
            }
            self.steps.pop();
        }
    }

    /// Moves to the state `to` leads to from the initial state: the prefix shared with the trail is
    /// kept, the rest applied.
    ///
    /// # Errors
    /// [`Refused`] by a step of `to`; the trail then holds the steps before it.
    pub fn follow(&mut self, task: &Task, to: &[Placing]) -> Result<(), Refused> {
        let shared = self.steps.iter().zip(to).take_while(|((a, _), b)| a == *b).count();
        self.truncate(task, shared);
        for &p in to.get(shared..).unwrap_or_default() {
            self.push(task, p)?;
        }
        Ok(())
    }

    /// The first `depth` steps replayed from the initial state. Each applied there before, so each
    /// applies again (the schedule is deterministic); were one refused, the trail would be left at the
    /// initial state.
    fn rebuild(&mut self, task: &Task, depth: usize) {
        let mut steps = core::mem::take(&mut self.steps);
        steps.truncate(depth);
        self.reset(task);
        for (p, _) in steps {
            if self.apply(task, p).is_err() {
                self.reset(task);
                return;
            }
        }
    }
}
