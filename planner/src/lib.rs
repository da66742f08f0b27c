//! Configuration-plane kinematics and planning for 7-DOF redundant arms.
//!
//! Does: load an arm from URDF, decompose it into configuration planes (DESIGN 3.1-3.2),
//! forward kinematics and Jacobian plane by plane, closed-form IK with a redundancy parameter
//! psi and its self-motion. Does not: simulate (see the `sim` crate), read scenario files or
//! write results (see `harness`).
//!
//! Dependencies and why:
//! - `nalgebra`: the fixed-size vectors, rotations and small dense solves of robotics code;
//! - `urdf-rs`: the URDF parser (only [`loader`] and [`geometry`] use it);
//! - `stl_io`, `tobj`, `mesh-loader`: the collision meshes' STL, OBJ and Collada files
//!   (mesh-loader, openrr's, reads Collada's geometries; where they are is read here);
//!   `roxmltree`: an SRDF's allowed pairs, a Collada document's scene ([`geometry`]);
//! - `parry2d-f64`: segment-polygon queries inside configuration planes; `parry3d-f64`: the
//!   obstacle parts as parry cuboids and the robot's collision shapes (convex hulls of its
//!   meshes) for exact 3D distance queries ([`geometry`], the simulator);
//! - `serde` + `toml`: the per-robot settings file and obstacle layout tables;
//! - `thiserror`: the crate's one error enum.
//!
//! Conventions: SI units (m, s, rad); transforms named `a_from_b`; 6-vectors and Jacobian rows
//! ordered `[linear; angular]` with the linear part at the tip origin, in the base frame.

#![deny(missing_docs)]

pub mod chain;
pub mod clearance;
pub mod decompose;
pub mod error;
pub mod feasibility;
pub mod files;
pub mod fk;
pub mod geometry;
pub mod ik;
pub mod infer;
pub mod links;
pub mod loader;
pub mod math;
pub mod methods;
pub mod model;
pub mod obstacles;
pub mod path;
pub mod poly;
pub mod redundancy;
pub mod settings;
pub mod shapes;
pub mod velocity;

pub use chain::{Chain, DOF, JointDynamics, JointLimits, JointType, JointVector, LinkSegment, Pose};
pub use decompose::{Plane, PlaneRoll, Role};
pub use error::{Error, Result};
pub use fk::{Jacobian, Kinematics};
pub use ik::Branch;
pub use loader::{ChainChoice, load_robot, load_robot_with, settings_path_for, seven_joint_chains};
pub use model::{ClearanceCheck, IkKind, Model};
pub use settings::RobotSettings;
