//! Shared helpers of the planner's integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use planner::{DOF, JointVector, Model};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// The three robots every kinematics test runs on: (URDF file name, tip link).
pub const ROBOTS: [&str; 3] = ["cp7.urdf", "kuka_iiwa.urdf", "franka_panda.urdf"];

pub fn robot_path(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/robots").join(file)
}

pub fn load(file: &str) -> Model {
    planner::load_robot(&robot_path(file)).unwrap_or_else(|e| panic!("{file}: {e}"))
}

/// A portable, seeded generator (same stream on every platform).
pub fn rng(seed: u64) -> Pcg64 {
    Pcg64::seed_from_u64(seed)
}

/// Uniform random q inside the limits.
pub fn random_q(model: &Model, rng: &mut Pcg64) -> JointVector {
    JointVector::from_fn(|i, _| {
        let l = model.limits(i);
        rng.random_range(l.lower..=l.upper)
    })
}

pub fn dof() -> usize {
    DOF
}
