//! Simulation parameters: physics step, solver iterations, the drive model and its command
//! interface.

use crate::error::SimError;

/// How a joint velocity command becomes motion (DESIGN 5.3; gains in `crate::drive`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DriveKind {
    /// A stiff rapier velocity motor limited by the URDF effort: the arm follows the command
    /// to micrometres. The reference the other drives are compared with.
    Ideal,
    /// Joint impedance control as the Panda's and the iiwa's firmware do it: the command is
    /// integrated into a position reference at the drive rate, and
    /// `tau = K (q_ref - q) + D (qd_ref - qd) + g(q)`, saturated at the URDF effort.
    Impedance,
    /// A velocity loop: `tau = Kv (qd_cmd - qd) + Ki * integral(qd_cmd - qd) + g(q)`,
    /// saturated at the URDF effort.
    VelocityPi,
    /// No drive at all: the arm moves under gravity, its joint damping and friction only
    /// (`harness simcheck --passive`, the dynamics cross-checks).
    Passive,
}

impl DriveKind {
    /// Name used in scenario files and tables.
    pub fn name(self) -> &'static str {
        match self {
            DriveKind::Ideal => "ideal",
            DriveKind::Impedance => "impedance",
            DriveKind::VelocityPi => "velocity_pi",
            DriveKind::Passive => "passive",
        }
    }
}

/// How the commands reach the drives (`crate::interface`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Interface {
    /// Every drive tick takes the latest command as it is.
    Direct,
    /// The command stream is filtered like libfranka's `limitRate`: velocity, acceleration
    /// and jerk limited per joint at the drive rate.
    RateLimited,
}

impl Interface {
    /// Name used in scenario files and tables.
    pub fn name(self) -> &'static str {
        match self {
            Interface::Direct => "direct",
            Interface::RateLimited => "rate_limited",
        }
    }
}

/// How the joint velocity motors turn their gains into torques (rapier's motor models).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MotorModel {
    /// Gains scale with the effective inertia of the joint (rapier's default).
    AccelerationBased,
    /// Gains are absolute torques per rad/s.
    ForceBased,
}

/// Parameters of [`crate::Sim`]. Defaults are the fastest setting measured to meet the
/// tracking acceptance (README, simulator trade-off table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimParams {
    /// Physics step [s] (default 0.001).
    pub dt_s: f64,
    /// Constraint solver iterations per step (rapier's `num_solver_iterations`, default 1).
    pub solver_iterations: usize,
    /// Projected Gauss-Seidel sweeps inside each solver iteration (rapier's
    /// `num_internal_pgs_iterations`, default 24): the joint motors of a serial chain are
    /// coupled through its mass matrix, and these sweeps are what makes them converge; they
    /// cost far less than outer iterations.
    pub pgs_iterations: usize,
    /// Motor model (default acceleration-based).
    pub motor_model: MotorModel,
    /// Velocity gain of every joint motor (rapier's damping factor; default 1e8: the motor
    /// behaves as a stiff velocity constraint limited by the URDF effort).
    pub motor_damping: f64,
    /// Reflected rotor inertia of every joint drive [kg m^2] (MuJoCo's `armature`, default
    /// 0.1, as in common MuJoCo models of the iiwa and the Panda). Besides being physical, it
    /// makes the chain's mass matrix diagonally dominant, which is what lets the motors
    /// converge in few solver sweeps.
    pub armature_kg_m2: f64,
    /// Gravity on (default true), along -z of the robot base.
    pub gravity: bool,
    /// The drive model (default ideal).
    pub drive: DriveKind,
    /// Period of the drive controllers and the command interface [s] (default 0.001, the
    /// 1 kHz of the Panda's and the iiwa's torque interfaces). For the torque drives it must be
    /// a whole number of physics steps.
    pub drive_period_s: f64,
    /// The command interface (default direct).
    pub interface: Interface,
    /// Latency between a command and the drive [s] (default 0), rounded to drive ticks.
    pub command_delay_s: f64,
    /// Standard deviation of the Gaussian encoder noise on the joint positions the drives and
    /// the planner read [rad] (default 0).
    pub joint_noise_rad: f64,
    /// Seed of the encoder noise stream (default 0).
    pub noise_seed: u64,
    /// Scale factor on the drive gains: K and D of `impedance`, Kv and Ki of `velocity_pi`
    /// (default 1).
    pub gain_scale: f64,
    /// Apply the URDF `<dynamics damping friction>` (default true; off for the dynamics
    /// cross-checks that compare the rigid bodies alone).
    pub joint_dynamics: bool,
    /// Leave out of each step the joint-limit constraints that cannot act in it, and iterate
    /// once when nothing is left to solve (default true; `activity` explains why that is
    /// exact). Off only to measure what it saves and to show that it changes nothing.
    pub skip_inactive: bool,
}

