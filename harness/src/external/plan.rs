//! A plan-mode planner's trajectory: checked once (sample times increasing from 0 to the end
//! of the turn, seven finite joint values per sample) and then read at any instant, cubic
//! Hermite between samples when velocities are given, linear otherwise. The harness plays it
//! through the drive at the servo tick as `qdot = qdot_ref(t) + kp (q_ref(t) - q)`, the
//! tracking law of `common` with its gain `kp_per_s`. Does not: talk to the planner
//! (`super::session`).

use planner::{DOF, JointVector};

use super::protocol::TrajectoryMsg;

/// A checked trajectory.
#[derive(Clone, Debug)]
pub struct Trajectory {
    t: Vec<f64>,
    q: Vec<JointVector>,
    qdot: Option<Vec<JointVector>>,
}

fn joints(row: &[f64], what: &str, k: usize) -> Result<JointVector, String> {
    if row.len() != DOF {
        return Err(format!("{what}[{k}] has {} joint values, expected {DOF}", row.len()));
    }
    if let Some(j) = row.iter().position(|v| !v.is_finite()) {
        return Err(format!("{what}[{k}][{j}] is not finite"));
    }
    Ok(JointVector::from_column_slice(row))
}

impl Trajectory {
    /// Checks `msg` against a turn of `duration_s`.
    ///
    /// # Errors
    /// What is wrong, naming the sample.
    pub fn check(msg: TrajectoryMsg, duration_s: f64) -> Result<Self, String> {
        let n = msg.t_s.len();
        if n < 2 {
            return Err(format!("`trajectory` has {n} samples; at least 2 are needed"));
        }
        if msg.q_rad.len() != n {
            return Err(format!("`trajectory` has {n} times but {} rows of q_rad", msg.q_rad.len()));
        }
        if let Some(k) = msg.t_s.iter().position(|t| !t.is_finite()) {
            return Err(format!("`trajectory` t_s[{k}] is not finite"));
        }
        if let Some(k) = msg.t_s.windows(2).position(|w| w[1] <= w[0]) {
            return Err(format!(
                "`trajectory` t_s must increase: t_s[{}] = {} s after t_s[{k}] = {} s",
                k + 1,
                msg.t_s[k + 1],
                msg.t_s[k]
            ));
        }
        if msg.t_s[0] > 0.0 || msg.t_s[n - 1] < duration_s - 1e-9 {
            return Err(format!(
                "`trajectory` covers {} s to {} s; it must cover the whole turn, 0 s to {duration_s} s",
                msg.t_s[0],
                msg.t_s[n - 1]
            ));
        }
        let q = msg
            .q_rad
            .iter()
            .enumerate()
            .map(|(k, r)| joints(r, "q_rad", k))
            .collect::<Result<Vec<_>, _>>()?;
        let qdot = match msg.qdot_rad_s {
            None => None,
            Some(rows) if rows.len() != n => {
                return Err(format!("`trajectory` has {n} times but {} rows of qdot_rad_s", rows.len()));
            }
            Some(rows) => Some(
                rows.iter()
                    .enumerate()
                    .map(|(k, r)| joints(r, "qdot_rad_s", k))
                    .collect::<Result<Vec<_>, _>>()?,
            ),
        };
        Ok(Self { t: msg.t_s, q, qdot })
    }

    /// The first sample's joint positions [rad].
    pub fn first(&self) -> JointVector {
        self.q[0]
    }

    /// Position and velocity at `t` (held at the ends).
    pub fn at(&self, t: f64) -> (JointVector, JointVector) {
        let n = self.t.len();
        if t <= self.t[0] {
            return (self.q[0], self.qdot.as_ref().map_or_else(JointVector::zeros, |v| v[0]));
        }
        if t >= self.t[n - 1] {
            return (self.q[n - 1], JointVector::zeros());
        }
        let k = self.t.partition_point(|s| *s <= t) - 1;
        let (t0, t1) = (self.t[k], self.t[k + 1]);
        let h = t1 - t0;
        let s = (t - t0) / h;
        let (q0, q1) = (self.q[k], self.q[k + 1]);
        match &self.qdot {
            None => (q0 + (q1 - q0) * s, (q1 - q0) / h),
            Some(v) => {
                let (v0, v1) = (v[k] * h, v[k + 1] * h);
                let (s2, s3) = (s * s, s * s * s);
                let q = q0 * (2.0 * s3 - 3.0 * s2 + 1.0)
                    + v0 * (s3 - 2.0 * s2 + s)
                    + q1 * (-2.0 * s3 + 3.0 * s2)
                    + v1 * (s3 - s2);
                let dq = q0 * (6.0 * s2 - 6.0 * s)
                    + v0 * (3.0 * s2 - 4.0 * s + 1.0)
                    + q1 * (-6.0 * s2 + 6.0 * s)
                    + v1 * (3.0 * s2 - 2.0 * s);
                (q, dq / h)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn msg(t: Vec<f64>, q: Vec<Vec<f64>>, qdot: Option<Vec<Vec<f64>>>) -> TrajectoryMsg {
        TrajectoryMsg { t_s: t, q_rad: q, qdot_rad_s: qdot }
    }

    #[test]
    fn hermite_reproduces_a_cubic_and_linear_a_line() {
        // q(t) = t^3 on every joint, sampled at 0, 1, 2 with its derivative 3 t^2.
        let t = vec![0.0, 1.0, 2.0];
        let q: Vec<Vec<f64>> = t.iter().map(|t: &f64| vec![t.powi(3); 7]).collect();
        let v: Vec<Vec<f64>> = t.iter().map(|t: &f64| vec![3.0 * t * t; 7]).collect();
        let tr = Trajectory::check(msg(t.clone(), q.clone(), Some(v)), 2.0).unwrap();
        let (p, d) = tr.at(1.5);
        assert!((p[3] - 1.5f64.powi(3)).abs() < 1e-12 && (d[3] - 3.0 * 2.25).abs() < 1e-12, "{p} {d}");
        let lin = Trajectory::check(msg(t, q, None), 2.0).unwrap();
        let (p, d) = lin.at(1.5);
        assert!((p[0] - 4.5).abs() < 1e-12 && (d[0] - 7.0).abs() < 1e-12);
        assert_eq!(lin.at(5.0).1, JointVector::zeros());
    }

    #[test]
    fn every_bad_trajectory_is_named() {
        let row = || vec![0.0; 7];
        let cases = [
            (msg(vec![0.0], vec![row()], None), "at least 2"),
            (msg(vec![0.0, 1.0], vec![row()], None), "2 times but 1 rows"),
            (msg(vec![0.0, 0.0, 2.0], vec![row(), row(), row()], None), "t_s[1] = 0 s after t_s[0] = 0 s"),
            (msg(vec![0.0, 1.0], vec![row(), row()], None), "whole turn, 0 s to 2 s"),
            (msg(vec![0.0, 2.0], vec![row(), vec![0.0; 6]], None), "q_rad[1] has 6 joint values"),
            (msg(vec![0.0, 2.0], vec![row(), vec![f64::NAN; 7]], None), "q_rad[1][0] is not finite"),
            (msg(vec![0.0, 2.0], vec![row(), row()], Some(vec![row()])), "1 rows of qdot_rad_s"),
        ];
        for (m, expected) in cases {
            let err = Trajectory::check(m, 2.0).unwrap_err();
            assert!(err.contains(expected), "{err} should contain {expected}");
        }
    }
}
