//! The harness's errors as Python exceptions, with the very line the CLI prints: a file that
//! does not exist is a `FileNotFoundError`, everything else the harness refuses a
//! `HarnessError` (a `ValueError`).

use pyo3::PyErr;
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};

pyo3::create_exception!(
    cpharness,
    HarnessError,
    PyValueError,
    "What the harness refused: a bad scenario, layout, method, tunable or value, with the line `harness` would print (file, line, key)."
);

/// `e` as the exception Python code expects, its message the CLI's one line.
pub fn to_py(e: &anyhow::Error) -> PyErr {
    let line = format!("{e:#}").replace('\n', " ");
    let missing = e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>().is_some_and(|io| io.kind() == std::io::ErrorKind::NotFound)
            || c.downcast_ref::<robot::files::ReadError>().is_some_and(robot::files::ReadError::is_not_found)
    });
    if missing { PyFileNotFoundError::new_err(line) } else { HarnessError::new_err(line) }
}

/// An error of the harness's that is only a string.
pub fn harness_error(line: impl Into<String>) -> PyErr {
    HarnessError::new_err(line.into())
}

pyo3::create_exception!(
    cpharness,
    RunFailed,
    pyo3::exceptions::PyRuntimeError,
    "A run that failed was asked for a result it does not have (`run.err_max_mm`, `run.raise_for_status()`): the message names the run and its error."
);
