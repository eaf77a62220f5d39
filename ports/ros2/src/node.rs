//! The functional layer's side: any [`Device`] served on its route's topics.

use crate::{CLOCK, Clock, INIT, Kind, Ros2Error, Route, STOP, error, topic};
use gotcha_core::port::Device;
use gotcha_core::time::Time;
use gotcha_core::value::Value;
use ros2_client::{Node, Publisher, Subscription};

/// Serves `device`: runs the commands that arrive at the controller's latest time, and reports the
/// device's state on every change, and after every command (the controller waits for that report).
/// The device is asked its state once per controller tick and after each command, as an executive
/// would ask it.
pub struct DeviceNode<'d> {
    device: &'d mut dyn Device,
    commands: Subscription<String>,
    clock: Subscription<Clock>,
    states: Publisher<String>,
    now: Option<Time>,
    reported: Option<String>,
}

impl<'d> DeviceNode<'d> {
    /// # Errors
    /// A topic, publisher or subscription could not be made.
    pub fn new(node: &mut Node, route: &Route, device: &'d mut dyn Device) -> Result<DeviceNode<'d>, Ros2Error> {
        let commands = topic(node, &route.command, Kind::Command)?;
        let states = topic(node, &route.state, Kind::State)?;
        let clock = topic(node, CLOCK, Kind::Clock)?;
        Ok(DeviceNode {
            device,
            commands: node.create_subscription(&commands, None).map_err(|e| error("command subscription", e))?,
            clock: node.create_subscription(&clock, None).map_err(|e| error("clock subscription", e))?,
            states: node.create_publisher(&states, None).map_err(|e| error("state publisher", e))?,
            now: None,
            reported: None,
        })
    }

    /// Handles what arrived since the last call; returns at once. Nothing runs before the
    /// controller's first clock tick: the device's time is the controller's.
    pub fn spin_once(&mut self) {
        let mut advanced = false;
        while let Ok(Some((clock, _))) = self.clock.take() {
            let t = clock.time();
            if self.now.is_none_or(|now| t > now) {
                self.now = Some(t);
                advanced = true;
            }
        }
        let Some(now) = self.now else { return };
        if advanced {
            self.report(now, false);
        }
        while let Ok(Some((text, _))) = self.commands.take() {
            match text.as_str() {
                STOP => self.device.stop(now),
                INIT => self.device.init(now),
                text => {
                    if let Ok(value) = Value::parse(text) {
                        // A refused command is answered by the unchanged state.
                        let _ = self.device.command(&value, now);
                    }
                }
            }
            self.report(now, true);
        }
    }

    fn report(&mut self, now: Time, always: bool) {
        let state = self.device.state(now).to_string();
        if (always || self.reported.as_deref() != Some(state.as_str())) && self.states.publish(state.clone()).is_ok() {
            self.reported = Some(state);
        }
    }
}
