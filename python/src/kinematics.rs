//! `robot`, `fk` and `ik`: what `harness robot`, `harness fk` and `harness ik` print, as dicts.

use std::path::PathBuf;

use harness::commands;
use pyo3::prelude::*;

use crate::errors::{harness_error, to_py};

fn load(urdf: PathBuf) -> PyResult<planner::Model> {
    commands::load_robot(&urdf).map_err(|e| to_py(&e))
}

fn value<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(pythonize::pythonize(py, v)?)
}

/// The robot of a URDF as the planner sees it (`harness robot --robot URDF [--package-path P]
/// [--srdf S]`): joints, limits, the redundancy joint, the IK kind, the drive gains, the tip,
/// and its collision geometry (`collision`: shapes, mesh files, allowed pairs, capsule
/// coverage; `{"error": ...}` when the meshes cannot be found); its settings file
/// (`<name>.toml` beside the URDF) is read when there is one, inferred when not.
///
/// Raises FileNotFoundError or HarnessError with the CLI's message.
#[pyfunction]
#[pyo3(signature = (urdf, *, package_paths = Vec::new(), srdf = None))]
pub fn robot(
    py: Python<'_>,
    urdf: PathBuf,
    package_paths: Vec<PathBuf>,
    srdf: Option<PathBuf>,
) -> PyResult<Bound<'_, PyAny>> {
    let mut model = load(urdf.clone())?;
    let geometry = commands::collision::load(&urdf, &mut model, &package_paths, srdf.as_deref(), None);
    let (description, _) = commands::collision::robot_with_collision(&model, &geometry);
    value(py, &description)
}

/// Forward kinematics (`harness fk`): the tip pose for joint values `q` [rad] (7 of them), its
/// psi and IK branch; with `links=True`, every joint's centre and axis and every link segment
/// as the obstacle checks see them.
#[pyfunction]
#[pyo3(signature = (urdf, q, *, links = false))]
pub fn fk(py: Python<'_>, urdf: PathBuf, q: Vec<f64>, links: bool) -> PyResult<Bound<'_, PyAny>> {
    let model = load(urdf)?;
    let mut out = commands::fk::fk(&model, &q).map_err(|e| to_py(&e))?;
    if links {
        let q = planner::JointVector::from_iterator(q.iter().copied());
        out["links"] = commands::fk::links(&model, &q);
    }
    value(py, &out)
}

/// Inverse kinematics (`harness ik`): joint values reaching the tip `position_m` (x, y, z)
/// with `rotation` (3 x 3, row-major: 9 values or 3 rows), at `psi_rad` or, without it, the
/// psi farthest from the limits; the best branch, every branch with `all=True`, or the branch
/// `branch` (`"s+e-w+"`). Raises HarnessError when no branch reaches the pose.
#[pyfunction]
#[pyo3(signature = (urdf, position_m, rotation, *, psi_rad = None, all = false, branch = None))]
pub fn ik<'py>(
    py: Python<'py>,
    urdf: PathBuf,
    position_m: Vec<f64>,
    rotation: Bound<'py, PyAny>,
    psi_rad: Option<f64>,
    all: bool,
    branch: Option<String>,
) -> PyResult<Bound<'py, PyAny>> {
    let model = load(urdf)?;
    let rotation: Vec<f64> = match rotation.extract::<Vec<Vec<f64>>>() {
        Ok(rows) => rows.into_iter().flatten().collect(),
        Err(_) => rotation.extract::<Vec<f64>>()?,
    };
    let pose = commands::args::pose_from_args(&position_m, &rotation).map_err(|e| to_py(&e))?;
    let branch = branch
        .map(|b| b.parse::<planner::Branch>().map_err(|e| harness_error(format!("branch: {e}"))))
        .transpose()?;
    let out = commands::ik::ik(&model, &pose, psi_rad, all, branch).map_err(|e| to_py(&e))?;
    value(py, &out)
}
