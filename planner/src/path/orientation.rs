//! How the tool is turned along a general path (`tool_axis` in a scenario).
//!
//! Each rule gives the tool's rotation at an arc length and its rate of turn per metre of
//! travel (the angular velocity is that times the speed), so that a sample's angular velocity
//! is what its orientation does (a test differentiates them).

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::geometry::{Local, Piece, PieceKind};
use crate::error::{Error, Result};

/// The tool's orientation rule on a general path.
#[derive(Clone, Debug, PartialEq)]
pub enum Orientation {
    /// One orientation in the base frame throughout (`"fixed"`, `"normal"`): no turn.
    Fixed(Rotation3<f64>),
    /// Tool z towards the arc's centre, tool x along its normal (`"radial"`, one arc only).
    Radial {
        /// The arc's unit normal.
        normal: Vector3<f64>,
    },
    /// The welding convention (`"seam"`): tool x along the travel direction, tool z against
    /// the surface normal, then turned by `tilt` (work angle about tool x, travel angle about
    /// tool y) in the tool frame.
    Seam {
        /// Unit normal of the workpiece's surface.
        surface_normal: Vector3<f64>,
        /// Work angle, then travel angle, as one rotation in the tool frame.
        tilt: Rotation3<f64>,
    },
    /// Orientations at arc lengths (a file's points), turned between them by slerp over arc
    /// length; held before the first and after the last.
    Keys(Vec<(f64, Rotation3<f64>)>),
}

/// The rotation `[x, y, z]` of three orthonormal columns.
fn frame(x: Vector3<f64>, y: Vector3<f64>, z: Vector3<f64>) -> Rotation3<f64> {
    Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]))
}

/// The seam frame's columns and their derivatives along the path at `local`.
fn seam_frame(n: &Vector3<f64>, local: &Local) -> ([Vector3<f64>; 3], [Vector3<f64>; 3]) {
    let (t, dt) = (local.tangent, local.curvature);
    let u = n - t * n.dot(&t);
    let du = -t * n.dot(&dt) - dt * n.dot(&t);
    let len = u.norm();
    let hat = u / len;
    let z = -hat;
    let dz = -(du - hat * hat.dot(&du)) / len;
    let y = z.cross(&t);
    let dy = dz.cross(&t) + z.cross(&dt);
    ([t, y, z], [dt, dy, dz])
}

impl Orientation {
    /// The seam rule with `work_angle_rad` and `travel_angle_rad` (push positive).
    pub fn seam(surface_normal: Vector3<f64>, work_angle_rad: f64, travel_angle_rad: f64) -> Result<Self> {
        let n = surface_normal.try_normalize(1e-12).ok_or_else(|| Error::InvalidPath {
            part: super::PathPart::Tool,
            what: "the surface normal must not be zero".into(),
        })?;
        let tilt = Rotation3::from_axis_angle(&Vector3::x_axis(), work_angle_rad)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), travel_angle_rad);
        Ok(Orientation::Seam { surface_normal: n, tilt })
    }

    /// Checks that the rule is defined along every piece: the seam frame needs the travel
    /// off the surface normal.
    ///
    /// # Errors
    /// The first piece where the travel runs along the surface normal (to within 1e-3 rad).
    pub fn check(&self, pieces: &[Piece]) -> Result<()> {
        if let Orientation::Seam { surface_normal, .. } = self {
            for (i, p) in pieces.iter().enumerate() {
                let steps = if p.kind == PieceKind::Line { 1 } else { 16 };
                for j in 0..=steps {
                    let t = p.at(p.length_m * f64::from(j) / f64::from(steps)).tangent;
                    if t.cross(surface_normal).norm() < 1e-3 {
                        return Err(Error::InvalidPath {
                            part: super::PathPart::Tool,
                            what: format!(
                                "piece {} ({}): the travel runs along the surface normal there, so the seam frame (tool x along the travel, tool z against the normal) is undefined",
                                i + 1,
                                p.kind.name()
                            ),
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// The tool's rotation and its turn per metre of travel [rad/m] at arc length `s`, where
    /// the path is at `local` on `piece`.
    pub fn at(&self, s: f64, piece: &Piece, local: &Local) -> (Rotation3<f64>, Vector3<f64>) {
        match self {
            Orientation::Fixed(r) => (*r, Vector3::zeros()),
            Orientation::Radial { normal } => {
                let z = local.curvature * piece.radius_m;
                (frame(*normal, z.cross(normal), z), *normal / piece.radius_m)
            }
            Orientation::Seam { surface_normal, tilt } => {
                let (e, de) = seam_frame(surface_normal, local);
                let rate = (e[0].cross(&de[0]) + e[1].cross(&de[1]) + e[2].cross(&de[2])) / 2.0;
                (frame(e[0], e[1], e[2]) * tilt, rate)
            }
            Orientation::Keys(keys) => {
                let k = keys.partition_point(|(at, _)| *at <= s);
                if k == 0 {
                    return (keys[0].1, Vector3::zeros());
                }
                if k == keys.len() {
                    return (keys[k - 1].1, Vector3::zeros());
                }
                let ((s0, r0), (s1, r1)) = (keys[k - 1], keys[k]);
                let turn = (r0.inverse() * r1).scaled_axis();
                let share = (s - s0) / (s1 - s0);
                (r0 * Rotation3::new(turn * share), r0 * turn / (s1 - s0))
            }
        }
    }
}
