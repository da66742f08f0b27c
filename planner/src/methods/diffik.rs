//! `diffik`: resolved-rate control, the field's yardstick for tracking a Cartesian path with a
//! redundant arm (MoveIt Servo, Drake's DifferentialInverseKinematics, the damped
//! least-squares controller with a null-space task).
//!
//! Every control tick: `qdot = J# (v + Kp e_pos, w + Kp e_rot) + (I - J# J) z`, with `J#` the
//! damped least-squares inverse of the geometric Jacobian `J^T (J J^T + lambda^2 I)^-1`, whose
//! damping grows only near singularities (Nakamura and Hanafusa's rule: `lambda^2 =
//! lambda_max^2 (1 - (sigma_min / epsilon)^2)` when the smallest singular value `sigma_min`
//! falls below `epsilon`, zero above), and `z` a null-space velocity away from the obstacles
//! (the gradient of every link capsule's 3D clearance within the influence distance, parry3d
//! distances) and from the joint limits. The whole command is scaled down when a joint would
//! exceed its velocity limit, so that its direction (and the tracking) is kept.
//!
//! A loop that holds its command for a tick of `dt` cannot use a position gain above `1 / dt`
//! without overshooting, so the gain used is `min(diffik_kp_per_s, 1 / dt)`: at a step period
//! of 0.75 s the controller removes the error over one tick, as `cp` does.

use nalgebra::{SMatrix, Vector3, Vector6};
use parry3d_f64::math::{Pose as P3, Vector as V3};
use parry3d_f64::shape::{Capsule, Cuboid};

use super::{Command, Method, MethodSettings, Start, Task};
use crate::chain::{DOF, JointType, JointVector, LinkSegment, Pose};
use crate::error::Result;
use crate::fk::Jacobian;
use crate::math::rotation_error;
use crate::model::Model;

/// Smallest singular value below which the damping starts (`epsilon` of the rule).
pub const SINGULAR_REGION: f64 = 0.04;
/// Fraction of a joint's range from a limit inside which the null-space task pushes it back.
pub const LIMIT_REGION: f64 = 0.1;

/// The damped least-squares inverse of `j` (7 x 6) and whether damping was active.
pub fn damped_pseudo_inverse(j: &Jacobian, lambda_max: f64) -> (SMatrix<f64, DOF, 6>, bool) {
    let svd = j.svd(false, false);
    let sigma_min = svd.singular_values.min();
    let lambda2 = if sigma_min < SINGULAR_REGION {
        lambda_max * lambda_max * (1.0 - (sigma_min / SINGULAR_REGION).powi(2))
    } else {
        0.0
    };
    let jjt = j * j.transpose() + SMatrix::<f64, 6, 6>::identity() * lambda2;
    let inv = jjt.try_inverse().unwrap_or_else(SMatrix::<f64, 6, 6>::zeros);
    (j.transpose() * inv, lambda2 > 0.0)
}

/// A link capsule near an obstacle part: the body that carries the capsule (joints 0 to
/// `body` move it), the part's index, and parry3d's contact (`point1` on the capsule,
/// `normal1` from it towards the part, `dist` negative when they overlap).
#[derive(Clone, Copy, Debug)]
pub struct NearPair {
    /// Body of the capsule.
    pub body: usize,
    /// Index of the part in the slice queried.
    pub part: usize,
    /// Nearest points, normal and distance.
    pub contact: parry3d_f64::query::Contact,
}

/// Every capsule of `segments` at the body `poses` (`Chain::body_poses`) and part of `parts`
/// nearer than `within` [m], capsules in chain order and parts in slice order: what `diffik`'s
/// avoidance task reads, and an external planner's `state.proximity`. `far(part, a, b)` may
/// skip a pair without its exact query (a cheap bound says the capsule between `a` and `b`,
/// base frame, is at least `within` from the part).
pub fn near_pairs(
    model: &Model,
    segments: &[LinkSegment],
    poses: &[Pose],
    parts: &[(P3, Cuboid)],
    within: f64,
    far: impl Fn(usize, &Vector3<f64>, &Vector3<f64>) -> bool,
) -> Vec<NearPair> {
    let mut out = Vec::new();
    for s in segments {
        let pose = &poses[s.body];
        let (a, b) = (pose * nalgebra::Point3::from(s.start_body), pose * nalgebra::Point3::from(s.end_body));
        let capsule = Capsule::new(V3::new(a.x, a.y, a.z), V3::new(b.x, b.y, b.z), model.link_radius_m());
        for (part, (part_pose, cuboid)) in parts.iter().enumerate() {
            if far(part, &a.coords, &b.coords) {
                continue;
            }
            if let Ok(Some(contact)) =
                parry3d_f64::query::contact(&P3::IDENTITY, &capsule, part_pose, cuboid, within)
            {
                out.push(NearPair { body: s.body, part, contact });
            }
        }
    }
    out
}

