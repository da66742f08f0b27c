//! The URDF's kinematic tree, checked in one pass that cannot loop: every joint's parent and
//! child exist and differ, no link or joint name is given twice, no link is the child of two
//! joints, and every joint hangs below a root (a joint that does not lies on a closed loop).
//! On it: the walks the loader's inference makes (children, the root above a link), which
//! joints look like a gripper's, and the base and tip links that give seven revolute joints,
//! which every chain error suggests.

use std::collections::{HashMap, HashSet};

use crate::chain::DOF;

/// Words in a joint's or its child link's name that say it moves fingers, not the arm.
const GRIPPER_WORDS: [&str; 9] =
    ["gripper", "finger", "thumb", "claw", "jaw", "index", "middle", "ring", "little"];

/// Words in a joint's own name (not its link's: Baxter's `left_hand` is the arm's flange)
/// that say it is a hand's.
const HAND_WORDS: [&str; 2] = ["hand", "palm"];

/// The last actuated joint of a branch whose effort limit is below this share of the smallest
/// effort of the arm joints above it is taken for a gripper's: an arm tapers towards its tip,
/// but not by five (cp7's last joint has 10 N m under 25, the Panda's 12 under 12, the iiwa's
/// 40 under 40; Talos' `gripper_left_joint`, 1 N m under 3, is caught by its name).
pub const GRIPPER_EFFORT_SHARE: f64 = 0.2;

/// A URDF's tree, checked.
#[derive(Debug)]
pub struct Tree<'a> {
    robot: &'a urdf_rs::Robot,
    children: HashMap<&'a str, Vec<&'a urdf_rs::Joint>>,
    /// Links no joint has as child, in file order.
    pub roots: Vec<&'a str>,
}

