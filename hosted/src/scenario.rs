//! Scenario files: a mission on the simulated rover written as TOML (`domains/rover/scenarios/*.toml`),
//! read into a [`Scenario`]. Paths in a file are relative to the file.
//!
//! ```toml
//! description = "the seed mission, its goals uplinked as an E4 file"
//! ticks = 300            # simulated seconds
//! level = "E4"           # the autonomy level at the start (default E4)
//! budget = 16            # deliberation steps per tick (default 16)
//! expect = "goals"       # or "autonomy-lowered": what `gotcha run` exits 0 for (below)
//! seed = 7               # draws [map] random_obstacles (default 0)
//! keys = "../keys/lab.keys"  # the rover's telecommand keys (crate::keys): a MAC is then required on
//!                        # every file; without, files sealed with a CRC only are taken (the laboratory)
//!
//! [map]
//! width = 7
//! height = 7
//! obstacles = [[3, 0], [3, 1]]   # blocked cells, [x, y]
//! random_obstacles = 0           # more blocked cells drawn from the seed (never the start)
//!
//! [rover]
//! at = "w0-0"            # start (default w0-0)
//! battery = 100          # units (default 100)
//! # initial = "../initial.pddl"  # the Planning Reactor's initial problem, instead of one generated from
//! #                              # the rover, its battery and the windows
//!
//! [comm]
//! windows = [[0, 100], [200, 400]]   # [start, end) seconds the radio reaches ground; default: always
//!
//! [uplink]
//! dir = "../../../target/uplink"     # a folder watched as `gotcha run --uplink DIR` does
//!
//! [[goal]]               # a goal posted by ground at a tick (most scenarios uplink an E4 file instead)
//! tick = 0
//! file = "f1"
//! waypoint = "w4-5"
//! heading = "h35-45"
//! priority = 10          # >= 10 hard
//! deadline = 900         # optional, seconds
//!
//! [[tc]]                 # a telecommand file uplinked at a tick: a file, or a body sealed on load
//! tick = 0               # (with a MAC under the scenario's only active key, or `key = ID`; with
//! file = "../tc/e4-goals.tc"  # `key = ID` a file is authenticated on load too; else with a CRC)
//!
//! [[tc]]
//! tick = 5
//! body = """
//! TCFILE 7 LEVEL
//! LEVEL E4
//! """
//!
//! [[fault]]              # kind: divert, lose, delay, fail, lose-window, battery-drop, reset
//! kind = "divert"        # the nth drive ends at `at`
//! nth = 1
//! at = "w4-2"
//! # kind = "lose",  device = "RobotBase", nth = 1            the command is silently lost
//! # kind = "delay", device = "Camera", nth = 1, seconds = 5  it takes longer
//! # kind = "fail",  device = "Camera", nth = 1               it ends in Failed
//! # kind = "lose-window", nth = 1                            the radio fails during the nth window
//! # kind = "battery-drop", tick = 50, units = 30             the battery falls at a tick
//! # kind = "reset", tick = 30, seconds = 5                   a processor reset before tick 30: the
//! #   devices stop, the controller is down 5 s (at least 1) and starts again from its checkpoint
//! ```
//!
//! `expect = "goals"` (the default) is met when every hard goal on the Mission timeline was achieved;
//! `"autonomy-lowered"` when the autonomy level was lowered on board (no plan reaches a hard goal).

