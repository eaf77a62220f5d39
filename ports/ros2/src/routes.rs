//! `domains/rover/ros2.txt`: which topics each executive timeline's commands and states travel on.

use ros2_client::Name;

/// One timeline's topics (ROS 2 names: `/gotcha/ptu/command`).
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Route {
    pub timeline: String,
    pub command: String,
    pub state: String,
}

/// The routes of a mapping file, in its order.
#[derive(Clone, PartialEq, Eq, Debug, Default)]
pub struct Routes(pub Vec<Route>);

/// A line of the mapping file that does not read, at `line:column` (1-based).
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct RoutesError {
    pub line: usize,
    pub column: usize,
    pub message: String,
}

impl core::fmt::Display for RoutesError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{}:{}: {}", self.line, self.column, self.message)
    }
}

impl std::error::Error for RoutesError {}

impl Routes {
    /// Reads `timeline command-topic state-topic` lines; `#` starts a comment.
    ///
    /// # Errors
    /// The first line that is not three fields, a topic that is not an absolute ROS 2 name, or a
    /// timeline routed twice.
    pub fn parse(text: &str) -> Result<Routes, RoutesError> {
        let mut routes = Routes::default();
        for (i, line) in text.lines().enumerate() {
            let content = line.split('#').next().unwrap_or_default();
            let fields: Vec<(usize, &str)> =
                content.split_whitespace().map(|w| (w.as_ptr() as usize - line.as_ptr() as usize + 1, w)).collect();
            let at = |column: usize, message: String| RoutesError { line: i + 1, column, message };
            match fields.as_slice() {
                [] => continue,
                [(_, timeline), (c, command), (s, state)] => {
                    for &(column, topic) in [(*c, *command), (*s, *state)].iter() {
                        if !topic.starts_with('/') || Name::parse(topic).is_err() {
                            return Err(at(
                                column,
                                format!(
                                    "`{topic}` is not an absolute ROS 2 topic name (/a/b: letters, digits, single _)"
                                ),
                            ));
                        }
                    }
                    if routes.get(timeline).is_some() {
                        return Err(at(1, format!("timeline {timeline} is routed twice")));
                    }
                    routes.0.push(Route {
                        timeline: (*timeline).to_string(),
                        command: (*command).to_string(),
                        state: (*state).to_string(),
                    });
                }
                [.., (column, _)] => {
                    return Err(at(
                        *column,
                        format!("expected three fields (timeline, command topic, state topic), found {}", fields.len()),
                    ));
                }
            }
        }
        Ok(routes)
    }

    /// The route of `timeline`.
    pub fn get(&self, timeline: &str) -> Option<&Route> {
        self.0.iter().find(|r| r.timeline == timeline)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;

    #[test]
    fn the_rovers_file_routes_each_simulated_device() {
        let routes = Routes::parse(include_str!("../../../domains/rover/ros2.txt")).unwrap();
        let timelines: Vec<&str> = routes.0.iter().map(|r| r.timeline.as_str()).collect();
        assert_eq!(timelines, gotcha_core::sim::DEVICES);
        assert_eq!(routes.get("PTU").unwrap().state, "/gotcha/ptu/state");
    }

    #[test]
    fn a_bad_line_is_named_by_line_and_column() {
        let e = Routes::parse("# comment\nPTU /a/command\n").unwrap_err();
        assert_eq!((e.line, e.column), (2, 5));
        assert!(e.message.contains("three fields"), "{e}");
        let e = Routes::parse("PTU /a/command gotcha/state\n").unwrap_err();
        assert_eq!((e.line, e.column), (1, 16));
        let e = Routes::parse("PTU /a/c /a/s\nPTU /b/c /b/s\n").unwrap_err();
        assert_eq!(e.to_string(), "2:1: timeline PTU is routed twice");
        assert!(Routes::parse("PTU /a/9c /a/s").is_err());
        assert!(Routes::parse("PTU /a/c /a__b/s").is_err());
    }
}
