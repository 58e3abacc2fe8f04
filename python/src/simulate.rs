//! `simulate`: one run of the closed loop, as `cavoid simulate FILE --json` (no trajectory) or
//! `cavoid simulate FILE --json --trace T.csv --record-every K` (the trajectory as numpy
//! arrays; every K-th sample and the last): the same library call with the same recording
//! cadence, so the same bits.

use crate::scenario::Scenario;
use crate::{bad_input, interruptible, SimulationError};
use cavoid::scenario::{Mode, System};
use cavoid::sim::{self, Frame, Recorder, RunOptions};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The most memory the arrays of one run may take (16 GiB): a longer trajectory is refused
/// before the run, naming `record_every`.
const MAX_ARRAY_BYTES: u64 = 16 << 30;

/// The frames of a run, in flat arrays reserved up front (no allocation per frame).
struct Arrays {
    n: usize,
    na: usize,
    frames: usize,
    t: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    u: Vec<f64>,
    v: Vec<f64>,
    d: Option<Vec<f64>>,
    /// The pair distances could not be reserved (reported after the run).
    out_of_memory: bool,
}

/// Every `every`-th of steps + 1 samples, and the last.
fn frames(sys: &System, every: u64) -> u64 {
    sys.steps() / every + 2
}

/// The bytes the arrays of a run take at most (the distances of every pair included).
fn array_bytes(sys: &System, every: u64) -> u64 {
    let (n, na) = (sys.n() as u64, sys.n_agents() as u64);
    let per_frame = 2 + 3 * na * n + na * na.saturating_sub(1) / 2;
    frames(sys, every)
        .saturating_mul(per_frame)
        .saturating_mul(8)
}

fn reserved(len: usize) -> Result<Vec<f64>, String> {
    let mut v = Vec::new();
    v.try_reserve_exact(len)
        .map_err(|e| format!("cannot reserve {len} numbers for the arrays: {e}"))?;
    Ok(v)
}

impl Arrays {
    fn new(sys: &System, every: u64) -> Result<Arrays, String> {
        let (n, na) = (sys.n(), sys.n_agents());
        let frames = frames(sys, every) as usize;
        Ok(Arrays {
            n,
            na,
            frames,
            t: reserved(frames)?,
            q: reserved(frames * na * n)?,
            qd: reserved(frames * na * n)?,
            u: reserved(frames * na * n)?,
            v: reserved(frames)?,
            d: None,
            out_of_memory: false,
        })
    }
}

impl Recorder for Arrays {
    fn frame(&mut self, f: &Frame<'_>) {
        if self.out_of_memory {
            return;
        }
        self.t.push(f.t);
        self.q.extend_from_slice(f.q);
        self.qd.extend_from_slice(f.qd);
        self.u.extend_from_slice(f.u);
        self.v.push(f.lyapunov);
        if let Some(d) = f.pair_distances {
            if self.d.is_none() {
                match reserved(self.frames.saturating_mul(d.len())) {
                    Ok(v) => self.d = Some(v),
                    Err(_) => {
                        self.out_of_memory = true;
                        return;
                    }
                }
            }
            if let Some(all) = self.d.as_mut() {
                all.extend_from_slice(d);
            }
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
        s.seed = crate::uint("seed", seed)?;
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
#[pyo3(signature = (scenario, *, seed=None, mode=None, horizon=None, step=None, record_every, every_pair=false))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    seed: Option<Bound<'py, PyAny>>,
    mode: Option<&str>,
    horizon: Option<f64>,
    step: Option<f64>,
    record_every: Option<Bound<'py, PyAny>>,
    every_pair: bool,
) -> PyResult<(String, Option<Bound<'py, PyDict>>)> {
    let every = match &record_every {
        None => None,
        Some(k) => match crate::uint("record_every", k)? {
            0 => {
                return Err(bad_input(
                    "record_every must be an integer >= 1 or None, got 0",
                ))
            }
            k => Some(k),
        },
    };
    let sys = system_with(scenario, seed.as_ref(), mode, horizon, step)?;
    if let Some(k) = every {
        let bytes = array_bytes(&sys, k);
        if bytes > MAX_ARRAY_BYTES {
            return Err(PyMemoryError::new_err(format!(
                "record_every={k} would keep {} samples in arrays of up to {:.1} GB (at most {} GiB): \
                 record fewer samples (a larger record_every, or None)",
                frames(&sys, k),
                bytes as f64 / 1e9,
                MAX_ARRAY_BYTES >> 30
            )));
        }
    }
    let run = interruptible::run(py, move || {
        let mut arrays = match every.map(|k| Arrays::new(&sys, k)).transpose() {
            Ok(a) => a,
            Err(e) => return Err(Failed::Memory(e)),
        };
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
        )
        .map_err(Failed::Sim)?;
        if arrays.as_ref().is_some_and(|a| a.out_of_memory) {
            return Err(Failed::Memory(
                "cannot reserve the array of the pair distances".into(),
            ));
        }
        let mut s = summary;
        if !every_pair {
            s.keep_closest_pairs(sim::PAIR_TABLE_ROWS);
        }
        Ok((serde_json::to_string(&s).expect("serializable"), arrays))
    })?;
    let (summary, arrays) = run.map_err(|e| match e {
        Failed::Memory(e) => PyMemoryError::new_err(format!(
            "{e}: record fewer samples (a larger record_every, or None)"
        )),
        Failed::Sim(e) => SimulationError::new_err(format!(
            "{e} (the scenario is accepted but the floating-point arithmetic cannot carry this run; nothing was decided)"
        )),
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

/// Why a run gave no result.
enum Failed {
    Memory(String),
    Sim(cavoid::error::SimError),
}
