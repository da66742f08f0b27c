//! What a physics step can need: rapier's joint-limit constraints only near a limit.
//!
//! rapier builds and solves a limit constraint every step for every limited joint, and gives
//! it impulse bounds of zero unless the joint is already past its limit
//! (`unit_joint_limit_constraint`); an ideal drive's motor clamps its target velocity to what
//! keeps the joint inside its limits over one step (`unit_joint_motor_constraint`). Far from
//! its limits a joint's limit constraint therefore applies no impulse and changes nothing,
//! but it costs an LU solve to build and `pgs_iterations` passes to solve: a quarter of an
//! iiwa step's instructions (README, "Physics speed against MuJoCo").
//!
//! So a step is given a joint's limits only while the joint is within [`LIMIT_MARGIN_RAD`]
//! plus two steps of its commanded or measured motion of a limit, or past it. That is exact
//! by construction (what is left out would have applied zero impulse) and by test
//! (`sim/tests/activity.rs`).
//!
//! Measured and not done: switching the obstacles' colliders off while they are far. A frame
//! out of reach costs rapier's broad phase about 0.1k instructions a step, and the cheapest
//! distance bound that could decide it (a sphere bound per capsule and part, every step) cost
//! 3k. The arm's mesh colliders are another matter (a hull's bounding box is recomputed from
//! all its points every step): those are switched off while far (`robot_body::Gate`).

use planner::JointLimits;
use rapier3d_f64::prelude::*;

/// Distance to a limit [rad] below which a joint's limit constraint is kept, beyond two steps
/// of motion.
pub const LIMIT_MARGIN_RAD: f64 = 0.01;

/// How many limit constraints the steps have left out so far (joints with limits, far from
/// them); whether a joint's limits are set is rapier's own `limit_axes`.
#[derive(Default)]
pub(crate) struct Activity {
    pub(crate) limit_constraints_left_out: u64,
}

impl Activity {
    /// Whether a joint's limit constraint can act in a step of `dt` from `q` at velocity
    /// `qdot` with motor target `target` (0 without a motor).
    pub(crate) fn limit_needed(limits: &JointLimits, q: f64, qdot: f64, target: f64, dt: f64) -> bool {
        if !(limits.lower.is_finite() && limits.upper.is_finite()) {
            return false;
        }
        let reach = 2.0 * dt * qdot.abs().max(target.abs());
        limits.margin(q) <= LIMIT_MARGIN_RAD + reach
    }

    /// Sets a joint's limit constraint on or off in rapier, if it changes.
    pub(crate) fn set_limit(&mut self, on: bool, limits: &JointLimits, data: &mut GenericJoint) {
        if on != data.limit_axes.contains(JointAxesMask::ANG_X) {
            if on {
                data.set_limits(JointAxis::AngX, [limits.lower, limits.upper]);
            } else {
                data.limit_axes.remove(JointAxesMask::ANG_X);
            }
        }
        if !on && limits.lower.is_finite() && limits.upper.is_finite() {
            self.limit_constraints_left_out += 1;
        }
    }
}
