//! The controller seam (`cavoid::controller`): the paper's law behind the trait, the CBF filter's
//! QP against hand-computed solutions, CBF and ORCA in closed loop, the validation of the
//! `"controller"` object, and determinism of the peers.

use cavoid::controller::cbf::Cbf;
use cavoid::controller::orca::Orca;
use cavoid::controller::{
    AgentView, AvoidanceFunction, ControlLaw, Controller, ControllerChoice, Gains, Neighbours,
};
use cavoid::model::dynamics::{Dynamics, PointMass};
use cavoid::model::objective::Objective;
use cavoid::scenario::{Agent, Origin, Scenario, System};
use cavoid::sim::{simulate, simulate_with, MemoryTrace, RunOptions, Summary};
use cavoid::vecops;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use serde_json::{json, Value};

// ------------------------------------------------------------------------------------ helpers

fn example_b() -> Value {
    serde_json::from_str(&std::fs::read_to_string("scenarios/paper_example_b.json").unwrap())
        .unwrap()
}

fn parse(v: &Value) -> Scenario {
    Scenario::from_json(&v.to_string()).unwrap()
}

fn system(v: &Value) -> System {
    parse(v).validate().unwrap()
}

/// Example B with `"controller": controller`.
fn example_b_with(controller: Value) -> System {
    let mut v = example_b();
    v["controller"] = controller;
    system(&v)
}

fn cbf_of(sys: &System) -> &Cbf {
    match sys.controller() {
        ControllerChoice::Cbf(c) => c,
        other => panic!("expected a CBF controller, got {}", other.name()),
    }
}

fn orca_of(sys: &System) -> &Orca {
    match sys.controller() {
        ControllerChoice::Orca(c) => c,
        other => panic!("expected an ORCA controller, got {}", other.name()),
    }
}

/// Simulate and keep only the last frame.
fn run_traced(sys: &System) -> (Summary, MemoryTrace) {
    let mut tr = MemoryTrace::default();
    let sum = simulate_with(
        sys,
        RunOptions {
            recorder: Some(&mut tr),
            record_every: u64::MAX,
            progress: None,
            verdict_only: false,
            deadline: None,
        },
    )
    .unwrap();
    (sum, tr)
}

