//! `harness simcheck`: a built-in exercise that shows how faithful and fast the simulator is
//! on a robot, before any planning is judged with it.

use std::time::Instant;

use planner::Model;
use serde_json::{Value, json};
use sim::exercise::{command_at as exercise, mid_range};
use sim::{Sim, SimParams};

/// Runs the exercise for `seconds` and reports tracking, kinematic agreement, open-loop
/// drift and speed.
///
/// # Errors
/// When the simulation cannot be built or blows up.
pub fn simcheck(model: &Model, seconds: f64, params: SimParams) -> anyhow::Result<Value> {
    anyhow::ensure!(seconds > 0.0 && seconds.is_finite(), "--seconds must be positive, got {seconds}");
    let mut sim = Sim::new(model, &[], params)?;
    let mut q_int = mid_range(model);
    sim.set_joint_positions(&q_int)?;
    let steps = (seconds / params.dt_s).round() as u64;
    let (mut tracking, mut sim_vs_fk, mut drift) = (0.0f64, 0.0f64, 0.0f64);
    let mut physics_s = 0.0;
    for k in 0..steps {
        let t = k as f64 * params.dt_s;
        let cmd = exercise(t);
        sim.command(&cmd)?;
        let started = Instant::now();
        sim.step()?;
        physics_s += started.elapsed().as_secs_f64();
        q_int += cmd * params.dt_s;
        let (q, qdot) = sim.joint_state();
        if t >= 0.05 {
            tracking = tracking.max((qdot - cmd).amax());
        }
        let tip = sim.tip_pose();
        sim_vs_fk = sim_vs_fk.max((tip.translation.vector - model.fk(&q).translation.vector).norm());
        drift = drift.max((tip.translation.vector - model.fk(&q_int).translation.vector).norm());
    }
    let steps_per_s = steps as f64 / physics_s.max(1e-12);
    Ok(json!({
        "robot": model.name(),
        "seconds": seconds,
        "physics_step_s": params.dt_s,
        "solver_iterations": params.solver_iterations,
        "pgs_iterations": params.pgs_iterations,
        "motor_damping": params.motor_damping,
        "armature_kg_m2": params.armature_kg_m2,
        "velocity_tracking_err_rad_s": tracking,
        "sim_vs_fk_err_m": sim_vs_fk,
        "open_loop_tip_drift_m": drift,
        "clamped_commands": sim.stats().clamped_commands,
        "steps_per_s": steps_per_s,
        "realtime_factor": steps_per_s * params.dt_s,
        "moving_mass_kg": sim.moving_mass_kg(),
        "warnings": sim.warnings(),
    }))
}
