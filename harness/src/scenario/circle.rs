//! The task's circle from `[task]`, in either of its two forms: three points on it (`p1_m`,
//! `p2_m`, `p3_m`: the turn starts at P1 and runs towards P2), or its centre, radius and normal
//! (`centre_m`, `radius_m`, `normal`, with `start_angle_rad`: the turn runs counter-clockwise
//! about the normal from the base x axis projected onto the plane, turned by the start angle).
//! Either form takes `tool_roll_rad`, the tool's turn about its own axis. One form, whole:
//! keys of both, or a form with a key missing, are refused naming the key.

use anyhow::{anyhow, bail};
use nalgebra::Vector3;
use planner::path::{Circle, ToolAxis};

use super::schema::TaskSection;

/// How far from the base a task's point may be [m]: beyond it a number is a typo or a unit
/// error, not a task.
pub const TASK_EXTENT_M: f64 = 1000.0;

/// The key that places the circle in messages about it: `p1_m`, or `centre_m` in the centre
/// form.
pub fn circle_key(t: &TaskSection) -> &'static str {
    if t.p1_m.is_none() && t.centre_m.is_some() { "centre_m" } else { "p1_m" }
}

/// The circle of `t` at `speed_m_s`, its radius times `radius_scale` about its centre;
/// `at(key)` names a key's file and line for messages.
///
/// # Errors
/// Both forms mixed, a form with a key missing, degenerate points, a non-positive radius or a
/// zero normal, each naming its key.
pub fn circle_of(
    t: &TaskSection,
    speed_m_s: f64,
    radius_scale: f64,
    axis: ToolAxis,
    at: &dyn Fn(&str) -> String,
) -> anyhow::Result<Circle> {
    let points = [("p1_m", t.p1_m), ("p2_m", t.p2_m), ("p3_m", t.p3_m)];
    let centre_form = [
        ("centre_m", t.centre_m.is_some()),
        ("radius_m", t.radius_m.is_some()),
        ("normal", t.normal.is_some()),
        ("start_angle_rad", t.start_angle_rad.is_some()),
    ];
    // Each number where it is written: an infinite point or a huge scale was blamed on the
    // speed by the circle's own checks.
    let centre = [("centre_m", t.centre_m)];
    for (key, p) in points.iter().chain(&centre) {
        if let Some(p) = p.filter(|p| !p.iter().all(|v| v.is_finite() && v.abs() <= TASK_EXTENT_M)) {
            bail!("{}: {p:?} must be finite coordinates within {TASK_EXTENT_M} m of the base", at(key));
        }
    }
    if !(radius_scale.is_finite() && radius_scale > 0.0) {
        bail!("{}: {radius_scale} must be a positive number", at("radius_scale"));
    }
    let given_point = points.iter().find(|(_, p)| p.is_some()).map(|(k, _)| *k);
    let given_centre = centre_form.iter().find(|(_, g)| *g).map(|(k, _)| *k);
    let circle = match (given_point, given_centre) {
        (Some(p), Some(c)) => bail!(
            "{}: the circle is given by three points or by its centre, radius and normal, not both ({p} is given too)",
            at(c)
        ),
        (None, None) => {
            bail!("{}: no circle: give p1_m, p2_m and p3_m, or centre_m, radius_m and normal", at("p1_m"))
        }
        (Some(_), None) => {
            let [p1, p2, p3] = points.map(|(key, p)| p.map(Vector3::from).ok_or(key));
            let missing = [&p1, &p2, &p3].into_iter().find_map(|p| p.err());
            if let Some(key) = missing {
                bail!("{}: missing; the three-point form needs p1_m, p2_m and p3_m", at(key));
            }
            let (p1, p2, p3) = (p1.unwrap_or_default(), p2.unwrap_or_default(), p3.unwrap_or_default());
            let through = |p1, p2, p3| {
                Circle::through(p1, p2, p3, speed_m_s, axis).map_err(|e| anyhow!("{}: {e}", at("p1_m")))
            };
            let given = through(p1, p2, p3)?;
            if radius_scale == 1.0 {
                given
            } else {
                let c = given.centre;
                let scaled = |p: Vector3<f64>| c + (p - c) * radius_scale;
                through(scaled(p1), scaled(p2), scaled(p3))?
            }
        }
        (None, Some(_)) => {
            let (Some(centre), Some(radius), Some(normal)) = (t.centre_m, t.radius_m, t.normal) else {
                let key = [("centre_m", t.centre_m.is_none()), ("radius_m", t.radius_m.is_none())]
                    .into_iter()
                    .find(|(_, missing)| *missing)
                    .map_or("normal", |(k, _)| k);
                bail!("{}: missing; the centre form needs centre_m, radius_m and normal", at(key));
            };
            let key = if !(radius > 0.0 && radius.is_finite()) { "radius_m" } else { "normal" };
            Circle::about(
                centre.into(),
                radius * radius_scale,
                normal.into(),
                t.start_angle_rad.unwrap_or(0.0),
                speed_m_s,
                axis,
            )
            .map_err(|e| anyhow!("{}: {e}", at(key)))?
        }
    };
    if circle.radius_m > TASK_EXTENT_M {
        let key = if radius_scale == 1.0 { circle_key(t) } else { "radius_scale" };
        bail!(
            "{}: the circle's radius would be {:.3e} m, beyond {TASK_EXTENT_M} m: no arm reaches that",
            at(key),
            circle.radius_m
        );
    }
    Ok(circle.with_tool_roll(t.tool_roll_rad.unwrap_or(0.0)))
}
