//! The built-in exercise of `harness simcheck`, the simulator tests and the step benchmark:
//! a mid-range start, sinusoidal joint velocity commands, and a frame obstacle in reach; and
//! [`bare_chain`], rapier alone, the floor that the simulator's step is held against.

use planner::{JointVector, Model};
use rapier3d_f64::prelude::*;
use robot::obstacles::{FrameSpec, Obstacle};

/// Start of the exercise: 0.2 rad above the middle of every joint's range [rad].
pub fn mid_range(model: &Model) -> JointVector {
    JointVector::from_fn(|i, _| {
        let l = model.limits(i);
        0.5 * (l.lower + l.upper) + 0.2
    })
}

/// The command at `t` [s]: every joint on its own sine (0.1-0.28 Hz, 0.3 rad/s amplitude),
/// starting at zero velocity, so that no step is needed at the start [rad/s].
pub fn command_at(t: f64) -> JointVector {
    JointVector::from_fn(|i, _| 0.3 * (2.0 * std::f64::consts::PI * (0.1 + 0.03 * i as f64) * t).sin())
}

/// A window obstacle in front of the arm, around where its tool is at [`mid_range`].
pub fn frame_in_reach(model: &Model) -> Vec<Obstacle> {
    window(model, 0.0)
}

/// The same window as [`frame_in_reach`], moved 3 m further along the base x axis: out of
/// every bundled arm's reach, so that benchmarks can tell the cost of an obstacle that is
/// there from that of one that is near.
pub fn frame_out_of_reach(model: &Model) -> Vec<Obstacle> {
    window(model, 3.0)
}

/// The exercise's window, shifted by `dx_m` along the base x axis.
fn window(model: &Model, dx_m: f64) -> Vec<Obstacle> {
    let tip = model.fk(&mid_range(model)).translation.vector;
    let frame = FrameSpec {
        name: "window".into(),
        centre_m: [tip.x * 0.8 + dx_m, tip.y * 0.8, tip.z],
        rpy_rad: [0.0, 1.2, 0.3],
        outer_width_m: 0.6,
        outer_height_m: 0.5,
        bar_thickness_m: 0.06,
        depth_m: 0.06,
    };
    vec![frame.build().expect("valid frame")]
}

/// A 7-DOF multibody in rapier alone, with nothing of the simulator's: seven revolute links
/// (alternating axes, 0.1 m apart, 1 kg each, armature 0.1 kg m^2), no colliders, limits or
/// motors, gravity on, 1 ms steps, and the solver settings of [`crate::SimParams`] (one solver
/// iteration, 24 PGS sweeps). Stepping it is what rapier's multibody costs by itself: the
/// minimal reproduction for upstream (`examples/rapier_multibody_cost.rs`, docs/DESIGN.md 5.1)
/// and the floor the allocation test holds the simulator's step to. Uses only rapier's public
/// API, so it can be copied into a report as it is. Returns the world and the link bodies,
/// base -> tip.
pub fn bare_chain() -> (PhysicsWorld, Vec<RigidBodyHandle>) {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -9.81);
    world.integration_parameters.dt = 0.001;
    // One solver iteration (rapier's default of 4 would rebuild the mass matrix four times a
    // step), 24 PGS sweeps: the simulator's settings.
    world.integration_parameters.num_solver_iterations = 1;
    world.integration_parameters.num_internal_pgs_iterations = 24;
    let mut parent = world.insert_body(RigidBodyBuilder::fixed());
    let mut links = Vec::new();
    let mut first = None;
    for i in 0..7 {
        let mp = MassProperties::new(Vector::new(0.0, 0.0, 0.05), 1.0, Vector::new(0.01, 0.01, 0.005));
        let body = world.insert_body(
            RigidBodyBuilder::dynamic()
                .translation(Vector::new(0.0, 0.0, 0.1 * (i + 1) as f64))
                .additional_mass_properties(mp)
                .can_sleep(false),
        );
        // Revolute about x (rapier's AngX), every other link turned by 90 degrees about z.
        let turn = if i % 2 == 0 { 0.0 } else { std::f64::consts::FRAC_PI_2 };
        let frame = Pose::from_parts(Vector::new(0.0, 0.0, 0.1), Rotation::from_rotation_z(turn));
        let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
            .local_frame1(frame)
            .local_frame2(Pose::from_parts(Vector::ZERO, Rotation::from_rotation_z(turn)))
            .build();
        let handle = world.multibody_joints.insert(parent, body, joint, true).expect("a chain");
        first.get_or_insert(handle);
        links.push(body);
        parent = body;
    }
    if let Some((mb, _)) = first.and_then(|h| world.multibody_joints.get_mut(h)) {
        mb.armature_mut().fill(0.1);
    }
    (world, links)
}
