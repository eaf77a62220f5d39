//! Flexible plans: every schedule picked inside the windows of the network is a valid plan.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use gotcha_core::flex::{self, FlexScratch};
use gotcha_core::ground::Grounder;
use gotcha_core::pddl::{Domain, Problem};
use gotcha_core::plan::Plan;
use gotcha_core::plan::search::{Planner, Progress, Solution};
use gotcha_core::plan::validate::{Validator, validate};
use gotcha_core::stn::{Point, Stn};
use gotcha_core::task::Task;
use gotcha_core::time::{Duration, Time};
use gotcha_hosted::boxed;
use std::time::Instant;

fn read(rel: &str) -> &'static str {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel);
    String::leak(std::fs::read_to_string(path).unwrap())
}

/// Grounds and plans to the first plan, as `gotcha plan --first` does (deterministic), polished.
fn first_plan(domain: &str, problem: &str) -> (Box<Domain<'static>>, Box<Problem<'static>>, Box<Task>, Solution) {
    let mut d = Box::new(Domain::new());
    d.parse(read(domain)).unwrap();
    let mut p = Box::new(Problem::new());
    p.parse(read(problem), &d).unwrap();
    let mut task: Box<Task> = boxed();
    boxed::<Grounder>().ground(&d, &p, &mut task).unwrap();
    let mut planner: Box<Planner> = boxed();
    planner.start(&task).unwrap();
    let started = Instant::now();
    while planner.best().is_none() && started.elapsed().as_secs() < 60 {
        if let Progress::Done(_) = planner.step(&task, 16) {
            break;
        }
    }
    planner.polish(&task);
    let solution = planner.best().unwrap_or_else(|| panic!("{problem}: no plan")).clone();
    (d, p, task, solution)
}

/// xorshift64: deterministic and dependency-free.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    /// In `[lo, hi]`, the ends a quarter of the time each.
    fn pick(&mut self, lo: i64, hi: i64) -> i64 {
        match self.next() % 4 {
            0 => lo,
            1 => hi,
            _ => lo + (self.next() % ((hi - lo) as u64 + 1)) as i64,
        }
    }
}

/// Builds the flexible plan and returns (steps, steps whose start can move, microseconds to build+close).
fn sample(domain: &str, problem: &str, seed: u64) -> (usize, usize, u128) {
    let (d, p, task, solution) = first_plan(domain, problem);
    let mut stn: Box<Stn> = boxed();
    let mut scratch: Box<FlexScratch> = boxed();
    let started = Instant::now();
    let flexible = flex::build(&task, &solution, solution.makespan, &mut stn, &mut scratch).unwrap();
    let micros = started.elapsed().as_micros();
    let n = solution.steps.len();
    assert_eq!(flexible.steps.len(), n);
    let windows: Vec<_> = (0..n).map(|i| flexible.window(&stn, i).unwrap()).collect();
    for (i, (w, &(_, placement))) in windows.iter().zip(&solution.steps).enumerate() {
        // The plan's own schedule is inside the windows, durations fixed, everything within the horizon.
        assert!(w.start.0 <= placement.start && placement.start <= w.start.1, "{problem} step {i}: {w:?}");
        assert_eq!(w.duration, (placement.duration, placement.duration));
        assert!(w.start.0 >= Time::ZERO && w.end.1 <= solution.makespan, "{problem} step {i}: {w:?}");
    }
    let flexible_steps = windows.iter().filter(|w| w.start.1 > w.start.0).count();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| (windows[i].start.0, i));
    let base = Plan::from_solution(&task, &solution);
    let metric = task.metric;
    let mut rng = Rng(seed);
    let mut validator: Box<Validator> = boxed();
    for round in 0..50 {
        flex::build(&task, &solution, solution.makespan, &mut stn, &mut scratch).unwrap();
        let mut plan = base.clone();
        for &i in &order {
            let w = flexible.window(&stn, i).unwrap();
            assert!(w.start.0 <= w.start.1, "{problem} round {round} step {i}: empty window");
            let t = rng.pick(w.start.0.0, w.start.1.0);
            stn.tighten(Point::ORIGIN, flexible.steps[i].start, Duration(t), Duration(t)).unwrap();
            plan.steps[i].start = Time(t);
        }
        let report = validate(&d, &p, &plan, &mut validator).unwrap_or_else(|e| {
            panic!("{problem} round {round}: {}\n{}", e.display(&d, &p, &plan), plan.display(&d, &p))
        });
        assert!(report.makespan <= solution.makespan);
        assert_eq!(report.makespan, plan.makespan());
        // Same constant and penalties, the metric's time term at the new makespan.
        let shift = metric.per_time.checked_mul(solution.makespan.since(report.makespan).seconds()).unwrap();
        let expected = solution.metric.checked_sub(shift).unwrap();
        assert_eq!(report.metric.unwrap_or(report.makespan.seconds()), expected, "{problem} round {round}");
    }
    (n, flexible_steps, micros)
}

