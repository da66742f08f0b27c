//! `cpharness`, the harness as a Python package: `load` a scenario, `Scenario.run` one run
//! (with a Python object as the planner if wished), `sweep` a folder, `robot` / `fk` / `ik`.
//! Every function here converts arguments, calls the harness crate and converts the answer
//! (messages and JSON outputs through `pythonize`, series as numpy arrays): the package binds,
//! it does not re-implement; what a run or a sweep computes is exactly what `harness run` and
//! `harness sweep` compute (python/tests compare the two).
//!
//! The GIL is released while Rust runs, on a worker thread that the calling thread waits for
//! with the GIL released; every 50 ms it takes the GIL to let Python see a Ctrl-C, which ends
//! the run (between two physics steps) or the sweep (its runs in progress finish) and raises
//! `KeyboardInterrupt`. The harness's own Ctrl-C handler is not installed: SIGINT stays
//! Python's. Errors are the CLI's one line (`errors`).
//!
//! Dependencies and why: `harness`, `planner`, `sim` (what is bound), `pyo3` (the bindings;
//! `abi3-py39` makes one wheel for every CPython from 3.9), `numpy` (arrays out without a
//! detour through lists), `pythonize` (serde values to Python dicts and back, with no JSON text
//! between), `serde_json` (the harness's JSON outputs), `anyhow` (its errors).

mod errors;
mod interrupt;
mod kinematics;
mod numpy_state;
mod planner_object;
mod run;
mod scenario;
mod scenario_data;
mod series_file;
mod sweep;
mod tables;

use pyo3::prelude::*;

/// The harness's native module; `import cpharness` is the package around it.
#[pymodule]
mod _native {
    #[pymodule_export]
    use super::errors::{HarnessError, RunFailed};
    #[pymodule_export]
    use super::kinematics::{fk, ik, robot};
    #[pymodule_export]
    use super::run::{Run, run_from_state};
    #[pymodule_export]
    use super::scenario::{Scenario, load, loads, scenario_from_state};
    #[pymodule_export]
    use super::series_file::read_series_file;
    #[pymodule_export]
    use super::sweep::{sweep_into, tune_into};
    #[pymodule_export]
    use super::tables::write_tables;
    #[pymodule_export]
    use super::version;
}

/// The package's version: the harness's (`cpharness.__version__`).
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}
