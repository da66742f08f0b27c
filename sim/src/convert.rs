//! nalgebra <-> glam at the rapier boundary (the pose types rapier and parry 0.31 use).

use nalgebra::{Quaternion, Translation3, UnitQuaternion, Vector3};
use planner::Pose;
use rapier3d_f64::math::{Pose as RPose, Rotation as RRot, Vector as RVec};

pub(crate) fn vec_to(v: &Vector3<f64>) -> RVec {
    RVec::new(v.x, v.y, v.z)
}

pub(crate) fn vec_from(v: RVec) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

pub(crate) fn pose_to(p: &Pose) -> RPose {
    let q = UnitQuaternion::from_rotation_matrix(&p.rotation);
    RPose::from_parts(vec_to(&p.translation.vector), RRot::from_xyzw(q.i, q.j, q.k, q.w))
}

pub(crate) fn pose_from(p: &RPose) -> Pose {
    let q = UnitQuaternion::from_quaternion(Quaternion::new(
        p.rotation.w,
        p.rotation.x,
        p.rotation.y,
        p.rotation.z,
    ));
    Pose::from_parts(Translation3::from(vec_from(p.translation)), q.to_rotation_matrix())
}
