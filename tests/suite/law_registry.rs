//! A new avoidance law through the registration path of `controller/mod.rs`: one type that is
//! a `Controller` and a `Law` (its name, serde spec, defaults and validation), and one line in a
//! `laws!` list. Here the list is the crate's own plus the new law, expanded in this module.

use cavoid::controller::{saturate, AgentView, Controller, Law, LawContext, Neighbours, Output};
use cavoid::error::ScenarioError;
use cavoid::scenario::Scenario;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The objective control (3) plus a spring k (R - |z|) z/|z| from every sensed neighbour.
#[derive(Debug, Clone, PartialEq)]
struct Spring {
    gain: f64,
    big_r: f64,
}

/// `"law": "spring"`: `gain` [1/s^2], default mu_min / R.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
struct SpringSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    gain: Option<f64>,
}

impl Controller for Spring {
    fn name(&self) -> &str {
        "spring"
    }
    fn input(&self, me: &AgentView<'_>, nb: &Neighbours<'_>, u: &mut [f64]) -> Output {
        let a = me.agent;
        a.objective.gradient(me.q, u);
        u.iter_mut().for_each(|x| *x *= -a.gains.mu_bar);
        for z in nb.sensed_iter() {
            let d = cavoid::vecops::norm(z).max(1e-9);
            let push = self.gain * (self.big_r - d).max(0.0) / d;
            u.iter_mut().zip(z).for_each(|(x, zc)| *x += push * zc);
        }
        saturate(u, a.gains.mu);
        Output::default()
    }
}

impl Law for Spring {
    const NAME: &'static str = "spring";
    type Spec = SpringSpec;
    fn build(spec: &SpringSpec, ctx: &LawContext<'_>) -> Result<Spring, ScenarioError> {
        let mu_min = ctx
            .agents
            .iter()
            .map(|a| a.gains.mu)
            .fold(f64::INFINITY, f64::min);
        let gain = ctx
            .positive("gain", spec.gain)?
            .unwrap_or(mu_min / ctx.big_r);
        Ok(Spring {
            gain,
            big_r: ctx.big_r,
        })
    }
}

mod registry {
    use super::Spring;
    use cavoid::controller::{cbf, orca, Controller};
    // The registration line: the crate's laws and the new one.
    cavoid::laws! {
        Orca => orca::Orca,
        Cbf => cbf::Cbf,
        Spring => Spring,
    }
}

fn example_a() -> Scenario {
    Scenario::from_json(include_str!("../../scenarios/paper_example_a.json")).unwrap()
}

#[test]
fn a_registered_law_is_read_named_validated_and_simulated() {
    use registry::{ControllerChoice, ControllerSpec, LAW_NAMES};
    assert_eq!(LAW_NAMES, ["paper", "orca", "cbf", "spring"]);
    // Read from a scenario's "controller" object and written back the same way.
    let spec: ControllerSpec = serde_json::from_str(r#"{"law": "spring", "gain": 2.5}"#).unwrap();
    assert_eq!(spec.law_name(), "spring");
    assert_eq!(
        serde_json::to_string(&spec).unwrap(),
        r#"{"law":"spring","gain":2.5}"#
    );
    // An unknown law lists the registered ones; a bad parameter is named.
    let e = serde_json::from_str::<ControllerSpec>(r#"{"law": "springs"}"#).unwrap_err();
    assert!(
        e.to_string()
            .contains("expected one of `paper`, `orca`, `cbf`, `spring`"),
        "{e}"
    );
    let e = serde_json::from_str::<ControllerSpec>(r#"{"law": "spring", "gian": 1}"#).unwrap_err();
    assert!(e.to_string().contains("unknown field `gian`"), "{e}");

    // Built against the validated scenario (defaults derived, parameters checked).
    let sys = example_a().validate().unwrap();
    let ctx = LawContext {
        n: sys.n(),
        big_r: sys.law().big_r,
        delta: sys.delta(),
        r: sys.regions().r,
        step: sys.step(),
        continuous: false,
        agents: sys.agents(),
    };
    let bad: ControllerSpec = serde_json::from_str(r#"{"law": "spring", "gain": -1}"#).unwrap();
    let e = bad.build(&ctx).unwrap_err().to_string();
    assert!(e.starts_with("controller.gain must be > 0"), "{e}");
    let default: ControllerSpec = serde_json::from_str(r#"{"law": "spring"}"#).unwrap();
    let ControllerChoice::Spring(law) = default.build(&ctx).unwrap() else {
        panic!("spring builds a Spring")
    };
    assert_eq!(law.gain, 100.0 / 20.0);

    // Simulated through the same loops as the built-in laws.
    let s = cavoid::sim::simulate(&sys.with_controller(Arc::new(law))).unwrap();
    assert!(s.min_distance.is_some_and(|d| d > 0.0));
}
