//! The common method: joint-space higher-degree polynomials through the teaching points.

use nalgebra::Vector6;

use super::{Closure, Command, Method, MethodSettings, Start, Task, ViaRule};
use crate::error::Result;
use crate::poly::{Knot, Segment};
use robot::chain::{DOF, JointVector};

/// Joint-space interpolation through obstacle-aware IK at the teaching points.
pub(crate) struct Common {
    segments: Vec<[Segment; DOF]>,
    segment_s: f64,
    /// The knots' times when they are not equally spaced (a rest-to-rest path).
    knot_times: Option<Vec<f64>>,
    settings: MethodSettings,
    psi_joint: usize,
}

/// `value + 2 pi k` nearest to `reference`, if that stays within `[lower, upper]`.
fn unwrap_near(value: f64, reference: f64, lower: f64, upper: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let k = ((reference - value) / two_pi).round();
    let candidate = value + k * two_pi;
    if candidate >= lower && candidate <= upper { candidate } else { value }
}

impl Common {
    pub(crate) fn new(task: Task<'_>, start: Start, settings: MethodSettings) -> Result<Self> {
        let model = task.model;
        let n_points = task.teaching_points.max(2);
        let times = task.path.teaching_times(n_points);
        // An open path ends where it ends: its last knot is the IK at the end, as the P1
        // closure's is at P1.
        let closes_at_p1 = settings.common_closure == Closure::P1 || !task.path.closed();
        let knots_q = teaching_knots(&task, &start, &settings, &times, n_points, closes_at_p1)?;
        let uniform = task.path.uniform_knots();
        let knots =
            KnotSequence { q: knots_q, dt: times[1] - times[0], times: times.clone(), uniform, closes_at_p1 };
        let vias = knots.vias(&task, &times, settings.via, n_points)?;
        let segments = knots.segments(&vias, settings.polynomial_degree);
        let knot_times = (!uniform).then_some(times);
        Ok(Self { segments, segment_s: knots.dt, knot_times, settings, psi_joint: model.redundancy_joint() })
    }

    /// Desired joint positions and velocities at `t`.
    fn desired(&self, t: f64) -> (JointVector, JointVector) {
        let (k, s) = match &self.knot_times {
            None => {
                let k = ((t / self.segment_s).floor().max(0.0) as usize).min(self.segments.len() - 1);
                (k, (t - k as f64 * self.segment_s).clamp(0.0, self.segment_s))
            }
            Some(times) => {
                let k = times.partition_point(|x| *x <= t).saturating_sub(1).min(self.segments.len() - 1);
                (k, (t - times[k]).clamp(0.0, times[k + 1] - times[k]))
            }
        };
        let mut q = JointVector::zeros();
        let mut qd = JointVector::zeros();
        for i in 0..DOF {
            let e = self.segments[k][i].eval(s);
            q[i] = e.q;
            qd[i] = e.qd;
        }
        (q, qd)
    }
}

/// The joint positions at the teaching points, the start first: IK at each teaching point,
/// each clear, psi chained from the previous one; the last knot closes the turn: P1 reached
/// from the last teaching point in the same way (`Closure::P1`), or the start configuration
/// (`Closure::Start`). Apart from `Common::new` because it is the method's obstacle-aware part.
fn teaching_knots(
    task: &Task<'_>,
    start: &Start,
    settings: &MethodSettings,
    times: &[f64],
    n_points: usize,
    closes_at_p1: bool,
) -> Result<Vec<JointVector>> {
    let model = task.model;
    let options = settings.clearance();
    // Psi chained on the start's band of the feasibility map: held while the band holds it,
    // else its nearest psi there, refined by the exact check (so every knot is inside the
    // limits, on the band the start lies on).
    let map = super::start::map_of(task, settings);
    let band = super::start::band_of(&map, model, start);
    let mut knots_q: Vec<JointVector> = vec![start.q];
    let mut psi = start.q[model.redundancy_joint()];
    let solved = if closes_at_p1 { n_points + 1 } else { n_points };
    for (k, t) in times.iter().enumerate().take(solved).skip(1) {
        let near = knots_q.last().copied();
        let c = super::start::clear_on_band(
            task,
            &options,
            &map,
            band.as_ref(),
            *t,
            psi,
            start.branch,
            near.as_ref(),
        )
        .map_err(|e| e.at(|| task.path.teaching_place(k % n_points, n_points)))?;
        psi = c.psi;
        let prev = knots_q.last().expect("not empty");
        let q = JointVector::from_fn(|i, _| {
            let l = model.limits(i);
            unwrap_near(c.q[i], prev[i], l.lower, l.upper)
        });
        knots_q.push(q);
    }
    if !closes_at_p1 {
        knots_q.push(start.q);
    }
    Ok(knots_q)
}

/// The knots of the polynomials (one per teaching point and the closing one), their spacing
/// in time and how the turn closes: what the via velocities and accelerations are derived from.
struct KnotSequence {
    q: Vec<JointVector>,
    dt: f64,
    /// The knots' times, used instead of `dt` when they are not equally spaced.
    times: Vec<f64>,
    uniform: bool,
    closes_at_p1: bool,
}

impl KnotSequence {
    /// Time from knot `a` to knot `b` (`a <= b`) [s].
    fn span(&self, a: usize, b: usize) -> f64 {
        if self.uniform { (b - a) as f64 * self.dt } else { self.times[b] - self.times[a] }
    }

    /// Duration of segment `k` (from knot k to k + 1) [s].
    fn segment_s(&self, k: usize) -> f64 {
        if self.uniform { self.dt } else { self.times[k + 1] - self.times[k] }
    }

