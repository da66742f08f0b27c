//! The robot's command interface: what happens to a joint velocity command between the
//! planner and the drive, at the drive rate (1 kHz).
//!
//! A real arm does not take any stream of velocities: the Panda's FCI aborts a motion with a
//! discontinuity reflex when the commanded velocity's acceleration or jerk exceeds its limits,
//! and libfranka offers `limitRate` to filter a stream so that it never does. This module has
//! the same filter ([`RateLimiter`]), a monitor that counts how often the raw stream breaks
//! the limits ([`CommandMonitor`]; a real Panda would have stopped at the first), and a
//! latency line ([`DelayLine`]).

use planner::{DOF, JointVector, Model};

use crate::error::SimError;

/// Default acceleration limit of every joint of an arm without `[drive]
/// acceleration_limit_rad_s2` [rad/s^2]: 10, between the Panda's 7.5 and 15.
pub const DEFAULT_ACCELERATION_LIMIT_RAD_S2: f64 = 10.0;
/// Default jerk limit [rad/s^3]: 5000, keeping the Panda's jerk / acceleration ratio of 500 1/s.
pub const DEFAULT_JERK_LIMIT_RAD_S3: f64 = 5000.0;

/// Per-joint velocity, acceleration and jerk limits of the command interface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InterfaceLimits {
    /// Velocity limits [rad/s].
    pub velocity_rad_s: [f64; DOF],
    /// Acceleration limits [rad/s^2].
    pub acceleration_rad_s2: [f64; DOF],
    /// Jerk limits [rad/s^3].
    pub jerk_rad_s3: [f64; DOF],
}

impl InterfaceLimits {
    /// The limits of `model`: its settings' `[drive]` values where given; otherwise the URDF
    /// velocity limits (or 2 rad/s where the URDF gives none),
    /// [`DEFAULT_ACCELERATION_LIMIT_RAD_S2`] and [`DEFAULT_JERK_LIMIT_RAD_S3`].
    pub fn of(model: &Model) -> Self {
        let d = model.drive_settings();
        let urdf_velocity: [f64; DOF] = std::array::from_fn(|i| {
            let v = model.limits(i).velocity;
            if v > 0.0 { v } else { 2.0 }
        });
        Self {
            velocity_rad_s: d.velocity_limit_rad_s.unwrap_or(urdf_velocity),
            acceleration_rad_s2: d
                .acceleration_limit_rad_s2
                .unwrap_or([DEFAULT_ACCELERATION_LIMIT_RAD_S2; DOF]),
            jerk_rad_s3: d.jerk_limit_rad_s3.unwrap_or([DEFAULT_JERK_LIMIT_RAD_S3; DOF]),
        }
    }

    /// Checks that the rate limiter can keep these limits at tick `dt_s`: it brakes the
    /// acceleration at `jerk / acceleration` per second, which must not exceed `1 / dt`.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] naming the joint.
    pub fn validate(&self, dt_s: f64, joint_names: &[String]) -> Result<(), SimError> {
        for (i, name) in joint_names.iter().enumerate().take(DOF) {
            let (v, a, j) = (self.velocity_rad_s[i], self.acceleration_rad_s2[i], self.jerk_rad_s3[i]);
            if !(v > 0.0 && a > 0.0 && j > 0.0) {
                return Err(SimError::InvalidParameter {
                    key: "drive",
                    reason: format!("joint {name}: interface limits must be positive"),
                });
            }
            if j / a * dt_s > 1.0 {
                return Err(SimError::InvalidParameter {
                    key: "drive",
                    reason: format!(
                        "joint {name}: jerk limit {j} rad/s^3 over acceleration limit {a} rad/s^2 is more than 1 / drive tick ({} 1/s); the rate limiter could not keep the velocity limit",
                        1.0 / dt_s
                    ),
                });
            }
        }
        Ok(())
    }
}

/// libfranka's `limitRate` for joint velocities, per joint at tick `dt`: differentiate the
/// command to a jerk, clip it, integrate to an acceleration, clip that to what still lets the
/// velocity stop at its limit, integrate. Its state is its own last output, as in libfranka.
#[derive(Clone, Debug)]
pub struct RateLimiter {
    limits: InterfaceLimits,
    dt_s: f64,
    last_velocity: JointVector,
    last_acceleration: JointVector,
}

impl RateLimiter {
    /// A limiter at rest.
    pub fn new(limits: InterfaceLimits, dt_s: f64) -> Self {
        Self { limits, dt_s, last_velocity: JointVector::zeros(), last_acceleration: JointVector::zeros() }
    }

