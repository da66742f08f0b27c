//! `[robot] collision`, `package_paths` and `srdf`: the robot's collision geometry that the
//! verdict checks, loaded beside the model (robot::geometry).

use std::path::Path;
use std::sync::Arc;

use anyhow::Context as _;
use robot::geometry::{GeometryOptions, RobotGeometry};

use super::schema::{CollisionModel, LinkModel, ScenarioFile};

/// A warning of the robot's model as the scenario gives it: with the place of `[robot] urdf`.
pub fn urdf_warning(at: &dyn Fn(&str, &str) -> String, warning: &str) -> String {
    format!("{}: {warning}", at("robot", "urdf"))
}

/// The geometry of `file`'s robot, or `None` for the capsule model (on purpose, or because
/// the URDF gives the arm no shapes); what deserves a word goes to `warnings`.
///
/// # Errors
/// A mesh that cannot be found or read, a bad SRDF or `[collision]` table: named with the
/// scenario's `[robot]` key.
pub fn geometry_of(
    file: &ScenarioFile,
    dir: &Path,
    model: &mut planner::Model,
    safety_distance_m: f64,
    at: &dyn Fn(&str, &str) -> String,
    warnings: &mut Vec<String>,
) -> anyhow::Result<Option<Arc<RobotGeometry>>> {
    let robot = &file.robot;
    if robot.collision == CollisionModel::Capsules {
        warnings.push(format!(
            "{}: capsules: the verdict (contacts, clearance, safety marks) checks the methods' capsule model of radius {} m around the chain's link segments, not the URDF's collision shapes, on purpose",
            at("robot", "collision"),
            model.link_radius_m()
        ));
        return Ok(None);
    }
    let options = GeometryOptions {
        package_paths: robot.package_paths.iter().map(|p| dir.join(p)).collect(),
        srdf: robot.srdf.as_ref().map(|p| dir.join(p)),
        settings_file: robot.settings.as_ref().map(|p| dir.join(p)),
    };
    let urdf = dir.join(&robot.urdf);
    let key = if robot.srdf.is_some() { "srdf" } else { "urdf" };
    let geometry = RobotGeometry::load(&urdf, model.chain(), &options).with_context(|| at("robot", key))?;
    if !geometry.links.iter().any(robot::geometry::Link::moves) {
        warnings.push(format!(
            "{}: the URDF gives the arm's links no <collision> shapes: the verdict checks the methods' capsule model (radius {} m) instead",
            at("robot", "urdf"),
            model.link_radius_m()
        ));
        return Ok(None);
    }
    let fitted = robot.link_model == LinkModel::Fitted;
    let radius_warning = model.radius_warning().map(|w| urdf_warning(at, w));
    if planner::link_fit::fit_link_model(&geometry, model, fitted) {
        // The primitive-shape inference's word on the radius is answered.
        warnings.retain(|w| Some(w) != radius_warning.as_ref());
    }
    let beyond: Vec<String> = planner::link_fit::coverage(&geometry, model)
        .iter()
        .filter(|c| c.uncovered_m > safety_distance_m)
        .map(|c| format!("{} +{:.0} mm", c.link, c.uncovered_m * 1e3))
        .collect();
    if !beyond.is_empty() {
        warnings.push(format!(
            "{}: the methods' link model (capsules of radius {} m around the chain's link segments{}) leaves parts of the real robot uncovered by more than the safety distance {:.0} mm: {}; the methods' avoidance may let them touch what it thinks is clear (the verdict checks the real shapes)",
            at("robot", if fitted { "urdf" } else { "link_model" }),
            model.link_radius_m(),
            if fitted { "" } else { " only: [robot] link_model = \"capsules\"" },
            safety_distance_m * 1e3,
            beyond.join(", ")
        ));
    }
    Ok(Some(Arc::new(geometry)))
}
