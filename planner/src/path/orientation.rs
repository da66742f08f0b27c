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
        /// Per piece, the unit normal of the workpiece's surface at its start and its end
        /// (they differ on a blend between legs of different normals: turned from one to the
        /// other at a constant rate over the blend's length).
        normals: Vec<(Vector3<f64>, Vector3<f64>)>,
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

/// The seam frame's columns and their derivatives along the path at `local`, for the surface
/// normal `n` and its rate along the path `dn`.
fn seam_frame(n: &Vector3<f64>, dn: &Vector3<f64>, local: &Local) -> ([Vector3<f64>; 3], [Vector3<f64>; 3]) {
    let (t, dt) = (local.tangent, local.curvature);
    let u = n - t * n.dot(&t);
    let du = dn - t * (dn.dot(&t) + n.dot(&dt)) - dt * n.dot(&t);
    let len = u.norm();
    let hat = u / len;
    let z = -hat;
    let dz = -(du - hat * hat.dot(&du)) / len;
    let y = z.cross(&t);
    let dy = dz.cross(&t) + z.cross(&dt);
    ([t, y, z], [dt, dy, dz])
}

/// The surface normal `sigma` along a piece of `length_m` whose normal turns from `a` to `b`,
/// and its rate per metre.
fn normal_at(a: &Vector3<f64>, b: &Vector3<f64>, sigma: f64, length_m: f64) -> (Vector3<f64>, Vector3<f64>) {
    let axis = a.cross(b);
    let angle = axis.norm().atan2(a.dot(b));
    if angle < 1e-12 || length_m <= 0.0 {
        return (*a, Vector3::zeros());
    }
    let axis = axis / axis.norm();
    let rate = angle / length_m;
    let n = Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(axis), rate * sigma) * a;
    (n, axis.cross(&n) * rate)
}

impl Orientation {
    /// The seam rule with the surface normal at each piece's start and end,
    /// `work_angle_rad` and `travel_angle_rad` (push positive).
    ///
    /// # Errors
    /// A zero normal, or a blend between opposite normals (no turn from one to the other is
    /// defined), naming the piece.
    pub fn seam(
        normals: &[(Vector3<f64>, Vector3<f64>)],
        work_angle_rad: f64,
        travel_angle_rad: f64,
    ) -> Result<Self> {
        let tool = |what: String| Error::InvalidPath { part: super::PathPart::Tool, what };
        let mut unit = Vec::with_capacity(normals.len());
        for (i, (a, b)) in normals.iter().enumerate() {
            let (Some(a), Some(b)) = (a.try_normalize(1e-12), b.try_normalize(1e-12)) else {
                return Err(tool(format!("piece {}: the surface normal must not be zero", i + 1)));
            };
            if a.dot(&b) < -1.0 + 1e-9 {
                return Err(tool(format!(
                    "piece {}: the surface normals on either side of it are opposite; no turn from one to the other is defined",
                    i + 1
                )));
            }
            unit.push((a, b));
        }
        let tilt = Rotation3::from_axis_angle(&Vector3::x_axis(), work_angle_rad)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), travel_angle_rad);
        Ok(Orientation::Seam { normals: unit, tilt })
    }

    /// Checks that the rule is defined along every piece: the seam frame needs the travel
    /// off the surface normal.
    ///
    /// # Errors
    /// The first piece where the travel runs along the surface normal (to within 1e-3 rad).
    pub fn check(&self, pieces: &[Piece]) -> Result<()> {
        if let Orientation::Seam { normals, .. } = self {
            for (i, p) in pieces.iter().enumerate() {
                let steps = if p.kind == PieceKind::Line && normals[i].0 == normals[i].1 { 1 } else { 16 };
                for j in 0..=steps {
                    let sigma = p.length_m * f64::from(j) / f64::from(steps);
                    let t = p.at(sigma).tangent;
                    let (n, _) = normal_at(&normals[i].0, &normals[i].1, sigma, p.length_m);
                    if t.cross(&n).norm() < 1e-3 {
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
    /// the path is at `local`, `sigma` along piece `k`, `piece`.
    pub fn at(
        &self,
        s: f64,
        k: usize,
        sigma: f64,
        piece: &Piece,
        local: &Local,
    ) -> (Rotation3<f64>, Vector3<f64>) {
        match self {
            Orientation::Fixed(r) => (*r, Vector3::zeros()),
            Orientation::Radial { normal } => {
                let z = local.curvature * piece.radius_m;
                (frame(*normal, z.cross(normal), z), *normal / piece.radius_m)
            }
            Orientation::Seam { normals, tilt } => {
                let (n, dn) = normal_at(&normals[k].0, &normals[k].1, sigma, piece.length_m);
                let (e, de) = seam_frame(&n, &dn, local);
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
