//! Building the rapier world from the planner's chain (what rapier3d-urdf does for f32).

use nalgebra::{Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use planner::{Model, Pose};
use rapier3d_f64::prelude::*;
use robot::chain::{Body, Chain, Inertial, JointType, LinkSegment};
use robot::obstacles::Obstacle;

use crate::convert::{pose_to, vec_to};
use crate::error::SimError;
use crate::params::{DriveKind, MotorModel as OurMotorModel, SimParams};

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
    /// The moving links' mesh colliders, switched off while far (`robot_body::Gate`).
    pub(crate) gate: crate::robot_body::Gate,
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

/// rapier's mass properties for `i`, with the principal axes computed here.
///
/// Not `MassProperties::with_inertia_matrix`: its 3x3 eigensolver (glamx 0.3's
/// `SymmetricEigen3`, an adaptation of Eberly's) always starts from the smallest eigenvalue,
/// and when that one is double (a body whose two smaller principal moments are equal, like a
/// short fat cylinder or the Panda's derived link shells) it returns the x axis as its
/// eigenvector whatever the tensor, so the principal frame comes out rotated by 90 degrees.
/// On the Panda that moved J5 by 2.7e-2 rad in 0.3 s against Pinocchio (README, "Dynamics you
/// can trust"; regression test `issue_10_principal_axes_survive_repeated_moments`).
pub(crate) fn mass_properties(i: &Inertial) -> MassProperties {
    let eigen = nalgebra::SymmetricEigen::new(i.inertia_body);
    let mut axes = eigen.eigenvectors;
    if axes.determinant() < 0.0 {
        axes.set_column(2, &(-axes.column(2)));
    }
    let frame = UnitQuaternion::from_matrix(&axes);
    let principal = eigen.eigenvalues.map(|e| e.max(0.0));
    MassProperties::with_principal_inertia_frame(
        vec_to(&i.com_body),
        i.mass_kg,
        vec_to(&principal),
        rapier3d_f64::math::Rotation::from_xyzw(frame.i, frame.j, frame.k, frame.w),
    )
}

/// Rotation taking the x axis onto `axis` (rapier's revolute joints turn about local x).
fn align_x_to(axis: &Vector3<f64>) -> Pose {
    let r = UnitQuaternion::rotation_between(&Vector3::x(), axis)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI));
    Pose::from_parts(Translation3::identity(), r.to_rotation_matrix())
}

/// The body's URDF inertial, or (recording the link in `missing`) the aluminium shell around
/// its link capsule.
pub(crate) fn body_inertial_or_shell(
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

/// The one warning about derived inertials, if any link lacks its `<inertial>`.
pub(crate) fn shell_missing_warning(robot: &str, missing: &[String]) -> Option<String> {
    (!missing.is_empty()).then(|| {
        format!(
            "{robot}: no <inertial> on {}; masses and inertias derived from {:.0} mm aluminium shells around the link capsules",
            missing.join(", "),
            SHELL_THICKNESS * 1e3
        )
    })
}

pub(crate) fn build(
    model: &Model,
    obstacles: &[Obstacle],
    params: &SimParams,
    geometry: Option<&robot::geometry::RobotGeometry>,
) -> Result<Built, SimError> {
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
    let (fixed_filters, fixed_warning) = match geometry {
        Some(g) => crate::robot_body::insert_fixed_links(&mut world.colliders, g, ARM_GROUP),
        None => (Default::default(), None),
    };
    let mut missing = Vec::new();
    let mut gated = Vec::new();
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
        let inertial = body_inertial_or_shell(&joint.child, segment, radius, &mut missing);
        total_mass_kg += inertial.mass_kg;
        let rb = RigidBodyBuilder::dynamic()
            .pose(pose_to(&zero_frames[i]))
            .additional_mass_properties(mass_properties(&inertial))
            .can_sleep(false);
        let handle = world.insert_body(rb);
        match geometry {
            Some(g) => gated.extend(crate::robot_body::insert_moving_links(
                &mut world,
                g,
                (i, handle),
                &fixed_filters,
                (ARM_GROUP, OBSTACLE_GROUP),
            )),
            None => {
                if let Some(s) = segment {
                    let collider = ColliderBuilder::capsule_from_endpoints(
                        vec_to(&s.start_body),
                        vec_to(&s.end_body),
                        radius,
                    )
                    .density(0.0)
                    .collision_groups(InteractionGroups::new(
                        ARM_GROUP,
                        OBSTACLE_GROUP,
                        InteractionTestMode::And,
                    ));
                    world.colliders.insert_with_parent(collider, handle, &mut world.bodies);
                }
            }
        }
        bodies.push(handle);
    }
    let warnings: Vec<String> =
        shell_missing_warning(&chain.robot, &missing).into_iter().chain(fixed_warning).collect();

    let joints = insert_joints(&mut world, chain, base, &bodies, params)?;
    insert_obstacles(&mut world.colliders, obstacles);
    let capsules = segments
        .iter()
        .map(|s| Capsule { body: s.body, start_body: s.start_body, end_body: s.end_body })
        .collect();
    let gate = crate::robot_body::Gate::new(gated, obstacles);
    Ok(Built { world, bodies, joints, capsules, warnings, total_mass_kg, gate })
}

