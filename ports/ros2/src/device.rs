//! The controller's side: a timeline's device is a node somewhere on the ROS 2 graph.

use crate::{CLOCK, Clock, INIT, Kind, Ros2Error, Route, STOP, error, topic};
use gotcha_core::port::{Device, DeviceError};
use gotcha_core::time::Time;
use gotcha_core::value::Value;
use ros2_client::{Node, Publisher, Subscription};
use std::cell::Cell;
use std::collections::VecDeque;
use std::rc::Rc;

/// The controller's time on `/clock`, shared by its devices: published once each time it advances.
pub struct SimClock {
    publisher: Publisher<Clock>,
    last: Cell<Option<Time>>,
}

impl SimClock {
    /// # Errors
    /// The topic or publisher could not be made.
    pub fn new(node: &mut Node) -> Result<Rc<SimClock>, Ros2Error> {
        let topic = topic(node, CLOCK, Kind::Clock)?;
        let publisher = node.create_publisher(&topic, None).map_err(|e| error("clock publisher", e))?;
        Ok(Rc::new(SimClock { publisher, last: Cell::new(None) }))
    }

    /// Publishes `now` unless it is no later than the last time published (a publish that fails is
    /// tried again at the next call).
    pub fn tick(&self, now: Time) {
        if self.last.get().is_some_and(|t| t >= now) {
            return;
        }
        if self.publisher.publish(Clock::at(now)).is_ok() {
            self.last.set(Some(now));
        }
    }
}

/// Reports a [`Ros2Device`] keeps until the executive reads them.
const MAX_UNREAD: usize = 16;

/// A timeline's [`Device`] over its route: commands go out on the command topic; what the node
/// reports on the state topic comes back, one report per call of [`Device::state`] (the executive
/// sees each of them, a zero-time activity too), and until the node's first report after a command,
/// the activity commanded. A node that never answers therefore shows the activity running past its
/// bound, which the Planning Reactor meets as any late step: a re-plan.
pub struct Ros2Device {
    commands: Publisher<String>,
    states: Subscription<String>,
    clock: Rc<SimClock>,
    /// Reports received and not yet shown.
    received: VecDeque<Value>,
    /// The activity commanded, until the node reports again.
    pending: Option<Value>,
    /// The last report shown; none before the node's first.
    shown: Option<Value>,
}

impl Ros2Device {
    /// # Errors
    /// A topic, publisher or subscription could not be made.
    pub fn new(node: &mut Node, route: &Route, clock: Rc<SimClock>) -> Result<Ros2Device, Ros2Error> {
        let commands = topic(node, &route.command, Kind::Command)?;
        let states = topic(node, &route.state, Kind::State)?;
        Ok(Ros2Device {
            commands: node.create_publisher(&commands, None).map_err(|e| error("command publisher", e))?,
            states: node.create_subscription(&states, None).map_err(|e| error("state subscription", e))?,
            clock,
            received: VecDeque::new(),
            pending: None,
            shown: None,
        })
    }

    /// Whether the node has reported at least once (its state has been read since).
    pub fn heard(&self) -> bool {
        self.shown.is_some()
    }

    fn send(&mut self, text: String, now: Time) -> Result<(), DeviceError> {
        self.clock.tick(now);
        self.drain();
        self.commands.publish(text).map_err(|_| DeviceError::Fault)
    }

    /// Moves the reports that arrived into `received` (a report that does not parse is dropped: the
    /// node broke the interface, and the executive keeps the last state it saw).
    fn drain(&mut self) {
        while let Ok(Some((text, _))) = self.states.take() {
            if let Ok(value) = Value::parse(&text) {
                // A node that reports faster than the controller reads loses its oldest reports.
                if self.received.len() == MAX_UNREAD {
                    self.received.pop_front();
                }
                self.received.push_back(value);
            }
        }
    }
}

impl Device for Ros2Device {
    fn command(&mut self, value: &Value, now: Time) -> Result<(), DeviceError> {
        self.send(value.to_string(), now)?;
        // What the node reported before it had the command is no longer news.
        self.received.clear();
        self.pending = Some(*value);
        Ok(())
    }

    fn stop(&mut self, now: Time) {
        let _ = self.send(STOP.to_string(), now);
        self.pending = None;
    }

    fn init(&mut self, now: Time) {
        let _ = self.send(INIT.to_string(), now);
        self.pending = None;
    }

    fn state(&mut self, now: Time) -> Value {
        self.clock.tick(now);
        self.drain();
        if let Some(report) = self.received.pop_front() {
            self.pending = None;
            self.shown = Some(report);
        }
        self.pending.or(self.shown).unwrap_or_default()
    }
}
