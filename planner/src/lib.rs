//! Configuration-plane kinematics and planning for 7-DOF redundant arms.
//!
//! Does: build the planner's model of an arm on the robot that the `robot` crate reads
//! ([`load_robot`]), decompose it into configuration planes (DESIGN 3.1-3.2), forward
//! kinematics and Jacobian plane by plane, closed-form IK with a redundancy parameter psi and
//! its self-motion, the in-plane obstacle avoidance and the methods. Does not: read the URDF or
//! the robot's meshes (see `robot`), simulate (see `sim`), read scenario files or write
//! results (see `harness`).
//!
//! Dependencies and why:
//! - `robot`: the robot as its package describes it (chain, settings, collision geometry,
//!   obstacles), which the methods plan for and the verdict judges by;
//! - `nalgebra`: the fixed-size vectors, rotations and small dense solves of robotics code;
//! - `urdf-rs`: the parsed URDF the loader's inference walks (the tip, the link radius);
//! - `parry2d-f64`: segment-polygon queries inside configuration planes; `parry3d-f64`: the
//!   link capsules against the obstacle parts and the robot's own shapes;
//! - `serde`: the methods' settings;
//! - `thiserror`: the crate's one error enum.
//!
//! Conventions: SI units (m, s, rad); transforms named `a_from_b`; 6-vectors and Jacobian rows
//! ordered `[linear; angular]` with the linear part at the tip origin, in the base frame.

#![deny(missing_docs)]

pub mod clearance;
pub mod decompose;
pub mod error;
pub mod feasibility;
pub mod fk;
pub mod ik;
pub mod infer;
pub mod link_fit;
pub mod links;
pub mod loader;
pub mod methods;
pub mod model;
pub mod path;
pub mod poly;
pub mod redundancy;
pub mod velocity;

// The robot's basic types, which the planner's signatures use throughout.
pub use decompose::{Plane, PlaneRoll, Role};
pub use error::{Error, Result};
pub use fk::{Jacobian, Kinematics};
pub use ik::Branch;
pub use loader::{load_robot, load_robot_with};
pub use model::{ClearanceCheck, IkKind, Model};
pub use robot::chain::{Chain, DOF, JointDynamics, JointLimits, JointType, JointVector, LinkSegment, Pose};
pub use robot::settings::RobotSettings;
pub use robot::urdf::{ChainChoice, seven_joint_chains};
