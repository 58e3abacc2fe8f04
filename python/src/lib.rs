//! `cavoid._native`: the Rust side of the Python package `cavoid` (pyo3). The pure-Python layer
//! (`python/cavoid/__init__.py`) wraps these functions in documented classes; everything here
//! takes and returns plain data (JSON text, numbers, numpy arrays) so that the results are
//! those of the command-line tool bit for bit: the same library calls, the same serializer.
//!
//! - [`scenario`]: `Scenario` (a scenario, planted case or corpus entry, validated on entry).
//! - [`simulate`]: one simulation, with the trajectory as numpy arrays.
//! - [`verify`]: `certify`, `falsify`, `bracket` and `validate`.
//! - [`interruptible`]: how every long call releases the GIL and honours Ctrl-C.

use pyo3::prelude::*;

mod interruptible;
mod scenario;
mod simulate;
mod verify;

pyo3::create_exception!(
    _native,
    ScenarioError,
    pyo3::exceptions::PyValueError,
    "Bad input (the command-line tool's exit code 2): a scenario, option or file that is \
     refused, with the field path and the constraint in the message."
);
pyo3::create_exception!(
    _native,
    SimulationError,
    pyo3::exceptions::PyRuntimeError,
    "A simulation of an accepted scenario that the floating-point arithmetic cannot carry \
     (exit code 3 of the command-line tool): nothing was decided."
);

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<scenario::Scenario>()?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(verify::certify, m)?)?;
    m.add_function(wrap_pyfunction!(verify::falsify, m)?)?;
    m.add_function(wrap_pyfunction!(verify::bracket, m)?)?;
    m.add_function(wrap_pyfunction!(verify::validate, m)?)?;
    m.add_function(wrap_pyfunction!(interruptible::interrupt, m)?)?;
    Ok(())
}

/// A bad-input error (the CLI's exit 2) as a Python exception.
pub(crate) fn bad_input(m: impl std::fmt::Display) -> PyErr {
    ScenarioError::new_err(m.to_string())
}

/// An integer option in 0..=2^64-1 (not a bool, not a float), or a `ScenarioError` naming it.
pub(crate) fn uint(name: &str, v: &Bound<'_, PyAny>) -> PyResult<u64> {
    let got = || v.repr().map(|r| r.to_string()).unwrap_or_default();
    if v.is_instance_of::<pyo3::types::PyBool>() || !v.is_instance_of::<pyo3::types::PyInt>() {
        return Err(bad_input(format!(
            "{name} must be an integer in 0..=18446744073709551615, got {}",
            got()
        )));
    }
    v.extract::<u64>().map_err(|_| {
        bad_input(format!(
            "{name} must be an integer in 0..=18446744073709551615, got {}",
            got()
        ))
    })
}
