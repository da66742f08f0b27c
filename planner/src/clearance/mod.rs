//! Obstacle avoidance inside configuration planes (DESIGN 3.5, paper Figs. 5-7).
//!
//! For a configuration q, every plane (through O_i with normal y_i) slices every obstacle part
//! inflated by h = link radius + safety distance; the section is a convex polygon in plane
//! coordinates, and the plane's link segments are tested against it with parry2d. Inflating
//! before slicing also catches parts that come within h of the plane without crossing it.
//!
//! The inflated part is the box grown by a ball of radius h, bounded by its tangent planes in
//! the 26 directions of the box's faces, edges and corners: a polytope that contains the exact
//! rounded box and exceeds it by at most 0.128 h. The in-plane test is therefore conservative
//! (it never calls a penetrating link clear) and over-reports by at most 0.128 h beyond the
//! safety distance. For a virtual plane, h grows by the plane's bias so that the offset links
//! stay covered.

mod pairs;

pub use pairs::{COVER_REPORT_M, section};

use crate::error::{Error, Result};
use crate::fk::Kinematics;
use crate::ik::Branch;
use crate::model::Model;
use crate::redundancy::Start;
use robot::chain::{JointVector, Pose};
use robot::obstacles::{Obstacle, Part};

/// Options of the interference check and of [`Model::solve_clear`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClearanceOptions {
    /// Distance kept between the link surfaces and the obstacles [m] (default 0.02).
    pub safety_distance_m: f64,
    /// Extra signed clearance required of a psi chosen by [`Model::solve_clear`] [m]
    /// (default 0.001), so that the result is not on the boundary.
    pub margin_m: f64,
    /// Grid step of the psi search around the previous psi [rad] (default 0.01).
    pub grid_step_rad: f64,
    /// Bisection tolerance on the clear boundary [rad] (default 1e-4).
    pub tolerance_rad: f64,
    /// Margin a clear psi keeps from every joint limit [rad] (default
    /// [`crate::feasibility::LIMIT_MARGIN_RAD`], the feasibility map's): a psi that puts a
    /// joint closer is not clear, so that a method moves psi before a joint reaches its stop.
    pub limit_margin_rad: f64,
}

impl Default for ClearanceOptions {
    fn default() -> Self {
        Self {
            safety_distance_m: 0.02,
            margin_m: 0.001,
            grid_step_rad: 0.01,
            tolerance_rad: 1e-4,
            limit_margin_rad: crate::feasibility::LIMIT_MARGIN_RAD,
        }
    }
}

/// One (plane, link, obstacle part) pair whose section is not empty.
#[derive(Clone, Debug, PartialEq)]
pub struct Interference {
    /// Plane index.
    pub plane: usize,
    /// Link index inside the plane (segment k of the plane's polyline).
    pub link: usize,
    /// Obstacle part name (`frame/top`, or the box name).
    pub obstacle: String,
    /// Signed distance between the link segment and the part's section inflated by
    /// link radius + safety distance [m]: negative is interference.
    pub clearance_m: f64,
}

/// The in-plane check of one configuration.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ClearanceReport {
    /// Every (plane, link, part) whose section exists, in plane / link / part order.
    pub pairs: Vec<Interference>,
}

impl ClearanceReport {
    /// Smallest signed clearance [m] (infinity when no section exists).
    pub fn min_clearance_m(&self) -> f64 {
        self.pairs.iter().map(|p| p.clearance_m).fold(f64::INFINITY, f64::min)
    }

    /// Smallest signed clearance per plane [m] (infinity for planes without sections).
    pub fn per_plane_m(&self, planes: usize) -> Vec<f64> {
        let mut out = vec![f64::INFINITY; planes];
        for p in &self.pairs {
            out[p.plane] = out[p.plane].min(p.clearance_m);
        }
        out
    }

    /// The pair with the smallest clearance.
    pub fn worst(&self) -> Option<&Interference> {
        self.pairs.iter().min_by(|a, b| a.clearance_m.total_cmp(&b.clearance_m))
    }
}

/// A solution of [`Model::solve_clear`].
#[derive(Clone, Debug, PartialEq)]
pub struct Cleared {
    /// Joint positions [rad].
    pub q: JointVector,
    /// The redundancy parameter chosen [rad].
    pub psi: f64,
    /// The in-plane check at `q`.
    pub report: ClearanceReport,
}

