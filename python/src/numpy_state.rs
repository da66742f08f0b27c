//! The planner state as numpy arrays, filled in place: what an in-process planner's `step`
//! gets unless it asks for the protocol's lists (`state_format = "lists"`, which
//! `harness_client.Planner` says, so that a planner written for the pipe runs unchanged).
//!
//! One dict, made once per run, with the protocol's keys: `q_rad` and `qdot_rad_s` (7,),
//! `tool` and `target` as `{"position_m": (3,), "rotation": (3, 3)}`, `target_twist` as
//! `{"linear_m_s": (3,), "angular_rad_s": (3,)}`, `jacobian` (6, 7), `t_s`, `tick`,
//! `clearance_m` (a float or None), `proximity` as the protocol's list of pairs (each a dict
//! with `body`, `link`, `obstacle`, `distance_m`, and `point_m` and `normal` as (3,) arrays),
//! and `proximity_arrays`, the same pairs as arrays (`body` (n,) int, `distance_m` (n,),
//! `point_m` and `normal` (n, 3), `link` and `obstacle` lists of names).
//! Every array is a view of one buffer that the harness overwrites at every tick: the same
//! objects every call, valid until the next (copy what is kept). That is what makes a tick
//! cheap: no Python object is made for the fixed part of the state.

use harness::external::protocol::{PoseMsg, ProximityMsg, State};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PySlice};

/// Where each part of the state sits in the buffer, and its shape.
const PARTS: [(&str, usize, &[usize]); 9] = [
    ("q_rad", 0, &[7]),
    ("qdot_rad_s", 7, &[7]),
    ("tool.position_m", 14, &[3]),
    ("tool.rotation", 17, &[3, 3]),
    ("target.position_m", 26, &[3]),
    ("target.rotation", 29, &[3, 3]),
    ("target_twist.linear_m_s", 38, &[3]),
    ("target_twist.angular_rad_s", 41, &[3]),
    ("jacobian", 44, &[6, 7]),
];

/// Numbers in the buffer.
const LEN: usize = 86;

/// The state dict and the buffer behind its arrays.
#[derive(Debug)]
pub struct NumpyState {
    dict: Py<PyDict>,
    buffer: Py<PyArray1<f64>>,
    /// `proximity_arrays` when no pair is near: made once.
    no_pairs: Py<PyDict>,
    /// `proximity` when no pair is near: made once.
    no_pair_list: Py<PyList>,
}

/// The protocol's list of pairs, the points and normals as arrays.
fn proximity_list<'py>(py: Python<'py>, pairs: &[ProximityMsg]) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for p in pairs {
        let d = PyDict::new(py);
        d.set_item("body", p.body)?;
        d.set_item("link", p.link.clone())?;
        d.set_item("obstacle", &p.obstacle)?;
        d.set_item("distance_m", p.distance_m)?;
        d.set_item("point_m", PyArray1::from_slice(py, &p.point_m))?;
        d.set_item("normal", PyArray1::from_slice(py, &p.normal))?;
        list.append(d)?;
    }
    Ok(list)
}

fn proximity_dict<'py>(py: Python<'py>, pairs: &[ProximityMsg]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let n = pairs.len();
    let xyz = |f: fn(&ProximityMsg) -> [f64; 3]| -> PyResult<Bound<'py, PyArray2<f64>>> {
        if n == 0 {
            return Ok(PyArray2::zeros(py, [0, 3], false));
        }
        let rows: Vec<Vec<f64>> = pairs.iter().map(|p| f(p).to_vec()).collect();
        Ok(PyArray2::from_vec2(py, &rows)?)
    };
    d.set_item("body", PyArray1::from_iter(py, pairs.iter().map(|p| p.body as i64)))?;
    d.set_item("distance_m", PyArray1::from_iter(py, pairs.iter().map(|p| p.distance_m)))?;
    d.set_item("point_m", xyz(|p| p.point_m)?)?;
    d.set_item("normal", xyz(|p| p.normal)?)?;
    d.set_item("link", PyList::new(py, pairs.iter().map(|p| p.link.clone()))?)?;
    d.set_item("obstacle", PyList::new(py, pairs.iter().map(|p| p.obstacle.clone()))?)?;
    Ok(d)
}

