//! IPC plan text from outside (`gotcha validate`, the ground tools) against the rover domain and its seed
//! problem: read, and whatever reads validated (either verdict; neither may panic). A plan that reads
//! is printed back and read again: the same plan.
#![no_main]

use gotcha_core::plan::Plan;
use gotcha_core::plan::validate::{Validator, validate};
use gotcha_fuzz::{boxed, rover_domain, seed_problem};
use libfuzzer_sys::fuzz_target;
use std::cell::RefCell;

thread_local! {
    static VALIDATOR: RefCell<Box<Validator>> = RefCell::new(boxed());
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let (d, p) = (rover_domain(), seed_problem());
    let Ok(plan) = Plan::parse(text, d, p) else { return };
    let printed = plan.display(d, p).to_string();
    assert_eq!(Plan::parse(&printed, d, p).as_ref(), Ok(&plan), "the printed plan reads back as itself:\n{printed}");
    VALIDATOR.with(|v| {
        let _ = validate(d, p, &plan, &mut v.borrow_mut());
    });
});
