//! Physics simulation of the arm: a rapier3d-f64 multibody driven by joint velocity commands.
//!
//! Does: build the multibody from the planner's parsed chain (one rigid body per link, fixed
//! joints merged, joint frames from the URDF origins and axes, masses from `<inertial>` or
//! derived), velocity motors limited by the URDF efforts, joint limits, capsule colliders on the
//! link segments (self-contacts off), obstacles as fixed colliders, and per-tick clearances of
//! every link capsule to every obstacle part. Does not: plan, or know what a URDF is.
//!
//! Also: the drives a real arm has (`drive`: joint impedance with gravity compensation, a
//! velocity PI loop, at 1 kHz), its command interface (`interface`: libfranka's rate
//! limiter, latency, limit violations counted), encoder noise, and the rigid-body model the
//! drives' firmware uses (`dynamics`).
//!
//! Each step is given only the joint-limit constraints that can act in it (`activity`):
//! exact, the same joint states to the bit as with every limit on, and a quarter fewer
//! instructions per physics run.
//!
//! Dependencies and why: `rapier3d-f64` (the multibody dynamics, pinned exactly because
//! motor behaviour changed within 0.35.x), `parry3d-f64` (capsule-cuboid distances, the same
//! parry rapier uses), `planner` (the robot model only), `nalgebra` (poses at the boundary),
//! `thiserror` (the error enum), `rand` + `rand_pcg` (the seeded, portable encoder-noise
//! stream).
//!
//! Why f64 and our own builder: dimforge's `rapier3d-urdf` loader exists only for f32, and
//! sub-micrometre tracking errors must stay measurable.

#![deny(missing_docs)]

mod activity;
mod build;
mod convert;
pub mod drive;
pub mod dynamics;
pub mod error;
pub mod exercise;
pub mod interface;
pub mod params;
mod robot_body;
mod world;

pub use drive::DriveGains;
pub use dynamics::RigidBodyModel;
pub use error::SimError;
pub use params::{DriveKind, Interface, MotorModel, SimParams};
pub use world::{Clearance, Sim, StepStats};

/// The version of rapier3d-f64 the simulator is built with (the workspace pins it exactly:
/// the golden tables depend on its multibody), as summaries record it. `sim/tests/version.rs`
/// holds it to Cargo.lock's.
pub const RAPIER_VERSION: &str = "0.36.1";