impl Model {
    /// In-plane obstacle check of the configuration whose frames are in `kin`.
    pub fn check_clearance(
        &self,
        kin: &Kinematics,
        obstacles: &[Obstacle],
        safety_distance_m: f64,
    ) -> ClearanceReport {
        let mut report = ClearanceReport::default();
        self.visit_pairs(kin, obstacles, safety_distance_m, None, |pair| {
            report.pairs.push(pair);
            true
        });
        report
    }

    /// Whether every (plane, link, part) keeps at least `margin_m` of signed clearance;
    /// stops at the first pair that does not.
    pub fn is_clear(
        &self,
        kin: &Kinematics,
        obstacles: &[Obstacle],
        safety_distance_m: f64,
        margin_m: f64,
    ) -> bool {
        let mut clear = true;
        self.visit_pairs(kin, obstacles, safety_distance_m, Some(margin_m), |pair| {
            clear = pair.clearance_m >= margin_m;
            clear
        });
        clear
    }

    /// The part of the first (plane, link, part) pair that keeps less than `margin_m` of
    /// signed clearance, as [`Model::is_clear`] finds it (`None`: clear). Cheaper than the
    /// full report when only a cause is needed (the feasibility map's cells).
    pub fn first_blocking_part(
        &self,
        kin: &Kinematics,
        obstacles: &[Obstacle],
        safety_distance_m: f64,
        margin_m: f64,
    ) -> Option<String> {
        let mut blocking = None;
        self.visit_pairs(kin, obstacles, safety_distance_m, Some(margin_m), |pair| {
            if pair.clearance_m < margin_m {
                blocking = Some(pair.obstacle);
                return false;
            }
            true
        });
        blocking
    }

    /// IK at `psi` (seeded by `near`) and the clearance check there.
    #[allow(clippy::too_many_arguments)] // private: the search's state, passed through
    fn clear_at(
        &self,
        pose: &Pose,
        psi: f64,
        branch: Branch,
        obstacles: &[Obstacle],
        options: &ClearanceOptions,
        ws: &mut Kinematics,
        near: Option<&JointVector>,
    ) -> Result<(JointVector, ClearanceReport)> {
        let q = self.ik_from(pose, psi, branch, Start::near(near))?;
        let report = self.check_clearance(self.kinematics(&q, ws), obstacles, options.safety_distance_m);
        Ok((q, report))
    }

    /// The psi nearest to `psi_prev` at which `branch` reaches `pose` with every plane clear of
    /// `obstacles` by at least `options.margin_m` (paper: readjust the interfering plane).
    ///
    /// Steps outwards from `psi_prev` on a grid of `grid_step_rad` on both sides, and bisects
    /// the boundary between the last blocked and the first clear grid point to
    /// `tolerance_rad`; the clear end of the bracket is returned.
    ///
    /// # Errors
    /// [`Error::Blocked`] naming the obstacle part and plane that stay in the way when no psi
    /// inside the redundancy joint's limits clears them; the IK error when `branch` reaches
    /// the pose at no psi at all.
    pub fn solve_clear(
        &self,
        pose: &Pose,
        psi_prev: f64,
        branch: Branch,
        obstacles: &[Obstacle],
        options: &ClearanceOptions,
    ) -> Result<Cleared> {
        self.solve_clear_near(pose, psi_prev, branch, obstacles, options, None)
    }

