#![no_main]
//! See cavoid::fuzzing::targets::lipschitz.
use cavoid::fuzzing::{seeds, targets};
use libfuzzer_sys::fuzz_target;

fuzz_target!(
    // Start from the committed seeds: see cavoid::fuzzing::seeds.
    init: {
        seeds::sync(env!("CARGO_MANIFEST_DIR"), "lipschitz", "lipschitz");
    },
    |data: &[u8]| {
        if let Err(m) = targets::lipschitz(data) {
            panic!("{m}");
        }
    }
);
