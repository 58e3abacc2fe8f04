#![no_main]
//! See cavoid::fuzzing::targets::lipschitz.
use cavoid::fuzzing::targets;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(m) = targets::lipschitz(data) {
        panic!("{m}");
    }
});
