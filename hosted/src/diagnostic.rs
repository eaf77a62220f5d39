//! Errors rendered for people: `file:line:col`, the source line and a caret under the culprit.

use gotcha_core::pddl::{ErrorKind, PddlError, line_col};
use std::fmt::Write;

/// Renders `err`, found in `src` read from `path`, as
///
/// ```text
/// domain.pddl:12:15: error: undeclared predicate 'robot_at'
///    |
/// 12 |       (at start (robot_at ?r ?from))
///    |                  ^^^^^^^^
/// ```
pub fn render(path: &str, src: &str, err: &PddlError) -> String {
    let (line, col) = line_col(src, err.span.start);
    let text = err.text(src);
    let mut out = format!("{path}:{line}:{col}: error: {}", err.kind);
    match err.kind {
        ErrorKind::UnexpectedEof { .. } => {}
        _ if !text.is_empty() => {
            let _ = write!(out, ", found '{text}'");
        }
        _ => {}
    }
    let source_line = src.lines().nth(line.saturating_sub(1) as usize).unwrap_or("");
    let gutter = line.to_string().len();
    let width = text.chars().count().clamp(1, source_line.chars().count().saturating_sub(col as usize - 1).max(1));
    let _ = write!(
        out,
        "\n{:gutter$} |\n{line} | {source_line}\n{:gutter$} | {}{}",
        "",
        "",
        " ".repeat(col as usize - 1),
        "^".repeat(width)
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use gotcha_core::pddl::Domain;

    #[test]
    fn points_at_the_offending_token() {
        let src = "(define (domain d)\n  (:predicates (p ?x))\n  (:action a :parameters (?x) :effect (q ?x)))\n";
        let mut d = Domain::new();
        let err = d.parse(src).unwrap_err();
        let text = render("d.pddl", src, &err);
        assert_eq!(
            text,
            "d.pddl:3:40: error: undeclared predicate, found 'q'\n  |\n3 |   (:action a :parameters (?x) :effect (q ?x)))\n  |                                        ^"
        );
    }
}