#[test]
fn schedules_sampled_inside_the_windows_are_valid() {
    let mut cases = vec![
        ("domains/rover/domain.pddl".to_string(), "domains/rover/seed.pddl".to_string()),
        ("domains/rover/domain.pddl".to_string(), "tests/bench/gotcha/p01-g5.pddl".to_string()),
    ];
    for suite in ["rovers-time", "satellite-time"] {
        for i in 1..=4 {
            let dir = format!("tests/bench/ipc2002/{suite}");
            cases.push((format!("{dir}/domain.pddl"), format!("{dir}/instances/instance-{i}.pddl")));
        }
    }
    let mut largest = (0, 0, String::new());
    for (k, (domain, problem)) in cases.iter().enumerate() {
        let (steps, flexible, micros) = sample(domain, problem, 0x9E37_79B9_7F4A_7C15 ^ k as u64);
        println!("{problem}: {steps} steps, {flexible} with a movable start, built and closed in {micros} us");
        if k == 0 {
            assert!(flexible > 0, "the seed plan's windows are not all points");
        }
        if steps > largest.0 {
            largest = (steps, micros, problem.clone());
        }
    }
    println!("largest: {} ({} steps) built and closed in {} us", largest.2, largest.0, largest.1);
}

#[test]
fn the_seed_plan_prints_as_tokens_on_the_rover_timelines() {
    use gotcha_hosted::planning::{self, Options};
    let mut d = Box::new(Domain::new());
    d.parse(read("domains/rover/domain.pddl")).unwrap();
    let mut p = Box::new(Problem::new());
    p.parse(read("domains/rover/seed.pddl"), &d).unwrap();
    // The best plan after the first slice that has one: the search, which takes the turn after a first
    // plan, sends f2 too within that slice.
    let options = Options { time_limit: std::time::Duration::from_secs(60), first: true, ..Options::default() };
    let run = planning::run(&d, &p, options).unwrap();
    let text = planning::timelines(&d, &p, &run, read("domains/rover/timelines.txt")).unwrap();
    assert_eq!(
        text.lines().collect::<Vec<_>>(),
        [
            "Camera.TakingPicture(f1) start [90.000, 90.000] end [92.000, 92.000] duration [2.000, 2.000]",
            "Camera.TakingPicture(f2) start [132.000, 132.000] end [134.000, 134.000] duration [2.000, 2.000]",
            "Communication.Communicating(f1) start [92.001, 129.000] end [97.001, 134.000] duration [5.000, 5.000]",
            "Communication.Communicating(f2) start [134.001, 134.001] end [139.001, 139.001] duration [5.000, 5.000]",
            "PTU.PointingTo(h35-45) start [0.000, 86.000] end [4.000, 90.000] duration [4.000, 4.000]",
            "PTU.PointingTo(h55-45) start [92.000, 131.000] end [93.000, 132.000] duration [1.000, 1.000]",
            "RobotBase.GoingTo(w4-5) start [0.000, 0.000] end [90.000, 90.000] duration [90.000, 90.000]",
            "RobotBase.GoingTo(w5-2) start [92.000, 92.000] end [132.000, 132.000] duration [40.000, 40.000]",
        ]
    );
    // A mapping naming an action the domain lacks is refused with its line.
    let err = planning::timelines(&d, &p, &run, "# x\nfly Air Flying 0\n").unwrap_err();
    assert_eq!(err, "line 2: the domain has no such action");
}

#[test]
fn a_duration_left_open_by_the_domain_stays_open_in_the_windows() {
    let (_, _, task, solution) = first_plan("tests/data/stretch-domain.pddl", "tests/data/stretch-problem.pddl");
    let mut stn: Box<Stn> = boxed();
    let plan = flex::build(&task, &solution, Time(30_000_000), &mut stn, &mut boxed::<FlexScratch>()).unwrap();
    let drive = (0..plan.steps.len()).find(|&i| task.action(solution.steps[i].0).unwrap().schema == 0).unwrap();
    let picture = 1 - drive;
    // The planner took the shortest drive (2 s); execution may take up to 10 s, and the picture waits.
    assert_eq!(solution.steps[drive].1.duration, Duration(2_000_000));
    assert_eq!(plan.window(&stn, drive).unwrap().duration, (Duration(2_000_000), Duration(10_000_000)));
    assert_eq!(plan.window(&stn, picture).unwrap().start, (Time(2_000_000), Time(29_000_000)));
}
