//! Reading a URDF (urdf-rs): the file bounded and checked, its tree, and the serial chain
//! base -> tip with fixed joints folded into the joint origins and the links they attach merged
//! into bodies. The only module of the workspace that knows the URDF format; the planner's
//! loader (`planner::loader`) builds its model on what this reads.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Matrix3, Rotation3, Translation3, Vector3};

use crate::chain::{Body, Chain, ChainJoint, Inertial, JointLimits, Pose};
use crate::error::{Error, Result};

mod checks;
mod diagnose;
mod joint;
mod tree;
use checks::{check_joint_numbers, check_link_numbers};
use joint::{chain_joint_type, joint_axis, joint_dynamics, joint_range, refuse_mimic};
pub use tree::{GRIPPER_EFFORT_SHARE, Tree, TreeError, actuated, chain_hint};

/// A chain of seven revolute arm joints a settings file can choose: its `base_link`,
/// `tip_link`, and first and last joint.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ChainChoice {
    /// The link above the first joint.
    pub base_link: String,
    /// The link below the last joint, followed down fixed joints.
    pub tip_link: String,
    /// The first arm joint.
    pub first_joint: String,
    /// The seventh.
    pub last_joint: String,
}

/// Every chain of seven consecutive revolute arm joints of the URDF at `urdf` (no prismatic
/// joint and no gripper's among them), in file order: what `base_link` and `tip_link` may
/// choose when the inference cannot.
///
/// # Errors
/// An unreadable or invalid URDF, or one whose tree is broken.
pub fn seven_joint_chains(urdf: &Path) -> Result<Vec<ChainChoice>> {
    let (robot, text) = read_urdf(urdf)?;
    let source = Source { path: urdf, text: &text };
    let tree = Tree::new(&robot).map_err(|e| Error::UrdfContent {
        path: urdf.to_owned(),
        line: e.element.as_ref().and_then(|(kind, name)| source.line_of(kind, name)),
        message: e.message,
    })?;
    Ok(tree
        .seven_joint_chains()
        .into_iter()
        .map(|(base_link, tip_link, first_joint, last_joint)| ChainChoice {
            base_link,
            tip_link,
            first_joint,
            last_joint,
        })
        .collect())
}

/// Reads the URDF at `urdf`: bounded ([`crate::files`]), not nested absurdly deep, its root
/// element `<robot>`, parsed by urdf-rs; with its text, for errors that name a line.
///
/// # Errors
/// [`Error::Io`], [`Error::UrdfContent`] and [`Error::Urdf`].
pub fn read_urdf(urdf: &Path) -> Result<(urdf_rs::Robot, String)> {
    let text = crate::files::read_text(urdf, crate::files::TEXT_LIMIT)
        .map_err(|e| Error::Io { path: urdf.to_owned(), source: e.into_io() })?;
    if let Some(line) = checks::too_deep(&text) {
        return Err(Error::UrdfContent {
            path: urdf.to_owned(),
            line: Some(line),
            message: format!(
                "elements nest deeper than {} levels here (a URDF is a few levels deep)",
                checks::MAX_XML_DEPTH
            ),
        });
    }
    // urdf-rs reads any root element as a robot: another document would be refused later for
    // a missing chain, which does not say what is wrong.
    if let Ok(doc) = diagnose::document(&text) {
        let root = doc.root_element();
        if root.tag_name().name() != "robot" {
            return Err(Error::UrdfContent {
                path: urdf.to_owned(),
                line: Some(doc.text_pos_at(root.range().start).row as usize),
                message: format!("the root element is <{}>, not <robot>: not a URDF", root.tag_name().name()),
            });
        }
    }
    let robot = match urdf_rs::read_from_string(&text) {
        Ok(robot) => robot,
        // urdf-rs names no place; the first element at fault, with its line, when found.
        Err(source) => {
            return Err(match diagnose::locate(&text) {
                Some((line, message)) => {
                    Error::UrdfContent { path: urdf.to_owned(), line: Some(line), message }
                }
                None => Error::Urdf { path: urdf.to_owned(), source },
            });
        }
    };
    Ok((robot, text))
}

