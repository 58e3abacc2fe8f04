//! What makes an avoidance law nameable in a scenario file: the [`Law`] trait (its name, its
//! parameters as a serde spec, their defaults and validation), the [`LawContext`] it is built
//! against, and the [`laws!`](crate::laws) macro that registers the laws in one line each.
//!
//! A law is one file: a type implementing [`Controller`] (the law itself) and [`Law`] (its
//! `"law": NAME` in a scenario, its spec, and `build`, which derives the defaults from the
//! scenario and refuses what the law cannot run), plus one line in the `laws!` list of
//! `controller/mod.rs`. The macro derives from that list the scenario's [`ControllerSpec`]
//! (with its JSON reading and writing) and the runtime [`ControllerChoice`], dispatched
//! statically so the simulator's hot loop stays monomorphic.
//!
//! [`ControllerSpec`]: super::ControllerSpec
//! [`ControllerChoice`]: super::ControllerChoice

use super::Controller;
use crate::error::{num, num4, ScenarioError};
use crate::field::positive;
use crate::limits::MAX_STIFFNESS_PER_STEP;
use crate::model::agent::Agent;
use serde::de::DeserializeOwned;
use serde::Serialize;

/// The validated scenario a law is built against.
#[derive(Debug, Clone, Copy)]
pub struct LawContext<'a> {
    /// Dimension n.
    pub n: usize,
    /// Detection radius R.
    pub big_r: f64,
    /// Sensing error bound Delta.
    pub delta: f64,
    /// Safe distance r.
    pub r: f64,
    /// Sampling period `simulation.step`, in seconds.
    pub step: f64,
    /// True in mode "continuous" (an explicit integrator follows the law between samples).
    pub continuous: bool,
    /// The validated agents (dynamics, gains, eta, objective).
    pub agents: &'a [Agent],
}

impl LawContext<'_> {
    /// An optional parameter, > 0 when given (named `controller.<field>`).
    pub fn positive(&self, field: &str, x: Option<f64>) -> Result<Option<f64>, ScenarioError> {
        x.map(|x| positive(&format!("controller.{field}"), x))
            .transpose()
    }

    /// Refuse a law faster than the continuous loop's explicit integrator can follow at a
    /// bounded cost per sampling period: `rate` [1/s] x step at most [`MAX_STIFFNESS_PER_STEP`]
    /// in mode "continuous" (the sampled loop holds the input instead). `got` is the value of
    /// `controller.<field>` that sets the rate, `stated` whether the file gave it.
    pub fn stiffness(
        &self,
        field: &str,
        got: f64,
        stated: bool,
        rate: f64,
        what: &str,
    ) -> Result<(), ScenarioError> {
        let step = self.step;
        if self.continuous && rate * step > MAX_STIFFNESS_PER_STEP {
            return Err(ScenarioError::invalid(
                format!("controller.{field}"),
                format!(
                    "such that {what} x simulation.step <= {MAX_STIFFNESS_PER_STEP:e} in mode \"continuous\" (here {} /s x {} s = {}: a stiffness the explicit integrator cannot follow; use mode \"sampled\" or a gentler law{})",
                    num4(rate),
                    num(step),
                    num4(rate * step),
                    if stated {
                        ""
                    } else {
                        "; the value is the default derived from the scenario: state one"
                    }
                ),
                num(got),
            ));
        }
        Ok(())
    }
}

/// An avoidance law a scenario file can name: `"controller": {"law": NAME, ...its spec}`.
pub trait Law: Controller + Clone + PartialEq + Sized + 'static {
    /// The value of `"law"` in a scenario file.
    const NAME: &'static str;
    /// The law's parameters in a scenario file (every field optional, with a documented
    /// default derived from the scenario; unknown fields refused).
    type Spec: Serialize + DeserializeOwned + Clone + PartialEq + std::fmt::Debug + Default;
    /// The runtime law: defaults derived, parameters validated (errors name
    /// `controller.<field>`).
    fn build(spec: &Self::Spec, ctx: &LawContext<'_>) -> Result<Self, ScenarioError>;
}

