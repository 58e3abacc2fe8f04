//! Simulator behaviour: determinism, neighbour-search independence, dimension n = 3, general
//! Lagrangian agents, and the Filippov treatment of the theta discontinuity.

use cavoid::generators::crowd;
use cavoid::scenario::{AddedMassFieldSpec, DelaySpec, PointMassSpec};
use cavoid::scenario::{
    DynamicsSpec, InitialVelocity, Mode, NeighborSearch, Scenario, SensingSpec,
};
use cavoid::sim::{simulate, simulate_with, MemoryTrace, RunOptions, Summary};

fn example_a() -> Scenario {
    Scenario::from_json(&std::fs::read_to_string("scenarios/paper_example_a.json").unwrap())
        .unwrap()
}

fn without_timing(mut s: Summary) -> String {
    s.wall_time_s = 0.0;
    s.agent_steps_per_second = 0.0;
    serde_json::to_string(&s).unwrap()
}

/// Simulate, keeping every `every`-th frame (and the last).
fn traced(sys: &cavoid::scenario::System, every: u64) -> (Summary, MemoryTrace) {
    let mut tr = MemoryTrace::default();
    let sum = simulate_with(
        sys,
        RunOptions {
            recorder: Some(&mut tr),
            record_every: every,
            progress: None,
            verdict_only: false,
            deadline: None,
        },
    )
    .unwrap();
    (sum, tr)
}

fn last_state(s: &Scenario) -> (Summary, Vec<u64>) {
    let sys = s.validate().unwrap();
    let mut tr = MemoryTrace::default();
    let sum = simulate_with(
        &sys,
        RunOptions {
            recorder: Some(&mut tr),
            record_every: u64::MAX,
            progress: None,
            verdict_only: false,
            deadline: None,
        },
    )
    .unwrap();
    let f = tr.frames.last().unwrap();
    (sum, f.q.iter().chain(&f.qd).map(|x| x.to_bits()).collect())
}

#[test]
fn same_scenario_and_seed_give_bit_identical_summaries() {
    for mode in [Mode::Sampled, Mode::Continuous] {
        let mut s = example_a();
        s.simulation.mode = mode;
        s.simulation.horizon = 30.0;
        let a = without_timing(simulate(&s.validate().unwrap()).unwrap());
        let b = without_timing(simulate(&s.validate().unwrap()).unwrap());
        assert_eq!(a, b);
        s.simulation.seed += 1;
        let c = without_timing(simulate(&s.validate().unwrap()).unwrap());
        assert_ne!(a, c, "the seed must matter for uniform noise");
    }
}

#[test]
fn grid_and_all_pairs_neighbour_search_give_bit_identical_runs() {
    for n in [2, 3] {
        let mut s = crowd(150, n, 10.0, 5);
        s.simulation.horizon = 0.5;
        s.simulation.neighbor_search = NeighborSearch::AllPairs;
        let (a, qa) = last_state(&s);
        s.simulation.neighbor_search = NeighborSearch::Grid;
        let (b, qb) = last_state(&s);
        assert_eq!(qa, qb, "n = {n}");
        assert_eq!(a.max_input_ratio.to_bits(), b.max_input_ratio.to_bits());
        assert_eq!(a.lyapunov.last.to_bits(), b.lyapunov.last.to_bits());
        assert_eq!(
            a.min_distance.map(f64::to_bits),
            b.min_distance.map(f64::to_bits)
        );
    }
}

