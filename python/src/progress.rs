//! [`Bridge`]: a training run's way back into Python while it runs with the GIL released.
//! Between generations it takes the GIL, checks the interpreter's signals (Ctrl-C) and calls
//! the user's progress callback with a dict; an exception from either stops the run after the
//! generation (the library saves its checkpoint) and is raised when the run returns.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

pub struct Bridge {
    callback: Option<Py<PyAny>>,
    stop: AtomicBool,
    failure: Mutex<Option<PyErr>>,
}

impl Bridge {
    pub fn new(callback: Option<Py<PyAny>>) -> Bridge {
        Bridge {
            callback,
            stop: AtomicBool::new(false),
            failure: Mutex::new(None),
        }
    }

    /// The flag the run watches between generations.
    pub fn stop(&self) -> &AtomicBool {
        &self.stop
    }

    /// After a generation: signals, then the callback with the dict `fill` writes.
    pub fn report(&self, fill: impl FnOnce(&Bound<'_, PyDict>) -> PyResult<()>) {
        Python::attach(|py| {
            let outcome = py.check_signals().and_then(|()| match &self.callback {
                Some(callback) => {
                    let d = PyDict::new(py);
                    fill(&d)?;
                    callback.call1(py, (d,)).map(|_| ())
                }
                None => Ok(()),
            });
            if let Err(e) = outcome {
                self.stop.store(true, Ordering::SeqCst);
                let mut slot = self.failure.lock().unwrap_or_else(|p| p.into_inner());
                slot.get_or_insert(e);
            }
        })
    }

    /// The exception that stopped the run, if one did: raised instead of the run's result.
    pub fn failure(&self) -> Option<PyErr> {
        self.failure
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .take()
    }
}
