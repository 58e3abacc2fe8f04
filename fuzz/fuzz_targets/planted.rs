#![no_main]
//! The planted-defect benchmark: `CAVOID_PLANTED=<stress mode> cargo fuzz run planted`, e.g.
//! theta_wrong_sign, sampled_data, measurement_delay, eps_zero_with_noise, r_below_condition_i,
//! alpha_above_budget, separation_below_r, speed_above_eta, noise_above_delta. Starts from the
//! adversarial_init seeds.
use cavoid::fuzzing::{seeds, targets};
use libfuzzer_sys::fuzz_target;

fuzz_target!(
    // Start from the committed seeds: see cavoid::fuzzing::seeds.
    init: {
        seeds::sync(env!("CARGO_MANIFEST_DIR"), "planted", "adversarial_init");
    },
    |data: &[u8]| {
        if let Err(m) = targets::closed_loop(targets::planted_target().expect("set CAVOID_PLANTED to a stress mode, e.g. theta_wrong_sign"), data) {
            panic!("{m}");
        }
    }
);