/// The URDF file a robot was read from and its text, for errors that name a line.
#[derive(Clone, Copy, Debug)]
pub struct Source<'a> {
    /// The file.
    pub path: &'a Path,
    /// Its text.
    pub text: &'a str,
}

impl Source<'_> {
    /// `e` with the file and the line of the joint or link it is about, when it is about one
    /// (a joint's numbers or type, a link's inertial or shapes); other errors as they are.
    pub fn place(&self, e: Error) -> Error {
        let (kind, name, message) = match &e {
            Error::UnsupportedJoint { joint, .. } => ("joint", joint.clone(), e.to_string()),
            Error::BadLink { link, what } => ("link", link.clone(), format!("link {link}: {what}")),
            _ => return e,
        };
        Error::UrdfContent { path: self.path.to_owned(), line: self.line_of(kind, &name), message }
    }

    /// The 1-based line of the `kind` element (`joint`, `link`) named `name`: the last one
    /// when `name` is given more than once (the second definition is the one at fault).
    pub fn line_of(&self, kind: &str, name: &str) -> Option<usize> {
        let patterns = [format!("<{kind} name=\"{name}\""), format!("<{kind} name='{name}'")];
        let at = patterns.iter().filter_map(|p| self.text.rfind(p.as_str())).max()?;
        Some(self.text[..at].matches('\n').count() + 1)
    }
}

/// A URDF origin as a pose (R = Rz(yaw) Ry(pitch) Rx(roll)).
pub fn pose_from_urdf(origin: &urdf_rs::Pose) -> Pose {
    let [x, y, z] = origin.xyz.0;
    let [roll, pitch, yaw] = origin.rpy.0;
    // URDF: R = Rz(yaw) Ry(pitch) Rx(roll), which is nalgebra's from_euler_angles.
    Pose::from_parts(Translation3::new(x, y, z), Rotation3::from_euler_angles(roll, pitch, yaw))
}

/// A link's mass properties in a body frame, `None` when it declares no mass.
fn inertial_in_body(link: &urdf_rs::Link, body_from_link: &Pose) -> Option<Inertial> {
    let i = &link.inertial;
    if !(i.mass.value > 0.0) {
        return None;
    }
    let body_from_com = body_from_link * pose_from_urdf(&i.origin);
    let t = &i.inertia;
    let inertia_com = Matrix3::new(
        t.ixx, t.ixy, t.ixz, //
        t.ixy, t.iyy, t.iyz, //
        t.ixz, t.iyz, t.izz,
    );
    let r = body_from_com.rotation.matrix();
    Some(Inertial {
        mass_kg: i.mass.value,
        com_body: body_from_com.translation.vector,
        inertia_body: r * inertia_com * r.transpose(),
    })
}

/// Combines mass properties in one frame (parallel-axis theorem).
fn merge_inertials(parts: &[Inertial]) -> Option<Inertial> {
    let mass: f64 = parts.iter().map(|p| p.mass_kg).sum();
    if parts.is_empty() || !(mass > 0.0) {
        return None;
    }
    let com = parts.iter().fold(Vector3::zeros(), |acc, p| acc + p.com_body * p.mass_kg) / mass;
    let inertia = parts.iter().fold(Matrix3::zeros(), |acc, p| {
        let d = p.com_body - com;
        acc + p.inertia_body + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * p.mass_kg
    });
    Some(Inertial { mass_kg: mass, com_body: com, inertia_body: inertia })
}

struct BodyBuilder {
    link: String,
    merged: Vec<String>,
    parts: Vec<Inertial>,
}

impl BodyBuilder {
    fn new(link: &urdf_rs::Link) -> Self {
        let mut b = Self { link: link.name.clone(), merged: Vec::new(), parts: Vec::new() };
        b.add(link, &Pose::identity());
        b
    }

    fn add(&mut self, link: &urdf_rs::Link, body_from_link: &Pose) {
        self.merged.push(link.name.clone());
        self.parts.extend(inertial_in_body(link, body_from_link));
    }

