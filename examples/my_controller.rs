//! Bring your own controller: a potential-field law of ours, simulated, falsified and fuzzed
//! with the suite's machinery through the public `Controller` trait.
//!
//! ```sh
//! cargo run --release --example my_controller
//! ```
use cavoid::controller::{AgentView, Controller, Neighbours, Output};
use cavoid::falsify::{falsify, Options, Property, SearchSpace, SpaceOptions};
use cavoid::fuzzing::{targets, Case, Target};
use cavoid::scenario::Scenario;
use std::sync::Arc;

/// The objective control (3), damping, and a spring k (R - |z|) z/|z| pushing every sensed
/// neighbour away, saturated at |u| <= mu.
#[derive(Debug)]
struct Repulsive {
    gain: f64,
    damping: f64,
    big_r: f64,
}

impl Controller for Repulsive {
    fn name(&self) -> &str {
        "repulsive"
    }

    fn input(&self, me: &AgentView<'_>, nb: &Neighbours<'_>, u: &mut [f64]) -> Output {
        let a = me.agent;
        a.objective.gradient(me.q, u);
        for (c, x) in u.iter_mut().enumerate() {
            *x = -a.gains.mu_bar * *x - self.damping * me.qd[c];
        }
        for z in nb.sensed_iter() {
            let d = z.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-9);
            let push = self.gain * (self.big_r - d).max(0.0) / d;
            u.iter_mut().zip(z).for_each(|(x, zc)| *x += push * zc);
        }
        cavoid::controller::saturate(u, a.gains.mu);
        Output::default() // no Coulomb-like term, no claim about V (14)
    }
}

pub fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scenario = Scenario::from_json(include_str!("../scenarios/paper_example_a.json"))?;
    let law: Arc<dyn Controller> = Arc::new(Repulsive {
        gain: 5.0,
        damping: 1.0,
        big_r: scenario.detection_radius,
    });

    // 1. Simulate: the same loops, sensing errors and summary as for the paper's law.
    let sys = scenario.validate()?.with_controller(law.clone());
    let s = cavoid::sim::simulate(&sys)?;
    let (d, ratio) = (s.min_distance.unwrap_or(f64::INFINITY), s.max_input_ratio);
    println!(
        "simulate: closest approach {d:.3} m (r = {}), max |u|/mu {ratio:.3}",
        s.r
    );

    // 2. Falsify: CMA-ES over initial conditions and worst-case sensing errors (knots).
    let case = Case::of_scenario(scenario).with_custom(law.clone());
    let space = SearchSpace::new(case, &SpaceOptions::default())?;
    let opts = Options {
        property: Property::Separation,
        budget: 12,
        time_limit: Some(10.0),
        ..Options::default()
    };
    let out = falsify(&space, &opts, &|_| {})?;
    let found = out.found.map(|f| f.violation.to_string());
    println!("falsify: {} simulations, {found:?}", out.simulations);

    // 3. Fuzz: the body of `adversarial_noise` on the committed seeds; a cargo-fuzz target is
    //    `fuzz_target!(|d: &[u8]| if let Err(m) = closed_loop_custom(.., d, &LAW) { panic!("{m}") })`.
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/corpus/adversarial_noise");
    let (mut runs, mut found) = (0, 0);
    for entry in std::fs::read_dir(dir)? {
        let data = std::fs::read(entry?.path())?;
        runs += 1;
        if let Err(m) = targets::closed_loop_custom(Target::AdversarialNoise, &data, &law) {
            found += 1;
            println!("fuzz: {m}");
        }
    }
    println!("fuzz: {found} confirmed violations in {runs} seed inputs");
    Ok(())
}
