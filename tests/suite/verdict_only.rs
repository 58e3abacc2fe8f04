//! The fuzz oracle's fast runs (`RunOptions::verdict_only`: the isolation certificate, holds of
//! static sensing models, windows without interaction) against full runs to the horizon, on
//! fuzz-decoded cases of every stress mode: the same violations, and after an early stop no pair
//! of the full run ever comes within R.

use cavoid::fuzzing::oracle::{self, violations};
use cavoid::fuzzing::{decode, Target};
use cavoid::scenario::{Mode, Scenario};
use cavoid::sensing::PairRng;
use cavoid::sim::{isolation_certificate, simulate_with, MemoryTrace, RunOptions};
use rand::RngCore;

fn cases(target: Target, count: u64) -> Vec<cavoid::fuzzing::Case> {
    (0..count)
        .filter_map(|k| {
            let mut data = vec![0u8; 1024];
            PairRng::new(31, k, 0, 0).fill_bytes(&mut data);
            decode(target, &data)
        })
        .collect()
}

#[test]
fn fast_runs_give_the_verdicts_of_full_runs() {
    let (mut stopped, mut held, mut total, mut violating) = (0, 0, 0, 0);
    for target in [Target::AdversarialNoise, Target::AdversarialInit] {
        for case in cases(target, 160) {
            let sys = case.system().unwrap();
            let mut trace = MemoryTrace::default();
            let full = simulate_with(
                &sys,
                RunOptions {
                    recorder: Some(&mut trace),
                    record_every: 1,
                    ..Default::default()
                },
            );
            let fast = oracle::simulate(&sys);
            let (vf, vq) = (violations(&sys, &full), violations(&sys, &fast));
            let kinds =
                |v: &[cavoid::fuzzing::Violation]| v.iter().map(|v| v.kind).collect::<Vec<_>>();
            assert_eq!(
                kinds(&vf),
                kinds(&vq),
                "{:?} {:?}: {:?} vs {:?}",
                target,
                case.stress,
                vf,
                vq
            );
            total += 1;
            violating += usize::from(!vf.is_empty());
            let Ok(s) = &fast else { continue };
            held += usize::from(s.integrator.window_periods > 0);
            if let Some(t0) = s.stopped_at {
                stopped += 1;
                assert_eq!(sys.mode(), Mode::Continuous);
                // After the stop, the full run keeps every pair beyond R (the certificate's claim).
                for f in trace.frames.iter().filter(|f| f.t >= t0) {
                    let d = &f.pair_distances;
                    assert!(!d.is_empty(), "dense pair distances");
                    let dmin = d.iter().cloned().fold(f64::INFINITY, f64::min);
                    assert!(
                        dmin > sys.regions().big_r,
                        "pair within R at t = {} after stop at {t0}",
                        f.t
                    );
                }
            }
        }
    }
    // The fast paths are exercised (not vacuous).
    assert!(stopped >= 10, "early stops: {stopped} of {total}");
    assert!(held >= total / 4, "holds or windows: {held} of {total}");
    assert!(violating >= 5, "violating cases: {violating}");
}

/// Two agents 3R apart, heading at each other: the certificate must refuse while they can meet
/// before the horizon, and hold once the horizon is too short for them to reach R.
#[test]
fn isolation_certificate_refuses_an_approach_it_cannot_exclude() {
    let text = std::fs::read_to_string("scenarios/paper_example_b.json").unwrap();
    let mut scn = Scenario::from_json(&text).unwrap();
    scn.agents.truncate(2);
    let sys = scn.validate().unwrap();
    let (n, big_r) = (sys.n(), sys.regions().big_r);
    let mut q = vec![0.0; 2 * n];
    let mut qd = vec![0.0; 2 * n];
    q[n] = 3.0 * big_r;
    qd[0] = 1.0;
    qd[n] = -1.0;
    // Energy bound: s_i = sqrt(|v|^2 + 2 mu_bar V^o / m) >= 1 per agent; they close 2R at >= 2.
    let t_meet_lower = 2.0 * big_r / 2.0;
    assert!(!isolation_certificate(
        &sys,
        &q,
        &qd,
        sys.horizon() - 2.0 * t_meet_lower
    ));
    // With almost no time left they cannot close 2R.
    assert!(isolation_certificate(&sys, &q, &qd, sys.horizon() - 1e-3));
    // Moving apart does not help the bound (it uses speeds, not directions).
    qd[0] = -1.0;
    qd[n] = 1.0;
    assert!(!isolation_certificate(
        &sys,
        &q,
        &qd,
        sys.horizon() - 2.0 * t_meet_lower
    ));
}