    fn finish(self) -> Body {
        Body { link: self.link, merged_links: self.merged, inertial: merge_inertials(&self.parts) }
    }
}

/// Extracts the serial chain `base -> tip` from a parsed URDF.
///
/// Fixed joints are folded into the next actuated joint's origin and their links merged into
/// the moving body; branches off the chain (the Panda's hand and fingers) are ignored.
///
/// # Errors
/// [`Error::MissingLink`], [`Error::NoChain`] when the tip is not below the base, and
/// [`Error::UnsupportedJoint`] for floating, planar or malformed joints on the chain.
pub fn chain_from_urdf(robot: &urdf_rs::Robot, base: Option<&str>, tip: &str) -> Result<Chain> {
    let links: HashMap<&str, &urdf_rs::Link> = robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    Tree::new(robot).map_err(|e| Error::NoChain {
        base: base.unwrap_or("?").to_owned(),
        tip: tip.to_owned(),
        reason: e.message,
    })?;
    let parent_joint: HashMap<&str, &urdf_rs::Joint> =
        robot.joints.iter().map(|j| (j.child.link.as_str(), j)).collect();
    link_named(&links, tip)?;
    let base_name = match base {
        Some(b) => {
            link_named(&links, b)?;
            b.to_owned()
        }
        None => root_above(&parent_joint, tip).to_owned(),
    };
    let path = joints_between(robot, &parent_joint, &base_name, tip)?;
    for j in &path {
        check_joint_numbers(j)?;
        for name in [j.parent.link.as_str(), j.child.link.as_str()] {
            check_link_numbers(link_named(&links, name)?)?;
        }
    }
    assemble_chain(robot, &links, path, &base_name, tip)
}

/// The link named `name`, or [`Error::MissingLink`]: every link lookup of the chain
/// extraction goes through here so that a dangling name is reported the same way.
fn link_named<'a>(links: &HashMap<&str, &'a urdf_rs::Link>, name: &str) -> Result<&'a urdf_rs::Link> {
    links.get(name).copied().ok_or_else(|| Error::MissingLink { link: name.to_owned() })
}

/// The root above `tip`: the link that is no joint's child, found by walking up from the tip
/// (the base when the settings name none).
fn root_above<'a>(parent_joint: &HashMap<&str, &'a urdf_rs::Joint>, tip: &'a str) -> &'a str {
    let mut current = tip;
    while let Some(j) = parent_joint.get(current) {
        current = j.parent.link.as_str();
    }
    current
}

/// The joints from `base_name` down to `tip`, base first, found by walking up from the tip;
/// refused when the walk ends at a root other than the base or goes round a cycle.
fn joints_between<'a>(
    robot: &urdf_rs::Robot,
    parent_joint: &HashMap<&str, &'a urdf_rs::Joint>,
    base_name: &str,
    tip: &str,
) -> Result<Vec<&'a urdf_rs::Joint>> {
    let mut path = Vec::new();
    let mut current = tip;
    while current != base_name {
        let Some(j) = parent_joint.get(current) else {
            return Err(Error::NoChain {
                reason: format!(
                    "the tip {tip} is not below the base {base_name}: walking up from the tip ends at the root {current}"
                ),
                base: base_name.to_owned(),
                tip: tip.to_owned(),
            });
        };
        path.push(*j);
        current = j.parent.link.as_str();
        if path.len() > robot.joints.len() {
            return Err(Error::NoChain {
                base: base_name.to_owned(),
                tip: tip.to_owned(),
                reason: "the joint graph has a cycle".into(),
            });
        }
    }
    path.reverse();
    Ok(path)
}

