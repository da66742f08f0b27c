//! Velocity distribution among configuration planes (paper eqs. 23-28, DESIGN 3.6).
//!
//! The end-effector twist is distributed from the last planes back to the first. The three
//! joints whose axes meet in one point T (the spherical wrist of cp7 and the iiwa, the
//! spherical shoulder of the Panda) produce no linear velocity at T, so the linear requirement
//! at T, `v_T = v + w x (T - p_tip)`, belongs to the other planes alone (the paper's velocity
//! carried between planes, eqs. 15-16): a 3x3 solve for the pair and the middle joint, after
//! the redundancy joint's share at the given psi rate. What remains of the angular velocity is
//! the three intersecting joints' part: a second 3x3 solve. Exact: `J qdot = twist`.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use crate::error::{Error, Result};
use crate::model::Model;
use robot::chain::JointVector;

/// Options of [`Model::distribute`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DistributeOptions {
    /// Below this normalised determinant (|det| over the product of the column lengths, in
    /// [0, 1]) a 3x3 block counts as singular and is solved by damped least squares
    /// (default 1e-4).
    pub singular_threshold: f64,
    /// Damping of the damped least squares, relative to the block's largest column
    /// (default 1e-2).
    pub damping: f64,
}

impl Default for DistributeOptions {
    fn default() -> Self {
        Self { singular_threshold: 1e-4, damping: 1e-2 }
    }
}

/// Result of [`Model::distribute`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Distribution {
    /// Joint velocities [rad/s].
    pub qdot: JointVector,
    /// True when a block was singular and the result is damped (then `J qdot` only
    /// approximates the twist).
    pub singular: bool,
    /// Smaller normalised determinant of the two blocks, in [0, 1].
    pub conditioning: f64,
}

/// Normalised determinant of a 6x6 block: |det| over the product of its column lengths.
fn kappa6(a: &Matrix6<f64>) -> f64 {
    let norms: f64 = a.column_iter().map(|c| c.norm()).product();
    if norms > 0.0 { (a.determinant().abs() / norms).min(1.0) } else { 0.0 }
}

/// Columns: the angular velocity of each joint in `joints` per unit rate.
fn a_pos_angular(axes: &[Vector3<f64>; robot::chain::DOF], joints: &[usize; 3]) -> Matrix3<f64> {
    Matrix3::from_columns(&[axes[joints[0]], axes[joints[1]], axes[joints[2]]])
}

fn solve3(a: &Matrix3<f64>, b: &Vector3<f64>, options: &DistributeOptions) -> (Vector3<f64>, f64, bool) {
    let norms = a.column(0).norm() * a.column(1).norm() * a.column(2).norm();
    let kappa = if norms > 0.0 { (a.determinant().abs() / norms).min(1.0) } else { 0.0 };
    if kappa >= options.singular_threshold
        && let Some(inv) = a.try_inverse()
    {
        return (inv * b, kappa, false);
    }
    let scale = a.column(0).norm().max(a.column(1).norm()).max(a.column(2).norm()).max(1e-12);
    let lambda2 = (options.damping * scale).powi(2);
    let damped = a * a.transpose() + Matrix3::identity() * lambda2;
    let x = damped.try_inverse().map_or_else(Vector3::zeros, |inv| a.transpose() * (inv * b));
    (x, kappa, true)
}

