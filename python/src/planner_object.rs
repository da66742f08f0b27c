//! A Python object as the planner of a run (`Scenario.run(planner=obj)`): the harness's
//! in-process planner (`harness::external::InProcessPlanner`) whose answers come from
//! `obj.reset(hello)`, `obj.step(state)` and `obj.end(end)`, called with the protocol's
//! messages as dicts (exactly what a planner over the pipe parses from its JSON lines).
//!
//! What may come back, in the protocol's terms: from `reset`, nothing (servo mode), a `ready`
//! dict (`"type"` may be left out) or a `trajectory` dict (plan mode); an object with
//! `mode = "plan"` and `plan(hello)` (`clients/python/harness_client.py`'s `Planner`) is asked
//! `plan(hello)` for its trajectory after `reset`, and names itself in `name`;
//! from `step`, the seven joint velocities (a list, a tuple, a numpy array) or a `command`
//! dict (`{"qdot_rad_s": [...], "labels": {...}}`). Everything is checked by the session as
//! a pipe planner's answer is; an exception becomes the run's error, naming the planner, the
//! exception and where it was raised.

use harness::external::InProcessPlanner;
use harness::external::protocol::{CommandMsg, FromPlanner, PlannerMode, Ready, ToPlanner};
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::numpy_state::NumpyState;

/// A Python planner object and its name (its class's).
pub struct PyPlanner {
    object: Py<PyAny>,
    name: String,
    /// `mode = "plan"` with `plan(hello)`: harness_client's plan-mode `Planner`.
    plans: bool,
    /// The state as numpy arrays filled in place (`None`: as the protocol's lists, for a
    /// planner that says `state_format = "lists"`).
    numpy: Option<NumpyState>,
}

impl std::fmt::Debug for PyPlanner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PyPlanner").field("name", &self.name).finish()
    }
}

impl PyPlanner {
    /// Wraps `object`, which must have a `step` method.
    ///
    /// # Errors
    /// `TypeError` when it has none.
    pub fn new(object: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(class) = object.cast::<pyo3::types::PyType>() {
            let name = class.name().map_or_else(|_| "?".to_string(), |n| n.to_string());
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "planner=: pass an instance ({name}()), not the class {name}"
            )));
        }
        // clients/python/harness_client.py's `Planner` names itself in `name`; any other
        // object by its class.
        let name = match object.getattr("name").and_then(|n| n.extract::<String>()) {
            Ok(n) if !n.is_empty() => n,
            _ => object.get_type().name().map_or_else(|_| "planner".to_string(), |n| n.to_string()),
        };
        let plans = object.getattr("mode").and_then(|m| m.extract::<String>()).is_ok_and(|m| m == "plan");
        if plans && !object.hasattr("plan")? {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "planner=: {name} says mode = \"plan\" but has no plan(hello) method"
            )));
        }
        if !plans && !object.hasattr("step")? {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "planner=: a {name} has no step(state) method (a planner has step(state) returning the joint velocities, and may have reset(hello) and end(end))"
            )));
        }
        let format = match object.getattr("state_format") {
            Ok(f) => f.extract::<String>().map_err(|_| {
                pyo3::exceptions::PyTypeError::new_err(format!(
                    "planner=: {name}.state_format must be \"numpy\" or \"lists\""
                ))
            })?,
            Err(_) => "numpy".to_string(),
        };
        let numpy = match format.as_str() {
            "numpy" => Some(NumpyState::new(object.py())?),
            "lists" => None,
            other => {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "planner=: {name}.state_format is {other:?}; \"numpy\" (arrays filled in place) or \"lists\" (the protocol's lists)"
                )));
            }
        };
        Ok(Self { object: object.clone().unbind(), name, plans, numpy })
    }
}

/// `raised ValueError: bad (planners.py:12 in step)`.
fn raised(py: Python<'_>, e: &PyErr) -> String {
    let kind = e.get_type(py).qualname().map_or_else(|_| "an exception".to_string(), |n| n.to_string());
    let value = e.value(py).str().map_or_else(|_| String::new(), |s| s.to_string());
    let at = e
        .traceback(py)
        .and_then(|tb| tb.format().ok())
        .and_then(|text| {
            text.lines().rev().find(|l| l.trim_start().starts_with("File ")).map(|l| l.trim().to_string())
        })
        .map_or_else(String::new, |l| format!(" ({l})"));
    if value.is_empty() { format!("raised {kind}{at}") } else { format!("raised {kind}: {value}{at}") }
}

/// `v` with numpy arrays and scalars as Python lists and numbers (`.tolist()`), in dicts, lists
/// and tuples too: a command dict may hold what the numpy state computed.
fn plain<'py>(v: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let py = v.py();
    if let Ok(d) = v.cast::<PyDict>() {
        let out = PyDict::new(py);
        for (k, x) in d.iter() {
            out.set_item(k, plain(&x)?)?;
        }
        return Ok(out.into_any());
    }
    if v.is_instance_of::<pyo3::types::PyList>() || v.is_instance_of::<pyo3::types::PyTuple>() {
        let items = v.try_iter()?.map(|x| plain(&x?)).collect::<PyResult<Vec<_>>>()?;
        return Ok(pyo3::types::PyList::new(py, items)?.into_any());
    }
    let numpy = v.get_type().module().is_ok_and(|m| m == "numpy");
    if numpy && v.hasattr("tolist")? { v.call_method0("tolist") } else { Ok(v.clone()) }
}

