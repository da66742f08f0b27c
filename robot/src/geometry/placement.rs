//! Where every link of the URDF is: fixed to a body of the arm's chain (the links below the
//! tip too: the hand and fingers move with it) or fixed in the base frame (the torso, the
//! head, the other arm, the mounting), with every joint off the chain at its default value.

use std::collections::{BTreeMap, HashMap, HashSet};

use nalgebra::{Rotation3, Translation3};

use crate::chain::Chain;
use crate::chain::Pose;
use crate::error::{Error, Result};

/// What a link is fixed to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Anchor {
    /// The base frame: the link does not move with the arm (an obstacle of every layout).
    Base,
    /// The child body of chain joint `k` (0-based): the link moves with it.
    Body(usize),
}

/// The value of a joint off the arm's chain: the settings' value, else MoveIt's default
/// (0 when the limits allow it, else the middle of the limits).
fn default_value(j: &urdf_rs::Joint, given: &BTreeMap<String, f64>) -> f64 {
    if let Some(v) = given.get(&j.name) {
        return *v;
    }
    let (lo, hi) = (j.limit.lower, j.limit.upper);
    let limited = matches!(j.joint_type, urdf_rs::JointType::Revolute | urdf_rs::JointType::Prismatic);
    if limited && lo < hi && !(lo <= 0.0 && 0.0 <= hi) { 0.5 * (lo + hi) } else { 0.0 }
}

/// A joint's motion at `value`: a rotation about its axis or a translation along it.
pub(crate) fn motion(joint_type: &urdf_rs::JointType, axis: [f64; 3], value: f64) -> Pose {
    let a = nalgebra::Vector3::from(axis);
    let Some(unit) = nalgebra::Unit::try_new(a, 1e-12) else { return Pose::identity() };
    match joint_type {
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
            Pose::from_parts(Translation3::identity(), Rotation3::from_axis_angle(&unit, value))
        }
        urdf_rs::JointType::Prismatic => {
            Pose::from_parts(Translation3::from(unit.into_inner() * value), Rotation3::identity())
        }
        _ => Pose::identity(),
    }
}

/// Every link's anchor and its pose in the anchor's frame.
pub(crate) struct Placement {
    /// Link name -> (anchor, pose in the anchor frame).
    pub links: HashMap<String, (Anchor, Pose)>,
    /// Names of the joints off the chain that were placed, with their values, in file order.
    pub off_chain: Vec<(String, f64)>,
}

/// Places every link of `robot` relative to `chain` (joints off the chain at
/// their default values or `given`'s).
///
/// # Errors
/// [`Error::InvalidInput`] when `given` names a joint the URDF does not have or one of the
/// arm's chain.
pub(crate) fn place(
    robot: &urdf_rs::Robot,
    chain: &Chain,
    given: &BTreeMap<String, f64>,
) -> Result<Placement> {
    let chain_joints: HashMap<&str, usize> =
        chain.joints.iter().enumerate().map(|(k, j)| (j.name.as_str(), k)).collect();
    let names: HashSet<&str> = robot.joints.iter().map(|j| j.name.as_str()).collect();
    for name in given.keys() {
        if !names.contains(name.as_str()) || chain_joints.contains_key(name.as_str()) {
            return Err(Error::InvalidInput {
                what: format!(
                    "[collision] joints: {name:?} is {}",
                    if chain_joints.contains_key(name.as_str()) {
                        "a joint of the arm's chain (its value comes from the run)"
                    } else {
                        "not a joint of the URDF"
                    }
                ),
            });
        }
    }
    check_values(robot, given)?;
    let parent: HashMap<&str, &urdf_rs::Joint> =
        robot.joints.iter().map(|j| (j.child.link.as_str(), j)).collect();
    // Every link's pose relative to its tree's root at the chain's zero and off-chain defaults,
    // and the deepest chain joint above it.
    let mut root_pose: HashMap<&str, (Pose, Option<usize>)> = HashMap::new();
    for link in &robot.links {
        resolve_root_pose(link.name.as_str(), &parent, &chain_joints, given, &mut root_pose);
    }

    let frame_of = |link: &str| root_pose.get(link).map(|p| p.0).unwrap_or_else(Pose::identity);
    let base = frame_of(&chain.base.link);
    let mut links = HashMap::new();
    for link in &robot.links {
        let (pose, anchor) = root_pose[link.name.as_str()];
        let (anchor, frame) = match anchor {
            Some(k) => (Anchor::Body(k), frame_of(&chain.joints[k].child.link)),
            None => (Anchor::Base, base),
        };
        links.insert(link.name.clone(), (anchor, frame.inverse() * pose));
    }
    let off_chain = robot
        .joints
        .iter()
        .filter(|j| {
            !chain_joints.contains_key(j.name.as_str()) && !matches!(j.joint_type, urdf_rs::JointType::Fixed)
        })
        .map(|j| (j.name.clone(), default_value(j, given)))
        .collect();
    Ok(Placement { links, off_chain })
}

/// Every `[collision] joints` value is a number within its joint's URDF limits (a continuous
/// joint's any finite angle), so that the body the methods and the verdict see is one the
/// robot can take.
fn check_values(robot: &urdf_rs::Robot, given: &BTreeMap<String, f64>) -> Result<()> {
    for (name, &v) in given {
        let Some(j) = robot.joints.iter().find(|j| j.name == *name) else { continue };
        let bad =
            |why: String| Error::InvalidInput { what: format!("[collision] joints: {name:?} = {v}: {why}") };
        if !v.is_finite() {
            return Err(bad("not a number".into()));
        }
        let bounded = !matches!(j.joint_type, urdf_rs::JointType::Continuous | urdf_rs::JointType::Fixed);
        let (lo, hi) = (j.limit.lower, j.limit.upper);
        if bounded && lo < hi && !(lo..=hi).contains(&v) {
            return Err(bad(format!("outside the joint's limits [{lo}, {hi}] in the URDF")));
        }
    }
    Ok(())
}

/// Fills `out[link]` (and its ancestors'): pose relative to the root, deepest chain joint.
fn resolve_root_pose<'a>(
    link: &'a str,
    parent: &HashMap<&'a str, &'a urdf_rs::Joint>,
    chain_joints: &HashMap<&str, usize>,
    given: &BTreeMap<String, f64>,
    out: &mut HashMap<&'a str, (Pose, Option<usize>)>,
) {
    // Walk up to a known link (or the root), then back down: no recursion on deep trees.
    let mut path = Vec::new();
    let mut current = link;
    while !out.contains_key(current) {
        match parent.get(current) {
            Some(j) => {
                path.push(*j);
                current = j.parent.link.as_str();
            }
            None => {
                out.insert(current, (Pose::identity(), None));
            }
        }
    }
    for j in path.into_iter().rev() {
        let (above, anchor) = out[j.parent.link.as_str()];
        let chain = chain_joints.get(j.name.as_str()).copied();
        let value = if chain.is_some() { 0.0 } else { default_value(j, given) };
        let origin = crate::urdf::pose_from_urdf(&j.origin);
        let pose = above * origin * motion(&j.joint_type, j.axis.xyz.0, value);
        out.insert(j.child.link.as_str(), (pose, chain.or(anchor)));
    }
}
