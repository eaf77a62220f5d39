//! The functional layer's side: any [`Device`] served on its route's topics.

use crate::{CLOCK, Clock, INIT, Kind, Ros2Error, Route, Routes, STOP, error, participant, topic};
use gotcha_core::port::Device;
use gotcha_core::time::Time;
use gotcha_core::value::Value;
use ros2_client::{Context, Node, Publisher, Subscription};

/// Serves `device`: runs the commands that arrive at the controller's latest time, and reports the
/// device's state on every change, and after every command (the controller waits for that report).
/// The device is asked its state once per controller tick and after each command, as an executive
/// would ask it.
struct DeviceNode<'d> {
    device: &'d mut dyn Device,
    commands: Subscription<String>,
    states: Publisher<String>,
    reported: Option<String>,
}

impl<'d> DeviceNode<'d> {
    fn new(node: &mut Node, route: &Route, device: &'d mut dyn Device) -> Result<DeviceNode<'d>, Ros2Error> {
        let commands = topic(node, &route.command, Kind::Command)?;
        let states = topic(node, &route.state, Kind::State)?;
        Ok(DeviceNode {
            device,
            commands: node.create_subscription(&commands, None).map_err(|e| error("command subscription", e))?,
            states: node.create_publisher(&states, None).map_err(|e| error("state publisher", e))?,
            reported: None,
        })
    }

    /// At the controller's time `now`, `ticked` if it moved since the last call: the state if it
    /// changed, then the commands that arrived, each answered.
    fn spin(&mut self, now: Time, ticked: bool) {
        if ticked {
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

/// The functional layer's end, whole: a DDS participant and its node serving devices, each on its
/// timeline's route, in the controller's time (`/clock`). Fields drop in order: the device nodes and
/// the clock before the node and the participant.
pub struct Ros2Host<'d> {
    nodes: Vec<DeviceNode<'d>>,
    clock: Subscription<Clock>,
    now: Option<Time>,
    _node: Node,
    _context: Context,
}

impl<'d> Ros2Host<'d> {
    /// Joins DDS domain `domain` as node `/gotcha/<name>`, serving each `(timeline, device)`.
    ///
    /// # Errors
    /// A timeline `routes` does not route, or a participant, topic, publisher or subscription that could
    /// not be made.
    pub fn serve(
        routes: &Routes,
        devices: Vec<(&str, &'d mut dyn Device)>,
        domain: u16,
        name: &str,
    ) -> Result<Ros2Host<'d>, Ros2Error> {
        let (context, mut node) = participant(domain, name)?;
        let clock = topic(&node, CLOCK, Kind::Clock)?;
        let clock = node.create_subscription(&clock, None).map_err(|e| error("clock subscription", e))?;
        let mut nodes = Vec::new();
        for (timeline, device) in devices {
            let route = routes.of(timeline)?;
            nodes.push(DeviceNode::new(&mut node, route, device)?);
        }
        Ok(Ros2Host { nodes, clock, now: None, _node: node, _context: context })
    }

    /// Handles what arrived since the last call and returns at once, with the controller's latest
    /// time. Nothing runs before the controller's first clock tick: the devices' time is the
    /// controller's. A clock that goes back is another controller run started: `restarted` is called
    /// with its time before anything of that run is handled.
    pub fn spin_once(&mut self, restarted: &mut dyn FnMut(Time)) -> Option<Time> {
        let mut ticked = false;
        while let Ok(Some((clock, _))) = self.clock.take() {
            let t = clock.time();
            if self.now.is_some_and(|now| t < now) {
                restarted(t);
            }
            ticked |= self.now != Some(t);
            self.now = Some(t);
        }
        let now = self.now?;
        for node in &mut self.nodes {
            node.spin(now, ticked);
        }
        Some(now)
    }
}
