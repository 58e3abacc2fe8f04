#![no_main]
//! See cavoid::fuzzing::targets::scenario_json.
use cavoid::fuzzing::targets;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(m) = targets::scenario_json(data) {
        panic!("{m}");
    }
});
