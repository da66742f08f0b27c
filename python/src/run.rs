//! `Run`: one run's outcome as `harness run` gives it (`summary.json`'s status, metrics,
//! flags, marks and error; the segments of `segments.csv`), and its recorded series as numpy
//! arrays at every recorded tick, unrounded (`series.csv` keeps a row every 50 ms, rounded).
//!
//! A run is plain data: it pickles (its record, metrics and samples, what it was asked and its
//! scenario's text; no live handle), and an unpickled run rebuilds its scenario and its plan
//! from them when a table or a save asks (`Run.save`, `cpharness.table5`).

use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

use harness::commands::run::{RunOutput, RunRequest, prepare};
use harness::run::closed_loop::RunRecord;
use harness::run::metrics::Metrics;
use harness::run::record::{SAMPLE_ROW, Sample};
use harness::run::summary::RunSummary;
use harness::scenario::Scenario as Loaded;
use harness::sweep::plan::RunPlan;
use numpy::PyArray1;
use numpy::ndarray::Array2;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use serde::{Deserialize, Serialize};

use crate::errors::{RunFailed, harness_error, to_py};

/// What a run was asked, as plain data: enough to plan it again on its scenario.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Asked {
    /// The method's name.
    pub method: String,
    /// The layout.
    pub layout: String,
    /// `step_period_s=` given.
    pub step_period_s: Option<f64>,
    /// `mode=` given.
    pub mode: Option<String>,
    /// `drive=` given.
    pub drive: Option<String>,
    /// `via=` given.
    pub via: Option<String>,
    /// `set=` as `KEY=VALUE`.
    pub set: Vec<String>,
    /// Whether a Python object was its planner.
    pub in_process: bool,
}

/// A run's results, as plain data (what a pickle keeps beside the samples).
#[derive(Serialize, Deserialize)]
struct Data {
    record: RunRecord,
    metrics: Option<Metrics>,
    /// `harness run`'s summary, with the run's identity and start.
    summary: RunSummary,
    notes: Vec<String>,
    asked: Asked,
    /// The scenario's text, folder, label and whether messages give lines.
    source: crate::scenario_data::SourceState,
}

/// One run of a scenario: its status, metrics, flags, marks and error as `harness run`'s
/// summary.json has them, its teaching segments, and its time series as numpy arrays.
#[pyclass(module = "cpharness", frozen)]
pub struct Run {
    data: Data,
    scenario: OnceLock<Arc<Loaded>>,
    plan: OnceLock<RunPlan>,
}

impl std::fmt::Debug for Run {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Run").field("run", &self.data.summary.run).finish()
    }
}

/// A planner that is never asked anything: an unpickled in-process run's plan is made again
/// without its Python object.
#[derive(Debug)]
struct Absent;

impl harness::external::InProcessPlanner for Absent {
    fn describe(&self) -> String {
        "a planner no longer here".into()
    }
    fn answer(
        &mut self,
        _: &harness::external::protocol::ToPlanner<'_>,
    ) -> Result<Vec<harness::external::protocol::FromPlanner>, String> {
        Err("not asked".into())
    }
}

impl Run {
    /// Wraps a finished (or failed) run of `scenario` for `asked`.
    pub fn new(output: RunOutput, scenario: Arc<Loaded>, asked: Asked) -> Self {
        let RunOutput { record, metrics, summary, notes, plan } = output;
        let source = crate::scenario_data::state_of(&scenario.source);
        let data = Data { record, metrics, summary, notes, asked, source };
        Self { data, scenario: OnceLock::from(scenario), plan: OnceLock::from(plan) }
    }

    /// The run's scenario (loaded again from its text after unpickling).
    pub fn scenario(&self, py: Python<'_>) -> PyResult<Arc<Loaded>> {
        if let Some(s) = self.scenario.get() {
            return Ok(Arc::clone(s));
        }
        let (text, dir, label, lines) = &self.data.source;
        let loaded = crate::scenario_data::from_text(py, text, dir, label, *lines)?;
        Ok(Arc::clone(self.scenario.get_or_init(|| loaded)))
    }

