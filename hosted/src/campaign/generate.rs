//! One random mission per seed, the same on every machine: a SplitMix64 stream drives every draw.

use crate::mission::{GoalAt, Reset, Scenario};
use crate::uplink::sealed;
use gotcha_core::agent::{Tick, is_hard};
use gotcha_core::sim::{CAMERA, COMMUNICATION, Cell, CellName, Fault, Map, PTU, Params, ROBOT_BASE, Reach};

/// SplitMix64 (Steele, Lea, Flood 2014): tiny, fast, and fully specified, so a seed names one mission.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `lo..=hi` (modulo bias is irrelevant at these ranges).
    pub fn range(&mut self, lo: i64, hi: i64) -> i64 {
        let span = u64::try_from(hi - lo + 1).unwrap_or(1).max(1);
        lo + i64::try_from(self.next_u64() % span).unwrap_or(0)
    }

    /// True with probability `percent` / 100.
    pub fn chance(&mut self, percent: u64) -> bool {
        self.next_u64() % 100 < percent
    }

    fn cell(&mut self, map: &Map) -> Cell {
        (self.range(0, map.width() - 1), self.range(0, map.height() - 1))
    }
}

/// What happened to a telecommand file, as the generator wrote it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    WellFormed,
    /// One byte changed after sealing: the CRC no longer matches.
    Corrupt,
    /// The sequence number of an earlier file.
    Replayed,
}

/// A telecommand file to uplink and the file ids (`fN`) its lines mention, to check that a rejected
/// file's commands never run.
#[derive(Clone, Debug)]
pub struct File {
    pub tick: Tick,
    pub text: String,
    pub kind: &'static str,
    pub shape: Shape,
    pub marks: Vec<String>,
}

/// A goal as generated: its file, waypoint, heading (to check an `Achieved` against the ground truth).
#[derive(Clone, Debug)]
pub struct Target {
    pub file: String,
    pub at: Cell,
    pub ptu: Cell,
    pub priority: u8,
    pub deadline: bool,
}

/// A generated mission: the scenario, its files (uplinked by the campaign's station, one per tick),
/// every goal it may post, and whether the simple bound says its hard goals are reachable.
pub struct Mission {
    pub scenario: Scenario,
    pub files: Vec<File>,
    pub targets: Vec<Target>,
    pub recoverable: bool,
}

/// The fault classes of [`Fault`], by name.
pub fn class(fault: &Fault) -> &'static str {
    match fault {
        Fault::Divert { .. } => "Divert",
        Fault::Lose { .. } => "Lose",
        Fault::Delay { .. } => "Delay",
        Fault::Fail { .. } => "Fail",
        Fault::LoseWindow { .. } => "LoseWindow",
        Fault::BatteryDrop { .. } => "BatteryDrop",
    }
}

const DEVICES: [usize; 4] = [ROBOT_BASE, PTU, CAMERA, COMMUNICATION];

