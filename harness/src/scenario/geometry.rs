//! `[robot] collision`, `package_paths` and `srdf`: the robot's collision geometry that the
//! verdict checks, loaded beside the model (planner::geometry).

use std::path::Path;
use std::sync::Arc;

use anyhow::Context as _;
use planner::geometry::{GeometryOptions, RobotGeometry};

use super::schema::{CollisionModel, ScenarioFile};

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
    let geometry = RobotGeometry::load(&urdf, model, &options).with_context(|| at("robot", key))?;
    if !geometry.links.iter().any(planner::geometry::Link::moves) {
        warnings.push(format!(
            "{}: the URDF gives the arm's links no <collision> shapes: the verdict checks the methods' capsule model (radius {} m) instead",
            at("robot", "urdf"),
            model.link_radius_m()
        ));
        return Ok(None);
    }
    let coverage = geometry.coverage(model);
    if infer_radius(model, &coverage) {
        // The primitive-shape inference's word on the radius is answered.
        warnings.retain(|w| !w.contains("link_radius_m defaults to"));
    }
    let r = model.link_radius_m();
    let beyond: Vec<String> = coverage
        .iter()
        .filter(|c| c.needed_radius_m - r > safety_distance_m)
        .map(|c| format!("{} +{:.0} mm", c.link, (c.needed_radius_m - r) * 1e3))
        .collect();
    if !beyond.is_empty() {
        warnings.push(format!(
            "{}: the methods' capsules (radius {r} m around the chain's link segments) leave parts of the real robot uncovered by more than the safety distance {:.0} mm: {}; the methods' avoidance may let them touch what it thinks is clear (the verdict checks the real shapes)",
            at("robot", "urdf"),
            safety_distance_m * 1e3,
            beyond.join(", ")
        ));
    }
    Ok(Some(Arc::new(geometry)))
}

/// An inferred link radius (no settings value) becomes the median, over the chain's own
/// links (not a hand's or tool's below the tip), of the smallest capsule radius that covers
/// each link's shapes, rounded up to the millimetre. The methods plan with one radius: the
/// largest would make them avoid with the bulk of the widest link everywhere (a PR2's shoulder
/// housing needs 0.5 m), the median covers half the links and the warning names the rest.
/// Whether it was inferred here.
fn infer_radius(model: &mut planner::Model, coverage: &[planner::geometry::coverage::LinkCoverage]) -> bool {
    let mut needed: Vec<f64> = coverage.iter().filter(|c| c.on_chain).map(|c| c.needed_radius_m).collect();
    if needed.is_empty() || !model.inferred().iter().any(|i| i.key == "link_radius_m") {
        return false;
    }
    needed.sort_by(f64::total_cmp);
    let n = needed.len();
    let median = if n % 2 == 1 { needed[n / 2] } else { 0.5 * (needed[n / 2 - 1] + needed[n / 2]) };
    let r = (median * 1e3).ceil() / 1e3;
    if !(r > 0.0) {
        return false;
    }
    let why = format!(
        "the median over the chain's {n} links of the smallest capsule radius around the link segments that holds each link's collision shapes ({:.3} to {:.3} m)",
        needed[0],
        needed[n - 1]
    );
    model.set_inferred_link_radius(r, why);
    true
}
