//! The configuration-plane methods `cp` and `cp-opt` (paper Figs. 8-9, DESIGN 4.3-4.4).

use nalgebra::Vector6;

use super::{Command, Method, MethodSettings, PsiPlan, Start, Task};
use crate::error::Result;
use crate::fk::Kinematics;
use crate::ik::Branch;
use crate::velocity::DistributeOptions;
use robot::chain::JointVector;
use robot::math::rotation_error;

/// Velocity planning between interpolation points, distributed over the configuration planes.
pub(crate) struct ConfigurationPlane<'a> {
    task: Task<'a>,
    branch: Branch,
    settings: MethodSettings,
    /// `Some` for cp-opt: the psi schedule planned ahead.
    plan: Option<PsiPlan>,
    ws: Kinematics,
    /// The layout's feasibility map and the start's band on it: where a jump of psi goes.
    map: std::borrow::Cow<'a, crate::feasibility::FeasibilityMap>,
    band: Option<crate::feasibility::bands::Band>,
}

fn twist(v: nalgebra::Vector3<f64>, w: nalgebra::Vector3<f64>) -> Vector6<f64> {
    Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
}

impl<'a> ConfigurationPlane<'a> {
    pub(crate) fn new(
        task: Task<'a>,
        start: Start,
        settings: MethodSettings,
        optimised: bool,
    ) -> Result<Self> {
        let map = super::start::map_of(&task, &settings);
        let band = super::start::band_of(&map, task.model, &start);
        let plan =
            if optimised { Some(PsiPlan::new(&task, &start, &settings, &map, band.as_ref())?) } else { None };
        Ok(Self { task, branch: start.branch, settings, plan, ws: Kinematics::new(task.model), map, band })
    }

    /// Whether psi keeps every plane clear with the tool at the path's pose at `t`.
    fn clear_at(&mut self, t: f64, psi: f64, near: &JointVector) -> bool {
        let model = self.task.model;
        let options = self.settings.clearance();
        match model.ik_near(&self.task.path.sample(t).pose, psi, self.branch, near) {
            Ok(q) => {
                model.limit_margin(&q) >= options.limit_margin_rad
                    && model.is_clear(
                        model.kinematics(&q, &mut self.ws),
                        self.task.obstacles,
                        options.safety_distance_m,
                        options.margin_m,
                    )
            }
            Err(_) => false,
        }
    }
}

impl Method for ConfigurationPlane<'_> {
    fn period_s(&self) -> f64 {
        self.settings.step_period_s
    }

    fn command(&mut self, t: f64, q: &JointVector) -> Result<Command> {
        let model = self.task.model;
        let path = self.task.path;
        let period = self.settings.step_period_s;
        let p = model.redundancy_joint();
        let now = path.sample(t);
        let actual = model.fk(q);
        // Paper Fig. 8: path velocity plus the compensation of the error at the interpolation
        // point; Fig. 9: the acceleration adjusts direction and magnitude (mean velocity).
        let gain = self.settings.compensation_gain;
        let mut v =
            now.velocity + (now.pose.translation.vector - actual.translation.vector) * (gain / period);
        let w = now.angular_velocity + rotation_error(&now.pose, &actual) * (gain / period);
        if self.settings.acceleration_adjustment {
            v += now.acceleration * (period / 2.0);
        }
        // Psi at the end of the step: the plan (cp-opt) or held (cp); a jump when a plane would
        // interfere there.
        let psi_now = q[p];
        let mut psi_target = self.plan.as_ref().map_or(psi_now, |plan| plan.at(t + period));
        // The plan moves psi only where an obstacle requires it (it is the start psi elsewhere).
        let planned_move =
            self.plan.as_ref().is_some_and(|plan| (plan.at(t + period) - plan.at(t)).abs() > 1e-9);
        let mut psi_jump = false;
        // Blocked, or off the start's band (a region that is clear now and closes before the
        // turn ends, which the arm could only leave through infeasible psi later).
        let off_band = self.band.as_ref().is_some_and(|b| !self.map.on_band(b, t + period, psi_target));
        if off_band || !self.clear_at(t + period, psi_target, q) {
            let options = self.settings.clearance();
            // To the nearest clear psi on the start's band at the step's end.
            psi_target = super::start::clear_on_band(
                &self.task,
                &options,
                &self.map,
                self.band.as_ref(),
                t + period,
                psi_target,
                self.branch,
                Some(q),
            )?
            .psi;
            psi_jump = true;
        }
        let psi_rate = (psi_target - psi_now) / period;
        let options = DistributeOptions::default();
        let mut d = model.distribute(q, &twist(v, w), psi_rate, &options)?;
        let mut singular = d.singular;
        if self.plan.is_some() {
            // End-of-step correction: land FK(q + qdot T) on s(t + T).
            let end = path.sample(t + period).pose;
            for _ in 0..self.settings.end_of_step_corrections {
                let predicted = model.fk(&(q + d.qdot * period));
                let dv = (end.translation.vector - predicted.translation.vector) / period;
                let dw = rotation_error(&end, &predicted) / period;
                let fix = model.distribute(q, &twist(dv, dw), 0.0, &options)?;
                d.qdot += fix.qdot;
                singular |= fix.singular;
            }
        }
        d.singular = singular;
        Ok(Command {
            qdot: d.qdot,
            psi_target,
            psi_jump,
            singular: d.singular,
            avoiding: psi_jump || planned_move,
        })
    }
}
