//! `Run`: one run's outcome as `harness run` gives it (`summary.json`'s status, metrics,
//! flags, marks and error; the segments of `segments.csv`), and its recorded series as numpy
//! arrays at every recorded tick, unrounded (`series.csv` keeps a row every 50 ms, rounded).

use harness::commands::run::RunOutput;
use numpy::PyArray1;
use numpy::ndarray::Array2;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// One run of a scenario: its status, metrics, flags, marks and error as `harness run`'s
/// summary.json has them, its teaching segments, and its time series as numpy arrays.
#[pyclass(module = "cpharness", frozen)]
pub struct Run {
    output: RunOutput,
}

impl std::fmt::Debug for Run {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Run").field("run", &self.output.identity).finish()
    }
}

impl Run {
    /// Wraps a finished (or failed) run.
    pub fn new(output: RunOutput) -> Self {
        Self { output }
    }

    fn summary_item<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        Ok(pythonize::pythonize(py, &self.output.summary[key])?)
    }

    /// The series' columns: name, width and values row-major.
    fn columns(&self) -> Vec<(&'static str, usize, Vec<f64>)> {
        harness::run::series::arrays(&self.output.record.samples)
    }
}

/// `q_rad` of width 7 as series.csv names its columns: `q1_rad` ... `q7_rad`; `target_m` of
/// width 3: `target_x_m`, `target_y_m`, `target_z_m`.
fn column_names(name: &str, width: usize) -> Vec<String> {
    if width == 1 {
        return vec![name.to_string()];
    }
    let unit = ["_rad_s", "_rad", "_nm", "_m"].into_iter().find(|u| name.ends_with(u)).unwrap_or("");
    let stem = &name[..name.len() - unit.len()];
    (0..width)
        .map(|i| match width {
            3 => format!("{stem}_{}{unit}", ["x", "y", "z"][i]),
            _ => format!("{stem}{}{unit}", i + 1),
        })
        .collect()
}

#[pymethods]
impl Run {
    /// The runs.csv metrics as a dict (`err_max_mm`, `err_rms_mm`, `min_clearance_mm`, ...),
    /// or None when the run failed: a failed run has no metric.
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.summary_item(py, "metrics")
    }

    /// `ok`, `marked`, `flagged` or `failed`.
    #[getter]
    fn status(&self) -> String {
        self.output.summary["status"].as_str().unwrap_or("failed").to_string()
    }

    /// What flags the run (`contact 12`, `limits 3`, `branch 1`): not a plain result.
    #[getter]
    fn flags<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.summary_item(py, "flags")
    }

    /// What marks the run (inside the safety distance, clamped commands, a planner's process).
    #[getter]
    fn marks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.summary_item(py, "marks")
    }

    /// Why the run failed (the time, the segment, what went wrong), or None.
    #[getter]
    fn error(&self) -> Option<String> {
        self.output.record.error.clone()
    }

    /// Warnings of the run (the simulator's, the start transient's probe).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.output.record.warnings.clone()
    }

    /// What the run took without being asked (the first value of the scenario's lists).
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.output.notes.clone()
    }

    /// The run's identity: scenario, robot, layout, method, step period, mode, plant, tunables.
    #[getter]
    fn run<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(pythonize::pythonize(py, &self.output.identity)?)
    }

    /// `harness run`'s summary.json as a dict (with the start configuration).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(pythonize::pythonize(py, &self.output.summary)?)
    }

    /// Per teaching segment, its statistics as segments.csv has them (a list of dicts, the
    /// first `segment` 1), empty for a failed run.
    #[getter]
    fn segments<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let rows: Vec<serde_json::Value> = self
            .output
            .metrics
            .iter()
            .flat_map(|m| m.segments.iter().enumerate())
            .map(|(k, s)| {
                let mut v = serde_json::to_value(s).expect("segment statistics serialise");
                v["segment"] = serde_json::json!(k + 1);
                v
            })
            .collect();
        Ok(pythonize::pythonize(py, &rows)?)
    }

    /// The recorded series, every recorded tick (10 ms by default), unrounded: `t_s`,
    /// `target_m` and `actual_m` (N x 3), `err_mm`, `path_err_mm`, `ori_err_deg`, `q_rad`,
    /// `qdot_rad_s`, `qdot_cmd_rad_s` (N x 7), `psi_rad`, `clearance_mm` (NaN without
    /// obstacles), `contacts`, `avoiding` (1 while an avoidance move is commanded), `tau_nm`
    /// (N x 7, NaN where the plant models no torques).
    #[getter]
    fn series<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        for (name, width, values) in self.columns() {
            if width == 1 {
                out.set_item(name, PyArray1::from_vec(py, values))?;
            } else {
                let rows = values.len() / width;
                let a = Array2::from_shape_vec((rows, width), values)
                    .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
                out.set_item(name, numpy::PyArray2::from_owned_array(py, a))?;
            }
        }
        Ok(out)
    }

    /// The series as a pandas DataFrame, one column per series.csv column (`t_s`, `q1_rad`,
    /// ...), every recorded tick. Needs pandas.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py.import("pandas").map_err(|_| {
            pyo3::exceptions::PyImportError::new_err("Run.to_pandas() needs pandas (pip install pandas); Run.series has the same columns as numpy arrays")
        })?;
        let columns = PyDict::new(py);
        for (name, width, values) in self.columns() {
            for (i, col) in column_names(name, width).into_iter().enumerate() {
                let v: Vec<f64> = values.iter().skip(i).step_by(width).copied().collect();
                columns.set_item(col, PyArray1::from_vec(py, v))?;
            }
        }
        pandas.call_method1("DataFrame", (columns,))
    }

    fn __repr__(&self) -> String {
        let id = &self.output.identity;
        let s = |k: &str| id[k].as_str().unwrap_or("?").to_string();
        let result = match (&self.output.record.error, &self.output.summary["metrics"]["err_max_mm"]) {
            (Some(e), _) => format!("failed: {e}"),
            (None, v) => format!("{}, err_max {:.3} mm", self.status(), v.as_f64().unwrap_or(f64::NAN)),
        };
        // The plant names the mode too (`kinematic`, `physics-impedance`).
        format!(
            "<Run {} {} {} T={} s {}: {result}>",
            s("scenario"),
            s("method"),
            s("layout"),
            id["step_period_s"],
            s("plant"),
        )
    }
}
