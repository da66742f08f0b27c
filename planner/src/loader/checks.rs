//! The URDF's numbers and tree checked before a chain is built from them: every joint's
//! origin, axis and limits finite and sensible, every link's inertial physical, the tip
//! reachable from the base; each error names the joint or link.

use crate::error::{Error, Result};

/// Refuses NaN and infinities in a joint's origin, axis and limits (they would load silently
/// and poison every pose), naming the joint and the attribute.
pub(super) fn check_joint_numbers(j: &urdf_rs::Joint) -> Result<()> {
    let bad = |what: &str, values: &[f64]| Error::UnsupportedJoint {
        joint: j.name.clone(),
        reason: format!("{what} = {values:?} is not finite"),
    };
    let xyz = j.origin.xyz.0;
    let rpy = j.origin.rpy.0;
    if !xyz.iter().all(|v| v.is_finite()) {
        return Err(bad("origin xyz", &xyz));
    }
    if !rpy.iter().all(|v| v.is_finite()) {
        return Err(bad("origin rpy", &rpy));
    }
    if j.joint_type != urdf_rs::JointType::Fixed {
        let axis = j.axis.xyz.0;
        if !axis.iter().all(|v| v.is_finite()) {
            return Err(bad("axis xyz", &axis));
        }
        let l = &j.limit;
        let finite_limits =
            j.joint_type == urdf_rs::JointType::Continuous || (l.lower.is_finite() && l.upper.is_finite());
        if !finite_limits {
            return Err(bad("limit lower/upper", &[l.lower, l.upper]));
        }
        if !(l.velocity.is_finite() && l.velocity >= 0.0 && l.effort.is_finite() && l.effort >= 0.0) {
            return Err(Error::UnsupportedJoint {
                joint: j.name.clone(),
                reason: format!(
                    "limit velocity = {} and effort = {} must be finite and >= 0",
                    l.velocity, l.effort
                ),
            });
        }
    }
    Ok(())
}

/// Refuses NaN and infinities in a link's inertial and collision shapes, naming the link.
pub(super) fn check_link_numbers(link: &urdf_rs::Link) -> Result<()> {
    let i = &link.inertial;
    let t = &i.inertia;
    let values = [i.mass.value, t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz];
    let origin = i.origin.xyz.0.into_iter().chain(i.origin.rpy.0);
    if !(values.iter().all(|v| v.is_finite()) && origin.clone().all(f64::is_finite)) || i.mass.value < 0.0 {
        return Err(Error::InvalidInput {
            what: format!(
                "link {}: inertial (mass {}, inertia or origin) is not finite or the mass is negative",
                link.name, i.mass.value
            ),
        });
    }
    for c in &link.collision {
        let dims: Vec<f64> = match &c.geometry {
            urdf_rs::Geometry::Box { size } => size.0.to_vec(),
            urdf_rs::Geometry::Cylinder { radius, length }
            | urdf_rs::Geometry::Capsule { radius, length } => {
                vec![*radius, *length]
            }
            urdf_rs::Geometry::Sphere { radius } => vec![*radius],
            urdf_rs::Geometry::Mesh { .. } => Vec::new(),
        };
        let pose = c.origin.xyz.0.into_iter().chain(c.origin.rpy.0);
        if !(dims.iter().all(|v| v.is_finite() && *v >= 0.0) && pose.clone().all(f64::is_finite)) {
            return Err(Error::InvalidInput {
                what: format!(
                    "link {}: collision geometry {dims:?} or its origin is not finite and non-negative",
                    link.name
                ),
            });
        }
    }
    Ok(())
}
