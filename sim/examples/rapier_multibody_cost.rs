//! Minimal reproduction, rapier3d-f64 only, of where a 7-DOF multibody's step goes: a chain
//! of seven revolute links (alternating axes, 0.1 m apart, 1 kg each), no colliders, no limits,
//! no motors, gravity on, 1 ms steps. For the report upstream (docs/DESIGN.md, "Where a
//! physics step goes").
//!
//! `cargo run --release -p sim --example rapier_multibody_cost` prints the time per step;
//! `valgrind --tool=callgrind target/release/examples/rapier_multibody_cost 3000` and
//! `callgrind_annotate --inclusive=yes` show `Multibody::update_mass_matrix` at about half of
//! the step's instructions.

use rapier3d_f64::prelude::*;

fn main() {
    let steps: u64 = std::env::args().nth(1).map_or(20_000, |s| s.parse().expect("a step count"));
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -9.81);
    world.integration_parameters.dt = 0.001;
    // The simulator's settings (`SimParams`): one solver iteration (rapier's default of 4 would
    // rebuild the mass matrix four times a step), 24 PGS sweeps.
    world.integration_parameters.num_solver_iterations = 1;
    world.integration_parameters.num_internal_pgs_iterations = 24;
    let mut parent = world.insert_body(RigidBodyBuilder::fixed());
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
        parent = body;
    }
    if let Some((mb, _)) = first.and_then(|h| world.multibody_joints.get_mut(h)) {
        mb.armature_mut().fill(0.1);
    }
    let started = std::time::Instant::now();
    for _ in 0..steps {
        world.step();
    }
    let elapsed = started.elapsed().as_secs_f64();
    println!("{steps} steps of a 7-link rapier multibody: {:.2} us/step", elapsed / steps as f64 * 1e6);
}
