//! `harness fk`: the tip pose for joint values, in the pose format `harness ik` reads.

use planner::{DOF, JointVector, Model};
use serde_json::{Value, json};

use super::args::exactly;

/// Margin inside a branch for `branch` to be reported (the metrics' branch check uses the
/// same order of magnitude).
const BRANCH_MARGIN: f64 = 1e-3;

/// Tip pose for the joint values `q`, with psi (the redundancy joint's value), the IK branch
/// `q` lies in, `ik --position ... --rotation ... --psi ... --branch ...` arguments that solve
/// back to it, and a warning per joint outside its limits.
///
/// # Errors
/// When `q` does not have one finite value per joint.
pub fn fk(model: &Model, q: &[f64]) -> anyhow::Result<Value> {
    let q = JointVector::from(exactly::<DOF>("--q", q)?);
    let pose = model.fk(&q);
    let r = pose.rotation.matrix();
    let position = [pose.translation.x, pose.translation.y, pose.translation.z];
    let row_major: Vec<f64> = (0..3).flat_map(|i| (0..3).map(move |j| r[(i, j)])).collect();
    let psi = q[model.redundancy_joint()];
    let names: Vec<&str> = model.chain().joints.iter().map(|j| j.name.as_str()).collect();
    let warnings: Vec<String> = (0..DOF)
        .filter(|&i| !model.limits(i).contains(q[i]))
        .map(|i| {
            let l = model.limits(i);
            format!("{}: {} rad outside its limits [{}, {}]", names[i], q[i], l.lower, l.upper)
        })
        .collect();
    let branch = model.branch_at(&q, BRANCH_MARGIN);
    let list = |v: &[f64]| v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(",");
    Ok(json!({
        "position_m": position,
        "rotation": (0..3).map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]).collect::<Vec<_>>(),
        "rotation_row_major": row_major,
        "psi_rad": psi,
        "redundancy_joint": names[model.redundancy_joint()],
        "branch": branch.map(|b| b.to_string()),
        "ik_args": format!(
            "--position {} --rotation {} --psi {psi:?}{}",
            list(&position),
            list(&row_major),
            branch.map_or_else(String::new, |b| format!(" --branch {b}"))
        ),
        "warnings": warnings,
    }))
}

/// Where the arm stands at `q` in the redundancy's terms: psi (the redundancy joint's value and
/// name), the IK branch `q` lies in (null next to a branch boundary) and the joint values; what
/// `layouts` and `run` print as a run's `start`.
pub fn configuration(model: &Model, q: &JointVector) -> Value {
    json!({
        "psi_rad": q[model.redundancy_joint()],
        "redundancy_joint": model.joints()[model.redundancy_joint()].name,
        "branch": model.branch_at(q, BRANCH_MARGIN).map(|b| b.to_string()),
        "q_rad": q.iter().copied().collect::<Vec<f64>>(),
    })
}

/// The arm as the obstacle checks see it at `q`, in the base frame: every joint's centre and
/// axis, and every link segment (per configuration plane, the capsule axis from one point to
/// the next) with the capsule radius; what `--links` adds to [`fk`], so that an obstacle can be
/// placed against a link without writing forward kinematics by hand.
pub fn links(model: &Model, q: &JointVector) -> Value {
    let mut ws = planner::Kinematics::new(model);
    let kin = model.kinematics(q, &mut ws);
    let names: Vec<&str> = model.chain().joints.iter().map(|j| j.name.as_str()).collect();
    let v = |p: &nalgebra::Vector3<f64>| [p.x, p.y, p.z];
    let joints: Vec<Value> = (0..DOF)
        .map(|i| json!({ "name": names[i], "point_m": v(&kin.joint_points[i]), "axis": v(&kin.joint_axes[i]) }))
        .collect();
    let segments: Vec<Value> = kin
        .plane_points
        .iter()
        .enumerate()
        .flat_map(|(k, pts)| {
            pts.windows(2).map(move |w| {
                json!({ "plane": k + 1, "from_m": v(&w[0]), "to_m": v(&w[1]), "length_m": (w[1] - w[0]).norm() })
            })
        })
        .collect();
    json!({ "link_radius_m": model.link_radius_m(), "joints": joints, "segments": segments })
}

/// Only the `ik` arguments of [`fk`], for `harness ik --robot R $(harness fk --robot R --q ...
/// --ik-args)`.
///
/// # Errors
/// As [`fk`].
pub fn ik_args(model: &Model, q: &[f64]) -> anyhow::Result<String> {
    let out = fk(model, q)?;
    for w in out["warnings"].as_array().into_iter().flatten() {
        eprintln!("harness: warning: {}", w.as_str().unwrap_or_default());
    }
    Ok(out["ik_args"].as_str().unwrap_or_default().to_string())
}
