//! `harness robot | fk | ik`: the planner's model and kinematics on the command line.

use anyhow::{Context, anyhow, bail};
use nalgebra::{Matrix3, Rotation3, Translation3};
use planner::redundancy::{PsiSearch, Solution};
use planner::{Branch, DOF, JointVector, Model, PlaneRoll, Pose};
use serde_json::{Value, json};

/// Description of the robot: joints, configuration planes, redundancy joint.
pub fn robot(model: &Model) -> Value {
    let names: Vec<&str> = model.joints().iter().map(|j| j.name.as_str()).collect();
    let planes: Vec<Value> = model
        .planes()
        .iter()
        .map(|p| {
            let mut joints = Vec::new();
            let roll = match p.roll {
                PlaneRoll::Joint(j) => {
                    joints.push(names[j]);
                    json!({ "joint": names[j] })
                }
                PlaneRoll::FixedTwist { angle_rad } => {
                    json!({ "fixed_twist_deg": angle_rad.to_degrees() })
                }
            };
            joints.extend(p.elements.iter().map(|e| names[e.joint]));
            json!({
                "joints": joints,
                "kind": if p.is_virtual() { "virtual" } else { "real" },
                "roll": roll,
                "bias_m": p.bias_m(),
            })
        })
        .collect();
    let limits: Vec<Value> = model
        .joints()
        .iter()
        .map(|j| {
            json!({
                "name": j.name,
                "lower_rad": j.limits.lower,
                "upper_rad": j.limits.upper,
                "velocity_rad_s": j.limits.velocity,
                "effort_nm": j.limits.effort,
            })
        })
        .collect();
    json!({
        "robot": model.name(),
        "joints": names,
        "planes": planes,
        "redundancy_joint": names[model.redundancy_joint()],
        "tip_link": model.chain().tip_link,
        "link_radius_m": model.link_radius_m(),
        "limits": limits,
    })
}

/// Parses exactly `n` comma-separated values given to `flag`.
fn exactly<const N: usize>(flag: &str, values: &[f64]) -> anyhow::Result<[f64; N]> {
    let arr: [f64; N] = values
        .try_into()
        .map_err(|_| anyhow!("{flag} needs {N} comma-separated values, got {}", values.len()))?;
    if let Some(v) = arr.iter().find(|v| !v.is_finite()) {
        bail!("{flag}: {v} is not a finite number");
    }
    Ok(arr)
}

/// Tip pose for the joint values `q`.
///
/// # Errors
/// When `q` does not have one finite value per joint.
pub fn fk(model: &Model, q: &[f64]) -> anyhow::Result<Value> {
    let q = JointVector::from(exactly::<DOF>("--q", q)?);
    let pose = model.fk(&q);
    let r = pose.rotation.matrix();
    Ok(json!({
        "position_m": [pose.translation.x, pose.translation.y, pose.translation.z],
        "rotation": (0..3).map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]).collect::<Vec<_>>(),
    }))
}

/// Builds a pose from a position and a row-major rotation matrix, checking orthonormality.
///
/// # Errors
/// Wrong value counts, non-finite values, or a rotation that is not orthonormal (1e-6).
pub fn pose_from_args(position: &[f64], rotation: &[f64]) -> anyhow::Result<Pose> {
    let p = exactly::<3>("--position", position)?;
    let r = exactly::<9>("--rotation", rotation)?;
    let m = Matrix3::from_row_slice(&r);
    let defect = (m.transpose() * m - Matrix3::identity()).amax();
    if defect > 1e-6 || m.determinant() < 0.0 {
        bail!(
            "--rotation is not a proper rotation matrix (|R^T R - I| = {defect:.2e}, det = {:.6})",
            m.determinant()
        );
    }
    Ok(Pose::from_parts(Translation3::new(p[0], p[1], p[2]), Rotation3::from_matrix_unchecked(m)))
}

fn solution_json(model: &Model, s: &Solution) -> Value {
    json!({
        "q": s.q.as_slice(),
        "psi": s.psi,
        "branch": s.branch.to_string(),
        "limit_margin_rad": model.limit_margin(&s.q),
    })
}

/// IK solutions for `pose`: with `psi`, at that psi (the branch farthest from the limits, or
/// every branch with `all`); without, per branch the psi farthest from the limits (the best
/// branch, or every branch with `all`).
///
/// # Errors
/// When no branch reaches the pose: the message of the first branch's failure.
pub fn ik(model: &Model, pose: &Pose, psi: Option<f64>, all: bool) -> anyhow::Result<Value> {
    let mut solutions: Vec<Solution> = Vec::new();
    let mut first_error = None;
    match psi {
        Some(psi) => {
            for (branch, result) in model.ik_branches(pose, psi)? {
                match result {
                    Ok(q) => solutions.push(Solution { q, psi, branch }),
                    Err(e) => {
                        first_error.get_or_insert(format!("{branch}: {e}"));
                    }
                }
            }
        }
        None => {
            for branch in Branch::ALL {
                match model.ik_best_psi(pose, branch, PsiSearch::default()) {
                    Ok(s) => solutions.push(s),
                    Err(e) => {
                        first_error.get_or_insert(format!("{branch}: {e}"));
                    }
                }
            }
        }
    }
    if solutions.is_empty() {
        return Err(anyhow!(first_error.unwrap_or_default())).context("no IK solution");
    }
    if !all {
        let best = solutions
            .iter()
            .copied()
            .max_by(|a, b| model.limit_margin(&a.q).total_cmp(&model.limit_margin(&b.q)))
            .expect("not empty");
        solutions = vec![best];
    }
    Ok(json!({ "solutions": solutions.iter().map(|s| solution_json(model, s)).collect::<Vec<_>>() }))
}
