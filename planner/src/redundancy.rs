//! The redundancy parameter psi: IK entry points, branch enumeration, psi selection and the
//! self-motion dq/dpsi.

use nalgebra::Vector6;

use crate::error::{Error, Result};
use crate::fk::{others, without_column};
use crate::ik::{Branch, IkSolver, Raw};
use crate::model::Model;
use robot::chain::{JointVector, Pose};

/// One IK solution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solution {
    /// Joint positions [rad], inside the limits.
    pub q: JointVector,
    /// The redundancy parameter: the redundancy joint's angle [rad].
    pub psi: f64,
    /// The branch that produced it.
    pub branch: Branch,
}

/// Options of [`Model::ik_best_psi`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PsiSearch {
    /// Grid samples over the redundancy joint's range before refining (default 181).
    pub grid: usize,
    /// Golden-section iterations around the best sample (default 40).
    pub refine_iterations: usize,
}

impl Default for PsiSearch {
    fn default() -> Self {
        Self { grid: 181, refine_iterations: 40 }
    }
}

fn check_pose(pose: &Pose) -> Result<()> {
    let r = pose.rotation.matrix();
    if !(pose.translation.vector.iter().all(|v| v.is_finite()) && r.iter().all(|v| v.is_finite())) {
        return Err(Error::InvalidInput { what: "target pose contains NaN or infinity".into() });
    }
    let defect = (r.transpose() * r - nalgebra::Matrix3::identity()).norm();
    if defect > 1e-6 {
        return Err(Error::InvalidInput {
            what: format!("target rotation is not orthonormal (|R^T R - I| = {defect:.3e})"),
        });
    }
    Ok(())
}

