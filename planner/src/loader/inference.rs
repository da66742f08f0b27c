//! What the loader infers from the URDF's tree when the settings leave it out (`crate::infer`
//! says the rules): the tip link, the link radius, and the warnings and hints of the chain
//! (mass hanging below the tip, the base and tip links that give seven revolute joints).

use robot::Error as RobotError;
use robot::chain::Chain;
use robot::urdf::{Tree, actuated, chain_hint};

use crate::error::{Error, Result};

/// A chain error with the keys that choose the chain and the values that would give seven
/// revolute joints ([`chain_hint`]); other errors as they are.
pub(super) fn with_hint(e: Error, tree: &Tree<'_>) -> Error {
    match e {
        Error::Robot(RobotError::Settings { path, message }) => {
            RobotError::Settings { path, message: format!("{message}; {}", chain_hint(tree)) }.into()
        }
        Error::Robot(RobotError::NoChain { base, tip, reason }) => {
            RobotError::NoChain { base, tip, reason: format!("{reason}; {}", chain_hint(tree)) }.into()
        }
        Error::Robot(RobotError::MissingLink { link }) => RobotError::NoChain {
            base: "?".into(),
            tip: "?".into(),
            reason: format!("link {link:?} not found in the URDF; {}", chain_hint(tree)),
        }
        .into(),
        Error::DofMismatch { joints, base, tip, found, expected } => RobotError::NoChain {
            reason: format!(
                "the chain has {found} actuated joints ({joints}); the planner expects {expected} revolute joints; {}",
                chain_hint(tree)
            ),
            base,
            tip,
        }
        .into(),
        other => other,
    }
}

/// A warning when links below the tip (a gripper and its fingers on a tip named in the
/// settings) carry mass: the chain ends at the tip, so the simulator's bodies leave that mass
/// out, and the drives would carry a lighter arm than the URDF's.
pub(super) fn mass_below_tip(robot: &urdf_rs::Robot, tip: &str) -> Option<String> {
    let mut below: Vec<&str> = vec![tip];
    let mut k = 0;
    while k < below.len() && below.len() <= robot.links.len() {
        let parent = below[k];
        below.extend(robot.joints.iter().filter(|j| j.parent.link == parent).map(|j| j.child.link.as_str()));
        k += 1;
    }
    let heavy: Vec<(&str, f64)> = robot
        .links
        .iter()
        .filter(|l| below[1..].contains(&l.name.as_str()) && l.inertial.mass.value > 0.0)
        .map(|l| (l.name.as_str(), l.inertial.mass.value))
        .collect();
    let total: f64 = heavy.iter().map(|(_, m)| m).sum();
    (total > 0.0).then(|| {
        let names: Vec<&str> = heavy.iter().map(|(n, _)| *n).collect();
        format!(
            "links below the tip link {tip} carry {total:.3} kg ({}), which the dynamics leave out (the chain ends at the tip): add it to {tip}'s <inertial> for the drives to carry it",
            names.join(", ")
        )
    })
}

/// The tip link by the rule of `crate::infer`, and why. A joint that looks like a gripper's
/// ([`Tree::gripper_reason`]) ends the arm: it is never counted as an arm joint.
pub(super) fn infer_tip(tree: &Tree<'_>, base: Option<&str>) -> Result<(String, String)> {
    let robot = tree.robot();
    let root = match base {
        Some(b) => b.to_string(),
        None => tree.roots.first().map(|r| (*r).to_string()).ok_or_else(|| RobotError::NoChain {
            base: "?".into(),
            tip: "?".into(),
            reason: "the URDF has no root link (a cycle)".into(),
        })?,
    };
    let refuse = |tip: &str, reason: String| -> Error {
        RobotError::NoChain {
            base: root.clone(),
            tip: tip.into(),
            reason: format!("{reason}; {}", chain_hint(tree)),
        }
        .into()
    };
    let mut link = root.clone();
    let mut arm: Vec<&urdf_rs::Joint> = Vec::new();
    for _ in 0..robot.joints.len() + 1 {
        if arm.len() == robot::chain::DOF {
            break;
        }
        let next: Vec<&urdf_rs::Joint> = tree
            .children(&link)
            .iter()
            .copied()
            .filter(|j| actuated(j) || tree.leads_to_actuated(&j.child.link))
            .collect();
        match next.as_slice() {
            [] => break,
            [j] => {
                if actuated(j) {
                    if let Some(why) = tree.gripper_reason(j, &arm) {
                        let names: Vec<&str> = arm.iter().map(|a| a.name.as_str()).collect();
                        return Err(refuse(
                            &link,
                            format!(
                                "{} arm joints ({}); {} looks like a gripper's ({why}), which is never an arm joint; the planner needs {}",
                                arm.len(),
                                names.join(", "),
                                j.name,
                                robot::chain::DOF
                            ),
                        ));
                    }
                    arm.push(j);
                }
                link = j.child.link.clone();
            }
            many => {
                return Err(refuse(
                    "?",
                    format!(
                        "link {link} branches into {} before the {}th actuated joint, so the tip is ambiguous",
                        many.iter().map(|j| j.name.as_str()).collect::<Vec<_>>().join(", "),
                        robot::chain::DOF
                    ),
                ));
            }
        }
    }
    let count = arm.len();
    refuse_joints_below(tree, &link, &arm).map_err(|(tip, reason)| refuse(&tip, reason))?;
    let after = link.clone();
    let link = tree.down_fixed(&link);
    let why = if link == after {
        format!("the child link of the {count}th actuated joint from {root}")
    } else {
        format!(
            "the child link {after} of the {count}th actuated joint from {root}, followed down its fixed joints"
        )
    };
    Ok((link, why))
}

