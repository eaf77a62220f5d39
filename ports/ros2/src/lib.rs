//! The functional layer over ROS 2: each executive timeline reaches the node that runs its device through
//! two topics, named in `domains/rover/ros2.txt` ([`Routes`]). On the controller's side a [`Ros2Device`]
//! is the timeline's [`port::Device`](gotcha_core::port::Device) ([`Ros2Link`]: one per timeline); on the
//! functional layer's side a [`Ros2Host`] serves any `Device`s (the simulated rover's, a driver's) on the
//! same topics. The controller is the clock: [`SimClock`] publishes its time on `/clock` as ROS 2
//! simulations do.
//!
//! Wire: commands and states are `std_msgs/msg/String` (the timelines' values are symbols:
//! `GoingTo(w4-5)`, `At(w4-5)`), the clock `rosgraph_msgs/msg/Clock`, DDS topics `rt/...`; ROS 2 nodes
//! written against any DDS implementation interoperate (Eclipse Cyclone DDS was tried, both ways).
//!
//! QoS: states and the clock are reliable and transient-local with a depth of one, so a node that joins
//! late or restarts is seen at once in its last state, and learns the controller's time at once;
//! commands are reliable and volatile (a command sent to a node that is not there is lost, and the
//! executive sees the activity run past its bound).

mod device;
mod link;
mod node;
mod routes;

pub use device::{Ros2Device, SimClock};
pub use link::Ros2Link;
pub use node::Ros2Host;
pub use routes::{Route, Routes, RoutesError};

use gotcha_core::time::Time;
use ros2_client::dds::rustdds::Topic;
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, QosProfile};
use serde::{Deserialize, Serialize};

/// The command that stops what a device runs (`Device::stop`, the E1 command of the same name).
pub const STOP: &str = "CLSTP";
/// The command that returns a device to its rest state (`Device::init`).
pub const INIT: &str = "CINIT";

/// Why a ROS 2 entity could not be made.
#[derive(Debug)]
pub struct Ros2Error(pub String);

impl core::fmt::Display for Ros2Error {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "ROS 2: {}", self.0)
    }
}

impl std::error::Error for Ros2Error {}

fn error(what: &str, e: impl core::fmt::Debug) -> Ros2Error {
    Ros2Error(format!("{what}: {e:?}"))
}

impl Routes {
    /// The route of `timeline`, which a link or a host cannot do without.
    fn of(&self, timeline: &str) -> Result<&Route, Ros2Error> {
        self.get(timeline).ok_or_else(|| Ros2Error(format!("no route for timeline {timeline}")))
    }
}

/// A participant in DDS domain `domain` and its node `/gotcha/<name>`.
fn participant(domain: u16, name: &str) -> Result<(Context, Node), Ros2Error> {
    let context = Context::with_options(ContextOptions::new().domain_id(domain))
        .map_err(|e| error(&format!("DDS domain {domain}"), e))?;
    let name = NodeName::new("/gotcha", name).map_err(|e| error("node name", e))?;
    let node = context.new_node(name, NodeOptions::new()).map_err(|e| error("node", e))?;
    Ok((context, node))
}

/// `rosgraph_msgs/msg/Clock`.
#[derive(Clone, Copy, Serialize, Deserialize, Debug)]
struct Clock {
    clock: Stamp,
}

/// `builtin_interfaces/msg/Time`.
#[derive(Clone, Copy, Serialize, Deserialize, Debug)]
struct Stamp {
    sec: i32,
    nanosec: u32,
}

impl Clock {
    fn at(t: Time) -> Clock {
        let (sec, micros) = (t.0.div_euclid(1_000_000), t.0.rem_euclid(1_000_000));
        Clock { clock: Stamp { sec: i32::try_from(sec).unwrap_or(i32::MAX), nanosec: (micros * 1000) as u32 } }
    }

    fn time(self) -> Time {
        Time(i64::from(self.clock.sec) * 1_000_000 + i64::from(self.clock.nanosec / 1000))
    }
}

/// The QoS of a kind of topic.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    Command,
    State,
    Clock,
}

fn qos(kind: Kind) -> QosProfile {
    let profile = QosProfile::publisher_default().reliability_reliable(WhenFull::DEFAULT);
    match kind {
        Kind::Command => profile.durability(Durability::Volatile).history(History::KeepLast { depth: 8 }),
        Kind::State => profile.durability(Durability::TransientLocal).history(History::KeepLast { depth: 1 }),
        // Transient-local: a node that joins between two ticks learns the time at once.
        Kind::Clock => profile.durability(Durability::TransientLocal).history(History::KeepLast { depth: 1 }),
    }
}

/// The topic of ROS 2 name `name` (`/gotcha/ptu/state`) carrying `kind`.
fn topic(node: &Node, name: &str, kind: Kind) -> Result<Topic, Ros2Error> {
    let name = Name::parse(name).map_err(|e| error(name, e))?;
    let type_name = match kind {
        Kind::Command | Kind::State => MessageTypeName::new("std_msgs", "String"),
        Kind::Clock => MessageTypeName::new("rosgraph_msgs", "Clock"),
    };
    node.create_topic(&name, type_name, &qos(kind)).map_err(|e| error("topic", e))
}

/// The simulated time's topic.
const CLOCK: &str = "/clock";