    /// The run as a sweep plans it (made again after unpickling).
    pub fn plan(&self, py: Python<'_>) -> PyResult<RunPlan> {
        if let Some(p) = self.plan.get() {
            return Ok(p.clone());
        }
        let sc = self.scenario(py)?;
        let a = &self.data.asked;
        let method = a.method.parse().map_err(|e| harness_error(format!("method: {e}")))?;
        let via =
            a.via.as_deref().map(str::parse).transpose().map_err(|e| harness_error(format!("via: {e}")))?;
        let absent = std::sync::Mutex::new(Absent);
        let spec = harness::external::ExternalSpec::in_process("python", 0.0, serde_json::json!({}))
            .map_err(|e| to_py(&e))?;
        let request = RunRequest {
            step_period: a.step_period_s,
            via,
            mode: a.mode.as_deref(),
            drive: a.drive.as_deref(),
            set: &a.set,
            in_process: a
                .in_process
                .then_some((&spec, &absent as &std::sync::Mutex<dyn harness::external::InProcessPlanner>)),
            ..RunRequest::new(method, &a.layout)
        };
        let prepared = prepare(&sc, &request).map_err(|e| to_py(&e))?;
        Ok(self.plan.get_or_init(|| prepared.plan).clone())
    }

    /// Its record and metrics, for tables.
    pub fn result(&self, py: Python<'_>) -> PyResult<harness::sweep::execute::RunResult> {
        Ok(harness::sweep::execute::RunResult {
            plan: self.plan(py)?,
            record: RunRecord { samples: Vec::new(), ..self.data.record.clone() },
            metrics: self.data.metrics.clone(),
        })
    }

    /// The scenario's state, to group runs of one scenario in a table.
    pub fn source(&self) -> &crate::scenario_data::SourceState {
        &self.data.source
    }

    /// The series' columns: name, width and values row-major.
    fn columns(&self) -> Vec<(&'static str, usize, Vec<f64>)> {
        harness::run::series::arrays(&self.data.record.samples)
    }

    /// A metric of a run that did not fail.
    fn metric<T>(&self, of: impl FnOnce(&Metrics) -> T) -> PyResult<T> {
        self.check()?;
        self.data
            .metrics
            .as_ref()
            .map(of)
            .ok_or_else(|| harness_error(format!("{}: no metrics", self.describe())))
    }

    fn check(&self) -> PyResult<()> {
        match &self.data.record.error {
            Some(e) => Err(RunFailed::new_err(format!("{}: {e}", self.describe()))),
            None => Ok(()),
        }
    }

    fn describe(&self) -> String {
        let id = &self.data.summary.run;
        format!("{} {} {} T={} s {}", id.scenario, id.method, id.layout, id.step_period_s, id.plant)
    }
}

