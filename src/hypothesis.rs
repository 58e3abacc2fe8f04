//! The hypotheses of Theorem 5.1 and Corollary 5.1, one type: each names the entries of
//! `cavoid certify`'s ledger that state it, the fuzzer's stress mode that breaks it on purpose
//! and the parameter `cavoid bracket` pushes it along ([`Hypothesis::spec`]).
//!
//! The ledger is written by `cavoid-proofs`, which cannot depend on this crate, so its ids are
//! strings there; `tests/suite/certify_classes.rs` checks that every id `certify` produces for the
//! committed scenarios belongs to a hypothesis here and that every id here is produced, so a
//! renamed id fails a test, and that each committed planted case leaves an entry of the
//! hypothesis its stress mode breaks unproved. A new hypothesis is a variant and its arm in [`Hypothesis::spec`];
//! a new way of breaking one on purpose is a [`Stress`] variant named in that arm.
//!
//! Names are a file format: the JSON of `cavoid bracket` and its `--hypothesis` values use
//! [`Hypothesis::name`], corpus entries and `planted:<stress>` targets the [`Stress`] names.

use serde::{Deserialize, Serialize};

/// One hypothesis of Theorem 5.1 / Corollary 5.1 (or of the model and law they are about), as
/// the ledger of `cavoid certify` states it. The first nine have a parameter `cavoid bracket`
/// pushes; the others are certified only.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Hypothesis {
    /// |d_ij(t)| <= Delta: sensing errors no larger than Delta.
    Noise,
    /// |d_ij(t)| <= Delta for the current positions: no measurement delay (a delayed
    /// measurement's error is bounded only by the speeds reached).
    Delay,
    /// The control (2)-(6) acts in continuous time.
    Period,
    /// (iii) (Corollary 5.1: (15)): sum alpha_i below the energy budget
    /// (R_Delta + h)/2 - r - sum lambda_bar_i eta_i^2 / (2 mu_bar_i).
    Alpha,
    /// |q_dot_i(0)| <= eta_i.
    Speed,
    /// |q_i(0) - q_j(0)| >= R for all i != j.
    Separation,
    /// (i): r* <= (3 + 2 sqrt(n - 1)) / (4 L_bar) + Delta <= r < R_Delta, or its tight form
    /// (Corollary 5.1: r >= r*).
    Radius,
    /// eps in [0, 1), and eps > 0 when Delta > 0: L_bar in (0, eps / ((N - 1) Delta)] is empty
    /// at eps = 0 (Corollary 5.1: eps = 0).
    Epsilon,
    /// Theta dominance: gamma_i / mu_bar_i >= (N - 1) Delta L, the step V_dot <= 0 of the
    /// proof of Theorem 5.1.
    Gamma,
    /// The controller is (2)-(6) as printed.
    ControlLaw,
    /// Properties 2.1 and 2.2 of each agent's model, and the dissipation of (16) is >= 0.
    Model,
    /// Properties 4.1 and 4.2 of the objective (17): 0 <= V^o_i <= alpha_i and
    /// sup |grad V^o_i| <= beta_i.
    Objective,
    /// Law (4)'s gains: 0 < mu_bar_i <= mu_i / (N - 1 + eps + beta_i), 0 <= gamma_i <= eps mu_bar_i.
    Gains,
    /// (2): |u_i| <= mu_i, with |dV^a/dq_i| <= 1 from (6).
    InputBound,
    /// Lemma 4.1: the Lipschitz constant (7)-(10) of the avoidance gradient on its domain Y (or
    /// the certified tight constant).
    #[serde(rename = "lemma_4_1")]
    Lemma41,
    /// L <= L_bar: the Lipschitz constant the proof uses (printed or tight) within L_bar.
    Lipschitz,
    /// Where h lies: r + Delta < h (Section II and (5)) and (ii) (Corollary 5.1: h < R).
    HRange,
    /// R_Delta + Delta <= R: theta_ij is on wherever the pair's avoidance term is nonzero.
    ThetaCoversAvoidance,
}

/// Which way a bracket parameter gets harsher.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    Up,
    Down,
}

