//! Automatic configuration-plane decomposition of a serial chain (DESIGN 3.1-3.2).
//!
//! Every actuated joint is classified from the chain's geometry at q = 0, walking base -> tip:
//! - a revolute joint whose axis is parallel to the current plane's normal is a *swing* of that
//!   plane (the first swing after a roll fixes the normal: any axis perpendicular to the roll
//!   axis will do);
//! - otherwise the joint opens a new plane. It is a *roll* when its axis lies in the current
//!   plane and the next joint can be the first swing of a plane through that axis (its axis
//!   perpendicular to the roll axis and its URDF origin in that plane). Otherwise the chain has a
//!   *fixed twist* (the paper's "connecting angle"): a constant rotation about the last link's
//!   line that turns the plane so that the joint becomes its first swing;
//! - a prismatic joint translates inside the current plane.
//!
//! Only the joint axis lines matter for revolute kinematics, so the classification uses the
//! axis lines and the URDF joint origins as the joint centres (where the links meet). Whatever
//! fits none of these rules is refused with the joint's name and the reason. The grouping can be
//! forced by the settings' `planes` override when a description is ambiguous.

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::error::{Error, Result};
use robot::chain::{Chain, JointType, Pose};

/// Tolerance of the parallel / perpendicular axis tests [rad]: real URDFs write right angles
/// rounded (1.5708, 1.57079632679), which are off by up to a few 1e-6 rad; no design angle
/// is within 1e-3 rad of a right angle without meaning one.
pub const ANGLE_TOL: f64 = 1e-3;
/// Tolerance of the coplanarity and intersection tests [m]: the rounded angles above move a
/// joint centre a few micrometres off its plane over a link of a few decimetres.
pub const DISTANCE_TOL: f64 = 1e-5;

/// What starts a configuration plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PlaneRoll {
    /// An actuated roll joint (index into the chain's joints).
    Joint(usize),
    /// A fixed twist about the line of the previous link: a roll joint with a constant angle.
    FixedTwist {
        /// Angle from the previous plane's normal to this plane's normal about the twist
        /// axis [rad].
        angle_rad: f64,
    },
}

/// A swing or prismatic joint inside a plane, at q = 0, in plane coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneElement {
    /// Index of the joint in the chain.
    pub joint: usize,
    /// Joint centre (URDF origin) in plane coordinates at q = 0 [m]; its y component is the
    /// sideways bias of a virtual plane.
    pub centre: Vector3<f64>,
    /// Joint axis in plane coordinates (unit). For a swing this is +-y up to the URDF's
    /// rounding; the exact axis is kept so that FK reproduces the URDF exactly.
    pub axis: Vector3<f64>,
    /// Swing (revolute) or prismatic.
    pub joint_type: JointType,
}

/// One configuration plane: frame F_i at q = 0, its joints and its terminal.
#[derive(Clone, Debug, PartialEq)]
pub struct Plane {
    /// The roll joint or fixed twist that starts the plane.
    pub roll: PlaneRoll,
    /// Swing and prismatic joints in order.
    pub elements: Vec<PlaneElement>,
    /// Plane frame at q = 0 in the base frame: origin O_i on the roll axis, z_i along the roll
    /// axis, y_i along the plane normal, x_i = y_i x z_i.
    pub base_from_plane_zero: Pose,
    /// Terminal (the next plane's origin, or the tip for the last plane) in plane coordinates
    /// at q = 0 [m].
    pub terminal: Vector3<f64>,
    /// Orientation of the next plane's frame (or of the tip frame) relative to this plane's
    /// frame at q = 0: the constant part of the paper's eq. 7 transform.
    pub terminal_rotation: Matrix3<f64>,
}

impl Plane {
    /// Whether the plane is virtual: some joint centre or the terminal lies off the plane
    /// (the paper's bias of sequential swing axes, eq. 10).
    pub fn is_virtual(&self) -> bool {
        self.bias_m().abs() > DISTANCE_TOL
    }

    /// Largest sideways offset of a joint centre or the terminal from the plane [m].
    pub fn bias_m(&self) -> f64 {
        self.elements
            .iter()
            .map(|e| e.centre.y)
            .chain(std::iter::once(self.terminal.y))
            .fold(0.0, |acc: f64, y| if y.abs() > acc.abs() { y } else { acc })
    }
}

/// Role of an actuated joint in the decomposition.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// Starts a plane; rotates it about its z axis.
    Roll,
    /// Rotates inside a plane about its normal.
    Swing,
    /// Translates inside a plane.
    Prismatic,
}

/// Result of the decomposition.
#[derive(Clone, Debug, PartialEq)]
pub struct Decomposition {
    /// Planes base -> tip.
    pub planes: Vec<Plane>,
    /// Role of every joint.
    pub roles: Vec<Role>,
    /// Plane index of every joint.
    pub plane_of: Vec<usize>,
}

