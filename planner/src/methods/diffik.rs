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
use crate::error::Result;
use crate::fk::Jacobian;
use crate::links::LinkShape;
use crate::model::Model;
use robot::chain::{DOF, JointType, JointVector, Pose};
use robot::math::rotation_error;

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

/// A shape of the methods' link model near an obstacle part: the body that carries it
/// (joints 0 to `body` move it), the part's index, and parry3d's contact (`point1` on the
/// link's shape, `normal1` from it towards the part, `dist` negative when they overlap).
#[derive(Clone, Copy, Debug)]
pub struct NearPair {
    /// Body of the link's shape.
    pub body: usize,
    /// Index of the part in the slice queried.
    pub part: usize,
    /// Nearest points, normal and distance.
    pub contact: parry3d_f64::query::Contact,
}

/// Every shape of `links` (the methods' link model: [`Model::link_shapes`]) at the body
/// `poses` (`Chain::body_poses`) and part of `parts` nearer than `within` [m], shapes in their
/// order and parts in slice order: what `diffik`'s avoidance task reads, and an external
/// planner's `state.proximity`. `skip(part, shape, centre)` leaves a pair out without its exact
/// query: a part the shape's body is never checked against (a link of the robot's own body it
/// may touch), or a cheap bound that says the shape, whose bounding sphere is centred at
/// `centre` (base frame), is at least `within` from the part.
pub fn near_pairs(
    links: &[LinkShape],
    poses: &[Pose],
    parts: &[(P3, Cuboid)],
    within: f64,
    skip: impl Fn(usize, &LinkShape, &Vector3<f64>) -> bool,
) -> Vec<NearPair> {
    let mut out = Vec::new();
    for s in links {
        let pose = &poses[s.body];
        let centre = (pose * nalgebra::Point3::from(s.bound_centre)).coords;
        // A segment's capsule between its ends in the base frame; a covered link's piece placed.
        let (placed, capsule) = match s.segment {
            Some((a, b, r)) => {
                let (a, b) = (pose * nalgebra::Point3::from(a), pose * nalgebra::Point3::from(b));
                (P3::IDENTITY, Some(Capsule::new(V3::new(a.x, a.y, a.z), V3::new(b.x, b.y, b.z), r)))
            }
            None => (robot::shapes::to_parry(pose) * s.body_from_shape, None),
        };
        let shape: &dyn parry3d_f64::shape::Shape = match &capsule {
            Some(c) => c,
            None => s.shape.as_ref(),
        };
        for (part, (part_pose, cuboid)) in parts.iter().enumerate() {
            if skip(part, s, &centre) {
                continue;
            }
            if let Ok(Some(contact)) = parry3d_f64::query::contact(&placed, shape, part_pose, cuboid, within)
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
    avoidance(model, &model.link_shapes(), q, (parts, &|_, _| false), influence_m, gain).0
}

/// The parts' boxes and which (part, body) pairs are never checked.
type PartsAndSkip<'p> = (&'p [(P3, Cuboid)], &'p dyn Fn(usize, usize) -> bool);

fn avoidance(
    model: &Model,
    links: &[LinkShape],
    q: &JointVector,
    (parts, skip): PartsAndSkip<'_>,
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
        near_pairs(links, &poses, parts, influence_m, |part, s, _| skip(part, s.body))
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
    links: Vec<LinkShape>,
    parts: Vec<(P3, Cuboid)>,
    part_of: Vec<&'a robot::obstacles::Part>,
}

impl<'a> DiffIk<'a> {
    pub(crate) fn new(task: Task<'a>, _start: Start, settings: MethodSettings) -> Result<Self> {
        let links = task.model.link_shapes();
        let part_of: Vec<&robot::obstacles::Part> =
            task.obstacles.iter().flat_map(|o| o.parts.iter()).collect();
        let parts = part_of.iter().map(|p| p.parry()).collect();
        Ok(Self { task, settings, links, parts, part_of })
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
        let skip = |part: usize, body: usize| !self.part_of[part].checks_body(body);
        let (z, avoiding) =
            avoidance(model, &self.links, q, (&self.parts, &skip), s.diffik_influence_m, s.diffik_null_gain);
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
