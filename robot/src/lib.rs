//! A robot as its package describes it, below every method that plans for it.
//!
//! Does: read a URDF (bounded, checked, its tree and the serial chain base -> tip: [`urdf`]),
//! the settings file beside it ([`settings`]), place the chain's bodies (forward kinematics:
//! [`Chain::body_poses`]), build the robot's collision geometry from its meshes and primitives
//! with the pairs allowed to touch (its SRDF or computed: [`geometry`]), and describe the
//! obstacles of a layout ([`obstacles`]) so that the verdict measures the robot's body against
//! them and against itself. Does not: plan (the `planner` crate decomposes the chain into
//! configuration planes and solves its IK), simulate (`sim`), read scenarios (`harness`).
//!
//! Dependencies and why:
//! - `nalgebra`: the fixed-size vectors and rotations of robotics code;
//! - `urdf-rs`: the URDF parser (only [`urdf`] and [`geometry`] use it);
//! - `stl_io`, `tobj`, `mesh-loader`: the collision meshes' STL, OBJ and Collada files
//!   (mesh-loader, openrr's, reads Collada's geometries; where they are is read here);
//!   `roxmltree`: an SRDF's allowed pairs, a Collada document's scene, a URDF's root element;
//! - `parry3d-f64`: the obstacle parts as parry cuboids and the robot's collision shapes
//!   (convex hulls of its meshes) for exact 3D distance queries;
//! - `serde` + `toml`: the per-robot settings file and obstacle layout tables;
//! - `thiserror`: the crate's one error enum.
//!
//! Conventions: SI units (m, s, rad); transforms named `a_from_b`.

#![deny(missing_docs)]

pub mod chain;
pub mod error;
pub mod files;
pub mod geometry;
pub mod math;
pub mod obstacles;
pub mod settings;
pub mod shapes;
pub mod toml_place;
pub mod urdf;

pub use chain::{Chain, DOF, JointDynamics, JointLimits, JointType, JointVector, LinkSegment, Pose};
pub use error::{Error, Result};
pub use settings::RobotSettings;
