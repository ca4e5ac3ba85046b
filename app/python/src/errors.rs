//! Rust errors as Python exceptions.

use dynasim_sim::guard::StepError;
use dynasim_world::run::WorldError;
use pyo3::exceptions::{PyException, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::path::Path;

pyo3::create_exception!(
    dynasim,
    InputError,
    PyValueError,
    "Bad input: a scenario, vehicle, mission or study that cannot be used. `str(e)` is the \
     CLI's one-line message; `e.file`, `e.field`, `e.line`, `e.column` name where (None where \
     not known)."
);
pyo3::create_exception!(
    dynasim,
    SimulationError,
    PyRuntimeError,
    "A step the guard refused (a non-finite or impossible value): the run ends there. `e.t_s` \
     is when."
);
pyo3::create_exception!(
    dynasim,
    DynasimError,
    PyException,
    "Anything else that stopped dynasim: no graphics adapter, a file it could not write."
);

/// An [`InputError`] carrying `e`'s message and where.
pub fn input(py: Python<'_>, e: &dynasim_sim::InputError) -> PyErr {
    use dynasim_sim::InputError as E;
    let (file, field, line, column): (&Path, Option<&str>, Option<usize>, Option<usize>) = match e {
        E::Read { path, .. } => (path, None, None, None),
        E::Syntax {
            path, line, column, ..
        } => (path, None, Some(*line), Some(*column)),
        E::Invalid { path, field, .. } => (path, Some(field), None, None),
        E::UnknownVehicle { path, .. } => (path, Some("vehicle"), None, None),
        E::Cell {
            path, line, column, ..
        } => (path, Some(column.as_str()), Some(*line), None),
    };
    input_at(
        py,
        e.to_string(),
        Some(&file.display().to_string()),
        field,
        line,
        column,
    )
}

/// An [`InputError`] with `message`, its attributes set.
pub fn input_at(
    py: Python<'_>,
    message: String,
    file: Option<&str>,
    field: Option<&str>,
    line: Option<usize>,
    column: Option<usize>,
) -> PyErr {
    // Control characters of an echoed name or path shown escaped, as the CLI prints them.
    let err = InputError::new_err(dynasim_sim::error::one_line(&message));
    let v = err.value(py);
    // Setting attributes on a fresh exception instance cannot fail but for memory.
    let _ = v.setattr("file", file);
    let _ = v.setattr("field", field);
    let _ = v.setattr("line", line);
    let _ = v.setattr("column", column);
    err
}

/// A [`SimulationError`] for a refused step.
pub fn step(py: Python<'_>, e: &StepError) -> PyErr {
    let err = SimulationError::new_err(e.to_string());
    let _ = err.value(py).setattr("t_s", e.t_s);
    err
}

/// A world that cannot be set up (a bad terrain, a start outside its water).
pub fn world(py: Python<'_>, e: &WorldError) -> PyErr {
    match e {
        WorldError::Input(i) => input(py, i),
        other => input_at(py, other.to_string(), None, Some("terrain"), None, None),
    }
}

/// Any error of the CLI's layer, as the most specific exception.
pub fn any(py: Python<'_>, e: &anyhow::Error) -> PyErr {
    let message = dynasim_sim::error::one_line(&format!("{e:#}"));
    if let Some(i) = e.downcast_ref::<dynasim_sim::InputError>() {
        let err = input(py, i);
        let _ = err
            .value(py)
            .setattr("args", pyo3::types::PyTuple::new(py, [message]).ok());
        return err;
    }
    if let Some(w) = e.downcast_ref::<WorldError>() {
        return world(py, w);
    }
    if let Some(s) = e.downcast_ref::<StepError>() {
        return step(py, s);
    }
    DynasimError::new_err(message)
}

/// [`any`] for a Result.
pub trait OrPy<T> {
    /// The value, or the error as a Python exception.
    fn or_py(self, py: Python<'_>) -> PyResult<T>;
}

impl<T> OrPy<T> for anyhow::Result<T> {
    fn or_py(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| any(py, &e))
    }
}

impl<T> OrPy<T> for Result<T, dynasim_sim::InputError> {
    fn or_py(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| input(py, &e))
    }
}

impl<T> OrPy<T> for Result<T, WorldError> {
    fn or_py(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| world(py, &e))
    }
}

impl<T> OrPy<T> for Result<T, StepError> {
    fn or_py(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| step(py, &e))
    }
}

/// An argument out of range: an [`InputError`] naming the argument.
pub fn argument(py: Python<'_>, name: &str, message: impl Into<String>) -> PyErr {
    input_at(
        py,
        format!("{name}: {}", message.into()),
        None,
        Some(name),
        None,
        None,
    )
}

/// Runs `work` off the calling thread, the GIL released, while this thread (Python's, which
/// alone sees signals) looks for Ctrl-C every few milliseconds. On an interrupt it raises the
/// `KeyboardInterrupt` once `work` has seen `cancel` set and stopped (at a step or run
/// boundary: `work` must look at `cancel` often). `work`'s own result otherwise.
pub fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&std::sync::atomic::AtomicBool) -> anyhow::Result<T> + Send,
) -> PyResult<anyhow::Result<T>> {
    use std::sync::atomic::{AtomicBool, Ordering};
    let cancel = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let handle = scope.spawn(|| work(&cancel));
        loop {
            let done = py.detach(|| {
                // Wait a little for the work to end; return at once when it has.
                for _ in 0..20 {
                    if handle.is_finished() {
                        return true;
                    }
                    std::thread::sleep(std::time::Duration::from_millis(1));
                }
                handle.is_finished()
            });
            if done {
                break;
            }
            if let Err(interrupt) = py.check_signals() {
                cancel.store(true, Ordering::Relaxed);
                // The work stops at its next look at the flag; its result is dropped.
                let _ = py.detach(|| handle.join());
                return Err(interrupt);
            }
        }
        match handle.join() {
            Ok(result) => Ok(result),
            Err(_) => Err(DynasimError::new_err(
                "the work thread panicked (a bug: please report it)",
            )),
        }
    })
}
