//! Long calls: the work runs on a worker thread while the calling thread waits with the GIL
//! released, so other Python threads run (and several cavoid calls run in parallel from a
//! thread pool). Every 50 ms the waiting thread takes the GIL back to let Python handle
//! signals: on Ctrl-C (in the main thread) it asks every running cavoid call to stop
//! ([`cavoid::interrupt`]), waits for its worker and raises the `KeyboardInterrupt`. Every
//! other call that was running then raises `KeyboardInterrupt` too, never a partial result.

use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError};
use pyo3::prelude::*;
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

/// How often the waiting thread checks for signals.
const SIGNAL_CHECK: Duration = Duration::from_millis(50);

/// Run `f` with the GIL released and Ctrl-C honoured (see the module docs).
pub(crate) fn run<T: Send>(py: Python<'_>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    let call = cavoid::interrupt::enter();
    let done = Arc::new((Mutex::new(false), Condvar::new()));
    let mut signal_error = None;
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
                break;
            }
            if let Err(e) = py.check_signals() {
                cavoid::interrupt::request();
                signal_error = Some(e);
                break;
            }
        }
        py.detach(|| worker.join())
    });
    let cut = cavoid::interrupt::leave(call);
    if let Some(e) = signal_error {
        return Err(e);
    }
    let value = joined.map_err(|panic| {
        let what = panic
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| panic.downcast_ref::<&str>().copied())
            .unwrap_or("a panic");
        PyRuntimeError::new_err(format!("cavoid: internal error: {what}"))
    })?;
    if cut {
        return Err(PyKeyboardInterrupt::new_err(
            "a cavoid call was interrupted (Ctrl-C, or cavoid.interrupt(), stops every running cavoid call)",
        ));
    }
    Ok(value)
}

/// Stop every running cavoid call (each raises `KeyboardInterrupt`): for a program whose main
/// thread waits outside cavoid (on a thread pool's futures) when Ctrl-C arrives.
#[pyfunction]
pub fn interrupt() {
    cavoid::interrupt::request();
}