/// The parameter `cavoid bracket` pushes a hypothesis along (see [`crate::bracket`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Parameter {
    /// What the value is.
    pub what: &'static str,
    /// Which way the value gets harsher.
    pub harsh: Direction,
    /// Whole values only (a delay in samples).
    pub integer: bool,
    /// The far end in the harsh direction (0) is itself a valid value and is probed.
    pub limit_reachable: bool,
}

/// Everything the one type says about a hypothesis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Spec {
    /// The name: the JSON value and the `--hypothesis` of `cavoid bracket`.
    pub name: &'static str,
    /// The ids of the entries of `cavoid certify`'s ledger that state it (those of Theorem 5.1's
    /// two routes and of Corollary 5.1 alike).
    pub ledger: &'static [&'static str],
    /// The stress mode whose fuzz cases break it on purpose, and the label of a counterexample
    /// `cavoid bracket` finds beyond its certified side.
    pub stress: Option<Stress>,
    /// The parameter `cavoid bracket` pushes it along.
    pub parameter: Option<Parameter>,
}

/// A continuous parameter whose far end is not probed.
const fn param(what: &'static str, harsh: Direction) -> Parameter {
    Parameter {
        what,
        harsh,
        integer: false,
        limit_reachable: false,
    }
}

impl Hypothesis {
    /// Every hypothesis, those with a bracket parameter first.
    pub const ALL: [Hypothesis; 18] = [
        Hypothesis::Noise,
        Hypothesis::Delay,
        Hypothesis::Period,
        Hypothesis::Alpha,
        Hypothesis::Speed,
        Hypothesis::Separation,
        Hypothesis::Radius,
        Hypothesis::Epsilon,
        Hypothesis::Gamma,
        Hypothesis::ControlLaw,
        Hypothesis::Model,
        Hypothesis::Objective,
        Hypothesis::Gains,
        Hypothesis::InputBound,
        Hypothesis::Lemma41,
        Hypothesis::Lipschitz,
        Hypothesis::HRange,
        Hypothesis::ThetaCoversAvoidance,
    ];

