//! The simulation itself: state, commands, steps and clearance measurements.

use planner::obstacles::Obstacle;
use planner::{JointLimits, JointVector, Model, Pose};
use rapier3d_f64::parry::query;
use rapier3d_f64::parry::shape::{Capsule as PCapsule, Cuboid};
use rapier3d_f64::prelude::*;

use crate::build::{Capsule, build};
use crate::convert::{pose_from, vec_to};
use crate::error::SimError;
use crate::params::SimParams;

/// Distances between the link capsules and the obstacles at one instant.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Clearance {
    /// Smallest distance between a link capsule's surface and an obstacle part [m]; negative
    /// values are not produced (see `deepest_penetration_m`); infinity without obstacles.
    pub min_distance_m: f64,
    /// Number of (capsule, part) pairs touching or penetrating.
    pub contacts: usize,
    /// Deepest penetration of a capsule into a part [m] (0 without contact).
    pub deepest_penetration_m: f64,
    /// The part nearest to the arm, if any.
    pub nearest_part: Option<String>,
}

/// Counters of one simulation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepStats {
    /// Physics steps taken.
    pub steps: u64,
    /// Simulated time [s].
    pub time_s: f64,
    /// Joint commands clamped to the URDF velocity limit so far (per joint per command).
    pub clamped_commands: u64,
}

struct ObstaclePart {
    name: String,
    pose: rapier3d_f64::math::Pose,
    cuboid: Cuboid,
}

/// A physics simulation of one arm among obstacles.
pub struct Sim {
    world: PhysicsWorld,
    bodies: Vec<RigidBodyHandle>,
    joints: Vec<MultibodyJointHandle>,
    limits: Vec<JointLimits>,
    names: Vec<String>,
    capsules: Vec<Capsule>,
    capsule_shape_radius: f64,
    parts: Vec<ObstaclePart>,
    last_body_from_tip: Pose,
    params: SimParams,
    stats: StepStats,
    warnings: Vec<String>,
    total_mass_kg: f64,
}

impl std::fmt::Debug for Sim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sim")
            .field("params", &self.params)
            .field("stats", &self.stats)
            .finish_non_exhaustive()
    }
}

