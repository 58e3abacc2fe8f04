#![no_main]
//! See cavoid::fuzzing::targets::lyapunov_rate.
use cavoid::fuzzing::{seeds, targets};
use libfuzzer_sys::fuzz_target;

fuzz_target!(
    // Start from the committed seeds: see cavoid::fuzzing::seeds.
    init: {
        seeds::sync(env!("CARGO_MANIFEST_DIR"), "lyapunov_rate", "lyapunov_rate");
    },
    |data: &[u8]| {
        if let Err(m) = targets::lyapunov_rate(data) {
            panic!("{m}");
        }
    }
);
