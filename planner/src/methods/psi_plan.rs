//! `cp-opt`'s psi schedule: the redundancy parameter planned ahead over the whole path, so that
//! obstacle avoidance does not make sudden joint-velocity changes (paper Fig. 15(b), Fig. 18).

use super::{MethodSettings, Start, Task};
use crate::error::Result;
use crate::fk::Kinematics;

/// A psi schedule on a uniform time grid.
#[derive(Clone, Debug, PartialEq)]
pub struct PsiPlan {
    /// Grid step [s].
    pub step_s: f64,
    /// Planned psi at `k * step_s` [rad].
    pub psi: Vec<f64>,
    /// The psi each grid instant requires (the start psi where nothing is in the way) [rad].
    pub required: Vec<f64>,
}

/// The least function above `bound` (non-negative samples) whose slope stays within `slope`
/// per sample, looking at most `horizon` samples ahead.
fn rate_envelope(bound: &[f64], slope: f64, horizon: usize) -> Vec<f64> {
    let n = bound.len();
    let mut e = bound.to_vec();
    for (j, ej) in e.iter_mut().enumerate() {
        let end = (j + horizon).min(n - 1);
        for (i, b) in bound.iter().enumerate().take(end + 1).skip(j + 1) {
            *ej = ej.max(b - slope * (i - j) as f64);
        }
    }
    for j in 1..n {
        e[j] = e[j].max(e[j - 1] - slope);
    }
    e
}

/// Triangular moving average of half-width `half` samples (edges clamped).
fn smooth(x: &[f64], half: usize) -> Vec<f64> {
    if half == 0 {
        return x.to_vec();
    }
    let n = x.len() as isize;
    (0..n)
        .map(|j| {
            let (mut sum, mut weight) = (0.0, 0.0);
            for d in -(half as isize)..=(half as isize) {
                let w = (half as isize + 1 - d.abs()) as f64;
                let i = (j + d).clamp(0, n - 1) as usize;
                sum += w * x[i];
                weight += w;
            }
            sum / weight
        })
        .collect()
}

impl PsiPlan {
    /// Plans psi over `task.path`: at every grid instant (half the step period), the psi the
    /// obstacles and the joint limits require (held from the previous instant while clear,
    /// else the nearest clear value on the start's band of `map`); then, separately for requirements above and below the start psi, the least
    /// rate-bounded envelope (which starts moving up to `lookahead_s` early), smoothed over the
    /// time the acceleration bound needs to reach the rate bound, and never below the
    /// requirement.
    ///
    /// # Errors
    /// When some instant has no clear psi (the obstacle and plane are named).
    pub fn new(
        task: &Task<'_>,
        start: &Start,
        settings: &MethodSettings,
        map: &crate::feasibility::FeasibilityMap,
        band: Option<&crate::feasibility::bands::Band>,
    ) -> Result<Self> {
        let model = task.model;
        let options = settings.clearance();
        let step_s = settings.step_period_s / 2.0;
        let n = (task.path.duration_s() / step_s).ceil() as usize + 2;
        let psi0 = start.q[model.redundancy_joint()];
        let mut ws = Kinematics::new(model);
        let mut required = Vec::with_capacity(n);
        let mut psi = psi0;
        // The posture followed along the path (seeds the numerical IK; the closed form ignores it).
        let mut near = start.q;
        for k in 0..n {
            let pose = task.path.sample(k as f64 * step_s).pose;
            let solved = model.ik_near(&pose, psi, start.branch, &near);
            let clear = solved.as_ref().is_ok_and(|q| {
                model.limit_margin(q) >= options.limit_margin_rad
                    && model.is_clear(
                        model.kinematics(q, &mut ws),
                        task.obstacles,
                        options.safety_distance_m,
                        options.margin_m,
                    )
            });
            let on_band = band.is_none_or(|b| map.on_band(b, k as f64 * step_s, psi));
            if clear && on_band {
                near = solved.expect("clear implies solved");
            } else {
                let t = k as f64 * step_s;
                let c =
                    super::start::clear_on_band(task, &options, map, band, t, psi, start.branch, Some(&near))
                        .map_err(|e| {
                            e.at(|| {
                                format!(
                                    "psi plan at {}",
                                    task.path.place(k as f64 * step_s, task.teaching_points)
                                )
                            })
                        })?;
                (psi, near) = (c.psi, c.q);
            }
            required.push(psi);
        }
        let slope = settings.psi_rate_max_rad_s * step_s;
        let horizon = (settings.lookahead_s / step_s).ceil() as usize;
        let half =
            ((settings.psi_rate_max_rad_s / settings.psi_accel_max_rad_s2) / (2.0 * step_s)).ceil() as usize;
        let up: Vec<f64> = required.iter().map(|p| (p - psi0).max(0.0)).collect();
        let down: Vec<f64> = required.iter().map(|p| (psi0 - p).max(0.0)).collect();
        let shape = |bound: &[f64]| -> Vec<f64> {
            let env = rate_envelope(bound, slope, horizon);
            smooth(&env, half).iter().zip(&env).map(|(s, e)| s.max(*e)).collect()
        };
        let (up, down) = (shape(&up), shape(&down));
        let psi = up.iter().zip(&down).map(|(u, d)| psi0 + u - d).collect();
        Ok(Self { step_s, psi, required })
    }

    /// Planned psi at `t` [s] (linear between grid points, held after the end).
    pub fn at(&self, t: f64) -> f64 {
        let x = (t / self.step_s).max(0.0);
        let k = (x.floor() as usize).min(self.psi.len() - 1);
        let next = (k + 1).min(self.psi.len() - 1);
        let f = (x - k as f64).clamp(0.0, 1.0);
        self.psi[k] * (1.0 - f) + self.psi[next] * f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_envelope_rises_early_and_respects_the_slope() {
        let mut bound = vec![0.0; 40];
        for b in bound.iter_mut().skip(20).take(10) {
            *b = 1.0;
        }
        let e = rate_envelope(&bound, 0.1, 100);
        assert!(e.iter().zip(&bound).all(|(e, b)| e >= b));
        assert!(e.windows(2).all(|w| (w[1] - w[0]).abs() <= 0.1 + 1e-12));
        assert!(e[15] > 0.0, "starts moving before the requirement");
        let s = smooth(&e, 3);
        assert!(s.windows(3).map(|w| (w[2] - 2.0 * w[1] + w[0]).abs()).fold(0.0, f64::max) < 0.1);
    }
}
