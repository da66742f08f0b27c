//! What a physics step can need: rapier's joint-limit constraints only near a limit, the
//! obstacles' colliders only near the arm.
//!
//! rapier builds and solves a limit constraint every step for every limited joint, and gives
//! it impulse bounds of zero unless the joint is already past its limit
//! (`unit_joint_limit_constraint`); an ideal drive's motor clamps its target velocity to what
//! keeps the joint inside its limits over one step (`unit_joint_motor_constraint`). Far from
//! its limits a joint's limit constraint therefore applies no impulse and changes nothing,
//! but it costs an LU solve to build and `pgs_iterations` passes to solve: 15% of an
//! impedance-drive run of the iiwa (`perf`, FINDINGS.md). Likewise the narrow phase finds no
//! contact while every obstacle part is farther from every link capsule than rapier's contact
//! prediction distance (2 cm), yet the broad and narrow phases run every step.
//!
//! So each step is given only what can act:
//! - a joint's limits while it is within [`LIMIT_MARGIN_RAD`] plus two steps of its commanded
//!   or measured motion of a limit, or past it;
//! - the obstacles' colliders while any part's cheap distance bound to a link capsule
//!   ([`planner::obstacles::Part::distance_lower_bound`], a few flops a pair) is
//!   below [`CONTACT_MARGIN_M`] plus twice the capsules' largest motion over the last step.
//!
//! Both are exact by construction: what is left out would have applied zero impulse. The
//! arm's own colliders stay attached (enabling and disabling them would recompute the link
//! masses and round them differently); only the fixed obstacles are switched.

use planner::JointLimits;
use planner::obstacles::Part;
use rapier3d_f64::prelude::*;

/// Distance to a limit [rad] below which a joint's limit constraint is kept, beyond two steps
/// of motion.
pub const LIMIT_MARGIN_RAD: f64 = 0.01;

/// Distance bound [m] below which the obstacles' colliders are kept, beyond twice the last
/// step's motion: more than twice rapier's contact prediction distance (0.02 m).
pub const CONTACT_MARGIN_M: f64 = 0.05;

/// Which limits and colliders the last step had, and what deciding the next one needs.
pub(crate) struct Activity {
    /// Whether each joint's limit constraint is set in rapier now.
    limits_on: Vec<bool>,
    /// The obstacles' colliders and whether they are enabled now.
    obstacle_colliders: Vec<ColliderHandle>,
    /// The obstacle parts, for the distance bounds.
    parts: Vec<Part>,
    obstacles_on: bool,
    /// Capsule end points at the last decision (base frame) [m].
    last_ends: Vec<[nalgebra::Vector3<f64>; 2]>,
    /// Steps taken with the obstacles switched off, and with fewer than all limits set.
    pub(crate) steps_without_obstacles: u64,
    pub(crate) limit_constraints_left_out: u64,
}

impl Activity {
    /// Everything on, as built: the first decision switches off what cannot act.
    pub(crate) fn new(joints: usize, obstacle_colliders: Vec<ColliderHandle>, parts: Vec<Part>) -> Self {
        Self {
            parts,
            limits_on: vec![true; joints],
            obstacles_on: true,
            obstacle_colliders,
            last_ends: Vec::new(),
            steps_without_obstacles: 0,
            limit_constraints_left_out: 0,
        }
    }

    /// Whether joint `i`'s limit constraint can act in a step of `dt` from `q` at velocity
    /// `qdot` with motor target `target` (0 without a motor).
    pub(crate) fn limit_needed(limits: &JointLimits, q: f64, qdot: f64, target: f64, dt: f64) -> bool {
        if !(limits.lower.is_finite() && limits.upper.is_finite()) {
            return false;
        }
        let reach = 2.0 * dt * qdot.abs().max(target.abs());
        limits.margin(q) <= LIMIT_MARGIN_RAD + reach
    }

    /// Sets joint `i`'s limit constraint on or off in rapier, if it changes.
    pub(crate) fn set_limit(&mut self, i: usize, on: bool, limits: &JointLimits, data: &mut GenericJoint) {
        if on != self.limits_on[i] {
            if on {
                data.set_limits(JointAxis::AngX, [limits.lower, limits.upper]);
            } else {
                data.limit_axes.remove(JointAxesMask::ANG_X);
            }
            self.limits_on[i] = on;
        }
        if !on && limits.lower.is_finite() && limits.upper.is_finite() {
            self.limit_constraints_left_out += 1;
        }
    }

    /// The arm was put at a new pose (not moved by a step): the next step's motion is
    /// measured from there.
    pub(crate) fn placed_at(&mut self, ends: &[[nalgebra::Vector3<f64>; 2]]) {
        self.last_ends.clear();
        self.last_ends.extend_from_slice(ends);
    }

    /// Whether no limit constraint is set and no obstacle collider is on.
    pub(crate) fn nothing_to_solve(&self) -> bool {
        !self.obstacles_on_now() && self.limits_on.iter().all(|on| !on)
    }

    fn obstacles_on_now(&self) -> bool {
        self.obstacles_on && !self.obstacle_colliders.is_empty()
    }

    /// Switches the obstacles' colliders on while any part can come within the contact
    /// prediction distance of a capsule (`ends`: every capsule's end points in the base frame,
    /// `radius` the link radius), off otherwise.
    pub(crate) fn update_obstacles(
        &mut self,
        colliders: &mut ColliderSet,
        ends: &[[nalgebra::Vector3<f64>; 2]],
        radius: f64,
    ) {
        if self.obstacle_colliders.is_empty() {
            return;
        }
        let motion = if self.last_ends.len() == ends.len() {
            ends.iter()
                .zip(&self.last_ends)
                .map(|(a, b)| (a[0] - b[0]).norm().max((a[1] - b[1]).norm()))
                .fold(0.0, f64::max)
        } else {
            f64::INFINITY
        };
        self.last_ends.clear();
        self.last_ends.extend_from_slice(ends);
        let margin = CONTACT_MARGIN_M + 2.0 * motion;
        let near = motion.is_infinite()
            || self
                .parts
                .iter()
                .any(|p| ends.iter().any(|e| p.distance_lower_bound(&e[0], &e[1], radius) < margin));
        if near != self.obstacles_on {
            for h in &self.obstacle_colliders {
                if let Some(c) = colliders.get_mut(*h) {
                    c.set_enabled(near);
                }
            }
            self.obstacles_on = near;
        }
        if !near {
            self.steps_without_obstacles += 1;
        }
    }
}