struct Line {
    axis: Vector3<f64>,
    point: Vector3<f64>,
    joint_type: JointType,
}

struct Building {
    roll: PlaneRoll,
    origin: Vector3<f64>,
    z: Vector3<f64>,
    normal: Option<Vector3<f64>>,
    elements: Vec<usize>,
    last_centre: Vector3<f64>,
}

fn parallel(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    a.cross(b).norm() <= ANGLE_TOL
}

fn perpendicular(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    a.dot(b).abs() <= ANGLE_TOL
}

/// Decomposes `chain` into configuration planes; `planes_override` forces the grouping.
///
/// # Errors
/// [`Error::Decomposition`] naming the joint where no rule applies, or where the override
/// asks for something the geometry does not allow.
pub fn decompose(chain: &Chain, planes_override: Option<&[Vec<String>]>) -> Result<Decomposition> {
    let (frames, tip_zero) = chain.zero_frames();
    let lines: Vec<Line> = chain
        .joints
        .iter()
        .zip(&frames)
        .map(|(j, f)| Line {
            axis: f.rotation * j.axis.into_inner(),
            point: f.translation.vector,
            joint_type: j.joint_type,
        })
        .collect();

    let starts_plane = match planes_override {
        Some(groups) => Some(override_starts(chain, groups)?),
        None => None,
    };
    let planes = group_into_planes(chain, &lines, starts_plane.as_deref())?;
    let frames_zero = plane_frames_zero(&planes);
    Ok(in_plane_coordinates(&planes, &lines, &frames_zero, &tip_zero))
}

/// Walks the joints base -> tip and groups them into planes: each joint joins the open plane
/// when it fits there (and the override, `starts_plane`, does not start a new one), else
/// opens the next plane; refused, naming the joint, when it can do neither.
fn group_into_planes(chain: &Chain, lines: &[Line], starts_plane: Option<&[bool]>) -> Result<Vec<Building>> {
    let name = |i: usize| chain.joints[i].name.clone();
    let fail = |i: usize, reason: String| Error::Decomposition { joint: name(i), reason };
    let mut planes: Vec<Building> = Vec::new();
    for i in 0..lines.len() {
        let forced = starts_plane.map(|s| s[i]);
        let fits = match planes.last_mut() {
            Some(cur) if forced != Some(true) => fits_in_plane(cur, &lines[i]),
            Some(_) => Err("the plane override starts a new plane here".into()),
            None => Err("no plane is open yet".into()),
        };
        match (fits, forced) {
            (Ok(()), _) => {
                let cur = planes.last_mut().expect("fits implies an open plane");
                cur.elements.push(i);
                cur.last_centre = lines[i].point;
            }
            (Err(reason), Some(false)) => {
                return Err(fail(
                    i,
                    format!("the plane override keeps it in the current plane, but {reason}"),
                ));
            }
            (Err(in_plane_reason), _) => {
                let strict = forced.is_none();
                let next = lines.get(i + 1);
                let opened = open_plane(planes.last_mut(), i, &lines[i], next, strict).map_err(|reason| {
                    fail(i, format!("{in_plane_reason}; and it cannot start a plane: {reason}"))
                })?;
                planes.push(opened);
            }
        }
    }
    Ok(planes)
}

/// Every plane's frame at q = 0 in the base frame: z along the roll axis, y along the normal
/// (for a plane whose normal no swing fixed, the default after the previous plane's).
fn plane_frames_zero(planes: &[Building]) -> Vec<Pose> {
    let mut frames_zero = Vec::with_capacity(planes.len());
    for (k, p) in planes.iter().enumerate() {
        let normal = match p.normal {
            Some(n) => n,
            None => default_normal(&p.z, planes.get(k.wrapping_sub(1)).and_then(|q| q.normal)),
        };
        let y = (normal - p.z * normal.dot(&p.z)).normalize();
        let x = y.cross(&p.z);
        let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, p.z]));
        frames_zero.push(Pose::from_parts(p.origin.into(), r));
    }
    frames_zero
}

