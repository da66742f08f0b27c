//! The passive multibody against the rigid-body model: energy is conserved, and rapier's
//! joint-space inertia is the one the model computes (the Pinocchio comparison itself is
//! `scripts/dynamics_check.py`, run by CI).

use std::path::PathBuf;

use planner::{JointVector, Model};
use sim::exercise::mid_range;
use sim::{DriveKind, Sim, SimParams};

const ROBOTS: [&str; 3] = ["cp7.urdf", "kuka_iiwa.urdf", "franka_panda.urdf"];

fn load(file: &str) -> Model {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/robots").join(file);
    planner::load_robot(&path).unwrap()
}

fn passive(armature: f64) -> SimParams {
    SimParams {
        drive: DriveKind::Passive,
        gravity: false,
        joint_dynamics: false,
        armature_kg_m2: armature,
        ..SimParams::default()
    }
}

#[test]
fn kinetic_energy_is_constant_to_0_1_percent_over_1_s_without_gravity_or_damping() {
    for file in ROBOTS {
        let model = load(file);
        for armature in [0.0, 0.1] {
            let mut sim = Sim::new(&model, &[], passive(armature)).unwrap();
            let q0 = mid_range(&model);
            let qd0 = JointVector::from_fn(|i, _| if i % 2 == 0 { 0.5 } else { -0.5 });
            sim.set_joint_positions(&q0).unwrap();
            sim.set_joint_velocities(&qd0).unwrap();
            let bodies = sim.rigid_body_model().clone();
            let e0 = bodies.kinetic_energy(&q0, &qd0, armature);
            let mut worst = 0.0f64;
            for _ in 0..1000 {
                sim.step().unwrap();
                let (q, qd) = sim.joint_state();
                worst = worst.max((bodies.kinetic_energy(&q, &qd, armature) / e0 - 1.0).abs());
            }
            assert!(
                worst < 1e-3,
                "{file}, armature {armature}: kinetic energy changed by {:.3}%",
                worst * 100.0
            );
        }
    }
}

#[test]
fn rapier_joint_space_inertia_equals_the_rigid_body_model() {
    for file in ROBOTS {
        let model = load(file);
        let mut sim = Sim::new(&model, &[], passive(0.1)).unwrap();
        // One step settles rapier's mass properties.
        sim.step().unwrap();
        for k in 0..5 {
            let q = mid_range(&model) + JointVector::from_fn(|i, _| 0.3 * ((k * 7 + i) as f64).sin());
            sim.set_joint_positions(&q).unwrap();
            let ours =
                sim.rigid_body_model().mass_matrix(&q) + nalgebra::SMatrix::<f64, 7, 7>::identity() * 0.1;
            let ours = ours.try_inverse().unwrap().diagonal();
            let rapier = sim.rapier_inverse_inertia_diagonal();
            for i in 0..7 {
                assert!(
                    (rapier[i] / ours[i] - 1.0).abs() < 1e-9,
                    "{file} q #{k} joint {i}: rapier diag(M^-1) {} vs model {}",
                    rapier[i],
                    ours[i]
                );
            }
        }
    }
}
