//! Simulation parameters: physics step, solver iterations, motor model and gains.

use crate::error::SimError;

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
        }
    }
}

impl SimParams {
    /// Checks ranges.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] naming the parameter.
    pub fn validate(&self) -> Result<(), SimError> {
        if !(self.dt_s > 0.0 && self.dt_s <= 0.1) {
            return Err(SimError::InvalidParameter {
                key: "physics_step_s",
                reason: format!("must be in (0, 0.1] s, got {}", self.dt_s),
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
        Ok(())
    }
}