/// Four agents swap places through the centre of a cube in R^3.
#[test]
fn three_dimensional_swap_keeps_separation_in_both_modes() {
    let mut s = example_a();
    s.dimension = 3;
    let corners = [
        [20.0, 20.0, 20.0],
        [-20.0, -20.0, 20.0],
        [20.0, -20.0, -20.0],
        [-20.0, 20.0, -20.0],
    ];
    for (a, c) in s.agents.iter_mut().zip(corners) {
        a.initial_position = c.to_vec();
        a.objective.target = c.iter().map(|x| -x).collect();
        a.objective.sigma = 15.0;
        a.initial_velocity = InitialVelocity::Vector(vec![0.0; 3]);
        a.beta = None; // estimated from (17)
        a.mu_bar = None;
        a.gamma = None;
    }
    s.simulation.horizon = 80.0;
    for mode in [Mode::Sampled, Mode::Continuous] {
        s.simulation.mode = mode;
        let sum = simulate(&s.validate().unwrap()).unwrap();
        assert!(
            sum.separation_holds && sum.input_bound_holds,
            "{mode:?}: {:?}",
            sum.min_distance
        );
        assert!(
            sum.pairs
                .as_ref()
                .unwrap()
                .iter()
                .any(|p| p.first_detection.is_some()),
            "agents must interact"
        );
    }
}

#[test]
fn added_mass_agents_run_in_both_modes_and_agree() {
    let mut s = example_a();
    for a in &mut s.agents {
        a.dynamics = DynamicsSpec::AddedMassField(AddedMassFieldSpec {
            mass: 1.5,
            added_mass: 0.5,
            wavenumber: 0.2,
            damping: 1.0 / 15.0,
        });
        a.mu_bar = None;
        a.gamma = None;
    }
    s.sensing = SensingSpec::None;
    s.simulation.horizon = 20.0;
    s.simulation.step = 0.001;
    s.simulation.mode = Mode::Sampled;
    let (a, qa) = last_state(&s);
    s.simulation.mode = Mode::Continuous;
    let (b, qb) = last_state(&s);
    assert!(a.separation_holds && b.separation_holds);
    // Sampled (held input, 1 ms) and continuous agree to first order in the period.
    for (x, y) in qa.iter().zip(&qb).take(8) {
        let (x, y) = (f64::from_bits(*x), f64::from_bits(*y));
        assert!((x - y).abs() < 0.05, "{x} vs {y}");
    }
    // Property 2.1 makes V non-increasing along the continuous loop (Delta = 0).
    assert!(
        b.lyapunov_max_increase <= 1e-6,
        "{}",
        b.lyapunov_max_increase
    );
}

/// Two agents at rest or slowing down inside each other's detection region, with an avoidance
/// force (1.5 N) far below the theta "friction" (gamma = 31.7 N): the Filippov solution sticks.
fn sticking_scenario() -> Scenario {
    let mut s = example_a();
    s.agents.truncate(2);
    s.epsilon = 0.5;
    s.h = 5.0;
    s.sensing = SensingSpec::None;
    let specs = [([0.0, 0.0], [0.5, 0.0]), ([19.5, 0.0], [0.0, 0.0])];
    for (a, (q, v)) in s.agents.iter_mut().zip(specs) {
        a.initial_position = q.to_vec();
        a.objective.target = q.to_vec();
        a.objective.alpha = 1.0;
        a.initial_velocity = InitialVelocity::Vector(v.to_vec());
        a.beta = None;
        a.mu_bar = None;
        a.gamma = None;
    }
    s.simulation.horizon = 2.0;
    s
}

#[test]
fn continuous_mode_sticks_at_zero_velocity_instead_of_chattering() {
    let mut s = sticking_scenario();
    s.simulation.mode = Mode::Continuous;
    let sys = s.validate().unwrap();
    let (sum, tr) = traced(&sys, 1);
    assert!(sum.integrator.stick_events >= 1, "{:?}", sum.integrator);
    let last = tr.frames.last().unwrap();
    assert!(last.qd.iter().all(|v| *v == 0.0), "{:?}", last.qd);
    // Stopping distance v0^2 m / (2 (f + F)) with f = gamma (one neighbour, N - 1 = 1) and the
    // avoidance push F = mu_bar |dV^a/dq| ~ 1.5 N opposing the motion, and the damping of (16):
    // x = (m/rho) (v0 - (c/rho) ln(1 + rho v0 / c)), c = f + F; about 5.65 mm.
    let a = &sys.agents()[0];
    let push =
        a.gains.mu_bar * (1.0 - sys.r_delta() / 19.5).abs() / (sys.r_delta() - sys.h()) * 19.5;
    let (m, rho, c, v0) = (1.5, 1.0 / 15.0, a.gains.gamma + push, 0.5);
    let expected = m / rho * (v0 - c / rho * (1.0 + rho * v0 / c).ln());
    assert!(
        (last.q[0] - expected).abs() < 1e-3 * expected,
        "{} vs {expected}",
        last.q[0]
    );
    assert!(
        sum.lyapunov_max_increase <= 1e-9,
        "{}",
        sum.lyapunov_max_increase
    );
    // The event logic costs a handful of rejected steps, not a cascade.
    assert!(sum.integrator.rejected_steps < 100, "{:?}", sum.integrator);
}

