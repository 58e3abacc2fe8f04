//! `cavoid falsify`: determinism across thread counts, shards that partition one sweep, bad input,
//! and the planted defects found, confirmed, saved in the corpus format and replayed.

use cavoid::falsify::{
    falsify, merge, Method, Options, Property, SearchSpace, SpaceError, SpaceOptions,
};
use cavoid::fuzzing::{check, Case, CorpusEntry, Stress, Target};

fn planted(name: &str) -> Case {
    let p = format!(
        "{}/scenarios/planted/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn run_with_threads(
    space: &SearchSpace,
    opts: &Options,
    threads: usize,
) -> cavoid::falsify::Outcome {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| falsify(space, opts, &|_| {}))
        .unwrap()
}

/// Everything but the wall-clock fields.
fn strip(mut o: cavoid::falsify::Outcome) -> String {
    o.wall_seconds = 0.0;
    if let Some(f) = &mut o.found {
        f.seconds = 0.0;
    }
    serde_json::to_string(&o).unwrap()
}

#[test]
fn results_do_not_depend_on_the_number_of_threads() {
    let space = SearchSpace::new(planted("speed_above_eta"), &SpaceOptions::default()).unwrap();
    for method in [Method::Random, Method::Cmaes, Method::Local] {
        let opts = Options {
            method,
            property: Property::Separation,
            budget: 120,
            seed: 5,
            keep_going: true,
            ..Options::default()
        };
        let a = strip(run_with_threads(&space, &opts, 1));
        let b = strip(run_with_threads(&space, &opts, 3));
        assert_eq!(a, b, "{method:?}");
    }
}

#[test]
fn random_shards_partition_one_sweep() {
    // Two shards of budget 40 see exactly the candidates of one run of budget 80 (indices k mod 2):
    // the merged least robustness equals the single run's.
    // (min_separation 0: every candidate is feasible, so each shard simulates exactly its
    // indices.)
    let space = SearchSpace::new(
        planted("alpha_above_budget"),
        &SpaceOptions {
            min_separation: Some(0.0),
            ..SpaceOptions::default()
        },
    )
    .unwrap();
    let base = Options {
        method: Method::Random,
        property: Property::Separation,
        seed: 11,
        keep_going: true,
        ..Options::default()
    };
    // Batches are 64 wide, truncated at the budget.
    let one = falsify(
        &space,
        &Options {
            budget: 64,
            ..base.clone()
        },
        &|_| {},
    )
    .unwrap();
    let parts: Vec<_> = (0..2)
        .map(|i| {
            falsify(
                &space,
                &Options {
                    budget: 32,
                    shard: (i, 2),
                    ..base.clone()
                },
                &|_| {},
            )
            .unwrap()
        })
        .collect();
    let m = merge(&parts, false).unwrap().outcome;
    assert_eq!(m.simulations, one.simulations);
    assert_eq!(
        m.best.unwrap().score.robustness.to_bits(),
        one.best.unwrap().score.robustness.to_bits()
    );
}

#[test]
fn cmaes_falsifies_planted_defects_and_the_case_replays() {
    let dir = tempfile::tempdir().unwrap();
    for (name, property) in [
        ("sampled_data", Property::Separation),
        ("theta_wrong_sign", Property::Lyapunov),
    ] {
        let case = planted(name);
        let stress = case.stress;
        let space = SearchSpace::new(case, &SpaceOptions::default()).unwrap();
        let o = falsify(
            &space,
            &Options {
                property,
                budget: 2000,
                seed: 1,
                ..Options::default()
            },
            &|_| {},
        )
        .unwrap();
        let f = o.found.expect("CMA-ES falsifies the planted defect");
        // The generation that found it was evaluated to its end.
        assert!(f.simulations <= o.simulations);
        assert!(f.case.stress == stress && f.case.target == Target::Falsify);
        // Saved in the corpus format; the JSON case re-simulates to the same violation.
        let path = cavoid::falsify::save(dir.path(), &f).unwrap();
        let entry: CorpusEntry =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let (_, v) = check(&entry.case).unwrap();
        assert_eq!(v.first(), entry.violation.as_ref());
        assert_eq!(
            v[0].value.to_bits(),
            entry.violation.as_ref().unwrap().value.to_bits()
        );
        let raw = std::fs::read(dir.path().join(&entry.input)).unwrap();
        assert_eq!(raw.len(), 8 * space.dim());
    }
}