/// The chain's joints as one rapier multibody (base to the last body), each with its limits,
/// an ideal drive's motor, the URDF's damping and friction, and the configured armature.
fn insert_joints(
    world: &mut PhysicsWorld,
    chain: &Chain,
    base: RigidBodyHandle,
    bodies: &[RigidBodyHandle],
    params: &SimParams,
) -> Result<Vec<MultibodyJointHandle>, SimError> {
    let model_choice = match params.motor_model {
        OurMotorModel::AccelerationBased => MotorModel::AccelerationBased,
        OurMotorModel::ForceBased => MotorModel::ForceBased,
    };
    let mut joints = Vec::with_capacity(bodies.len());
    for (i, joint) in chain.joints.iter().enumerate() {
        let align = align_x_to(&joint.axis.into_inner());
        let mut builder = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
            .local_frame1(pose_to(&(joint.parent_from_joint * align)))
            .local_frame2(pose_to(&align));
        // Only the ideal drive is a rapier motor (a stiff velocity constraint); the other
        // drives apply their torques themselves (`drive`), and the passive arm has none.
        if params.drive == DriveKind::Ideal {
            builder = builder
                .motor_model(JointAxis::AngX, model_choice)
                .motor_velocity(JointAxis::AngX, 0.0, params.motor_damping)
                .motor_max_force(JointAxis::AngX, joint.limits.effort);
        }
        let mut data = builder.build();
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
        // rapier gives every joint a viscous damping of 0.1 N m s/rad nobody asked for
        // (`default_damping`, FINDINGS.md): on the iiwa's light link 7 it alone moved the
        // passive arm 0.6 rad away from Pinocchio in 0.3 s. The URDF's own `<dynamics>` go
        // there instead: damping implicitly (rapier adds `dt * damping` to the mass matrix
        // diagonal), friction as rapier's dry-friction constraint (MuJoCo's `frictionloss`).
        // The multibody's dofs are the chain's joints in order (fixed root, one dof each).
        // Until rapier settles the root type at the first step, the fixed root still counts
        // as 6 free dofs in front of the joints' (`update_root_type`): address the joints
        // from the end.
        let offset =
            mb.damping().len().checked_sub(chain.joints.len()).ok_or_else(|| SimError::UnsupportedJoint {
                joint: chain.joints[0].name.clone(),
                reason: format!(
                    "the multibody has {} degrees of freedom for {} joints",
                    mb.damping().len(),
                    chain.joints.len()
                ),
            })?;
        for (i, joint) in chain.joints.iter().enumerate() {
            let (damping, friction) = if params.joint_dynamics {
                (joint.dynamics.damping, joint.dynamics.friction)
            } else {
                (0.0, 0.0)
            };
            mb.damping_mut()[offset + i] = damping;
            mb.frictions_mut()[offset + i] = friction;
        }
    }
    Ok(joints)
}

/// Every obstacle part as a fixed collider of its true shape (the box, or the mesh piece, not
/// the box that holds it), touched by the arm.
fn insert_obstacles(colliders: &mut ColliderSet, obstacles: &[Obstacle]) {
    for part in obstacles.iter().flat_map(|o| o.parts.iter()) {
        let (pose, shape) = part.shape();
        let collider = ColliderBuilder::new(shape.clone())
            .position(*pose)
            .collision_groups(InteractionGroups::new(OBSTACLE_GROUP, ARM_GROUP, InteractionTestMode::And));
        colliders.insert(collider);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tensor rapier will use: its principal frame and moments put back together.
    fn reconstructed(i: &Inertial) -> Matrix3<f64> {
        let mp = mass_properties(i);
        let q = mp.principal_inertia_local_frame;
        let r = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z))
            .to_rotation_matrix();
        let p = mp.principal_inertia();
        r.matrix() * Matrix3::from_diagonal(&Vector3::new(p.x, p.y, p.z)) * r.matrix().transpose()
    }

    #[test]
    fn issue_10_principal_axes_survive_repeated_moments() {
        // The Panda's derived link-3 shell: axial moment along x larger than the two equal
        // transverse ones (with and without the 1e-20 rounding noise the loader leaves).
        let mut tensors = vec![
            Matrix3::from_diagonal(&Vector3::new(0.002226, 0.001464, 0.001464)),
            Matrix3::new(0.002226, 0.0, 4.7e-20, 0.0, 0.001464, 0.0, 4.7e-20, 0.0, 0.001464),
            Matrix3::from_diagonal(&Vector3::new(0.001464, 0.002226, 0.001464)),
            Matrix3::from_diagonal(&Vector3::new(0.003, 0.003, 0.003)),
        ];
        // Rotated axisymmetric and general tensors.
        for k in 0..200 {
            let r = Rotation3::from_euler_angles(0.37 * k as f64, 1.1 * k as f64, -0.53 * k as f64);
            let d = if k % 2 == 0 {
                Vector3::new(2.0, 1.0, 1.0) * 1e-3
            } else {
                Vector3::new(1.0 + 0.01 * k as f64, 2.0, 3.5) * 1e-3
            };
            tensors.push(r.matrix() * Matrix3::from_diagonal(&d) * r.matrix().transpose());
        }
        for t in tensors {
            let i = Inertial { mass_kg: 1.0, com_body: Vector3::new(0.1, 0.0, 0.0), inertia_body: t };
            let back = reconstructed(&i);
            assert!((back - t).amax() < 1e-12 * t.amax(), "tensor {t}\nbecame {back}");
        }
    }
}
