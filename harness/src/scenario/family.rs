//! Generated layouts in general: what one member is, and the keep-out rules every generated
//! obstacle obeys (and the stricter check that refuses a fixed obstacle no run could pass).
//!
//! An obstacle must leave room for the arm to work, so a generated one is redrawn from its
//! family's stream (at most [`MAX_DRAWS`] times) when any of its parts comes within
//! - twice the link radius of the robot's base column (the segment from the base origin to the
//!   second joint's origin at q = 0), or
//! - the link radius plus the safety distance of the target circle (the tube the tool sweeps,
//!   checked at [`TUBE_SAMPLES`] points), so that the tool can pass.
//!
//! Does not: draw (`super::random`), shift (`super::shift`) or classify (`super::classify`).

use nalgebra::Vector3;
use parry3d_f64::math::{Pose as P3, Vector as V3};
use parry3d_f64::shape::{Ball, Capsule};
use planner::path::Path;
use robot::obstacles::{LayoutSpec, Obstacle};

/// Draws of one obstacle before its region is declared unable to hold it.
pub const MAX_DRAWS: usize = 1000;
/// Points along the circle where the tube rule is checked.
pub const TUBE_SAMPLES: usize = 256;

/// Where in the scenario file a family's key is, for error messages.
pub type Locate<'a> = dyn Fn(&str, &str) -> String + 'a;

/// One generated layout.
#[derive(Clone, Debug)]
pub struct Generated {
    /// `FAMILY#k`.
    pub name: String,
    /// Its obstacles as specs (for reports) ...
    pub spec: LayoutSpec,
    /// ... and built.
    pub obstacles: Vec<Obstacle>,
}

/// What the generation rules keep clear.
#[derive(Clone, Copy, Debug)]
pub struct KeepOut<'a> {
    /// The robot.
    pub model: &'a planner::Model,
    /// The target circle.
    pub circle: &'a Path,
    /// Safety distance of the methods [m].
    pub safety_distance_m: f64,
    /// The robot's own body links as the methods see them (appended to every layout's
    /// obstacles for its classification).
    pub body: &'a [Obstacle],
}

impl KeepOut<'_> {
    /// `obstacles` and the robot's body links after them: what the methods avoid on a layout.
    pub fn world(&self, obstacles: &[Obstacle]) -> Vec<Obstacle> {
        obstacles.iter().chain(self.body).cloned().collect()
    }
}

impl KeepOut<'_> {
    /// Whether `obstacle` keeps clear of the base column (twice the link radius) and the
    /// circle's tube (the link radius plus the safety distance): the rule of generated layouts.
    pub fn allows(&self, obstacle: &Obstacle) -> bool {
        let r = self.model.link_radius_m();
        let (frames, _) = self.model.chain().zero_frames();
        let shoulder = frames.get(1).map_or(Vector3::zeros(), |f| f.translation.vector);
        self.conflict(obstacle, shoulder, 2.0 * r, r + self.safety_distance_m).is_none()
    }

    /// Why `obstacle` cannot be in the way of any run: a part within the link radius plus
    /// `safety_m` (the smallest safety distance of the scenario's methods) of the robot's base
    /// column where it never moves (base origin to the second joint's origin when that lies on
    /// the first joint's axis, else to the first joint's origin), or of the circle, where the
    /// tool's own link must pass: every method's clearance check fails there. `None` when
    /// neither; a fixed layout with such an obstacle is refused at load.
    pub fn blocks_every_run(&self, obstacle: &Obstacle, safety_m: f64) -> Option<String> {
        let r = self.model.link_radius_m() + safety_m;
        let (frames, _) = self.model.chain().zero_frames();
        let origin = |k: usize| frames.get(k).map_or(Vector3::zeros(), |f| f.translation.vector);
        let axis: Vector3<f64> =
            self.model.joints().first().map_or(Vector3::z(), |j| frames[0].rotation * j.axis.into_inner());
        let (j1, j2) = (origin(0), origin(1));
        let off_axis = ((j2 - j1) - axis * axis.dot(&(j2 - j1))).norm();
        let fixed = if off_axis < 1e-6 { j2 } else { j1 };
        self.conflict(obstacle, fixed, r, r)
    }

    /// Why the robot's own body link `link` is in the way of every run: a part the tool's body
    /// is checked against within the link radius plus `safety_m` of the circle, where the tool
    /// must pass (the base column is the body's own: not a conflict). `None` when none is.
    pub fn body_blocks_every_run(&self, link: &Obstacle, safety_m: f64) -> Option<String> {
        let tool = planner::DOF - 1;
        let r = self.model.link_radius_m() + safety_m;
        link.parts.iter().filter(|p| p.checks_body(tool)).find_map(|part| self.tube_conflict(part, r))
    }

    /// Where `part` comes within `tube_radius` of the circle, if it does.
    fn tube_conflict(&self, part: &robot::obstacles::Part, tube_radius: f64) -> Option<String> {
        let ball = Ball::new(tube_radius);
        let duration = self.circle.duration_s();
        let (pose, cuboid) = part.parry();
        (0..TUBE_SAMPLES).find_map(|k| {
            let t = duration * k as f64 / TUBE_SAMPLES as f64;
            let x = self.circle.sample(t).pose.translation.vector;
            let at = P3::from_translation(V3::new(x.x, x.y, x.z));
            parry3d_f64::query::distance(&at, &ball, &pose, &cuboid).is_ok_and(|d| d.distance <= 0.0).then(|| {
                format!(
                    "{} comes within {tube_radius:.3} m of the circle at t = {t:.3} s ({:.0}% of the circle), where the tool must pass",
                    part.name,
                    100.0 * t / duration
                )
            })
        })
    }

    /// The first part of `obstacle` within `column_radius` of the base column (base origin to
    /// `column_end`) or within `tube_radius` of the circle, with where.
    fn conflict(
        &self,
        obstacle: &Obstacle,
        column_end: Vector3<f64>,
        column_radius: f64,
        tube_radius: f64,
    ) -> Option<String> {
        let shoulder = column_end;
        let column = Capsule::new(V3::ZERO, V3::new(shoulder.x, shoulder.y, shoulder.z), column_radius);
        obstacle.parts.iter().find_map(|part| {
            let (pose, cuboid) = part.parry();
            let in_column = parry3d_f64::query::distance(&P3::IDENTITY, &column, &pose, &cuboid)
                .is_ok_and(|d| d.distance <= 0.0);
            // A mesh's piece is judged by itself, not by the box around it that the methods
            // avoid (a bin's floor piece that takes in the foot of a wall has a box that reaches
            // over the whole floor): the verdict measures the piece, and a box that blocks the
            // methods shows in their runs.
            let in_column = in_column
                && (!part.is_mesh_piece() || {
                    let (shape_pose, shape) = part.shape();
                    parry3d_f64::query::distance(&P3::IDENTITY, &column, shape_pose, shape.as_ref())
                        .map_or(true, |d| d.distance <= 0.0)
                });
            if in_column {
                return Some(format!(
                    "{} overlaps the robot's base column (base to the shoulder at {:.3} m, within {column_radius:.3} m)",
                    part.name,
                    shoulder.norm()
                ));
            }
            self.tube_conflict(part, tube_radius)
        })
    }
}
