use cavoid::sim::*;
fn main() {
    let text = std::fs::read_to_string("scenarios/paper_example_a.json").unwrap();
    let (_, sys) = cavoid::scenario::Scenario::load(&text).unwrap();
    let mut c = sys.clone(); c.mode = cavoid::scenario::Mode::Continuous;
    let mut ta = MemoryTrace::default(); let mut tb = MemoryTrace::default();
    simulate_with(&sys, RunOptions{recorder: Some(&mut ta), record_every: 100, progress: None}).unwrap();
    simulate_with(&c, RunOptions{recorder: Some(&mut tb), record_every: 100, progress: None}).unwrap();
    for (a,b) in ta.frames.iter().zip(&tb.frames) {
        let d: Vec<f64> = (0..4).map(|i| ((a.q[2*i]-b.q[2*i]).powi(2)+(a.q[2*i+1]-b.q[2*i+1]).powi(2)).sqrt()).collect();
        let sp: Vec<f64> = (0..4).map(|i| (a.qd[2*i].powi(2)+a.qd[2*i+1].powi(2)).sqrt()).collect();
        if (a.t as i64) % 5 == 0 { println!("t={:.0} dev={:.4?} speed={:.3?} d={:.2?}", a.t, d, sp, a.pair_distances); }
    }
}