    /// Psi rate at knot k along the teaching points (zero where psi is held between them):
    /// central differences inside; at the ends, across the closure when the turn returns to
    /// its start (a periodic sequence), one-sided when it closes at P1 (the turn ends where
    /// it ends).
    fn psi_rate(&self, p: usize, k: usize) -> f64 {
        let (knots_q, dt, n_knots) = (&self.q, self.dt, self.q.len());
        if self.closes_at_p1 {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n_knots - 1));
            (knots_q[b][p] - knots_q[a][p]) / self.span(a, b)
        } else if !self.uniform {
            // Across the closure: the knot before the start is the one before the end.
            let last = n_knots - 1;
            let (a, b) = ((k + n_knots - 2) % last, (k + 1) % last);
            let before = if k == 0 { self.span(last - 1, last) } else { self.span(k - 1, k) };
            let after = if k == last { self.span(0, 1) } else { self.span(k, k + 1) };
            (knots_q[b][p] - knots_q[a][p]) / (before + after)
        } else {
            let (a, b) = (knots_q[(k + n_knots - 2) % (n_knots - 1)][p], knots_q[(k + 1) % (n_knots - 1)][p]);
            (b - a) / (2.0 * dt)
        }
    }

    /// Via velocity and acceleration at knot `k` from the path: the derivative of the IK map
    /// that produced the knots (psi following the knots), so that they agree with the knots.
    fn path_vel_acc(&self, task: &Task<'_>, times: &[f64], k: usize) -> Result<(JointVector, JointVector)> {
        let model = task.model;
        let options = crate::velocity::DistributeOptions::default();
        let s = task.path.sample(times[k]);
        let q = self.q[k];
        let twist = Vector6::new(
            s.velocity.x,
            s.velocity.y,
            s.velocity.z,
            s.angular_velocity.x,
            s.angular_velocity.y,
            s.angular_velocity.z,
        );
        let qd = model.distribute(&q, &twist, self.psi_rate(model.redundancy_joint(), k), &options)?.qdot;
        // Jdot qdot by central differences of J along qdot.
        let h = 1e-6;
        let jdot_qd = (model.jacobian(&(q + qd * h)) - model.jacobian(&(q - qd * h))) * qd / (2.0 * h);
        let acc = Vector6::new(s.acceleration.x, s.acceleration.y, s.acceleration.z, 0.0, 0.0, 0.0) - jdot_qd;
        Ok((qd, model.distribute(&q, &acc, 0.0, &options)?.qdot))
    }

    /// Via velocity and acceleration at every knot, by the settings' `via` rule.
    fn vias(
        &self,
        task: &Task<'_>,
        times: &[f64],
        via: ViaRule,
        n_points: usize,
    ) -> Result<Vec<(JointVector, JointVector)>> {
        let (knots_q, dt, closes_at_p1) = (&self.q, self.dt, self.closes_at_p1);
        let n = knots_q.len();
        let mut vias: Vec<(JointVector, JointVector)> = Vec::with_capacity(n);
        for k in 0..n {
            vias.push(match via {
                ViaRule::Rest => (JointVector::zeros(), JointVector::zeros()),
                ViaRule::Path => {
                    self.path_vel_acc(task, times, if closes_at_p1 { k } else { k % n_points })?
                }
                ViaRule::Heuristic => {
                    if k == 0 || k == n - 1 {
                        self.path_vel_acc(task, times, if closes_at_p1 { k } else { 0 })?
                    } else {
                        let (a, b, c) = (knots_q[k - 1], knots_q[k], knots_q[k + 1]);
                        if self.uniform {
                            ((c - a) / (2.0 * dt), (c - b * 2.0 + a) / (dt * dt))
                        } else {
                            let (h1, h2) = (self.segment_s(k - 1), self.segment_s(k));
                            ((c - a) / (h1 + h2), ((c - b) / h2 - (b - a) / h1) * (2.0 / (h1 + h2)))
                        }
                    }
                }
            });
        }
        Ok(vias)
    }

    /// One polynomial per joint between consecutive knots, through their vias.
    fn segments(&self, vias: &[(JointVector, JointVector)], degree: u8) -> Vec<[Segment; DOF]> {
        let knots_q = &self.q;
        (0..knots_q.len() - 1)
            .map(|k| {
                std::array::from_fn(|i| {
                    let a = Knot { q: knots_q[k][i], qd: vias[k].0[i], qdd: vias[k].1[i] };
                    let b = Knot { q: knots_q[k + 1][i], qd: vias[k + 1].0[i], qdd: vias[k + 1].1[i] };
                    Segment::new(a, b, self.segment_s(k), degree)
                })
            })
            .collect()
    }
}

impl Method for Common {
    fn period_s(&self) -> f64 {
        self.settings.control_tick_s
    }

    fn command(&mut self, t: f64, q: &JointVector) -> Result<Command> {
        let (q_d, qd_d) = self.desired(t);
        // Psi moves along the polynomials only where the knots' psi differ, which only the
        // obstacle check at the teaching points makes them (it holds psi while clear).
        let (q_next, _) = self.desired(t + self.settings.control_tick_s);
        Ok(Command {
            qdot: qd_d + (q_d - q) * self.settings.kp_per_s,
            psi_target: q_d[self.psi_joint],
            psi_jump: false,
            singular: false,
            avoiding: (q_next[self.psi_joint] - q_d[self.psi_joint]).abs() > 1e-9,
        })
    }
}
