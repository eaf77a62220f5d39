//! The PDDL front end: lexer -> parser -> AST, with a printer back to PDDL.
//!
//! Covers PDDL 2.1 durative actions and numeric fluents, timed initial literals and PDDL 3 goal
//! preferences (the subset the GOTCHA domains and the IPC-2002 temporal suites use). Anything else is an
//! [`ErrorKind::Unsupported`] error, never silently dropped.

pub mod ast;
pub mod error;
pub mod lexer;
mod parser;
mod print;
pub mod table;

pub use ast::{Domain, Problem};
pub use error::{ErrorKind, PddlError, SourceSpan, line_col};
pub use print::ProblemDisplay;