/// The null-space velocity that moves the links away from obstacles within `influence_m`
/// and the joints away from their limits, each term at most `gain` [rad/s].
pub fn avoidance_velocity(
    model: &Model,
    q: &JointVector,
    parts: &[(P3, Cuboid)],
    influence_m: f64,
    gain: f64,
) -> JointVector {
    avoidance(model, &model.chain().link_segments(), q, parts, influence_m, gain).0
}

fn avoidance(
    model: &Model,
    segments: &[LinkSegment],
    q: &JointVector,
    parts: &[(P3, Cuboid)],
    influence_m: f64,
    gain: f64,
) -> (JointVector, bool) {
    let mut z = JointVector::zeros();
    let mut near_obstacle = false;
    if gain == 0.0 {
        return (z, false);
    }
    let chain = model.chain();
    let poses: Vec<Pose> = chain.body_poses(q);
    let axes: Vec<Vector3<f64>> =
        poses.iter().zip(&chain.joints).map(|(p, j)| p.rotation * j.axis.into_inner()).collect();
    for NearPair { body, contact, .. } in
        near_pairs(model, segments, &poses, parts, influence_m, |_, _, _| false)
    {
        // The clearance grows when the capsule's nearest point moves against its normal
        // (which points at the obstacle): d(distance)/dq_j = -n . (a_j x (p - o_j)).
        let p = Vector3::new(contact.point1.x, contact.point1.y, contact.point1.z);
        let n = Vector3::new(contact.normal1.x, contact.normal1.y, contact.normal1.z);
        let mut grad = JointVector::zeros();
        for j in 0..=body {
            grad[j] = match chain.joints[j].joint_type {
                JointType::Revolute => -n.dot(&axes[j].cross(&(p - poses[j].translation.vector))),
                JointType::Prismatic => -n.dot(&axes[j]),
            };
        }
        let norm = grad.norm();
        if norm > 1e-12 {
            let weight = ((influence_m - contact.dist.max(0.0)) / influence_m).clamp(0.0, 1.0);
            z += grad * (gain * weight * weight / norm);
            near_obstacle |= weight > 0.0;
        }
    }
    for i in 0..DOF {
        let l = model.limits(i);
        if !(l.lower.is_finite() && l.upper.is_finite()) {
            continue;
        }
        let region = LIMIT_REGION * (l.upper - l.lower);
        let (low, high) = (q[i] - l.lower, l.upper - q[i]);
        if low < region {
            z[i] += gain * (region - low) / region;
        } else if high < region {
            z[i] -= gain * (region - high) / region;
        }
    }
    (z, near_obstacle)
}

/// Resolved-rate control with a damped least-squares inverse and a null-space avoidance task.
pub(crate) struct DiffIk<'a> {
    task: Task<'a>,
    settings: MethodSettings,
    segments: Vec<LinkSegment>,
    parts: Vec<(P3, Cuboid)>,
}

impl<'a> DiffIk<'a> {
    pub(crate) fn new(task: Task<'a>, _start: Start, settings: MethodSettings) -> Result<Self> {
        let segments = task.model.chain().link_segments();
        let parts = task.obstacles.iter().flat_map(|o| o.parts.iter()).map(|p| p.parry()).collect();
        Ok(Self { task, settings, segments, parts })
    }
}

impl Method for DiffIk<'_> {
    fn period_s(&self) -> f64 {
        self.settings.control_tick_s
    }

    fn command(&mut self, t: f64, q: &JointVector) -> Result<Command> {
        let model = self.task.model;
        let s = &self.settings;
        let dt = s.control_tick_s;
        let target = self.task.path.sample(t);
        let (actual, j) = model.fk_jacobian(q);
        let kp = s.diffik_kp_per_s.min(1.0 / dt);
        let v = target.velocity + (target.pose.translation.vector - actual.translation.vector) * kp;
        let w = target.angular_velocity + rotation_error(&target.pose, &actual) * kp;
        let twist = Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z);
        let (pinv, singular) = damped_pseudo_inverse(&j, s.diffik_damping);
        let (z, avoiding) =
            avoidance(model, &self.segments, q, &self.parts, s.diffik_influence_m, s.diffik_null_gain);
        let null = z - pinv * (j * z);
        let mut qdot = pinv * twist + null;
        // One scale for the whole command, so that its direction is kept.
        let scale = (0..DOF)
            .map(|i| {
                let limit = model.limits(i).velocity;
                if limit > 0.0 && qdot[i].abs() > limit { limit / qdot[i].abs() } else { 1.0 }
            })
            .fold(1.0, f64::min);
        qdot *= scale;
        let psi = q[model.redundancy_joint()];
        Ok(Command {
            qdot,
            psi_target: psi + qdot[model.redundancy_joint()] * dt,
            psi_jump: false,
            singular,
            avoiding,
        })
    }
}
