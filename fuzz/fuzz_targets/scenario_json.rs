#![no_main]
//! See cavoid::fuzzing::targets::scenario_json.
use cavoid::fuzzing::{seeds, targets};
use libfuzzer_sys::fuzz_target;

fuzz_target!(
    // Start from the committed seeds: see cavoid::fuzzing::seeds.
    init: {
        seeds::sync(env!("CARGO_MANIFEST_DIR"), "scenario_json", "scenario_json");
    },
    |data: &[u8]| {
        if let Err(m) = targets::scenario_json(data) {
            panic!("{m}");
        }
    }
);
