//! The simulated rover's devices served as ROS 2 nodes, and commanded through `Ros2Device`s from another
//! DDS participant, over loopback: what the executive would see, tick by tick.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use gotcha_core::port::Device;
use gotcha_core::sim::{Map, PTU, ROBOT_BASE, Sim, SimDevice};
use gotcha_core::time::Time;
use gotcha_core::value::Value;
use gotcha_ros2::{Ros2Device, Ros2Host, Routes, SimClock};
use ros2_client::{Context, ContextOptions, NodeName, NodeOptions};
use std::cell::RefCell;
use std::time::{Duration, Instant};

/// A participant in DDS domain `test` of this run's own, away from any ROS 2 system on the machine (domain
/// 0) and from the other tests, which run at the same time on the same topics.
fn domain(test: u16) -> u16 {
    100 + 2 * (std::process::id() % 60) as u16 + test
}

fn context(test: u16) -> Context {
    Context::with_options(ContextOptions::new().domain_id(domain(test))).unwrap()
}

/// The nodes' share of a tick: 20 ms to answer, as between two ticks of the controller.
fn spin(host: &mut Ros2Host<'_>) {
    let until = Instant::now() + Duration::from_millis(20);
    while Instant::now() < until {
        host.spin_once(&mut |t| panic!("the controller's clock went back to {t:?}"));
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn s(t: i64) -> Time {
    Time(t * 1_000_000)
}

#[test]
fn a_drive_and_a_zero_time_turn_are_seen_through_the_middleware_as_the_executive_sees_them_locally() {
    let routes = Routes::parse(include_str!("../../../domains/rover/ros2.txt")).unwrap();
    let (base_route, ptu_route) = (routes.get("RobotBase").unwrap(), routes.get("PTU").unwrap());

    // The functional layer: the simulated rover's base and PTU, each a device node.
    let sim = RefCell::new(Sim::new(Map::open(7, 7).unwrap(), 100));
    let (mut base, mut ptu) = (SimDevice { sim: &sim, device: ROBOT_BASE }, SimDevice { sim: &sim, device: PTU });
    let mut rover =
        Ros2Host::serve(&routes, vec![("RobotBase", &mut base), ("PTU", &mut ptu)], domain(0), "rover").unwrap();

    // The controller, another participant.
    let controller = context(0);
    let mut node = controller.new_node(NodeName::new("/gotcha", "controller").unwrap(), NodeOptions::new()).unwrap();
    let clock = SimClock::new(&mut node).unwrap();
    let mut devices = [
        Ros2Device::new(&mut node, base_route, clock.clone()).unwrap(),
        Ros2Device::new(&mut node, ptu_route, clock).unwrap(),
    ];

    // One tick: the controller reads each state (publishing its clock), then the nodes answer.
    let tick = |t: i64, rover: &mut Ros2Host<'_>, devices: &mut [Ros2Device]| -> Vec<String> {
        let states: Vec<String> = devices.iter_mut().map(|d| d.state(s(t)).to_string()).collect();
        spin(rover);
        states
    };

    // Discovery, bounded: until both nodes' rest states arrive.
    let started = Instant::now();
    let mut t = 0;
    loop {
        let states = tick(t, &mut rover, &mut devices);
        if states == ["At(w0-0)", "At(h0-0)"] {
            break;
        }
        assert!(started.elapsed() < Duration::from_secs(20), "no state from the nodes in 20 s: {states:?}");
        t += 1;
    }

    // A drive of 30 s and a turn to where the PTU already points, which takes no time.
    let start = t + 1;
    devices[0].command(&Value::parse("GoingTo(w2-1)").unwrap(), s(start)).unwrap();
    devices[1].command(&Value::parse("PointingTo(h0-0)").unwrap(), s(start)).unwrap();
    let mut seen: Vec<Vec<String>> = Vec::new();
    for k in 0..40 {
        seen.push(tick(start + k, &mut rover, &mut devices));
    }
    let base: Vec<&str> = seen.iter().map(|s| s[0].as_str()).collect();
    let ptu: Vec<&str> = seen.iter().map(|s| s[1].as_str()).collect();
    // Each activity is seen from the tick it is commanded (a tick more than locally: the node's report
    // of the start crosses the middleware), then its end, never skipped; the drive takes its 30 s.
    let runs = |states: &[&str], activity: &str, rest: &str| {
        let ended = states.iter().position(|&s| s == rest).expect("the activity ends");
        assert!(ended >= 1 && states[..ended].iter().all(|&s| s == activity), "{states:?}");
        assert!(states[ended..].iter().all(|&s| s == rest), "{states:?}");
        ended
    };
    assert!(runs(&ptu, "PointingTo(h0-0)", "At(h0-0)") <= 2, "{ptu:?}");
    let arrived = runs(&base, "GoingTo(w2-1)", "At(w2-1)");
    assert!((30..=32).contains(&arrived), "the drive takes 30 s, seen within two ticks of latency: {arrived}");
}

#[test]
fn a_node_that_is_not_there_shows_its_activity_running_and_a_late_joining_node_is_seen_and_commanded() {
    let routes = Routes::parse(include_str!("../../../domains/rover/ros2.txt")).unwrap();
    let route = routes.get("RobotBase").unwrap();
    let controller = context(1);
    let mut node = controller.new_node(NodeName::new("/gotcha", "controller").unwrap(), NodeOptions::new()).unwrap();
    let clock = SimClock::new(&mut node).unwrap();
    let mut base = Ros2Device::new(&mut node, route, clock).unwrap();

    // No node yet: a drive commanded goes nowhere (commands are volatile), and the device shows it
    // running, as a node that stopped answering would: the executive then sees its bound missed.
    base.state(s(0));
    base.command(&Value::parse("GoingTo(w2-1)").unwrap(), s(1)).unwrap();
    for t in 1..20 {
        assert_eq!(base.state(s(t)).to_string(), "GoingTo(w2-1)");
        std::thread::sleep(Duration::from_millis(20));
    }

    // The node joins late: its first report (its rest state: it never had the command) is seen.
    let sim = RefCell::new(Sim::new(Map::open(7, 7).unwrap(), 100));
    let mut device = SimDevice { sim: &sim, device: ROBOT_BASE };
    let mut served = Ros2Host::serve(&routes, vec![("RobotBase", &mut device)], domain(1), "rover").unwrap();
    let started = Instant::now();
    let mut t = 20;
    loop {
        let state = base.state(s(t)).to_string();
        if state == "At(w0-0)" {
            break;
        }
        assert_eq!(state, "GoingTo(w2-1)", "until the node's first report");
        assert!(started.elapsed() < Duration::from_secs(20), "the late node is not seen in 20 s");
        spin(&mut served);
        t += 1;
    }
    // And it is commanded from then on: a step of 10 s, to w1-0.
    base.command(&Value::parse("GoingTo(w1-0)").unwrap(), s(t + 1)).unwrap();
    let mut seen = Vec::new();
    for k in 1..16 {
        spin(&mut served);
        seen.push(base.state(s(t + k)).to_string());
    }
    assert!(seen.iter().any(|s| s == "GoingTo(w1-0)") && seen.last().is_some_and(|s| s == "At(w1-0)"), "{seen:?}");
}
