//! The simulated rover: a grid map with obstacles, a base that drives cell by cell, a pan-tilt unit, a
//! camera, a radio that reaches ground only inside its visibility windows, a battery, and the faults a
//! test or scenario injects. It plugs into the agent through the same port traits as the flight build: a
//! [`SimDevice`] per timeline and [`PathPlanner`], the external functions (shortest paths on the map).
//! Everything is a function of simulated time: deterministic. The hosted missions, the bare-metal images
//! and the C ABI's tests all run this one functional layer.
//!
//! Fixed capacity: a map of at most [`MAX_MAP_SIDE`] cells a side (a `u32` bitset per row), at most
//! [`MAX_SIM_WINDOWS`] visibility windows and [`MAX_SIM_FAULTS`] faults. Path lengths come from a
//! breadth-first search over the rows' bitsets, whose scratch ([`Reach`]) lives in the [`Sim`], not on
//! the caller's stack; on a map without obstacles the Manhattan distance is exact and used instead.
//!
//! What the rover did (every command and stop with its time, the pictures taken with the rover's
//! waypoint and the PTU's heading, the files sent) goes into a ring of [`MAX_SIM_RECORDS`] [`Record`]s,
//! which the host drains after every tick ([`Sim::pop_record`]), as it drains the agent's log. A record
//! that finds the ring full is dropped and counted ([`Sim::lost_records`]); a tick records at most a
//! command and a stop per device, a picture and a file sent, fewer than the ring holds. The images do not
//! read the records: the ring then fills and only the count grows.
//!
//! Several devices share one rover through a `&RefCell<Sim>`.

use crate::limits::{Limit, MAX_MAP_SIDE, MAX_SIM_FAULTS, MAX_SIM_RECORDS, MAX_SIM_WINDOWS};
use crate::num::Fixed;
use crate::port::{Device, DeviceError, ExternalFunctions};
use crate::time::{Duration, Time};
use crate::value::{Name, Value};
use core::cell::RefCell;
use core::fmt::Write;
use heapless::{Deque, Vec};

pub use crate::grid::{Cell, CellName, cell};

/// Grid steps (or PTU degrees) between two cells when nothing is in the way.
fn manhattan(a: Cell, b: Cell) -> i64 {
    let d = a.0.abs_diff(b.0).saturating_add(a.1.abs_diff(b.1));
    i64::try_from(d).unwrap_or(i64::MAX)
}

/// The grid: `width` x `height` cells (each at most [`MAX_MAP_SIDE`]), some blocked.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Map {
    width: i64,
    height: i64,
    /// Bit `x` of row `y`: cell (x, y) is blocked.
    blocked: [u32; MAX_MAP_SIDE],
}

/// The breadth-first search's scratch: the cells reached so far and the last layer, a bitset per row.
#[derive(Clone, Debug, Default)]
pub struct Reach {
    seen: [u32; MAX_MAP_SIDE],
    front: [u32; MAX_MAP_SIDE],
}

impl Map {
    /// A grid without obstacles (a negative side is an empty grid).
    ///
    /// # Errors
    /// [`Limit::MapSide`] when a side is longer than [`MAX_MAP_SIDE`].
    pub fn open(width: i64, height: i64) -> Result<Map, Limit> {
        let fits = |side: i64| usize::try_from(side).map_or(true, |s| s <= MAX_MAP_SIDE);
        if !fits(width) || !fits(height) {
            return Err(Limit::MapSide);
        }
        Ok(Map { width: width.max(0), height: height.max(0), blocked: [0; MAX_MAP_SIDE] })
    }

    pub fn width(&self) -> i64 {
        self.width
    }

    pub fn height(&self) -> i64 {
        self.height
    }

    /// The row and column of a cell on the grid.
    fn index(&self, c: Cell) -> Option<(usize, u32)> {
        let on = (0..self.width).contains(&c.0) && (0..self.height).contains(&c.1);
        on.then(|| (usize::try_from(c.1).unwrap_or(0), u32::try_from(c.0).unwrap_or(0)))
    }

    /// Blocks a cell; one off the grid is never free anyway.
    pub fn block(&mut self, c: Cell) {
        if let Some((y, x)) = self.index(c)
            && let Some(row) = self.blocked.get_mut(y)
        {
            *row |= 1 << x;
        }
    }

    /// Whether the cell is on the grid and not blocked.
    pub fn is_free(&self, c: Cell) -> bool {
        self.index(c).is_some_and(|(y, x)| self.blocked.get(y).is_some_and(|row| row & (1 << x) == 0))
    }

