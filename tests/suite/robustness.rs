//! Bad or extreme input never panics: every mutated scenario is either rejected by validation
//! with a named field, or simulates to a summary or a typed simulation error.

use cavoid::scenario::{Mode, Scenario};
use cavoid::sim::simulate;
use proptest::prelude::*;
use serde_json::{json, Value};

fn base() -> Value {
    serde_json::from_str(&std::fs::read_to_string("scenarios/paper_example_a.json").unwrap())
        .unwrap()
}

fn extreme() -> impl Strategy<Value = Value> {
    prop_oneof![
        Just(json!(0.0)),
        Just(json!(-1.0)),
        Just(json!(1e-300)),
        Just(json!(1e300)),
        Just(json!(f64::MAX)),
        Just(json!(3)),
        Just(json!("x")),
        Just(json!(null)),
        Just(json!([])),
        Just(json!([1.0])),
        Just(json!([0.0, 0.0, 0.0])),
        (-50.0f64..50.0).prop_map(|x| json!(x)),
    ]
}

const PATHS: &[&str] = &[
    "/dimension",
    "/detection_radius",
    "/sensing_error_bound",
    "/safe_distance",
    "/avoidance_radius",
    "/h",
    "/epsilon",
    "/agents/0/mu",
    "/agents/1/eta",
    "/agents/2/dynamics/mass",
    "/agents/3/dynamics/damping",
    "/agents/0/objective/alpha",
    "/agents/0/objective/sigma",
    "/agents/1/objective/delta",
    "/agents/1/objective/target",
    "/agents/2/initial_position",
    "/agents/3/initial_velocity",
    "/agents/0/beta",
    "/agents/0/mu_bar",
    "/agents/0/gamma",
    "/simulation/step",
    "/simulation/tolerance",
    "/sensing/radius",
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn mutated_scenarios_are_rejected_or_simulated_never_panicking(
        edits in prop::collection::vec((0..PATHS.len(), extreme()), 1..4),
        continuous in any::<bool>(),
        sensing in 0usize..6,
    ) {
        let mut v = base();
        v["sensing"] = match sensing {
            0 => json!({"model": "uniform_ball"}),
            1 => json!({"model": "delay", "samples": 3}),
            2 => json!({"model": "quantization", "step": 0.1}),
            3 => json!({"model": "adversary", "kind": "lyapunov_ascent"}),
            4 => json!({"model": "sequence", "period": 0.5, "pairs": [{"i": 0, "j": 1, "values": [[0.1, 0.0], [0.0, -0.1]]}]}),
            _ => json!({"model": "adversary", "kind": "farther"}),
        };
        for (p, val) in edits {
            if let Some(slot) = v.pointer_mut(PATHS[p]) {
                *slot = val;
            }
        }
        v["simulation"]["horizon"] = json!(0.5);
        let text = serde_json::to_string(&v).unwrap();
        match Scenario::from_json(&text) {
            Err(e) => prop_assert!(!e.to_string().is_empty()),
            Ok(mut s) => {
                s.simulation.mode = if continuous { Mode::Continuous } else { Mode::Sampled };
                s.simulation.horizon = s.simulation.horizon.min(0.5);
                match s.validate() {
                    Err(e) => prop_assert!(e.to_string().contains(" must be "), "{e}"),
                    Ok(sys) => {
                        if sys.steps() <= 5_000 {
                            let _ = simulate(&sys);
                        }
                    }
                }
            }
        }
    }
}

proptest! {
    /// Scenario files round-trip every f64 exactly (serde_json's default float parser does not;
    /// we enable `float_roundtrip`). A counterexample's JSON rendering must decode to the same
    /// numbers the fuzzer ran, or its replay would not be bit-identical.
    #[test]
    fn scenario_numbers_round_trip_exactly_through_json(bits in any::<u64>()) {
        let x = f64::from_bits(bits);
        prop_assume!(x.is_finite());
        let mut s = Scenario::from_json(&std::fs::read_to_string("scenarios/paper_example_a.json").unwrap()).unwrap();
        s.sensing_error_bound = x;
        let back = Scenario::from_json(&s.to_json_pretty()).unwrap();
        prop_assert_eq!(back.sensing_error_bound.to_bits(), x.to_bits());
    }
}
