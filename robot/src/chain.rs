//! The serial chain base -> tip as plain geometry: joint frames, axes, limits and bodies.
//!
//! This is what the URDF loader produces and everything else consumes; nothing here knows
//! what a URDF is. Fixed joints are already folded into the joint origins, and the links they
//! attach are merged into one body per actuated joint (as rapier's URDF loader does).

use nalgebra::{IsometryMatrix3, Matrix3, SVector, Unit, Vector3};

/// Number of actuated joints the planner is built for (a 7-DOF redundant arm).
pub const DOF: usize = 7;

/// Joint positions [rad for revolute, m for prismatic], in chain order base -> tip.
pub type JointVector = SVector<f64, DOF>;

/// A rigid transform. Named `a_from_b`, it maps coordinates in frame b to frame a.
pub type Pose = IsometryMatrix3<f64>;

/// Kind of an actuated joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointType {
    /// Rotation about the joint axis [rad].
    Revolute,
    /// Translation along the joint axis [m].
    Prismatic,
}

/// Limits of one actuated joint, from the URDF `<limit>` tag.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position limit [rad or m] (negative infinity for a continuous joint).
    pub lower: f64,
    /// Upper position limit [rad or m] (infinity for a continuous joint).
    pub upper: f64,
    /// Velocity limit [rad/s or m/s].
    pub velocity: f64,
    /// Effort limit [N m or N].
    pub effort: f64,
}

impl JointLimits {
    /// Whether `value` lies inside the position limits (inclusive).
    pub fn contains(&self, value: f64) -> bool {
        value >= self.lower && value <= self.upper
    }

    /// `velocity` clamped to the velocity limit (a limit of 0 means none given), and whether
    /// it had to be [rad/s or m/s].
    pub fn clamp_velocity(&self, velocity: f64) -> (f64, bool) {
        if self.velocity > 0.0 && velocity.abs() > self.velocity {
            (velocity.clamp(-self.velocity, self.velocity), true)
        } else {
            (velocity, false)
        }
    }

    /// Distance of `value` to the nearer position limit [rad or m]; negative outside.
    pub fn margin(&self, value: f64) -> f64 {
        (value - self.lower).min(self.upper - value)
    }

    /// The range a search or a map samples a revolute joint's angle over [rad]: the whole
    /// range between its limits when it is finite and at most [`SAMPLED_RANGE_MAX_RAD`] wide
    /// (the PR2's upper-arm roll, [-3.9, 0.8], reaches past -pi, and -3.5 is not -3.5 + 2 pi
    /// for the joint), else one turn, [-pi, pi], inside the limits (a continuous joint: every
    /// angle is one of that turn's, a turn away).
    pub fn sampled_range(&self) -> (f64, f64) {
        let (lower, upper) = (self.lower, self.upper);
        if lower.is_finite() && upper.is_finite() && upper - lower <= SAMPLED_RANGE_MAX_RAD {
            (lower, upper)
        } else {
            (lower.max(-std::f64::consts::PI), upper.min(std::f64::consts::PI))
        }
    }
}

/// Widest joint range sampled as it is by [`JointLimits::sampled_range`] [rad]: two turns.
pub const SAMPLED_RANGE_MAX_RAD: f64 = 4.0 * std::f64::consts::PI;

/// Passive joint dynamics from the URDF `<dynamics>` tag (zero when absent).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointDynamics {
    /// Viscous damping [N m s/rad or N s/m]: a torque of `-damping * velocity`.
    pub damping: f64,
    /// Dry (Coulomb) friction [N m or N]: the torque needed to start the joint moving, and
    /// the torque that opposes its motion.
    pub friction: f64,
}

/// Mass properties of a body, in the body's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    /// Mass [kg].
    pub mass_kg: f64,
    /// Centre of mass in the body frame [m].
    pub com_body: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in body-frame axes [kg m^2].
    pub inertia_body: Matrix3<f64>,
}

/// A rigid body of the chain: the child link of an actuated joint (or the base link) with
/// every link attached to it by fixed joints along the chain.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Name of the link whose frame is the body frame.
    pub link: String,
    /// Links merged into this body through fixed joints (including `link`).
    pub merged_links: Vec<String>,
    /// Merged mass properties; `None` when no merged link declares an `<inertial>`.
    pub inertial: Option<Inertial>,
}