    /// The limited velocity for the command `commanded` [rad/s].
    pub fn filter(&mut self, commanded: &JointVector) -> JointVector {
        let dt = self.dt_s;
        let out = JointVector::from_fn(|i, _| {
            let (vmax, amax, jmax) = (
                self.limits.velocity_rad_s[i],
                self.limits.acceleration_rad_s2[i],
                self.limits.jerk_rad_s3[i],
            );
            let (v0, a0) = (self.last_velocity[i], self.last_acceleration[i]);
            let jerk = ((commanded[i] - v0) / dt - a0) / dt;
            let a = a0 + jerk.clamp(-jmax, jmax) * dt;
            let safe_max = ((jmax / amax) * (vmax - v0)).min(amax);
            let safe_min = ((jmax / amax) * (-vmax - v0)).max(-amax);
            v0 + a.min(safe_max).max(safe_min) * dt
        });
        self.last_acceleration = (out - self.last_velocity) / dt;
        self.last_velocity = out;
        out
    }
}

/// Counts the drive ticks at which the raw command stream breaks the interface's
/// acceleration or jerk limit on at least one joint (finite differences at the drive tick,
/// starting from rest).
#[derive(Clone, Debug)]
pub struct CommandMonitor {
    limits: InterfaceLimits,
    dt_s: f64,
    last_velocity: JointVector,
    last_acceleration: JointVector,
    /// Ticks with an acceleration above its limit.
    pub accel_violations: u64,
    /// Ticks with a jerk above its limit.
    pub jerk_violations: u64,
}

impl CommandMonitor {
    /// A monitor at rest.
    pub fn new(limits: InterfaceLimits, dt_s: f64) -> Self {
        Self {
            limits,
            dt_s,
            last_velocity: JointVector::zeros(),
            last_acceleration: JointVector::zeros(),
            accel_violations: 0,
            jerk_violations: 0,
        }
    }

    /// Takes the command of one drive tick [rad/s].
    pub fn observe(&mut self, command: &JointVector) {
        let a = (command - self.last_velocity) / self.dt_s;
        let j = (a - self.last_acceleration) / self.dt_s;
        let over =
            |x: &JointVector, limit: &[f64; DOF]| (0..DOF).any(|i| x[i].abs() > limit[i] * (1.0 + 1e-9));
        self.accel_violations += u64::from(over(&a, &self.limits.acceleration_rad_s2));
        self.jerk_violations += u64::from(over(&j, &self.limits.jerk_rad_s3));
        self.last_velocity = *command;
        self.last_acceleration = a;
    }
}

/// A fixed latency of whole drive ticks: what goes in comes out `ticks` ticks later (zero
/// before the first command arrives).
#[derive(Clone, Debug)]
pub struct DelayLine {
    buffer: std::collections::VecDeque<JointVector>,
}

impl DelayLine {
    /// A line of `ticks` ticks.
    pub fn new(ticks: usize) -> Self {
        Self { buffer: std::iter::repeat_n(JointVector::zeros(), ticks).collect() }
    }

    /// Pushes this tick's command and returns the one that reaches the drive now.
    pub fn push(&mut self, command: JointVector) -> JointVector {
        self.buffer.push_back(command);
        self.buffer.pop_front().unwrap_or(command)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn panda_like() -> InterfaceLimits {
        InterfaceLimits {
            velocity_rad_s: [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61],
            acceleration_rad_s2: [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0],
            jerk_rad_s3: [7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0],
        }
    }

    #[test]
    fn a_velocity_step_is_spread_over_jerk_and_acceleration_limited_ticks() {
        let mut f = RateLimiter::new(panda_like(), 1e-3);
        let target = JointVector::repeat(1.0);
        let mut v = JointVector::zeros();
        let mut ticks = 0;
        while (v - target).amax() > 1e-9 && ticks < 10_000 {
            v = f.filter(&target);
            ticks += 1;
        }
        // J2 (7.5 rad/s^2) needs at least 1 / 7.5 s = 133 ticks.
        assert!((134..400).contains(&ticks), "{ticks} ticks");
    }

    #[test]
    fn monitor_counts_a_step_and_not_a_ramp() {
        let mut m = CommandMonitor::new(panda_like(), 1e-3);
        for k in 0..100 {
            m.observe(&JointVector::repeat(k as f64 * 1e-6));
        }
        assert_eq!((m.accel_violations, m.jerk_violations), (0, 0));
        m.observe(&JointVector::repeat(0.5));
        assert_eq!((m.accel_violations, m.jerk_violations), (1, 1));
    }

    #[test]
    fn delay_line_delays_by_whole_ticks() {
        let mut d = DelayLine::new(2);
        let c = |x: f64| JointVector::repeat(x);
        assert_eq!(d.push(c(1.0)), c(0.0));
        assert_eq!(d.push(c(2.0)), c(0.0));
        assert_eq!(d.push(c(3.0)), c(1.0));
        let mut none = DelayLine::new(0);
        assert_eq!(none.push(c(5.0)), c(5.0));
    }
}
