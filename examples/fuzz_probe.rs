use cavoid::fuzzing::*;
use cavoid::sensing::PairRng;
use rand::RngCore;
fn main() {
    let target = if std::env::args().nth(1).as_deref() == Some("init") {
        Target::AdversarialInit
    } else {
        Target::AdversarialNoise
    };
    let count: u64 = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(300);
    let (mut dec, mut viol, mut conf) = (0, std::collections::BTreeMap::new(), 0);
    let t = std::time::Instant::now();
    for k in 0..count {
        let mut rng = PairRng::new(7, k, 0, 0);
        let mut data = vec![0u8; 2048];
        rng.fill_bytes(&mut data);
        let Some(case) = decode(target, &data) else {
            continue;
        };
        dec += 1;
        let (_, vs) = check(&case).unwrap();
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
        "decoded {dec}/{count}, violations {viol:?}, confirmed {conf}, {:.2}s",
        t.elapsed().as_secs_f64()
    );
}
