//! What the fuzz targets share: the rover's texts and zeroed working memory reused across inputs.

use gotcha_core::Zeroable;
use gotcha_core::pddl::{Domain, Problem};
use std::sync::OnceLock;

/// The rover domain, its seed problem and its initial state (`domains/rover/`).
pub const DOMAIN: &str = include_str!("../../../domains/rover/domain.pddl");
pub const SEED: &str = include_str!("../../../domains/rover/seed.pddl");
pub const INITIAL: &str = include_str!("../../../domains/rover/initial.pddl");
pub const MAPPING: &str = include_str!("../../../domains/rover/timelines.txt");
pub const MODEL: &str = include_str!("../../../domains/rover/reactor.txt");

/// A `T` in zeroed heap memory (large structures do not go through the stack).
pub fn boxed<T: Zeroable>() -> Box<T> {
    // SAFETY: `Zeroable` guarantees that all-zero memory is a valid, empty `T`.
    unsafe { Box::<T>::new_zeroed().assume_init() }
}

/// The rover domain, parsed once (a fuzz input must not pay for what it does not change).
pub fn rover_domain() -> &'static Domain<'static> {
    static PARSED: OnceLock<Box<Domain<'static>>> = OnceLock::new();
    PARSED.get_or_init(|| {
        let mut d = Box::new(Domain::new());
        d.parse(DOMAIN).unwrap();
        d
    })
}

/// The rover's seed problem, parsed once.
pub fn seed_problem() -> &'static Problem<'static> {
    static PARSED: OnceLock<Box<Problem<'static>>> = OnceLock::new();
    PARSED.get_or_init(|| {
        let mut p = Box::new(Problem::new());
        p.parse(SEED, rover_domain()).unwrap();
        p
    })
}