/// The finished decomposition: elements and terminals in plane coordinates, fixed twists'
/// angles from the frames on either side, and every joint's role and plane.
fn in_plane_coordinates(
    planes: &[Building],
    lines: &[Line],
    frames_zero: &[Pose],
    tip_zero: &Pose,
) -> Decomposition {
    let mut roles = vec![Role::Swing; lines.len()];
    let mut plane_of = vec![0; lines.len()];
    let mut out = Vec::with_capacity(planes.len());
    for (k, p) in planes.iter().enumerate() {
        let f = &frames_zero[k];
        let next = frames_zero.get(k + 1).unwrap_or(tip_zero);
        if let PlaneRoll::Joint(j) = p.roll {
            roles[j] = Role::Roll;
            plane_of[j] = k;
        }
        let elements = p
            .elements
            .iter()
            .map(|&j| {
                plane_of[j] = k;
                roles[j] = match lines[j].joint_type {
                    JointType::Revolute => Role::Swing,
                    JointType::Prismatic => Role::Prismatic,
                };
                PlaneElement {
                    joint: j,
                    centre: f.inverse_transform_point(&lines[j].point.into()).coords,
                    axis: f.inverse_transform_vector(&lines[j].axis),
                    joint_type: lines[j].joint_type,
                }
            })
            .collect();
        let roll = match p.roll {
            PlaneRoll::FixedTwist { .. } => {
                let prev_normal = frames_zero[k - 1].rotation * Vector3::y();
                let this_normal = f.rotation * Vector3::y();
                let angle = prev_normal.cross(&this_normal).dot(&p.z).atan2(prev_normal.dot(&this_normal));
                PlaneRoll::FixedTwist { angle_rad: angle }
            }
            roll => roll,
        };
        out.push(Plane {
            roll,
            elements,
            base_from_plane_zero: *f,
            terminal: f.inverse_transform_point(&next.translation.vector.into()).coords,
            terminal_rotation: f.rotation.matrix().transpose() * next.rotation.matrix(),
        });
    }
    Decomposition { planes: out, roles, plane_of }
}

/// For each joint, whether the override starts a new plane there.
fn override_starts(chain: &Chain, groups: &[Vec<String>]) -> Result<Vec<bool>> {
    let flat: Vec<&String> = groups.iter().flatten().collect();
    let names: Vec<&String> = chain.joints.iter().map(|j| &j.name).collect();
    if flat != names {
        let joint = flat
            .iter()
            .zip(&names)
            .find(|(a, b)| a != b)
            .map(|(a, _)| (*a).clone())
            .unwrap_or_else(|| flat.last().map_or_else(String::new, |s| (*s).clone()));
        return Err(Error::Decomposition {
            joint,
            reason: format!(
                "the plane override must list every actuated joint once, in chain order: {}",
                names.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")
            ),
        });
    }
    let mut starts = Vec::with_capacity(names.len());
    for g in groups {
        if g.is_empty() {
            return Err(Error::Decomposition {
                joint: String::new(),
                reason: "the plane override has an empty plane".into(),
            });
        }
        starts.push(true);
        starts.extend(std::iter::repeat_n(false, g.len() - 1));
    }
    Ok(starts)
}

fn fits_in_plane(cur: &mut Building, line: &Line) -> std::result::Result<(), String> {
    match (line.joint_type, cur.normal) {
        (JointType::Revolute, Some(n)) => {
            if parallel(&line.axis, &n) {
                Ok(())
            } else {
                Err(format!("its axis {:.6?} is not parallel to the plane normal {:.6?}", line.axis, n))
            }
        }
        (JointType::Revolute, None) => {
            if perpendicular(&line.axis, &cur.z) {
                cur.normal = Some(line.axis);
                Ok(())
            } else {
                Err(format!("its axis {:.6?} is not perpendicular to the roll axis {:.6?}", line.axis, cur.z))
            }
        }
        (JointType::Prismatic, Some(n)) => {
            if perpendicular(&line.axis, &n) {
                Ok(())
            } else {
                Err(format!("its axis {:.6?} leaves the plane (normal {:.6?})", line.axis, n))
            }
        }
        (JointType::Prismatic, None) => {
            if parallel(&line.axis, &cur.z) {
                Ok(())
            } else {
                Err("a prismatic joint right after a roll must translate along the roll axis".into())
            }
        }
    }
}

