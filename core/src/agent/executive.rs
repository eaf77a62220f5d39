//! An executive reactor: owns one timeline (RobotBase, PTU, Camera, Communication), turns the tokens it
//! receives into functional-layer commands through a [`Device`], and publishes what the device reports.

use super::log::Feedback;
use super::{Context, Goal, GoalId, Reactor, ReactorError, TimelineId};
use crate::port::{Device, DeviceError};
use crate::value::Value;

/// The executive reactor of one timeline.
pub struct Executive<'a> {
    name: &'a str,
    device: &'a mut dyn Device,
    timeline: TimelineId,
    /// The token being executed, and whether the device was seen doing it.
    current: Option<(GoalId, Value, bool)>,
    /// A `Stop` or `Init` goal carried out, to report at the next synchronisation.
    stopped: Option<GoalId>,
}

/// The goal value that stops a device at once (`CLSTP`, a safe stop).
pub const STOP: &str = "Stop";
/// The goal value that brings a device back to its rest state, its failure cleared (`CINIT`).
pub const INIT: &str = "Init";

impl<'a> Executive<'a> {
    pub fn new(name: &'a str, device: &'a mut dyn Device) -> Self {
        Executive { name, device, timeline: TimelineId(0), current: None, stopped: None }
    }

    /// Stops the device at once (`CLSTP`, or the safe stop when autonomy is lowered).
    pub fn stop(&mut self, cx: &mut Context<'_>) {
        self.device.stop(cx.now);
        self.drop_current(cx);
    }

    /// The token under way is given up: the device was stopped or initialised.
    fn drop_current(&mut self, cx: &mut Context<'_>) {
        if let Some((goal, _, _)) = self.current.take() {
            cx.feedback(goal, Feedback::Dropped);
        }
    }
}

impl Reactor for Executive<'_> {
    fn handle_init(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
        self.timeline = cx.own(self.name)?;
        let state = self.device.state(cx.now);
        cx.observe(self.timeline, state)?;
        Ok(())
    }

    fn synchronize(&mut self, cx: &mut Context<'_>) -> Result<(), ReactorError> {
        let state = self.device.state(cx.now);
        cx.observe(self.timeline, state)?;
        if let Some(goal) = self.stopped.take() {
            cx.feedback(goal, Feedback::Achieved);
        }
        if let Some((goal, value, seen)) = &mut self.current {
            if state == *value {
                *seen = true;
            } else if *seen || state.is_failed() {
                let feedback = if state.is_failed() { Feedback::Failed } else { Feedback::Achieved };
                cx.feedback(*goal, feedback);
                self.current = None;
            }
        }
        Ok(())
    }

    fn handle_request(&mut self, cx: &mut Context<'_>, goal: &Goal) -> Result<(), ReactorError> {
        if goal.value.state.is(STOP) || goal.value.state.is(INIT) {
            if goal.value.state.is(INIT) {
                self.device.init(cx.now);
                self.drop_current(cx);
            } else {
                self.stop(cx);
            }
            self.stopped = Some(goal.id);
            return Ok(());
        }
        match self.current {
            Some((_, _, true)) => return Err(ReactorError::Busy),
            // Never seen running (a lost command): the new token replaces it.
            Some((old, _, false)) => {
                self.device.stop(cx.now);
                cx.feedback(old, Feedback::Dropped);
                self.current = None;
            }
            None => {}
        }
        self.device.command(&goal.value, cx.now).map_err(|e| match e {
            DeviceError::Busy => ReactorError::Busy,
            DeviceError::Unknown => ReactorError::BadValue,
            DeviceError::Fault => ReactorError::Platform,
        })?;
        self.current = Some((goal.id, goal.value, false));
        Ok(())
    }

    fn handle_recall(&mut self, cx: &mut Context<'_>, goal: GoalId) {
        if self.current.is_some_and(|(g, _, _)| g == goal) {
            self.stop(cx);
        }
    }
}
