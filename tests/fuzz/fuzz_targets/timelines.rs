//! The timeline mapping from outside (`gotcha_load`'s `timelines` text): parsed, never a panic.
#![no_main]

use gotcha_core::timeline::Mapping;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let _ = Mapping::parse(text);
});
