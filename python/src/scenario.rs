//! `Scenario`: a scenario, planted case or corpus entry, read and validated as the command-line
//! tool reads a FILE argument, with the same messages (field paths such as
//! `agents[0].mu` and the constraint).

use crate::bad_input;
use cavoid::fuzzing::{Case, Stress, Violation};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::Value;

/// A validated scenario (or planted case, or corpus entry) ready to simulate, certify, falsify,
/// bracket or validate. Build it with `from_dict`, `from_json`, `from_file`, `example_a` or
/// `example_b`; bad input raises `ScenarioError` naming the field.
#[pyclass(module = "cavoid._native", name = "Scenario", frozen)]
#[derive(Clone)]
pub struct Scenario {
    pub(crate) case: Case,
    /// Where it came from, as the command-line tool names it (a path, `example-a (embedded)`).
    pub(crate) source: String,
    /// A corpus entry's recorded violation (what `validate` proves).
    pub(crate) claim: Option<Violation>,
}

impl Scenario {
    /// An embedded example, named as the CLI names it (`example-a (embedded)`).
    fn embedded(text: &str, name: &str) -> PyResult<Scenario> {
        Scenario::parse(text, "", format!("{name} (embedded)"), true)
    }

    /// Parse `text` as a FILE argument of the command-line tool (scenario, planted case or
    /// corpus entry) and, with `validate`, validate it; a parse error is prefixed with
    /// `prefix`, a validation error is not (exactly as `cavoid simulate FILE` / `cavoid
    /// certify FILE` report them).
    fn parse(text: &str, prefix: &str, source: String, validate: bool) -> PyResult<Scenario> {
        let (case, entry) = Case::from_json_entry(text).map_err(|e| {
            // A dict has no lines: the position in its one-line JSON would only confuse.
            let e = match (source.as_str(), e.rfind(" at line ")) {
                ("<dict>", Some(at)) => e[..at].to_string(),
                _ => e,
            };
            bad_input(format!("{prefix}{e}"))
        })?;
        if validate {
            case.system_or_why().map_err(bad_input)?;
        }
        Ok(Scenario {
            case,
            source,
            claim: entry.and_then(|e| e.violation),
        })
    }
}

#[pymethods]
impl Scenario {
    /// A scenario from JSON text (the scenario file format, a planted case or a corpus entry).
    /// `validate=False` defers the validation to each call, after its overrides (as the CLI
    /// validates after `--horizon` and the like).
    #[staticmethod]
    #[pyo3(signature = (text, *, validate=true))]
    fn from_json(text: &str, validate: bool) -> PyResult<Scenario> {
        Scenario::parse(text, "", "<json>".into(), validate)
    }

    /// A scenario from a dict (as `json.load` gives it). Non-finite numbers, keys that are not
    /// strings and integers beyond 64 bits are refused with their path.
    #[staticmethod]
    #[pyo3(signature = (d, *, validate=true))]
    fn from_dict(d: &Bound<'_, PyAny>, validate: bool) -> PyResult<Scenario> {
        let v = to_json(d, &mut String::new())?;
        if !v.is_object() {
            return Err(bad_input(format!(
                "a scenario must be a dict (a JSON object), got {}",
                d.get_type().name()?
            )));
        }
        Scenario::parse(&v.to_string(), "", "<dict>".into(), validate)
    }

    /// A scenario file, planted case or corpus entry; errors start with the path, as in the
    /// command-line tool.
    #[staticmethod]
    #[pyo3(signature = (path, *, validate=true))]
    fn from_file(path: std::path::PathBuf, validate: bool) -> PyResult<Scenario> {
        let p = path.display().to_string();
        let text = std::fs::read_to_string(&path)
            .map_err(|e| bad_input(format!("cannot read scenario {p}: {e}")))?;
        Scenario::parse(&text, &format!("{p}: "), p.clone(), validate)
    }

    /// The paper's Example A (Section VI.A), as `cavoid ... example-a`.
    #[staticmethod]
    fn example_a() -> PyResult<Scenario> {
        Scenario::embedded(cavoid::scenario::EXAMPLE_A, "example-a")
    }

    /// The paper's Example B (Section VI.B), as `cavoid ... example-b`.
    #[staticmethod]
    fn example_b() -> PyResult<Scenario> {
        Scenario::embedded(cavoid::scenario::EXAMPLE_B, "example-b")
    }

    /// The scenario as JSON text (the scenario file format; a planted case's scenario part).
    fn to_json(&self) -> String {
        serde_json::to_string_pretty(&self.case.scenario).expect("serializable")
    }

