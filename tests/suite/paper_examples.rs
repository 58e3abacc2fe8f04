//! Reproduction of Section VI with the shipped scenario files, as printed. The assertions are
//! the paper's statements about Figs. 3-6, checked on our simulation (continuous-time closed
//! loop, the paper's setting), plus what the sampled-data loop at T_s = 0.01 s does.

use cavoid::scenario::{Mode, Scenario, System};
use cavoid::sim::{simulate, PairStats, Summary};

fn load(path: &str) -> System {
    let text = std::fs::read_to_string(path).unwrap();
    Scenario::load(&text).unwrap().1
}

fn pair(s: &Summary, i: usize, j: usize) -> &PairStats {
    // 1-based agent numbers as in the paper.
    s.pairs
        .as_ref()
        .unwrap()
        .iter()
        .find(|p| p.pair == [i - 1, j - 1])
        .unwrap()
}

fn initial_target_distance(sys: &System, i: usize) -> f64 {
    cavoid::vecops::dist(&sys.agents()[i].q0, &sys.agents()[i].objective.target)
}

#[test]
fn example_a_pairs_23_34_12_enter_detection_and_never_come_closer_than_r() {
    let sys = load("scenarios/paper_example_a.json");
    assert_eq!(sys.mode(), Mode::Continuous);
    let s = simulate(&sys).unwrap();
    for (i, j) in [(2, 3), (3, 4), (1, 2)] {
        let p = pair(&s, i, j);
        assert!(
            p.first_detection.is_some(),
            "pair {{{i},{j}}} never entered D: {p:?}"
        );
        assert!(
            p.first_conflict.is_none(),
            "pair {{{i},{j}}} entered W: {p:?}"
        );
    }
    // The paper: 2 and 4 approach 3 at t ~ 19 s; 1 and 2 meet at t ~ 44 s, and again later.
    let p34 = pair(&s, 3, 4).first_detection.unwrap();
    let p23 = pair(&s, 2, 3).first_detection.unwrap();
    let p12 = pair(&s, 1, 2);
    assert!(
        (12.0..22.0).contains(&p34) && (12.0..22.0).contains(&p23),
        "{p34} {p23}"
    );
    assert!(
        (40.0..47.0).contains(&p12.first_detection.unwrap()),
        "{p12:?}"
    );
    assert!(p12.detection_entries >= 2, "{p12:?}");
    assert!(s.separation_holds && s.collision_free);
    assert!(s.min_distance.unwrap() > sys.regions().r);
    assert!(s.input_bound_holds);
    for i in 0..4 {
        let d0 = initial_target_distance(&sys, i);
        let d1 = s.agents[i].final_target_distance;
        assert!(
            d1 < 0.15 * d0,
            "agent {} did not approach its target: {d0} -> {d1}",
            i + 1
        );
    }
    // V (14) never increases in the continuous loop (here even though the printed design misses
    // conditions (ii)-(iii) narrowly; see the design checks).
    assert!(
        s.lyapunov_max_increase <= 1e-6,
        "{}",
        s.lyapunov_max_increase
    );
}

#[test]
fn example_a_event_times_are_robust_to_the_noise_and_sampled_loops_stay_safe() {
    // The continuous loop puts the {1,2} encounter at 40-47 s for every noise seed; the sampled
    // loop at T_s = 0.01 s keeps the separation for every seed too (where exactly the encounters
    // happen then varies with the seed: the guide's "Sampled and continuous closed loops", docs/src/simulate.md), and at
    // T_s = 0.001 s it follows the continuous loop.
    let text = std::fs::read_to_string("scenarios/paper_example_a.json").unwrap();
    for seed in 1..=4 {
        // Each variant is validated again (a validated System cannot be edited).
        let mut scenario = Scenario::from_json(&text).unwrap();
        scenario.simulation.seed = seed;
        let sys = scenario.validate().unwrap();
        let c = simulate(&sys).unwrap();
        let t12 = pair(&c, 1, 2).first_detection.expect("pair {1,2} meets");
        assert!((40.0..47.0).contains(&t12), "seed {seed}: {t12}");
        scenario.simulation.mode = Mode::Sampled;
        let sys = scenario.validate().unwrap();
        let s = simulate(&sys).unwrap();
        assert!(
            s.separation_holds && s.collision_free && s.input_bound_holds,
            "seed {seed}"
        );
        if seed == 1 {
            scenario.simulation.step = 0.001;
            let sys = scenario.validate().unwrap();
            assert_eq!(sys.steps(), 120_000);
            let fine = simulate(&sys).unwrap();
            let f12 = pair(&fine, 1, 2).first_detection.expect("pair {1,2} meets");
            assert!((f12 - t12).abs() < 1.0, "{f12} vs {t12}");
        }
    }
}

#[test]
fn example_b_agents_2_and_3_enter_agent_1s_detection_repeatedly_but_never_its_avoidance_region() {
    let sys = load("scenarios/paper_example_b.json");
    let s = simulate(&sys).unwrap();
    for j in [2, 3] {
        let p = pair(&s, 1, j);
        assert!(p.first_detection.unwrap() < 2.0, "{p:?}");
        assert!(p.detection_entries >= 2, "{p:?}");
        assert!(
            p.first_avoidance.is_none() && p.min_distance > sys.regions().r,
            "{p:?}"
        );
    }
    assert!(s.separation_holds && s.collision_free && s.input_bound_holds);
    for i in 1..3 {
        let d0 = initial_target_distance(&sys, i);
        assert!(
            s.agents[i].final_target_distance < 0.2 * d0,
            "agent {}",
            i + 1
        );
    }
    assert!(s.agents[0].final_target_distance < 1.0);
    assert!(s.lyapunov_max_increase <= 1e-6);
}

#[test]
fn printed_gains_match_the_formulas_to_printed_precision_except_gamma_3_and_4() {
    // mu_bar = mu / (N - 1 + eps + beta) and gamma = eps mu_bar, with the printed beta, rounded
    // to the printed two decimals. Example A's gamma_3 = gamma_4 = 4.78 is not: eps * mu_bar_3
    // = 0.16 * 29.797... = 4.7676 rounds to 4.77. The controller runs with the printed 4.78.
    let round2 = |x: f64| (x * 100.0).round() / 100.0;
    for (path, na, eps) in [
        ("scenarios/paper_example_a.json", 4, 0.16),
        ("scenarios/paper_example_b.json", 3, 0.0),
    ] {
        let sys = load(path);
        for (i, a) in sys.agents().iter().enumerate() {
            let g = cavoid::controller::Gains::derived(a.gains.mu, a.gains.beta, na, eps);
            assert_eq!(round2(g.mu_bar), a.gains.mu_bar, "{path} agent {}", i + 1);
            let gamma_matches = round2(g.gamma) == round2(a.gains.gamma);
            let known_misprint = na == 4 && i >= 2;
            assert_eq!(
                gamma_matches,
                !known_misprint,
                "{path} agent {}: {} vs {}",
                i + 1,
                g.gamma,
                a.gains.gamma
            );
        }
    }
}