fn open_plane(
    cur: Option<&mut Building>,
    i: usize,
    line: &Line,
    next: Option<&Line>,
    strict: bool,
) -> std::result::Result<Building, String> {
    if line.joint_type == JointType::Prismatic {
        return Err("a prismatic joint cannot start a configuration plane".into());
    }
    // Roll: the axis lies in (or parallel to, for a virtual plane) the current plane.
    let roll_basic = match cur.as_deref() {
        None => Ok(()),
        Some(Building { normal: Some(n), .. }) if !perpendicular(&line.axis, n) => {
            Err(format!("its axis is not in the current plane (normal {n:.6?})"))
        }
        Some(Building { normal: Some(_), .. }) => Ok(()),
        // Two rolls in a row: the current plane is the one spanned by both axes.
        Some(b) if b.z.cross(&line.axis).norm() <= ANGLE_TOL => {
            Err("it is collinear with the previous roll axis".to_string())
        }
        Some(_) => Ok(()),
    };
    // The next joint must be able to become the first swing of a plane through this axis.
    let lookahead = match next {
        None => Ok(()),
        Some(n) if n.joint_type == JointType::Prismatic => {
            if parallel(&n.axis, &line.axis) {
                Ok(())
            } else {
                Err("the next joint translates off the roll axis".to_string())
            }
        }
        Some(n) if !perpendicular(&n.axis, &line.axis) => {
            Err("the next joint's axis is not perpendicular to it".to_string())
        }
        Some(n) if (n.point - line.point).dot(&n.axis).abs() > DISTANCE_TOL => {
            Err("the next joint's centre lies off the plane it would span".to_string())
        }
        Some(_) => Ok(()),
    };
    // Fixed twist about the last link's line, after which this joint is the first swing.
    let twist = match cur.as_deref() {
        None => Err("there is no plane before it to twist".to_string()),
        Some(Building { normal: None, .. }) => Err("the current plane has no normal yet".to_string()),
        Some(Building { normal: Some(n), last_centre, .. }) => {
            let d = n.cross(&line.axis);
            if d.norm() <= ANGLE_TOL {
                Err("its axis is parallel to the plane normal".to_string())
            } else {
                let c = *last_centre;
                let d = if d.dot(&(line.point - c)) < 0.0 { -d } else { d }.normalize();
                let off = (line.point - c).dot(&line.axis);
                Ok((
                    Building {
                        roll: PlaneRoll::FixedTwist { angle_rad: 0.0 },
                        origin: c,
                        z: d,
                        normal: Some(line.axis),
                        elements: vec![i],
                        last_centre: line.point,
                    },
                    off,
                ))
            }
        }
    };
    let roll_ok = roll_basic.is_ok() && lookahead.is_ok();
    let twist_ok = matches!(&twist, Ok((_, off)) if off.abs() <= DISTANCE_TOL);
    let relaxed_roll = !strict && roll_basic.is_ok();
    if roll_ok || (!twist_ok && relaxed_roll) {
        if let Some(b) = cur
            && b.normal.is_none()
        {
            b.normal = Some(b.z.cross(&line.axis).normalize());
        }
        return Ok(Building {
            roll: PlaneRoll::Joint(i),
            origin: line.point,
            z: line.axis,
            normal: None,
            elements: Vec::new(),
            last_centre: line.point,
        });
    }
    match twist {
        Ok((b, _)) if twist_ok || !strict => Ok(b),
        Ok((_, off)) => Err(format!(
            "not a roll joint ({}), and a fixed twist about the last link would leave its \
             centre {off:.6} m off the twisted plane",
            roll_basic.and(lookahead).unwrap_err()
        )),
        Err(twist_reason) => Err(format!(
            "not a roll joint ({}), nor a swing after a fixed twist ({twist_reason})",
            roll_basic.and(lookahead).unwrap_err()
        )),
    }
}

/// Normal for a plane without swing joints (a lone roll, like every arm's last joint): the
/// previous plane's normal where it is not along the roll axis, otherwise any perpendicular.
/// The fallback for chains no rule of [`decompose`] covers (axes neither parallel nor
/// perpendicular, like a 55-degree wrist): every joint a plane of its own, rolled by that
/// joint about its axis, with the next joint's frame (or the tip) as its terminal. Exact for
/// FK and the Jacobian like any decomposition, but the planes are not the paper's: the
/// obstacle check then uses 3D distances (`crate::model::ClearanceCheck`).
pub fn one_joint_per_plane(chain: &Chain) -> Decomposition {
    let (frames, tip_zero) = chain.zero_frames();
    let mut previous: Option<Vector3<f64>> = None;
    let mut zero = Vec::with_capacity(frames.len());
    for (j, f) in chain.joints.iter().zip(&frames) {
        let z = (f.rotation * j.axis.into_inner()).normalize();
        let y = default_normal(&z, previous);
        previous = Some(y);
        let x = y.cross(&z);
        zero.push(Pose::from_parts(
            f.translation,
            Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z])),
        ));
    }
    let planes = zero
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let next = zero.get(k + 1).unwrap_or(&tip_zero);
            let local = f.inverse() * next;
            Plane {
                roll: PlaneRoll::Joint(k),
                elements: Vec::new(),
                base_from_plane_zero: *f,
                terminal: local.translation.vector,
                terminal_rotation: *local.rotation.matrix(),
            }
        })
        .collect();
    let n = chain.joints.len();
    Decomposition { planes, roles: vec![Role::Roll; n], plane_of: (0..n).collect() }
}

fn default_normal(z: &Vector3<f64>, previous: Option<Vector3<f64>>) -> Vector3<f64> {
    if let Some(p) = previous {
        let v = p - z * p.dot(z);
        if v.norm() > 1e-3 {
            return v.normalize();
        }
    }
    let trial = if z.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    z.cross(&trial).normalize()
}
