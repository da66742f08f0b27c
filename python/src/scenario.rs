//! `load` and `Scenario`: a scenario file loaded and validated as `harness` loads it, what is
//! in it (robot, task, layouts with their classes and (t, psi) maps, methods, axes,
//! tunables), and `Scenario.run`, which is `harness run` in memory.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};

use harness::commands::run::{RunRequest, execute};
use harness::external::{ExternalSpec, InProcessPlanner};
use harness::scenario::Scenario as Loaded;
use numpy::PyArray1;
use numpy::ndarray::Array2;
use planner::feasibility::Cell;
use planner::methods::{MethodKind, ViaRule};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::json;

use crate::errors::{harness_error, to_py};
use crate::interrupt::interruptible;
use crate::planner_object::PyPlanner;
use crate::run::{Asked, Run};
use crate::scenario_data as data;

/// A scenario file, loaded and validated (errors name the file, the line and the key).
#[pyclass(module = "cpharness", frozen)]
pub struct Scenario {
    inner: Arc<Loaded>,
}

impl std::fmt::Debug for Scenario {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scenario").field("path", &self.inner.path).finish()
    }
}

/// Loads the scenario file at `path` as `harness` does. Raises FileNotFoundError (a missing
/// file, or a URDF it names) or HarnessError, with the CLI's message.
#[pyfunction]
pub fn load(py: Python<'_>, path: PathBuf) -> PyResult<Scenario> {
    let loaded = py.detach(|| Loaded::load(&path)).map_err(|e| to_py(&e))?;
    Ok(Scenario { inner: Arc::new(loaded) })
}

/// A scenario from TOML text, its relative paths from `base_dir` (default: the working
/// folder); errors as a file's, naming `<string>` and the line.
#[pyfunction]
#[pyo3(signature = (toml_text, *, base_dir = None))]
pub fn loads(py: Python<'_>, toml_text: &str, base_dir: Option<PathBuf>) -> PyResult<Scenario> {
    let dir = data::base_dir(base_dir)?;
    Ok(Scenario { inner: data::from_text(py, toml_text, &dir, "<string>", true)? })
}

/// A scenario from its pickled state (`cpharness._scenario_from_state`).
#[pyfunction]
pub fn scenario_from_state(
    py: Python<'_>,
    text: &str,
    dir: PathBuf,
    label: &str,
    lines: bool,
) -> PyResult<Scenario> {
    Ok(Scenario { inner: data::from_text(py, text, &dir, label, lines)? })
}

/// `[x, y, z]` of a Python sequence, the argument named when it is not.
fn xyz(name: &str, v: &Bound<'_, PyAny>) -> PyResult<[f64; 3]> {
    let values: Vec<f64> = v.extract().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(format!(
            "{name}: three numbers [x, y, z], not a {}",
            v.get_type().qualname().map(|n| n.to_string()).unwrap_or_default()
        ))
    })?;
    values.try_into().map_err(|v: Vec<f64>| {
        pyo3::exceptions::PyValueError::new_err(format!("{name}: three numbers [x, y, z], got {}", v.len()))
    })
}

fn to_dict<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(pythonize::pythonize(py, v)?)
}

/// The in-process planner `planner` runs as `method` (`ext:NAME`): the scenario's
/// `[external.NAME]` when it has one (its tick, tunables, params and mode, not its command),
/// else a spec of its own; `proximity_m` and `params` given override either.
fn in_process_spec(
    sc: &Loaded,
    method: MethodKind,
    (proximity_m, timeout_s): (Option<f64>, Option<f64>),
    params: Option<serde_json::Value>,
) -> anyhow::Result<ExternalSpec> {
    let MethodKind::External(name) = method else {
        anyhow::bail!(
            "planner=: it runs as an external method (ext:NAME, default ext:python), not as {method}"
        );
    };
    let mut spec = match sc.external_of(method) {
        Some(s) => s.clone(),
        None => ExternalSpec::in_process(name.short(), 0.0, json!({}))?,
    };
    if let Some(p) = proximity_m {
        spec.proximity_m =
            harness::external::spec::check_proximity(p).map_err(|e| anyhow::anyhow!("proximity_m: {e}"))?;
    }
    if let Some(p) = params {
        spec.params = p;
    }
    if let Some(t) = timeout_s {
        if !(t > 0.0 && t.is_finite()) {
            anyhow::bail!("timeout_s: the longest a call of the planner may take [s], > 0; got {t}");
        }
        spec.timeout_s = t;
        spec.plan_timeout_s = t;
    }
    Ok(spec)
}

