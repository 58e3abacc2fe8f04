//! Where `adversarial_noise` spends its time: decoding vs simulating, and agent-steps/s of the
//! simulations it runs. Run: `cargo run --release --example fuzz_throughput`.
use cavoid::fuzzing::{decode, Target};
use cavoid::sensing::PairRng;
use rand::RngCore;
use std::time::Instant;
fn main() {
    let (mut t_dec, mut t_sim, mut steps, mut cases) = (0.0, 0.0, 0u64, 0);
    for k in 0..400u64 {
        let mut data = vec![0u8; 2048];
        PairRng::new(9, k, 0, 0).fill_bytes(&mut data);
        let t = Instant::now();
        let c = decode(Target::AdversarialNoise, &data);
        t_dec += t.elapsed().as_secs_f64();
        let Some(c) = c else { continue };
        let sys = c.system().unwrap();
        let t = Instant::now();
        let s = cavoid::sim::simulate(&sys).unwrap();
        t_sim += t.elapsed().as_secs_f64();
        steps += s.agent_steps;
        cases += 1;
    }
    println!(
        "{cases} cases: decode {:.3} s, simulate {:.3} s, {:.3e} agent-steps/s while simulating",
        t_dec,
        t_sim,
        steps as f64 / t_sim
    );
}
