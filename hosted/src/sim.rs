//! The simulated rover: a grid map with obstacles, a base that drives cell by cell, a pan-tilt unit, a
//! camera, a radio that reaches ground only inside its visibility windows, a battery, and the faults a
//! test or scenario injects. It plugs into the agent through the same port traits as the flight build: a
//! [`Device`] per timeline and [`ExternalFunctions`] (the path planner: A* on the map). Everything is a
//! function of simulated time: deterministic.

use gotcha_core::num::Fixed;
use gotcha_core::port::{Device, DeviceError, ExternalFunctions};
use gotcha_core::time::{Duration, Time};
use gotcha_core::value::Value;
use std::cell::RefCell;
use std::collections::{BTreeMap, BTreeSet, BinaryHeap};
use std::rc::Rc;

/// A cell of the grid: `(x, y)`, named `wX-Y` as a waypoint.
pub type Cell = (i64, i64);

/// The grid: `width` x `height` cells, some blocked.
#[derive(Clone, Debug, Default)]
pub struct Map {
    pub width: i64,
    pub height: i64,
    pub obstacles: BTreeSet<Cell>,
}

impl Map {
    pub fn open(width: i64, height: i64) -> Map {
        Map { width, height, obstacles: BTreeSet::new() }
    }

    fn free(&self, c: Cell) -> bool {
        (0..self.width).contains(&c.0) && (0..self.height).contains(&c.1) && !self.obstacles.contains(&c)
    }

    /// Grid steps of the shortest 4-connected path (A*, Manhattan heuristic), `None` if there is none.
    pub fn steps(&self, from: Cell, to: Cell) -> Option<i64> {
        if !self.free(from) || !self.free(to) {
            return None;
        }
        let h = |c: Cell| (c.0 - to.0).abs() + (c.1 - to.1).abs();
        let mut best: BTreeMap<Cell, i64> = BTreeMap::from([(from, 0)]);
        // Max-heap on negated (f, g, cell): smallest f first, ties broken by cell for determinism.
        let mut open = BinaryHeap::from([(-h(from), 0i64, std::cmp::Reverse(from))]);
        while let Some((_, g, std::cmp::Reverse(c))) = open.pop() {
            if c == to {
                return Some(-g);
            }
            if best.get(&c).is_some_and(|&b| b < -g) {
                continue;
            }
            for n in [(c.0 + 1, c.1), (c.0 - 1, c.1), (c.0, c.1 + 1), (c.0, c.1 - 1)] {
                let cost = -g + 1;
                if self.free(n) && best.get(&n).is_none_or(|&b| cost < b) {
                    best.insert(n, cost);
                    open.push((-(cost + h(n)), -cost, std::cmp::Reverse(n)));
                }
            }
        }
        None
    }
}

/// What the rover's devices take.
#[derive(Clone, Copy, Debug)]
pub struct Params {
    /// Seconds and battery units per grid step.
    pub step_seconds: i64,
    pub step_energy: i64,
    /// PTU slew: degrees of pan plus tilt per second.
    pub ptu_degrees_per_second: i64,
    pub picture_seconds: i64,
    pub comm_seconds: i64,
}

impl Default for Params {
    /// The seed problem's numbers (tests/bench/gotcha/p00-seed.pddl).
    fn default() -> Self {
        Params { step_seconds: 10, step_energy: 1, ptu_degrees_per_second: 20, picture_seconds: 2, comm_seconds: 5 }
    }
}

/// The devices, by index: the timelines they sit behind. `Power` reports the battery (`Level(N)`) and
/// takes no command.
pub const DEVICES: [&str; 5] = ["RobotBase", "PTU", "Camera", "Communication", "Power"];

const COMMUNICATION: usize = 3;
const POWER: usize = 4;

/// A device by its timeline's name.
pub fn device(name: &str) -> Option<usize> {
    DEVICES.iter().position(|d| d.eq_ignore_ascii_case(name))
}

/// A fault to inject. `nth` counts the device's commands from 1.
#[derive(Clone, Debug, PartialEq)]
pub enum Fault {
    /// The nth drive ends at `at` instead of its target (an unexpected observation).
    Divert { nth: usize, at: Cell },
    /// The device's nth command is accepted and silently lost (a missed bound).
    Lose { device: usize, nth: usize },
    /// The device's nth command takes `seconds` longer.
    Delay { device: usize, nth: usize, seconds: i64 },
    /// The device's nth command ends in `Failed`.
    Fail { device: usize, nth: usize },
    /// The radio fails during the nth communication window (from 1): a transmission then ends in
    /// `Failed`, though the planner was told the window is open.
    LoseWindow { nth: usize },
    /// The battery falls by `units` at `second` (a short circuit, a cold night).
    BatteryDrop { second: i64, units: i64 },
}

/// A picture taken: its file, where the rover was, where the PTU pointed.
pub type Picture = (String, Cell, Cell);