    /// The ledger ids, the stress mode and the bracket parameter of each hypothesis.
    pub const fn spec(self) -> Spec {
        use Direction::{Down, Up};
        let (name, ledger, stress, parameter): (_, &'static [&'static str], _, _) = match self {
            Hypothesis::Noise => (
                "noise",
                &["sensing_bound"],
                Some(Stress::NoiseAboveDelta),
                Some(param("k = |d_ij| / Delta", Up)),
            ),
            Hypothesis::Delay => (
                "delay",
                &["sensing_bound"],
                Some(Stress::MeasurementDelay),
                Some(Parameter {
                    integer: true,
                    ..param("delay [samples]", Up)
                }),
            ),
            Hypothesis::Period => (
                "period",
                &["continuous_loop"],
                Some(Stress::SampledData),
                Some(param("T [s] (zero-order hold)", Up)),
            ),
            Hypothesis::Alpha => (
                "alpha",
                &["theorem_5_1_iii", "corollary_5_1"],
                Some(Stress::AlphaAboveBudget),
                Some(param("c = alpha_i / alpha_i(file)", Up)),
            ),
            Hypothesis::Speed => (
                "speed",
                &["initial_speed"],
                Some(Stress::SpeedAboveEta),
                Some(param(
                    "k = eta_i / eta_i(file), q_dot_i(0) scaled with it",
                    Up,
                )),
            ),
            Hypothesis::Separation => (
                "separation",
                &["initial_separation"],
                Some(Stress::SeparationBelowR),
                Some(param("s = min |q_i(0) - q_j(0)| / R", Down)),
            ),
            Hypothesis::Radius => (
                "radius",
                &["theorem_5_1_i", "theorem_5_1_i_tight", "corollary_5_1_r"],
                Some(Stress::RBelowConditionI),
                Some(param("r [m]", Down)),
            ),
            Hypothesis::Epsilon => (
                "epsilon",
                &["epsilon_range", "l_bar_range", "corollary_5_1_epsilon"],
                Some(Stress::EpsZeroWithNoise),
                Some(Parameter {
                    limit_reachable: true,
                    ..param("epsilon", Down)
                }),
            ),
            // No stress mode lowers gamma alone; eps = 0 takes gamma = eps mu_bar to 0 with it.
            Hypothesis::Gamma => (
                "gamma",
                &["theta_dominance", "theta_dominance_tight"],
                Some(Stress::EpsZeroWithNoise),
                Some(Parameter {
                    limit_reachable: true,
                    ..param("c = gamma_i / gamma_i(file)", Down)
                }),
            ),
            Hypothesis::ControlLaw => (
                "control_law",
                &["control_law"],
                Some(Stress::ThetaWrongSign),
                None,
            ),
            Hypothesis::Model => (
                "model",
                &["property_2_1", "property_2_2", "dissipation"],
                None,
                None,
            ),
            Hypothesis::Objective => (
                "objective",
                &["property_4_1", "objective_gradient_bound"],
                None,
                None,
            ),
            Hypothesis::Gains => ("gains", &["mu_bar_law_4", "gamma_law_4"], None, None),
            Hypothesis::InputBound => {
                ("input_bound", &["input_bound", "gradient_norm"], None, None)
            }
            Hypothesis::Lemma41 => (
                "lemma_4_1",
                &["lemma_4_1", "lemma_4_1_tight", "lemma_4_1_domain"],
                None,
                None,
            ),
            Hypothesis::Lipschitz => (
                "lipschitz",
                &["lipschitz_bound", "lipschitz_bound_tight"],
                None,
                None,
            ),
            Hypothesis::HRange => (
                "h_range",
                &[
                    "h_above_r_plus_delta",
                    "theorem_5_1_ii",
                    "theorem_5_1_ii_tight",
                    "corollary_5_1_h",
                ],
                None,
                None,
            ),
            Hypothesis::ThetaCoversAvoidance => (
                "theta_covers_avoidance",
                &["theta_covers_avoidance"],
                None,
                None,
            ),
        };
        Spec {
            name,
            ledger,
            stress,
            parameter,
        }
    }

    /// The name: the JSON value and the `--hypothesis` of `cavoid bracket`.
    pub const fn name(self) -> &'static str {
        self.spec().name
    }

    /// The ids of the ledger entries that state it.
    pub const fn ledger_ids(self) -> &'static [&'static str] {
        self.spec().ledger
    }

    /// The stress mode that breaks it on purpose (the label of counterexamples beyond it).
    pub const fn stress(self) -> Option<Stress> {
        self.spec().stress
    }

    /// The parameter `cavoid bracket` pushes it along (None: certified only).
    pub const fn parameter(self) -> Option<Parameter> {
        self.spec().parameter
    }

    /// The hypotheses `cavoid bracket` can push, in [`Hypothesis::ALL`]'s order.
    pub fn bracketed() -> impl Iterator<Item = Hypothesis> {
        Hypothesis::ALL
            .into_iter()
            .filter(|h| h.parameter().is_some())
    }

    /// The hypothesis of a name, with a parameter or not.
    pub fn from_name(s: &str) -> Option<Hypothesis> {
        Hypothesis::ALL.into_iter().find(|h| h.name() == s)
    }

    /// The hypotheses a ledger entry states (two for `sensing_bound`: larger errors and stale
    /// ones both break |d_ij| <= Delta).
    pub fn of_ledger_id(id: &str) -> impl Iterator<Item = Hypothesis> + '_ {
        Hypothesis::ALL
            .into_iter()
            .filter(move |h| h.ledger_ids().contains(&id))
    }
}

/// The `--hypothesis` of `cavoid bracket`: the name of a hypothesis with a parameter.
impl std::str::FromStr for Hypothesis {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Hypothesis::from_name(s)
            .filter(|h| h.parameter().is_some())
            .ok_or_else(|| {
                let names: Vec<&str> = Hypothesis::bracketed().map(|h| h.name()).collect();
                format!("--hypothesis must be one of {}, got {s}", names.join(", "))
            })
    }
}

