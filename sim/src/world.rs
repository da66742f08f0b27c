//! The simulation itself: state, commands, steps and clearance measurements.

use planner::{JointLimits, JointVector, Model, Pose};
use rapier3d_f64::parry::query;
use rapier3d_f64::parry::shape::Capsule as PCapsule;
use rapier3d_f64::prelude::*;
use robot::obstacles::Obstacle;

use rand::{Rng, SeedableRng};

use crate::activity::Activity;
use crate::build::{Capsule, build};
use crate::convert::{pose_from, vec_to};
use crate::drive::{Drive, DriveGains};
use crate::dynamics::RigidBodyModel;
use crate::error::SimError;
use crate::interface::{CommandMonitor, DelayLine, InterfaceLimits, RateLimiter};
use crate::params::{DriveKind, Interface, SimParams};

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
    /// Drive ticks at which the raw command stream broke an acceleration limit of the
    /// interface on at least one joint.
    pub accel_limit_violations: u64,
    /// Drive ticks at which it broke a jerk limit.
    pub jerk_limit_violations: u64,
    /// Drive ticks at which a torque drive clipped at least one joint's torque to its effort.
    pub torque_saturations: u64,
    /// Per joint, the drive ticks at which its torque was clipped.
    pub saturated_ticks: [u64; planner::DOF],
    /// Drive ticks run.
    pub drive_ticks: u64,
    /// Largest |torque| / effort a torque drive asked for; for the ideal drive, of the
    /// gravity torque it held (what a real drive would have needed at least). `None` for the
    /// passive drive.
    pub max_torque_ratio: Option<f64>,
    /// Joint-limit constraints left out of steps, the joint far from its limits (`activity`).
    pub limit_constraints_left_out: u64,
}

struct ObstaclePart {
    name: String,
    pose: rapier3d_f64::math::Pose,
    /// The part's true shape (a box, or a mesh piece).
    shape: SharedShape,
    /// The planner's part, for the cheap distance bound that skips far pairs.
    part: robot::obstacles::Part,
}

