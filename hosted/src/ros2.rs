//! Missions across ROS 2 (`gotcha run --ros2`, `gotcha sim-node`): the controller in one process, the
//! functional layer in another, each executive timeline on the topics `domains/rover/ros2.txt` gives it
//! ([`gotcha_ros2`]).

use crate::mission::{self, Layer, Outcome, Scenario, Station};
use gotcha_core::sim::{DEVICES, Record, Sim, SimDevice};
use gotcha_core::time::Time;
use gotcha_ros2::{Ros2Host, Ros2Link, Routes};
use std::cell::RefCell;
use std::time::Duration;

pub const ROUTES: &str = include_str!("../../domains/rover/ros2.txt");

/// How long a controller waits for every node's first report before its first tick.
pub const DISCOVERY: Duration = Duration::from_secs(30);

/// The rover's routes.
///
/// # Errors
/// The line of `domains/rover/ros2.txt` that does not read.
pub fn routes() -> Result<Routes, String> {
    Routes::parse(ROUTES).map_err(|e| format!("domains/rover/ros2.txt:{e}"))
}

/// The largest DDS domain id ROS 2 takes (its port mapping fits below 65536).
pub const MAX_DOMAIN: u16 = 232;

/// A DDS domain id, 0 to [`MAX_DOMAIN`].
///
/// # Errors
/// Anything else, said so.
pub fn domain_id(text: &str) -> Result<u16, String> {
    text.parse()
        .ok()
        .filter(|&d: &u16| d <= MAX_DOMAIN)
        .ok_or(format!("'{text}' is not a DDS domain id (0 to {MAX_DOMAIN})"))
}

/// The DDS domain of ROS 2 (`ROS_DOMAIN_ID`), 0 when unset.
///
/// # Errors
/// A `ROS_DOMAIN_ID` that is not a domain id.
pub fn default_domain() -> Result<u16, String> {
    std::env::var("ROS_DOMAIN_ID").map_or(Ok(0), |text| domain_id(&text).map_err(|e| format!("ROS_DOMAIN_ID: {e}")))
}

/// Runs `scenario` with its functional layer on ROS 2 domain `domain`: a tick every `period` of wall
/// time, once every node has reported (within [`DISCOVERY`]).
///
/// # Errors
/// The ROS 2 entities that could not be made, or the timelines whose node did not report in time.
pub fn run(scenario: &Scenario, station: &mut dyn Station, domain: u16, period: Duration) -> Result<Outcome, String> {
    let mut link = Ros2Link::connect(&routes()?, &DEVICES, domain).map_err(|e| e.to_string())?;
    link.wait_for_nodes(Time(0), DISCOVERY).map_err(|silent| {
        format!(
            "no report within {} s on DDS domain {domain} from the nodes of {} (is `gotcha sim-node` running?)",
            DISCOVERY.as_secs(),
            silent.join(", ")
        )
    })?;
    Ok(mission::run_on(scenario, station, Layer::Remote { devices: link.devices(), period }))
}

/// Serves `scenario`'s simulated rover on ROS 2 domain `domain` as node `/gotcha/rover`, every device on
/// its route, while `serving` says so at the controller's latest time (none before its first tick).
/// `did` is told what the rover did, as it does it. A controller's clock that goes back is a new mission:
/// the rover starts it again from the scenario's start.
///
/// # Errors
/// The scenario's rover does not fit the simulator, or ROS 2 entities that could not be made.
pub fn sim_node(
    scenario: &Scenario,
    domain: u16,
    serving: &mut dyn FnMut(Option<Time>) -> bool,
    did: &mut dyn FnMut(Record),
) -> Result<(), String> {
    let start = scenario.rover().map_err(|l| format!("the scenario's rover: {l}"))?;
    let sim = RefCell::new(start.clone());
    serve(&sim, domain, &mut || *sim.borrow_mut() = start.clone(), serving, did)
}

/// Serves `sim`'s devices (see [`sim_node`]), with `restart` for a new mission.
///
/// # Errors
/// ROS 2 entities that could not be made.
pub fn serve(
    sim: &RefCell<Sim>,
    domain: u16,
    restart: &mut dyn FnMut(),
    serving: &mut dyn FnMut(Option<Time>) -> bool,
    did: &mut dyn FnMut(Record),
) -> Result<(), String> {
    let mut devices: Vec<SimDevice> = (0..DEVICES.len()).map(|device| SimDevice { sim, device }).collect();
    let served = DEVICES.iter().copied().zip(devices.iter_mut().map(|d| d as &mut dyn gotcha_core::port::Device));
    let mut host = Ros2Host::serve(&routes()?, served.collect(), domain, "rover").map_err(|e| e.to_string())?;
    let mut now = None;
    while serving(now) {
        now = host.spin_once(&mut |_| restart());
        while let Some(record) = sim.borrow_mut().pop_record() {
            did(record);
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    Ok(())
}
