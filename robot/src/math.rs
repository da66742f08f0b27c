//! Small rotation helpers shared by kinematics and IK.

use std::f64::consts::PI;

use nalgebra::{Matrix3, Vector3};

use crate::chain::Pose;

/// Rotation matrix about the unit axis `w` by `angle` [rad] (Rodrigues' formula).
#[inline]
pub fn rotation_about(w: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    rotation_about_sc(w, s, c)
}

/// Rotation matrix about the unit axis `w` with the sine `s` and cosine `c` of the angle.
#[inline]
pub fn rotation_about_sc(w: &Vector3<f64>, s: f64, c: f64) -> Matrix3<f64> {
    let t = 1.0 - c;
    let (x, y, z) = (w.x, w.y, w.z);
    Matrix3::new(
        t * x * x + c,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        t * y * y + c,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        t * z * z + c,
    )
}

/// Sine and cosine of every joint value, computed once per configuration.
pub type SinCosTable = [(f64, f64); crate::chain::DOF];

/// The [`SinCosTable`] of `q`.
#[inline]
pub fn sin_cos_table(q: &crate::chain::JointVector) -> SinCosTable {
    std::array::from_fn(|i| q[i].sin_cos())
}

/// `r * Rz(angle)` for the sine `s` and cosine `c` of the angle, on the two affected columns.
#[inline]
pub fn post_rotate_z(r: &mut Matrix3<f64>, s: f64, c: f64) {
    let x = r.column(0).into_owned();
    let y = r.column(1).into_owned();
    r.set_column(0, &(x * c + y * s));
    r.set_column(1, &(y * c - x * s));
}

/// Angle of the rotation `a^T b` [rad], accurate for small angles too.
pub fn rotation_angle_between(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    let d = a.transpose() * b;
    let sin_vec = Vector3::new(d[(2, 1)] - d[(1, 2)], d[(0, 2)] - d[(2, 0)], d[(1, 0)] - d[(0, 1)]);
    let s = 0.5 * sin_vec.norm();
    let c = 0.5 * (d.trace() - 1.0);
    s.atan2(c)
}

/// Orientation error `R_target R_actual^T` as a rotation vector [rad] (axis times angle).
pub fn rotation_error(target: &Pose, actual: &Pose) -> Vector3<f64> {
    let d = target.rotation.matrix() * actual.rotation.matrix().transpose();
    let angle = rotation_angle_between(actual.rotation.matrix(), target.rotation.matrix());
    let axis = Vector3::new(d[(2, 1)] - d[(1, 2)], d[(0, 2)] - d[(2, 0)], d[(1, 0)] - d[(0, 1)]);
    let n = axis.norm();
    if n < 1e-15 { Vector3::zeros() } else { axis * (angle / n) }
}

/// Pose error `[target - actual position; rotation_error]` as one 6-vector (the residual
/// of the Newton-type IK steps).
pub fn pose_error(target: &Pose, actual: &Pose) -> nalgebra::Vector6<f64> {
    let dp = target.translation.vector - actual.translation.vector;
    let dw = rotation_error(target, actual);
    nalgebra::Vector6::new(dp.x, dp.y, dp.z, dw.x, dw.y, dw.z)
}

/// Position [m] and orientation [rad] distance between two poses.
pub fn pose_distance(a: &Pose, b: &Pose) -> (f64, f64) {
    (
        (a.translation.vector - b.translation.vector).norm(),
        rotation_angle_between(a.rotation.matrix(), b.rotation.matrix()),
    )
}

/// `angle + 2 pi k` for the integer k that puts it inside `[lower, upper]`, preferring the
/// representative nearest to `angle` itself; `None` when no representative fits.
#[inline]
pub fn wrap_into(angle: f64, lower: f64, upper: f64) -> Option<f64> {
    if angle >= lower && angle <= upper {
        return Some(angle);
    }
    let two_pi = 2.0 * PI;
    let k = ((lower - angle) / two_pi).ceil();
    let candidate = angle + k * two_pi;
    (candidate <= upper).then_some(candidate)
}

/// Angle wrapped into (-pi, pi].
#[inline]
pub fn wrap_pi(angle: f64) -> f64 {
    let a = angle.rem_euclid(2.0 * PI);
    if a > PI { a - 2.0 * PI } else { a }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    #[test]
    fn rodrigues_matches_nalgebra() {
        let w = Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8));
        let r = rotation_about(&w, 1.234);
        let expected = Rotation3::from_axis_angle(&w, 1.234);
        assert!((r - expected.matrix()).norm() < 1e-15);
    }

    #[test]
    fn post_rotate_z_matches_product() {
        let r0 = *Rotation3::from_euler_angles(0.1, 0.2, 0.3).matrix();
        let mut r = r0;
        let (s, c) = 0.7f64.sin_cos();
        post_rotate_z(&mut r, s, c);
        let expected = r0 * Rotation3::from_axis_angle(&Vector3::z_axis(), 0.7).matrix();
        assert!((r - expected).norm() < 1e-15);
    }

    #[test]
    fn small_rotation_angles_are_resolved() {
        let a = *Rotation3::from_euler_angles(0.1, 0.2, 0.3).matrix();
        let b = a * Rotation3::from_axis_angle(&Vector3::x_axis(), 1e-11).matrix();
        let angle = rotation_angle_between(&a, &b);
        assert!((angle - 1e-11).abs() < 1e-15, "{angle}");
    }

    #[test]
    fn wrapping_finds_the_representative_inside_limits() {
        assert_eq!(wrap_into(0.5, -1.0, 1.0), Some(0.5));
        let w = wrap_into(-3.0, -0.1, 3.8).unwrap();
        assert!((w - (-3.0 + 2.0 * PI)).abs() < 1e-15);
        assert_eq!(wrap_into(2.0, -1.0, 1.0), None);
        assert!((wrap_pi(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
    }
}