/// A physics simulation of one arm among obstacles.
pub struct Sim {
    world: PhysicsWorld,
    bodies: Vec<RigidBodyHandle>,
    joints: Vec<MultibodyJointHandle>,
    limits: Vec<JointLimits>,
    names: Vec<String>,
    /// Joint axes in their body frames.
    axes: Vec<nalgebra::Vector3<f64>>,
    capsules: Vec<Capsule>,
    capsule_shape_radius: f64,
    parts: Vec<ObstaclePart>,
    /// The mesh colliders switched off while far from everything they may touch.
    gate: crate::robot_body::Gate,
    last_body_from_tip: Pose,
    params: SimParams,
    stats: StepStats,
    warnings: Vec<String>,
    total_mass_kg: f64,
    bodies_model: RigidBodyModel,
    gains: DriveGains,
    drive: Drive,
    limiter: Option<RateLimiter>,
    monitor: CommandMonitor,
    delay: DelayLine,
    /// The latest command, clamped to the URDF velocity limits [rad/s].
    raw_command: JointVector,
    /// The command that reached the drive at the last tick [rad/s].
    applied_command: JointVector,
    noise: rand_pcg::Pcg64,
    noise_offset: JointVector,
    /// Which limit constraints and obstacle colliders the next step needs.
    activity: Activity,
    /// Whether any joint has dry friction, which rapier solves as a constraint every step.
    has_joint_friction: bool,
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
        Self::with_geometry(robot, obstacles, params, None)
    }

    /// [`Sim::new`] with the arm's colliders made of the robot's collision geometry (every
    /// shape of every moving link, on its body) instead of the link capsules, so that contacts
    /// in physics happen where the real robot touches; the robot's fixed links (its body) are
    /// colliders too, touched by the moving links not allowed to touch them
    /// (`robot_body`).
    ///
    /// # Errors
    /// As [`Sim::new`].
    pub fn with_geometry(
        robot: &Model,
        obstacles: &[Obstacle],
        params: SimParams,
        geometry: Option<&robot::geometry::RobotGeometry>,
    ) -> Result<Self, SimError> {
        let built = build(robot, obstacles, &params, geometry)?;
        let chain = robot.chain();
        let names: Vec<String> = chain.joints.iter().map(|j| j.name.clone()).collect();
        let tick = params.drive_tick_s();
        let bodies_model = RigidBodyModel::new(robot);
        let gains = DriveGains::of(robot, &bodies_model, params.armature_kg_m2);
        let effort: [f64; planner::DOF] = std::array::from_fn(|i| chain.joints[i].limits.effort);
        let torque_drive = matches!(params.drive, DriveKind::Impedance | DriveKind::VelocityPi);
        if torque_drive {
            gains.scaled(params.gain_scale).check(params.drive, tick, &effort, &names)?;
        }
        let limits = InterfaceLimits::of(robot);
        let limiter = match params.interface {
            Interface::Direct => None,
            Interface::RateLimited => {
                limits.validate(tick, &names)?;
                Some(RateLimiter::new(limits, tick))
            }
        };
        let drive = Drive::new(params.drive, gains.scaled(params.gain_scale), effort, tick);
        let delay_ticks = (params.command_delay_s / tick).round() as usize;
        let parts = obstacles
            .iter()
            .flat_map(|o| o.parts.iter())
            .map(|p| {
                let (pose, shape) = p.shape();
                ObstaclePart { name: p.name.clone(), pose: *pose, shape: shape.clone(), part: p.clone() }
            })
            .collect();
        let activity = Activity::default();
        Ok(Self {
            activity,
            has_joint_friction: params.joint_dynamics
                && chain.joints.iter().any(|j| j.dynamics.friction > 0.0),
            world: built.world,
            bodies: built.bodies,
            joints: built.joints,
            limits: chain.joints.iter().map(|j| j.limits).collect(),
            names,
            axes: chain.joints.iter().map(|j| j.axis.into_inner()).collect(),
            capsules: built.capsules,
            capsule_shape_radius: robot.link_radius_m(),
            parts,
            last_body_from_tip: chain.last_body_from_tip,
            params,
            stats: StepStats {
                max_torque_ratio: (params.drive != DriveKind::Passive).then_some(0.0),
                ..StepStats::default()
            },
            warnings: built.warnings,
            gate: built.gate,
            total_mass_kg: built.total_mass_kg,
            bodies_model,
            gains,
            drive,
            limiter,
            monitor: CommandMonitor::new(limits, tick),
            delay: DelayLine::new(delay_ticks),
            raw_command: JointVector::zeros(),
            applied_command: JointVector::zeros(),
            noise: rand_pcg::Pcg64::seed_from_u64(params.noise_seed),
            noise_offset: JointVector::zeros(),
        })
    }

    /// rapier's own `diag(M^-1)` at the current configuration (armature included) [1/(kg m^2)]:
    /// the multibody's joint-space inertia, for cross-checks against other engines.
    pub fn rapier_inverse_inertia_diagonal(&mut self) -> JointVector {
        let (mb, _) = self.world.multibody_joints.get_mut(self.joints[0]).expect("joint handles stay valid");
        let d = mb.dof_inverse_inertia(&self.world.bodies);
        let offset = d.len() - planner::DOF;
        JointVector::from_fn(|i, _| d[offset + i])
    }

    /// The drive gains of this robot before `drive_gain_scale`, with their sources.
    pub fn drive_gains(&self) -> &DriveGains {
        &self.gains
    }

    /// The simulator's rigid-body model (the inertials it uses, gravity torques, mass matrix).
    pub fn rigid_body_model(&self) -> &RigidBodyModel {
        &self.bodies_model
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
        let (q, _) = self.joint_state();
        self.drive.reset(&q);
        Ok(())
    }

    /// Sets the joint velocities [rad/s] (for passive tests that start in motion).
    ///
    /// # Errors
    /// [`SimError::NonFinite`] when `qdot` has NaN or infinity.
    pub fn set_joint_velocities(&mut self, qdot: &JointVector) -> Result<(), SimError> {
        if !qdot.iter().all(|v| v.is_finite()) {
            return Err(SimError::NonFinite { what: format!("set_joint_velocities({qdot:?})") });
        }
        let (mb, _) = self.world.multibody_joints.get_mut(self.joints[0]).expect("joint handles stay valid");
        // Forward kinematics first: it settles the fixed root, after which the generalised
        // velocities are exactly the joints'.
        mb.forward_kinematics(&self.world.bodies, true);
        let mut v = mb.generalized_velocity_mut();
        let offset = v.len() - qdot.len();
        v.rows_mut(offset, qdot.len()).copy_from_slice(qdot.as_slice());
        mb.update_rigid_bodies(&mut self.world.bodies, true);
        Ok(())
    }

    /// Sets the joint velocity command [rad/s] held until the next call, clamped to the URDF
    /// velocity limit (every clamp is counted). It reaches the drive at the next drive tick,
    /// through the command interface (latency, rate limiter). Returns how many joints were
    /// clamped.
    ///
    /// # Errors
    /// [`SimError::NonFinite`] when the command has NaN or infinity.
    pub fn command(&mut self, qdot_rad_s: &JointVector) -> Result<usize, SimError> {
        if !qdot_rad_s.iter().all(|v| v.is_finite()) {
            return Err(SimError::NonFinite { what: format!("command({qdot_rad_s:?})") });
        }
        let mut clamped = 0;
        for i in 0..self.joints.len() {
            let (v, was_clamped) = self.limits[i].clamp_velocity(qdot_rad_s[i]);
            clamped += usize::from(was_clamped);
            self.raw_command[i] = v;
        }
        self.stats.clamped_commands += clamped as u64;
        Ok(clamped)
    }

    /// One tick of the interface and the drive: the raw command is checked against the
    /// interface limits, delayed, rate limited, and turned into motor targets (ideal) or
    /// torques held until the next tick (impedance, velocity_pi).
    fn drive_tick(&mut self) {
        self.monitor.observe(&self.raw_command);
        let delayed = self.delay.push(self.raw_command);
        let command = match &mut self.limiter {
            Some(limiter) => limiter.filter(&delayed),
            None => delayed,
        };
        self.applied_command = command;
        if self.params.joint_noise_rad > 0.0 {
            let sigma = self.params.joint_noise_rad;
            let rng = &mut self.noise;
            self.noise_offset = JointVector::from_fn(|_, _| {
                // Box-Muller: a standard normal from two uniforms in (0, 1].
                let u1: f64 = 1.0 - rng.random::<f64>();
                let u2: f64 = rng.random::<f64>();
                sigma * (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
            });
        }
        match self.params.drive {
            DriveKind::Passive => {}
            DriveKind::Ideal => {
                let (q, _) = self.joint_state();
                let gravity = self.bodies_model.gravity_torques(&q, self.params.gravity);
                self.drive.hold(&gravity);
                for (i, handle) in self.joints.iter().enumerate() {
                    let (mb, link) =
                        self.world.multibody_joints.get_mut(*handle).expect("joint handles stay valid");
                    mb.link_mut(link).expect("link of the joint").joint.data.set_motor_velocity(
                        JointAxis::AngX,
                        command[i],
                        self.params.motor_damping,
                    );
                }
            }
            DriveKind::Impedance | DriveKind::VelocityPi => {
                let (q, qdot) = self.measured_joint_state();
                let gravity = self.bodies_model.gravity_torques(&q, self.params.gravity);
                let torque = self.drive.update(&command, &q, &qdot, &gravity);
                self.apply_joint_torques(&torque);
            }
        }
    }

    /// Applies joint torques as equal and opposite body torques about each joint's axis on
    /// its child and parent bodies: through the multibody's Jacobians that is exactly the
    /// torque on that joint and nothing on the others.
    fn apply_joint_torques(&mut self, torque: &JointVector) {
        for h in &self.bodies {
            self.world.bodies[*h].reset_torques(false);
        }
        for i in 0..self.bodies.len() {
            let rotation = self.world.bodies[self.bodies[i]].position().rotation;
            let axis_world = rotation * vec_to(&self.axes[i]);
            self.world.bodies[self.bodies[i]].add_torque(axis_world * torque[i], false);
            if i > 0 {
                self.world.bodies[self.bodies[i - 1]].add_torque(-axis_world * torque[i], false);
            }
        }
    }

    /// Joint positions [rad] and velocities [rad/s] as the drives and the planner read them:
    /// the true state plus this tick's encoder noise on the positions.
    pub fn measured_joint_state(&self) -> (JointVector, JointVector) {
        let (q, qdot) = self.joint_state();
        (q + self.noise_offset, qdot)
    }

    /// The torque each torque drive holds until its next tick [N m] (`None` for the ideal and
    /// passive drives).
    pub fn drive_torques(&self) -> Option<JointVector> {
        matches!(self.params.drive, DriveKind::Impedance | DriveKind::VelocityPi).then_some(self.drive.torque)
    }

    /// The command that reached the drive at its last tick, after latency and rate limiter
    /// [rad/s].
    pub fn applied_command(&self) -> JointVector {
        self.applied_command
    }

    /// Advances the physics by one step (running the drive first when a drive tick is due).
    ///
    /// # Errors
    /// [`SimError::NonFinite`] when the joint state stops being finite (a blow-up).
    pub fn step(&mut self) -> Result<(), SimError> {
        if self.stats.steps.is_multiple_of(self.params.steps_per_drive_tick()) {
            self.drive_tick();
        }
        self.prepare_step();
        self.gate.update(&mut self.world, &self.bodies);
        self.world.step();
        self.stats.steps += 1;
        self.stats.time_s = self.stats.steps as f64 * self.params.dt_s;
        self.stats.accel_limit_violations = self.monitor.accel_violations;
        self.stats.jerk_limit_violations = self.monitor.jerk_violations;
        self.stats.torque_saturations = self.drive.saturations;
        self.stats.saturated_ticks = self.drive.saturated_ticks;
        self.stats.drive_ticks = self.drive.ticks;
        self.stats.limit_constraints_left_out = self.activity.limit_constraints_left_out;
        if self.stats.max_torque_ratio.is_some() {
            self.stats.max_torque_ratio = Some(self.drive.max_torque_ratio);
        }
        let (q, qdot) = self.joint_state();
        if !(q.iter().all(|v| v.is_finite()) && qdot.iter().all(|v| v.is_finite())) {
            return Err(SimError::NonFinite {
                what: format!("joint state after {:.3} s of simulation", self.stats.time_s),
            });
        }
        Ok(())
    }

    /// Gives rapier only the limit constraints that can act in the coming step (`activity`:
    /// exact, what is left out would apply no impulse).
    fn prepare_step(&mut self) {
        if !self.params.skip_inactive {
            return;
        }
        let dt = self.params.dt_s;
        let ideal = self.params.drive == DriveKind::Ideal;
        let mut any_limit = false;
        for (i, handle) in self.joints.iter().enumerate() {
            let (mb, link_id) =
                self.world.multibody_joints.get_mut(*handle).expect("joint handles stay valid");
            let qdot = mb.joint_velocity(mb.link(link_id).expect("link of the joint"))[0];
            let joint = &mut mb.link_mut(link_id).expect("link of the joint").joint;
            let q = joint.coords()[3];
            let target = if ideal { self.applied_command[i] } else { 0.0 };
            let needed = Activity::limit_needed(&self.limits[i], q, qdot, target, dt);
            self.activity.set_limit(needed, &self.limits[i], &mut joint.data);
            any_limit |= needed;
        }
        // With no motor, no limit, no friction and no obstacle there is no constraint to
        // iterate on: one sweep gives the same step as many.
        let unconstrained = !ideal && !self.has_joint_friction && self.parts.is_empty() && !any_limit;
        self.world.integration_parameters.num_internal_pgs_iterations =
            if unconstrained { 1 } else { self.params.pgs_iterations };
    }

    /// Every link capsule's end points in the base frame [m].
    fn capsule_ends(&self) -> Vec<[nalgebra::Vector3<f64>; 2]> {
        self.capsules
            .iter()
            .map(|c| {
                let world = pose_from(self.world.bodies[self.bodies[c.body]].position());
                [
                    (world * nalgebra::Point3::from(c.start_body)).coords,
                    (world * nalgebra::Point3::from(c.end_body)).coords,
                ]
            })
            .collect()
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
    ///
    /// The exact queries run nearest-bound first and stop at the first pair whose lower bound
    /// exceeds the smallest distance found (and zero): the result is that of querying every
    /// pair, ties going to the pair that comes first in capsule-then-part order.
    pub fn clearances(&self) -> Clearance {
        let mut out = Clearance { min_distance_m: f64::INFINITY, ..Clearance::default() };
        if self.parts.is_empty() {
            return out;
        }
        let radius = self.capsule_shape_radius;
        let ends = self.capsule_ends();
        let mut pairs: Vec<(f64, usize, usize)> = Vec::with_capacity(ends.len() * self.parts.len());
        for (c, e) in ends.iter().enumerate() {
            for (p, part) in self.parts.iter().enumerate() {
                pairs.push((part.part.distance_lower_bound(&e[0], &e[1], radius), c, p));
            }
        }
        pairs.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
        let mut nearest: Option<(usize, usize)> = None;
        for (bound, c, p) in pairs {
            // Far parts cannot lower the minimum nor touch: the rest are farther still.
            if bound > out.min_distance_m.max(0.0) {
                break;
            }
            // The tighter bound for long thin parts, before the exact query.
            let e = &ends[c];
            if self.parts[p].part.separated_beyond(&e[0], &e[1], radius, out.min_distance_m.max(0.0), false) {
                continue;
            }
            let capsule = &self.capsules[c];
            let pose = *self.world.bodies[self.bodies[capsule.body]].position();
            let shape = PCapsule::new(vec_to(&capsule.start_body), vec_to(&capsule.end_body), radius);
            let part = &self.parts[p];
            let d = query::distance(&pose, &shape, &part.pose, part.shape.as_ref())
                .map_or(f64::INFINITY, |d| d.distance);
            if d < out.min_distance_m || (d == out.min_distance_m && nearest.is_some_and(|n| (c, p) < n)) {
                out.min_distance_m = d;
                nearest = Some((c, p));
            }
            if d <= 0.0 {
                out.contacts += 1;
                if let Ok(Some(k)) = query::contact(&pose, &shape, &part.pose, part.shape.as_ref(), 0.0) {
                    out.deepest_penetration_m = out.deepest_penetration_m.max(-k.dist);
                }
            }
        }
        out.nearest_part = nearest.map(|(_, p)| self.parts[p].name.clone());
        out
    }
}
