//! Building the rapier world from the planner's chain (what rapier3d-urdf does for f32).

use nalgebra::{Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use planner::chain::{Body, Chain, Inertial, JointType, LinkSegment};
use planner::obstacles::Obstacle;
use planner::{Model, Pose};
use rapier3d_f64::prelude::*;

use crate::convert::{pose_to, vec_to};
use crate::error::SimError;
use crate::params::{MotorModel as OurMotorModel, SimParams};

/// Density of the aluminium shells that stand in for missing `<inertial>` tags [kg/m^3].
pub(crate) const ALUMINIUM_DENSITY: f64 = 2700.0;
/// Wall thickness of those shells [m].
pub(crate) const SHELL_THICKNESS: f64 = 0.003;

const ARM_GROUP: Group = Group::GROUP_1;
const OBSTACLE_GROUP: Group = Group::GROUP_2;

/// A link capsule: a segment fixed in one body, with the robot's link radius.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Capsule {
    /// Body index (joint index of the joint that moves it).
    pub(crate) body: usize,
    pub(crate) start_body: Vector3<f64>,
    pub(crate) end_body: Vector3<f64>,
}

pub(crate) struct Built {
    pub(crate) world: PhysicsWorld,
    pub(crate) bodies: Vec<RigidBodyHandle>,
    pub(crate) joints: Vec<MultibodyJointHandle>,
    pub(crate) capsules: Vec<Capsule>,
    pub(crate) warnings: Vec<String>,
    pub(crate) total_mass_kg: f64,
}

/// Mass properties of a thin aluminium shell around a capsule (or a sphere for a body without
/// a segment), in the body frame.
pub(crate) fn shell_inertial(segment: Option<&LinkSegment>, radius: f64) -> Inertial {
    let (a, b) = segment.map_or((Vector3::zeros(), Vector3::zeros()), |s| (s.start_body, s.end_body));
    let length = (b - a).norm();
    let area = 2.0 * std::f64::consts::PI * radius * length + 4.0 * std::f64::consts::PI * radius * radius;
    let mass = ALUMINIUM_DENSITY * SHELL_THICKNESS * area;
    let (axial, transverse) = if length > 1e-9 {
        (mass * radius * radius, mass * (radius * radius / 2.0 + length * length / 12.0))
    } else {
        let i = 2.0 / 3.0 * mass * radius * radius;
        (i, i)
    };
    let dir = if length > 1e-9 { (b - a) / length } else { Vector3::z() };
    let r = Rotation3::rotation_between(&Vector3::z(), &dir)
        .unwrap_or_else(|| Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
    let local = Matrix3::from_diagonal(&Vector3::new(transverse, transverse, axial));
    Inertial {
        mass_kg: mass,
        com_body: (a + b) * 0.5,
        inertia_body: r.matrix() * local * r.matrix().transpose(),
    }
}

fn mass_properties(i: &Inertial) -> MassProperties {
    let m = &i.inertia_body;
    let inertia = rapier3d_f64::math::Matrix::from_cols_array(&[
        m[(0, 0)],
        m[(1, 0)],
        m[(2, 0)],
        m[(0, 1)],
        m[(1, 1)],
        m[(2, 1)],
        m[(0, 2)],
        m[(1, 2)],
        m[(2, 2)],
    ]);
    MassProperties::with_inertia_matrix(vec_to(&i.com_body), i.mass_kg, inertia)
}

/// Rotation taking the x axis onto `axis` (rapier's revolute joints turn about local x).
fn align_x_to(axis: &Vector3<f64>) -> Pose {
    let r = UnitQuaternion::rotation_between(&Vector3::x(), axis)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI));
    Pose::from_parts(Translation3::identity(), r.to_rotation_matrix())
}

fn body_inertial(
    body: &Body,
    segment: Option<&LinkSegment>,
    radius: f64,
    missing: &mut Vec<String>,
) -> Inertial {
    match body.inertial {
        Some(i) if i.mass_kg > 0.0 => i,
        _ => {
            missing.push(body.link.clone());
            shell_inertial(segment, radius)
        }
    }
}

