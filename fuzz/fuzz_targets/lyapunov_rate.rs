#![no_main]
//! See cavoid::fuzzing::targets::lyapunov_rate.
use cavoid::fuzzing::targets;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(m) = targets::lyapunov_rate(data) {
        panic!("{m}");
    }
});
