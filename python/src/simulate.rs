//! `simulate`: one run of the closed loop, as `cavoid simulate FILE --json` (no trajectory) or
//! `cavoid simulate FILE --json --trace T.csv --record-every K` (the trajectory as numpy
//! arrays; every K-th sample and the last): the same library call with the same recording
//! cadence, so the same bits.

use crate::scenario::Scenario;
use crate::{bad_input, interruptible, SimulationError};
use cavoid::scenario::{Mode, System};
use cavoid::sim::{self, Frame, Recorder, RunOptions};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The frames of a run, in flat arrays reserved up front (no allocation per frame).
struct Arrays {
    n: usize,
    na: usize,
    t: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    u: Vec<f64>,
    v: Vec<f64>,
    d: Option<Vec<f64>>,
}

impl Arrays {
    fn new(sys: &System, every: u64) -> Arrays {
        let (n, na) = (sys.n(), sys.n_agents());
        // Every `every`-th of steps + 1 samples, and the last.
        let frames = (sys.steps() / every + 2) as usize;
        let cap = |per: usize| Vec::with_capacity(frames.saturating_mul(per));
        Arrays {
            n,
            na,
            t: cap(1),
            q: cap(na * n),
            qd: cap(na * n),
            u: cap(na * n),
            v: cap(1),
            d: None,
        }
    }
}

impl Recorder for Arrays {
    fn frame(&mut self, f: &Frame<'_>) {
        self.t.push(f.t);
        self.q.extend_from_slice(f.q);
        self.qd.extend_from_slice(f.qd);
        self.u.extend_from_slice(f.u);
        self.v.push(f.lyapunov);
        if let Some(d) = f.pair_distances {
            let frames = self.t.capacity();
            self.d
                .get_or_insert_with(|| Vec::with_capacity(frames.saturating_mul(d.len())))
                .extend_from_slice(d);
        }
    }
}

/// Records nothing: a run that is to give `cavoid simulate --json`'s bits in the continuous
/// loop records at the CLI's cadence (every recorded sample ends a step).
struct Nothing;

impl Recorder for Nothing {
    fn frame(&mut self, _: &Frame<'_>) {}
}

/// The scenario's system with the command-line tool's overrides (`--seed`, `--mode`,
/// `--horizon`, `--step`) applied, validated.
pub(crate) fn system_with(
    scenario: &Scenario,
    seed: Option<&Bound<'_, PyAny>>,
    mode: Option<&str>,
    horizon: Option<f64>,
    step: Option<f64>,
) -> PyResult<System> {
    let mut case = scenario.case.clone();
    let s = &mut case.scenario.simulation;
    if let Some(seed) = seed {
        s.seed = seed.extract::<u64>().map_err(|_| {
            bad_input(format!(
                "seed must be an integer in 0..=18446744073709551615, got {}",
                seed.repr().map(|r| r.to_string()).unwrap_or_default()
            ))
        })?;
    }
    if let Some(m) = mode {
        s.mode = match m {
            "sampled" => Mode::Sampled,
            "continuous" => Mode::Continuous,
            other => {
                return Err(bad_input(format!(
                    "mode must be \"sampled\" or \"continuous\", got {other:?}"
                )))
            }
        };
    }
    if let Some(h) = horizon {
        s.horizon = h;
    }
    if let Some(st) = step {
        s.step = st;
    }
    case.system_or_why().map_err(bad_input)
}

/// Simulate; returns the summary as JSON text (that of `cavoid simulate --json`), and the
/// trajectory as numpy arrays (t, q, q_dot, u, V, distances) unless `record_every` is None.
#[pyfunction]
#[pyo3(signature = (scenario, *, seed=None, mode=None, horizon=None, step=None, record_every=Some(1), every_pair=false))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    seed: Option<Bound<'py, PyAny>>,
    mode: Option<&str>,
    horizon: Option<f64>,
    step: Option<f64>,
    record_every: Option<i64>,
    every_pair: bool,
) -> PyResult<(String, Option<Bound<'py, PyDict>>)> {
    let sys = system_with(scenario, seed.as_ref(), mode, horizon, step)?;
    let every = match record_every {
        Some(k) if k < 1 => {
            return Err(bad_input(format!(
                "record_every must be an integer >= 1 or None, got {k}"
            )))
        }
        Some(k) => Some(k as u64),
        None => None,
    };
    let run = interruptible::run(py, move || {
        let mut arrays = every.map(|k| Arrays::new(&sys, k));
        let mut nothing = Nothing;
        // As `cavoid simulate`: with a trace every K-th sample is recorded; without one, the
        // continuous loop records at the figures' cadence and the sampled loop not at all.
        let (recorder, record_every): (Option<&mut dyn Recorder>, u64) = match arrays.as_mut() {
            Some(a) => (Some(a), every.unwrap_or(1)),
            None if sys.mode() != Mode::Sampled => {
                (Some(&mut nothing), sim::figure_record_every(&sys))
            }
            None => (None, sim::figure_record_every(&sys)),
        };
        let summary = sim::simulate_with(
            &sys,
            RunOptions {
                recorder,
                record_every,
                ..Default::default()
            },
        );
        summary.map(|mut s| {
            if !every_pair {
                s.keep_closest_pairs(sim::PAIR_TABLE_ROWS);
            }
            (serde_json::to_string(&s).expect("serializable"), arrays)
        })
    })?;
    let (summary, arrays) = run.map_err(|e| {
        SimulationError::new_err(format!(
            "{e} (the scenario is accepted but the floating-point arithmetic cannot carry this run; nothing was decided)"
        ))
    })?;
    let Some(a) = arrays else {
        return Ok((summary, None));
    };
    let k = a.t.len();
    let out = PyDict::new(py);
    let shape = [k, a.na, a.n];
    out.set_item("t", PyArray1::from_vec(py, a.t))?;
    out.set_item("q", PyArray1::from_vec(py, a.q).reshape(shape)?)?;
    out.set_item("q_dot", PyArray1::from_vec(py, a.qd).reshape(shape)?)?;
    out.set_item("u", PyArray1::from_vec(py, a.u).reshape(shape)?)?;
    out.set_item("V", PyArray1::from_vec(py, a.v))?;
    match a.d {
        Some(d) => {
            let pairs = d.len() / k.max(1);
            out.set_item("distances", PyArray1::from_vec(py, d).reshape([k, pairs])?)?
        }
        None => out.set_item("distances", py.None())?,
    }
    Ok((summary, Some(out)))
}
