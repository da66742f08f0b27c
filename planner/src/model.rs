//! The kinematic model of one arm: chain, configuration planes, limits. Built once, never
//! mutated.

use crate::decompose::{Decomposition, Plane, Role, decompose};
use crate::error::{Error, Result};
use crate::ik::IkSolver;
use robot::chain::{Chain, ChainJoint, DOF, JointLimits, JointVector, Pose};
use robot::settings::{DriveSettings, RobotSettings};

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
    /// The numerical solver (`crate::ik::numeric`), always built: the IK when there is no
    /// closed form or when forced ([`Model::with_numerical_ik`]).
    pub(crate) numeric: crate::ik::NumericIk,
    /// Whether IK goes through `numeric`.
    pub(crate) use_numeric: bool,
    /// Why the paper's configuration planes do not apply, when the model fell back to one
    /// joint per plane.
    pub(crate) planes_unavailable: Option<String>,
    /// The settings inferred because no settings file gave them (`crate::infer`).
    pub(crate) inferred: Vec<robot::settings::Inferred>,
    /// Warnings of the inference.
    pub(crate) warnings: Vec<String>,
    /// The one of them that says the link radius defaulted (no primitive shapes on the
    /// moving links), which a radius fitted to the meshes answers.
    pub(crate) radius_warning: Option<String>,
    /// Per plane, per segment: the chain body that carries it (`crate::links`).
    pub(crate) segment_bodies: crate::links::SegmentBodies,
    /// The links the segments' capsules leave uncovered, with their shapes (`crate::links`).
    pub(crate) covers: Vec<crate::links::Cover>,
    /// The arm's own pairs the allowed-collision matrix checks, for the feasibility map.
    pub(crate) self_check: Option<std::sync::Arc<crate::links::SelfCheck>>,
}

/// The IK solver of a robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IkKind {
    /// The closed form of `crate::ik` (intersecting axes at both ends of the six-joint chain).
    ClosedForm,
    /// Damped Newton on the exact chain with psi locked (`crate::ik::numeric`).
    Numerical,
}

impl IkKind {
    /// Name as written in outputs (`closed-form`, `numerical`).
    pub fn name(self) -> &'static str {
        match self {
            IkKind::ClosedForm => "closed-form",
            IkKind::Numerical => "numerical",
        }
    }
}

/// The obstacle check of a robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClearanceCheck {
    /// The paper's check: link segments against obstacle sections in each configuration plane.
    InPlane,
    /// 3D distances between link capsules and obstacle parts (parry3d).
    Capsules3d,
}

