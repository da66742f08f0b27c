//! `harness fk`: the tip pose for joint values.

use planner::{DOF, JointVector, Model};
use serde_json::{Value, json};

use super::args::exactly;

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
