#![no_main]
//! See cavoid::fuzzing::targets::closed_loop. `CAVOID_FUZZ_REPORT=all` also reports stress-mode
//! (planted-defect) violations; by default only theorem-mode ones, which would be news.
use cavoid::fuzzing::{seeds, targets};
use libfuzzer_sys::fuzz_target;

fuzz_target!(
    // Start from the committed seeds: see cavoid::fuzzing::seeds.
    init: {
        seeds::sync(env!("CARGO_MANIFEST_DIR"), "adversarial_noise", "adversarial_noise");
    },
    |data: &[u8]| {
        if let Err(m) = targets::closed_loop(cavoid::fuzzing::Target::AdversarialNoise, data) {
            panic!("{m}");
        }
    }
);
