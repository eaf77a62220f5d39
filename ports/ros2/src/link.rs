//! The controller's end of a functional layer on ROS 2, whole: a DDS participant and its node, the clock,
//! and a [`Ros2Device`] per timeline.

use crate::{Ros2Device, Ros2Error, Routes, SimClock, participant};
use gotcha_core::port::Device;
use gotcha_core::time::Time;
use ros2_client::{Context, Node};
use std::time::{Duration, Instant};

/// Every timeline's device, in the order asked for. Fields drop in order: the devices before the node and
/// the participant they publish through.
pub struct Ros2Link {
    devices: Vec<(String, Ros2Device)>,
    _node: Node,
    _context: Context,
}

impl Ros2Link {
    /// Joins DDS domain `domain` as node `/gotcha/controller`, with a device for each of `timelines` on its
    /// route.
    ///
    /// # Errors
    /// A timeline `routes` does not route, or a participant, topic, publisher or subscription that could
    /// not be made.
    pub fn connect(routes: &Routes, timelines: &[&str], domain: u16) -> Result<Ros2Link, Ros2Error> {
        let (context, mut node) = participant(domain, "controller")?;
        let clock = SimClock::new(&mut node)?;
        let mut devices = Vec::new();
        for &timeline in timelines {
            let route = routes.of(timeline)?;
            devices.push((timeline.to_string(), Ros2Device::new(&mut node, route, clock.clone())?));
        }
        Ok(Ros2Link { devices, _node: node, _context: context })
    }

    /// Waits, reading every device's state at `now`, until each node has reported once, for at most
    /// `limit`: a controller starts on what its functional layer reports, not on a default.
    ///
    /// # Errors
    /// The timelines whose node did not report within `limit`.
    pub fn wait_for_nodes(&mut self, now: Time, limit: Duration) -> Result<(), Vec<String>> {
        let started = Instant::now();
        loop {
            for (_, device) in &mut self.devices {
                device.state(now);
            }
            let silent: Vec<String> =
                self.devices.iter().filter(|(_, d)| !d.heard()).map(|(name, _)| name.clone()).collect();
            if silent.is_empty() {
                return Ok(());
            }
            if started.elapsed() >= limit {
                return Err(silent);
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// The devices, in the order of the timelines given to [`Ros2Link::connect`].
    pub fn devices(&mut self) -> Vec<&mut dyn Device> {
        self.devices.iter_mut().map(|(_, d)| d as &mut dyn Device).collect()
    }
}
