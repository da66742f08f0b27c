//! What a robot settings file may leave out, inferred from the chain, with the reason.
//!
//! - **Tip link** (`crate::loader`, which reads the URDF tree): from the root, follow the only
//!   child joint of every link (through fixed joints too) until the 7th actuated joint; its
//!   child link, followed further down fixed joints while a link has exactly one child joint
//!   and that joint is fixed, is the tip. A link with several children on the way is refused
//!   unless exactly one of them leads to an actuated joint.
//! - **Redundancy joint** (here and in [`candidates`]): every joint is scored by what psi must
//!   do, parameterise the self-motion (the width of its feasible interval at poses sampled over
//!   the workspace, and the conditioning of the other six); among the joints that do, a closed
//!   form wins, then the structure (the upper-arm roll of an S-R-S arm, the last joint of a
//!   Panda-like arm, the joint nearest the middle).
//! - **Link radius** (`crate::loader`): the largest radius of the primitive collision shapes of
//!   the moving links (a cylinder's or capsule's or sphere's radius, half the middle edge of a
//!   box; shapes under a centimetre are left out: a dummy on a tool frame), else
//!   [`DEFAULT_LINK_RADIUS_M`] with a warning.
//! - **Never an arm joint**: a joint whose name or child link's name says gripper, finger,
//!   thumb, claw or jaw, or whose effort limit, the last of its branch, is below a fifth of the smallest of the arm joints
//!   above it (`crate::loader::GRIPPER_EFFORT_SHARE`): the walk for the tip stops there, and a
//!   chain with fewer than seven arm joints is refused, naming the joint.

pub mod candidates;

use crate::decompose::{PlaneRoll, decompose};
use crate::ik::IkSolver;
use robot::chain::Chain;

pub use robot::settings::{DEFAULT_LINK_RADIUS_M, Inferred};

/// The second configuration plane's roll joint (the upper-arm roll of an S-R-S arm), if the
/// chain decomposes and that plane has one.
pub fn upper_arm_roll(chain: &Chain, planes: Option<&[Vec<String>]>) -> Option<usize> {
    decompose(chain, planes).ok().and_then(|d| match d.planes.get(1).map(|p| p.roll) {
        Some(PlaneRoll::Joint(j)) => Some(j),
        _ => None,
    })
}

/// The redundancy joint of `chain`, and why: every joint scored by how it parameterises the
/// self-motion (`candidates`), the closed form and the structure breaking ties. A provisional
/// model (with the structural rule's joint, [`structural_redundancy_joint`]) gives the
/// kinematics the scores need.
///
/// # Errors
/// When no provisional model can be built (the chain's own errors).
pub fn redundancy_joint(
    chain: &Chain,
    settings: &robot::settings::RobotSettings,
) -> crate::error::Result<(usize, String)> {
    let (r0, _) = structural_redundancy_joint(chain, settings.planes.as_deref());
    let provisional = robot::settings::RobotSettings {
        redundancy_joint: Some(chain.joints[r0].name.clone()),
        ..settings.clone()
    };
    let model = crate::model::Model::new(chain.clone(), &provisional)?;
    let scores = candidates::score_all(&model, &candidates::workspace_samples(&model), &|r| {
        closed_form_admits(chain, r)
    });
    Ok(candidates::choose(&scores, upper_arm_roll(chain, settings.planes.as_deref())))
}

/// The redundancy joint of `chain` by structure alone (the rule before the scores, kept as the
/// provisional choice): the upper-arm roll if, held, the other six have the closed form; else
/// the last joint; else the admissible joint nearest the middle; else, with no closed form at
/// all, the upper-arm roll (or the middle joint).
pub fn structural_redundancy_joint(chain: &Chain, planes: Option<&[Vec<String>]>) -> (usize, String) {
    let (zero_frames, tip0) = chain.zero_frames();
    let n = chain.joints.len();
    let closed_form = |r: usize| IkSolver::new(&chain.joints, &zero_frames, tip0, r).is_ok();
    let upper_arm_roll = upper_arm_roll(chain, planes);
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

/// Whether holding joint `r` of `chain` leaves the other six with the closed form of
/// `crate::ik` (intersecting axes at both ends of the six-joint chain).
pub fn closed_form_admits(chain: &Chain, r: usize) -> bool {
    let (zero_frames, tip0) = chain.zero_frames();
    IkSolver::new(&chain.joints, &zero_frames, tip0, r).is_ok()
}

/// A warning when the settings file names a redundancy joint that does not parameterise the
/// self-motion at most sampled poses, naming the joint the scores would choose.
pub fn check_named_redundancy_joint(model: &crate::model::Model) -> Option<String> {
    let chain = model.chain();
    let samples = candidates::workspace_samples(model);
    let r = model.redundancy_joint();
    let named = candidates::score(model, &samples, r, closed_form_admits(chain, r));
    if candidates::parameterises(&named) {
        return None;
    }
    let scores = candidates::score_all(model, &samples, &|j| closed_form_admits(chain, j));
    let (best, _) = candidates::choose(&scores, model.upper_arm_roll());
    (best != r).then(|| {
        format!(
            "redundancy_joint = {:?} parameterises the self-motion at only {:.0}% of {} sampled poses (interval > {} rad); {:?} does at {:.0}%: name it in the settings file",
            named.name,
            100.0 * named.share,
            candidates::SAMPLES,
            candidates::PARAMETERISES_RAD,
            scores[best].name,
            100.0 * scores[best].share
        )
    })
}

/// Every joint's score as a redundancy joint of `model` (`harness robot` prints them).
pub fn redundancy_candidates(model: &crate::model::Model) -> Vec<candidates::Candidate> {
    let chain = model.chain();
    candidates::score_all(model, &candidates::workspace_samples(model), &|j| closed_form_admits(chain, j))
}

/// A warning when the model's redundancy joint does not parameterise the self-motion along a
/// task's path (at the configurations `path` of its teaching points), naming the joint that
/// does best there.
pub fn check_redundancy_joint_along(
    model: &crate::model::Model,
    path: &[robot::chain::JointVector],
) -> Option<String> {
    if path.is_empty() {
        return None;
    }
    let chain = model.chain();
    let r = model.redundancy_joint();
    let named = candidates::score(model, path, r, closed_form_admits(chain, r));
    if candidates::parameterises(&named) {
        return None;
    }
    let scores = candidates::score_all(model, path, &|j| closed_form_admits(chain, j));
    // The joint that parameterises the self-motion at the most of these points (a closed form
    // first among equals): naming it silences this warning, so the advice never sends the
    // user back and forth.
    let best = scores.iter().filter(|c| candidates::parameterises(c) && c.joint != r).max_by(|a, b| {
        a.share.total_cmp(&b.share).then(a.closed_form.cmp(&b.closed_form)).then(b.joint.cmp(&a.joint))
    });
    Some(format!(
        "along this circle the redundancy joint {} parameterises the self-motion at only {:.0}% of the {} teaching points (interval > {} rad){}",
        named.name,
        100.0 * named.share,
        path.len(),
        candidates::PARAMETERISES_RAD,
        match best {
            Some(b) => format!(
                "; {} does at {:.0}%: name it as redundancy_joint in the robot's settings file",
                b.name,
                100.0 * b.share
            ),
            None => "; no other joint does at most of them".to_string(),
        }
    ))
}
