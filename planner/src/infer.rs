//! What a robot settings file may leave out, inferred from the chain, with the reason.
//!
//! - **Tip link** (`crate::loader`, which reads the URDF tree): from the root, follow the only
//!   child joint of every link (through fixed joints too) until the 7th actuated joint; its
//!   child link, followed further down fixed joints while a link has exactly one child joint
//!   and that joint is fixed, is the tip. A link with several children on the way is refused
//!   unless exactly one of them leads to an actuated joint.
//! - **Redundancy joint** (here): the joint whose angle, held, leaves a six-joint chain with the
//!   closed form of `crate::ik`, tried in this order: the roll joint of the second
//!   configuration plane (the upper-arm roll of an S-R-S arm, the iiwa's J3), the last joint
//!   (a Panda-like arm's J7), then the admissible joint nearest the middle of the chain. When none admits the closed
//!   form, the upper-arm roll (or the middle joint when the second plane has no roll joint);
//!   such an arm has no IK in the planner yet (the model says why).
//! - **Link radius** (`crate::loader`): the largest radius of the primitive collision shapes of
//!   the moving links (a cylinder's or capsule's or sphere's radius, half the middle edge of a
//!   box), else [`DEFAULT_LINK_RADIUS_M`] with a warning.

use crate::chain::Chain;
use crate::decompose::{PlaneRoll, decompose};
use crate::ik::IkSolver;

/// Link radius used when the URDF has no primitive collision shapes on the moving links [m].
pub const DEFAULT_LINK_RADIUS_M: f64 = 0.05;

/// One inferred setting: the key, the value as written in a settings file, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Inferred {
    /// Settings key (`tip_link`, `redundancy_joint`, `link_radius_m`).
    pub key: &'static str,
    /// The value, in TOML syntax.
    pub value: String,
    /// Why this value.
    pub why: String,
}

/// The redundancy joint of `chain` by the rule above, and why.
pub fn redundancy_joint(chain: &Chain, planes: Option<&[Vec<String>]>) -> (usize, String) {
    let (zero_frames, tip0) = chain.zero_frames();
    let n = chain.joints.len();
    let closed_form = |r: usize| IkSolver::new(&chain.joints, &zero_frames, tip0, r).is_ok();
    let upper_arm_roll = decompose(chain, planes).ok().and_then(|d| match d.planes.get(1).map(|p| p.roll) {
        Some(PlaneRoll::Joint(j)) => Some(j),
        _ => None,
    });
    let name = |i: usize| chain.joints[i].name.clone();
    if let Some(r) = upper_arm_roll
        && closed_form(r)
    {
        return (
            r,
            format!(
                "{}: the upper-arm roll (the second plane's roll joint); held, the other six joints have the closed form",
                name(r)
            ),
        );
    }
    if n > 0 && closed_form(n - 1) {
        return (
            n - 1,
            format!("{}: the last joint; held, the other six joints have the closed form", name(n - 1)),
        );
    }
    // Otherwise the admissible joint nearest the middle of the chain (the earlier on a tie).
    if let Some(r) = (0..n).filter(|&r| closed_form(r)).min_by_key(|&r| (2 * r).abs_diff(n - 1)) {
        return (
            r,
            format!(
                "{}: the joint nearest the middle of the chain that, held, leaves the closed form",
                name(r)
            ),
        );
    }
    let r = upper_arm_roll.unwrap_or(n / 2);
    (
        r,
        format!(
            "{}: no joint, held, leaves a closed form (the axes it needs do not meet); the {}, by structure",
            name(r),
            if upper_arm_roll.is_some() { "upper-arm roll" } else { "middle joint" }
        ),
    )
}
