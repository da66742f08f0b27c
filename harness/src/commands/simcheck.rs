//! `harness simcheck`: a built-in exercise that shows how faithful and fast the simulator is
//! on a robot, before any planning is judged with it.

use std::time::Instant;

use anyhow::Context;
use planner::{JointVector, Model};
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

/// What `harness simcheck --passive` does: the arm released with its drives off.
#[derive(Clone, Debug)]
pub struct PassiveArgs {
    /// Start configuration [rad].
    pub q0: JointVector,
    /// Start velocities [rad/s].
    pub qdot0: JointVector,
    /// Simulated time [s].
    pub seconds: f64,
    /// Simulator parameters (drive forced to passive).
    pub params: SimParams,
    /// Where the joint trajectory goes (`t_s` and one column per joint, every millisecond).
    pub out: Option<std::path::PathBuf>,
}

/// Releases the arm at `q0`, `qdot0` with the motors off and records the joints every
/// millisecond; reports the final state, the energy balance and the inertials used, so that an
/// independent engine (Pinocchio, `scripts/dynamics_check.py`) can replay the same model.
///
/// # Errors
/// Bad arguments, a simulation that cannot be built or blows up, an unwritable `out`.
pub fn passive(model: &Model, args: &PassiveArgs) -> anyhow::Result<Value> {
    anyhow::ensure!(
        args.seconds > 0.0 && args.seconds.is_finite(),
        "--seconds must be positive, got {}",
        args.seconds
    );
    let params = SimParams { drive: sim::DriveKind::Passive, ..args.params };
    let per_ms = 1e-3 / params.dt_s;
    anyhow::ensure!(
        (per_ms - per_ms.round()).abs() < 1e-6 && per_ms.round() >= 1.0,
        "--physics-step must divide 1 ms (the recording tick), got {} s",
        params.dt_s
    );
    let per_ms = per_ms.round() as u64;
    let mut sim = Sim::new(model, &[], params)?;
    sim.set_joint_positions(&args.q0)?;
    sim.set_joint_velocities(&args.qdot0)?;
    let bodies = sim.rigid_body_model().clone();
    let energy = |q: &JointVector, qd: &JointVector| {
        bodies.kinetic_energy(q, qd, params.armature_kg_m2)
            + if params.gravity { bodies.potential_energy(q) } else { 0.0 }
    };
    let e0 = energy(&args.q0, &args.qdot0);
    sim.step()?;
    sim.set_joint_positions(&args.q0)?;
    sim.set_joint_velocities(&args.qdot0)?;
    let rapier_inv_diag = sim.rapier_inverse_inertia_diagonal();
    let m0 = bodies.mass_matrix(&args.q0);
    let gravity0 = bodies.gravity_torques(&args.q0, params.gravity);
    let mut rows = Vec::new();
    let steps = (args.seconds / params.dt_s).round() as u64;
    let mut max_energy_change = 0.0f64;
    for k in 0..=steps {
        let (q, qdot) = sim.joint_state();
        if k % per_ms == 0 {
            rows.push((k as f64 * params.dt_s, q));
        }
        max_energy_change = max_energy_change.max((energy(&q, &qdot) - e0).abs());
        if k < steps {
            sim.step()?;
        }
    }
    if let Some(path) = &args.out {
        let mut w =
            csv::Writer::from_path(path).with_context(|| format!("cannot write {}", path.display()))?;
        let mut header = vec!["t_s".to_string()];
        header.extend(sim.joint_names().iter().cloned());
        w.write_record(&header)?;
        for (t, q) in &rows {
            let mut row = vec![crate::run::series::fixed(*t, 6)];
            row.extend(q.iter().map(|v| format!("{v:.12e}")));
            w.write_record(&row)?;
        }
        w.flush()?;
    }
    let (q, qdot) = sim.joint_state();
    let inertials: Vec<Value> = model
        .joints()
        .iter()
        .zip(bodies.inertials())
        .map(|(j, i)| {
            let m = &i.inertia_body;
            json!({
                "joint": j.name,
                "link": j.child.link,
                "from_urdf": j.child.inertial.is_some_and(|u| u.mass_kg > 0.0),
                "mass_kg": i.mass_kg,
                "com_m": [i.com_body.x, i.com_body.y, i.com_body.z],
                "inertia_kg_m2": { "ixx": m[(0, 0)], "ixy": m[(0, 1)], "ixz": m[(0, 2)], "iyy": m[(1, 1)], "iyz": m[(1, 2)], "izz": m[(2, 2)] },
                "damping_nm_s_rad": if params.joint_dynamics { j.dynamics.damping } else { 0.0 },
                "friction_nm": if params.joint_dynamics { j.dynamics.friction } else { 0.0 },
            })
        })
        .collect();
    Ok(json!({
        "robot": model.name(),
        "seconds": args.seconds,
        "physics_step_s": params.dt_s,
        "armature_kg_m2": params.armature_kg_m2,
        "gravity": params.gravity,
        "joint_dynamics": params.joint_dynamics,
        "joints": sim.joint_names(),
        "q0_rad": args.q0.as_slice(),
        "qdot0_rad_s": args.qdot0.as_slice(),
        "q_final_rad": q.as_slice(),
        "qdot_final_rad_s": qdot.as_slice(),
        "energy_initial_j": e0,
        "energy_max_change_j": max_energy_change,
        "bodies": inertials,
        "at_q0": {
            "gravity_torques_nm": gravity0.as_slice(),
            "mass_matrix_kg_m2": (0..planner::DOF).map(|i| m0.row(i).iter().copied().collect::<Vec<_>>()).collect::<Vec<_>>(),
            "rapier_inverse_inertia_diagonal": rapier_inv_diag.as_slice(),
        },
        "warnings": sim.warnings(),
    }))
}