impl Default for SimParams {
    fn default() -> Self {
        Self {
            dt_s: 0.001,
            solver_iterations: 1,
            pgs_iterations: 24,
            motor_model: MotorModel::AccelerationBased,
            motor_damping: 1e8,
            armature_kg_m2: 0.1,
            gravity: true,
            drive: DriveKind::Ideal,
            drive_period_s: 0.001,
            interface: Interface::Direct,
            command_delay_s: 0.0,
            joint_noise_rad: 0.0,
            noise_seed: 0,
            gain_scale: 1.0,
            joint_dynamics: true,
            skip_inactive: true,
        }
    }
}

impl SimParams {
    /// Checks ranges.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] naming the parameter.
    pub fn validate(&self) -> Result<(), SimError> {
        // Below 10 us a turn is hundreds of millions of steps (1e-12 s ran for hours).
        if !(self.dt_s >= 1e-5 && self.dt_s <= 0.1) {
            return Err(SimError::InvalidParameter {
                key: "physics_step_s",
                reason: format!("must be in [1e-5, 0.1] s, got {}", self.dt_s),
            });
        }
        if self.solver_iterations == 0 || self.solver_iterations > 1000 {
            return Err(SimError::InvalidParameter {
                key: "solver_iterations",
                reason: format!("must be in [1, 1000], got {}", self.solver_iterations),
            });
        }
        if self.pgs_iterations == 0 || self.pgs_iterations > 1000 {
            return Err(SimError::InvalidParameter {
                key: "pgs_iterations",
                reason: format!("must be in [1, 1000], got {}", self.pgs_iterations),
            });
        }
        if !(self.armature_kg_m2 >= 0.0 && self.armature_kg_m2.is_finite()) {
            return Err(SimError::InvalidParameter {
                key: "armature_kg_m2",
                reason: format!("must be >= 0, got {}", self.armature_kg_m2),
            });
        }
        if !(self.motor_damping > 0.0 && self.motor_damping.is_finite()) {
            return Err(SimError::InvalidParameter {
                key: "motor_damping",
                reason: format!("must be positive, got {}", self.motor_damping),
            });
        }
        if !(self.drive_period_s > 0.0 && self.drive_period_s <= 0.1) {
            return Err(SimError::InvalidParameter {
                key: "drive_period_s",
                reason: format!("must be in (0, 0.1] s, got {}", self.drive_period_s),
            });
        }
        if matches!(self.drive, DriveKind::Impedance | DriveKind::VelocityPi) {
            let ratio = self.drive_period_s / self.dt_s;
            if (ratio - ratio.round()).abs() > 1e-6 || ratio.round() < 1.0 {
                return Err(SimError::InvalidParameter {
                    key: "physics_step_s",
                    reason: format!(
                        "the {} drive ticks every {} s, which must be a whole number of physics steps; got a physics step of {} s",
                        self.drive.name(),
                        self.drive_period_s,
                        self.dt_s
                    ),
                });
            }
        }
        if !(self.command_delay_s >= 0.0 && self.command_delay_s <= 1.0) {
            return Err(SimError::InvalidParameter {
                key: "command_delay_s",
                reason: format!("must be in [0, 1] s, got {}", self.command_delay_s),
            });
        }
        if !(self.joint_noise_rad >= 0.0 && self.joint_noise_rad <= 0.1) {
            return Err(SimError::InvalidParameter {
                key: "joint_noise_rad",
                reason: format!("must be in [0, 0.1] rad, got {}", self.joint_noise_rad),
            });
        }
        if !(self.gain_scale > 0.0 && self.gain_scale.is_finite()) {
            return Err(SimError::InvalidParameter {
                key: "drive_gain_scale",
                reason: format!("must be positive, got {}", self.gain_scale),
            });
        }
        Ok(())
    }

    /// Physics steps per drive tick (at least one).
    pub fn steps_per_drive_tick(&self) -> u64 {
        ((self.drive_period_s / self.dt_s).round() as u64).max(1)
    }

    /// The drive tick actually used [s]: the drive period, or the physics step when that is
    /// longer (possible only with the ideal drive).
    pub fn drive_tick_s(&self) -> f64 {
        self.steps_per_drive_tick() as f64 * self.dt_s
    }
}