    /// The free cells of row `y`, as a bitset.
    fn free_row(&self, y: usize) -> u32 {
        let width = u32::try_from(self.width).unwrap_or(0);
        let on = if width >= u32::BITS { u32::MAX } else { (1u32 << width) - 1 };
        on & !self.blocked.get(y).copied().unwrap_or(u32::MAX)
    }

    /// Grid steps of the shortest 4-connected path, `None` if there is none: the Manhattan distance on a
    /// map without obstacles, else a breadth-first search, one layer (every cell one step further) at a
    /// time over the rows' bitsets.
    pub fn steps(&self, from: Cell, to: Cell, reach: &mut Reach) -> Option<i64> {
        if !self.is_free(from) || !self.is_free(to) {
            return None;
        }
        if self.blocked.iter().all(|&row| row == 0) {
            return Some(manhattan(from, to));
        }
        let ((fy, fx), (ty, tx)) = (self.index(from)?, self.index(to)?);
        let height = usize::try_from(self.height).unwrap_or(0);
        reach.seen = [0; MAX_MAP_SIDE];
        reach.front = [0; MAX_MAP_SIDE];
        *reach.seen.get_mut(fy)? = 1 << fx;
        *reach.front.get_mut(fy)? = 1 << fx;
        // Each layer reaches at least one new cell or ends the search: at most every cell.
        for distance in 0..=self.width * self.height {
            if reach.front.get(ty).is_some_and(|row| row & (1 << tx) != 0) {
                return Some(distance);
            }
            let (mut above, mut grown) = (0, false);
            for y in 0..height {
                let row = reach.front.get(y).copied().unwrap_or(0);
                let below = reach.front.get(y + 1).copied().unwrap_or(0);
                let seen = reach.seen.get_mut(y)?;
                let next = (row | row << 1 | row >> 1 | above | below) & self.free_row(y) & !*seen;
                *seen |= next;
                grown |= next != 0;
                above = row;
                *reach.front.get_mut(y)? = next;
            }
            if !grown {
                return None;
            }
        }
        None
    }
}

/// What the rover's devices take.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Params {
    /// Seconds and battery units per grid step.
    pub step_seconds: i64,
    pub step_energy: i64,
    /// PTU slew: degrees of pan plus tilt per second.
    pub ptu_degrees_per_second: i64,
    pub picture_seconds: i64,
    pub comm_seconds: i64,
}

impl Params {
    /// The seed problem's numbers (tests/bench/gotcha/p00-seed.pddl).
    pub const SEED: Params =
        Params { step_seconds: 10, step_energy: 1, ptu_degrees_per_second: 20, picture_seconds: 2, comm_seconds: 5 };

    /// Seconds the PTU takes from one heading to another, rounded up: a slew of a few degrees takes a
    /// second (rounded down it took none, a durative action no plan may hold: fault campaign seed 1598,
    /// `h0-0` to `h-10--5`, 15 degrees, was NO PLAN). `None` for a rate of 0.
    fn ptu_seconds(&self, from: Cell, to: Cell) -> Option<i64> {
        let rate = self.ptu_degrees_per_second;
        manhattan(from, to).checked_add(rate.checked_sub(1)?)?.checked_div(rate)
    }
}

impl Default for Params {
    fn default() -> Self {
        Params::SEED
    }
}

/// The devices, by index: the timelines they sit behind. `Power` reports the battery (`Level(N)`) and
/// takes no command.
pub const DEVICES: [&str; 5] = ["RobotBase", "PTU", "Camera", "Communication", "Power"];

pub const ROBOT_BASE: usize = 0;
pub const PTU: usize = 1;
pub const CAMERA: usize = 2;
pub const COMMUNICATION: usize = 3;
pub const POWER: usize = 4;
/// The devices that take commands (all but `Power`).
const ACTIVE: usize = POWER;

/// A device by its timeline's name.
pub fn device(name: &str) -> Option<usize> {
    DEVICES.iter().position(|d| d.eq_ignore_ascii_case(name))
}

/// A fault to inject. `nth` counts the device's commands from 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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

/// Something the rover did, for the host to collect.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Record {
    /// A command (or `Stop`) to a device, with its time, accepted or not.
    Command(Time, Value),
    /// A picture taken: its file, where the rover was, where the PTU pointed.
    Picture(Name, Cell, Cell),
    /// A file sent to ground.
    Sent(Name),
}

/// A running activity: its value, its end, and where it leaves the base or the PTU.
#[derive(Clone, Copy, Debug)]
struct Activity {
    value: Value,
    start: Time,
    end: Time,
    target: Cell,
    failed: bool,
    /// Reported once at least (the port's contract, for activities that take no time).
    shown: bool,
}

