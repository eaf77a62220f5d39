//! gotcha-core: the flight part of the gotcha autonomous controller (GOTCHA, Ocón et al.).
//!
//! `no_std`, no allocator: every capacity is a constant of [`limits`], every failure a typed error.
//! Pipeline: [`pddl`] (parse) -> ground -> plan -> STN -> timelines -> agent.
#![no_std]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing))]

pub mod limits;
pub mod num;
pub mod pddl;
pub mod time;