/// A running activity: its value, its end, and where it leaves the base or the PTU.
#[derive(Clone, Copy, Debug)]
struct Activity {
    value: Value,
    end: Time,
    target: Cell,
    failed: bool,
    /// Reported once at least (the port's contract, for activities that take no time).
    shown: bool,
}

/// The simulated rover.
#[derive(Debug, Default)]
pub struct Sim {
    pub map: Map,
    pub params: Params,
    pub at: Cell,
    /// Pan and tilt, degrees.
    pub ptu: Cell,
    pub battery: i64,
    /// When the radio reaches ground: `[start, end)` seconds; empty: always.
    pub windows: Vec<(i64, i64)>,
    pub faults: Vec<Fault>,
    running: [Option<Activity>; 4],
    /// A device that failed reports `Failed` until its next command.
    failed: [bool; 4],
    counts: [usize; 4],
    /// The battery drops already applied, by index in `faults`.
    dropped: BTreeSet<usize>,
    /// Every command (and stop), with its time.
    pub commands: Vec<(Time, Value)>,
    pub pictures: Vec<Picture>,
    /// Files sent to ground.
    pub sent: Vec<String>,
}

/// `w4-5` -> (4, 5); `h35-45` -> (35, 45).
pub fn cell(name: &str) -> Option<Cell> {
    let (a, b) = name.get(1..)?.split_once('-')?;
    Some((a.parse().ok()?, b.parse().ok()?))
}

pub fn waypoint(c: Cell) -> String {
    format!("w{}-{}", c.0, c.1)
}

impl Sim {
    pub fn new(map: Map, battery: i64) -> Sim {
        Sim { map, battery, ..Sim::default() }
    }

    pub fn shared(self) -> Rc<RefCell<Sim>> {
        Rc::new(RefCell::new(self))
    }

    fn ptu_seconds(&self, to: Cell) -> i64 {
        ((self.ptu.0 - to.0).abs() + (self.ptu.1 - to.1).abs()) / self.params.ptu_degrees_per_second
    }

    /// Whether the radio reaches ground all through `[from, to)` seconds: inside one window that is not
    /// lost.
    pub fn visible(&self, from: i64, to: i64) -> bool {
        if self.windows.is_empty() {
            return true;
        }
        self.windows.iter().enumerate().any(|(i, &(start, end))| {
            start <= from && to <= end && !self.faults.contains(&Fault::LoseWindow { nth: i + 1 })
        })
    }

    /// Applies the battery drops due at `now`.
    fn advance(&mut self, now: Time) {
        for (i, f) in self.faults.iter().enumerate() {
            if let Fault::BatteryDrop { second, units } = *f
                && Time(second * 1_000_000) <= now
                && self.dropped.insert(i)
            {
                self.battery -= units;
            }
        }
    }

    fn command(&mut self, device: usize, value: &Value, now: Time) -> Result<(), DeviceError> {
        self.advance(now);
        if device == POWER {
            return Err(DeviceError::Unknown);
        }
        self.commands.push((now, *value));
        if self.running[device].is_some() {
            return Err(DeviceError::Busy);
        }
        self.counts[device] += 1;
        let nth = self.counts[device];
        self.failed[device] = false;
        let arg = value.args().first().map(|a| a.as_str().to_string()).unwrap_or_default();
        let (seconds, target) = match (device, value.state.as_str()) {
            (0, "GoingTo") => {
                let to = cell(&arg).ok_or(DeviceError::Unknown)?;
                let steps = self.map.steps(self.at, to).ok_or(DeviceError::Fault)?;
                let at = self.faults.iter().find_map(|f| match f {
                    Fault::Divert { nth: n, at } if *n == nth => Some(*at),
                    _ => None,
                });
                if !self.faults.contains(&Fault::Lose { device, nth }) {
                    // At the start of the drive, as the domain's effect says; a lost command costs nothing.
                    self.battery -= steps * self.params.step_energy;
                }
                (steps * self.params.step_seconds, at.unwrap_or(to))
            }
            (1, "PointingTo") => {
                let to = cell(&arg).ok_or(DeviceError::Unknown)?;
                (self.ptu_seconds(to), to)
            }
            (2, "TakingPicture") => (self.params.picture_seconds, (0, 0)),
            (3, "Communicating") => (self.params.comm_seconds, (0, 0)),
            _ => return Err(DeviceError::Unknown),
        };
        if self.faults.contains(&Fault::Lose { device, nth }) {
            return Ok(());
        }
        let delay = self
            .faults
            .iter()
            .find_map(|f| match f {
                Fault::Delay { device: d, nth: n, seconds } if *d == device && *n == nth => Some(*seconds),
                _ => None,
            })
            .unwrap_or(0);
        let end = now.plus(Duration((seconds + delay) * 1_000_000));
        let seconds = |t: Time| t.0.div_euclid(1_000_000);
        let unseen = device == COMMUNICATION && !self.visible(seconds(now), seconds(end.plus(Duration(999_999))));
        let failed = unseen || self.faults.contains(&Fault::Fail { device, nth });
        self.running[device] = Some(Activity { value: *value, end, target, failed, shown: false });
        match device {
            2 => self.pictures.push((arg, self.at, self.ptu)),
            COMMUNICATION if !failed => self.sent.push(arg),
            _ => {}
        }
        Ok(())
    }