/// The simulated rover.
#[derive(Clone, Debug)]
pub struct Sim {
    pub map: Map,
    pub params: Params,
    pub at: Cell,
    /// Pan and tilt, degrees.
    pub ptu: Cell,
    pub battery: i64,
    /// When the radio reaches ground: `[start, end)` seconds; none: always.
    windows: Vec<(i64, i64), MAX_SIM_WINDOWS>,
    faults: Vec<Fault, MAX_SIM_FAULTS>,
    /// The battery drops already applied, by index in `faults`.
    dropped: [bool; MAX_SIM_FAULTS],
    running: [Option<Activity>; ACTIVE],
    /// A device that failed reports `Failed` until its next command.
    failed: [bool; ACTIVE],
    counts: [usize; ACTIVE],
    records: Deque<Record, MAX_SIM_RECORDS>,
    lost: usize,
    reach: Reach,
    path_queries: u64,
}

impl Sim {
    /// A rover at w0-0, its PTU at h0-0, with the seed's [`Params`], always in view of ground.
    pub fn new(map: Map, battery: i64) -> Sim {
        Sim {
            map,
            params: Params::SEED,
            at: (0, 0),
            ptu: (0, 0),
            battery,
            windows: Vec::new(),
            faults: Vec::new(),
            dropped: [false; MAX_SIM_FAULTS],
            running: [None; ACTIVE],
            failed: [false; ACTIVE],
            counts: [0; ACTIVE],
            records: Deque::new(),
            lost: 0,
            reach: Reach::default(),
            path_queries: 0,
        }
    }

    /// Adds a communication window, `[start, end)` seconds: from then on the radio reaches ground only
    /// inside one.
    ///
    /// # Errors
    /// [`Limit::SimWindows`].
    pub fn add_window(&mut self, start: i64, end: i64) -> Result<(), Limit> {
        self.windows.push((start, end)).map_err(|_| Limit::SimWindows)
    }

    /// # Errors
    /// [`Limit::SimFaults`].
    pub fn add_fault(&mut self, fault: Fault) -> Result<(), Limit> {
        self.faults.push(fault).map_err(|_| Limit::SimFaults)
    }

    pub fn windows(&self) -> &[(i64, i64)] {
        &self.windows
    }

    pub fn faults(&self) -> &[Fault] {
        &self.faults
    }

    /// The oldest record not yet taken.
    pub fn pop_record(&mut self) -> Option<Record> {
        self.records.pop_front()
    }

    /// Records dropped because the ring was full.
    pub fn lost_records(&self) -> usize {
        self.lost
    }

    fn record(&mut self, r: Record) {
        if self.records.push_back(r).is_err() {
            self.lost = self.lost.saturating_add(1);
        }
    }