    /// [`Model::solve_clear`] while tracking: `near` (the configuration the arm is in) seeds
    /// the numerical IK so that the checks judge the posture the arm will take (see
    /// [`Model::ik_near`]).
    ///
    /// # Errors
    /// As [`Model::solve_clear`].
    pub fn solve_clear_near(
        &self,
        pose: &Pose,
        psi_prev: f64,
        branch: Branch,
        obstacles: &[Obstacle],
        options: &ClearanceOptions,
        near: Option<&JointVector>,
    ) -> Result<Cleared> {
        let mut ws = Kinematics::new(self);
        let limits = *self.limits(self.redundancy_joint());
        let (lo, hi) = limits.sampled_range();
        let psi_prev = psi_prev.clamp(lo, hi);
        let mut search =
            ClearSearch { model: self, pose, branch, obstacles, options, near, worst: None, ik_error: None };
        // The numerical IK follows the posture along psi: each direction of the search seeds
        // with its last solution (the closed form ignores seeds).
        let mut start_q = None;
        // At psi_prev: the full report (kept for the error message when nothing clears).
        match self.clear_at(pose, psi_prev, branch, obstacles, options, &mut ws, near) {
            Ok((q, report))
                if report.min_clearance_m() >= options.margin_m
                    && self.limit_margin(&q) >= options.limit_margin_rad =>
            {
                return Ok(Cleared { q, psi: psi_prev, report });
            }
            Ok((q, report)) => {
                search.worst = report.worst().cloned();
                start_q = Some(q);
            }
            Err(e) => search.ik_error = Some(e),
        }
        let step = options.grid_step_rad.max(1e-6);
        let steps = ((hi - lo) / step).ceil() as usize + 1;
        let mut chain = [start_q, start_q];
        for k in 1..=steps {
            let mut found: Option<(f64, f64, Option<JointVector>)> = None; // (blocked, clear, q)
            for (side, dir) in [-1.0, 1.0].into_iter().enumerate() {
                let psi = psi_prev + dir * step * k as f64;
                if psi < lo - 1e-12 || psi > hi + 1e-12 {
                    continue;
                }
                let psi = psi.clamp(lo, hi);
                let (clear, q) = search.evaluate(psi, chain[side].as_ref(), &mut ws);
                if q.is_some() {
                    chain[side] = q;
                }
                if clear {
                    let blocked = psi_prev + dir * step * (k - 1) as f64;
                    // Nearer of the two sides after bisection: bisect both, keep the nearer.
                    let (a, b, qb) = search.bisect(blocked, psi, q, &mut ws);
                    if found.as_ref().is_none_or(|(_, c, _)| (b - psi_prev).abs() < (c - psi_prev).abs()) {
                        found = Some((a, b, qb));
                    }
                }
            }
            if let Some((_, psi, qb)) = found {
                let seed = qb.as_ref().or(near);
                let (q, report) = self.clear_at(pose, psi, branch, obstacles, options, &mut ws, seed)?;
                return Ok(Cleared { q, psi, report });
            }
        }
        Err(search.failure())
    }
}

/// The psi search of [`Model::solve_clear_near`]: its fixed inputs and what the checks away
/// from the previous psi have found, for the error when no psi clears.
struct ClearSearch<'a> {
    model: &'a Model,
    pose: &'a Pose,
    branch: Branch,
    obstacles: &'a [Obstacle],
    options: &'a ClearanceOptions,
    near: Option<&'a JointVector>,
    /// The worst pair at the previous psi, or else at the first blocked psi.
    worst: Option<Interference>,
    /// The first IK error.
    ik_error: Option<Error>,
}

impl ClearSearch<'_> {
    /// Whether `psi` is clear (IK seeded by `seed`, or quick from `near`), and the IK solution
    /// there. Away from the previous psi only "clear or not", which stops at the first blocking
    /// pair; the full report only for the first blocked psi when none is kept yet.
    fn evaluate(
        &mut self,
        psi: f64,
        seed: Option<&JointVector>,
        ws: &mut Kinematics,
    ) -> (bool, Option<JointVector>) {
        let (model, options, obstacles) = (self.model, self.options, self.obstacles);
        let solved =
            model.ik_from(self.pose, psi, self.branch, seed.map_or(Start::Quick(self.near), Start::Continue));
        match solved {
            Ok(q) => {
                let kin = model.kinematics(&q, ws);
                let clear = model.limit_margin(&q) >= options.limit_margin_rad
                    && model.is_clear(kin, obstacles, options.safety_distance_m, options.margin_m);
                if !clear && self.worst.is_none() {
                    self.worst =
                        model.check_clearance(kin, obstacles, options.safety_distance_m).worst().cloned();
                }
                (clear, Some(q))
            }
            Err(e) => {
                self.ik_error.get_or_insert(e);
                (false, None)
            }
        }
    }

    /// Bisects between the blocked psi `blocked` and the clear psi `clear` (solution `q`) to
    /// `tolerance_rad`: the final (blocked, clear) bracket and the solution at its clear end.
    fn bisect(
        &mut self,
        blocked: f64,
        clear: f64,
        q: Option<JointVector>,
        ws: &mut Kinematics,
    ) -> (f64, f64, Option<JointVector>) {
        let (mut a, mut b, mut qb) = (blocked, clear, q);
        while (b - a).abs() > self.options.tolerance_rad {
            let mid = 0.5 * (a + b);
            let (clear, q) = self.evaluate(mid, qb.as_ref(), ws);
            if clear {
                (b, qb) = (mid, q);
            } else {
                a = mid;
            }
        }
        (a, b, qb)
    }

    /// The error when no psi clears: the obstacle part and plane still in the way, else the
    /// IK error (the branch reaches the pose at no psi checked).
    fn failure(self) -> Error {
        match self.worst {
            Some(w) => Error::Blocked {
                obstacle: w.obstacle,
                plane: w.plane + 1,
                joint: self.model.joints()[self.model.redundancy_joint()].name.clone(),
                clearance_m: w.clearance_m,
            },
            None => self.ik_error.unwrap_or(Error::InvalidInput { what: "empty psi range".into() }),
        }
    }
}