    fn state(&mut self, device: usize, now: Time) -> Value {
        self.advance(now);
        if device == POWER {
            return Value::new("Level", &[&self.battery.to_string()]).unwrap_or_default();
        }
        if let Some(a) = &mut self.running[device] {
            if now < a.end || !a.shown {
                a.shown = true;
                return a.value;
            }
            let a = *a;
            self.running[device] = None;
            if a.failed {
                self.failed[device] = true;
            } else {
                match device {
                    0 => self.at = a.target,
                    1 => self.ptu = a.target,
                    _ => {}
                }
            }
        }
        let value = if self.failed[device] {
            Value::new(Value::FAILED, &[])
        } else {
            match device {
                0 => Value::new("At", &[&waypoint(self.at)]),
                1 => Value::new("At", &[&format!("h{}-{}", self.ptu.0, self.ptu.1)]),
                _ => Value::new("Idle", &[]),
            }
        };
        value.unwrap_or_default()
    }
}

/// One device of a shared simulated rover.
pub struct SimDevice {
    pub sim: Rc<RefCell<Sim>>,
    pub device: usize,
}

impl Device for SimDevice {
    fn command(&mut self, value: &Value, now: Time) -> Result<(), DeviceError> {
        self.sim.borrow_mut().command(self.device, value, now)
    }

    fn stop(&mut self, now: Time) {
        let mut sim = self.sim.borrow_mut();
        let Some(running) = sim.running.get_mut(self.device) else { return };
        *running = None;
        sim.commands.push((now, Value::new("Stop", &[]).unwrap_or_default()));
    }

    fn state(&mut self, now: Time) -> Value {
        self.sim.borrow_mut().state(self.device, now)
    }
}

/// The path planner and PTU model of a simulated rover: the external functions of the rover domain.
pub struct PathPlanner {
    pub sim: Rc<RefCell<Sim>>,
}

impl ExternalFunctions for PathPlanner {
    fn evaluate(&mut self, name: &str, args: &[&str]) -> Option<Fixed> {
        let sim = self.sim.borrow();
        let (a, b) = (cell(args.first()?)?, cell(args.get(1)?)?);
        if a == b {
            return None;
        }
        let p = sim.params;
        let value = match name {
            "connected" => sim.map.steps(a, b).map(|_| 1),
            "pathplanner_time" => sim.map.steps(a, b).map(|s| s * p.step_seconds),
            "pathplanner_battery" => sim.map.steps(a, b).map(|s| s * p.step_energy),
            "ptu_time" => Some(((a.0 - b.0).abs() + (a.1 - b.1).abs()) / p.ptu_degrees_per_second),
            _ => None,
        };
        value.map(Fixed::from_int)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_star_goes_around_obstacles() {
        let mut map = Map::open(7, 7);
        assert_eq!(map.steps((0, 0), (4, 5)), Some(9));
        // A wall at x = 2 from y = 0 to 5 forces a detour through y = 6.
        map.obstacles.extend((0..6).map(|y| (2, y)));
        assert_eq!(map.steps((0, 0), (4, 0)), Some(4 + 12));
        assert_eq!(map.steps((0, 0), (2, 3)), None);
        assert_eq!(map.steps((0, 0), (9, 9)), None);
    }

    #[test]
    fn the_radio_reaches_ground_only_inside_a_window_that_is_not_lost() {
        let mut sim = Sim::new(Map::open(3, 3), 10);
        assert!(sim.visible(0, 1_000), "no windows: always visible");
        sim.windows = vec![(10, 20), (30, 40)];
        assert!(sim.visible(10, 20) && sim.visible(32, 37));
        assert!(!sim.visible(5, 12) && !sim.visible(18, 32));
        sim.faults = vec![Fault::LoseWindow { nth: 2 }];
        assert!(sim.visible(10, 15) && !sim.visible(30, 35));
    }

    #[test]
    fn the_power_device_reports_the_battery_and_its_drops() {
        let mut sim = Sim::new(Map::open(3, 3), 50);
        sim.faults = vec![Fault::BatteryDrop { second: 5, units: 20 }];
        let level = |sim: &mut Sim, s: i64| sim.state(POWER, Time(s * 1_000_000)).to_string();
        assert_eq!(level(&mut sim, 0), "Level(50)");
        assert_eq!(level(&mut sim, 5), "Level(30)");
        assert_eq!(level(&mut sim, 6), "Level(30)", "a drop happens once");
        let refused = sim.command(POWER, &Value::new("Level", &["1"]).unwrap(), Time(0));
        assert_eq!(refused, Err(DeviceError::Unknown));
    }
}
