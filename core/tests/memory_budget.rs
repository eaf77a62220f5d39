//! memory-budget.md is the single source of truth for the size of every static structure.
//! It is the flight profile's budget: this package (`gotcha-core`) is always built with it.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use core::mem::size_of;
use gotcha_core::agent::{self, model::Model, planning::PlanningMemory, world::World};
use gotcha_core::flex::{FlexScratch, FlexiblePlan};
use gotcha_core::ground::Grounder;
use gotcha_core::pddl::{Domain, Problem};
use gotcha_core::plan::Plan;
use gotcha_core::plan::search::Planner;
use gotcha_core::plan::validate::Validator;
use gotcha_core::stn::Stn;
use gotcha_core::task::Task;
use gotcha_core::timeline::{Mapping, Tokens};

/// Every top-level static structure, by the name its row gives in backticks.
const STRUCTURES: &[(&str, usize)] = &[
    ("pddl::Domain", size_of::<Domain>()),
    ("pddl::Problem", size_of::<Problem>()),
    ("ground::Grounder", size_of::<Grounder>()),
    ("task::Task", size_of::<Task>()),
    ("plan::search::Planner", size_of::<Planner>()),
    ("plan::Plan", size_of::<Plan>()),
    ("plan::validate::Validator", size_of::<Validator>()),
    ("stn::Stn", size_of::<Stn>()),
    ("dispatch::Dispatcher", size_of::<gotcha_core::dispatch::Dispatcher>()),
    ("flex::FlexScratch", size_of::<FlexScratch>()),
    ("flex::FlexiblePlan", size_of::<FlexiblePlan>()),
    ("timeline::Mapping", size_of::<Mapping>()),
    ("timeline::Tokens", size_of::<Tokens>()),
    ("agent::planning::PlanningMemory", size_of::<PlanningMemory>()),
    ("agent::world::World", size_of::<World>()),
    ("agent::model::Model", size_of::<Model>()),
    ("agent::Agent", size_of::<agent::Agent>()),
    ("agent::Log", size_of::<agent::Log>()),
    ("tc::Staging", size_of::<gotcha_core::tc::Staging>()),
    ("agent::commanding::Commanding", size_of::<agent::commanding::Commanding>()),
    ("agent::commanding::Mailbox", size_of::<core::cell::RefCell<agent::commanding::Mailbox>>()),
    ("agent::planning::GoalBook", size_of::<agent::planning::GoalBook>()),
    ("agent::planning::PlanningReactor", size_of::<agent::planning::PlanningReactor>()),
    ("agent::executive::Executive", size_of::<agent::executive::Executive>()),
    ("agent::controller::Reactors", size_of::<agent::controller::Reactors>()),
    ("sim::Sim", size_of::<gotcha_core::sim::Sim>()),
    ("limits::MAX_CHECKPOINT", 2 * gotcha_core::limits::MAX_CHECKPOINT),
    ("agent::pus::PacketWriter", size_of::<agent::pus::PacketWriter>()),
    ("agent::pus::MAX_PACKET", agent::pus::MAX_PACKET),
];

/// A row of the table: the structure's type, its budget, and where it lives.
struct Row {
    name: String,
    bytes: usize,
    place: String,
}

/// The structure rows, and the total row's bytes.
fn budget() -> (Vec<Row>, usize) {
    let text = include_str!("../../memory-budget.md");
    let mut rows = Vec::new();
    let mut total = None;
    for line in text.lines().filter(|l| l.starts_with('|')) {
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        let Some(bytes) = cells.get(2).and_then(|b| b.parse::<usize>().ok()) else { continue };
        if cells[0] == "**total**" {
            total = Some(bytes);
        } else {
            let name = cells[1].trim_matches('`').to_string();
            rows.push(Row { name, bytes, place: cells[3].trim_matches('`').to_string() });
        }
    }
    (rows, total.expect("memory-budget.md has no **total** row"))
}

#[test]
fn no_structure_exceeds_its_row() {
    let (rows, _) = budget();
    for &(name, size) in STRUCTURES {
        let Some(Row { bytes: budget, .. }) = rows.iter().find(|r| r.name == name) else {
            panic!("{name} ({size} bytes) has no row in memory-budget.md");
        };
        assert!(size <= *budget, "{name} is {size} bytes, over its budget of {budget} in memory-budget.md");
    }
    for Row { name, .. } in &rows {
        assert!(
            STRUCTURES.iter().any(|(n, _)| n == name),
            "memory-budget.md lists {name}, which the test does not know"
        );
    }
}

#[test]
fn total_is_the_sum_of_the_rows_it_counts() {
    let (rows, total) = budget();
    let counted = rows.iter().filter(|r| r.place == "static" || r.place == "stack");
    assert_eq!(counted.map(|r| r.bytes).sum::<usize>(), total, "the **total** row of memory-budget.md is not the sum");
}

#[test]
fn parts_fit_in_their_container() {
    let (rows, _) = budget();
    for container in &rows {
        let parts: usize = rows.iter().filter(|r| r.place == container.name).map(|r| r.bytes).sum();
        assert!(
            parts <= container.bytes,
            "the rows in {} add up to {parts}, more than its {}",
            container.name,
            container.bytes
        );
    }
    for r in &rows {
        let known =
            ["static", "stack", "host", "nvm"].contains(&r.place.as_str()) || rows.iter().any(|c| c.name == r.place);
        assert!(known, "{} is in {}, which is neither a place nor a row", r.name, r.place);
    }
}