use crate::mission::{GoalAt, Outcome, Reset, Scenario};
use crate::uplink::{authenticated, sealed};
use gotcha_core::limits::Limit;
use gotcha_core::sim::{Cell, Fault, Map, cell, device};
use gotcha_core::tc::Level;
use serde::Deserialize;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[serde(default)]
    description: String,
    ticks: u32,
    #[serde(default)]
    level: Option<String>,
    #[serde(default)]
    budget: Option<u32>,
    #[serde(default)]
    expect: Option<String>,
    #[serde(default)]
    seed: u64,
    #[serde(default)]
    keys: Option<String>,
    map: MapFile,
    #[serde(default)]
    rover: RoverFile,
    #[serde(default)]
    comm: CommFile,
    #[serde(default)]
    uplink: Option<UplinkFile>,
    #[serde(default)]
    goal: Vec<GoalFile>,
    #[serde(default)]
    tc: Vec<TcFile>,
    #[serde(default)]
    fault: Vec<FaultFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MapFile {
    width: i64,
    height: i64,
    #[serde(default)]
    obstacles: Vec<[i64; 2]>,
    #[serde(default)]
    random_obstacles: usize,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RoverFile {
    at: Option<String>,
    battery: Option<i64>,
    initial: Option<String>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct CommFile {
    #[serde(default)]
    windows: Vec<[i64; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct UplinkFile {
    dir: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GoalFile {
    tick: u32,
    file: String,
    waypoint: String,
    heading: String,
    priority: u8,
    deadline: Option<i64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TcFile {
    tick: u32,
    file: Option<String>,
    body: Option<String>,
    key: Option<u16>,
}

#[derive(Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
enum FaultFile {
    Divert { nth: usize, at: String },
    Lose { device: String, nth: usize },
    Delay { device: String, nth: usize, seconds: i64 },
    Fail { device: String, nth: usize },
    LoseWindow { nth: usize },
    BatteryDrop { tick: u32, units: i64 },
    Reset { tick: u32, seconds: u32 },
}

/// What a run of the scenario should end with, for `gotcha run`'s exit status.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub enum Expect {
    /// Every hard mission goal achieved.
    #[default]
    Goals,
    /// The autonomy level lowered on board.
    AutonomyLowered,
}

impl Expect {
    pub fn met(self, out: &Outcome) -> bool {
        match self {
            Expect::Goals => {
                let (achieved, hard) = out.achieved(true);
                achieved == hard
            }
            Expect::AutonomyLowered => out.autonomy_lowered(),
        }
    }
}

/// A scenario file, read.
#[derive(Clone, Debug)]
pub struct Loaded {
    pub path: PathBuf,
    pub description: String,
    pub scenario: Scenario,
    pub expect: Expect,
    /// The `[uplink] dir`, relative to the working directory.
    pub uplink: Option<PathBuf>,
}

/// Reads a scenario file.
///
/// # Errors
/// `FILE: ...` with the I/O or TOML error (its line, column and source line), or what is wrong with a
/// field.
pub fn load(path: &Path) -> Result<Loaded, String> {
    let at = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let text = std::fs::read_to_string(path).map_err(|e| at(&e))?;
    parse(&text, path).map_err(|e| at(&e))
}

/// Reads a scenario from `text`; `path` is where its relative paths start from.
///
/// # Errors
/// As [`load`], without the file name.
pub fn parse(text: &str, path: &Path) -> Result<Loaded, String> {
    let file: File = toml::from_str(text).map_err(|e| e.to_string())?;
    let base = path.parent().unwrap_or(Path::new("."));
    let relative = |p: &str| base.join(p);
    let read = |what: &str, p: &str| {
        std::fs::read_to_string(relative(p)).map_err(|e| format!("{what} {}: {e}", relative(p).display()))
    };
    let waypoint = |what: &str, name: &str| {
        cell(name).filter(|_| name.starts_with('w')).ok_or(format!("{what}: '{name}' is not a waypoint wX-Y"))
    };
    let device = |name: &str| {
        device(name).ok_or(format!("unknown device '{name}' (RobotBase, PTU, Camera, Communication, Power)"))
    };
    let mut s = Scenario::seed();
    s.goals.clear();
    s.ticks = file.ticks;
    if let Some(level) = &file.level {
        s.level = Level::parse(level).ok_or(format!("level: '{level}' is not E1, E2, E3 or E4"))?;
    }
    if let Some(budget) = file.budget {
        s.budget = budget;
    }
    let expect = match file.expect.as_deref() {
        None | Some("goals") => Expect::Goals,
        Some("autonomy-lowered") => Expect::AutonomyLowered,
        Some(other) => return Err(format!("expect: '{other}' is not \"goals\" or \"autonomy-lowered\"")),
    };
    let (width, height) = (file.map.width, file.map.height);
    s.map = Map::open(width, height).map_err(|l| format!("map: {width} x {height} cells, a side longer than {l}"))?;
    let mut obstacles: BTreeSet<Cell> = file.map.obstacles.iter().map(|&[x, y]| (x, y)).collect();
    if let Some(at) = &file.rover.at {
        s.start = waypoint("rover.at", at)?;
    }
    if let Some(battery) = file.rover.battery {
        s.battery = battery;
    }
    let start = s.start;
    random_obstacles(&mut obstacles, (width, height), file.map.random_obstacles, file.seed, start);
    for &c in &obstacles {
        s.map.block(c);
    }
    if let Some(initial) = &file.rover.initial {
        s.initial = Some(read("rover.initial", initial)?);
    }
    s.windows = file.comm.windows.iter().map(|&[a, b]| (a, b)).collect();
    if let Some(&[a, b]) = file.comm.windows.iter().find(|[a, b]| a >= b) {
        return Err(format!("comm.windows: [{a}, {b}] is empty"));
    }
    for g in file.goal {
        waypoint("goal.waypoint", &g.waypoint)?;
        s.goals.push(GoalAt {
            tick: g.tick,
            file: g.file,
            waypoint: g.waypoint,
            heading: g.heading,
            priority: g.priority,
            deadline: g.deadline,
        });
    }
    if let Some(keys) = &file.keys {
        s.keys = crate::keys::load(&relative(keys))?;
        s.keyring().map_err(|l| format!("keys: {} keys, more than {l}", s.keys.len()))?;
    }
    for (i, tc) in file.tc.iter().enumerate() {
        let signing = || crate::keys::signing_key(&s.keys, tc.key).map_err(|e| format!("[[tc]] {}: {e}", i + 1));
        let text = match (&tc.file, &tc.body) {
            (Some(p), None) if tc.key.is_some() => authenticated(&read("tc file", p)?, &signing()?),
            (Some(p), None) => read("tc file", p)?,
            (None, Some(body)) if !s.keys.is_empty() => authenticated(body, &signing()?),
            (None, Some(body)) => sealed(body),
            _ => return Err(format!("[[tc]] {}: give either file or body", i + 1)),
        };
        s.uplinks.push((tc.tick, text));
    }
    for (i, f) in file.fault.iter().enumerate() {
        let fault = match f {
            FaultFile::Divert { nth, at } => Fault::Divert { nth: *nth, at: waypoint("fault.at", at)? },
            FaultFile::Lose { device: d, nth } => Fault::Lose { device: device(d)?, nth: *nth },
            FaultFile::Delay { device: d, nth, seconds } => {
                Fault::Delay { device: device(d)?, nth: *nth, seconds: *seconds }
            }
            FaultFile::Fail { device: d, nth } => Fault::Fail { device: device(d)?, nth: *nth },
            FaultFile::LoseWindow { nth } if (1..=s.windows.len()).contains(nth) => Fault::LoseWindow { nth: *nth },
            FaultFile::LoseWindow { nth } => {
                return Err(format!("[[fault]] {}: no communication window {nth} in [comm] windows", i + 1));
            }
            FaultFile::BatteryDrop { tick, units } => Fault::BatteryDrop { second: i64::from(*tick), units: *units },
            FaultFile::Reset { tick, seconds } => {
                s.resets.push(Reset { tick: *tick, down: (*seconds).max(1) });
                continue;
            }
        };
        s.faults.push(fault);
    }
    s.rover().map_err(|l| match l {
        Limit::SimWindows => format!("comm.windows: {} windows, more than {l}", s.windows.len()),
        Limit::SimFaults => format!("[[fault]]: {} faults, more than {l}", s.faults.len()),
        _ => format!("the simulated rover: {l}"),
    })?;
    let uplink = file.uplink.map(|u| relative(&u.dir));
    Ok(Loaded { path: path.to_path_buf(), description: file.description, scenario: s, expect, uplink })
}

/// Adds `count` more cells of the `(width, height)` grid to `obstacles`, drawn from `seed`
/// (splitmix64), never `keep`.
fn random_obstacles(obstacles: &mut BTreeSet<Cell>, (width, height): (i64, i64), count: usize, seed: u64, keep: Cell) {
    let cells = width * height;
    let mut state = seed;
    let mut next = || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    // Room for them all: every cell but `keep` and those already blocked.
    let target = (obstacles.len() + count).min((cells - 1).max(0) as usize);
    while obstacles.len() < target {
        let i = (next() % cells as u64) as i64;
        let c = (i % width, i / width);
        if c != keep {
            obstacles.insert(c);
        }
    }
}

impl Loaded {
    /// The built-in seed mission ([`Scenario::seed`]).
    pub fn seed() -> Loaded {
        Loaded {
            path: PathBuf::from("(built-in seed mission)"),
            description: "the paper's seed mission: 7x7 grid, rover at w0-0; G1 f1 at w4-5 h35-45 (hard), \
                          G2 f2 at w5-2 h55-45 (soft, priority 8)"
                .to_string(),
            scenario: Scenario::seed(),
            expect: Expect::Goals,
            uplink: None,
        }
    }
}