/// A run from its pickled state (`cpharness._run_from_state`).
#[pyfunction]
pub fn run_from_state(meta: &str, rows: &[u8]) -> PyResult<Run> {
    let data: Data =
        serde_json::from_str(meta).map_err(|e| harness_error(format!("not a pickled run: {e}")))?;
    let mut data = data;
    let numbers: Vec<f64> =
        rows.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes"))).collect();
    data.record.samples = numbers.chunks_exact(SAMPLE_ROW).filter_map(Sample::from_row).collect();
    Ok(Run { data, scenario: OnceLock::new(), plan: OnceLock::new() })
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
    /// or None when the run failed: a failed run has no metric (the typed attributes,
    /// `run.err_max_mm`, raise `RunFailed` instead).
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(pythonize::pythonize(py, &self.data.summary.metrics)?)
    }

    /// `ok`, `marked`, `flagged` or `failed`.
    #[getter]
    fn status(&self) -> String {
        self.data.summary.status.to_string()
    }

    /// What flags the run (`contact 12`, `limits 3`, `branch 1`): not a plain result.
    #[getter]
    fn flags<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(pythonize::pythonize(py, &self.data.summary.flags)?)
    }

    /// What marks the run (inside the safety distance, clamped commands, a planner's process).
    #[getter]
    fn marks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(pythonize::pythonize(py, &self.data.summary.marks)?)
    }

    /// Why the run failed (the time, the segment, what went wrong), or None.
    #[getter]
    fn error(&self) -> Option<String> {
        self.data.record.error.clone()
    }

    /// Warnings of the run (the simulator's, the start transient's probe).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.data.record.warnings.clone()
    }

    /// What the run took without being asked (the first value of the scenario's lists).
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.data.notes.clone()
    }

    /// The run's identity: scenario, robot, layout, method, step period, mode, plant, tunables.
    #[getter]
    fn run<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(pythonize::pythonize(py, &self.data.summary.run)?)
    }

    /// `harness run`'s summary.json as a dict, exactly the file's keys.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(pythonize::pythonize(py, &self.data.summary.file_json())?)
    }

    /// Where the run started: the joint values, the tool pose and whether the scenario pinned
    /// psi, as `harness run` prints it (None when nothing was recorded).
    #[getter]
    fn start<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(pythonize::pythonize(py, &self.data.summary.start)?)
    }

    /// Whether the run did not fail (it may still be flagged or marked: see `status`).
    #[getter]
    fn ok(&self) -> bool {
        self.data.record.error.is_none()
    }

    /// The run itself when it did not fail; `RunFailed` with its error when it did.
    fn raise_for_status(slf: Bound<'_, Self>) -> PyResult<Bound<'_, Self>> {
        slf.get().check()?;
        Ok(slf)
    }

    /// Largest tool position error over the whole circle [mm] (`RunFailed` for a failed run).
    #[getter]
    fn err_max_mm(&self) -> PyResult<f64> {
        self.metric(|m| m.whole.err_max_mm)
    }

    /// Largest error after the start transient [mm].
    #[getter]
    fn err_max_after_start_mm(&self) -> PyResult<f64> {
        self.metric(|m| m.whole.err_max_after_start_mm)
    }

    /// Time-average error [mm].
    #[getter]
    fn err_mean_mm(&self) -> PyResult<f64> {
        self.metric(|m| m.whole.err_mean_mm)
    }

    /// Root-mean-square error [mm].
    #[getter]
    fn err_rms_mm(&self) -> PyResult<f64> {
        self.metric(|m| m.whole.err_rms_mm)
    }

    /// Smallest clearance between the robot and an obstacle or its own body [mm] (NaN
    /// without either).
    #[getter]
    fn min_clearance_mm(&self) -> PyResult<f64> {
        self.check()?;
        self.metric(|m| m.whole.min_clearance_mm.unwrap_or(f64::NAN))
    }

    /// Recorded instants with a link in contact with an obstacle.
    #[getter]
    fn contacts(&self) -> PyResult<u64> {
        self.metric(|m| m.whole.contacts as u64)
    }

    /// Recorded instants with a joint at or outside its limits.
    #[getter]
    fn limit_violations(&self) -> PyResult<u64> {
        self.metric(|m| m.limit_violations as u64)
    }

    /// Changes of the IK branch.
    #[getter]
    fn branch_jumps(&self) -> PyResult<u64> {
        self.metric(|m| m.branch_jumps as u64)
    }

    /// Time spent planning, per run [us] (method preparation plus every command).
    #[getter]
    fn plan_time_us(&self) -> f64 {
        self.data.record.plan_time_s * 1e6
    }

    /// Wall time of the run [s].
    #[getter]
    fn wall_time_s(&self) -> f64 {
        self.data.record.wall_time_s
    }

    /// Writes what `harness run --out FOLDER` writes (series.csv, cycles.csv, summary.json)
    /// into `folder`; returns it.
    fn save(&self, py: Python<'_>, folder: PathBuf) -> PyResult<PathBuf> {
        let d = &self.data;
        py.detach(|| harness::run::summary::write_run(&folder, &d.summary, &d.record, d.metrics.as_ref()))
            .map_err(|e| to_py(&e))?;
        Ok(folder)
    }

    /// Pickles as plain data: `cpharness._run_from_state(meta, samples)`.
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<crate::scenario_data::Reduce<'py, (String, Bound<'py, PyBytes>)>> {
        let rebuild = py.import("cpharness")?.getattr("_run_from_state")?;
        let meta = serde_json::to_string(&self.data).map_err(|e| harness_error(e.to_string()))?;
        let rows: Vec<u8> =
            self.data.record.samples.iter().flat_map(|s| s.to_row()).flat_map(f64::to_le_bytes).collect();
        Ok((rebuild, (meta, PyBytes::new(py, &rows))))
    }

    /// Per teaching segment, its statistics as segments.csv has them (a list of dicts, the
    /// first `segment` 1), empty for a failed run.
    #[getter]
    fn segments<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let rows: Vec<serde_json::Value> = self
            .data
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
    /// ...) and `avoiding`, which series.csv has not (1 while an avoidance move is
    /// commanded), every recorded tick. Needs pandas.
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
        let result = match (&self.data.record.error, &self.data.metrics) {
            (Some(e), _) => format!("failed: {e}"),
            (None, m) => {
                let err_max = m.as_ref().map_or(f64::NAN, |m| m.whole.err_max_mm);
                format!("{}, err_max {err_max:.3} mm", self.status())
            }
        };
        // The plant names the mode too (`kinematic`, `physics-impedance`).
        format!("<Run {}: {result}>", self.describe())
    }
}