/// The assumption a case breaks on purpose (None: theorem mode). The variants' order is the fuzz
/// decoder's (an `arbitrary` index into it) and their names are those of corpus entries: both
/// are a file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "fuzzing", derive(arbitrary::Arbitrary))]
#[serde(rename_all = "snake_case")]
pub enum Stress {
    None,
    /// |d_ij| up to several Delta.
    NoiseAboveDelta,
    /// Sampled-data loop (controller held over the period) instead of the continuous one.
    SampledData,
    /// Measurement delay of a few samples (error not bounded by Delta).
    MeasurementDelay,
    /// eps = 0 although Delta > 0 (no theta damping).
    EpsZeroWithNoise,
    /// r (and h) well below what condition (i) requires (Delta raised; this can also break
    /// r + Delta < h, the ledger's `h_above_r_plus_delta`).
    RBelowConditionI,
    /// sum alpha above the (iii) budget.
    AlphaAboveBudget,
    /// Initial separation below R.
    SeparationBelowR,
    /// Initial speeds above eta.
    SpeedAboveEta,
    /// Planted defect: theta with the wrong sign (a deliberately wrong controller).
    ThetaWrongSign,
}

impl Stress {
    /// Every mode that breaks an assumption (all but `None`), in declaration order.
    pub const BROKEN: [Stress; 9] = [
        Stress::NoiseAboveDelta,
        Stress::SampledData,
        Stress::MeasurementDelay,
        Stress::EpsZeroWithNoise,
        Stress::RBelowConditionI,
        Stress::AlphaAboveBudget,
        Stress::SeparationBelowR,
        Stress::SpeedAboveEta,
        Stress::ThetaWrongSign,
    ];

    /// The hypothesis the mode breaks: the first in [`Hypothesis::ALL`] that names it (None:
    /// theorem mode).
    pub fn hypothesis(self) -> Option<Hypothesis> {
        Hypothesis::ALL
            .into_iter()
            .find(|h| h.stress() == Some(self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_the_serialized_names_and_unique() {
        for h in Hypothesis::ALL {
            assert_eq!(serde_json::to_value(h).unwrap(), h.name());
            assert_eq!(Hypothesis::from_name(h.name()), Some(h));
            assert_eq!(
                serde_json::from_value::<Hypothesis>(h.name().into()).unwrap(),
                h
            );
        }
    }

    #[test]
    fn the_bracket_parameters_are_the_nine_of_cavoid_bracket_in_order() {
        let names: Vec<&str> = Hypothesis::bracketed().map(|h| h.name()).collect();
        assert_eq!(
            names,
            [
                "noise",
                "delay",
                "period",
                "alpha",
                "speed",
                "separation",
                "radius",
                "epsilon",
                "gamma"
            ]
        );
        assert_eq!("noise".parse::<Hypothesis>(), Ok(Hypothesis::Noise));
        assert!("control_law".parse::<Hypothesis>().is_err());
    }

    /// Every stress mode breaks a hypothesis that names it, and every mode a hypothesis names is
    /// one of the broken ones.
    #[test]
    fn each_stress_mode_breaks_the_hypothesis_that_names_it() {
        assert_eq!(Stress::None.hypothesis(), None);
        for s in Stress::BROKEN {
            let h = s
                .hypothesis()
                .unwrap_or_else(|| panic!("{s:?} breaks no hypothesis"));
            assert_eq!(h.stress(), Some(s));
        }
        for h in Hypothesis::ALL {
            if let Some(s) = h.stress() {
                assert!(Stress::BROKEN.contains(&s), "{h:?}");
            }
        }
    }

    /// Every hypothesis is stated by the ledger, and an id belongs to one hypothesis unless it
    /// is `sensing_bound` (larger and stale errors alike).
    #[test]
    fn ledger_ids_belong_to_one_hypothesis() {
        for h in Hypothesis::ALL {
            assert!(!h.ledger_ids().is_empty(), "{h:?}");
            for id in h.ledger_ids() {
                let n = Hypothesis::of_ledger_id(id).count();
                assert_eq!(n, if *id == "sensing_bound" { 2 } else { 1 }, "{id}");
            }
        }
    }
}
