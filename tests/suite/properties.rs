//! Property tests of the core formulas (proptest): the avoidance function (5)/(6), the input
//! bound of (2)-(4), Properties 2.1/2.2 of the nonlinear model, the exact ZOH step of (16),
//! the neighbour grid and the sensing-error bounds.

use cavoid::controller::{AvoidanceFunction, ControlLaw, Gains};
use cavoid::model::dynamics::{AddedMassField, Lagrangian, PointMass};
use cavoid::model::objective::Objective;
use cavoid::sensing::{uniform_in_ball, Adversary, PairRng, SenseContext, SensingModel, Sensor};
use cavoid::sim::dp54::{integrate, Dp54};
use cavoid::sim::neighbors::Grid;
use cavoid::vecops;
use nalgebra::{DVector, SymmetricEigen};
use proptest::prelude::*;

fn vec_n(n: usize, range: f64) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-range..range, n)
}

/// (R_Delta, h) with 0 < h < R_Delta.
fn radii() -> impl Strategy<Value = (f64, f64)> {
    (1.0f64..50.0, 0.02f64..0.98).prop_map(|(rd, f)| (rd, f * rd))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn avoidance_gradient_norm_is_at_most_one(n in 1usize..=4, (rd, h) in radii(), seed in any::<u64>()) {
        let f = AvoidanceFunction::new(h, rd);
        let mut rng = PairRng::new(seed, 0, 0, 1);
        let mut z = vec![0.0; n];
        uniform_in_ball(&mut rng, 1.5 * rd, &mut z);
        let mut g = vec![0.0; n];
        f.gradient(&z, &mut g);
        prop_assert!(vecops::norm(&g) <= 1.0 + 1e-12, "|grad| = {}", vecops::norm(&g));
    }

    #[test]
    fn avoidance_gradient_matches_finite_differences(n in 1usize..=3, (rd, h) in radii(), z in vec_n(3, 60.0)) {
        let z = &z[..n];
        let d = vecops::norm(z);
        // Away from the kinks |z| in {h, R_Delta} (and from 0 where (6) is undefined).
        let eps = 1e-5;
        prop_assume!(d > 1e-2 && (d - h).abs() > 1e-3 && (d - rd).abs() > 1e-3);
        let f = AvoidanceFunction::new(h, rd);
        let mut g = vec![0.0; n];
        f.gradient(z, &mut g);
        for k in 0..n {
            let mut zp = z.to_vec();
            let mut zm = z.to_vec();
            zp[k] += eps;
            zm[k] -= eps;
            let fd = (f.value(vecops::norm(&zp)) - f.value(vecops::norm(&zm))) / (2.0 * eps);
            prop_assert!((fd - g[k]).abs() <= 1e-6 * (1.0 + fd.abs()), "k={k} fd={fd} g={}", g[k]);
        }
    }

    /// With beta >= sup |grad V^o| (here the numerical sup plus margin), mu_bar from (4) and any
    /// configuration of up to N-1 sensed neighbours and any velocity: |u_i| <= mu_i.
    #[test]
    fn input_respects_mu_when_beta_bounds_the_objective_gradient(
        n in 2usize..=3, na in 2usize..=8, eps in 0.0f64..0.99, (rd, h) in radii(),
        alpha in 0.1f64..5.0, sigma in 0.5f64..10.0, delta in 1.0f64..8.0,
        mu in 1.0f64..200.0, seed in any::<u64>(),
    ) {
        let target = vec![1.0; n];
        let obj = Objective::new(alpha, sigma, delta, target);
        let beta = obj.beta_estimate().value * (1.0 + 1e-9);
        let gains = Gains::derived(mu, beta, na, eps);
        let law = ControlLaw { n_agents: na, big_r: rd * 1.05, epsilon: eps, avoidance: AvoidanceFunction::new(h, rd), };
        let mut rng = PairRng::new(seed, 1, 2, 3);
        let mut qi = vec![0.0; n];
        uniform_in_ball(&mut rng, 3.0 * sigma, &mut qi);
        let mut qd = vec![0.0; n];
        uniform_in_ball(&mut rng, 5.0, &mut qd);
        let mut zh = vec![0.0; (na - 1) * n];
        for c in zh.chunks_mut(n) {
            uniform_in_ball(&mut rng, 1.2 * rd, c);
        }
        let mut u = vec![0.0; n];
        law.control(&gains, &obj, &qi, &qd, zh.chunks_exact(n), &mut u);
        prop_assert!(vecops::norm(&u) <= mu * (1.0 + 1e-12), "|u| = {} > mu = {mu}", vecops::norm(&u));
    }

    #[test]
    fn avoidance_input_vanishes_without_detected_neighbours(n in 2usize..=3, (rd, h) in radii(), q in vec_n(3, 30.0), v in vec_n(3, 5.0)) {
        let obj = Objective::new(2.0, 5.0, 7.0, vec![0.0; n]);
        let gains = Gains::derived(100.0, 0.2, 4, 0.3);
        let law = ControlLaw { n_agents: 4, big_r: rd + 0.1, epsilon: 0.3, avoidance: AvoidanceFunction::new(h, rd), };
        let mut u = vec![0.0; n];
        law.control(&gains, &obj, &q[..n], &v[..n], std::iter::empty(), &mut u);
        let mut uo = vec![0.0; n];
        obj.gradient(&q[..n], &mut uo);
        for k in 0..n {
            prop_assert_eq!(u[k], -gains.mu_bar * uo[k]);
        }
    }

    /// Property 2.1: M_dot = C + C^T, with M_dot the central difference of M(q + s q_dot) in s.
    /// Property 2.2: the eigenvalues of M(q) lie in [lambda_min, lambda_max].
    #[test]
    fn added_mass_model_satisfies_properties_2_1_and_2_2(n in 2usize..=3, q in vec_n(3, 10.0), qd in vec_n(3, 3.0),
        mass in 0.5f64..5.0, added in 0.0f64..3.0, w in 0.1f64..2.0) {
        let m = AddedMassField { n, mass, added_mass: added, wavenumber: w, damping: 0.1 };
        let (q, qd) = (&q[..n], &qd[..n]);
        let s = 1e-6;
        let qp: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a + s * b).collect();
        let qm: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a - s * b).collect();
        let mdot = (m.mass_matrix(&qp) - m.mass_matrix(&qm)) / (2.0 * s);
        let c = m.coriolis_matrix(q, qd);
        let diff = &mdot - (&c + c.transpose());
        prop_assert!(diff.abs().max() < 1e-6 * (1.0 + mdot.abs().max()), "{diff}");
        let eig = SymmetricEigen::new(m.mass_matrix(q)).eigenvalues;
        let b = m.inertia_bounds();
        for e in eig.iter() {
            prop_assert!(*e >= b.lambda_min * (1.0 - 1e-12) && *e <= b.lambda_max * (1.0 + 1e-12));
        }
        // The closed-form C q_dot equals the Christoffel matrix times q_dot ...
        let mut cq = vec![0.0; n];
        m.coriolis_times_velocity(q, qd, &mut cq);
        let cqm = &c * DVector::from_column_slice(qd);
        for k in 0..n {
            prop_assert!((cq[k] - cqm[k]).abs() < 1e-9 * (1.0 + cqm[k].abs()));
        }
        // ... and the allocation-free acceleration solves M a = u - C q_dot - rho q_dot.
        let u: Vec<f64> = (0..n).map(|k| k as f64 - 0.5).collect();
        let mut a = vec![0.0; n];
        m.acceleration(q, qd, &u, &mut a);
        let lhs = m.mass_matrix(q) * DVector::from_column_slice(&a);
        for k in 0..n {
            let rhs = u[k] - cqm[k] - 0.1 * qd[k];
            prop_assert!((lhs[k] - rhs).abs() < 1e-9 * (1.0 + rhs.abs()));
        }
    }

    /// The exact zero-order-hold step of (16) agrees with an accurate numerical integration.
    #[test]
    fn zoh_step_of_16_is_exact(mass in 0.1f64..10.0, rho in prop_oneof![Just(0.0), 1e-9f64..1e-3, 1e-3f64..5.0],
        dt in 1e-4f64..0.5, v0 in -5.0f64..5.0, u in -100.0f64..100.0) {
        let p = PointMass { n: 1, mass, damping: rho };
        let c = p.zoh_coefficients(dt);
        let (q1, v1) = (c.phi_q * v0 + c.b_q * u, c.phi_v * v0 + c.b_v * u);
        let mut y = vec![0.0, v0];
        let mut f = |y: &[f64], dy: &mut [f64]| { dy[0] = y[1]; dy[1] = (u - rho * y[1]) / mass; };
        let mut h = dt / 10.0;
        integrate(&mut Dp54::new(2), &mut f, &mut y, dt, &mut h, 1e-13).unwrap();
        prop_assert!((y[0] - q1).abs() <= 1e-9 * (1.0 + q1.abs()), "{} vs {q1}", y[0]);
        prop_assert!((y[1] - v1).abs() <= 1e-9 * (1.0 + v1.abs()), "{} vs {v1}", y[1]);
    }

    /// The hashed grid finds exactly the pairs that all-pairs finds within the radius.
    #[test]
    fn grid_finds_the_same_pairs_as_all_pairs(n in 1usize..=3, na in 2usize..200, spread in 1.0f64..100.0, radius in 0.5f64..10.0, seed in any::<u64>()) {
        let mut q = vec![0.0; na * n];
        for (i, c) in q.chunks_mut(n).enumerate() {
            uniform_in_ball(&mut PairRng::new(seed, 0, i, 0), spread, c);
        }
        let mut grid = Grid::new(n, radius);
        grid.build(&q);
        let mut got = Vec::new();
        let complete = grid.for_each_candidate(|i, j| {
            if vecops::dist(&q[i*n..(i+1)*n], &q[j*n..(j+1)*n]) <= radius { got.push((i, j)) }
            true
        });
        prop_assert!(complete);
        got.sort();
        let mut want = Vec::new();
        for i in 0..na { for j in i+1..na {
            if vecops::dist(&q[i*n..(i+1)*n], &q[j*n..(j+1)*n]) <= radius { want.push((i, j)); }
        }}
        prop_assert_eq!(&got, &want);
        // Stopped after k candidates, it reports so and visits no more.
        let mut visited = 0usize;
        let stop = 1 + (seed % 7) as usize;
        let complete = grid.for_each_candidate(|_, _| { visited += 1; visited < stop });
        prop_assert!(complete == (visited < stop));
        prop_assert!(visited <= stop);
    }

    /// Every model with a declared bound stays within it, on random states.
    #[test]
    fn sensing_models_respect_their_declared_bound(n in 2usize..=3, seed in any::<u64>(), k in 0u64..1000, which in 0usize..5) {
        let na = 4;
        let delta = 0.15;
        let model = match which {
            0 => SensingModel::UniformBall { radius: delta },
            1 => SensingModel::Bias { vector: { let mut v = vec![0.0; n]; uniform_in_ball(&mut PairRng::new(seed, 9, 9, 9), delta, &mut v); v } },
            2 => SensingModel::Quantization { step: 2.0 * delta / (n as f64).sqrt() },
            3 => SensingModel::Adversary { kind: Adversary::Farther, radius: delta },
            _ => SensingModel::Adversary { kind: Adversary::LyapunovAscent, radius: delta },
        };
        let bound = model.declared_bound(n).unwrap();
        prop_assert!(bound <= delta * (1.0 + 1e-12));
        let mut q = vec![0.0; na * n];
        let mut qd = vec![0.0; na * n];
        for (i, c) in q.chunks_mut(n).enumerate() { uniform_in_ball(&mut PairRng::new(seed, 1, i, 0), 25.0, c); }
        for (i, c) in qd.chunks_mut(n).enumerate() { uniform_in_ball(&mut PairRng::new(seed, 2, i, 0), 3.0, c); }
        let mut s = Sensor::new(model, seed, n, na, 0.01);
        s.begin_sample(k, &q);
        let ctx = SenseContext { n, n_agents: na, q: &q, qd: &qd, avoidance: AvoidanceFunction::new(10.0, 19.85), big_r: 20.0, epsilon: 0.16 };
        let mut d = vec![0.0; n];
        for i in 0..na { for j in 0..na { if i != j {
            s.error(&ctx, i, j, &mut d);
            prop_assert!(vecops::norm(&d) <= bound * (1.0 + 1e-12) + 1e-15, "|d| = {} > {bound}", vecops::norm(&d));
        }}}
    }
}

