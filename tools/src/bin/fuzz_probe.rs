//! A quick look at what a fuzz target's decoder yields: `count` random 2048-byte inputs (300 by
//! default) of a target, each decoded and checked by the oracle: how many decode, the violations
//! by stress mode and kind, how many are confirmed, the least (d - r)/R and the largest rise of V
//! over its allowance.
//! `cargo run --release -p cavoid-tools --bin fuzz_probe -- [init|noise|planted:<stress>] [count]`
use cavoid::fuzzing::*;
use cavoid::sensing::PairRng;
use rand::RngCore;
fn main() {
    // `init`, `noise` (default) or `planted:<stress>`.
    let arg = std::env::args().nth(1).unwrap_or_default();
    let target = match arg.as_str() {
        "init" => Target::AdversarialInit,
        s => Target::from_name(s).unwrap_or(Target::AdversarialNoise),
    };
    let count: u64 = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(300);
    let (mut dec, mut viol, mut conf) = (0, std::collections::BTreeMap::new(), 0);
    let (mut best, mut best_v) = (f64::INFINITY, 0.0f64);
    let t = std::time::Instant::now();
    for k in 0..count {
        let mut rng = PairRng::new(7, k, 0, 0);
        let mut data = vec![0u8; 2048];
        rng.fill_bytes(&mut data);
        let Some(case) = decode(target, &data) else {
            continue;
        };
        dec += 1;
        let (res, vs) = check(&case).unwrap();
        if let Ok(s) = &res {
            let m = s
                .min_distance
                .map(|d| (d - s.r) / s.detection_radius)
                .unwrap_or(1.0);
            best = best.min(m);
            best_v = best_v.max(
                s.lyapunov_max_increase
                    / cavoid::fuzzing::oracle::lyapunov_allowance(&case.system().unwrap(), s),
            );
        }
        if let Some(v) = vs.first() {
            *viol
                .entry(format!("{:?}/{:?}", case.stress, v.kind))
                .or_insert(0) += 1;
            if confirm(&case, v).is_some() {
                conf += 1;
            }
        }
    }
    println!(
        "decoded {dec}/{count}, violations {viol:?}, confirmed {conf}, min (d-r)/R {best:.3e}, max dV/allowance {best_v:.3e}, {:.2}s",
        t.elapsed().as_secs_f64()
    );
}
