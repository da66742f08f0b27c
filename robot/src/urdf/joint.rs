//! One actuated URDF joint read into the chain's terms: its type, axis, position range and
//! dynamics, each refused with the joint's name and the reason when the planner cannot use it.

use nalgebra::{Unit, Vector3};

use crate::chain::{JointDynamics, JointType};
use crate::error::{Error, Result};

/// The chain's type of joint `j`: `None` for a fixed joint (folded into the next origin),
/// an error for the types the planner cannot drive.
pub(super) fn chain_joint_type(j: &urdf_rs::Joint) -> Result<Option<JointType>> {
    match j.joint_type {
        urdf_rs::JointType::Fixed => Ok(None),
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => Ok(Some(JointType::Revolute)),
        urdf_rs::JointType::Prismatic => Ok(Some(JointType::Prismatic)),
        ref other => Err(Error::UnsupportedJoint {
            joint: j.name.clone(),
            reason: format!(
                "type {other:?} in the arm chain; the planner expects revolute (or continuous) joints between base and tip"
            ),
        }),
    }
}

/// Refuses a mimic joint on the chain: the planner commands every arm joint on its own.
pub(super) fn refuse_mimic(j: &urdf_rs::Joint) -> Result<()> {
    if let Some(m) = &j.mimic {
        return Err(Error::UnsupportedJoint {
            joint: j.name.clone(),
            reason: format!(
                "is a mimic joint (follows {}) in the arm chain; the planner expects independent revolute joints",
                m.joint
            ),
        });
    }
    Ok(())
}

/// The unit axis of `j`, refused when it has zero length.
pub(super) fn joint_axis(j: &urdf_rs::Joint) -> Result<Unit<Vector3<f64>>> {
    let axis = Vector3::from(j.axis.xyz.0);
    // Scaled by its largest component first, so that huge values cannot overflow the norm.
    let axis = if axis.amax() > 0.0 { axis / axis.amax() } else { axis };
    let Some(axis) = Unit::try_new(axis, 1e-9) else {
        return Err(Error::UnsupportedJoint { joint: j.name.clone(), reason: "axis has zero length".into() });
    };
    Ok(axis)
}

/// The position range of `j` (unbounded for a continuous joint), refused when inverted.
pub(super) fn joint_range(j: &urdf_rs::Joint) -> Result<(f64, f64)> {
    let (lower, upper) = if j.joint_type == urdf_rs::JointType::Continuous {
        (f64::NEG_INFINITY, f64::INFINITY)
    } else {
        (j.limit.lower, j.limit.upper)
    };
    if !(lower <= upper) {
        return Err(Error::UnsupportedJoint {
            joint: j.name.clone(),
            reason: format!("lower limit {lower} above upper limit {upper}"),
        });
    }
    Ok((lower, upper))
}

/// The damping and friction of `j` (zero when not given), refused when negative or not finite.
pub(super) fn joint_dynamics(j: &urdf_rs::Joint) -> Result<JointDynamics> {
    let dynamics = match &j.dynamics {
        Some(d) => JointDynamics { damping: d.damping, friction: d.friction },
        None => JointDynamics::default(),
    };
    for (what, value) in [("damping", dynamics.damping), ("friction", dynamics.friction)] {
        if !(value >= 0.0 && value.is_finite()) {
            return Err(Error::UnsupportedJoint {
                joint: j.name.clone(),
                reason: format!("<dynamics {what}> must be a finite value >= 0, got {value}"),
            });
        }
    }
    Ok(dynamics)
}