#[test]
fn sampled_mode_chatters_and_injects_energy_as_a_digital_theta_would() {
    let mut s = sticking_scenario();
    s.simulation.mode = Mode::Sampled;
    let sys = s.validate().unwrap();
    let (sum, tr) = traced(&sys, 1);
    let last = tr.frames.last().unwrap();
    let speed = (last.qd[0].powi(2) + last.qd[1].powi(2)).sqrt();
    assert!(
        speed > 0.01,
        "held theta keeps flipping the velocity: {speed}"
    );
    assert!(
        sum.lyapunov_max_increase > 1e-4,
        "{}",
        sum.lyapunov_max_increase
    );
}

#[test]
fn delay_model_reports_the_error_it_produced() {
    let mut s = example_a();
    s.sensing = SensingSpec::Delay(DelaySpec { samples: 50 });
    s.simulation.mode = Mode::Sampled;
    s.simulation.horizon = 40.0;
    let sum = simulate(&s.validate().unwrap()).unwrap();
    assert_eq!(sum.sensing_declared_bound, None);
    // 0.5 s of delay at a few m/s: well above Delta = 0.15.
    assert!(sum.max_sensing_error > 0.5, "{}", sum.max_sensing_error);
}

/// Away from every other agent the avoidance terms vanish and, by (14)-(16), V_dot is minus the
/// friction dissipation, sum_i rho_i |q_dot_i|^2 / mu_bar_i. The chords of V between recorded
/// samples match the trapezoid of that rate, and `max_rate` (the largest mean rate over one
/// integration step) lies between the largest chord and the least dissipation at a sample.
#[test]
fn lyapunov_rate_away_from_others_is_minus_the_friction_dissipation() {
    let mut s = example_a();
    s.simulation.mode = Mode::Continuous;
    s.simulation.horizon = 20.0;
    s.sensing = SensingSpec::None;
    let specs = [
        ([0.0, 0.0], [6.0, 0.0], [0.8, 0.0]),
        ([200.0, 0.0], [200.0, 7.0], [0.0, -0.6]),
        ([0.0, 200.0], [-5.0, 200.0], [0.3, 0.4]),
    ];
    for (a, (q, target, v)) in s.agents.iter_mut().zip(specs) {
        a.initial_position = q.to_vec();
        a.objective.target = target.to_vec();
        a.initial_velocity = InitialVelocity::Vector(v.to_vec());
    }
    let sys = s.validate().unwrap();
    let (sum, tr) = traced(&sys, 1);
    assert!(sum.min_distance.is_none_or(|d| d > sys.regions().big_r));
    let dissipation = |qd: &[f64]| -> f64 {
        s.agents
            .iter()
            .zip(sys.agents())
            .enumerate()
            .map(|(i, (spec, a))| {
                let DynamicsSpec::PointMass(PointMassSpec { damping, .. }) = spec.dynamics else {
                    unreachable!("example A has point masses")
                };
                let v2: f64 = qd[2 * i..2 * i + 2].iter().map(|x| x * x).sum();
                damping * v2 / a.gains.mu_bar
            })
            .sum()
    };
    let (mut chord_max, mut least_d, mut d_max) = (f64::MIN, f64::INFINITY, 0.0f64);
    for w in tr.frames.windows(2) {
        let (d0, d1) = (dissipation(&w[0].qd), dissipation(&w[1].qd));
        let chord = (w[1].lyapunov - w[0].lyapunov) / (w[1].t - w[0].t);
        let trapezoid = -(d0 + d1) / 2.0;
        assert!(
            (chord - trapezoid).abs() <= 1e-3 * d0.max(d1) + 1e-12,
            "t {}: chord {chord} vs -(D0 + D1)/2 = {trapezoid}",
            w[0].t
        );
        chord_max = chord_max.max(chord);
        least_d = least_d.min(d0.min(d1));
        d_max = d_max.max(d0);
    }
    let rate = sum.lyapunov.max_rate;
    assert!(rate < 0.0, "V falls throughout: {rate}");
    assert!(
        rate >= chord_max - 1e-12,
        "{rate} below the largest chord {chord_max}"
    );
    assert!(
        rate <= -least_d + 1e-3 * d_max,
        "{rate} above -(least D) = {}",
        -least_d
    );
}