pub(crate) fn build(model: &Model, obstacles: &[Obstacle], params: &SimParams) -> Result<Built, SimError> {
    params.validate()?;
    let chain: &Chain = model.chain();
    let mut world = PhysicsWorld::new();
    world.gravity = if params.gravity { Vector::new(0.0, 0.0, -9.81) } else { Vector::ZERO };
    world.integration_parameters.dt = params.dt_s;
    world.integration_parameters.num_solver_iterations = params.solver_iterations;
    world.integration_parameters.num_internal_pgs_iterations = params.pgs_iterations;

    let base = world.insert_body(RigidBodyBuilder::fixed());
    let segments = chain.link_segments();
    let (zero_frames, _) = chain.zero_frames();
    let radius = model.link_radius_m();
    let mut missing = Vec::new();
    let mut bodies = Vec::with_capacity(chain.joints.len());
    let mut total_mass_kg = 0.0;
    for (i, joint) in chain.joints.iter().enumerate() {
        if joint.joint_type != JointType::Revolute {
            return Err(SimError::UnsupportedJoint {
                joint: joint.name.clone(),
                reason: "only revolute joints are simulated".into(),
            });
        }
        let segment = segments.iter().find(|s| s.body == i);
        let inertial = body_inertial(&joint.child, segment, radius, &mut missing);
        total_mass_kg += inertial.mass_kg;
        let rb = RigidBodyBuilder::dynamic()
            .pose(pose_to(&zero_frames[i]))
            .additional_mass_properties(mass_properties(&inertial))
            .can_sleep(false);
        let handle = world.insert_body(rb);
        if let Some(s) = segment {
            let collider =
                ColliderBuilder::capsule_from_endpoints(vec_to(&s.start_body), vec_to(&s.end_body), radius)
                    .density(0.0)
                    .collision_groups(InteractionGroups::new(
                        ARM_GROUP,
                        OBSTACLE_GROUP,
                        InteractionTestMode::And,
                    ));
            world.colliders.insert_with_parent(collider, handle, &mut world.bodies);
        }
        bodies.push(handle);
    }
    let mut warnings = Vec::new();
    if !missing.is_empty() {
        warnings.push(format!(
            "{}: no <inertial> on {}; masses and inertias derived from {:.0} mm aluminium shells around the link capsules",
            chain.robot,
            missing.join(", "),
            SHELL_THICKNESS * 1e3
        ));
    }

    let model_choice = match params.motor_model {
        OurMotorModel::AccelerationBased => MotorModel::AccelerationBased,
        OurMotorModel::ForceBased => MotorModel::ForceBased,
    };
    let mut joints = Vec::with_capacity(bodies.len());
    for (i, joint) in chain.joints.iter().enumerate() {
        let align = align_x_to(&joint.axis.into_inner());
        let mut data = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
            .local_frame1(pose_to(&(joint.parent_from_joint * align)))
            .local_frame2(pose_to(&align))
            .motor_model(JointAxis::AngX, model_choice)
            .motor_velocity(JointAxis::AngX, 0.0, params.motor_damping)
            .motor_max_force(JointAxis::AngX, joint.limits.effort)
            .build();
        if joint.limits.lower.is_finite() && joint.limits.upper.is_finite() {
            data.set_limits(JointAxis::AngX, [joint.limits.lower, joint.limits.upper]);
        }
        let parent = if i == 0 { base } else { bodies[i - 1] };
        let handle = world.multibody_joints.insert(parent, bodies[i], data, true).ok_or_else(|| {
            SimError::UnsupportedJoint {
                joint: joint.name.clone(),
                reason: "rapier refused the multibody joint".into(),
            }
        })?;
        joints.push(handle);
    }
    if let Some((mb, _)) = joints.first().and_then(|h| world.multibody_joints.get_mut(*h)) {
        mb.set_self_contacts_enabled(false);
        mb.armature_mut().fill(params.armature_kg_m2);
    }
    for part in obstacles.iter().flat_map(|o| o.parts.iter()) {
        let h = part.half_extents;
        let pose = Pose::from_parts(
            Translation3::from(part.centre),
            Rotation3::from_matrix_unchecked(part.rotation),
        );
        let collider = ColliderBuilder::cuboid(h.x, h.y, h.z)
            .position(pose_to(&pose))
            .collision_groups(InteractionGroups::new(OBSTACLE_GROUP, ARM_GROUP, InteractionTestMode::And));
        world.colliders.insert(collider);
    }
    let capsules = segments
        .iter()
        .map(|s| Capsule { body: s.body, start_body: s.start_body, end_body: s.end_body })
        .collect();
    Ok(Built { world, bodies, joints, capsules, warnings, total_mass_kg })
}
