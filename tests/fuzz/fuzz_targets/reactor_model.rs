//! The reactor model from outside (`gotcha_load`'s `reactor` text), against the rover domain: parsed,
//! never a panic.
#![no_main]

use gotcha_core::agent::model::Model;
use gotcha_fuzz::rover_domain;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let _ = Model::parse(text, rover_domain());
});