/// Chattering at a theta switching surface (relative degree 2: the switch acts on
/// accelerations, and here the switching rate vanishes on the surface): agent 1 rests next to
/// agent 2, which passes at distance ~R, so theta switches back and forth with ever shorter
/// intervals (a Zeno accumulation) near t = 8.8 s. Locating every switch never reached the next
/// sample instant (one simulation ran for minutes, stalling `tests/search/certify_attack.rs`); after
/// `MAX_SWITCHES_PER_PAIR` switches of a pair in a period that pair switches at step ends. The run
/// reaches the horizon in a few thousand steps, says so in its counts, and V (14) still does not
/// rise beyond the oracle's allowance (no energy is injected), in both the full and the
/// verdict-only run.
#[test]
fn zeno_chattering_at_a_theta_switching_surface_reaches_the_horizon() {
    let text = std::fs::read_to_string("tests/data/zeno_theta_chatter.json").unwrap();
    let case: cavoid::fuzzing::Case = serde_json::from_str(&text).unwrap();
    let sys = case.system().expect("the case validates");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    for verdict_only in [false, true] {
        let s = simulate_with(
            &sys,
            RunOptions {
                verdict_only,
                deadline: Some(deadline),
                ..Default::default()
            },
        )
        .expect("reaches the horizon");
        let it = &s.integrator;
        assert!(it.theta_chatter_periods >= 1, "{it:?}");
        assert!(it.accepted_steps + it.rejected_steps < 200_000, "{it:?}");
        let v = cavoid::fuzzing::oracle::violations(&sys, &Ok(s.clone()));
        assert!(v.is_empty(), "{v:?}");
        assert!(
            s.lyapunov_max_increase <= cavoid::fuzzing::oracle::lyapunov_allowance(&sys, &s),
            "V rose by {}",
            s.lyapunov_max_increase
        );
    }
}