/// What is wrong with a tree: the message, and the element it is about (`joint`/`link` and
/// its name) for the file's line.
#[derive(Debug)]
pub struct TreeError {
    /// The one-line message.
    pub message: String,
    /// The element the message is about: (`joint` or `link`, name).
    pub element: Option<(&'static str, String)>,
}

fn fail(message: String, element: Option<(&'static str, &str)>) -> TreeError {
    TreeError { message, element: element.map(|(k, n)| (k, n.to_owned())) }
}

impl<'a> Tree<'a> {
    /// The tree of `robot`, or what breaks it.
    ///
    /// # Errors
    /// A duplicate link or joint name, a joint whose parent or child link is missing or is
    /// itself, a link that is the child of two joints, joints on a closed loop.
    pub fn new(robot: &'a urdf_rs::Robot) -> Result<Self, TreeError> {
        let mut links: HashSet<&str> = HashSet::new();
        for l in &robot.links {
            if !links.insert(l.name.as_str()) {
                return Err(fail(format!("link {:?} is defined twice", l.name), Some(("link", &l.name))));
            }
        }
        let mut names: HashSet<&str> = HashSet::new();
        let mut parent: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
        let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
        for j in &robot.joints {
            let at = Some(("joint", j.name.as_str()));
            if !names.insert(j.name.as_str()) {
                return Err(fail(format!("joint {:?} is defined twice", j.name), at));
            }
            for (role, link) in [("parent", &j.parent.link), ("child", &j.child.link)] {
                if !links.contains(link.as_str()) {
                    return Err(fail(
                        format!("joint {}: its {role} link {link:?} is not defined", j.name),
                        at,
                    ));
                }
            }
            if j.parent.link == j.child.link {
                return Err(fail(format!("joint {}: link {:?} is its own parent", j.name, j.child.link), at));
            }
            if let Some(first) = parent.insert(j.child.link.as_str(), j) {
                return Err(fail(
                    format!(
                        "link {} is the child of joints {} and {} (a closed loop); the planner expects a kinematic tree",
                        j.child.link, first.name, j.name
                    ),
                    at,
                ));
            }
            children.entry(j.parent.link.as_str()).or_default().push(j);
        }
        let roots: Vec<&str> =
            robot.links.iter().map(|l| l.name.as_str()).filter(|l| !parent.contains_key(l)).collect();
        // Every joint must be reached from a root; a joint that is not lies on a loop (each
        // link has at most one parent, so a walk down from the roots visits each link once).
        let mut seen: HashSet<&str> = roots.iter().copied().collect();
        let mut stack: Vec<&str> = roots.clone();
        while let Some(link) = stack.pop() {
            for j in children.get(link).into_iter().flatten() {
                seen.insert(j.child.link.as_str());
                stack.push(j.child.link.as_str());
            }
        }
        let on_loop: Vec<&str> = robot
            .joints
            .iter()
            .filter(|j| !seen.contains(j.child.link.as_str()))
            .map(|j| j.name.as_str())
            .collect();
        if let Some(first) = on_loop.first() {
            return Err(fail(
                format!(
                    "joints {} form a closed loop (each is below the others; no root link is above them); the planner expects a kinematic tree",
                    on_loop.join(", ")
                ),
                Some(("joint", first)),
            ));
        }
        if roots.is_empty() {
            return Err(fail("the URDF has no root link (every link is a joint's child)".into(), None));
        }
        // One tree, as urdfdom requires: a second root would be a link hanging nowhere (its
        // pose unknown), which the body model would otherwise place at the origin.
        if let [first, second, ..] = roots[..] {
            return Err(fail(
                format!(
                    "the URDF has {} root links ({}): a URDF is one tree; attach {second} to the rest with a joint, or remove it (the first root is {first})",
                    roots.len(),
                    roots.join(", ")
                ),
                Some(("link", second)),
            ));
        }
        Ok(Self { robot, children, roots })
    }

    /// The joints whose parent is `link`, in file order.
    pub fn children(&self, link: &str) -> &[&'a urdf_rs::Joint] {
        self.children.get(link).map_or(&[], Vec::as_slice)
    }

    /// Whether an actuated joint lies below `link`.
    pub fn leads_to_actuated(&self, link: &str) -> bool {
        let mut stack = vec![link];
        while let Some(l) = stack.pop() {
            for j in self.children(l) {
                if actuated(j) {
                    return true;
                }
                stack.push(j.child.link.as_str());
            }
        }
        false
    }

    /// Why `j` looks like a gripper's joint rather than an arm's, given the arm joints above
    /// it (`above`): its name or its child link's says so, or it is the last actuated joint of
    /// its branch and its effort limit is below [`GRIPPER_EFFORT_SHARE`] of the smallest
    /// effort above it. `None`: an arm joint.
    pub fn gripper_reason(&self, j: &urdf_rs::Joint, above: &[&urdf_rs::Joint]) -> Option<String> {
        let says = |name: &str, words: &[&'static str]| {
            let lower = name.to_ascii_lowercase();
            words.iter().find(|w| lower.contains(*w)).copied()
        };
        if let Some(w) = says(&j.name, &GRIPPER_WORDS)
            .or_else(|| says(&j.name, &HAND_WORDS))
            .or_else(|| says(&j.child.link, &GRIPPER_WORDS))
        {
            return Some(format!("its name says {w}"));
        }
        // The effort rule only for the last joint of its branch (a wrist is weaker than a
        // shoulder, but a hand's or a finger's joint hangs at the end).
        if self.leads_to_actuated(&j.child.link) {
            return None;
        }
        let smallest =
            above.iter().map(|a| a.limit.effort).filter(|e| *e > 0.0).fold(f64::INFINITY, f64::min);
        (smallest.is_finite() && j.limit.effort > 0.0 && j.limit.effort < GRIPPER_EFFORT_SHARE * smallest).then(
            || {
                format!(
                    "the last joint of its branch, its effort limit {} N m is below a fifth of the smallest of the arm's joints above it ({smallest} N m)",
                    j.limit.effort
                )
            },
        )
    }

    /// Every chain of [`DOF`] consecutive revolute arm joints (no prismatic joint, no
    /// gripper's joint among them) along a path from a root to a leaf: its base link (the
    /// parent of its first joint), its tip link (the child of its last, followed down fixed
    /// joints while a link has one child) and its first and last joint; each once, in file
    /// order. What the chain errors suggest for `base_link` and `tip_link`.
    pub fn seven_joint_chains(&self) -> Vec<(String, String, String, String)> {
        let mut out: Vec<(String, String, String, String)> = Vec::new();
        // Depth-first over the tree, carrying the actuated joints since the last break
        // (a prismatic or gripper's joint).
        let mut stack: Vec<(&str, Vec<&urdf_rs::Joint>)> =
            self.roots.iter().map(|r| (*r, Vec::new())).collect();
        while let Some((link, run)) = stack.pop() {
            for j in self.children(link).iter().rev() {
                let mut next = run.clone();
                if actuated(j) {
                    let revolute =
                        matches!(j.joint_type, urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous);
                    if !revolute || self.gripper_reason(j, &next).is_some() {
                        next.clear();
                    } else {
                        next.push(j);
                        if next.len() >= DOF {
                            let first = next[next.len() - DOF];
                            let entry = (
                                first.parent.link.clone(),
                                self.down_fixed(&j.child.link),
                                first.name.clone(),
                                j.name.clone(),
                            );
                            if !out.contains(&entry) {
                                out.push(entry);
                            }
                        }
                    }
                }
                stack.push((j.child.link.as_str(), next));
            }
        }
        out
    }

    /// `link` followed down fixed joints while it has exactly one child joint and that is
    /// fixed.
    pub fn down_fixed(&self, link: &str) -> String {
        let mut current = link;
        loop {
            match self.children(current) {
                [j] if !actuated(j) => current = j.child.link.as_str(),
                _ => return current.to_owned(),
            }
        }
    }

    /// The URDF.
    pub fn robot(&self) -> &'a urdf_rs::Robot {
        self.robot
    }
}

/// Whether `j` moves (every type but fixed).
pub fn actuated(j: &urdf_rs::Joint) -> bool {
    !matches!(j.joint_type, urdf_rs::JointType::Fixed)
}

/// What every chain error adds: the keys that choose the chain, and the values that give seven
/// revolute arm joints in this URDF (at most four), or that none do.
pub fn chain_hint(tree: &Tree<'_>) -> String {
    let chains = tree.seven_joint_chains();
    if chains.is_empty() {
        return format!(
            "set base_link and tip_link in the robot's settings file to the links around seven revolute arm joints; this URDF has no {DOF} consecutive revolute joints that are not a gripper's"
        );
    }
    let shown: Vec<String> = chains
        .iter()
        .take(4)
        .map(|(b, t, first, last)| format!("base_link = {b:?}, tip_link = {t:?} ({first} ... {last})"))
        .collect();
    format!(
        "set base_link and tip_link in the robot's settings file; {} seven revolute joints: {}",
        if chains.len() == 1 { "this gives" } else { "each of these gives" },
        shown.join("; ")
    )
}
