//! The fuzz oracle's runs on 400 random 1024-byte inputs of `adversarial_noise` (or `init`),
//! without the sanitizer: cases/s, integrator steps per sampling period, early stops (isolation
//! certificate) and periods covered by holds and windows. `FULL=1` runs every case to the
//! horizon instead (as `simulate` does).
//!
//! ```text
//! cargo run --release -p cavoid-tools --bin fuzz_stats [init]
//! ```
use cavoid::fuzzing::{decode, Target};
use cavoid::sensing::PairRng;
use rand::RngCore;
fn main() {
    let target = if std::env::args().nth(1).as_deref() == Some("init") {
        Target::AdversarialInit
    } else {
        Target::AdversarialNoise
    };
    let (
        mut cases,
        mut simt,
        mut acc,
        mut rej,
        mut periods,
        mut stick,
        mut detect,
        mut wall,
        mut agents,
    ) = (0, 0.0, 0u64, 0u64, 0u64, 0u64, 0usize, 0.0, 0usize);
    let (mut stopped, mut saved, mut wp) = (0, 0.0, 0u64);
    let mut modes = std::collections::BTreeMap::new();
    for k in 0..400u64 {
        let mut data = vec![0u8; 1024];
        PairRng::new(9, k, 0, 0).fill_bytes(&mut data);
        let Some(c) = decode(target, &data) else {
            continue;
        };
        let sys = c.system().unwrap();
        let t = std::time::Instant::now();
        let s = if std::env::var("FULL").is_ok() {
            cavoid::sim::simulate(&sys).unwrap()
        } else {
            cavoid::fuzzing::oracle::simulate(&sys).unwrap()
        };
        if let Some(t) = s.stopped_at {
            stopped += 1;
            saved += s.horizon - t;
        }
        wp += s.integrator.window_periods;
        wall += t.elapsed().as_secs_f64();
        *modes
            .entry(format!("{:?}/{:?}", c.stress, sys.mode()))
            .or_insert(0) += 1;
        cases += 1;
        simt += s.horizon;
        acc += s.integrator.accepted_steps;
        rej += s.integrator.rejected_steps;
        periods += s.steps;
        stick += s.integrator.stick_events;
        agents += s.n_agents;
        detect += s
            .pairs
            .as_ref()
            .map(|p| p.iter().filter(|p| p.first_detection.is_some()).count())
            .unwrap_or(0);
    }
    println!("{cases} cases, {:.1} agents avg, sim {simt:.0} s, periods {periods}, accepted {acc} ({:.2}/period), rejected {rej}, stick {stick}, pairs detected {detect}, wall {wall:.3} s => {:.0} cases/s", agents as f64 / cases as f64, acc as f64 / periods as f64, cases as f64 / wall);
    println!("stopped early {stopped}, simulated time saved {saved:.0} s, window periods {wp}");
    println!("{modes:?}");
}