/// Windows in full runs: a continuous run without a recorder integrates interaction-free
/// stretches across sample instants (`window_periods` > 0); a run that records every sample
/// steps period by period. Both integrate the same ODE (no pair within R: the right-hand side
/// depends neither on the held errors nor on t), so they must agree to integration accuracy:
/// the same verdicts, closest pair, detection entries and events, and the least distance and its
/// time, max |u|/mu, V(0), V(T), max V, the event times, each pair's least distance and each
/// agent's final distance to its target closer to the period-by-period value than a quarter of
/// that value's own integration error (estimated against the same run at 1/1000 of the
/// tolerance), or within 1e-9 relative.
#[test]
fn windows_in_full_runs_agree_with_period_by_period_integration() {
    for file in [
        "scenarios/paper_example_a.json",
        "scenarios/paper_example_b.json",
        "scenarios/designed_example_a_tight.json",
    ] {
        let mut sc = Scenario::from_json(&std::fs::read_to_string(file).unwrap()).unwrap();
        assert_eq!(sc.simulation.mode, Mode::Continuous, "{file}");
        let sys = sc.validate().unwrap();
        let windowed = simulate(&sys).unwrap();
        let (stepped, _) = traced(&sys, 1);
        sc.simulation.tolerance /= 1000.0;
        let (fine, _) = traced(&sc.validate().unwrap(), 1);
        assert!(
            windowed.integrator.window_periods >= sys.steps() / 4,
            "{file}: {} of {} periods in windows",
            windowed.integrator.window_periods,
            sys.steps()
        );
        assert_eq!(stepped.integrator.window_periods, 0, "{file}");
        assert!(windowed.integrator.accepted_steps < stepped.integrator.accepted_steps / 2);
        let close = |what: &str, w: f64, p: f64, f: f64| {
            assert!(
                (w - p).abs() <= 0.25 * (p - f).abs() + 1e-9 * p.abs().max(1.0),
                "{file}: {what}: {w} (windows) vs {p} (period by period; {f} at tolerance/1000)"
            );
        };
        assert_eq!(windowed.separation_holds, stepped.separation_holds);
        assert_eq!(windowed.collision_free, stepped.collision_free);
        assert_eq!(windowed.input_bound_holds, stepped.input_bound_holds);
        assert_eq!(windowed.min_distance_pair, stepped.min_distance_pair);
        let opt = |x: Option<f64>| x.unwrap();
        close(
            "min distance",
            opt(windowed.min_distance),
            opt(stepped.min_distance),
            opt(fine.min_distance),
        );
        close(
            "its time",
            opt(windowed.min_distance_time),
            opt(stepped.min_distance_time),
            opt(fine.min_distance_time),
        );
        close(
            "max |u|/mu",
            windowed.max_input_ratio,
            stepped.max_input_ratio,
            fine.max_input_ratio,
        );
        let (lw, lp, lf) = (&windowed.lyapunov, &stepped.lyapunov, &fine.lyapunov);
        close("V(0)", lw.initial, lp.initial, lf.initial);
        close("V(T)", lw.last, lp.last, lf.last);
        close("max V", lw.max, lp.max, lf.max);
        for s in [&windowed, &stepped] {
            assert!(s.lyapunov_max_increase <= 1e-12 * (1.0 + s.lyapunov.initial));
        }
        let pairs = |s: &Summary| s.pairs.clone().unwrap();
        let (pw, pp, pf) = (pairs(&windowed), pairs(&stepped), pairs(&fine));
        for ((a, b), c) in pw.iter().zip(&pp).zip(&pf) {
            assert_eq!(
                a.detection_entries, b.detection_entries,
                "{file} {:?}",
                a.pair
            );
            for (x, y, z) in [
                (a.first_detection, b.first_detection, c.first_detection),
                (a.first_conflict, b.first_conflict, c.first_conflict),
                (a.first_avoidance, b.first_avoidance, c.first_avoidance),
            ] {
                assert_eq!(x.is_some(), y.is_some(), "{file} {:?}", a.pair);
                if let (Some(x), Some(y), Some(z)) = (x, y, z) {
                    close("event time", x, y, z);
                }
            }
            close(
                "pair min distance",
                a.min_distance,
                b.min_distance,
                c.min_distance,
            );
        }
        for ((a, b), c) in windowed
            .agents
            .iter()
            .zip(&stepped.agents)
            .zip(&fine.agents)
        {
            close(
                "distance to the target at T",
                a.final_target_distance,
                b.final_target_distance,
                c.final_target_distance,
            );
        }
    }
}

/// The sampled loop steps exactly one period at a time whatever is recorded, so its summary is
/// the same bits with a recorder at any cadence or none (the CLI attaches none when it keeps
/// nothing): Examples A and B, with their sensing noise, recorded every 1, 5, 7 samples or only
/// at the end.
#[test]
fn sampled_summaries_do_not_depend_on_the_recorder() {
    for file in [
        "scenarios/paper_example_a.json",
        "scenarios/paper_example_b.json",
    ] {
        let mut s = Scenario::from_json(&std::fs::read_to_string(file).unwrap()).unwrap();
        s.simulation.mode = Mode::Sampled;
        s.simulation.horizon = 60.0;
        let sys = s.validate().unwrap();
        let bare = without_timing(simulate(&sys).unwrap());
        for every in [1, 5, 7, u64::MAX] {
            assert_eq!(
                without_timing(traced(&sys, every).0),
                bare,
                "{file}, every {every}"
            );
        }
    }
}
