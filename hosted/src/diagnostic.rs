//! Errors rendered for people: `file:line:col`, the source line and a caret under the culprit.

use annotate_snippets::{AnnotationKind, Group, Level, Renderer, Snippet};
use gotcha_core::pddl::{ErrorKind, PddlError, line_col};

/// Renders `err`, found in `src` read from `path`, as
///
/// ```text
/// domain.pddl:12:15: error: undeclared predicate, found 'robot_at'
///    |
/// 12 |       (at start (robot_at ?r ?from))
///    |                  ^^^^^^^^
/// ```
///
/// The first line is the compiler-style location (editors jump to it; the column counts characters, a tab
/// one); [`annotate_snippets`] draws the source line, expanding tabs and placing the caret to match.
pub fn render(path: &str, src: &str, err: &PddlError) -> String {
    let (line, col) = line_col(src, err.span.start);
    let text = err.text(src);
    let found = match err.kind {
        ErrorKind::UnexpectedEof { .. } => String::new(),
        _ if !text.is_empty() => format!(", found '{text}'"),
        _ => String::new(),
    };
    let start = (err.span.start as usize).min(src.len());
    let end = (err.span.end as usize).clamp(start, src.len());
    let snippet = Snippet::source(src).annotation(AnnotationKind::Primary.span(start..end));
    let body = Renderer::plain().render(&[Group::with_level(Level::ERROR).element(snippet)]);
    format!("{path}:{line}:{col}: error: {}{found}\n{body}", err.kind)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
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

    /// IPC files indent with tabs: the caret must sit under the token, not one column per tab to its left.
    #[test]
    fn places_the_caret_under_the_token_after_tabs() {
        let src = "(define (domain d)\n\t(:predicates (p ?x))\n\t(:action a\n\t\t:parameters (?x)\n\t\t:effect\t(and (p ?x) (robot_at ?x))))\n";
        let mut d = Domain::new();
        let err = d.parse(src).unwrap_err();
        let text = render("d.pddl", src, &err);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "d.pddl:5:24: error: undeclared predicate, found 'robot_at'", "{text}");
        let source = lines[2].strip_prefix("5 | ").unwrap();
        let carets = lines[3].strip_prefix("  | ").unwrap();
        assert!(!source.contains('\t'), "tabs are expanded so that the caret line lines up:\n{text}");
        let token = source.find("robot_at").unwrap();
        assert_eq!(carets.find('^'), Some(token), "caret not under the token:\n{text}");
        assert_eq!(carets.trim_start(), "^".repeat("robot_at".len()), "{text}");
    }
}