/// Exact 3D clearance of one configuration: every link capsule against every obstacle part
/// (parry3d), as the simulator measures it, but from the planner's kinematics.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CapsuleClearance {
    /// Smallest distance between a capsule surface and a part [m] (0 when touching;
    /// infinity without obstacles).
    pub min_distance_m: f64,
    /// (capsule, part) pairs touching or penetrating.
    pub contacts: usize,
    /// Deepest penetration [m].
    pub deepest_penetration_m: f64,
}

impl Model {
    /// [`CapsuleClearance`] of the configuration whose frames are in `kin`.
    pub fn capsule_clearance(&self, kin: &Kinematics, obstacles: &[Obstacle]) -> CapsuleClearance {
        use parry3d_f64::math::{Pose as P3, Vector as V3};
        use parry3d_f64::shape::Capsule;
        let mut out = CapsuleClearance { min_distance_m: f64::INFINITY, ..CapsuleClearance::default() };
        // The parts' true shapes (a mesh piece, not the box the methods see): this is a verdict.
        let parts: Vec<&Part> = obstacles.iter().flat_map(|o| o.parts.iter()).collect();
        let r = self.link_radius_m();
        for pts in &kin.plane_points {
            for w in pts.windows(2) {
                let capsule =
                    Capsule::new(V3::new(w[0].x, w[0].y, w[0].z), V3::new(w[1].x, w[1].y, w[1].z), r);
                for part in &parts {
                    // Far parts cannot lower the minimum nor touch: skip the exact query.
                    if part.distance_lower_bound(&w[0], &w[1], r) > out.min_distance_m.max(0.0) {
                        continue;
                    }
                    let (pose, shape) = part.shape();
                    let shape = shape.as_ref();
                    let d = parry3d_f64::query::distance(&P3::IDENTITY, &capsule, pose, shape)
                        .map_or(f64::INFINITY, |d| d.distance);
                    out.min_distance_m = out.min_distance_m.min(d);
                    if d <= 0.0 {
                        out.contacts += 1;
                        if let Ok(Some(c)) =
                            parry3d_f64::query::contact(&P3::IDENTITY, &capsule, pose, shape, 0.0)
                        {
                            out.deepest_penetration_m = out.deepest_penetration_m.max(-c.dist);
                        }
                    }
                }
            }
        }
        out
    }
}

impl Model {
    /// The link capsule and obstacle part nearest each other at `q` (3D, as
    /// [`Model::capsule_clearance`] measures): the joint that moves the link, the part's name
    /// and their distance [m]; `None` without obstacles. For the marks of a run that touched
    /// an obstacle or came inside the safety distance: which link and which obstacle.
    pub fn nearest_link_and_part(
        &self,
        q: &JointVector,
        obstacles: &[Obstacle],
    ) -> Option<(String, String, f64)> {
        use parry3d_f64::math::{Pose as P3, Vector as V3};
        use parry3d_f64::shape::Capsule;
        let chain = self.chain();
        let poses = chain.body_poses(q);
        let mut best: Option<(String, String, f64)> = None;
        for s in chain.link_segments() {
            let pose = &poses[s.body];
            let (a, b) =
                (pose * nalgebra::Point3::from(s.start_body), pose * nalgebra::Point3::from(s.end_body));
            let capsule = Capsule::new(V3::new(a.x, a.y, a.z), V3::new(b.x, b.y, b.z), self.link_radius_m());
            for part in obstacles.iter().flat_map(|o| o.parts.iter()) {
                let (part_pose, shape) = part.shape();
                let d = parry3d_f64::query::distance(&P3::IDENTITY, &capsule, part_pose, shape.as_ref())
                    .map_or(f64::INFINITY, |d| d.distance);
                if best.as_ref().is_none_or(|(_, _, bd)| d < *bd) {
                    best = Some((chain.joints[s.body].name.clone(), part.name.clone(), d));
                }
            }
        }
        best
    }
}
