#![no_main]
//! The planted-defect benchmark: `CAVOID_PLANTED=<stress mode> cargo fuzz run planted`, e.g.
//! theta_wrong_sign, sampled_data, measurement_delay, eps_zero_with_noise, r_below_condition_i,
//! alpha_above_budget, separation_below_r, speed_above_eta, noise_above_delta.
use cavoid::fuzzing::targets;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let target = targets::planted_target().expect("set CAVOID_PLANTED to a stress mode, e.g. theta_wrong_sign");
    if let Err(m) = targets::closed_loop(target, data) {
        panic!("{m}");
    }
});