impl Sim {
    /// Builds the simulation of `robot` among `obstacles`, at q = 0, at rest.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for out-of-range parameters;
    /// [`SimError::UnsupportedJoint`] for non-revolute joints.
    pub fn new(robot: &Model, obstacles: &[Obstacle], params: SimParams) -> Result<Self, SimError> {
        let built = build(robot, obstacles, &params)?;
        let chain = robot.chain();
        let parts = obstacles
            .iter()
            .flat_map(|o| o.parts.iter())
            .map(|p| {
                let (pose, cuboid) = p.parry();
                ObstaclePart { name: p.name.clone(), pose, cuboid }
            })
            .collect();
        Ok(Self {
            world: built.world,
            bodies: built.bodies,
            joints: built.joints,
            limits: chain.joints.iter().map(|j| j.limits).collect(),
            names: chain.joints.iter().map(|j| j.name.clone()).collect(),
            capsules: built.capsules,
            capsule_shape_radius: robot.link_radius_m(),
            parts,
            last_body_from_tip: chain.last_body_from_tip,
            params,
            stats: StepStats::default(),
            warnings: built.warnings,
            total_mass_kg: built.total_mass_kg,
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &SimParams {
        &self.params
    }

    /// Warnings raised while building (for example derived inertias), each once.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Total mass of the moving links [kg].
    pub fn moving_mass_kg(&self) -> f64 {
        self.total_mass_kg
    }

    /// Step counters.
    pub fn stats(&self) -> StepStats {
        self.stats
    }

    /// Puts the joints at `q` [rad] at rest. Rapier resets multibody coordinates to zero on
    /// insertion, so this is how a run gets its initial configuration.
    ///
    /// # Errors
    /// [`SimError::NonFinite`] when `q` has NaN or infinity.
    pub fn set_joint_positions(&mut self, q: &JointVector) -> Result<(), SimError> {
        if !q.iter().all(|v| v.is_finite()) {
            return Err(SimError::NonFinite { what: format!("set_joint_positions({q:?})") });
        }
        for (i, handle) in self.joints.iter().enumerate() {
            let (mb, link) = self.world.multibody_joints.get_mut(*handle).expect("joint handles stay valid");
            let joint = &mut mb.link_mut(link).expect("link of the joint").joint;
            let current = joint.coords()[3];
            joint.apply_displacement(&[q[i] - current]);
        }
        let (mb, _) = self.world.multibody_joints.get_mut(self.joints[0]).expect("joint handles stay valid");
        mb.generalized_velocity_mut().fill(0.0);
        mb.forward_kinematics(&self.world.bodies, true);
        mb.update_rigid_bodies(&mut self.world.bodies, true);
        Ok(())
    }

    /// Sets the joint velocity command [rad/s] held until the next call: each joint's motor
    /// target, clamped to the URDF velocity limit (every clamp is counted). Returns how many
    /// joints were clamped.
    ///
    /// # Errors
    /// [`SimError::NonFinite`] when the command has NaN or infinity.
    pub fn command(&mut self, qdot_rad_s: &JointVector) -> Result<usize, SimError> {
        if !qdot_rad_s.iter().all(|v| v.is_finite()) {
            return Err(SimError::NonFinite { what: format!("command({qdot_rad_s:?})") });
        }
        let mut clamped = 0;
        for (i, handle) in self.joints.iter().enumerate() {
            let (v, was_clamped) = self.limits[i].clamp_velocity(qdot_rad_s[i]);
            clamped += usize::from(was_clamped);
            let (mb, link) = self.world.multibody_joints.get_mut(*handle).expect("joint handles stay valid");
            mb.link_mut(link).expect("link of the joint").joint.data.set_motor_velocity(
                JointAxis::AngX,
                v,
                self.params.motor_damping,
            );
        }
        self.stats.clamped_commands += clamped as u64;
        Ok(clamped)
    }

    /// Advances the physics by one step.
    ///
    /// # Errors
    /// [`SimError::NonFinite`] when the joint state stops being finite (a blow-up).
    pub fn step(&mut self) -> Result<(), SimError> {
        self.world.step();
        self.stats.steps += 1;
        self.stats.time_s = self.stats.steps as f64 * self.params.dt_s;
        let (q, qdot) = self.joint_state();
        if !(q.iter().all(|v| v.is_finite()) && qdot.iter().all(|v| v.is_finite())) {
            return Err(SimError::NonFinite {
                what: format!("joint state after {:.3} s of simulation", self.stats.time_s),
            });
        }
        Ok(())
    }

    /// Measured joint positions [rad] and velocities [rad/s].
    pub fn joint_state(&self) -> (JointVector, JointVector) {
        let mut q = JointVector::zeros();
        let mut qdot = JointVector::zeros();
        for (i, handle) in self.joints.iter().enumerate() {
            let (mb, link_id) = self.world.multibody_joints.get(*handle).expect("joint handles stay valid");
            let link = mb.link(link_id).expect("link of the joint");
            q[i] = link.joint.coords()[3];
            qdot[i] = mb.joint_velocity(link)[0];
        }
        (q, qdot)
    }

    /// Names of the joints, in chain order.
    pub fn joint_names(&self) -> &[String] {
        &self.names
    }

    /// Base-frame pose of every moving body (the URDF frame of its joint).
    pub fn link_poses(&self) -> Vec<Pose> {
        self.bodies.iter().map(|h| pose_from(self.world.bodies[*h].position())).collect()
    }

    /// Base-frame pose of the tip link.
    pub fn tip_pose(&self) -> Pose {
        let last = self.bodies.last().expect("seven bodies");
        pose_from(self.world.bodies[*last].position()) * self.last_body_from_tip
    }

    /// Distances between every link capsule and every obstacle part (parry), contacts and the
    /// deepest penetration. Nothing is resolved here: penetrations are reported as they are.
    pub fn clearances(&self) -> Clearance {
        let mut out = Clearance { min_distance_m: f64::INFINITY, ..Clearance::default() };
        let shape_cache: Vec<(rapier3d_f64::math::Pose, PCapsule)> = self
            .capsules
            .iter()
            .map(|c| {
                let pose = *self.world.bodies[self.bodies[c.body]].position();
                (pose, PCapsule::new(vec_to(&c.start_body), vec_to(&c.end_body), self.capsule_shape_radius))
            })
            .collect();
        for (pose, capsule) in &shape_cache {
            for part in &self.parts {
                let d = query::distance(pose, capsule, &part.pose, &part.cuboid)
                    .map_or(f64::INFINITY, |d| d.distance);
                if d < out.min_distance_m {
                    out.min_distance_m = d;
                    out.nearest_part = Some(part.name.clone());
                }
                if d <= 0.0 {
                    out.contacts += 1;
                    if let Ok(Some(c)) = query::contact(pose, capsule, &part.pose, &part.cuboid, 0.0) {
                        out.deepest_penetration_m = out.deepest_penetration_m.max(-c.dist);
                    }
                }
            }
        }
        out
    }
}