impl NumpyState {
    /// The dict and its arrays, zeroed.
    ///
    /// # Errors
    /// numpy could not make them.
    pub fn new(py: Python<'_>) -> PyResult<Self> {
        let buffer = PyArray1::<f64>::zeros(py, LEN, false);
        let dict = PyDict::new(py);
        dict.set_item("type", "state")?;
        for (name, at, shape) in PARTS {
            let size: usize = shape.iter().product();
            let slice = PySlice::new(py, at as isize, (at + size) as isize, 1);
            let view = buffer.as_any().get_item(slice)?.call_method1("reshape", (shape.to_vec(),))?;
            match name.split_once('.') {
                Some((outer, inner)) => {
                    let table = match dict.get_item(outer)? {
                        Some(t) => t.cast_into::<PyDict>()?,
                        None => {
                            let t = PyDict::new(py);
                            dict.set_item(outer, &t)?;
                            t
                        }
                    };
                    table.set_item(inner, view)?;
                }
                None => dict.set_item(name, view)?,
            }
        }
        let no_pairs = proximity_dict(py, &[])?;
        let no_pair_list = PyList::empty(py);
        dict.set_item("proximity", &no_pair_list)?;
        dict.set_item("proximity_arrays", &no_pairs)?;
        dict.set_item("clearance_m", py.None())?;
        Ok(Self {
            dict: dict.unbind(),
            buffer: buffer.unbind(),
            no_pairs: no_pairs.unbind(),
            no_pair_list: no_pair_list.unbind(),
        })
    }

    /// The dict with `state` written into it.
    ///
    /// # Errors
    /// The buffer is borrowed elsewhere (a planner holding a writable borrow), or a key could
    /// not be set.
    pub fn fill<'py>(&self, py: Python<'py>, state: &State) -> PyResult<Bound<'py, PyDict>> {
        {
            let buffer = self.buffer.bind(py);
            let mut rw = buffer.try_readwrite().map_err(|e| {
                pyo3::exceptions::PyRuntimeError::new_err(format!("the state's buffer is in use: {e}"))
            })?;
            let b = rw.as_slice_mut()?;
            let pose = |b: &mut [f64], at: usize, p: &PoseMsg| {
                b[at..at + 3].copy_from_slice(&p.position_m);
                for (i, row) in p.rotation.iter().enumerate() {
                    b[at + 3 + 3 * i..at + 6 + 3 * i].copy_from_slice(row);
                }
            };
            b[0..7].copy_from_slice(&state.q_rad);
            b[7..14].copy_from_slice(&state.qdot_rad_s);
            pose(b, 14, &state.tool);
            pose(b, 26, &state.target);
            b[38..41].copy_from_slice(&state.target_twist.linear_m_s);
            b[41..44].copy_from_slice(&state.target_twist.angular_rad_s);
            for (r, row) in state.jacobian.iter().enumerate() {
                b[44 + 7 * r..51 + 7 * r].copy_from_slice(row);
            }
        }
        let dict = self.dict.bind(py);
        dict.set_item("t_s", state.t_s)?;
        dict.set_item("tick", state.tick)?;
        dict.set_item("clearance_m", state.clearance_m)?;
        if state.proximity.is_empty() {
            dict.set_item("proximity", self.no_pair_list.bind(py))?;
            dict.set_item("proximity_arrays", self.no_pairs.bind(py))?;
        } else {
            dict.set_item("proximity", proximity_list(py, &state.proximity)?)?;
            dict.set_item("proximity_arrays", proximity_dict(py, &state.proximity)?)?;
        }
        Ok(dict.clone())
    }
}
