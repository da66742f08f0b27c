//! The end of a run's start transient, taken from the run's own plant: the circle starts at
//! full path speed from rest, which no real drive follows at once, and the error of that start
//! is the drive's, not the method's. It ends when the **drive has settled** after the start
//! step: a probe holds the run's first command on a copy of its plant (the same arm, start
//! configuration, drive, interface and physics step, without obstacles) for [`PROBE_S`] and
//! measures the tool's lag behind exact integration of that command, `|p(q(t)) - p(q0 +
//! qdot t)|`. The transient ends at the last instant the lag is farther than [`SETTLE_BAND`]
//! of its largest excursion from its final value (or [`SETTLE_FLOOR_M`], ten micrometres, when
//! that is more; the textbook 2% settling time, measured
//! rather than inferred from gains): an impedance drive's lag decays to zero, a velocity
//! drive's stays at the offset it built up (which the methods' feedback removes), and both
//! settle. Exact integration (`kinematic`) has no transient: it ends at 0 and every error
//! counts.
//!
//! Why a probe and not the run itself: after the first step period a method's own command
//! changes (at every step, and abruptly where it avoids an obstacle), and the drive's response
//! to those is part of the method's error, which the headline must keep.
//! Does not: compute metrics (`super::metrics` reads the time this gives).

use planner::JointVector;
use sim::{Sim, SimParams};

/// Settling band: the lag within this share of its largest excursion from its final value
/// counts as settled.
pub const SETTLE_BAND: f64 = 0.02;
/// A lag this small counts as settled whatever its excursion [m]: ten micrometres, below
/// every step-period method's error on the bundled tasks, so that the ideal drive's slow
/// micrometre drift (rapier's joint damping, ../FINDINGS) does not hide a method's early error.
pub const SETTLE_FLOOR_M: f64 = 1e-5;
/// How long the probe holds the first command [s]: the longest transient it can find, less
/// [`FINAL_S`].
pub const PROBE_S: f64 = 5.0;
/// The stretch at the probe's end whose mean lag is the final value [s]; a lag still moving
/// there had not settled, and the transient is taken to end at `PROBE_S - FINAL_S` with a
/// warning.
pub const FINAL_S: f64 = 0.5;

/// The drive's settling time after the start step (`first` held from `q0`) [s], and a warning
/// when it had not settled within the probe.
///
/// # Errors
/// The simulator's, when the probe's plant cannot be built or stepped.
pub fn start_transient_s(
    model: &planner::Model,
    params: SimParams,
    q0: &JointVector,
    first: &JointVector,
) -> anyhow::Result<(f64, Option<String>)> {
    let mut sim = Sim::new(model, &[], params)?;
    sim.set_joint_positions(q0)?;
    sim.command(first)?;
    // What the drive was asked to follow: the command within the velocity limits.
    let asked = JointVector::from_fn(|i, _| model.limits(i).clamp_velocity(first[i]).0);
    if asked.amax() <= 0.0 {
        return Ok((0.0, None));
    }
    let dt = params.dt_s;
    let steps = (PROBE_S / dt).round() as u64;
    let mut lag = Vec::with_capacity(steps as usize + 1);
    for k in 0..=steps {
        let t = k as f64 * dt;
        let (q, _) = sim.joint_state();
        let reference = model.fk(&(q0 + asked * t)).translation.vector;
        lag.push((t, (model.fk(&q).translation.vector - reference).norm()));
        if k < steps {
            sim.step()?;
        }
    }
    let tail: Vec<f64> =
        lag.iter().filter(|(t, _)| *t >= PROBE_S - FINAL_S - 1e-12).map(|(_, e)| *e).collect();
    let last = tail.iter().sum::<f64>() / tail.len().max(1) as f64;
    let excursion = lag.iter().map(|(_, e)| (e - last).abs()).fold(0.0, f64::max);
    let band = (SETTLE_BAND * excursion).max(SETTLE_FLOOR_M);
    let settled_at = lag.iter().rev().find(|(_, e)| (e - last).abs() > band).map_or(0.0, |(t, _)| t + dt);
    if settled_at > PROBE_S - FINAL_S {
        let end = PROBE_S - FINAL_S;
        return Ok((
            end,
            Some(format!(
                "the drive had not settled {end} s after the start (the tool's lag behind the first command within {:.0}% of its excursion): err_max_after_start_mm counts from {end} s",
                SETTLE_BAND * 100.0
            )),
        ));
    }
    Ok((settled_at, None))
}