    /// Grid steps of the shortest path between two cells ([`Map::steps`]).
    pub fn steps(&mut self, from: Cell, to: Cell) -> Option<i64> {
        self.map.steps(from, to, &mut self.reach)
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

    /// Applies the battery drops due at `now`: a drop empties the battery at worst (a charge is not
    /// negative; a drop larger than what is left showed `Level(-7)`, fault campaign seed 4).
    fn advance(&mut self, now: Time) {
        for (f, dropped) in self.faults.iter().zip(self.dropped.iter_mut()) {
            if let Fault::BatteryDrop { second, units } = *f
                && Time(second.saturating_mul(1_000_000)) <= now
                && !*dropped
            {
                *dropped = true;
                self.battery = self.battery.saturating_sub(units).max(0);
            }
        }
    }

    /// Starts `value` on `device` at `now`.
    ///
    /// # Errors
    /// [`DeviceError::Busy`] while an activity runs there; [`DeviceError::Unknown`] for a value the device
    /// does not take (and any command to `Power`); [`DeviceError::Fault`] for a drive with no path or more
    /// steps than the battery powers.
    pub fn command(&mut self, device: usize, value: &Value, now: Time) -> Result<(), DeviceError> {
        self.advance(now);
        if device >= ACTIVE {
            return Err(DeviceError::Unknown);
        }
        self.record(Record::Command(now, *value));
        if self.running.get(device).is_some_and(Option::is_some) {
            return Err(DeviceError::Busy);
        }
        let nth = match self.counts.get_mut(device) {
            Some(n) => {
                *n = n.saturating_add(1);
                *n
            }
            None => return Err(DeviceError::Unknown),
        };
        if let Some(f) = self.failed.get_mut(device) {
            *f = false;
        }
        let arg = value.args().first().copied().unwrap_or(Name::EMPTY);
        let lost = self.faults.contains(&Fault::Lose { device, nth });
        let p = self.params;
        let (seconds, target) = match (device, value.state.as_str()) {
            (ROBOT_BASE, "GoingTo") => {
                let to = cell(arg.as_str()).ok_or(DeviceError::Unknown)?;
                let steps = self.steps(self.at, to).ok_or(DeviceError::Fault)?;
                if steps.saturating_mul(p.step_energy) > self.battery {
                    // The battery cannot power the drive (it fell since the plan was made): refused, not
                    // driven below zero (fault campaign seed 734 read Level(-5)).
                    return Err(DeviceError::Fault);
                }
                let at = self.faults.iter().find_map(|f| match f {
                    Fault::Divert { nth: n, at } if *n == nth => Some(*at),
                    _ => None,
                });
                if !lost {
                    // At the start of the drive, as the domain's effect says; a lost command costs nothing.
                    self.battery = self.battery.saturating_sub(steps.saturating_mul(p.step_energy));
                }
                (steps.saturating_mul(p.step_seconds), at.unwrap_or(to))
            }
            (PTU, "PointingTo") => {
                let to = cell(arg.as_str()).ok_or(DeviceError::Unknown)?;
                (p.ptu_seconds(self.ptu, to).ok_or(DeviceError::Fault)?, to)
            }
            (CAMERA, "TakingPicture") => (p.picture_seconds, (0, 0)),
            (COMMUNICATION, "Communicating") => (p.comm_seconds, (0, 0)),
            _ => return Err(DeviceError::Unknown),
        };
        if lost {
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
        let end = now.plus(Duration(seconds.saturating_add(delay).saturating_mul(1_000_000)));
        let seconds = |t: Time| t.0.div_euclid(1_000_000);
        let unseen = device == COMMUNICATION && !self.visible(seconds(now), seconds(end.plus(Duration(999_999))));
        let failed = unseen || self.faults.contains(&Fault::Fail { device, nth });
        if let Some(slot) = self.running.get_mut(device) {
            *slot = Some(Activity { value: *value, start: now, end, target, failed, shown: false });
        }
        match device {
            CAMERA => self.record(Record::Picture(arg, self.at, self.ptu)),
            COMMUNICATION if !failed => self.record(Record::Sent(arg)),
            _ => {}
        }
        Ok(())
    }

    /// Stops what runs on `device`, at once: a drive ends where it has got to along its path (its
    /// battery stays spent), the other activities end where they began.
    pub fn stop(&mut self, device: usize, now: Time) {
        self.halt(device, now);
        // The executive's `Stop`, as the C ABI's functional layer receives it.
        self.record(Record::Command(now, Value::new("Stop", &[]).unwrap_or_default()));
    }

    /// `device` back to its rest state, its failure cleared (`CINIT`): stopped, then reporting its rest
    /// state.
    pub fn init(&mut self, device: usize, now: Time) {
        self.halt(device, now);
        if let Some(f) = self.failed.get_mut(device) {
            *f = false;
        }
        self.record(Record::Command(now, Value::new("Init", &[]).unwrap_or_default()));
    }

    /// Ends what runs on `device` (a drive where it has got to).
    fn halt(&mut self, device: usize, now: Time) {
        let Some(running) = self.running.get_mut(device) else { return };
        if let (ROBOT_BASE, Some(a)) = (device, running.take())
            && !a.failed
        {
            // The share of the drive's grid steps its time so far covers (a delayed drive is slower).
            let (from, to) = (self.at, a.target);
            let total = self.steps(from, to).unwrap_or(0);
            let (elapsed, length) = (now.since(a.start).0.max(0), a.end.since(a.start).0.max(1));
            let done = i64::try_from(i128::from(total) * i128::from(elapsed) / i128::from(length)).unwrap_or(0);
            self.at = self.toward(from, to, done.min(total));
        }
    }

    /// Every device stopped at once, as a processor reset leaves them (the rover's motors stop with the
    /// processor that drives them).
    pub fn reset(&mut self, now: Time) {
        for device in 0..ACTIVE {
            if self.running.get(device).is_some_and(Option::is_some) {
                self.stop(device, now);
            }
        }
    }

    /// The cell `steps` grid steps from `from` along a shortest path to `to` (the first neighbour, in
    /// the order east, west, south, north, that is one step nearer).
    fn toward(&mut self, from: Cell, to: Cell, steps: i64) -> Cell {
        let mut at = from;
        for _ in 0..steps {
            let Some(left) = self.steps(at, to).filter(|&d| d > 0) else { break };
            let next = [(1, 0), (-1, 0), (0, 1), (0, -1)]
                .into_iter()
                .map(|(dx, dy)| (at.0.saturating_add(dx), at.1.saturating_add(dy)))
                .find(|&n| self.steps(n, to) == Some(left - 1));
            let Some(next) = next else { break };
            at = next;
        }
        at
    }

    /// What `device` reports at `now` (the port's [`Device::state`]).
    pub fn state(&mut self, device: usize, now: Time) -> Value {
        self.advance(now);
        if device == POWER {
            let mut level: heapless::String<24> = heapless::String::new();
            let _ = write!(level, "{}", self.battery);
            return Value::new("Level", &[&level]).unwrap_or_default();
        }
        if let Some(Some(a)) = self.running.get_mut(device) {
            if now < a.end || !a.shown {
                a.shown = true;
                return a.value;
            }
            let a = *a;
            if let Some(slot) = self.running.get_mut(device) {
                *slot = None;
            }
            if a.failed {
                if let Some(f) = self.failed.get_mut(device) {
                    *f = true;
                }
            } else {
                match device {
                    ROBOT_BASE => self.at = a.target,
                    PTU => self.ptu = a.target,
                    _ => {}
                }
            }
        }
        let at = |prefix, c| {
            let mut name: heapless::String<48> = heapless::String::new();
            let _ = write!(name, "{}", CellName(prefix, c));
            Value::new("At", &[&name])
        };
        let value = if self.failed.get(device).copied().unwrap_or(false) {
            Value::new(Value::FAILED, &[])
        } else {
            match device {
                ROBOT_BASE => at('w', self.at),
                PTU => at('h', self.ptu),
                _ => Value::new("Idle", &[]),
            }
        };
        value.unwrap_or_default()
    }

    /// The external functions of the rover domain: the path planner and the PTU model.
    pub fn evaluate(&mut self, name: &str, args: &[&str]) -> Option<Fixed> {
        self.external(name, args, |sim, a, b| {
            sim.path_queries = sim.path_queries.saturating_add(1);
            sim.steps(a, b)
        })
    }

    /// The optimistic estimate of [`Self::evaluate`]: a traverse goes straight (the Manhattan distance),
    /// around no obstacle, between two free cells; no path search.
    pub fn estimate(&mut self, name: &str, args: &[&str]) -> Option<Fixed> {
        self.external(name, args, |sim, a, b| (sim.map.is_free(a) && sim.map.is_free(b)).then(|| manhattan(a, b)))
    }

    /// How many traverses [`Self::evaluate`] costed with the path planner (each may search a path; the
    /// PTU model is not counted), for the benchmarks.
    pub fn path_queries(&self) -> u64 {
        self.path_queries
    }

    /// An external function of two cells, with the traverse's length in grid steps from `steps`.
    fn external(
        &mut self,
        name: &str,
        args: &[&str],
        steps: impl FnOnce(&mut Sim, Cell, Cell) -> Option<i64>,
    ) -> Option<Fixed> {
        let (a, b) = (cell(args.first()?)?, cell(args.get(1)?)?);
        if a == b {
            return None;
        }
        let p = self.params;
        let value = match name {
            "connected" => steps(self, a, b).map(|_| 1),
            "pathplanner_time" => steps(self, a, b).map(|s| s.saturating_mul(p.step_seconds)),
            "pathplanner_battery" => steps(self, a, b).map(|s| s.saturating_mul(p.step_energy)),
            "ptu_time" => p.ptu_seconds(a, b),
            _ => None,
        };
        value.map(Fixed::from_int)
    }
}

/// One device of a shared simulated rover (an index of [`DEVICES`]).
pub struct SimDevice<'s> {
    pub sim: &'s RefCell<Sim>,
    pub device: usize,
}

impl Device for SimDevice<'_> {
    fn command(&mut self, value: &Value, now: Time) -> Result<(), DeviceError> {
        self.sim.try_borrow_mut().map_err(|_| DeviceError::Fault)?.command(self.device, value, now)
    }