/// The labels of one of a scenario's axes (`[method]`, `[sim]`, `[task]` combinations).
fn labels<T>(axis: Vec<(harness::scenario::Variant, T)>) -> Vec<String> {
    axis.into_iter().map(|(l, _)| l.label()).collect()
}

#[pymethods]
impl Scenario {
    /// The scenario's name (the file stem unless it says).
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The file.
    #[getter]
    fn path(&self) -> PathBuf {
        self.inner.path.clone()
    }

    /// The URDF as resolved.
    #[getter]
    fn urdf(&self) -> PathBuf {
        self.inner.urdf.clone()
    }

    /// What loaded but deserves a word, each naming the file, line and key.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings.clone()
    }

    /// The robot as `harness robot` describes it.
    #[getter]
    fn robot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_dict(py, &harness::commands::robot::robot(&self.inner.model))
    }

    /// The task path (at the first speed): its kind, length, centre (the circle's, or the
    /// middle of another path's bounding box), the circle's radius and plane normal (None on
    /// other paths), speed, duration, tool axis, and the teaching points' times.
    #[getter]
    fn task<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let c = &self.inner.task_path;
        let v = self.inner.first_task();
        let centre = c.centre();
        let normal = c.circle().map(|c| {
            let n = c.frame.column(2);
            [n[0], n[1], n[2]]
        });
        to_dict(
            py,
            &json!({
                "path": c.kind(),
                "length_m": c.length_m(),
                "centre_m": [centre.x, centre.y, centre.z],
                "radius_m": c.radius_m(),
                "normal": normal,
                "speed_m_s": c.speed_m_s(),
                "duration_s": c.duration_s(),
                "tool_axis": c.tool_axis_name(),
                "tool_roll_rad": self.inner.file.task.tool_roll_rad.unwrap_or(0.0),
                "teaching_points": v.teaching_points,
                "teaching_times_s": c.teaching_times(v.teaching_points).into_iter().take(v.teaching_points).collect::<Vec<_>>(),
            }),
        )
    }

    /// The task path sampled at `n` instants from start to end (default 200): a dict of
    /// `t_s` (n), `position_m`, `velocity_m_s`, `acceleration_m_s2`, `angular_velocity_rad_s`
    /// (n x 3 each) and `rotation` (n x 3 x 3), as lists numpy takes with `np.asarray`.
    #[pyo3(signature = (n = 200))]
    fn sample_path<'py>(&self, py: Python<'py>, n: usize) -> PyResult<Bound<'py, PyAny>> {
        let c = &self.inner.task_path;
        let n = n.max(2);
        let t: Vec<f64> = (0..n).map(|k| c.duration_s() * k as f64 / (n - 1) as f64).collect();
        let samples: Vec<_> = t.iter().map(|t| c.sample(*t)).collect();
        let v3 = |v: &planner::path::Vector3<f64>| [v.x, v.y, v.z];
        let rot = |s: &planner::path::PathSample| {
            let m = s.pose.rotation.matrix();
            [
                [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
                [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
                [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
            ]
        };
        to_dict(
            py,
            &json!({
                "t_s": t,
                "position_m": samples.iter().map(|s| v3(&s.pose.translation.vector)).collect::<Vec<_>>(),
                "velocity_m_s": samples.iter().map(|s| v3(&s.velocity)).collect::<Vec<_>>(),
                "acceleration_m_s2": samples.iter().map(|s| v3(&s.acceleration)).collect::<Vec<_>>(),
                "angular_velocity_rad_s": samples.iter().map(|s| v3(&s.angular_velocity)).collect::<Vec<_>>(),
                "rotation": samples.iter().map(rot).collect::<Vec<_>>(),
            }),
        )
    }

    /// Every layout's name, fixed and generated (`FAMILY#k`), in the sweep's order.
    #[getter]
    fn layouts(&self) -> Vec<String> {
        self.inner.layout_names()
    }

    /// The methods of `[sweep] methods`.
    #[getter]
    fn methods(&self) -> Vec<&'static str> {
        self.inner.methods().into_iter().map(MethodKind::name).collect()
    }

    /// The step periods T of the sweep [s].
    #[getter]
    fn step_periods_s(&self) -> Vec<f64> {
        self.inner.step_periods_s()
    }

    /// The modes of the sweep (`physics`, `kinematic`).
    #[getter]
    fn modes(&self) -> Vec<&'static str> {
        self.inner.modes().into_iter().map(|m| m.name()).collect()
    }

    /// The sweep's axes: every combination of the `[method]`, `[sim]` and `[task]` lists, as
    /// the labels the tables use (`""` for the one combination of a table without lists).
    #[getter]
    fn axes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_dict(
            py,
            &json!({
                "method": labels(self.inner.method_settings_axis()),
                "sim": labels(self.inner.sim_axis()),
                "task": labels(self.inner.task_axis()),
                "step_period_s": self.inner.step_periods_s(),
                "modes": self.modes(),
                "layouts": self.inner.layout_names(),
                "methods": self.methods(),
            }),
        )
    }

    /// The tunables each method reads: per method, per key, the value of the first `[method]`
    /// combination (`value`), the `default`, the bounds (`min`, `max`, `min_exclusive`, `range`
    /// in words) or `choices`, the `unit` and the `methods` that read it.
    #[getter]
    fn tunables<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let settings = self.inner.method_settings_axis().first().map(|(_, s)| *s).unwrap_or_default();
        let per_method: serde_json::Map<String, serde_json::Value> = self
            .inner
            .methods()
            .into_iter()
            .map(|m| (m.name().to_string(), harness::commands::run::tunable_info(m, &settings)))
            .collect();
        to_dict(py, &serde_json::Value::Object(per_method))
    }

    /// Every layout with its class (free, blocking from where, infeasible and why), the start
    /// the methods take and its obstacles, as `harness layouts` prints it (builds every fixed
    /// layout's map).
    fn describe_layouts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let sc = Arc::clone(&self.inner);
        let v = py.detach(|| harness::commands::layouts::layouts_of(&sc, None)).map_err(|e| to_py(&e))?;
        to_dict(py, &v)
    }

    /// Every distance the verdict checks at the joint values `q` [rad] in `layout` (default:
    /// the first), from the robot's collision geometry, as `harness scene --q` prints it:
    /// `distances` (each moving link to each obstacle part and body link) and `self` (each
    /// pair of moving links not allowed to touch), in metres, negative or zero in contact.
    #[pyo3(signature = (q, *, layout = None))]
    fn distances<'py>(
        &self,
        py: Python<'py>,
        q: Vec<f64>,
        layout: Option<String>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let v = harness::commands::distances::distances_of(&self.inner, layout.as_deref(), &q)
            .map_err(|e| harness_error(format!("{e:#}")))?;
        to_dict(py, &v)
    }

    /// The (t, psi) feasibility map of `layout` (first task, first `[method]` combination's
    /// safety distance): `t_s` (K), `psi_rad` (J), and per IK branch (`"s+e+w+"`, ...) the cells
    /// as a K x J int8 array (`cells`: 0 feasible, 1 not reached from P1, 2 no IK, 3 a joint
    /// limit, 4 an obstacle (the robot's body links among them), 5 two of the arm's own links in contact)
    /// and which joint, obstacle or pair (`cause`, its index, -1 for none); `joint_names`,
    /// `obstacle_names` and `self_pairs` name the indices; `startable` lists the branches with
    /// a feasible psi at P1.
    fn feasibility_map<'py>(&self, py: Python<'py>, layout: &str) -> PyResult<Bound<'py, PyDict>> {
        let sc = &self.inner;
        let settings = sc.method_settings_axis().first().map(|(_, s)| *s).unwrap_or_default();
        let map = py.detach(|| sc.feasibility(layout, &sc.first_task(), &settings)).map_err(|e| to_py(&e))?;
        let out = PyDict::new(py);
        out.set_item("t_s", PyArray1::from_vec(py, map.times_s.clone()))?;
        out.set_item("psi_rad", PyArray1::from_vec(py, map.psi_rad.clone()))?;
        out.set_item("joint_names", map.joint_names.clone())?;
        out.set_item("obstacle_names", map.obstacle_names.clone())?;
        let pairs = sc.model.self_check().map_or(0, |c| c.pairs.len());
        out.set_item(
            "self_pairs",
            (0..pairs).map(|i| map.self_pair_name(u16::try_from(i).unwrap_or(u16::MAX))).collect::<Vec<_>>(),
        )?;
        out.set_item("safety_distance_m", map.safety_distance_m)?;
        let startable = py.detach(|| map.startable());
        out.set_item("startable", startable.iter().map(ToString::to_string).collect::<Vec<_>>())?;
        let branches = PyDict::new(py);
        let (k, j) = (map.times_s.len(), map.psi_rad.len());
        for b in planner::Branch::ALL {
            let (mut cells, mut cause) = (Vec::with_capacity(k * j), Vec::with_capacity(k * j));
            for kk in 0..k {
                for jj in 0..j {
                    let (c, i) = match map.cell(b, kk, jj) {
                        Cell::Feasible => (0i8, -1i16),
                        Cell::Unknown => (1, -1),
                        Cell::NoIk => (2, -1),
                        Cell::Limit(i) => (3, i16::from(i)),
                        Cell::Obstacle(i) => (4, i16::try_from(i).unwrap_or(i16::MAX)),
                        Cell::SelfContact(i) => (5, i16::try_from(i).unwrap_or(i16::MAX)),
                    };
                    cells.push(c);
                    cause.push(i);
                }
            }
            let shape =
                |e: numpy::ndarray::ShapeError| pyo3::exceptions::PyRuntimeError::new_err(e.to_string());
            let entry = PyDict::new(py);
            entry.set_item(
                "cells",
                numpy::PyArray2::from_owned_array(py, Array2::from_shape_vec((k, j), cells).map_err(shape)?),
            )?;
            entry.set_item(
                "cause",
                numpy::PyArray2::from_owned_array(py, Array2::from_shape_vec((k, j), cause).map_err(shape)?),
            )?;
            branches.set_item(b.to_string(), entry)?;
        }
        out.set_item("branches", branches)?;
        Ok(out)
    }

    /// One run, as `harness run SCENARIO --method M --layout L ...` runs it, in memory: the
    /// scenario's first value of everything not given (`run.notes` says which lists it took
    /// the first of). `set` holds tunables on top of `[method]` (`{"compensation_gain": 0.5}`
    /// or `["compensation_gain=0.5"]`, as `--set`).
    ///
    /// `planner`: an object with `step(state)` (and optionally `reset(hello)` and
    /// `end(end)`), given the external protocol's messages in this process (the state as numpy
    /// arrays filled in place, `numpy_state`, or as lists for `state_format = "lists"`); the
    /// run's method is then `ext:python`, or `method="ext:NAME"` (the scenario's
    /// `[external.NAME]` gives its tick, tunables, params and mode, not its command).
    /// `proximity_m`, `params` and `timeout_s` (the longest a call may take; a later answer
    /// fails the run) are `[external.NAME]`'s for such a planner.
    ///
    /// A run that fails is a Run with `status == "failed"` and its `error`; bad input raises
    /// HarnessError; Ctrl-C ends the run and raises KeyboardInterrupt.
    #[pyo3(signature = (*, method = None, layout = None, mode = None, drive = None, step_period_s = None, via = None, set = None, planner = None, proximity_m = None, params = None, timeout_s = None))]
    #[allow(clippy::too_many_arguments)]
    fn run(
        &self,
        py: Python<'_>,
        method: Option<Bound<'_, PyAny>>,
        layout: Option<Bound<'_, PyAny>>,
        mode: Option<Bound<'_, PyAny>>,
        drive: Option<Bound<'_, PyAny>>,
        step_period_s: Option<Bound<'_, PyAny>>,
        via: Option<Bound<'_, PyAny>>,
        set: Option<Bound<'_, PyAny>>,
        planner: Option<Bound<'_, PyAny>>,
        proximity_m: Option<f64>,
        params: Option<Bound<'_, PyAny>>,
        timeout_s: Option<f64>,
    ) -> PyResult<Run> {
        let sc = &self.inner;
        let named = |name: &str, v: Option<Bound<'_, PyAny>>| v.map(|v| text(name, &v)).transpose();
        let (method, layout, mode) =
            (named("method", method)?, named("layout", layout)?, named("mode", mode)?);
        let (drive, via) = (named("drive", drive)?, named("via", via)?);
        let (method, layout, mode) = (method.as_deref(), layout.as_deref(), mode.as_deref());
        let (drive, via) = (drive.as_deref(), via.as_deref());
        let method_kind = match method {
            Some(m) => m.parse::<MethodKind>().map_err(|e| harness_error(format!("method: {e}")))?,
            None if planner.is_some() => {
                MethodKind::External(planner::methods::ExternalName::parse("python").map_err(harness_error)?)
            }
            None => *sc.methods().first().ok_or_else(|| harness_error("the scenario has no methods"))?,
        };
        let layout_given = layout;
        let layout = match layout {
            Some(l) => l.to_string(),
            None => sc
                .layout_names()
                .first()
                .cloned()
                .ok_or_else(|| harness_error("the scenario has no layouts"))?,
        };
        let step_period_s = step_period_s.map(|v| number("step_period_s", &v)).transpose()?;
        let via =
            via.map(|v| v.parse::<ViaRule>().map_err(|e| harness_error(format!("via: {e}")))).transpose()?;
        let set = set_list(set)?;
        let params: Option<serde_json::Value> = params.map(|p| pythonize::depythonize(&p)).transpose()?;
        let object = planner.as_ref().map(PyPlanner::new).transpose()?;
        let spec = match &object {
            Some(_) => Some(
                in_process_spec(sc, method_kind, (proximity_m, timeout_s), params).map_err(|e| to_py(&e))?,
            ),
            None if timeout_s.is_some() || proximity_m.is_some() => {
                return Err(harness_error(
                    "timeout_s= and proximity_m= are a planner='s (an external method's are in its [external.NAME])",
                ));
            }
            None => None,
        };
        let cell: Option<Mutex<PyPlanner>> = object.map(Mutex::new);
        let stop = AtomicBool::new(false);
        let output = {
            let in_process =
                spec.as_ref().zip(cell.as_ref()).map(|(s, c)| (s, c as &Mutex<dyn InProcessPlanner>));
            let request = RunRequest {
                step_period: step_period_s,
                via,
                mode,
                drive,
                set: &set,
                in_process,
                echo_stderr: false,
                stop: Some(&stop),
                ..RunRequest::new(method_kind, &layout)
            };
            interruptible(py, &stop, || execute(sc, &request))?
        };
        let mut output = output.map_err(|e| to_py(&e))?;
        // What the harness's own notes cannot know: the method and layout were not given.
        let defaulted =
            |what: &str, value: &str| format!("no {what}= given: took {value}, the scenario's first");
        if method.is_none() && planner.is_none() {
            output.notes.push(defaulted("method", method_kind.name()));
        }
        if layout_given.is_none() {
            output.notes.push(defaulted("layout", &layout));
        }
        let asked = Asked {
            method: method_kind.name().to_string(),
            layout,
            step_period_s,
            mode: mode.map(str::to_string),
            drive: drive.map(str::to_string),
            via: via.map(|v| v.name().to_string()),
            set,
            in_process: cell.is_some(),
        };
        Ok(Run::new(output, Arc::clone(&self.inner), asked))
    }

    /// A scenario from a dict of its tables (`{"robot": {...}, "task": {...}, "layouts":
    /// {...}}`, as the TOML file has them), its relative paths from `base_dir` (default: the
    /// working folder). The same checks and one-line messages as a file (`<dict>: [task]
    /// p1_m: ...`).
    #[staticmethod]
    #[pyo3(signature = (d, *, base_dir = None))]
    fn from_dict(py: Python<'_>, d: &Bound<'_, PyAny>, base_dir: Option<PathBuf>) -> PyResult<Self> {
        let dir = data::base_dir(base_dir)?;
        let text = data::dict_to_toml(d)?;
        Ok(Self { inner: data::from_text(py, &text, &dir, "<dict>", false)? })
    }

    /// The scenario's tables as a dict, every path absolute (`Scenario.from_dict` of it gives
    /// the same scenario, wherever it is saved).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_dict(py, &data::absolute_json(&self.inner)?)
    }

    /// The scenario as TOML text, every path absolute (write it to a file and `load` it, or
    /// `harness sweep` it).
    fn to_toml(&self) -> PyResult<String> {
        data::absolute_toml(&self.inner)
    }

    /// A new scenario with these tables changed: each keyword is a top-level table (`task`,
    /// `layouts`, `sweep`, `method`, `sim`, `robot`, `external`, `name`, ...), merged key by
    /// key into the scenario's (a nested dict into its table; anything else replaces the
    /// value; None removes the key). `sc.replace(task={"speed_m_s": 0.02})` keeps the
    /// circle's points.
    #[pyo3(signature = (**sections))]
    fn replace(&self, py: Python<'_>, sections: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let patch: serde_json::Value = match sections {
            Some(s) => {
                pythonize::depythonize(s.as_any()).map_err(|e| harness_error(format!("<dict>: {e}")))?
            }
            None => serde_json::json!({}),
        };
        Ok(Self { inner: data::replaced(py, &self.inner, patch)? })
    }

    /// A new scenario with a box added to `layout` (made when missing): `centre_m` and
    /// `size_m` (full edge lengths) [m], `rpy_rad` [rad] (default 0).
    #[pyo3(signature = (layout, *, name, centre_m, size_m, rpy_rad = None))]
    fn with_box(
        &self,
        py: Python<'_>,
        layout: &str,
        name: &str,
        centre_m: &Bound<'_, PyAny>,
        size_m: &Bound<'_, PyAny>,
        rpy_rad: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let rpy = rpy_rad.map(|r| xyz("rpy_rad", r)).transpose()?.unwrap_or([0.0; 3]);
        let entry = serde_json::json!({
            "name": name, "centre_m": xyz("centre_m", centre_m)?, "size_m": xyz("size_m", size_m)?, "rpy_rad": rpy,
        });
        Ok(Self { inner: data::with_obstacle(py, &self.inner, layout, "boxes", entry)? })
    }

    /// A new scenario with a frame added to `layout` (made when missing): the keys of a
    /// `[[layouts.NAME.frames]]` table (`name`, `centre_m`, `rpy_rad`, `outer_width_m`,
    /// `outer_height_m`, `bar_thickness_m`, `depth_m`).
    #[pyo3(signature = (layout, **frame))]
    fn with_frame(&self, py: Python<'_>, layout: &str, frame: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let entry: serde_json::Value = match frame {
            Some(f) => {
                pythonize::depythonize(f.as_any()).map_err(|e| harness_error(format!("<dict>: {e}")))?
            }
            None => serde_json::json!({}),
        };
        Ok(Self { inner: data::with_obstacle(py, &self.inner, layout, "frames", entry)? })
    }

    /// Pickles as its text and folder: `cpharness._scenario_from_state(...)` loads it again.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<data::Reduce<'py, data::SourceState>> {
        let rebuild = py.import("cpharness")?.getattr("_scenario_from_state")?;
        Ok((rebuild, data::state_of(&self.inner.source)))
    }

    fn __repr__(&self) -> String {
        format!(
            "<Scenario {} ({}): {} layouts, methods {}>",
            self.inner.name,
            self.inner.source.shown(),
            self.inner.layout_names().len(),
            self.methods().join(", ")
        )
    }
}