/// Builds the [`Chain`] along `path` (base first): fixed joints fold into the pending origin
/// and merge their links into the current body; each actuated joint finishes the body above
/// it and opens the next.
fn assemble_chain(
    robot: &urdf_rs::Robot,
    links: &HashMap<&str, &urdf_rs::Link>,
    path: Vec<&urdf_rs::Joint>,
    base_name: &str,
    tip: &str,
) -> Result<Chain> {
    let mut body = BodyBuilder::new(link_named(links, base_name)?);
    let mut base_body = None;
    let mut pending = Pose::identity();
    let mut joints: Vec<ChainJoint> = Vec::new();
    for j in path {
        let origin = pose_from_urdf(&j.origin);
        let child = link_named(links, &j.child.link)?;
        let Some(joint_type) = chain_joint_type(j)? else {
            pending *= origin;
            body.add(child, &pending);
            continue;
        };
        refuse_mimic(j)?;
        let axis = joint_axis(j)?;
        let (lower, upper) = joint_range(j)?;
        let dynamics = joint_dynamics(j)?;
        let finished = std::mem::replace(&mut body, BodyBuilder::new(child)).finish();
        match joints.last_mut() {
            Some(prev) => prev.child = finished,
            None => base_body = Some(finished),
        }
        joints.push(ChainJoint {
            name: j.name.clone(),
            joint_type,
            limits: JointLimits { lower, upper, velocity: j.limit.velocity, effort: j.limit.effort },
            dynamics,
            parent_from_joint: pending * origin,
            axis,
            // Replaced by the finished body when the next actuated joint (or the end) comes.
            child: Body { link: child.name.clone(), merged_links: Vec::new(), inertial: None },
        });
        pending = Pose::identity();
    }
    let finished = body.finish();
    match joints.last_mut() {
        Some(prev) => prev.child = finished,
        None => base_body = Some(finished),
    }
    Ok(Chain {
        robot: robot.name.clone(),
        base: base_body.expect("set when the first body is finished"),
        joints,
        tip_link: tip.to_owned(),
        last_body_from_tip: pending,
    })
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use super::*;

    fn robot_path(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/robots").join(name)
    }

    fn chain(name: &str, tip: &str) -> Chain {
        let text = std::fs::read_to_string(robot_path(name)).unwrap();
        let robot = urdf_rs::read_from_string(&text).unwrap();
        chain_from_urdf(&robot, None, tip).unwrap()
    }

    #[test]
    fn panda_chain_ignores_the_fingers_and_folds_the_flange() {
        let c = chain("franka_panda.urdf", "panda_link8");
        let names: Vec<_> = c.joints.iter().map(|j| j.name.as_str()).collect();
        assert_eq!(names, (1..=7).map(|i| format!("panda_joint{i}")).collect::<Vec<_>>());
        assert!((c.last_body_from_tip.translation.vector.z - 0.107).abs() < 1e-15);
        assert_eq!(c.joints[6].child.merged_links, vec!["panda_link7", "panda_link8"]);
        // No <inertial> tags in this file.
        assert!(c.joints.iter().all(|j| j.child.inertial.is_none()));
    }

    #[test]
    fn cp7_twist_link_is_merged_with_its_mass() {
        let c = chain("cp7.urdf", "cp7_tool");
        assert_eq!(c.joints.len(), 7);
        let b3 = &c.joints[2].child;
        assert_eq!(b3.merged_links, vec!["cp7_link3", "cp7_link3_twisted"]);
        let i = b3.inertial.unwrap();
        assert!((i.mass_kg - 3.5).abs() < 1e-12);
        // 2.0 kg at 0.075 and 1.5 kg at 0.225 along the forearm.
        assert!((i.com_body.z - (2.0 * 0.075 + 1.5 * 0.225) / 3.5).abs() < 1e-12);
    }

    #[test]
    fn tip_not_below_base_is_refused() {
        let text = std::fs::read_to_string(robot_path("cp7.urdf")).unwrap();
        let robot = urdf_rs::read_from_string(&text).unwrap();
        let err = chain_from_urdf(&robot, Some("cp7_link5"), "cp7_link2").unwrap_err();
        assert!(matches!(err, Error::NoChain { .. }), "{err}");
        let err = chain_from_urdf(&robot, None, "no_such_link").unwrap_err();
        assert!(err.to_string().contains("no_such_link"), "{err}");
    }
}