#[test]
fn theorem_mode_design_is_not_falsified_in_a_short_search() {
    // A design `cavoid design` certifies (Theorem 5.1 holds): a search inside the theorem's
    // hypotheses must not find a confirmed violation (it would be a counterexample to the theorem
    // or a bug). The least separation margin is reported, and must stay >= 0.
    let p = format!(
        "{}/scenarios/designed_example_a_tight.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut sc =
        cavoid::scenario::Scenario::from_json(&std::fs::read_to_string(p).unwrap()).unwrap();
    sc.simulation.horizon = 40.0;
    let case = Case {
        custom: Default::default(),
        target: Target::Falsify,
        stress: Stress::None,
        scenario: sc,
    };
    let space = SearchSpace::new(case, &SpaceOptions::default()).unwrap();
    let o = falsify(
        &space,
        &Options {
            budget: 40,
            keep_going: true,
            ..Options::default()
        },
        &|_| {},
    )
    .unwrap();
    assert!(o.found.is_none());
    let b = o.best.unwrap();
    assert!(b.score.robustness > 0.0);
    if let Some(sep) = b.score.separation {
        assert!(sep > 0.0);
    }
}

#[test]
fn bad_options_are_rejected_with_the_field_named() {
    let case = planted("speed_above_eta");
    let e = SearchSpace::new(
        case.clone(),
        &SpaceOptions {
            position_box: Some(-1.0),
            ..SpaceOptions::default()
        },
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            SpaceError::Invalid {
                field: "position_box",
                ..
            }
        ),
        "{e}"
    );
    let e = SearchSpace::new(
        case.clone(),
        &SpaceOptions {
            speed: Some(f64::NAN),
            ..SpaceOptions::default()
        },
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("speed must be a finite number"),
        "{e}"
    );
    let e = SearchSpace::new(
        case.clone(),
        &SpaceOptions {
            knots: 0,
            ..SpaceOptions::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("knots"), "{e}");
    // A crowd with sensing-error knots is too large for CMA-ES's d x d covariance: a clear error.
    let mut crowd = planted("speed_above_eta");
    let a0 = crowd.scenario.agents[0].clone();
    crowd.scenario.agents = (0..30)
        .map(|k| {
            let mut a = a0.clone();
            a.initial_position = vec![100.0 * k as f64, 0.0, 0.0];
            a
        })
        .collect();
    let big = SearchSpace::new(
        crowd,
        &SpaceOptions {
            noise: cavoid::falsify::NoiseChoice::Knots,
            ..SpaceOptions::default()
        },
    )
    .unwrap();
    assert!(big.dim() > cavoid::falsify::MAX_CMAES_DIM);
    let e = falsify(&big, &Options::default(), &|_| {}).unwrap_err();
    assert!(
        e.to_string().starts_with("method must be cmaes only"),
        "{e}"
    );
    let space = SearchSpace::new(case, &SpaceOptions::default()).unwrap();
    for (opts, field) in [
        (
            Options {
                budget: 0,
                ..Options::default()
            },
            "budget",
        ),
        (
            Options {
                shard: (2, 2),
                ..Options::default()
            },
            "shard",
        ),
        (
            Options {
                time_limit: Some(-1.0),
                ..Options::default()
            },
            "time_limit",
        ),
    ] {
        let e = falsify(&space, &opts, &|_| {}).unwrap_err();
        assert!(e.to_string().starts_with(field), "{e}");
    }
}

#[test]
fn space_maps_the_cube_inside_the_hypotheses() {
    // Theorem-mode box: every feasible candidate has |q_dot_i(0)| <= eta_i and pairs >= R apart.
    let p = format!(
        "{}/scenarios/paper_example_a.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let sc = cavoid::scenario::Scenario::from_json(&std::fs::read_to_string(p).unwrap()).unwrap();
    let big_r = sc.detection_radius;
    let case = Case {
        custom: Default::default(),
        target: Target::Falsify,
        stress: Stress::None,
        scenario: sc,
    };
    let space = SearchSpace::new(case, &SpaceOptions::default()).unwrap();
    assert!(space.min_separation <= big_r);
    let mut rng = cavoid::sensing::PairRng::new(3, 0, 0, 0);
    use rand::Rng;
    for _ in 0..200 {
        let x: Vec<f64> = (0..space.dim())
            .map(|_| rng.random_range(-1.5..2.5))
            .collect();
        if let Ok(c) = space.case(&x) {
            let sys = c.scenario.validate().unwrap();
            for a in sys.agents() {
                assert!(cavoid::vecops::norm(&a.qd0) <= a.eta);
            }
            for i in 0..sys.n_agents() {
                for j in i + 1..sys.n_agents() {
                    assert!(
                        cavoid::vecops::dist(&sys.agents()[i].q0, &sys.agents()[j].q0)
                            >= space.min_separation
                    );
                }
            }
        }
    }
}

#[test]
fn the_requirement_searched_is_the_one_that_stops_the_search() {
    use cavoid::fuzzing::ViolationKind;
    // theta with the wrong sign: V rises in nearly every run with interaction. A separation
    // search does not stop there (it reports the V increases), an any-violation search does.
    let space = SearchSpace::new(planted("theta_wrong_sign"), &SpaceOptions::default()).unwrap();
    let opts = Options {
        method: Method::Random,
        property: Property::Separation,
        budget: 24,
        seed: 3,
        ..Options::default()
    };
    let o = falsify(&space, &opts, &|_| {}).unwrap();
    if let Some(f) = &o.found {
        assert!(
            matches!(
                f.violation.kind,
                ViolationKind::Separation | ViolationKind::Collision
            ),
            "{:?}",
            f.violation
        );
    }
    let lyap = o
        .others
        .iter()
        .find(|x| x.first.kind == ViolationKind::LyapunovIncrease)
        .expect("the V increases are reported");
    assert!(lyap.candidates >= 1);
    let any = falsify(
        &space,
        &Options {
            stop_on_any: true,
            ..opts
        },
        &|_| {},
    )
    .unwrap();
    let f = any.found.expect("some violation stops an any search");
    assert!(
        f.simulations <= lyap.simulation.max(1) + 64,
        "{} vs {}",
        f.simulations,
        lyap.simulation
    );
}