impl Model {
    /// Joint velocities that produce the tip twist `twist = [v; w]` (base frame, linear part
    /// at the tip origin) with the redundancy joint turning at `psi_rate` [rad/s].
    ///
    /// The result is `qdot = x + psi_rate * self_motion(q)` with `x` zero on the redundancy
    /// joint, so the psi rate is exactly `psi_rate` and the rest is the unique distribution.
    ///
    /// # Errors
    /// [`Error::IkUnsupported`] when the robot has no intersecting-axes structure;
    /// [`Error::InvalidInput`] for non-finite input. Singular configurations are not errors:
    /// the result is damped and flagged.
    pub fn distribute(
        &self,
        q: &JointVector,
        twist: &Vector6<f64>,
        psi_rate: f64,
        options: &DistributeOptions,
    ) -> Result<Distribution> {
        if !(q.iter().all(|v| v.is_finite()) && twist.iter().all(|v| v.is_finite()) && psi_rate.is_finite()) {
            return Err(Error::InvalidInput {
                what: "distribute: q, twist or psi rate is not finite".into(),
            });
        }
        let solver = match self.ik.as_ref() {
            Ok(solver) if !self.use_numeric => solver,
            _ => return Ok(self.distribute_6x6(q, twist, psi_rate, options)),
        };
        let (triple, positioning) = solver.velocity_groups();
        let p = self.redundancy_joint();
        let (tip, points, axes) = self.joint_frames(q);
        // T: where the triple's axes meet (closest point of the first two).
        let (a, b) = (triple[0], triple[1]);
        let n = axes[a].cross(&axes[b]);
        let d = points[b] - points[a];
        let t_a = d.cross(&axes[b]).dot(&n) / n.norm_squared().max(1e-300);
        let t = points[a] + axes[a] * t_a;

        let v = twist.fixed_rows::<3>(0).into_owned();
        let w = twist.fixed_rows::<3>(3).into_owned();
        let v_t = v + w.cross(&(t - tip.translation.vector));
        let lin = |i: usize| axes[i].cross(&(t - points[i]));
        let a_pos = Matrix3::from_columns(&[lin(positioning[0]), lin(positioning[1]), lin(positioning[2])]);
        let b_tri = Matrix3::from_columns(&[axes[triple[0]], axes[triple[1]], axes[triple[2]]]);
        // The triple's share of the linear velocity at T: zero when its axes meet exactly, ~1e-12
        // of its rates for URDFs with rounded angles; one correction pass removes it.
        let a_tri_lin = Matrix3::from_columns(&[lin(triple[0]), lin(triple[1]), lin(triple[2])]);
        let rhs0 = v_t - lin(p) * psi_rate;
        let w0 = w - axes[p] * psi_rate;
        let mut y = Vector3::zeros();
        let (mut x, mut k1, mut s1, mut k2, mut s2) = (Vector3::zeros(), 1.0, false, 1.0, false);
        for _ in 0..2 {
            (x, k1, s1) = solve3(&a_pos, &(rhs0 - a_tri_lin * y), options);
            (y, k2, s2) = solve3(&b_tri, &(w0 - a_pos_angular(&axes, &positioning) * x), options);
        }
        let mut qdot = JointVector::zeros();
        qdot[p] = psi_rate;
        for (&i, &xi) in positioning.iter().zip(x.iter()) {
            qdot[i] = xi;
        }
        for (&i, &yi) in triple.iter().zip(y.iter()) {
            qdot[i] = yi;
        }
        Ok(Distribution { qdot, singular: s1 || s2, conditioning: k1.min(k2) })
    }

    /// The distribution of arms without the closed form's structure: with the psi rate given,
    /// one 6x6 solve with the Jacobian's other six columns (damped least squares below the
    /// singular threshold, as for the 3x3 blocks).
    fn distribute_6x6(
        &self,
        q: &JointVector,
        twist: &Vector6<f64>,
        psi_rate: f64,
        options: &DistributeOptions,
    ) -> Distribution {
        let j = self.jacobian(q);
        let p = self.redundancy_joint();
        let a = crate::fk::without_column(&j, p);
        let rhs = twist - j.column(p) * psi_rate;
        let kappa = kappa6(&a);
        let solved = if kappa >= options.singular_threshold { a.lu().solve(&rhs) } else { None };
        let (x, singular) = match solved {
            Some(x) => (x, false),
            None => {
                let scale = a.column_iter().map(|c| c.norm()).fold(1e-12, f64::max);
                let damped = a * a.transpose() + Matrix6::identity() * (options.damping * scale).powi(2);
                (damped.try_inverse().map_or_else(Vector6::zeros, |inv| a.transpose() * (inv * rhs)), true)
            }
        };
        let mut qdot = JointVector::zeros();
        qdot[p] = psi_rate;
        for (col, i) in crate::fk::others(p).enumerate() {
            qdot[i] = x[col];
        }
        Distribution { qdot, singular, conditioning: kappa }
    }
}