/// One actuated joint of the chain.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainJoint {
    /// Joint name from the URDF.
    pub name: String,
    /// Revolute or prismatic.
    pub joint_type: JointType,
    /// Position, velocity and effort limits.
    pub limits: JointLimits,
    /// Viscous damping and dry friction.
    pub dynamics: JointDynamics,
    /// Joint frame in the frame of the previous body (fixed joints in between folded in).
    pub parent_from_joint: Pose,
    /// Joint axis in the joint frame (unit).
    pub axis: Unit<Vector3<f64>>,
    /// The body this joint moves; its frame is the joint frame.
    pub child: Body,
}

/// The serial chain from the base link to the tip link.
#[derive(Clone, Debug, PartialEq)]
pub struct Chain {
    /// Robot name from the URDF.
    pub robot: String,
    /// The base body (root of the chain, fixed to the world).
    pub base: Body,
    /// Actuated joints in order base -> tip.
    pub joints: Vec<ChainJoint>,
    /// Name of the tip link.
    pub tip_link: String,
    /// Tip link frame in the frame of the last body.
    pub last_body_from_tip: Pose,
}

/// A link segment: the line between two consecutive joint origins (or the last joint and the
/// tip), fixed in one body. The capsules of obstacle checks and collisions are built on these.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkSegment {
    /// Index of the body (the child of joint `body`) that carries the segment.
    pub body: usize,
    /// Start point in the body frame [m] (the body's joint origin).
    pub start_body: Vector3<f64>,
    /// End point in the body frame [m] (the next joint's origin, or the tip).
    pub end_body: Vector3<f64>,
}

impl Chain {
    /// The non-degenerate link segments, one per body at most, base -> tip. Together they are
    /// the same polyline as the configuration planes' link segments.
    pub fn link_segments(&self) -> Vec<LinkSegment> {
        let n = self.joints.len();
        (0..n)
            .filter_map(|i| {
                let end = match self.joints.get(i + 1) {
                    Some(next) => next.parent_from_joint.translation.vector,
                    None => self.last_body_from_tip.translation.vector,
                };
                (end.norm() > 1e-9).then_some(LinkSegment {
                    body: i,
                    start_body: Vector3::zeros(),
                    end_body: end,
                })
            })
            .collect()
    }

    /// Base-frame pose of every body (the frame of its joint, URDF convention) for `q`, by the
    /// plain product of joint transforms (independent of the configuration-plane walk).
    pub fn body_poses(&self, q: &JointVector) -> Vec<Pose> {
        self.body_poses_iter(q).collect()
    }

    /// [`Self::body_poses`] one body at a time, base -> tip, without collecting them: what the
    /// simulator's drives use every tick, where a heap vector per tick is a cost for nothing.
    pub fn body_poses_iter<'a>(&'a self, q: &'a JointVector) -> impl Iterator<Item = Pose> + 'a {
        let mut base_from_body = Pose::identity();
        self.joints.iter().zip(q.iter()).map(move |(j, &v)| {
            let motion = match j.joint_type {
                JointType::Revolute => Pose::from_parts(
                    nalgebra::Translation3::identity(),
                    nalgebra::Rotation3::from_axis_angle(&j.axis, v),
                ),
                JointType::Prismatic => Pose::from_parts(
                    nalgebra::Translation3::from(j.axis.into_inner() * v),
                    nalgebra::Rotation3::identity(),
                ),
            };
            base_from_body = base_from_body * j.parent_from_joint * motion;
            base_from_body
        })
    }

    /// Base-frame pose of every joint frame at `q = 0`, and the tip pose at `q = 0`.
    pub fn zero_frames(&self) -> (Vec<Pose>, Pose) {
        let mut base_from_body = Pose::identity();
        let mut frames = Vec::with_capacity(self.joints.len());
        for joint in &self.joints {
            base_from_body *= joint.parent_from_joint;
            frames.push(base_from_body);
        }
        (frames, base_from_body * self.last_body_from_tip)
    }
}
