//! Long calls: the work runs on a worker thread while the calling thread waits with the GIL
//! released, so other Python threads run (and several cavoid calls run in parallel from a
//! thread pool). Every 50 ms the waiting thread takes the GIL back to let Python handle
//! signals: on Ctrl-C it asks every running cavoid call to stop ([`cavoid::interrupt`]),
//! waits for the worker and raises the `KeyboardInterrupt`.

use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError};
use pyo3::prelude::*;
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

/// How often the waiting thread checks for signals.
const SIGNAL_CHECK: Duration = Duration::from_millis(50);

/// Run `f` with the GIL released and Ctrl-C honoured (see the module docs). A call cut short
/// because Ctrl-C stopped every running call (pressed while another thread waited) raises
/// `KeyboardInterrupt` too: its result would be partial.
pub(crate) fn run<T: Send>(py: Python<'_>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    let epoch = cavoid::interrupt::epoch();
    let done = Arc::new((Mutex::new(false), Condvar::new()));
    let joined = std::thread::scope(|s| {
        let signal = Arc::clone(&done);
        let worker = s.spawn(move || {
            // Set `done` however `f` ends (a panic unwinds through the guard).
            struct Done(Arc<(Mutex<bool>, Condvar)>);
            impl Drop for Done {
                fn drop(&mut self) {
                    let (m, c) = &*self.0;
                    *m.lock().unwrap_or_else(|e| e.into_inner()) = true;
                    c.notify_all();
                }
            }
            let _done = Done(signal);
            f()
        });
        loop {
            let finished = py.detach(|| {
                let (m, c) = &*done;
                let g = m.lock().unwrap_or_else(|e| e.into_inner());
                let (g, _) = c
                    .wait_timeout_while(g, SIGNAL_CHECK, |d| !*d)
                    .unwrap_or_else(|e| e.into_inner());
                *g
            });
            if finished {
                return Ok(py.detach(|| worker.join()));
            }
            if let Err(e) = py.check_signals() {
                cavoid::interrupt::request();
                let _ = py.detach(|| worker.join());
                cavoid::interrupt::clear();
                return Err(e);
            }
        }
    })?;
    let value = joined.map_err(|panic| {
        let what = panic
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| panic.downcast_ref::<&str>().copied())
            .unwrap_or("a panic");
        PyRuntimeError::new_err(format!("cavoid: internal error: {what}"))
    })?;
    if cavoid::interrupt::epoch() != epoch {
        return Err(PyKeyboardInterrupt::new_err(
            "a cavoid call was interrupted (Ctrl-C stops every running cavoid call)",
        ));
    }
    Ok(value)
}