/// The sampled loop's Coulomb treatment (`add_coulomb_held` in src/sim/mod.rs), restated.
fn add_coulomb_held(f: f64, qd: &[f64], u: &mut [f64]) {
    if f != 0.0 {
        let v = vecops::norm(qd);
        if v > 0.0 {
            vecops::axpy(-(f / v), qd, u);
        }
    }
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

// ------------------------------------------------- 1. the paper's law behind the trait

/// One neighbour's sensed relative position: a direction and a distance in units of R, or (kind
/// 1..=4) exactly 0, h, R - Delta or R along the first axis (the branch points of (5), (6), (4)).
fn sensed_vector(
    n: usize,
    dir: &[f64],
    frac: f64,
    kind: u8,
    h: f64,
    rd: f64,
    big_r: f64,
) -> Vec<f64> {
    let mut z = vec![0.0; n];
    match kind {
        1 => {}
        2 => z[0] = h,
        3 => z[0] = rd,
        4 => z[0] = big_r,
        _ => {
            let d = vecops::norm(&dir[..n]);
            if d > 0.0 {
                for k in 0..n {
                    z[k] = dir[k] / d * frac * big_r;
                }
            }
        }
    }
    z
}

proptest! {
    // A fixed seed and no persistence file: the same 200 cases on every run.
    #![proptest_config(ProptestConfig {
        cases: 200,
        rng_seed: RngSeed::Fixed(0x5eed_c0de),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// `ControllerChoice::Paper` (the seam the simulator calls) plus the declared Coulomb term,
    /// applied as the sampled loop applies it, is `ControlLaw::control` ((2)-(4) as printed) to
    /// the bit; and with frozen modes (the continuous loop) the declared magnitude is
    /// gamma * #(modes on) / (N - 1) while `u` stays the smooth part.
    #[test]
    fn paper_law_behind_the_trait_is_bit_identical_to_the_direct_call(
        n in 1usize..=4,
        na in 2usize..=8,
        i_raw in 0usize..8,
        big_r in 0.5f64..60.0,
        delta_frac in prop_oneof![Just(0.0), 0.0f64..0.4],
        h_frac in 0.05f64..0.95,
        eps in prop_oneof![Just(0.0), 0.0f64..1.0],
        mu in 0.1f64..300.0,
        beta in 0.01f64..5.0,
        alpha in 0.1f64..10.0,
        sigma in 0.1f64..20.0,
        odelta in prop_oneof![Just(2.0), Just(1.0), 0.51f64..4.0],
        target in prop::collection::vec(-50.0f64..50.0, 4),
        q in prop::collection::vec(-50.0f64..50.0, 4),
        velocities in prop::collection::vec(-10.0f64..10.0, 32),
        still in any::<bool>(),
        mask in prop::collection::vec(any::<bool>(), 8),
        dirs in prop::collection::vec(prop::collection::vec(-1.0f64..1.0, 4), 8),
        fracs in prop::collection::vec(0.0f64..1.6, 8),
        kinds in prop::collection::vec(0u8..12, 8),
        modes_raw in prop::collection::vec(any::<bool>(), 8),
    ) {
        let i = i_raw % na;
        let delta = delta_frac * big_r;
        let rd = big_r - delta;
        let h = h_frac * rd;
        let law = ControlLaw {
            n_agents: na,
            big_r,
            epsilon: eps,
            avoidance: AvoidanceFunction::new(h, rd),
        };
        let gains = Gains::derived(mu, beta, na, eps);
        let objective = Objective::new(alpha, sigma, odelta, target[..n].to_vec());
        let agent = Agent {
            dynamics: Dynamics::PointMass(PointMass { n, mass: 1.0, damping: 0.1 }),
            gains,
            eta: 1.0,
            objective: objective.clone(),
            q0: q[..n].to_vec(),
            qd0: vec![0.0; n],
            beta_origin: Origin::Stated,
            mu_bar_origin: Origin::Derived,
            gamma_origin: Origin::Derived,
        };
        let mut vel = velocities[..na * n].to_vec();
        if still {
            vel[i * n..(i + 1) * n].iter_mut().for_each(|x| *x = 0.0);
        }
        let qi = &q[..n];
        let qdi = &vel[i * n..(i + 1) * n];
        let mut index = Vec::new();
        let mut sensed = Vec::new();
        for j in (0..na).filter(|&j| j != i && mask[j]) {
            index.push(j as u32);
            let k = index.len() - 1;
            sensed.extend(sensed_vector(n, &dirs[k], fracs[k], kinds[k], h, rd, big_r));
        }
        let m = index.len();
        let view = AgentView { index: i, agent: &agent, q: qi, qd: qdi };

        // The direct call: (2) = (3) + (4), theta included.
        let mut u_direct = vec![0.0; n];
        let terms = law.control(&gains, &objective, qi, qdi, sensed.chunks_exact(n), &mut u_direct);

        // Through the seam (sampled loop: no frozen modes), then the declared Coulomb term.
        let mut u_trait = vec![f64::NAN; n];
        let nb = Neighbours { n, index: &index, sensed_rel: &sensed, velocities: &vel, modes: None };
        let out = ControllerChoice::Paper.input(&law, &view, &nb, &mut u_trait);
        add_coulomb_held(out.coulomb, qdi, &mut u_trait);
        prop_assert_eq!(bits(&u_trait), bits(&u_direct));
        prop_assert_eq!(out.objective_value.map(f64::to_bits), Some(terms.objective_value.to_bits()));
        let count = sensed.chunks_exact(n).filter(|z| vecops::norm(z) <= big_r).count();
        prop_assert_eq!(terms.theta_count, count);
        let expected = gains.gamma * count as f64 / (na as f64 - 1.0);
        prop_assert_eq!(out.coulomb.to_bits(), expected.to_bits());

        // Continuous loop: frozen modes decide the count; u is the smooth part, untouched.
        let modes = &modes_raw[..m];
        let mut u_smooth = vec![0.0; n];
        law.smooth_part(&gains, &objective, qi, sensed.chunks_exact(n), &mut u_smooth);
        let mut u_modes = vec![f64::NAN; n];
        let nb = Neighbours { modes: Some(modes), ..nb };
        let out = ControllerChoice::Paper.input(&law, &view, &nb, &mut u_modes);
        prop_assert_eq!(bits(&u_modes), bits(&u_smooth));
        let on = modes.iter().filter(|&&b| b).count();
        let expected = gains.gamma * on as f64 / (na as f64 - 1.0);
        prop_assert_eq!(out.coulomb.to_bits(), expected.to_bits());
        // The paper's law is also reachable as a plain `dyn Controller`: same bits.
        let dyn_law: &dyn Controller = &law;
        let mut u_dyn = vec![f64::NAN; n];
        let out_dyn = dyn_law.input(&view, &nb, &mut u_dyn);
        prop_assert_eq!(bits(&u_dyn), bits(&u_smooth));
        prop_assert_eq!(out_dyn.coulomb.to_bits(), out.coulomb.to_bits());
    }
}

// ------------------------------------------------------------ 2. the CBF QP, by hand

/// Point mass (16): a0 = -rho q_dot / m and B = I / m, so the barrier row of neighbour j is
/// g = 2 z / m, c = -(2 |z_dot|^2 + k1 h_dot + k0 h) / 2 - 2 z.a0 with h = |z|^2 - r_c^2,
/// h_dot = 2 z.z_dot, z_dot = q_dot_i - q_dot_j (the formulas of the module docs of cbf.rs).
fn barrier_row(cbf: &Cbf, p: &PointMass, z: &[f64], qd_i: &[f64], qd_j: &[f64]) -> (Vec<f64>, f64) {
    let n = z.len();
    let zd: Vec<f64> = (0..n).map(|k| qd_i[k] - qd_j[k]).collect();
    let a0: Vec<f64> = qd_i.iter().map(|v| -p.damping * v / p.mass).collect();
    let h = vecops::norm2(z) - cbf.radius * cbf.radius;
    let hd = 2.0 * vecops::dot(z, &zd);
    let c =
        -(2.0 * vecops::norm2(&zd) + cbf.k1 * hd + cbf.k0 * h) / 2.0 - 2.0 * vecops::dot(z, &a0);
    let g = z.iter().map(|x| 2.0 * x / p.mass).collect();
    (g, c)
}

fn point_mass(a: &Agent) -> PointMass {
    match a.dynamics {
        Dynamics::PointMass(p) => p,
        _ => panic!("Example B's agents are point masses"),
    }
}

/// u_nom = -mu_bar grad V^o (3).
fn objective_control(a: &Agent, q: &[f64]) -> Vec<f64> {
    let mut g = vec![0.0; q.len()];
    a.objective.gradient(q, &mut g);
    g.iter().map(|x| -a.gains.mu_bar * x).collect()
}

/// Agent i of `sys` at (q, qd) with one neighbour j at sensed relative position z and velocity
/// qd_j; returns the input the CBF filter writes.
fn cbf_input_one(
    sys: &System,
    i: usize,
    q: &[f64],
    qd: &[f64],
    j: usize,
    z: &[f64],
    qd_j: &[f64],
) -> Vec<f64> {
    let n = sys.n();
    let mut vel = vec![0.0; sys.n_agents() * n];
    vel[i * n..(i + 1) * n].copy_from_slice(qd);
    vel[j * n..(j + 1) * n].copy_from_slice(qd_j);
    let index = [j as u32];
    let nb = Neighbours {
        n,
        index: &index,
        sensed_rel: z,
        velocities: &vel,
        modes: None,
    };
    let view = AgentView {
        index: i,
        agent: &sys.agents()[i],
        q,
        qd,
    };
    let mut u = vec![f64::NAN; n];
    let out = Controller::input(cbf_of(sys), &view, &nb, &mut u);
    assert_eq!(out.coulomb, 0.0);
    u
}

#[test]
fn cbf_alone_is_the_objective_control_bit_for_bit() {
    let sys = example_b_with(json!({"law": "cbf"}));
    let cbf = cbf_of(&sys);
    assert!(cbf.alone_is_objective_control());
    let n = sys.n();
    let vel = vec![0.7; sys.n_agents() * n];
    let mut checked = 0;
    for (i, a) in sys.agents().iter().enumerate() {
        for k in 0..40 {
            let t = k as f64 * 0.37;
            let q = [
                a.objective.target[0] + (3.0 + 1.5 * t) * t.cos(),
                a.objective.target[1] + 2.0 * t * t.sin(),
            ];
            let qd = [1.3 * t.sin(), -0.4 * t];
            let view = AgentView {
                index: i,
                agent: a,
                q: &q,
                qd: &qd,
            };
            let mut u = vec![f64::NAN; n];
            let out = cbf.input(&view, &Neighbours::empty(n, &vel), &mut u);
            let u_nom = objective_control(a, &q);
            assert!(
                vecops::norm(&u_nom) <= a.gains.mu,
                "case outside the premise"
            );
            assert_eq!(bits(&u), bits(&u_nom), "agent {i}, q = {q:?}");
            assert_eq!(out.coulomb, 0.0);
            assert_eq!(
                out.objective_value.map(f64::to_bits),
                Some(a.objective.value(&q).to_bits())
            );
            // grad V^o of (17) restated: (alpha delta / sigma)(1 - sech x)^(delta-1) sech x tanh x
            // along (q - q^d)/|q - q^d|, x = |q - q^d|/sigma.
            let o = &a.objective;
            let dq = [q[0] - o.target[0], q[1] - o.target[1]];
            let d = vecops::norm(&dq);
            let x = d / o.sigma;
            let sech = 1.0 / x.cosh();
            let s =
                o.alpha * o.delta / o.sigma * (1.0 - sech).powf(o.delta - 1.0) * sech * x.tanh();
            for c in 0..2 {
                let hand = -a.gains.mu_bar * s * dq[c] / d;
                assert!(
                    (u[c] - hand).abs() <= 1e-12 * (1.0 + vecops::norm(&u)),
                    "{u:?} vs {hand}"
                );
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 120);
}

/// The CBF filter of Example B with one neighbour (agent 2 of the paper, index 1, target
/// (10, 9), m = 2, rho = 0.4, mu = 100, and agent 3, index 2), at hand-picked states where the
/// neighbour approaches and the objective control (3) drives agent 2 towards it: (q_i,
/// q_dot_i, z = q_i - q^_j, q_dot_j).
const APPROACHING: [([f64; 2], [f64; 2], [f64; 2], [f64; 2]); 3] = [
    ([15.0, 9.0], [-2.0, 0.3], [3.0, 0.5], [2.0, 0.0]),
    ([12.0, 11.0], [-1.0, -1.0], [2.5, 1.0], [1.0, 0.5]),
    ([5.0, 9.0], [1.0, 0.0], [0.3, 2.2], [0.0, 2.0]),
];

#[test]
fn cbf_one_violated_row_is_the_projection_onto_its_half_space() {
    let (i, j) = (1, 2);
    // A slack this expensive leaves the projection: the QP's solution is
    // u_nom + v g / (|g|^2 + 1/w) with v = c - g.u_nom (see the default-weight half below), here
    // within 1e-9 relative of the projection u_nom + v g / |g|^2.
    let sys = example_b_with(json!({"law": "cbf", "slack_weight": 1e10}));
    let cbf = cbf_of(&sys);
    let a = &sys.agents()[i];
    let p = point_mass(a);
    for (q, qd, z, qdj) in APPROACHING {
        let u_nom = objective_control(a, &q);
        let (g, c) = barrier_row(cbf, &p, &z, &qd, &qdj);
        let v = c - vecops::dot(&g, &u_nom);
        assert!(v > 1.0, "premise: u_nom violates the barrier row (v = {v})");
        let g2 = vecops::norm2(&g);
        let proj: Vec<f64> = (0..2).map(|k| u_nom[k] + v / g2 * g[k]).collect();
        assert!(
            vecops::norm(&proj) < 0.5 * a.gains.mu,
            "premise: the input bound is inactive"
        );
        let u = cbf_input_one(&sys, i, &q, &qd, j, &z, &qdj);
        let rel = vecops::dist(&u, &proj) / vecops::norm(&proj);
        assert!(
            rel <= 1e-6,
            "u = {u:?}, projection {proj:?}, relative error {rel:e}"
        );
        assert!(
            vecops::dot(&g, &u) >= c - 1e-6,
            "g.u - c = {:e}",
            vecops::dot(&g, &u) - c
        );
    }

    // The slack softens the row, which cbf.rs normalizes (g/|g|).u + s >= c/|g|: the solution is
    // u_nom + (v/|g|) (g/|g|) / (1 + 1/w) (minimize |du|^2 + w s^2 subject to
    // (g/|g|).du + s = v/|g|), which misses the row by v / (1 + w), at any scale of g. With the
    // default w = 1e6 that is 1e-6 of the correction; here a small w = 1e2 makes it visible.
    let sys = example_b_with(json!({"law": "cbf"}));
    assert_eq!(cbf_of(&sys).slack_weight, 1e6);
    let sys = example_b_with(json!({"law": "cbf", "slack_weight": 100.0}));
    let cbf = cbf_of(&sys);
    for (q, qd, z, qdj) in APPROACHING {
        let u_nom = objective_control(a, &q);
        let (g, c) = barrier_row(cbf, &p, &z, &qd, &qdj);
        let v = c - vecops::dot(&g, &u_nom);
        let g2 = vecops::norm2(&g);
        let w = cbf.slack_weight;
        let soft: Vec<f64> = (0..2)
            .map(|k| u_nom[k] + v / g2 / (1.0 + 1.0 / w) * g[k])
            .collect();
        let u = cbf_input_one(&sys, i, &q, &qd, j, &z, &qdj);
        let rel = vecops::dist(&u, &soft) / vecops::norm(&soft);
        assert!(
            rel <= 1e-6,
            "u = {u:?}, soft solution {soft:?}, relative error {rel:e}"
        );
        let deficit = c - vecops::dot(&g, &u);
        let expected = v / (1.0 + w);
        assert!(
            (deficit - expected).abs() <= 1e-2 * expected,
            "deficit {deficit:e} vs {expected:e}"
        );
    }

    // A receding neighbour: the row holds at u_nom, no QP is solved, u = u_nom to the bit.
    let (q, qd, z, qdj) = ([12.0, 11.0], [-1.0, -1.0], [-2.5, -1.0], [1.0, 0.5]);
    let (g, c) = barrier_row(cbf, &p, &z, &qd, &qdj);
    let u_nom = objective_control(a, &q);
    assert!(vecops::dot(&g, &u_nom) >= c);
    assert_eq!(
        bits(&cbf_input_one(&sys, i, &q, &qd, j, &z, &qdj)),
        bits(&u_nom)
    );
}

/// splitmix64, for deterministic sweeps.
struct Mix(u64);

impl Mix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// The QP's objective |u - u_nom|^2 + w s^2 at u with the least feasible slack
/// s = max(0, max_j (c_j - g_j.u)/|g_j|) (one slack shared by every normalized row, as in
/// cbf.rs).
fn qp_objective(u: &[f64], u_nom: &[f64], rows: &[(Vec<f64>, f64)], w: f64) -> f64 {
    let s = rows
        .iter()
        .map(|(g, c)| (c - vecops::dot(g, u)) / vecops::norm(g))
        .fold(0.0, f64::max);
    vecops::dist(u, u_nom).powi(2) + w * s * s
}

#[test]
fn cbf_input_bound_active_keeps_u_within_mu() {
    // k1 = 20 makes the barrier rows of fast approaches ask for more than mu = 100.
    let sys = example_b_with(json!({"law": "cbf", "k1": 20.0, "k0": 1.0}));
    let cbf = cbf_of(&sys);
    let w = cbf.slack_weight;
    let (i, j) = (1, 2);
    let a = &sys.agents()[i];
    let p = point_mass(a);
    let mu = a.gains.mu;

    // Two hand cases (closing at 30 and 27 m/s at |z| = 3 and 2.7): the row asks g.u >= c with
    // c / |g| = 293 and 257 > mu. The optimum then lies on the circle |u| = mu (a convex
    // objective whose unconstrained minimizer, the soft solution, is outside the disc), found
    // here by a 1-D search over the angle.
    for (q, qd, z, qdj) in [
        ([15.0, 9.0], [-15.0, 0.0], [3.0, 0.0], [15.0, 0.0]),
        ([8.0, 5.0], [3.0, 12.0], [-1.0, -2.5], [-3.0, -14.0]),
    ] {
        let u_nom = objective_control(a, &q);
        let row = barrier_row(cbf, &p, &z, &qd, &qdj);
        let (g, c) = (&row.0, row.1);
        let v = c - vecops::dot(g, &u_nom);
        let g2 = vecops::norm2(g);
        let soft: Vec<f64> = (0..2)
            .map(|k| u_nom[k] + v / g2 / (1.0 + 1.0 / w) * g[k])
            .collect();
        assert!(
            vecops::norm(&soft) > 2.0 * mu,
            "premise: the bound is active"
        );
        let u = cbf_input_one(&sys, i, &q, &qd, j, &z, &qdj);
        let norm = vecops::norm(&u);
        assert!(norm <= mu * (1.0 + 1e-9), "|u| = {norm}");
        assert!(
            norm >= mu * (1.0 - 1e-6),
            "the bound should be active: |u| = {norm}"
        );
        let rows = [row.clone()];
        let f = |phi: f64| qp_objective(&[mu * phi.cos(), mu * phi.sin()], &u_nom, &rows, w);
        let grid = 20_000;
        let step = std::f64::consts::TAU / grid as f64;
        let best = (0..grid)
            .map(|k| k as f64 * step)
            .min_by(|x, y| f(*x).total_cmp(&f(*y)))
            .unwrap();
        let (mut lo, mut hi) = (best - step, best + step);
        let r = (5f64.sqrt() - 1.0) / 2.0;
        for _ in 0..100 {
            let (m1, m2) = (hi - r * (hi - lo), lo + r * (hi - lo));
            if f(m1) < f(m2) {
                hi = m2;
            } else {
                lo = m1;
            }
        }
        let phi = (lo + hi) / 2.0;
        let opt = [mu * phi.cos(), mu * phi.sin()];
        assert!(
            vecops::dist(&u, &opt) <= 1e-5 * mu,
            "u = {u:?}, optimum on the circle {opt:?}"
        );
    }

    // A sweep: 1 or 2 neighbours, any distance (also inside r), relative speeds up to 40 m/s.
    // |u| <= mu (1 + 1e-9) always, and u is no worse than any nearby point of the disc (the QP's
    // optimality, checked on the objective restated above).
    let cases = 400;
    let (mut active, mut solved) = (0, 0);
    for c in cbf_sweep(&sys, cases) {
        let norm = vecops::norm(&c.u);
        assert!(norm <= mu * (1.0 + 1e-9), "|u| = {norm} in {c:?}");
        if bits(&c.u) != bits(&c.u_nom) {
            solved += 1;
        }
        if norm >= mu * (1.0 - 1e-6) {
            active += 1;
        }
        let j0 = qp_objective(&c.u, &c.u_nom, &c.rows, w);
        for k in 0..16 {
            let ang = k as f64 * std::f64::consts::TAU / 16.0;
            let mut up = [
                c.u[0] + 1e-3 * mu * ang.cos(),
                c.u[1] + 1e-3 * mu * ang.sin(),
            ];
            let n2 = vecops::norm(&up);
            if n2 > mu {
                up.iter_mut().for_each(|x| *x *= mu / n2);
            }
            let j1 = qp_objective(&up, &c.u_nom, &c.rows, w);
            assert!(
                j1 >= j0 - 1e-6 * (1.0 + j0),
                "not optimal: J(u) = {j0}, J({up:?}) = {j1} in {c:?}"
            );
        }
    }
    // Measured: 188 of the 400 cases solve a QP, 120 end on |u| = mu. The thresholds only make
    // sure the sweep keeps exercising both (they are coverage, not a property of the filter).
    eprintln!("CBF sweep: {cases} cases, {solved} QPs solved, {active} with |u| = mu");
    assert!(
        active >= cases / 5 && solved >= cases / 3,
        "the sweep should exercise the bound"
    );
}

/// One case of [`cbf_sweep`]: the filter's input u, the objective control (3) and the barrier
/// rows (g_j, c_j) restated by [`barrier_row`].
#[derive(Debug)]
struct SweepCase {
    q: [f64; 2],
    qd: [f64; 2],
    sensed: Vec<f64>,
    u: Vec<f64>,
    u_nom: Vec<f64>,
    rows: Vec<(Vec<f64>, f64)>,
}

/// Agent 2 of `sys` (Example B with a CBF) at random states within 20 of its target, speeds up
/// to 15 per axis, with neighbour 3 or neighbours 1 and 3 at random sensed positions
/// (|z| in [0.5, 10]) and velocities.
fn cbf_sweep(sys: &System, cases: usize) -> Vec<SweepCase> {
    let cbf = cbf_of(sys);
    let i = 1;
    let a = &sys.agents()[i];
    let p = point_mass(a);
    let mut rng = Mix(7);
    (0..cases)
        .map(|_| {
            let t = &a.objective.target;
            let q = [
                t[0] + rng.uniform(-20.0, 20.0),
                t[1] + rng.uniform(-20.0, 20.0),
            ];
            let qd = [rng.uniform(-15.0, 15.0), rng.uniform(-15.0, 15.0)];
            let mut vel = vec![0.0; 6];
            vel[2..4].copy_from_slice(&qd);
            let others: &[u32] = if rng.next() % 2 == 0 { &[0, 2] } else { &[2] };
            let mut sensed = Vec::new();
            let mut rows = Vec::new();
            for &j in others {
                let (ang, d) = (
                    rng.uniform(0.0, std::f64::consts::TAU),
                    rng.uniform(0.5, 10.0),
                );
                let z = [d * ang.cos(), d * ang.sin()];
                let qdj = [rng.uniform(-15.0, 15.0), rng.uniform(-15.0, 15.0)];
                let j = j as usize;
                vel[j * 2..j * 2 + 2].copy_from_slice(&qdj);
                sensed.extend_from_slice(&z);
                rows.push(barrier_row(cbf, &p, &z, &qd, &qdj));
            }
            let nb = Neighbours {
                n: 2,
                index: others,
                sensed_rel: &sensed,
                velocities: &vel,
                modes: None,
            };
            let view = AgentView {
                index: i,
                agent: a,
                q: &q,
                qd: &qd,
            };
            let mut u = vec![f64::NAN; 2];
            cbf.input(&view, &nb, &mut u);
            SweepCase {
                q,
                qd,
                u_nom: objective_control(a, &q),
                sensed,
                u,
                rows,
            }
        })
        .collect()
}

/// ORCA's tracking law (orca/mod.rs) and the CBF filter after its QP (cbf.rs) saturate with
/// `controller::saturate`, which keeps |u| <= mu in floating point: `u *= mu / |u|` alone can
/// leave |u| = mu (1 + 2^-52), so it shrinks u by a factor 1 - 2^-52 until its f64 norm is
/// within mu. The simulator's check is strict (max |u|/mu <= 1): a saturated ORCA circle run has
/// `input_bound_holds`, and every saturated case of the CBF sweep has |u| <= mu.
#[test]
fn saturated_inputs_are_within_the_bound_exactly() {
    let sys = orca_circle(8, 0.01, 0.3, orca_circle_controller(), 15.0);
    let s = simulate(&sys).unwrap();
    assert!(
        s.input_bound_holds,
        "ORCA: max |u|/mu - 1 = {:e}",
        s.max_input_ratio - 1.0
    );
    let sys = example_b_with(json!({"law": "cbf", "k1": 20.0, "k0": 1.0}));
    let mu = sys.agents()[1].gains.mu;
    for c in cbf_sweep(&sys, 400) {
        let norm = vecops::norm(&c.u);
        assert!(
            norm <= mu,
            "CBF: |u|/mu - 1 = {:e} at q {:?}, qd {:?}, z {:?}",
            norm / mu - 1.0,
            c.q,
            c.qd,
            c.sensed
        );
    }
}

// ------------------------------------------------------------------ 3. CBF in closed loop

/// Agents 2 and 3 of Example B (m = 2, rho = 0.4 and 0.2, mu = 100, eta = 3 along the target
/// direction), exactly head-on: each one's target is the other's start, (-9, -10) and (9, 10),
/// so both start towards each other along the same line. No sensing error, continuous mode. The
/// sample period (here only the sensing period and the end of integration steps: the law is
/// evaluated continuously) is 0.1 s: measured, 0.01, 0.05, 0.1 and 0.2 s give the same minimum
/// distance to 9 digits, 0.1 s runs 7x faster than 0.01 s.
fn cbf_head_on(controller: Value, horizon: f64) -> System {
    let mut v = example_b();
    let agents = v["agents"].as_array().unwrap().clone();
    let (mut a, mut b) = (agents[1].clone(), agents[2].clone());
    a["objective"]["target"] = b["initial_position"].clone();
    b["objective"]["target"] = a["initial_position"].clone();
    v["agents"] = json!([a, b]);
    v["controller"] = controller;
    v["simulation"]["horizon"] = json!(horizon);
    v["simulation"]["step"] = json!(0.1);
    v["simulation"]["mode"] = json!("continuous");
    system(&v)
}

#[test]
fn cbf_head_on_pair_keeps_r_apart_and_a_smaller_barrier_radius_does_not() {
    // The closest approach is at t = 11.6 s (the pair enters R at 2.5 s); 14 s covers it.
    let horizon = 14.0;
    let sys = cbf_head_on(json!({"law": "cbf"}), horizon);
    let r = sys.regions().r;
    assert_eq!(r, 2.0);
    let s = simulate(&sys).unwrap();
    let min = s.min_distance.unwrap();
    eprintln!(
        "CBF head-on: min distance {min} at {:?}, max |u|/mu {}",
        s.min_distance_time, s.max_input_ratio
    );
    // Measured 1.99997575: the pair comes to r (the barrier is what stops it) and undershoots
    // by 1.2e-5 r, the slack's softening with the default weight (see the QP test).
    assert!(min >= r * (1.0 - 1e-3), "min distance {min} < r (1 - 1e-3)");
    assert!(
        min <= r * 1.01,
        "the barrier should be what stops the pair: {min}"
    );
    // (Example B has r* = r, so that undershoot is also a "collision" for the summary:
    // separation_holds and collision_free are both false here.)
    assert!(s.input_bound_holds);

    // An expensive slack: the decentralized halves add up to the exact ECBF condition, and the
    // pair stays at r up to integration error (measured 2.0000000009 > r: both checks pass).
    let sys = cbf_head_on(json!({"law": "cbf", "slack_weight": 1e10}), horizon);
    let s = simulate(&sys).unwrap();
    let min = s.min_distance.unwrap();
    assert!(
        min >= r * (1.0 - 1e-8),
        "min distance {min} with slack weight 1e10"
    );
    assert!(s.separation_holds && s.collision_free && s.input_bound_holds);

    // Canary: a barrier radius r_c = r / 2 lets the pair through r (measured 0.99990 = r_c),
    // and the separation check sees it.
    let sys = cbf_head_on(json!({"law": "cbf", "radius": 1.0}), horizon);
    let s = simulate(&sys).unwrap();
    let min = s.min_distance.unwrap();
    assert!(
        min < r * (1.0 - 1e-3),
        "canary: min distance {min} should be below r"
    );
    assert!(!s.separation_holds);
    assert!(
        (min - 1.0).abs() <= 1e-3,
        "the pair should stop at r_c = 1: {min}"
    );
}

// ------------------------------------------------------------------ 4. ORCA in closed loop

/// `na` of Example B's agent 2 (m = 2, rho = 0.2, mu = 100) at rest on a circle of radius 15,
/// targets antipodal, the i-th at angle 2 pi i / na + jitter sin(1.7 i + phase). Sampled mode,
/// T_s = 0.01 s: ORCA is a discrete-time planner (RVO2 recomputes the velocities once per time
/// step, which is what `time_step` is), the point masses advance by their exact zero-order-hold
/// solution, and a 15 s run takes ~20 ms. The continuous loop would solve the LP in every
/// Runge-Kutta stage, with a right-hand side that is only piecewise smooth in the state (the
/// active set of the LP changes), which the error control pays for with short steps.
fn orca_circle(na: usize, jitter: f64, phase: f64, controller: Value, horizon: f64) -> System {
    let mut v = example_b();
    let mut template = v["agents"][1].clone();
    template["dynamics"]["damping"] = json!(0.2);
    template["initial_velocity"] = json!([0.0, 0.0]);
    template["eta"] = json!(0.0);
    let agents: Vec<Value> = (0..na)
        .map(|k| {
            let phi = std::f64::consts::TAU * k as f64 / na as f64
                + jitter * (1.7 * k as f64 + phase).sin();
            let p = [15.0 * phi.cos(), 15.0 * phi.sin()];
            let mut a = template.clone();
            a["initial_position"] = json!(p);
            a["objective"]["target"] = json!([-p[0], -p[1]]);
            a
        })
        .collect();
    v["agents"] = json!(agents);
    v["controller"] = controller;
    v["simulation"]["horizon"] = json!(horizon);
    v["simulation"]["step"] = json!(0.01);
    v["simulation"]["mode"] = json!("sampled");
    system(&v)
}

/// max_speed 5 m/s and time_horizon 10 s (RVO2's Circle example uses tau = 10); radius r/2 = 1,
/// tracking time lambda v_max / (4 mu) = 0.025 s and settle time 0.1 s are the defaults.
fn orca_circle_controller() -> Value {
    json!({"law": "orca", "max_speed": 5.0, "time_horizon": 10.0})
}

#[test]
fn orca_antipodal_circle_swap() {
    // Symmetry is broken by jittering the angles (up to 0.1 rad): perfectly symmetric circles
    // deadlock in ORCA itself (RVO2 jams on its 16-agent Circle, reproduced bit for bit in
    // orca/simulator.rs, and the f64 port jams on the 64-agent one), and this ORCA has no
    // preferred-velocity perturbation to break it. Measured without jitter: 10 and 12 agents
    // stop in a ring around the centre (8 get through). 36 runs: 8, 10, 12 agents x 4
    // amplitudes x 3 phases.
    //
    // Measured over the 36 runs: every agent within 0.05 of its target by t = 9.8 s at the
    // latest, 5e-15 at t = 15 s; least pair distance 0.9901 x 2 r_a (12 agents, jitter 0.1),
    // typically 0.993-1.0. Kinematic ORCA (velocity changes instantly) keeps 2 r_a; our agents
    // reach the planned velocity through a first-order lag (0.025 s) saturated at mu, and the
    // positions lag the plan by about the velocity change times that lag, here at most 1% of
    // 2 r_a. We require 0.98 (twice the worst measured undershoot) and arrival to 1e-6 (the
    // final approach is exponential with time constants 0.1 s and 0.025 s, > 5 s before the
    // horizon).
    //
    // Not asserted: with the default max_speed (here 20 m/s) and time_horizon (0.2 s) the
    // jittered circles arrive but pairs come to 0.70-0.77 x 2 r_a (without jitter they jam
    // after coming to 0.78-0.86 x 2 r_a).
    let horizon = 15.0;
    let (mut worst_min, mut worst_final) = (f64::INFINITY, 0.0f64);
    let start = std::time::Instant::now();
    for na in [8, 10, 12] {
        for jitter in [0.01, 0.03, 0.05, 0.1] {
            for phase in [0.3, 1.1, 2.9] {
                let sys = orca_circle(na, jitter, phase, orca_circle_controller(), horizon);
                let orca = orca_of(&sys);
                assert_eq!((orca.radius, orca.time_step), (1.0, 0.01));
                let s = simulate(&sys).unwrap();
                let ratio = s.min_distance.unwrap() / (2.0 * orca.radius);
                let fin = s
                    .agents
                    .iter()
                    .map(|a| a.final_target_distance)
                    .fold(0.0, f64::max);
                let case = format!("{na} agents, jitter {jitter}, phase {phase}");
                assert!(ratio >= 0.98, "{case}: min distance {ratio} x 2 r_a");
                assert!(fin <= 1e-6, "{case}: an agent ends {fin} from its target");
                // `saturate` keeps |u| <= mu, so the ratio is at most 1 (checked exactly, as
                // `input_bound_holds`, by `saturated_inputs_are_within_the_bound_exactly`);
                // this sweep asserts the looser 1 + 4 eps.
                assert!(
                    s.max_input_ratio <= 1.0 + 4.0 * f64::EPSILON,
                    "{case}: max |u|/mu {}",
                    s.max_input_ratio
                );
                worst_min = worst_min.min(ratio);
                worst_final = worst_final.max(fin);
            }
        }
    }
    eprintln!(
        "ORCA circle: worst min distance {worst_min} x 2 r_a, worst final distance {worst_final:e}, {:.2} s",
        start.elapsed().as_secs_f64()
    );
}

// ---------------------------------------------------------- 5. validation names the field

fn validation_error(controller: Value) -> String {
    let mut v = example_b();
    v["controller"] = controller;
    match Scenario::from_json(&v.to_string()) {
        Err(e) => e.to_string(),
        Ok(s) => s
            .validate()
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default(),
    }
}

#[test]
fn controller_validation_errors_name_the_field() {
    // ORCA is planar: dimension 3 is refused on controller.law (the CBF takes any n).
    let mut v = example_b();
    v["dimension"] = json!(3);
    for a in v["agents"].as_array_mut().unwrap() {
        a["objective"]["target"]
            .as_array_mut()
            .unwrap()
            .push(json!(0.0));
        a["initial_position"]
            .as_array_mut()
            .unwrap()
            .push(json!(0.0));
    }
    v["controller"] = json!({"law": "cbf"});
    assert!(parse(&v).validate().is_ok());
    v["controller"] = json!({"law": "orca"});
    let e = parse(&v).validate().unwrap_err().to_string();
    assert!(e.starts_with("controller.law must be"), "{e}");
    assert!(
        e.contains("dimension 2") && e.contains("got dimension 3"),
        "{e}"
    );

    let e = validation_error(json!({"law": "cbf", "k1": -1}));
    assert_eq!(e, "controller.k1 must be > 0, got -1");
    let e = validation_error(json!({"law": "cbf", "k0": 0.0}));
    assert_eq!(e, "controller.k0 must be > 0, got 0");
    let e = validation_error(json!({"law": "orca", "max_speed": -2}));
    assert_eq!(e, "controller.max_speed must be > 0, got -2");
    let e = validation_error(json!({"law": "orca", "radius": 5.0}));
    assert!(
        e.starts_with("controller.radius must be < detection_radius / 2"),
        "{e}"
    );

    // Unknown fields: a serde error at the field's path, naming the accepted ones (also a field
    // of the other law).
    let e = validation_error(json!({"law": "cbf", "kk": 1}));
    assert!(e.starts_with("scenario JSON: controller.kk: unknown field `kk`, expected one of `radius`, `k1`, `k0`, `slack_weight`"), "{e}");
    let e = validation_error(json!({"law": "orca", "k1": 1}));
    assert!(e.starts_with("scenario JSON: controller.k1: unknown field `k1`, expected one of `radius`, `time_horizon`"), "{e}");

    // Unknown law, wrong case, no law.
    let e = validation_error(json!({"law": "rvo"}));
    assert!(e.starts_with("scenario JSON: controller.law: unknown variant `rvo`, expected one of `paper`, `orca`, `cbf`"), "{e}");
    let e = validation_error(json!({"law": "ORCA"}));
    assert!(e.contains("unknown variant `ORCA`"), "{e}");
    let e = validation_error(json!({"k1": 1.0}));
    assert!(
        e.starts_with("scenario JSON: controller: missing field `law`"),
        "{e}"
    );
}

/// Known gap, found while writing the test above: the unit variant `paper` of the internally
/// tagged `ControllerSpec` ignores `deny_unknown_fields`, so `{"law": "paper", "k1": 1}` (or a
/// mistyped peer's parameters) is accepted and the parameters are silently dropped.
#[test]

fn paper_controller_rejects_unknown_fields() {
    let e = validation_error(json!({"law": "paper", "k1": 1}));
    assert!(e.contains("unknown field `k1`"), "accepted: {e:?}");
}

// ------------------------------------------------------------------------ 6. determinism

/// min_distance, the final state, and the whole summary (timing fields zeroed) as bits/text.
fn fingerprint(sys: &System) -> (u64, Vec<u64>, String) {
    let (mut s, tr) = run_traced(sys);
    let f = tr.frames.last().unwrap();
    s.wall_time_s = 0.0;
    s.agent_steps_per_second = 0.0;
    (
        s.min_distance.unwrap().to_bits(),
        f.q.iter().chain(&f.qd).map(|x| x.to_bits()).collect(),
        serde_json::to_string(&s).unwrap(),
    )
}

#[test]
fn orca_and_cbf_runs_are_bit_identical() {
    let orca = orca_circle(12, 0.03, 0.3, orca_circle_controller(), 10.0);
    let other = orca_circle(8, 0.1, 2.9, orca_circle_controller(), 3.0);
    let cbf = cbf_head_on(json!({"law": "cbf"}), 12.0);
    for sys in [&orca, &cbf] {
        let first = fingerprint(sys);
        // Again on a fresh thread, after another scenario has used ORCA's thread-local scratch.
        let (sys2, other2) = (sys.clone(), other.clone());
        let second = std::thread::spawn(move || {
            fingerprint(&other2);
            fingerprint(&sys2)
        })
        .join()
        .unwrap();
        assert_eq!(first.0, second.0, "{}: min_distance", sys.name());
        assert_eq!(first.1, second.1, "{}: final state", sys.name());
        assert_eq!(first.2, second.2, "{}: summary", sys.name());
        // And once more on this thread, right after the other run.
        let third = fingerprint(sys);
        assert_eq!(first, third, "{}", sys.name());
    }
}

/// A certificate is about the paper's law only: the same design driven by ORCA or the CBF filter
/// gets `control_law` failing and no all-hold verdict, while the paper's law holds.
#[test]
fn certify_never_holds_for_another_law() {
    let text = std::fs::read_to_string("scenarios/designed_example_a_paper.json").unwrap();
    let base: serde_json::Value = serde_json::from_str(&text).unwrap();
    let report = |law: serde_json::Value| {
        let mut v = base.clone();
        v["controller"] = law;
        let sys = Scenario::from_json(&v.to_string())
            .unwrap()
            .validate()
            .unwrap();
        cavoid::certify::certify(&sys, cavoid_proofs::Variant::Paper)
    };
    assert!(report(json!({"law": "paper"})).all_hold);
    for law in [json!({"law": "orca"}), json!({"law": "cbf"})] {
        let rep = report(law.clone());
        assert!(!rep.all_hold, "{law}");
        let c = rep
            .conditions
            .iter()
            .find(|c| c.id == "control_law")
            .expect("a control_law entry");
        assert_eq!(
            c.verdict,
            cavoid_proofs::Verdict::Fails,
            "{law}: {}",
            c.claim
        );
    }
}
