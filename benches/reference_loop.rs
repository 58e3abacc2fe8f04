//! The minimal sampled-data loop the simulator is measured against: the same exact
//! zero-order-hold step of (16), uniform sensing noise drawn the same way, objective (17),
//! avoidance (5)-(6) and theta terms (2)-(4) through the same `ControlLaw::control`, and nothing
//! else (no neighbour lists, no pair statistics, no V, no closest approach between samples, no
//! checks). Shared by `benches/simulate.rs` and `tools/src/bin/sampled_throughput.rs`.

use cavoid::model::dynamics::Dynamics;
use cavoid::scenario::System;
use cavoid::sensing::{uniform_in_ball, PairRng, SensingModel};
use cavoid::vecops;

/// Runs `sys` (point masses, uniform-ball sensing, sampled mode) to its horizon; returns the sum
/// of the final coordinates (so that the work cannot be optimized away).
pub fn run(sys: &System) -> f64 {
    let (n, na) = (sys.n(), sys.n_agents());
    let radius = match sys.sensing() {
        SensingModel::UniformBall { radius } => *radius,
        _ => panic!("the reference loop draws uniform-ball noise"),
    };
    let zoh: Vec<_> = sys
        .agents()
        .iter()
        .map(|a| match a.dynamics {
            Dynamics::PointMass(p) => p.zoh_coefficients(sys.step()),
            _ => panic!("the reference loop integrates point masses (16)"),
        })
        .collect();
    let mut q: Vec<f64> = sys.agents().iter().flat_map(|a| a.q0.clone()).collect();
    let mut qd: Vec<f64> = sys.agents().iter().flat_map(|a| a.qd0.clone()).collect();
    let mut u = vec![0.0; na * n];
    let mut zh = vec![0.0; na * n];
    let mut d = vec![0.0; n];
    let big_r = sys.law().big_r;
    for k in 0..sys.steps() {
        for i in 0..na {
            let qi = &q[i * n..(i + 1) * n];
            let mut m = 0;
            for j in 0..na {
                if j == i {
                    continue;
                }
                let qj = &q[j * n..(j + 1) * n];
                if vecops::dist(qi, qj) > big_r {
                    continue;
                }
                let mut rng = PairRng::new(sys.seed(), k, i, j);
                uniform_in_ball(&mut rng, radius, &mut d);
                for c in 0..n {
                    zh[m * n + c] = qi[c] - qj[c] - d[c];
                }
                m += 1;
            }
            let a = &sys.agents()[i];
            sys.law().control(
                &a.gains,
                &a.objective,
                qi,
                &qd[i * n..(i + 1) * n],
                zh[..m * n].chunks_exact(n),
                &mut u[i * n..(i + 1) * n],
            );
        }
        for (i, c) in zoh.iter().enumerate() {
            for k in i * n..(i + 1) * n {
                let v = qd[k];
                q[k] += c.phi_q * v + c.b_q * u[k];
                qd[k] = c.phi_v * v + c.b_v * u[k];
            }
        }
    }
    q.iter().sum()
}
