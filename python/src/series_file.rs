//! `read_series`: a sweep's series file (Parquet or CSV, by its extension) as numpy arrays,
//! read by the harness's own reader (`harness::run::series_file`), so the package needs neither
//! pyarrow nor a CSV parser of its own to read a sweep's `series/`.

use std::path::PathBuf;

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::to_py;

/// The columns of the series file at `path`, in the file's order, as float arrays: a null
/// (Parquet) or an empty cell (CSV) is NaN, `contacts` holds whole numbers.
#[pyfunction]
pub fn read_series_file<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let columns = py.detach(|| harness::run::series_file::read_columns(&path)).map_err(|e| to_py(&e))?;
    let out = PyDict::new(py);
    for (name, values) in columns {
        out.set_item(name, PyArray1::from_vec(py, values))?;
    }
    Ok(out)
}