/// A dict answer as the protocol's message, `kind` where it leaves out `"type"`.
fn message(answer: &Bound<'_, PyAny>, kind: &str) -> Result<FromPlanner, String> {
    let text = |e: PyErr| e.to_string();
    let plain = plain(answer).map_err(text)?;
    let dict = plain.cast::<PyDict>().map_err(|e| e.to_string())?.copy().map_err(text)?;
    if !dict.contains("type").map_err(text)? {
        dict.set_item("type", kind).map_err(text)?;
    }
    // pythonize words a serde error as an exception (`Exception: unknown variant ...`).
    pythonize::depythonize(dict.as_any())
        .map_err(|e| e.to_string().trim_start_matches("Exception: ").to_string())
}

fn type_name(v: &Bound<'_, PyAny>) -> String {
    v.get_type().qualname().map_or_else(|_| "?".to_string(), |n| n.to_string())
}

impl PyPlanner {
    fn ready(&self, answer: &Bound<'_, PyAny>) -> Result<Vec<FromPlanner>, String> {
        if answer.is_none() {
            return Ok(vec![FromPlanner::Ready(Ready {
                name: self.name.clone(),
                version: None,
                mode: PlannerMode::Servo,
            })]);
        }
        if !answer.is_instance_of::<PyDict>() {
            return Err(format!(
                "reset returned a {}; expected None, a ready dict or a trajectory dict",
                type_name(answer)
            ));
        }
        let dict = answer.cast::<PyDict>().map_err(|e| e.to_string())?;
        let is_trajectory = dict.contains("t_s").unwrap_or(false)
            || dict
                .get_item("type")
                .ok()
                .flatten()
                .is_some_and(|t| t.extract::<String>().is_ok_and(|t| t == "trajectory"));
        if is_trajectory {
            let t = message(answer, "trajectory").map_err(|e| format!("its trajectory from reset: {e}"))?;
            let ready = Ready { name: self.name.clone(), version: None, mode: PlannerMode::Plan };
            return Ok(vec![FromPlanner::Ready(ready), t]);
        }
        let with_name = dict.copy().map_err(|e| e.to_string())?;
        if !with_name.contains("name").unwrap_or(true) {
            with_name.set_item("name", &self.name).map_err(|e| e.to_string())?;
        }
        if !with_name.contains("mode").unwrap_or(true) {
            with_name.set_item("mode", "servo").map_err(|e| e.to_string())?;
        }
        message(with_name.as_any(), "ready")
            .map(|m| vec![m])
            .map_err(|e| format!("its ready from reset: {e}"))
    }

    fn command(&self, answer: &Bound<'_, PyAny>) -> Result<Vec<FromPlanner>, String> {
        if answer.is_instance_of::<PyDict>() {
            return message(answer, "command")
                .map(|m| vec![m])
                .map_err(|e| format!("its command from step: {e}"));
        }
        if answer.is_instance_of::<PyString>() {
            return Err("step returned a str; expected the 7 joint velocities or a command dict".into());
        }
        let qdot_rad_s = match answer.cast::<PyArrayDyn<f64>>() {
            Ok(a) => {
                let shape = a.shape().to_vec();
                // (7,), and the column or row vectors (7, 1) and (1, 7) of linear algebra.
                if shape.iter().filter(|&&d| d != 1).count() > 1 || shape.len() > 2 {
                    let dims: Vec<String> = shape.iter().map(ToString::to_string).collect();
                    return Err(format!(
                        "step returned a numpy array of shape ({}); expected the 7 joint velocities [rad/s] (shape (7,))",
                        dims.join(", ")
                    ));
                }
                a.to_vec().unwrap_or_else(|_| a.to_owned_array().iter().copied().collect())
            }
            Err(_) => answer.extract::<Vec<f64>>().map_err(|_| {
                format!(
                    "step returned a {}; expected the 7 joint velocities [rad/s] (a list, a tuple or a numpy array) or a command dict",
                    type_name(answer)
                )
            })?,
        };
        Ok(vec![FromPlanner::Command(CommandMsg { qdot_rad_s, labels: Default::default() })])
    }
}

impl InProcessPlanner for PyPlanner {
    fn describe(&self) -> String {
        format!("in-process planner `{}` (a Python object)", self.name)
    }

    fn answer(&mut self, msg: &ToPlanner<'_>) -> Result<Vec<FromPlanner>, String> {
        Python::attach(|py| {
            let object = self.object.bind(py);
            let value = match (msg, &self.numpy) {
                (ToPlanner::State(state), Some(numpy)) => {
                    numpy.fill(py, state).map_err(|e| e.to_string())?.into_any()
                }
                _ => pythonize::pythonize(py, msg).map_err(|e| e.to_string())?,
            };
            let call =
                |method: &str| object.call_method1(method, (value.clone(),)).map_err(|e| raised(py, &e));
            match msg {
                ToPlanner::Hello(_) => {
                    let answer = if object.hasattr("reset").unwrap_or(false) {
                        call("reset")?
                    } else {
                        py.None().into_bound(py)
                    };
                    // harness_client's plan-mode `Planner`: reset(hello), then plan(hello).
                    if self.plans && answer.is_none() {
                        let trajectory = call("plan")?;
                        if !trajectory.is_instance_of::<PyDict>() {
                            return Err(format!(
                                "plan returned a {}; expected a trajectory dict",
                                type_name(&trajectory)
                            ));
                        }
                        return self.ready(&trajectory);
                    }
                    self.ready(&answer)
                }
                ToPlanner::State(_) => {
                    let answer = call("step")?;
                    self.command(&answer)
                }
                ToPlanner::End(_) => {
                    if object.hasattr("end").unwrap_or(false) {
                        call("end")?;
                    }
                    Ok(Vec::new())
                }
            }
        })
    }
}
