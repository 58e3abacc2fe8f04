#![no_main]
//! See cavoid::fuzzing::targets::closed_loop. `CAVOID_FUZZ_REPORT=all` also reports stress-mode
//! (planted-defect) violations; by default only theorem-mode ones, which would be news.
use cavoid::fuzzing::{targets, Target};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(m) = targets::closed_loop(Target::AdversarialNoise, data) {
        panic!("{m}");
    }
});