/// The unbranched chain below `link` (the seventh arm joint's child) must hold no more
/// actuated joints but a gripper's: an arm on a rail, an 8-joint arm would be cut off silently.
/// `Err((the last link, why))` when it does.
fn refuse_joints_below(
    tree: &Tree<'_>,
    link: &str,
    arm: &[&urdf_rs::Joint],
) -> std::result::Result<(), (String, String)> {
    let mut further = Vec::new();
    let mut below = link.to_string();
    for _ in 0..tree.robot().joints.len() {
        match tree.children(&below) {
            [j] => {
                if actuated(j) && tree.gripper_reason(j, arm).is_none() {
                    further.push(j.name.clone());
                }
                below = j.child.link.clone();
            }
            _ => break,
        }
    }
    if further.is_empty() {
        return Ok(());
    }
    Err((
        below,
        format!(
            "the unbranched chain has {} actuated joints ({} after the {}th); the planner expects {}",
            arm.len() + further.len(),
            further.join(", "),
            robot::chain::DOF,
            robot::chain::DOF
        ),
    ))
}

/// Collision shapes narrower than this never set the inferred link radius [m].
pub const MIN_SHAPE_RADIUS_M: f64 = 0.01;

/// The link radius by the rule of `crate::infer`, why, and a warning when defaulted.
pub(super) fn infer_link_radius(robot: &urdf_rs::Robot, chain: &Chain) -> (f64, String, Option<String>) {
    let moving: std::collections::HashSet<&str> =
        chain.joints.iter().flat_map(|j| j.child.merged_links.iter().map(String::as_str)).collect();
    let mut best: Option<(f64, String)> = None;
    for link in robot.links.iter().filter(|l| moving.contains(l.name.as_str())) {
        for c in &link.collision {
            let r = match &c.geometry {
                urdf_rs::Geometry::Cylinder { radius, .. }
                | urdf_rs::Geometry::Capsule { radius, .. }
                | urdf_rs::Geometry::Sphere { radius } => *radius,
                urdf_rs::Geometry::Box { size } => {
                    let mut e = size.0;
                    e.sort_by(f64::total_cmp);
                    e[1] / 2.0
                }
                urdf_rs::Geometry::Mesh { .. } => continue,
            };
            // A shape under a centimetre (a dummy cylinder on a tool frame, a sensor) says
            // nothing about the arm's links.
            if r >= MIN_SHAPE_RADIUS_M && r.is_finite() && best.as_ref().is_none_or(|(b, _)| r > *b) {
                best = Some((r, link.name.clone()));
            }
        }
    }
    match best {
        Some((r, link)) => {
            (r, format!("the largest primitive collision shape of the moving links ({link})"), None)
        }
        None => (
            crate::infer::DEFAULT_LINK_RADIUS_M,
            "the default: the moving links have no primitive collision shapes of a centimetre or more (meshes only)".into(),
            Some(format!(
                "{}: no primitive collision geometry of a centimetre or more on the moving links; link_radius_m defaults to {} m (give it in the settings file)",
                robot.name,
                crate::infer::DEFAULT_LINK_RADIUS_M
            )),
        ),
    }
}