impl ClearanceCheck {
    /// Name as written in outputs (`in-plane`, `capsules-3d`).
    pub fn name(self) -> &'static str {
        match self {
            ClearanceCheck::InPlane => "in-plane",
            ClearanceCheck::Capsules3d => "capsules-3d",
        }
    }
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
                joints: chain.joints.iter().map(|j| j.name.as_str()).collect::<Vec<_>>().join(", "),
                base: chain.base.link.clone(),
                tip: chain.tip_link.clone(),
                found: chain.joints.len(),
                expected: DOF,
            });
        }
        if let Some(j) = chain.joints.iter().find(|j| j.joint_type == robot::chain::JointType::Prismatic) {
            return Err(robot::Error::UnsupportedJoint {
                joint: j.name.clone(),
                reason: format!(
                    "is prismatic; the planner expects {DOF} revolute (or continuous) joints between {} and {} (psi is an angle)",
                    chain.base.link, chain.tip_link
                ),
            }
            .into());
        }
        let redundancy_joint = match &settings.redundancy_joint {
            Some(name) => chain.joints.iter().position(|j| j.name == *name).ok_or_else(|| {
                robot::Error::MissingJoint {
                    joint: name.clone(),
                    base: chain.base.link.clone(),
                    tip: chain.tip_link.clone(),
                }
            })?,
            // The inference needs a model to score the candidates (`crate::infer`), so it runs
            // above this one: `crate::loader` resolves the joint before building the model.
            None => {
                return Err(Error::InvalidInput {
                    what: format!(
                        "no redundancy joint given for the chain {} -> {}: name one (redundancy_joint) or load the robot with planner::load_robot, which infers it",
                        chain.base.link, chain.tip_link
                    ),
                });
            }
        };
        let link_radius_m = settings.link_radius_m.unwrap_or(robot::settings::DEFAULT_LINK_RADIUS_M);
        // Chains no rule covers still load, one joint per plane, with the reason kept.
        let (decomposition, planes_unavailable) = match decompose(&chain, settings.planes.as_deref()) {
            Ok(d) => (d, None),
            Err(e) if settings.planes.is_none() => {
                (crate::decompose::one_joint_per_plane(&chain), Some(e.to_string()))
            }
            Err(e) => return Err(e),
        };
        let (zero_frames, tip0) = chain.zero_frames();
        let ik = IkSolver::new(&chain.joints, &zero_frames, tip0, redundancy_joint);
        let mut model = Self {
            chain,
            decomposition,
            redundancy_joint,
            link_radius_m,
            drive: settings.drive,
            use_numeric: ik.is_err(),
            planes_unavailable,
            ik,
            numeric: crate::ik::NumericIk::default(),
            inferred: Vec::new(),
            warnings: Vec::new(),
            radius_warning: None,
            segment_bodies: Vec::new(),
            covers: Vec::new(),
            self_check: None,
        };
        model.segment_bodies = model.compute_segment_bodies();
        let (_, points, axes) = model.joint_frames(&JointVector::zeros());
        model.numeric = crate::ik::NumericIk::new(&model.decomposition, redundancy_joint, &points, &axes);
        Ok(model)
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

    /// The second configuration plane's roll joint (the upper-arm roll of an S-R-S arm), if
    /// that plane has one.
    pub fn upper_arm_roll(&self) -> Option<usize> {
        self.planes().get(1).and_then(|p| match p.roll {
            crate::decompose::PlaneRoll::Joint(j) => Some(j),
            crate::decompose::PlaneRoll::FixedTwist { .. } => None,
        })
    }

    /// Capsule radius around every link segment [m].
    pub fn link_radius_m(&self) -> f64 {
        self.link_radius_m
    }

    /// The chain body that carries segment `segment` of plane `plane`'s polyline (`None`: a
    /// piece of the base, or no such segment).
    pub fn segment_body(&self, plane: usize, segment: usize) -> Option<usize> {
        self.segment_bodies.get(plane).and_then(|s| s.get(segment).copied().flatten())
    }

    /// The links the segments' capsules leave uncovered, with their own shapes, which the
    /// methods avoid with besides the segments (empty until [`Model::set_covers`]).
    pub fn covers(&self) -> &[crate::links::Cover] {
        &self.covers
    }

    /// The methods' link model as 3D shapes fixed in the chain's bodies: every link segment
    /// of the chain as a capsule of the link radius, then every covered link's pieces (what
    /// `diffik` and an external planner's proximity avoid with when the real shapes are not
    /// at hand).
    pub fn link_shapes(&self) -> Vec<crate::links::LinkShape> {
        use parry3d_f64::math::Vector as V3;
        let r = self.link_radius_m;
        let v = |p: &nalgebra::Vector3<f64>| V3::new(p.x, p.y, p.z);
        self.chain
            .link_segments()
            .into_iter()
            .map(|s| crate::links::LinkShape {
                body: s.body,
                shape: parry3d_f64::shape::SharedShape::capsule(v(&s.start_body), v(&s.end_body), r),
                body_from_shape: parry3d_f64::math::Pose::IDENTITY,
                bound_centre: 0.5 * (s.start_body + s.end_body),
                bound_radius_m: 0.5 * (s.end_body - s.start_body).norm() + r,
                segment: Some((s.start_body, s.end_body, r)),
            })
            .chain(self.covers.iter().flat_map(|c| {
                c.pieces.iter().map(|p| crate::links::LinkShape {
                    body: c.body,
                    shape: p.shape.clone(),
                    body_from_shape: p.body_from_shape,
                    bound_centre: p.bound_centre,
                    bound_radius_m: p.bound_radius_m,
                    segment: None,
                })
            }))
            .collect()
    }

    /// Sets the covered links (`robot::geometry::RobotGeometry::covers` takes them from the
    /// robot's collision shapes).
    pub fn set_covers(&mut self, covers: Vec<crate::links::Cover>) {
        self.covers = covers;
    }

    /// The arm's own pairs the feasibility map checks (`None` until [`Model::set_self_check`]).
    pub fn self_check(&self) -> Option<&crate::links::SelfCheck> {
        self.self_check.as_deref()
    }

    /// Sets the arm's own pairs the feasibility map checks (`None`: none).
    pub fn set_self_check(&mut self, check: Option<crate::links::SelfCheck>) {
        self.self_check = check.filter(|c| !c.pairs.is_empty()).map(std::sync::Arc::new);
    }

    /// Whether [`Model::kinematics`] must fill the bodies' poses (covered links or a self-check).
    pub(crate) fn needs_body_poses(&self) -> bool {
        !self.covers.is_empty() || self.self_check.is_some()
    }

    /// Replaces an inferred link radius by `radius_m`, inferred from the robot's collision
    /// geometry for the reason `why` (`robot::geometry::coverage`); a radius the settings
    /// give is kept.
    pub fn set_inferred_link_radius(&mut self, radius_m: f64, why: String) {
        let Some(entry) = self.inferred.iter_mut().find(|i| i.key == "link_radius_m") else { return };
        entry.value = format!("{radius_m}");
        entry.why = why;
        self.link_radius_m = radius_m;
        // The primitive-shape inference's warning is answered.
        if let Some(answered) = self.radius_warning.take() {
            self.warnings.retain(|w| *w != answered);
        }
    }

    /// The warning that the link radius defaulted, while no radius fitted to the robot's
    /// meshes has answered it ([`Model::set_inferred_link_radius`]).
    pub fn radius_warning(&self) -> Option<&str> {
        self.radius_warning.as_deref()
    }

    /// The settings inferred from the URDF because no settings file gave them, with why.
    pub fn inferred(&self) -> &[robot::settings::Inferred] {
        &self.inferred
    }

    /// Warnings of the inference (a defaulted link radius).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Why the robot has no closed-form IK, if it has none (it then uses the numerical solver
    /// of `crate::ik::numeric` and the 3D clearance check).
    pub fn closed_form_unavailable(&self) -> Option<&str> {
        self.ik.as_ref().err().map(String::as_str)
    }

    /// Which IK solver the planner uses for this robot.
    pub fn ik_kind(&self) -> IkKind {
        if self.use_numeric { IkKind::Numerical } else { IkKind::ClosedForm }
    }

    /// The same robot with IK by the numerical solver even where the closed form exists (to
    /// measure one against the other; the obstacle check stays as it was).
    pub fn with_numerical_ik(mut self) -> Self {
        self.use_numeric = true;
        self
    }

    /// The branch of the numerical solver that `q` lies in: which side of the shoulder pair's
    /// plane the wrist centre is on, which way the elbow bends, which way the wrist swings
    /// (`crate::ik::numeric`).
    pub fn branch_of(&self, q: &JointVector) -> crate::ik::Branch {
        self.numeric.branch_of(self, q)
    }

    /// [`Model::branch_of`] when `q` lies clearly inside its branch (every sign quantity at
    /// least `margin` in normalised absolute value, see `crate::ik::numeric`), `None` near a
    /// branch boundary, where the branch is not determined.
    pub fn branch_of_clear(&self, q: &JointVector, margin: f64) -> Option<crate::ik::Branch> {
        (self.numeric.branch_margin(self, q) >= margin).then(|| self.branch_of(q))
    }

    /// Which obstacle check the planner uses for this robot: the paper's in-plane sections
    /// when the closed form applies, 3D capsule distances (parry3d) otherwise.
    pub fn clearance_check(&self) -> ClearanceCheck {
        if self.ik.is_ok() && self.planes_unavailable.is_none() {
            ClearanceCheck::InPlane
        } else {
            ClearanceCheck::Capsules3d
        }
    }

    /// Why the paper's configuration planes do not apply to this chain, when they do not
    /// (the model then has one joint per plane: `crate::decompose::one_joint_per_plane`).
    pub fn planes_unavailable(&self) -> Option<&str> {
        self.planes_unavailable.as_deref()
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
