//! Shared test designs: the certified designs of `scenarios/designed_example_a_*.json`, read
//! into a [`Design`] the way `cavoid::certify::design_of` builds one (point masses, uniform
//! sensing in the Delta-ball, continuous loop, the paper's law).

#![allow(dead_code)]

use cavoid_proofs::objective::ObjectiveParams;
use cavoid_proofs::theorem::{AgentDesign, Design, Model, SensingBound};
use serde_json::Value;

fn f(v: &Value) -> f64 {
    v.as_f64().expect("number")
}

fn vecf(v: &Value) -> Vec<f64> {
    v.as_array().expect("array").iter().map(f).collect()
}

/// R_Delta as the controller holds it: the largest f64 not above R - Delta.
pub fn r_delta(big_r: f64, delta: f64) -> f64 {
    let s = big_r - delta;
    if (-delta) - (s - big_r) < 0.0 {
        f64::from_bits(s.to_bits() - 1)
    } else {
        s
    }
}

/// A design from a scenario file with stated beta, mu_bar, gamma and vector initial velocities.
pub fn design_from_file(path: &str) -> Design {
    let text = std::fs::read_to_string(format!("{}/../{path}", env!("CARGO_MANIFEST_DIR")))
        .expect("scenario file");
    let v: Value = serde_json::from_str(&text).expect("json");
    let big_r = f(&v["detection_radius"]);
    let delta = f(&v["sensing_error_bound"]);
    let agents = v["agents"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| AgentDesign {
            mu: f(&a["mu"]),
            mu_bar: f(&a["mu_bar"]),
            gamma: f(&a["gamma"]),
            beta: f(&a["beta"]),
            eta: f(&a["eta"]),
            model: Model::PointMass {
                mass: f(&a["dynamics"]["mass"]),
                damping: f(&a["dynamics"]["damping"]),
            },
            objective: ObjectiveParams {
                alpha: f(&a["objective"]["alpha"]),
                sigma: f(&a["objective"]["sigma"]),
                delta: f(&a["objective"]["delta"]),
            },
            q0: vecf(&a["initial_position"]),
            qd0: vecf(&a["initial_velocity"]),
        })
        .collect();
    Design {
        n: v["dimension"].as_u64().unwrap() as usize,
        big_r,
        delta,
        r_delta: r_delta(big_r, delta),
        r_star: f(&v["safe_distance"]),
        r: f(&v["avoidance_radius"]),
        h: f(&v["h"]),
        epsilon: f(&v["epsilon"]),
        l_bar: v["l_bar"].as_f64(),
        agents,
        sensing: SensingBound::Radius(delta),
        sensing_name: "uniform_ball".into(),
        continuous_loop: true,
        law_is_paper: true,
    }
}

pub fn paper_design() -> Design {
    design_from_file("scenarios/designed_example_a_paper.json")
}

pub fn tight_design() -> Design {
    design_from_file("scenarios/designed_example_a_tight.json")
}