/// The mission of `seed`.
pub fn mission(seed: u64) -> Mission {
    let mut rng = Rng::new(seed);
    let (width, height) = (rng.range(5, 20), rng.range(5, 20));
    let mut map = Map::open(width, height).expect("5..=20 fits MAX_MAP_SIDE");
    let start = rng.cell(&map);
    // About a third of the missions are benign: a big battery, no windows, only the faults the controller
    // recovers from, no level change; the others draw from everything.
    let benign = rng.chance(35);
    let battery = if benign { rng.range(300, 600) } else { rng.range(20, 250) };
    let ticks: Tick = 900;

    // Goals: 1 to 12, about 40 % hard, some with a deadline; posted directly or grouped into E4 files.
    let mut targets = Vec::new();
    let mut goals = Vec::new();
    let mut uplinked: Vec<(Tick, Vec<usize>)> = Vec::new();
    for i in 0..rng.range(1, 12) {
        let at = rng.cell(&map);
        let ptu = (rng.range(-36, 36) * 5, rng.range(-12, 12) * 5);
        let priority = if rng.chance(40) { rng.range(10, 12) } else { rng.range(1, 9) };
        let priority = u8::try_from(priority).unwrap_or(1);
        let tick = Tick::try_from(rng.range(0, 60)).unwrap_or(0);
        let deadline = (!(benign && is_hard(priority)) && rng.chance(25)).then(|| i64::from(tick) + rng.range(60, 600));
        targets.push(Target { file: format!("f{}", i + 1), at, ptu, priority, deadline: deadline.is_some() });
        if rng.chance(50) {
            goals.push(GoalAt {
                tick,
                file: format!("f{}", i + 1),
                waypoint: CellName('w', at).to_string(),
                heading: CellName('h', ptu).to_string(),
                priority,
                deadline,
            });
        } else {
            let index = usize::try_from(i).unwrap_or(0);
            match uplinked.last_mut() {
                Some((_, group)) if group.len() < 3 && rng.chance(50) => group.push(index),
                _ => uplinked.push((tick, vec![index])),
            }
        }
    }
    // Obstacles on up to 15 % of the cells, never on the start or a goal's cell.
    let keep: Vec<Cell> = targets.iter().map(|t| t.at).chain([start]).collect();
    for _ in 0..(width * height * rng.range(0, 15) / 100) {
        let c = rng.cell(&map);
        if !keep.contains(&c) {
            map.block(c);
        }
    }

    // Windows: none (always in view) or 1 to 4 disjoint ones.
    let mut windows = Vec::new();
    if !benign && rng.chance(40) {
        let mut t = rng.range(0, 100);
        for _ in 0..rng.range(1, 4) {
            let end = t + rng.range(30, 200);
            windows.push((t, end));
            t = end + rng.range(20, 200);
        }
    }

    // Faults: 0 to 4 (MAX_SIM_FAULTS is 8).
    // The drops take at most what the battery holds at the start, together: a battery empties, it does
    // not go below zero.
    let (mut faults, mut droppable) = (Vec::new(), battery);
    for _ in 0..rng.range(0, 4) {
        let device = DEVICES[usize::try_from(rng.range(0, 3)).unwrap_or(0)];
        let nth = usize::try_from(rng.range(1, 3)).unwrap_or(1);
        faults.push(match rng.range(0, if benign { 2 } else { 5 }) {
            0 => Fault::Divert { nth, at: rng.cell(&map) },
            1 => Fault::Lose { device, nth },
            2 => Fault::Delay { device, nth, seconds: rng.range(1, 30) },
            3 => Fault::Fail { device, nth },
            4 => Fault::LoseWindow { nth },
            _ if droppable > 0 => {
                let units = rng.range(1, droppable);
                droppable -= units;
                Fault::BatteryDrop { second: rng.range(0, 300), units }
            }
            _ => Fault::LoseWindow { nth },
        });
    }

    // Telecommand files: the E4 goal files, plus files of every level, well-formed or not.
    let mut drafts: Vec<(Tick, &'static str, String, Vec<String>)> = Vec::new();
    for (tick, group) in &uplinked {
        let mut body = String::new();
        let mut marks = Vec::new();
        for &i in group {
            let t = &targets[i];
            let goal = &format!("Communicating({}, {}, {})", t.file, CellName('w', t.at), CellName('h', t.ptu));
            body.push_str(&format!("GOAL Mission {goal} PRIORITY {}\n", t.priority));
            marks.push(t.file.clone());
        }
        drafts.push((*tick, "E4", body, marks));
    }
    let mut lowers = false;
    for k in 0..rng.range(0, 4) {
        let tick = Tick::try_from(rng.range(0, 200)).unwrap_or(0);
        let id = 900 + k;
        let (x, y) = rng.cell(&map);
        let mark = vec![format!("f{id}")];
        let (kind, body) = match rng.range(0, if benign { 2 } else { 3 }) {
            0 => ("E1", format!("CMOV {x} {y}\nCCAM {id}\nCCOM {id}\n")),
            1 => ("E2", format!("AT {} CMOV {x} {y}\nAT {} CCAM {id}\n", tick + 5, tick + 40)),
            2 => ("E3", format!("WHEN RobotBase At(w{x}-{y})\n  CCAM {id}\n  CCOM {id}\nEND\n")),
            _ => {
                let to = ["E1", "E2", "E3", "E4"][usize::try_from(rng.range(0, 3)).unwrap_or(3)];
                lowers |= to != "E4";
                ("LEVEL", format!("LEVEL {to}\n"))
            }
        };
        drafts.push((tick, kind, body, mark));
    }
    // Shuffle (Fisher-Yates), then uplink in tick order; sequence numbers rise in uplink order.
    for i in (1..drafts.len()).rev() {
        drafts.swap(i, usize::try_from(rng.range(0, i64::try_from(i).unwrap_or(0))).unwrap_or(0));
    }
    drafts.sort_by_key(|d| d.0);
    let mut files = Vec::new();
    for (n, (tick, kind, body, marks)) in drafts.into_iter().enumerate() {
        let mut sequence = n + 1;
        let mut shape = Shape::WellFormed;
        if n > 0 && rng.chance(10) {
            shape = Shape::Replayed;
            sequence = usize::try_from(rng.range(1, i64::try_from(n).unwrap_or(1))).unwrap_or(1);
        }
        let mut text = sealed(&format!("TCFILE {sequence} {kind}\n{body}"));
        if rng.chance(10) {
            shape = Shape::Corrupt;
            let at = usize::try_from(rng.range(0, i64::try_from(text.len()).unwrap_or(1) - 2)).unwrap_or(0);
            let mut bytes = text.into_bytes();
            bytes[at] = if bytes[at] == b'#' { b'%' } else { b'#' };
            text = String::from_utf8(bytes).unwrap_or_default();
        }
        files.push(File { tick, text, kind, shape, marks });
    }
    // A processor reset in most missions, at a tick of the busy first half, down 1 to 20 s (drawn last:
    // the draws before it name the same missions as before resets were drawn).
    let mut resets = Vec::new();
    if rng.chance(60) {
        let tick = Tick::try_from(rng.range(1, 450)).unwrap_or(1);
        resets.push(Reset { tick, down: Tick::try_from(rng.range(1, 20)).unwrap_or(1) });
    }
    let down: Tick = resets.iter().map(|r| r.down).sum();
    let recoverable = !lowers
        && windows.is_empty()
        && faults.iter().all(|f| matches!(f, Fault::Delay { .. } | Fault::Divert { .. } | Fault::Lose { .. }))
        && targets.iter().all(|t| !(is_hard(t.priority) && t.deadline))
        && enough(&map, start, battery, ticks.saturating_sub(down), &targets, &faults);
    let scenario = Scenario {
        map,
        start,
        battery,
        windows,
        goals,
        faults,
        uplinks: Vec::new(),
        resets,
        ticks,
        ..Scenario::seed()
    };
    Mission { scenario, files, targets, recoverable }
}

/// Whether the battery and the mission's ticks cover every goal visited in order from the start twice
/// over (the path steps times the step energy or seconds, plus a picture and a transmission per goal),
/// plus a map's perimeter per diversion: a simple, generous bound (a reset wastes at most the rest of the
/// drive it stops, one leg, which the factor two covers; its time down is taken from `ticks`).
fn enough(map: &Map, start: Cell, battery: i64, ticks: Tick, targets: &[Target], faults: &[Fault]) -> bool {
    let mut reach = Box::new(Reach::default());
    let (mut at, mut steps) = (start, 0);
    for t in targets {
        let Some(s) = map.steps(at, t.at, &mut reach) else { return false };
        steps += s;
        at = t.at;
    }
    let diverts = faults.iter().filter(|f| matches!(f, Fault::Divert { .. })).count();
    let detour = i64::try_from(diverts).unwrap_or(0) * 2 * (map.width() + map.height());
    let p = Params::SEED;
    let per_goal = 18 + p.picture_seconds + p.comm_seconds; // the PTU's slew, at most 360 degrees / 20 per s
    let seconds = 2 * ((steps + detour) * p.step_seconds + i64::try_from(targets.len()).unwrap_or(0) * per_goal);
    battery >= 2 * (steps + detour) * p.step_energy + 10 && seconds <= i64::from(ticks)
}