/// Registers the laws a scenario can name besides the paper's, one `Variant => path::Type` per
/// law (`Type: Law`), and derives `ControllerSpec` (the scenario's `"controller"` object) and
/// `ControllerChoice` (the validated controller of a `System`) from the list. The expansion
/// names `serde` and `serde_json` (dependencies of the invoking crate) and calls [`Controller`]
/// methods, so the trait must be in scope where it is invoked. With the feature `schema` it
/// also gives `ControllerSpec` its JSON Schema, from each law's spec (`Law::Spec: JsonSchema`).
#[macro_export]
macro_rules! laws {
    ($($variant:ident => $law:ty),* $(,)?) => {
        /// Which avoidance law drives the agents (`"controller": {"law": "paper" | ..., ...}`),
        /// with the law's parameters. The paper's law (2)-(6) has none
        /// (`{"law": "paper", "k1": 1}` is refused); every parameter of the others is optional,
        /// with defaults derived from the scenario and documented per field. Theorem 5.1 (and
        /// so `cavoid certify`) is about `paper` only.
        #[derive(Debug, Clone, PartialEq)]
        pub enum ControllerSpec {
            /// The paper's law (2)-(6).
            Paper {},
            $(
                #[doc = concat!("`\"law\": \"", stringify!($variant), "\"` (see [`", stringify!($law), "`]).")]
                $variant(<$law as $crate::controller::Law>::Spec),
            )*
        }

        /// The names `"law"` takes, the paper's first.
        pub const LAW_NAMES: &[&str] = &["paper", $(<$law as $crate::controller::Law>::NAME),*];

        impl serde::Serialize for ControllerSpec {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                #[derive(serde::Serialize)]
                struct Tagged<'a, T: serde::Serialize> {
                    law: &'static str,
                    #[serde(flatten)]
                    spec: &'a T,
                }
                #[derive(serde::Serialize)]
                struct NoFields {}
                match self {
                    ControllerSpec::Paper {} => Tagged { law: "paper", spec: &NoFields {} }.serialize(s),
                    $(ControllerSpec::$variant(spec) => Tagged {
                        law: <$law as $crate::controller::Law>::NAME,
                        spec,
                    }
                    .serialize(s),)*
                }
            }
        }

        impl<'de> serde::Deserialize<'de> for ControllerSpec {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                use $crate::json::tagged;
                let (law, fields) = tagged::object(d, "law")?;
                if law == "paper" {
                    return tagged::variant::<tagged::NoFields, _>(fields).map(|_| ControllerSpec::Paper {});
                }
                $(if law == <$law as $crate::controller::Law>::NAME {
                    return tagged::variant(fields).map(ControllerSpec::$variant);
                })*
                Err(tagged::unknown("law", &law, LAW_NAMES))
            }
        }

        #[cfg(feature = "schema")]
        impl $crate::field::schema::schemars::JsonSchema for ControllerSpec {
            fn schema_name() -> std::borrow::Cow<'static, str> {
                "ControllerSpec".into()
            }

            /// One object per law: `"law"` names it, the other keys are its spec's.
            fn json_schema(
                generator: &mut $crate::field::schema::schemars::SchemaGenerator,
            ) -> $crate::field::schema::schemars::Schema {
                let mut laws = vec![serde_json::json!({
                    "description": "The paper's law (2)-(6); it has no parameters.",
                    "type": "object",
                    "properties": { "law": { "const": "paper" } },
                    "required": ["law"],
                    "additionalProperties": false
                })];
                $({
                    let mut spec = <<$law as $crate::controller::Law>::Spec as $crate::field::schema::schemars::JsonSchema>::json_schema(generator).to_value();
                    let name = <$law as $crate::controller::Law>::NAME;
                    if let serde_json::Value::Object(o) = &mut spec {
                        let properties = o
                            .entry("properties")
                            .or_insert_with(|| serde_json::json!({}));
                        if let serde_json::Value::Object(p) = properties {
                            p.insert("law".into(), serde_json::json!({ "const": name }));
                        }
                        let required = o.entry("required").or_insert_with(|| serde_json::json!([]));
                        if let serde_json::Value::Array(r) = required {
                            r.insert(0, serde_json::json!("law"));
                        }
                    }
                    laws.push(spec);
                })*
                let mut schema = $crate::field::schema::schemars::Schema::default();
                schema.insert(
                    "description".into(),
                    serde_json::json!("Which avoidance law drives the agents; absent: the paper's (2)-(6)."),
                );
                schema.insert("oneOf".into(), serde_json::Value::Array(laws));
                schema
            }
        }

        impl Default for ControllerSpec {
            fn default() -> Self {
                ControllerSpec::Paper {}
            }
        }

        impl ControllerSpec {
            /// The paper's law (2)-(6).
            pub fn is_paper(&self) -> bool {
                matches!(self, ControllerSpec::Paper {})
            }

            /// The value of `"law"`.
            pub fn law_name(&self) -> &'static str {
                match self {
                    ControllerSpec::Paper {} => "paper",
                    $(ControllerSpec::$variant(_) => <$law as $crate::controller::Law>::NAME,)*
                }
            }

            /// The runtime controller, validated (fields named `controller.<field>`).
            pub fn build(
                &self,
                ctx: &$crate::controller::LawContext<'_>,
            ) -> Result<ControllerChoice, $crate::error::ScenarioError> {
                match self {
                    ControllerSpec::Paper {} => Ok(ControllerChoice::Paper),
                    $(ControllerSpec::$variant(spec) => {
                        <$law as $crate::controller::Law>::build(spec, ctx).map(ControllerChoice::$variant)
                    })*
                }
            }
        }

        /// The controller of a `System`: the registered laws dispatched statically (the hot
        /// paths stay monomorphic), any other through the [`Controller`] trait object.
        #[derive(Debug, Clone)]
        pub enum ControllerChoice {
            /// The paper's law (2)-(6) with the system's [`ControlLaw`] (`System::law`).
            Paper,
            $($variant($law),)*
            /// A law brought by the caller (see `examples/my_controller.rs`).
            Custom(std::sync::Arc<dyn $crate::controller::Controller>),
        }

        impl PartialEq for ControllerChoice {
            fn eq(&self, other: &Self) -> bool {
                match (self, other) {
                    (ControllerChoice::Paper, ControllerChoice::Paper) => true,
                    $((ControllerChoice::$variant(a), ControllerChoice::$variant(b)) => a == b,)*
                    (ControllerChoice::Custom(a), ControllerChoice::Custom(b)) => std::sync::Arc::ptr_eq(a, b),
                    _ => false,
                }
            }
        }

        impl ControllerChoice {
            /// The controller's name ("paper", a registered law's, or the custom one's).
            pub fn name(&self) -> &str {
                match self {
                    ControllerChoice::Paper => "paper",
                    $(ControllerChoice::$variant(c) => c.name(),)*
                    ControllerChoice::Custom(c) => c.name(),
                }
            }

            /// The paper's law, the one Theorem 5.1 is about.
            pub fn is_paper(&self) -> bool {
                matches!(self, ControllerChoice::Paper)
            }

            /// Agent i's input; `law` is the system's [`ControlLaw`].
            #[inline(always)]
            pub fn input(
                &self,
                law: &$crate::controller::ControlLaw,
                me: &$crate::controller::AgentView<'_>,
                neighbours: &$crate::controller::Neighbours<'_>,
                u: &mut [f64],
            ) -> $crate::controller::Output {
                match self {
                    ControllerChoice::Paper => $crate::controller::Controller::input(law, me, neighbours, u),
                    $(ControllerChoice::$variant(c) => c.input(me, neighbours, u),)*
                    ControllerChoice::Custom(c) => c.input(me, neighbours, u),
                }
            }

            /// See [`Controller::alone_is_objective_control`].
            pub fn alone_is_objective_control(&self) -> bool {
                match self {
                    ControllerChoice::Paper => $crate::controller::ControlLaw::ALONE_IS_OBJECTIVE_CONTROL,
                    $(ControllerChoice::$variant(c) => c.alone_is_objective_control(),)*
                    ControllerChoice::Custom(c) => c.alone_is_objective_control(),
                }
            }

            /// See [`Controller::claims_lyapunov`].
            pub fn claims_lyapunov(&self) -> bool {
                match self {
                    ControllerChoice::Paper => $crate::controller::ControlLaw::CLAIMS_LYAPUNOV,
                    $(ControllerChoice::$variant(c) => c.claims_lyapunov(),)*
                    ControllerChoice::Custom(c) => c.claims_lyapunov(),
                }
            }

            /// See [`Controller::locks_neighbour_modes`]; `law` is the system's [`ControlLaw`].
            pub fn locks_neighbour_modes(
                &self,
                law: &$crate::controller::ControlLaw,
                agents: &[$crate::model::agent::Agent],
            ) -> bool {
                match self {
                    ControllerChoice::Paper => $crate::controller::Controller::locks_neighbour_modes(law, agents),
                    $(ControllerChoice::$variant(c) => c.locks_neighbour_modes(agents),)*
                    ControllerChoice::Custom(c) => c.locks_neighbour_modes(agents),
                }
            }
        }
    };
}