/// How the numerical IK starts ([`Model::ik_from`]; the closed form ignores it).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Start<'a> {
    /// Structured and quasi-random seeds.
    Cold,
    /// The previous solution first, then as cold (tracking).
    Near(&'a JointVector),
    /// The seed, if any, then the structured seeds only (searches over many psi, where a
    /// branch missed at one psi is found at the next).
    Quick(Option<&'a JointVector>),
    /// Newton from a solution at a nearby psi alone (continuation along a psi search).
    Continue(&'a JointVector),
}

impl<'a> Start<'a> {
    /// Tracking when there is a previous solution, cold otherwise.
    pub(crate) fn near(q: Option<&'a JointVector>) -> Self {
        q.map_or(Start::Cold, Start::Near)
    }
}

impl Model {
    fn solver(&self) -> Result<&IkSolver> {
        self.ik.as_ref().map_err(|reason| Error::IkUnsupported { reason: reason.clone() })
    }

    /// IK for one redundancy value `psi` [rad] and one branch: the closed form, or the
    /// numerical solver of `crate::ik::numeric` for arms without one.
    ///
    /// # Errors
    /// [`Error::Unreachable`], [`Error::Singular`] and [`Error::JointLimit`] name the joint or
    /// condition that failed; [`Error::InvalidInput`] for non-finite input;
    /// [`Error::IkUnsupported`] when the robot's structure has no closed form.
    pub fn ik(&self, pose: &Pose, psi: f64, branch: Branch) -> Result<JointVector> {
        self.ik_from(pose, psi, branch, Start::Cold)
    }

    /// [`Model::ik`] while tracking: `near` (the previous solution) seeds the numerical solver
    /// and picks the turn of joints whose range exceeds one turn. The closed form ignores it.
    ///
    /// # Errors
    /// As [`Model::ik`].
    pub fn ik_near(&self, pose: &Pose, psi: f64, branch: Branch, near: &JointVector) -> Result<JointVector> {
        self.ik_from(pose, psi, branch, Start::Near(near))
    }

    /// IK started as `start` says (the closed form ignores it). A configuration outside the
    /// limits (the redundancy joint's included) is never a solution: it is the error that names
    /// the joint.
    pub(crate) fn ik_from(
        &self,
        pose: &Pose,
        psi: f64,
        branch: Branch,
        start: Start<'_>,
    ) -> Result<JointVector> {
        let q = self.ik_unchecked(pose, psi, branch, start)?;
        match (0..robot::chain::DOF).find(|&i| !self.limits(i).contains(q[i])) {
            None => Ok(q),
            Some(i) => {
                let l = self.limits(i);
                Err(Error::JointLimit {
                    joint: self.joints()[i].name.clone(),
                    value_rad: q[i],
                    min_rad: l.lower,
                    max_rad: l.upper,
                })
            }
        }
    }

    fn ik_unchecked(&self, pose: &Pose, psi: f64, branch: Branch, start: Start<'_>) -> Result<JointVector> {
        check_pose(pose)?;
        if !psi.is_finite() {
            return Err(Error::InvalidInput { what: format!("psi = {psi}") });
        }
        if self.use_numeric {
            let n = &self.numeric;
            return match start {
                Start::Cold => n.solve(self, pose, psi, branch, None, true),
                Start::Near(q) => n.solve(self, pose, psi, branch, Some(q), true),
                Start::Quick(q) => n.solve(self, pose, psi, branch, q, false),
                Start::Continue(q) => n.continue_from(self, pose, psi, branch, q),
            };
        }
        let solver = self.solver()?;
        let mut out = None;
        solver.solve(self.joints(), pose, psi, |b| b == branch, |_, r| out = Some(r));
        let first = out.expect("the requested branch is always emitted");
        self.solve_exact(solver, pose, psi, branch, first)
    }

    /// Closed-form IK for `psi` on every branch, in [`Branch::ALL`] order.
    ///
    /// # Errors
    /// The outer error is for input or structure problems; each branch has its own result.
    pub fn ik_branches(&self, pose: &Pose, psi: f64) -> Result<Vec<(Branch, Result<JointVector>)>> {
        check_pose(pose)?;
        if !psi.is_finite() {
            return Err(Error::InvalidInput { what: format!("psi = {psi}") });
        }
        if self.use_numeric {
            return Ok(Branch::ALL
                .into_iter()
                .map(|b| (b, self.numeric.solve(self, pose, psi, b, None, true)))
                .collect());
        }
        let solver = self.solver()?;
        let mut out = Vec::with_capacity(8);
        solver.solve(self.joints(), pose, psi, |_| true, |b, r| out.push((b, r)));
        let out = out.into_iter().map(|(b, r)| (b, self.solve_exact(solver, pose, psi, b, r)));
        let mut out: Vec<_> = out.collect();
        out.sort_by_key(|(b, _)| b.index());
        Ok(out)
    }

    /// Every valid solution for `psi` (the branches that succeed).
    ///
    /// # Errors
    /// As [`Model::ik_branches`]; an empty list is not an error.
    pub fn ik_all(&self, pose: &Pose, psi: f64) -> Result<Vec<Solution>> {
        Ok(self
            .ik_branches(pose, psi)?
            .into_iter()
            .filter_map(|(branch, r)| r.ok().map(|q| Solution { q, psi, branch }))
            .collect())
    }

    /// Closed form, made exact on the URDF's chain where it needs to be.
    ///
    /// The solver inverts an idealised chain (axes exactly through the shoulder and wrist
    /// points) to rounding error. Two things can cost digits near a singularity, both
    /// predicted from the solution's conditioning c: the URDF missing those points (rounded
    /// angles; error ~ miss / c), removed by solving once more for `D(q)^-1 * target` with the
    /// pose defect `D(q) = FK(q) FK_ideal(q)^-1` (D changes by ~1e-12 over the workspace, so one
    /// pass suffices); and rounding in acos near +-1 (error ~ 1e-16 / c^2), recovered by
    /// Gauss-Newton steps on the exact chain. Well-conditioned solutions skip both.
    fn solve_exact(
        &self,
        solver: &IkSolver,
        pose: &Pose,
        psi: f64,
        branch: Branch,
        first: Result<Raw>,
    ) -> Result<JointVector> {
        let raw = first?;
        let cond = raw.conditioning.max(1e-300);
        let defect_error = solver.defect_m() / cond;
        let rounding_error = 1e-16 / (cond * cond);
        if defect_error + rounding_error <= 1e-10 {
            return Ok(raw.q);
        }
        let mut q = raw.q;
        if defect_error > 1e-10 {
            let sc = robot::math::sin_cos_table(&q);
            let defect = self.fk_sc(&q, &sc) * solver.fk_ideal(&sc).inverse();
            let corrected = defect.inverse() * pose;
            let mut next = None;
            solver.solve(self.joints(), &corrected, psi, |b| b == branch, |_, r| next = Some(r));
            if let Some(Ok(next)) = next {
                q = next.q;
            }
        }
        if rounding_error <= 1e-10 {
            return Ok(q);
        }
        let (q, miss) = self.polish(q, pose);
        if miss > 1e-10 {
            return Err(Error::Unreachable {
                condition: format!(
                    "branch {branch} at psi = {psi:.6} rad ends {miss:.3e} short of the pose (edge of the reachable set)"
                ),
            });
        }
        Ok(q)
    }

    /// Gauss-Newton steps on the exact chain (psi held) with backtracking, taken only while
    /// they shrink the pose error and stay inside the limits: next to singularities the closed
    /// form's own rounding is amplified (acos near +-1), and this recovers the digits.
    fn polish(&self, q: JointVector, target: &Pose) -> (JointVector, f64) {
        let p = self.redundancy_joint;
        let error = |tip: &Pose| robot::math::pose_error(target, tip);
        let mut best = q;
        let (tip, mut j) = self.fk_jacobian(&q);
        let mut e = error(&tip);
        'outer: for _ in 0..8 {
            let norm = e.norm();
            if norm < 1e-16 {
                break;
            }
            let Some(step) = without_column(&j, p).lu().solve(&e) else { break };
            if !(step.amax() < 1e-3) {
                break;
            }
            if step.amax() < 1e-15 {
                break;
            }
            let mut scale = 1.0;
            loop {
                let mut next = best;
                for (col, i) in others(p).enumerate() {
                    next[i] += scale * step[col];
                }
                if self.within_limits(&next) {
                    let e_next = error(&self.fk(&next));
                    if e_next.norm() < norm {
                        (best, e) = (next, e_next);
                        j = self.jacobian(&best);
                        break;
                    }
                }
                scale *= 0.5;
                if scale < 0.2 {
                    break 'outer;
                }
            }
        }
        (best, e.norm())
    }

    /// The psi of `branch` that keeps every joint farthest from its limits (the largest
    /// smallest margin), by a grid over the redundancy joint's range and golden-section
    /// refinement around the best sample.
    ///
    /// # Errors
    /// The error of the middle grid sample when no psi on the grid gives a solution.
    pub fn ik_best_psi(&self, pose: &Pose, branch: Branch, search: PsiSearch) -> Result<Solution> {
        let limits = self.limits(self.redundancy_joint);
        let (lo, hi) = limits.sampled_range();
        // The numerical solver pays for every sample (and most for the branches that do not
        // exist): a grid of at most 10-degree steps, chained, then the same refinement.
        let n = if self.use_numeric { search.grid.clamp(3, 37) } else { search.grid.max(3) };
        let step = (hi - lo) / (n - 1) as f64;
        // Consecutive samples seed the numerical IK with the last solution (the closed form
        // ignores the seed).
        let last = std::cell::Cell::new(None::<JointVector>);
        let solve = |psi: f64| match last.get() {
            Some(seed) => self.ik_from(pose, psi, branch, Start::Continue(&seed)),
            None => self.ik_from(pose, psi, branch, Start::Quick(None)),
        };
        let score = |psi: f64| match solve(psi) {
            Ok(q) => {
                last.set(Some(q));
                (self.limit_margin(&q), Ok(q))
            }
            Err(e) => (f64::NEG_INFINITY, Err(e)),
        };
        let mut best: Option<(f64, f64, JointVector)> = None;
        let mut first_error = None;
        for k in 0..n {
            let psi = lo + step * k as f64;
            match score(psi) {
                (m, Ok(q)) if best.is_none_or(|(bm, _, _)| m > bm) => best = Some((m, psi, q)),
                (_, Err(e)) if k == n / 2 || first_error.is_none() => first_error = Some(e),
                _ => {}
            }
        }
        let Some((mut best_m, mut best_psi, mut best_q)) = best else {
            return Err(first_error.expect("an error is kept when nothing succeeds"));
        };
        let (mut a, mut b) = ((best_psi - step).max(lo), (best_psi + step).min(hi));
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..search.refine_iterations {
            let x1 = b - g * (b - a);
            let x2 = a + g * (b - a);
            let (m1, r1) = score(x1);
            let (m2, r2) = score(x2);
            for (m, x, r) in [(m1, x1, r1), (m2, x2, r2)] {
                if let Ok(q) = r
                    && m > best_m
                {
                    (best_m, best_psi, best_q) = (m, x, q);
                }
            }
            if m1 >= m2 { b = x2 } else { a = x1 }
        }
        Ok(Solution { q: best_q, psi: best_psi, branch })
    }

    /// The IK branch `q` lies in, as this robot's IK defines branches, or `None` where that
    /// is not determined (next to a branch boundary, outside the limits). With the closed form:
    /// the branch whose solution at `FK(q)` and `psi = q[redundancy joint]` is `q` itself, when
    /// exactly one is (within 1e-5 rad) and every other branch's solution is at least 1e-3 rad
    /// away; with the numerical solver: [`Model::branch_of`] when every sign quantity is at
    /// least `margin` from zero ([`Model::branch_of_clear`]).
    pub fn branch_at(&self, q: &JointVector, margin: f64) -> Option<Branch> {
        self.branch_near(q, margin, None)
    }

    /// [`Model::branch_at`] when `q` is expected on `hint` (the branch of the previous instant):
    /// with the closed form, that branch alone is solved first and, when its solution is `q`,
    /// it is the answer (the common case, an eighth of the work).
    pub fn branch_near(&self, q: &JointVector, margin: f64, hint: Option<Branch>) -> Option<Branch> {
        if self.use_numeric || self.ik.is_err() {
            return self.branch_of_clear(q, margin);
        }
        // The closed form's own chain (its idealised FK), so that the branch's raw solution is
        // `q` to rounding error without the exact-chain corrections: this runs at every
        // recorded instant of a run.
        let solver = self.ik.as_ref().ok()?;
        let pose = solver.fk_ideal(&robot::math::sin_cos_table(q));
        let distance = |s: &JointVector| {
            (0..robot::chain::DOF).map(|i| robot::math::wrap_pi(s[i] - q[i]).abs()).fold(0.0, f64::max)
        };
        if let Some(h) = hint {
            let mut same = false;
            solver.solve(
                self.joints(),
                &pose,
                q[self.redundancy_joint],
                |b| b == h,
                |_, r| {
                    same = r.is_ok_and(|raw| distance(&raw.q) < 1e-5);
                },
            );
            if same {
                return Some(h);
            }
        }
        let mut found: Vec<(f64, Branch)> = Vec::with_capacity(8);
        solver.solve(
            self.joints(),
            &pose,
            q[self.redundancy_joint],
            |_| true,
            |b, r| {
                if let Ok(raw) = r {
                    found.push((distance(&raw.q), b));
                }
            },
        );
        found.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (d1, b1) = *found.first()?;
        let separated = found.get(1).is_none_or(|(d2, _)| *d2 > 1e-3);
        (d1 < 1e-5 && separated).then_some(b1)
    }

    /// Self-motion `dq/dpsi` at `q`: the joint velocity that keeps the tip pose fixed while the
    /// redundancy joint turns at 1 rad/s. It spans the null space of J(q).
    ///
    /// # Errors
    /// [`Error::Singular`] when the six other joints cannot hold the pose (their 6x6 part of
    /// the Jacobian is singular), so psi does not parametrise the self-motion there.
    pub fn self_motion(&self, q: &JointVector) -> Result<JointVector> {
        let j = self.jacobian(q);
        let p = self.redundancy_joint;
        let a = without_column(&j, p);
        let b: Vector6<f64> = -j.column(p);
        let singular = || Error::Singular {
            condition: format!(
                "with {} as the redundancy parameter the other six joints are singular here",
                self.joints()[p].name
            ),
        };
        let x = a.lu().solve(&b).ok_or_else(singular)?;
        if !x.iter().all(|v| v.is_finite()) || x.norm() > 1e8 {
            return Err(singular());
        }
        let mut v = JointVector::zeros();
        v[p] = 1.0;
        for (col, i) in others(p).enumerate() {
            v[i] = x[col];
        }
        Ok(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_inverts_the_idealised_chain_exactly() {
        for file in ["cp7.urdf", "kuka_iiwa.urdf", "franka_panda.urdf"] {
            let path =
                std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/robots").join(file);
            let model = crate::load_robot(&path).unwrap();
            let solver = model.ik.as_ref().unwrap();
            let p = model.redundancy_joint;
            let mut worst = 0.0f64;
            let mut x = 0.37f64;
            for _ in 0..2000 {
                let q = JointVector::from_fn(|i, _| {
                    x = (x * 997.0 + 0.123).fract();
                    let l = model.limits(i);
                    l.lower + (l.upper - l.lower) * x
                });
                let pose = solver.fk_ideal(&robot::math::sin_cos_table(&q));
                let mut nearest = f64::INFINITY;
                solver.solve(
                    model.joints(),
                    &pose,
                    q[p],
                    |_| true,
                    |_, r| {
                        if let Ok(s) = r {
                            nearest = nearest.min((s.q - q).amax());
                        }
                    },
                );
                worst = worst.max(nearest);
            }
            assert!(worst < 1e-7, "{file}: {worst:e}");
            eprintln!("{file}: ideal round trip {worst:e}");
        }
    }
}