    /// The scenario as a dict (`json.loads` of `to_json`): edit it and build a new one with
    /// `Scenario.from_dict`. For a planted case or a corpus entry this is its scenario part
    /// only (without the defect: see `case_json`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (self.to_json(),))
    }

    /// The whole case as JSON text (`target`, `stress`, `scenario`), as a planted case file.
    fn case_json(&self) -> String {
        serde_json::to_string_pretty(&self.case).expect("serializable")
    }

    /// A corpus entry's recorded violation as JSON text, or None.
    fn claim_json(&self) -> Option<String> {
        self.claim
            .as_ref()
            .map(|v| serde_json::to_string(v).expect("serializable"))
    }

    /// Where it came from: a path, `example-a (embedded)`, `<dict>` or `<json>`.
    #[getter]
    fn source(&self) -> &str {
        &self.source
    }

    /// The scenario's `name`.
    #[getter]
    fn name(&self) -> String {
        self.case.scenario.name.clone()
    }

    /// The planted defect (`"none"` for a plain scenario).
    #[getter]
    fn stress(&self) -> String {
        match serde_json::to_value(self.case.stress) {
            Ok(Value::String(s)) => s,
            _ => format!("{:?}", self.case.stress),
        }
    }

    /// Whether this is a plain scenario (no planted defect).
    #[getter]
    fn is_plain(&self) -> bool {
        self.case.stress == Stress::None
    }

    /// N, the number of agents.
    #[getter]
    fn n_agents(&self) -> usize {
        self.case.scenario.agents.len()
    }

    /// n, the dimension of the configuration space.
    #[getter]
    fn dimension(&self) -> usize {
        self.case.scenario.dimension
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, {} agents, n = {}, source {:?}{})",
            self.case.scenario.name,
            self.n_agents(),
            self.dimension(),
            self.source,
            if self.is_plain() {
                String::new()
            } else {
                format!(", stress {}", self.stress())
            }
        )
    }
}

/// A Python object (dict, list, str, int, float, bool, None; numpy scalars and arrays through
/// `tolist`) as JSON, refusing what JSON cannot hold exactly; `path` names the place
/// (`agents[0].mu`) in messages.
fn to_json(o: &Bound<'_, PyAny>, path: &mut String) -> PyResult<Value> {
    to_json_at(o, path, 0)
}

/// Nesting deeper than this is refused (as serde_json refuses deeper JSON text), so that a
/// cyclic or pathological value ends in an error, not in a stack overflow.
const MAX_DEPTH: usize = 128;

fn to_json_at(o: &Bound<'_, PyAny>, path: &mut String, depth: usize) -> PyResult<Value> {
    let at = |path: &str| {
        if path.is_empty() {
            "the scenario".to_string()
        } else {
            path.to_string()
        }
    };
    if depth > MAX_DEPTH {
        return Err(bad_input(format!(
            "{} is nested more than {MAX_DEPTH} levels deep (a cyclic value?)",
            at(path)
        )));
    }
    if o.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = o.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if o.is_instance_of::<PyInt>() {
        if let Ok(i) = o.extract::<i64>() {
            return Ok(Value::from(i));
        }
        if let Ok(u) = o.extract::<u64>() {
            return Ok(Value::from(u));
        }
        return Err(bad_input(format!(
            "{} must fit in 64 bits, got {}",
            at(path),
            o.repr()?
        )));
    }
    if let Ok(f) = o.cast::<PyFloat>() {
        let x = f.value();
        return serde_json::Number::from_f64(x)
            .map(Value::Number)
            .ok_or_else(|| bad_input(format!("{} must be a finite number, got {x}", at(path))));
    }
    if let Ok(s) = o.cast::<PyString>() {
        return Ok(Value::String(s.to_str()?.to_owned()));
    }
    if let Ok(d) = o.cast::<PyDict>() {
        let mut m = serde_json::Map::new();
        for (k, v) in d.iter() {
            let Ok(k) = k.cast::<PyString>() else {
                return Err(bad_input(format!(
                    "{}: keys must be strings, got {}",
                    at(path),
                    k.repr()?
                )));
            };
            let k = k.to_str()?.to_owned();
            let len = path.len();
            if !path.is_empty() {
                path.push('.');
            }
            path.push_str(&k);
            let value = to_json_at(&v, path, depth + 1)?;
            path.truncate(len);
            m.insert(k, value);
        }
        return Ok(Value::Object(m));
    }
    if o.is_instance_of::<PyList>() || o.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for (i, v) in o.try_iter()?.enumerate() {
            let len = path.len();
            path.push_str(&format!("[{i}]"));
            out.push(to_json_at(&v?, path, depth + 1)?);
            path.truncate(len);
        }
        return Ok(Value::Array(out));
    }
    // numpy arrays and scalars (np.float64 is a float; np.int64 and arrays are not).
    if o.hasattr("tolist")? {
        let l = o.call_method0("tolist")?;
        if !l.is(o) {
            return to_json_at(&l, path, depth + 1);
        }
    }
    Err(bad_input(format!(
        "{} must be a JSON value (dict, list, str, number, bool or None), got {}",
        at(path),
        o.get_type().name()?
    )))
}
