//! Scenario generators (deterministic in their seed): large crowds for the scaling benchmark
//! and for tests of the neighbour search.

use crate::scenario::{
    AgentSpec, DynamicsSpec, InitialVelocity, Mode, NeighborSearch, ObjectiveSpec, Scenario,
    SensingSpec, SimulationSpec,
};
use crate::scenario::{PointMassSpec, UniformBallSpec};
use crate::sensing::{uniform_in_ball, PairRng};

/// Volume of the unit ball in R^n.
pub fn unit_ball_volume(n: usize) -> f64 {
    let nf = n as f64;
    std::f64::consts::PI.powf(nf / 2.0) / libm_gamma(nf / 2.0 + 1.0)
}

fn libm_gamma(x: f64) -> f64 {
    // Gamma at integers and half-integers (all we need: x = n/2 + 1).
    let mut g = if (x.fract() - 0.5).abs() < 1e-12 {
        std::f64::consts::PI.sqrt()
    } else {
        1.0
    };
    let mut y = if (x.fract() - 0.5).abs() < 1e-12 {
        0.5
    } else {
        1.0
    };
    while y < x - 1e-12 {
        g *= y;
        y += 1.0;
    }
    g
}

/// A crowd of `n_agents` point masses (the parameters of Example A) on a jittered cubic
/// lattice whose spacing gives about `neighbours` agents within R = 20 m of each agent, each
/// heading for a target one lattice spacing away, with the paper's uniform sensing noise.
pub fn crowd(n_agents: usize, dimension: usize, neighbours: f64, seed: u64) -> Scenario {
    let n = dimension;
    let big_r = 20.0;
    let spacing = big_r * (unit_ball_volume(n) / neighbours).powf(1.0 / n as f64);
    let side = (n_agents as f64).powf(1.0 / n as f64).ceil() as usize;
    let mut agents = Vec::with_capacity(n_agents);
    for a in 0..n_agents {
        let mut idx = a;
        let mut q = vec![0.0; n];
        let mut jitter = vec![0.0; n];
        uniform_in_ball(&mut PairRng::new(seed, 0, a, 0), spacing / 4.0, &mut jitter);
        for k in 0..n {
            q[k] = (idx % side) as f64 * spacing + jitter[k];
            idx /= side;
        }
        let mut off = vec![0.0; n];
        uniform_in_ball(&mut PairRng::new(seed, 1, a, 0), spacing, &mut off);
        let target: Vec<f64> = q.iter().zip(&off).map(|(x, o)| x + o).collect();
        agents.push(AgentSpec {
            dynamics: DynamicsSpec::PointMass(PointMassSpec {
                mass: 1.5,
                damping: 1.0 / 15.0,
            }),
            mu: 100.0,
            eta: 1.0,
            objective: ObjectiveSpec {
                alpha: 3.0,
                sigma: 5.0,
                delta: 7.0,
                target,
            },
            beta: Some(0.2356),
            mu_bar: None,
            gamma: None,
            initial_position: q,
            initial_velocity: InitialVelocity::Vector(vec![0.0; n]),
        });
    }
    Scenario {
        schema: None,
        name: format!("crowd_{n_agents}_n{n}"),
        description: format!(
            "{n_agents} agents on a jittered lattice, about {neighbours} neighbours within R"
        ),
        notes: vec![],
        dimension: n,
        detection_radius: big_r,
        sensing_error_bound: 0.15,
        safe_distance: 2.0,
        avoidance_radius: 3.67,
        h: 10.19,
        epsilon: 0.16,
        l_bar: None,
        agents,
        sensing: SensingSpec::UniformBall(UniformBallSpec {
            radius: None,
            allow_exceeding_bound: false,
        }),
        controller: Default::default(),
        simulation: SimulationSpec {
            mode: Mode::Sampled,
            horizon: 1.0,
            step: 0.01,
            seed,
            tolerance: 1e-9,
            neighbor_search: NeighborSearch::Auto,
        },
    }
}