#[test]
fn lyapunov_adversary_beats_random_errors_on_the_pair_rate() {
    // One pair in the middle band of (5); the adversary's pair term of V_dot must be at least
    // that of any sampled error on the sphere.
    let n = 2;
    let af = AvoidanceFunction::new(10.19, 19.85);
    let q = vec![0.0, 0.0, 12.0, 3.0];
    let qd = vec![1.0, 0.5, 0.0, 0.0];
    let ctx = SenseContext {
        n,
        n_agents: 2,
        q: &q,
        qd: &qd,
        avoidance: af,
        big_r: 20.0,
        epsilon: 0.16,
    };
    let mut s = Sensor::new(
        SensingModel::Adversary {
            kind: Adversary::LyapunovAscent,
            radius: 0.15,
        },
        0,
        n,
        2,
        0.01,
    );
    s.begin_sample(0, &q);
    let mut d = vec![0.0; n];
    s.error(&ctx, 0, 1, &mut d);
    let score = |d: &[f64]| {
        let zh = [q[0] - q[2] - d[0], q[1] - q[3] - d[1]];
        let sf = af.gradient_factor(vecops::norm(&zh));
        -(sf * (zh[0] * qd[0] + zh[1] * qd[1]))
    };
    let best = score(&d);
    for k in 0..3600 {
        let a = std::f64::consts::TAU * k as f64 / 3600.0;
        let e = [0.15 * a.cos(), 0.15 * a.sin()];
        assert!(
            score(&e) <= best + 1e-12,
            "direction {a} beats the adversary: {} > {best}",
            score(&e)
        );
    }
}
