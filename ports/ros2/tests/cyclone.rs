//! Interoperability with a DDS implementation we did not write: a rover base node in Python on Eclipse
//! Cyclone DDS (`base_node.py`), commanded through a `Ros2Device`. Needs the interpreter of a virtual
//! environment with `cyclonedds` in `GOTCHA_CYCLONE_PYTHON`: `tests/ros2/run` makes one and runs this.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use gotcha_core::port::Device;
use gotcha_core::time::Time;
use gotcha_core::value::Value;
use gotcha_ros2::{Ros2Device, Routes, SimClock};
use ros2_client::{Context, ContextOptions, NodeName, NodeOptions};
use std::process::{Child, Command};
use std::time::{Duration, Instant};

/// The Python node, killed when the test ends, however it ends.
struct Node(Child);

impl Drop for Node {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
#[ignore = "needs Cyclone DDS for Python: tests/ros2/run"]
fn a_cyclone_dds_node_in_python_is_commanded_and_seen_through_ros2_names_types_and_qos() {
    let python = std::env::var("GOTCHA_CYCLONE_PYTHON").expect("GOTCHA_CYCLONE_PYTHON names a python with cyclonedds");
    // A DDS domain of this run's own, away from any ROS 2 system on the machine (domain 0).
    let domain = 100 + (std::process::id() % 100) as u16;
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/base_node.py");
    let _node = Node(Command::new(python).args([script, &domain.to_string(), "60"]).spawn().unwrap());

    let routes = Routes::parse(include_str!("../../../domains/rover/ros2.txt")).unwrap();
    let context = Context::with_options(ContextOptions::new().domain_id(domain)).unwrap();
    let mut node = context.new_node(NodeName::new("/gotcha", "controller").unwrap(), NodeOptions::new()).unwrap();
    let clock = SimClock::new(&mut node).unwrap();
    let mut base = Ros2Device::new(&mut node, routes.get("RobotBase").unwrap(), clock).unwrap();
    let s = |t: i64| Time(t * 1_000_000);

    // Discovery, bounded: until the node's rest state arrives (the interpreter starts first).
    let started = Instant::now();
    let mut t = 0;
    while base.state(s(t)).to_string() != "At(w0-0)" {
        assert!(started.elapsed() < Duration::from_secs(30), "no state from the Python node in 30 s");
        std::thread::sleep(Duration::from_millis(50));
        t += 1;
    }
    // The drive takes 3 s of the controller's clock; a tick every 50 ms gives the node time to answer.
    let start = t + 1;
    base.command(&Value::parse("GoingTo(w1-0)").unwrap(), s(start)).unwrap();
    let mut seen = Vec::new();
    for k in 0..12 {
        seen.push(base.state(s(start + k)).to_string());
        std::thread::sleep(Duration::from_millis(50));
    }
    let arrived = seen.iter().position(|s| s == "At(w1-0)").expect("the drive ends");
    assert!(seen[..arrived].iter().all(|s| s == "GoingTo(w1-0)"), "{seen:?}");
    assert!((3..=5).contains(&arrived), "3 s of clock, seen within two ticks of latency: {seen:?}");
    assert!(seen[arrived..].iter().all(|s| s == "At(w1-0)"), "{seen:?}");
}
