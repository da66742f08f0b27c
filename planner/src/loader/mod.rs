//! Loading a robot for the planner: the URDF and the settings file beside it as the `robot`
//! crate reads them ([`robot::urdf`], [`robot::settings`]), what the settings leave out
//! inferred (`crate::infer`), and the chain handed to [`Model::new`].

use std::path::Path;

use robot::Error as RobotError;
use robot::chain::Chain;
use robot::settings::{Inferred, RobotSettings, key_line, read_settings, settings_path_for};
use robot::urdf::{Source, Tree, chain_from_urdf, read_urdf};

use crate::error::{Error, Result};
use crate::model::Model;

mod inference;
pub use inference::MIN_SHAPE_RADIUS_M;
use inference::{infer_link_radius, infer_tip, mass_below_tip, with_hint};

/// Loads the robot at `urdf` with the settings file found beside it by name, or, when there is
/// none, with every setting inferred (`crate::infer`).
///
/// # Errors
/// Any error of [`read_settings`], [`load_robot_with`].
pub fn load_robot(urdf: &Path) -> Result<Model> {
    let (robot, text) = read_urdf(urdf)?;
    let path = settings_path_for(urdf);
    let settings = if path.exists() { read_settings(&path)? } else { RobotSettings::default() };
    model_from_urdf(&robot, &Source { path: urdf, text: &text }, &settings)
}

/// Loads the robot at `urdf` with explicit settings.
///
/// # Errors
/// [`Error::Io`], [`Error::Urdf`] for unreadable files; chain and decomposition errors of
/// [`chain_from_urdf`] and [`Model::new`].
pub fn load_robot_with(urdf: &Path, settings: &RobotSettings) -> Result<Model> {
    let (robot, text) = read_urdf(urdf)?;
    model_from_urdf(&robot, &Source { path: urdf, text: &text }, settings)
}

/// A warning per chain joint whose URDF velocity or effort limit is 0, which URDF files use
/// for "not given": a zero is read as no velocity limit (commands are not clamped) and the
/// torque drives refuse a joint without an effort limit; said, with the line, never silent.
fn zero_limits(chain: &Chain, source: &Source<'_>) -> Vec<String> {
    let mut out = Vec::new();
    for j in &chain.joints {
        let at = source.line_of("joint", &j.name).map_or_else(String::new, |l| format!(" (line {l})"));
        if j.limits.velocity == 0.0 {
            out.push(format!(
                "joint {}{at}: velocity limit 0 in the URDF, read as none: joint commands are not clamped to a limit; give the joint's real one",
                j.name
            ));
        }
        if j.limits.effort == 0.0 {
            out.push(format!(
                "joint {}{at}: effort limit 0 in the URDF, read as none: the torque drives (impedance, velocity_pi) refuse the joint; give its real one",
                j.name
            ));
        }
    }
    out
}

fn model_from_urdf(robot: &urdf_rs::Robot, source: &Source<'_>, settings: &RobotSettings) -> Result<Model> {
    model_from_tree(robot, source, settings).map_err(|e| blame(settings, e))
}