/// A number argument, the argument named when it is not one (`step_period_s="0.5"`).
fn number(name: &str, v: &Bound<'_, PyAny>) -> PyResult<f64> {
    if v.is_instance_of::<pyo3::types::PyString>() || v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{name}: a number [s], not a {} ({})",
            v.get_type().qualname()?,
            v.repr()?
        )));
    }
    v.extract::<f64>().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(format!(
            "{name}: a number, not a {}",
            v.get_type().qualname().map(|n| n.to_string()).unwrap_or_default()
        ))
    })
}

/// `set=` as `KEY=VALUE` strings: a dict of tunables or a list of such strings.
fn set_list(set: Option<Bound<'_, PyAny>>) -> PyResult<Vec<String>> {
    match set {
        None => Ok(Vec::new()),
        Some(s) if s.is_instance_of::<PyDict>() => {
            let d = s.cast::<PyDict>()?;
            d.iter()
                .map(|(k, v)| {
                    let value = if v.is_instance_of::<pyo3::types::PyBool>() {
                        v.extract::<bool>()?.to_string()
                    } else {
                        v.str()?.to_string()
                    };
                    Ok(format!("{}={value}", k.str()?))
                })
                .collect()
        }
        Some(s) if s.is_instance_of::<PyList>() || s.is_instance_of::<pyo3::types::PyTuple>() => s.extract(),
        Some(s) => Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "set=: a dict of tunables or a list of \"KEY=VALUE\", not a {}",
            s.get_type().qualname()?
        ))),
    }
}

/// A text argument, the argument named when it is not one (`layout=1`).
fn text(name: &str, v: &Bound<'_, PyAny>) -> PyResult<String> {
    v.extract::<String>().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(format!(
            "{name}: a str, not a {}",
            v.get_type().qualname().map(|n| n.to_string()).unwrap_or_default()
        ))
    })
}
