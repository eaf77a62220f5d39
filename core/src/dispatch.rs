//! Dispatching a flexible plan: which steps must start now, and what observed starts and ends do to
//! the windows of the rest.
//!
//! An observation tightens its point to the observed instant (`Stn::tighten`, O(n^2)). One outside its
//! window is refused with [`DispatchError::Violated`] and the network is left as it was: that is the
//! Planning Reactor's cue to re-plan. A bound that passes without its observation is a missed bound
//! ([`Dispatcher::missed`]), the other cue.

use crate::flex::{FlexError, FlexiblePlan};
use crate::limits::MAX_PLAN_STEPS;
use crate::stn::{Stn, StnError};
use crate::time::{Duration, Time};
use heapless::Vec;

/// Which happening of a step.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Happening {
    Start,
    End,
}

/// Where a step is in its execution.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Status {
    Pending,
    Started(Time),
    Ended(Time),
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[non_exhaustive]
pub enum DispatchError {
    /// The observation falls outside the happening's window `(earliest, latest)`; nothing changed.
    Violated {
        step: usize,
        happening: Happening,
        window: (Time, Time),
    },
    /// A start observed twice, an end before its start, or an unknown step.
    OutOfOrder {
        step: usize,
    },
    Flex(FlexError),
    Stn(StnError),
}

impl From<FlexError> for DispatchError {
    fn from(e: FlexError) -> Self {
        DispatchError::Flex(e)
    }
}

impl From<StnError> for DispatchError {
    fn from(e: StnError) -> Self {
        DispatchError::Stn(e)
    }
}

/// Steps, by index in the plan.
pub type Steps = Vec<u16, MAX_PLAN_STEPS>;

/// The execution status of each step of one flexible plan.
#[derive(Clone, PartialEq, Eq, Debug, Default)]
pub struct Dispatcher {
    status: Vec<Status, MAX_PLAN_STEPS>,
}

impl Dispatcher {
    /// Every step of `plan` pending.
    pub fn new(plan: &FlexiblePlan) -> Self {
        Dispatcher { status: plan.steps.iter().map(|_| Status::Pending).collect() }
    }

    pub fn status(&self, step: usize) -> Option<Status> {
        self.status.get(step).copied()
    }

    /// The pending steps whose start window is open at `now`: what must be dispatched this tick.
    ///
    /// # Errors
    /// `stn` is not this plan's network.
    pub fn due(&self, plan: &FlexiblePlan, stn: &Stn, now: Time) -> Result<Steps, DispatchError> {
        let mut out = Steps::new();
        for (i, s) in self.status.iter().enumerate() {
            let w = plan.window(stn, i)?;
            if *s == Status::Pending && w.start.0 <= now && now <= w.start.1 {
                let _ = out.push(i as u16); // `out` holds as many as the plan has steps
            }
        }
        Ok(out)
    }

    /// The happenings whose latest time has passed at `now` without being observed.
    ///
    /// # Errors
    /// `stn` is not this plan's network.
    pub fn missed(
        &self,
        plan: &FlexiblePlan,
        stn: &Stn,
        now: Time,
    ) -> Result<Vec<(u16, Happening), MAX_PLAN_STEPS>, DispatchError> {
        let mut out = Vec::new();
        for (i, s) in self.status.iter().enumerate() {
            let w = plan.window(stn, i)?;
            let late = match s {
                Status::Pending if now > w.start.1 => Some(Happening::Start),
                Status::Started(_) if now > w.end.1 => Some(Happening::End),
                _ => None,
            };
            if let Some(h) = late {
                let _ = out.push((i as u16, h));
            }
        }
        Ok(out)
    }

    /// Records that `step` started at `at`, and returns the other steps whose windows moved.
    ///
    /// # Errors
    /// [`DispatchError::Violated`] (nothing changed) or [`DispatchError::OutOfOrder`].
    pub fn observe_start(
        &mut self,
        plan: &FlexiblePlan,
        stn: &mut Stn,
        step: usize,
        at: Time,
    ) -> Result<Steps, DispatchError> {
        match self.status.get(step) {
            Some(Status::Pending) => {}
            _ => return Err(DispatchError::OutOfOrder { step }),
        }
        self.observe(plan, stn, step, Happening::Start, at)
    }

    /// Records that `step` ended at `at`, and returns the other steps whose windows moved.
    ///
    /// # Errors
    /// [`DispatchError::Violated`] (nothing changed) or [`DispatchError::OutOfOrder`].
    pub fn observe_end(
        &mut self,
        plan: &FlexiblePlan,
        stn: &mut Stn,
        step: usize,
        at: Time,
    ) -> Result<Steps, DispatchError> {
        let started = match self.status.get(step) {
            Some(&Status::Started(t)) => t,
            _ => return Err(DispatchError::OutOfOrder { step }),
        };
        if at < started {
            return Err(DispatchError::OutOfOrder { step });
        }
        self.observe(plan, stn, step, Happening::End, at)
    }

    /// Tightens the happening's point to `at` and records the step's new status.
    fn observe(
        &mut self,
        plan: &FlexiblePlan,
        stn: &mut Stn,
        step: usize,
        h: Happening,
        at: Time,
    ) -> Result<Steps, DispatchError> {
        let w = plan.window(stn, step)?;
        let window = if h == Happening::Start { w.start } else { w.end };
        if at < window.0 || at > window.1 {
            return Err(DispatchError::Violated { step, happening: h, window });
        }
        let points = plan.points(step)?;
        let point = if h == Happening::Start { points.start } else { points.end };
        let offset = Duration(at.0);
        let tightened = stn.tighten(crate::stn::Point::ORIGIN, point, offset, offset).map_err(|e| match e {
            StnError::Inconsistent { .. } => DispatchError::Violated { step, happening: h, window },
            other => DispatchError::Stn(other),
        })?;
        if let Some(s) = self.status.get_mut(step) {
            *s = if h == Happening::Start { Status::Started(at) } else { Status::Ended(at) };
        }
        let mut moved = Steps::new();
        for (i, p) in plan.steps.iter().enumerate() {
            if i != step && (tightened.moved.contains(p.start) || tightened.moved.contains(p.end)) {
                let _ = moved.push(i as u16);
            }
        }
        Ok(moved)
    }
}
