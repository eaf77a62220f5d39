//! gotcha on Linux: what the `gotcha` command does, as a library the tests drive directly.

pub mod check;
pub mod diagnostic;
