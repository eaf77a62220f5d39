//! The checkpoint decoder: whatever the non-volatile memory holds after a reset, the rover's whole
//! controller restores from it (`Agent::recover`) or cold-starts, then runs ticks from what it restored
//! (the planner on a decoded world, the Commanding reactor on a decoded program); never a panic.
//!
//! Input: one control byte, then bytes. Bit 0 clear: the bytes are the memory as it is (both slots,
//! headers included: the CRC check is what they meet). Bit 0 set: they are a payload, sealed with a valid
//! header for the rover's texts into slot (bit 1), so that the decoder itself meets them.
#![no_main]

use gotcha_core::agent::checkpoint::write;
use gotcha_core::agent::commanding::Mailbox;
use gotcha_core::agent::controller::{Reactors, Texts};
use gotcha_core::agent::model::Model;
use gotcha_core::agent::planning::{Config, PlanningMemory, PlanningReactor};
use gotcha_core::agent::{Agent, Event};
use gotcha_core::limits::MAX_CHECKPOINT;
use gotcha_core::pddl::Problem;
use gotcha_core::port::NvmMemory;
use gotcha_core::sim::{DEVICES, Map, PathPlanner, Sim, SimDevice};
use gotcha_core::tc::{Keyring, Level};
use gotcha_core::time::Duration;
use gotcha_core::timeline::Mapping;
use gotcha_fuzz::{DOMAIN, INITIAL, MAPPING, MODEL, boxed, rover_domain};
use libfuzzer_sys::fuzz_target;
use std::cell::RefCell;
use std::sync::OnceLock;

const TEXTS: Texts<'static> = Texts { domain: DOMAIN, timelines: MAPPING, model: MODEL, initial: INITIAL };

/// The rover's mapping, model and initial state, parsed once (an input changes none of them).
fn parsed() -> &'static (Mapping<'static>, Model<'static>, Problem<'static>) {
    static PARSED: OnceLock<Box<(Mapping<'static>, Model<'static>, Problem<'static>)>> = OnceLock::new();
    PARSED.get_or_init(|| {
        let mut initial = Problem::new();
        initial.parse(INITIAL, rover_domain()).unwrap();
        let model = Model::parse(MODEL, rover_domain()).unwrap();
        Box::new((Mapping::parse(MAPPING).unwrap(), model, initial))
    })
}

fuzz_target!(|data: &[u8]| {
    let Some((&control, bytes)) = data.split_first() else { return };
    let mut nvm = vec![0u8; 2 * MAX_CHECKPOINT];
    if control & 1 == 0 {
        let n = bytes.len().min(nvm.len());
        nvm[..n].copy_from_slice(&bytes[..n]);
    } else {
        let slot = usize::from(control >> 1 & 1);
        let mut memory = NvmMemory::new(&mut nvm);
        if write(&mut memory, slot, 1, TEXTS.fingerprint(), |out| bytes.iter().try_for_each(|b| out.put(b))).is_err() {
            return;
        }
    }
    let sim = RefCell::new(Sim::new(Map::open(7, 7).unwrap(), 100));
    let mut mem = boxed::<PlanningMemory>();
    let mut paths = PathPlanner { sim: &sim };
    let (mapping, model, initial) = parsed();
    let mut planning =
        PlanningReactor::new(rover_domain(), mapping, model, &mut paths, &mut mem, initial, Config::default()).unwrap();
    let mut devices: Vec<SimDevice> = (0..DEVICES.len()).map(|device| SimDevice { sim: &sim, device }).collect();
    let mailbox = RefCell::new(Mailbox::new());
    let mut reactors = Reactors::new(&mailbox, Level::E4, Keyring::unauthenticated());
    for (d, name) in devices.iter_mut().zip(DEVICES) {
        reactors.executive(name, d).unwrap();
    }
    let mut memory = NvmMemory::new(&mut nvm);
    let mut agent = Box::new(Agent::new(Duration(1_000_000)));
    reactors.attach(&mut planning, &mut agent).unwrap();
    let restored = agent.recover(&mut memory, TEXTS.fingerprint());
    let told = agent.log.iter().any(|e| matches!(e.event, Event::Restored { .. } | Event::ColdStart { .. }));
    assert!(told, "a start that says neither Restored nor ColdStart (restored: {restored})");
    for _ in 0..5 {
        agent.tick(16);
        while agent.log.pop().is_some() {}
    }
});
