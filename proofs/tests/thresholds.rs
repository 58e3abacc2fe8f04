use cavoid_proofs::bnb::Budget;
use cavoid_proofs::objective::ObjectiveParams;
use cavoid_proofs::*;
use std::time::Instant;

fn agent(alpha: f64, beta: f64, mu_bar: f64, gamma: f64, eta: f64, q0: [f64; 2], qd0: [f64; 2]) -> AgentDesign {
    AgentDesign {
        mu: 100.0,
        mu_bar,
        gamma,
        beta,
        eta,
        model: Model::PointMass { mass: 1.5, damping: 0.06666666666666667 },
        objective: ObjectiveParams { alpha, sigma: 5.0, delta: 7.0 },
        q0: q0.to_vec(),
        qd0: qd0.to_vec(),
    }
}

fn paper(n_agents: usize) -> Design {
    let (al, be, mb, ga) = (3.9897385197263904, 0.31325270340338124, 27.523546574761188, 8.807534903923578);
    let etas = [1.000000000001, 1.000000000001, 2.000000000002, 3.0000000000030003];
    let q0s = [[35.0, 0.0], [0.0, -35.0], [-35.0, 0.0], [0.0, 35.0]];
    let qd0s = [[-0.7071067811865475, 0.7071067811865475], [0.7071067811865475, 0.7071067811865475], [1.414213562373095, -1.414213562373095], [-2.1213203435596424, -2.1213203435596424]];
    Design {
        n: 2, big_r: 20.0, delta: 0.15, r_delta: 20.0 - 0.15, r_star: 2.0, r: 2.0000000038500003, h: 17.208505074445974,
        epsilon: 0.32, l_bar: Some(0.675675675),
        agents: (0..n_agents).map(|i| agent(al, be, mb, ga, etas[i], q0s[i], qd0s[i])).collect(),
        sensing: SensingBound::Radius(0.15), sensing_name: "uniform_ball".into(), continuous_loop: true, law_is_paper: true,
    }
}

#[test]
fn timing() {
    for na in [4, 2] {
        let d = paper(na);
        let t = Instant::now();
        let rep = d.certify(Variant::Paper, Budget::default());
        println!("paper {na}: {:?} all_hold {} not {:?}", t.elapsed(), rep.all_hold, rep.not_holding);
        println!("fd {:?} hb boxes {:?} total work {:?}", rep.lipschitz.tight_full_dimensional_check.as_ref().map(|c| c.work), rep.h_bounds.as_ref().map(|h| h.boxes), rep.work);
        let t = Instant::now();
        let e = d.agents[0].objective.beta_enclosure();
        println!("beta {:?} {:?}", t.elapsed(), e);
        let t = Instant::now();
        let _ = cavoid_proofs::hbounds::h_bounds(2, d.r, cavoid_proofs::bnb::pt(d.r_delta), cavoid_proofs::bnb::pt(0.675675675));
        println!("hb {:?}", t.elapsed());
    }
}
