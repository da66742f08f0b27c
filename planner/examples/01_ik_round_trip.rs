//! Load the paper's arm, solve IK for a pose on every branch, and check the round trip.
//!
//! `cargo run --release -p planner --example 01_ik_round_trip`

use std::path::Path;

use robot::math::pose_distance;

fn main() -> Result<(), planner::Error> {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/robots/cp7.urdf");
    let model = planner::load_robot(&urdf)?;
    let q = planner::JointVector::from_row_slice(&[0.3, 0.6, 0.9, 0.4, -0.5, 0.8, 0.2]);
    let pose = model.fk(&q);
    let psi = q[model.redundancy_joint()];
    let solutions = model.ik_all(&pose, psi)?;
    println!("{} solutions at psi = {psi} rad:", solutions.len());
    for s in &solutions {
        let (dm, drad) = pose_distance(&model.fk(&s.q), &pose);
        println!("  {} q = {:.4?}  residual {dm:.1e} m {drad:.1e} rad", s.branch, s.q.as_slice());
        assert!(dm < 1e-9 && drad < 1e-9);
    }
    assert!(solutions.iter().any(|s| (s.q - q).amax() < 1e-9), "the original q is among them");
    let v = model.self_motion(&q)?;
    assert!((model.jacobian(&q) * v).norm() < 1e-9 * v.norm());
    println!("self-motion dq/dpsi = {:.4?}", v.as_slice());
    Ok(())
}