fn model_from_tree(robot: &urdf_rs::Robot, source: &Source<'_>, settings: &RobotSettings) -> Result<Model> {
    let tree = Tree::new(robot).map_err(|e| RobotError::UrdfContent {
        path: source.path.to_owned(),
        line: e.element.as_ref().and_then(|(kind, name)| source.line_of(kind, name)),
        message: e.message,
    })?;
    let mut inferred = Vec::new();
    let mut warnings = Vec::new();
    let mut radius_warning = None;
    let tip = match &settings.tip_link {
        Some(t) => t.clone(),
        None => {
            let (tip, why) = infer_tip(&tree, settings.base_link.as_deref())?;
            inferred.push(Inferred { key: "tip_link", value: format!("{tip:?}"), why });
            tip
        }
    };
    let chain = chain_from_urdf(robot, settings.base_link.as_deref(), &tip)
        .map_err(|e| with_hint(blame(settings, source.place(e).into()), &tree))?;
    let mut resolved = settings.clone();
    resolved.tip_link = Some(tip);
    if settings.link_radius_m.is_none() {
        let (r, why, warning) = infer_link_radius(robot, &chain);
        inferred.push(Inferred { key: "link_radius_m", value: format!("{r}"), why });
        warnings.extend(warning.clone());
        radius_warning = warning;
        resolved.link_radius_m = Some(r);
    }
    if settings.redundancy_joint.is_none() && chain.joints.len() == robot::chain::DOF {
        let (r, why) = crate::infer::redundancy_joint(&chain, &resolved)?;
        inferred.push(Inferred {
            key: "redundancy_joint",
            value: format!("{:?}", chain.joints[r].name),
            why,
        });
        resolved.redundancy_joint = Some(chain.joints[r].name.clone());
    }
    warnings.extend(mass_below_tip(robot, resolved.tip_link.as_deref().unwrap_or_default()));
    warnings.extend(zero_limits(&chain, source));
    let mut model = Model::new(chain, &resolved).map_err(|e| with_hint(blame(settings, e), &tree))?;
    if settings.redundancy_joint.is_some() {
        warnings.extend(crate::infer::check_named_redundancy_joint(&model));
    }
    model.inferred = inferred;
    model.warnings = warnings;
    model.radius_warning = radius_warning;
    Ok(model)
}

/// `error` blamed on the key of `settings` that chose what failed (a `tip_link` or
/// `base_link` that is not a link or not above the other, a `redundancy_joint` or `planes`
/// entry that is not a chain joint): [`robot::Error::Settings`] with the file, the key's line
/// and the key; other errors, or settings made in code, as they are.
fn blame(settings: &RobotSettings, error: Error) -> Error {
    let Some(origin) = &settings.origin else { return error };
    let named = |v: &Option<String>, x: &str| v.as_deref() == Some(x);
    let key = match &error {
        Error::Robot(RobotError::MissingLink { link }) if named(&settings.tip_link, link) => "tip_link",
        Error::Robot(RobotError::MissingLink { link }) if named(&settings.base_link, link) => "base_link",
        Error::Robot(RobotError::NoChain { tip, .. }) if named(&settings.tip_link, tip) => "tip_link",
        Error::Robot(RobotError::NoChain { base, .. }) if named(&settings.base_link, base) => "base_link",
        Error::Robot(RobotError::MissingJoint { joint, .. }) if named(&settings.redundancy_joint, joint) => {
            "redundancy_joint"
        }
        Error::Robot(RobotError::MissingJoint { .. }) | Error::Decomposition { .. }
            if settings.planes.is_some() =>
        {
            "planes"
        }
        _ => return error,
    };
    let line = key_line(&origin.text, key).unwrap_or(0);
    RobotError::Settings { path: origin.path.clone(), message: format!("line {line}, key `{key}`: {error}") }
        .into()
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use super::*;

    fn robot_path(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/robots").join(name)
    }

    #[test]
    fn mass_hanging_below_the_tip_is_warned_of_and_the_bundled_robots_have_none() {
        let text = std::fs::read_to_string(robot_path("cp7.urdf")).unwrap();
        let gripper = r#"<link name="gripper"><inertial><origin xyz="0 0 0.05"/><mass value="0.3"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
<joint name="gripper_mount" type="fixed"><parent link="cp7_tool"/><child link="gripper"/></joint>
<link name="finger"><inertial><mass value="0.05"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial></link>
<joint name="finger_joint" type="prismatic"><parent link="gripper"/><child link="finger"/><axis xyz="1 0 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>
</robot>"#;
        let with_gripper = text.replace("</robot>", gripper);
        let robot = urdf_rs::read_from_string(&with_gripper).unwrap();
        let w = mass_below_tip(&robot, "cp7_tool").expect("a warning");
        assert!(w.starts_with("links below the tip link cp7_tool carry 0.350 kg (gripper, finger)"), "{w}");
        for name in ["cp7.urdf", "kuka_iiwa.urdf", "franka_panda.urdf", "xarm7.urdf"] {
            let model = load_robot(&robot_path(name)).unwrap();
            assert!(
                !model.warnings().iter().any(|w| w.contains("below the tip")),
                "{name}: {:?}",
                model.warnings()
            );
        }
    }
}