    fn stop(&mut self, now: Time) {
        if let Ok(mut sim) = self.sim.try_borrow_mut() {
            sim.stop(self.device, now);
        }
    }

    fn init(&mut self, now: Time) {
        if let Ok(mut sim) = self.sim.try_borrow_mut() {
            sim.init(self.device, now);
        }
    }

    fn state(&mut self, now: Time) -> Value {
        self.sim.try_borrow_mut().map(|mut sim| sim.state(self.device, now)).unwrap_or_default()
    }
}

/// The path planner and PTU model of a shared simulated rover: the external functions of the rover
/// domain.
pub struct PathPlanner<'s> {
    pub sim: &'s RefCell<Sim>,
}

impl ExternalFunctions for PathPlanner<'_> {
    fn evaluate(&mut self, name: &str, args: &[&str]) -> Option<Fixed> {
        self.sim.try_borrow_mut().ok()?.evaluate(name, args)
    }

    fn estimate(&mut self, name: &str, args: &[&str]) -> Option<Fixed> {
        self.sim.try_borrow_mut().ok()?.estimate(name, args)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::string::ToString;

    #[test]
    fn the_search_goes_around_obstacles() {
        let mut map = Map::open(7, 7).unwrap();
        let mut reach = Reach::default();
        assert_eq!(map.steps((0, 0), (4, 5), &mut reach), Some(9));
        // A wall at x = 2 from y = 0 to 5 forces a detour through y = 6.
        for y in 0..6 {
            map.block((2, y));
        }
        assert_eq!(map.steps((0, 0), (4, 0), &mut reach), Some(4 + 12));
        assert_eq!(map.steps((0, 0), (4, 5), &mut reach), Some(9 + 2));
        assert_eq!(map.steps((0, 0), (2, 3), &mut reach), None);
        assert_eq!(map.steps((0, 0), (9, 9), &mut reach), None);
        assert_eq!(map.steps((3, 3), (3, 3), &mut reach), Some(0));
        // Walled in: no path at all.
        map.block((2, 6));
        assert_eq!(map.steps((0, 0), (4, 0), &mut reach), None);
    }

    #[test]
    fn the_largest_map_is_searched_to_its_far_corner() {
        let side = MAX_MAP_SIDE as i64;
        let mut map = Map::open(side, side).unwrap();
        let mut reach = Reach::default();
        assert_eq!(map.steps((0, 0), (side - 1, side - 1), &mut reach), Some(2 * (side - 1)));
        // A serpentine: walls on every other column, open at alternate ends.
        for x in (1..side).step_by(2) {
            for y in 0..side {
                let gap = if (x / 2) % 2 == 0 { side - 1 } else { 0 };
                if y != gap {
                    map.block((x, y));
                }
            }
        }
        let columns = side / 2;
        assert_eq!(map.steps((0, 0), (side - 2, 0), &mut reach), Some((side - 2) + columns * (side - 1)));
        assert_eq!(Map::open(side + 1, 1), Err(Limit::MapSide));
        assert_eq!(Map::open(1, side + 1), Err(Limit::MapSide));
    }

    #[test]
    fn the_radio_reaches_ground_only_inside_a_window_that_is_not_lost() {
        let mut sim = Sim::new(Map::open(3, 3).unwrap(), 10);
        assert!(sim.visible(0, 1_000), "no windows: always visible");
        sim.add_window(10, 20).unwrap();
        sim.add_window(30, 40).unwrap();
        assert!(sim.visible(10, 20) && sim.visible(32, 37));
        assert!(!sim.visible(5, 12) && !sim.visible(18, 32));
        sim.add_fault(Fault::LoseWindow { nth: 2 }).unwrap();
        assert!(sim.visible(10, 15) && !sim.visible(30, 35));
        for i in 2..MAX_SIM_WINDOWS {
            sim.add_window(100 * i as i64, 100 * i as i64 + 10).unwrap();
        }
        assert_eq!(sim.add_window(0, 1), Err(Limit::SimWindows));
    }

    #[test]
    fn the_power_device_reports_the_battery_and_its_drops() {
        let mut sim = Sim::new(Map::open(3, 3).unwrap(), 50);
        sim.add_fault(Fault::BatteryDrop { second: 5, units: 20 }).unwrap();
        let level = |sim: &mut Sim, s: i64| sim.state(POWER, Time(s * 1_000_000)).to_string();
        assert_eq!(level(&mut sim, 0), "Level(50)");
        assert_eq!(level(&mut sim, 5), "Level(30)");
        assert_eq!(level(&mut sim, 6), "Level(30)", "a drop happens once");
        sim.add_fault(Fault::BatteryDrop { second: 7, units: 45 }).unwrap();
        assert_eq!(level(&mut sim, 7), "Level(0)", "a drop beyond what is left empties the battery");
        let refused = sim.command(POWER, &Value::new("Level", &["1"]).unwrap(), Time(0));
        assert_eq!(refused, Err(DeviceError::Unknown));
        assert_eq!(sim.pop_record(), None, "a command to Power is not recorded");
        let drive = sim.command(ROBOT_BASE, &Value::new("GoingTo", &["w1-0"]).unwrap(), Time(8_000_000));
        assert_eq!((drive, sim.battery, sim.at), (Err(DeviceError::Fault), 0, (0, 0)), "no drive on an empty battery");
    }

    fn v(text: &str) -> Value {
        Value::parse(text).unwrap()
    }

    fn s(t: i64) -> Time {
        Time(t * 1_000_000)
    }

    #[test]
    fn a_drive_costs_its_steps_and_is_shown_once_even_when_it_takes_no_time() {
        let sim = RefCell::new(Sim::new(Map::open(7, 7).unwrap(), 100));
        let mut base = SimDevice { sim: &sim, device: ROBOT_BASE };
        let mut ptu = SimDevice { sim: &sim, device: PTU };
        assert_eq!(base.state(s(0)).to_string(), "At(w0-0)");
        base.command(&v("GoingTo(w2-1)"), s(0)).unwrap();
        assert_eq!(sim.borrow().battery, 97, "charged at the start");
        assert_eq!(base.command(&v("GoingTo(w1-1)"), s(1)), Err(DeviceError::Busy));
        assert_eq!(base.state(s(29)).to_string(), "GoingTo(w2-1)");
        assert_eq!(base.state(s(30)).to_string(), "At(w2-1)");
        // The PTU already points there: the activity takes no time and is still seen once.
        ptu.command(&v("PointingTo(h0-0)"), s(30)).unwrap();
        assert_eq!(ptu.state(s(30)).to_string(), "PointingTo(h0-0)");
        assert_eq!(ptu.state(s(30)).to_string(), "At(h0-0)");
        ptu.command(&v("PointingTo(h35-45)"), s(31)).unwrap();
        assert_eq!(ptu.state(s(34)).to_string(), "PointingTo(h35-45)");
        assert_eq!(ptu.state(s(35)).to_string(), "At(h35-45)", "80 degrees at 20 a second: 4 s");
        assert_eq!(base.command(&v("GoingTo(w9-9)"), s(40)), Err(DeviceError::Fault), "off the grid");
        assert_eq!(base.command(&v("Drilling"), s(40)), Err(DeviceError::Unknown));
        let mut records = std::vec::Vec::new();
        while let Some(r) = sim.borrow_mut().pop_record() {
            records.push(r);
        }
        let commands: std::vec::Vec<(i64, std::string::String)> = records
            .iter()
            .map(|r| match r {
                Record::Command(t, v) => (t.0 / 1_000_000, v.to_string()),
                other => panic!("{other:?}"),
            })
            .collect();
        let at = |t, c: &str| (t, std::string::String::from(c));
        let expected = [
            at(0, "GoingTo(w2-1)"),
            at(1, "GoingTo(w1-1)"),
            at(30, "PointingTo(h0-0)"),
            at(31, "PointingTo(h35-45)"),
            at(40, "GoingTo(w9-9)"),
            at(40, "Drilling"),
        ];
        assert_eq!(commands, expected);
    }

    #[test]
    fn faults_divert_lose_delay_and_fail_the_nth_command() {
        let mut sim = Sim::new(Map::open(7, 7).unwrap(), 100);
        sim.add_fault(Fault::Divert { nth: 1, at: (4, 2) }).unwrap();
        sim.add_fault(Fault::Lose { device: ROBOT_BASE, nth: 2 }).unwrap();
        sim.add_fault(Fault::Delay { device: CAMERA, nth: 1, seconds: 5 }).unwrap();
        sim.add_fault(Fault::Fail { device: CAMERA, nth: 2 }).unwrap();
        sim.command(ROBOT_BASE, &v("GoingTo(w5-2)"), s(0)).unwrap();
        assert_eq!(sim.state(ROBOT_BASE, s(0)).to_string(), "GoingTo(w5-2)");
        assert_eq!(sim.state(ROBOT_BASE, s(70)).to_string(), "At(w4-2)", "diverted");
        assert_eq!(sim.battery, 93);
        sim.command(ROBOT_BASE, &v("GoingTo(w4-5)"), s(71)).unwrap();
        assert_eq!(sim.battery, 93, "a lost command costs nothing");
        assert_eq!(sim.state(ROBOT_BASE, s(72)).to_string(), "At(w4-2)", "and never runs");
        sim.command(CAMERA, &v("TakingPicture(f1)"), s(80)).unwrap();
        assert_eq!(sim.state(CAMERA, s(86)).to_string(), "TakingPicture(f1)", "2 s and 5 more");
        assert_eq!(sim.state(CAMERA, s(87)).to_string(), "Idle");
        sim.command(CAMERA, &v("TakingPicture(f2)"), s(90)).unwrap();
        assert_eq!(sim.state(CAMERA, s(90)).to_string(), "TakingPicture(f2)");
        assert_eq!(sim.state(CAMERA, s(92)).to_string(), "Failed");
        assert_eq!(sim.state(CAMERA, s(93)).to_string(), "Failed", "until the next command");
        sim.command(CAMERA, &v("TakingPicture(f3)"), s(94)).unwrap();
        assert_eq!(sim.state(CAMERA, s(94)).to_string(), "TakingPicture(f3)");
        let pictures: std::vec::Vec<Record> =
            core::iter::from_fn(|| sim.pop_record()).filter(|r| matches!(r, Record::Picture(..))).collect();
        let picture = |f| Record::Picture(Name::new(f).unwrap(), (4, 2), (0, 0));
        assert_eq!(pictures, [picture("f1"), picture("f2"), picture("f3")]);
    }

    #[test]
    fn a_transmission_outside_a_window_fails_and_sends_nothing() {
        let sim = RefCell::new(Sim::new(Map::open(7, 7).unwrap(), 100));
        sim.borrow_mut().add_window(10, 20).unwrap();
        let mut radio = SimDevice { sim: &sim, device: COMMUNICATION };
        radio.command(&v("Communicating(f1)"), s(12)).unwrap();
        assert_eq!(radio.state(s(12)).to_string(), "Communicating(f1)");
        assert_eq!(radio.state(s(17)).to_string(), "Idle");
        radio.command(&v("Communicating(f2)"), s(16)).unwrap();
        assert_eq!(radio.state(s(16)).to_string(), "Communicating(f2)");
        assert_eq!(radio.state(s(21)).to_string(), "Failed", "it would end after the window closes");
        radio.stop(s(22));
        let sent: std::vec::Vec<Record> = core::iter::from_fn(|| sim.borrow_mut().pop_record())
            .filter(|r| !matches!(r, Record::Command(_, v) if v.state.as_str() != "Stop"))
            .collect();
        assert_eq!(sent, [Record::Sent(Name::new("f1").unwrap()), Record::Command(s(22), v("Stop"))]);
    }

    #[test]
    fn the_path_planner_answers_the_rover_domain_s_external_functions() {
        let sim = RefCell::new(Sim::new(Map::open(7, 7).unwrap(), 100));
        for y in 0..6 {
            sim.borrow_mut().map.block((3, y));
        }
        let mut paths = PathPlanner { sim: &sim };
        let f = |paths: &mut PathPlanner<'_>, name, a, b| paths.evaluate(name, &[a, b]).map(Fixed::raw);
        assert_eq!(f(&mut paths, "connected", "w0-0", "w5-2"), Some(1_000_000));
        assert_eq!(f(&mut paths, "pathplanner_time", "w0-0", "w5-2"), Some(150_000_000), "15 steps around");
        assert_eq!(f(&mut paths, "pathplanner_battery", "w0-0", "w5-2"), Some(15_000_000));
        assert_eq!(f(&mut paths, "connected", "w0-0", "w3-2"), None, "blocked");
        assert_eq!(f(&mut paths, "connected", "w0-0", "w0-0"), None, "the same waypoint");
        assert_eq!(f(&mut paths, "ptu_time", "h0-0", "h55-45"), Some(5_000_000));
        // A slew shorter than a second's takes a second, not none (a zero-length action plans nothing).
        assert_eq!(f(&mut paths, "ptu_time", "h0-0", "h-10--5"), Some(1_000_000));
        assert_eq!(f(&mut paths, "ptu_time", "h0-0", "h21-0"), Some(2_000_000));
        assert_eq!(f(&mut paths, "teleport", "w0-0", "w5-2"), None);
    }

    #[test]
    fn the_record_ring_counts_what_it_drops() {
        let mut sim = Sim::new(Map::open(7, 7).unwrap(), 100);
        for i in 0..MAX_SIM_RECORDS + 3 {
            let _ = sim.command(CAMERA, &v("Drilling"), s(i as i64));
        }
        assert_eq!(sim.lost_records(), 3);
        assert_eq!(sim.pop_record(), Some(Record::Command(s(0), v("Drilling"))), "the oldest are kept");
    }
}
