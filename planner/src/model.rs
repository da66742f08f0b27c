//! The kinematic model of one arm: chain, configuration planes, limits. Built once, never
//! mutated.

use crate::chain::{Chain, ChainJoint, DOF, JointLimits, JointVector, Pose};
use crate::decompose::{Decomposition, Plane, Role, decompose};
use crate::error::{Error, Result};
use crate::ik::IkSolver;
use crate::settings::{DriveSettings, RobotSettings};

/// Kinematic model of one serial 7-DOF arm, decomposed into configuration planes.
#[derive(Clone, Debug)]
pub struct Model {
    pub(crate) chain: Chain,
    pub(crate) decomposition: Decomposition,
    pub(crate) redundancy_joint: usize,
    pub(crate) link_radius_m: f64,
    pub(crate) drive: DriveSettings,
    /// The closed-form solver, or why this structure has none.
    pub(crate) ik: std::result::Result<IkSolver, String>,
}

impl Model {
    /// Builds the model of `chain` with the planner `settings`.
    ///
    /// # Errors
    /// [`Error::DofMismatch`] unless the chain has seven actuated joints,
    /// [`Error::MissingJoint`] when the redundancy joint is not one of them, and
    /// [`Error::Decomposition`] when the configuration planes cannot be derived.
    pub fn new(chain: Chain, settings: &RobotSettings) -> Result<Self> {
        if chain.joints.len() != DOF {
            return Err(Error::DofMismatch {
                base: chain.base.link.clone(),
                tip: chain.tip_link.clone(),
                found: chain.joints.len(),
                expected: DOF,
            });
        }
        let redundancy_joint =
            chain.joints.iter().position(|j| j.name == settings.redundancy_joint).ok_or_else(|| {
                Error::MissingJoint {
                    joint: settings.redundancy_joint.clone(),
                    base: chain.base.link.clone(),
                    tip: chain.tip_link.clone(),
                }
            })?;
        let decomposition = decompose(&chain, settings.planes.as_deref())?;
        let (zero_frames, tip0) = chain.zero_frames();
        let ik = IkSolver::new(&chain.joints, &zero_frames, tip0, redundancy_joint);
        Ok(Self {
            chain,
            decomposition,
            redundancy_joint,
            link_radius_m: settings.link_radius_m,
            drive: settings.drive,
            ik,
        })
    }

    /// Robot name from the URDF.
    pub fn name(&self) -> &str {
        &self.chain.robot
    }

    /// The underlying chain (joint frames, axes, bodies), for the simulator.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// The actuated joints in chain order.
    pub fn joints(&self) -> &[ChainJoint] {
        &self.chain.joints
    }

    /// Index of the joint called `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.chain.joints.iter().position(|j| j.name == name)
    }

    /// Position, velocity and effort limits of joint `i`.
    pub fn limits(&self, i: usize) -> &JointLimits {
        &self.chain.joints[i].limits
    }

    /// The configuration planes, base -> tip.
    pub fn planes(&self) -> &[Plane] {
        &self.decomposition.planes
    }

    /// Role (roll, swing, prismatic) of joint `i`.
    pub fn role(&self, i: usize) -> Role {
        self.decomposition.roles[i]
    }

    /// Plane index of joint `i`.
    pub fn plane_of(&self, i: usize) -> usize {
        self.decomposition.plane_of[i]
    }

    /// Index of the redundancy joint, whose angle is psi.
    pub fn redundancy_joint(&self) -> usize {
        self.redundancy_joint
    }

    /// Capsule radius around every link segment [m].
    pub fn link_radius_m(&self) -> f64 {
        self.link_radius_m
    }

    /// The `[drive]` section of the robot settings (gains and interface limits the simulator
    /// uses; the planner does not).
    pub fn drive_settings(&self) -> &DriveSettings {
        &self.drive
    }

    /// Whether `q` lies inside every joint's position limits.
    pub fn within_limits(&self, q: &JointVector) -> bool {
        self.chain.joints.iter().zip(q.iter()).all(|(j, &v)| j.limits.contains(v))
    }

    /// Smallest distance of any joint to its nearer position limit [rad or m].
    pub fn limit_margin(&self, q: &JointVector) -> f64 {
        self.chain.joints.iter().zip(q.iter()).map(|(j, &v)| j.limits.margin(v)).fold(f64::INFINITY, f64::min)
    }

    /// Tip pose at q = 0 in the base frame.
    pub fn tip_at_zero(&self) -> Pose {
        self.chain.zero_frames().1
    }
}
