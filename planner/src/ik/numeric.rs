//! Numerical IK at a given psi for arms without the closed form (an xArm 7's wrist, whose
//! last axis misses the J5-J6 point; Kinova- or Sawyer-like offsets).
//!
//! Same interface as the closed form: the redundancy joint is locked at psi, the other six
//! joints are solved by a damped Newton (Levenberg-Marquardt) method on the exact chain, and
//! the eight branches are the sign patterns the closed form produces on an S-R-S arm:
//! the sign of the shoulder swing, of the elbow swing measured from its stretched angle, and
//! of the wrist swing (the first, the middle and the last swing joint other than the
//! redundancy joint). Inside one sign region the solution at a given psi is unique for such
//! arms (the region boundaries are the singular surfaces), so the answer does not depend on
//! the seed; the seed only decides how fast Newton gets there.
//!
//! Seeds: the previous solution when tracking ([`crate::Model::ik_near`]); for a cold start a
//! fixed list (the branch's signs at two swing magnitudes, the first roll pointed at the
//! target and opposite, the other rolls at 0, +-pi/2 and pi), tried in order until one
//! converges inside the branch. Revolute angles are wrapped to (-pi, pi] (cold) or to the
//! turn nearest the seed (tracking) and then into the limits when another turn fits.

use nalgebra::{Matrix6, Vector3};

use super::Branch;
use crate::decompose::{Decomposition, Role};
use crate::error::{Error, Result};
use crate::fk::{others, without_column};
use crate::model::Model;
use robot::chain::{DOF, JointType, JointVector, Pose};
use robot::math::wrap_pi;

/// Pose error below which Newton has converged (position [m] and rotation [rad] combined).
const CONVERGED: f64 = 1e-13;
/// Newton iterations per seed.
const ITERATIONS: usize = 60;

/// Cold seeds after which a pose reached on no branch counts as out of reach at this psi.
const UNREACHABLE_AFTER: usize = 64;
/// Quasi-random seeds tried after the structured ones.
const HALTON_SEEDS: usize = 96;
const PRIMES: [usize; 6] = [2, 3, 5, 7, 11, 13];

/// The `k`-th element of the van der Corput sequence in base `b`, in (0, 1).
fn halton(mut k: usize, b: usize) -> f64 {
    let (mut f, mut x) = (1.0, 0.0);
    while k > 0 {
        f /= b as f64;
        x += f * (k % b) as f64;
        k /= b;
    }
    x
}

/// What the numerical solver needs to know about the arm, fixed at load time.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct NumericIk {
    /// The six joints solved for (all but the redundancy joint), in chain order.
    free: [usize; 6],
    /// The swing joints that tell the branches apart: shoulder, elbow, wrist.
    shoulder: Option<usize>,
    elbow: Option<usize>,
    wrist: Option<usize>,
    /// The elbow's angle where shoulder, elbow and wrist centres line up [rad].
    elbow_stretch_rad: f64,
    /// Roll joints among the free joints, base to tip (the cold-start seeds vary them).
    rolls: Vec<usize>,
}

impl NumericIk {
    /// Solver data for the chain of `decomposition` with `redundancy` locked; `points` and
    /// `axes` are the joint centres and axes at q = 0.
    pub(crate) fn new(
        decomposition: &Decomposition,
        redundancy: usize,
        points: &[Vector3<f64>; DOF],
        axes: &[Vector3<f64>; DOF],
    ) -> Self {
        let mut free = [0; 6];
        for (slot, i) in free.iter_mut().zip(others(redundancy)) {
            *slot = i;
        }
        let mut swings: Vec<usize> =
            free.iter().copied().filter(|&i| decomposition.roles[i] == Role::Swing).collect();
        // No planes to tell swings from rolls (one joint per plane): the alternating
        // roll-swing layout of 7-joint arms, J2, J4, J6.
        if swings.is_empty() {
            swings = free.iter().copied().filter(|&i| i % 2 == 1).collect();
        }
        let (shoulder, wrist) =
            (swings.first().copied(), swings.last().copied().filter(|_| swings.len() > 1));
        let elbow = (swings.len() > 2).then(|| swings[swings.len() / 2]);
        let elbow_stretch_rad = match (shoulder, elbow, wrist) {
            (Some(s), Some(e), Some(w)) => {
                let a = axes[e];
                let perp = |v: Vector3<f64>| v - a * a.dot(&v);
                let u = -perp(points[s] - points[e]);
                let v = perp(points[w] - points[e]);
                // Turning the elbow by the angle from v to u lines the wrist up beyond the elbow.
                a.dot(&v.cross(&u)).atan2(v.dot(&u))
            }
            _ => 0.0,
        };
        let rolls = free
            .iter()
            .copied()
            .filter(|&i| decomposition.roles[i] == Role::Roll && !swings.contains(&i))
            .collect();
        Self { free, shoulder, elbow, wrist, elbow_stretch_rad, rolls }
    }

    /// The branch `q` lies in, from the joint frames at `q` (a flag without its joints counts
    /// as `+`): the side of the shoulder pair's plane the wrist centre is on, the sense the
    /// elbow bends about its axis, and the sense of the wrist swing axis against the two
    /// axes around it.
    pub(crate) fn branch_of(&self, model: &Model, q: &JointVector) -> Branch {
        let (_, points, axes) = model.joint_frames(q);
        let (Some(s), Some(w)) = (self.shoulder, self.wrist) else {
            return Branch { shoulder: true, elbow: true, wrist: true };
        };
        let to_wrist = points[w] - points[s];
        let shoulder = match s.checked_sub(1) {
            Some(before) => axes[before].cross(&axes[s]).dot(&to_wrist) >= 0.0,
            None => wrap_pi(q[s]) >= 0.0,
        };
        let elbow = self
            .elbow
            .is_none_or(|e| axes[e].dot(&(points[e] - points[s]).cross(&(points[w] - points[e]))) >= 0.0);
        let wrist = if w >= 1 && w + 1 < DOF {
            axes[w].dot(&axes[w - 1].cross(&axes[w + 1])) >= 0.0
        } else {
            wrap_pi(q[w]) >= 0.0
        };
        Branch { shoulder, elbow, wrist }
    }

    /// How clearly `q` lies inside its branch: the smallest of the three sign quantities of
    /// [`NumericIk::branch_of`], each normalised to [-1, 1] (the sine of the angle that decides
    /// it), in absolute value; 1 for a flag without its joints. Near 0 the branch is not
    /// determined (a straight elbow or wrist, the wrist centre on the shoulder's plane).
    pub(crate) fn branch_margin(&self, model: &Model, q: &JointVector) -> f64 {
        let (_, points, axes) = model.joint_frames(q);
        let (Some(s), Some(w)) = (self.shoulder, self.wrist) else {
            return 1.0;
        };
        let unit = |v: Vector3<f64>| v / v.norm().max(1e-300);
        let to_wrist = unit(points[w] - points[s]);
        let shoulder = match s.checked_sub(1) {
            Some(before) => axes[before].cross(&axes[s]).dot(&to_wrist),
            None => q[s].sin(),
        };
        let elbow = self
            .elbow
            .map_or(1.0, |e| axes[e].dot(&unit(points[e] - points[s]).cross(&unit(points[w] - points[e]))));
        let wrist =
            if w >= 1 && w + 1 < DOF { axes[w].dot(&axes[w - 1].cross(&axes[w + 1])) } else { q[w].sin() };
        shoulder.abs().min(elbow.abs()).min(wrist.abs())
    }

    /// Whether `branch` is one the sign joints can tell apart (the others would repeat `+`).
    fn distinct(&self, branch: Branch) -> bool {
        (branch.shoulder || self.shoulder.is_some())
            && (branch.elbow || self.elbow.is_some())
            && (branch.wrist || self.wrist.is_some())
    }

    /// The cold-start seeds of `branch` for a target at `target` (psi already set in `base`).
    fn seeds(
        &self,
        model: &Model,
        target: &Pose,
        branch: Branch,
        base: &JointVector,
        thorough: bool,
    ) -> Vec<JointVector> {
        let mut out = Vec::new();
        let p = target.translation.vector;
        let heading = p.y.atan2(p.x);
        let first_roll = self.rolls.first().copied();
        let quarter = std::f64::consts::FRAC_PI_2;
        let roll_values = [0.0, quarter, -quarter, std::f64::consts::PI];
        let magnitudes: &[f64] = if thorough { &[0.6, 1.3] } else { &[0.9] };
        for &magnitude in magnitudes {
            for first in [heading, heading + std::f64::consts::PI] {
                for k in 0..roll_values.len().pow(self.rolls.len().saturating_sub(1).min(2) as u32) {
                    let mut q = *base;
                    let set = |q: &mut JointVector, j: Option<usize>, positive: bool, zero: f64| {
                        if let Some(j) = j {
                            q[j] = zero + if positive { magnitude } else { -magnitude };
                        }
                    };
                    set(&mut q, self.shoulder, branch.shoulder, 0.0);
                    set(&mut q, self.elbow, branch.elbow, self.elbow_stretch_rad);
                    set(&mut q, self.wrist, branch.wrist, 0.0);
                    if let Some(j) = first_roll {
                        q[j] = wrap_pi(first);
                    }
                    let mut code = k;
                    for &j in self.rolls.iter().skip(1).take(2) {
                        q[j] = roll_values[code % roll_values.len()];
                        code /= roll_values.len();
                    }
                    for &j in &self.free {
                        let l = model.limits(j);
                        if model.joints()[j].joint_type == JointType::Prismatic || !l.contains(q[j]) {
                            q[j] = q[j].clamp(l.lower, l.upper);
                        }
                    }
                    out.push(q);
                }
            }
        }
        out
    }

    /// `q` moved from branch `from` towards `to` by the closed form's symmetries: the elbow
    /// mirrored about its stretched angle first (it moves the wrist centre, so the shoulder
    /// flag is decided after it), else the shoulder pair turned by (pi, mirror), else the
    /// wrist triple by (pi, mirror, pi).
    fn flip(&self, mut q: JointVector, from: Branch, to: Branch) -> JointVector {
        let pi = std::f64::consts::PI;
        if from.elbow != to.elbow
            && let Some(e) = self.elbow
        {
            q[e] = 2.0 * self.elbow_stretch_rad - q[e];
        } else if from.shoulder != to.shoulder
            && let Some(s) = self.shoulder
        {
            if s >= 1 {
                q[s - 1] += pi;
            }
            q[s] = -q[s];
        } else if from.wrist != to.wrist
            && let Some(w) = self.wrist
        {
            q[w] = -q[w];
            if w >= 1 {
                q[w - 1] += pi;
            }
            if w + 1 < DOF {
                q[w + 1] += pi;
            }
        }
        q
    }

    /// Damped Newton from `seed` (psi held); the converged q and its pose error.
    fn newton(&self, model: &Model, target: &Pose, seed: JointVector) -> (JointVector, f64) {
        let error = |tip: &Pose| robot::math::pose_error(target, tip);
        let mut q = seed;
        let (tip, mut j) = model.fk_jacobian(&q);
        let mut e = error(&tip);
        let mut mu = 1e-4;
        let mut slow = 0;
        for _ in 0..ITERATIONS {
            let norm = e.norm();
            if norm < CONVERGED {
                break;
            }
            // Stuck at a residual (the pose is out of reach from here): give up early.
            if slow >= 15 && norm > 1e-6 {
                break;
            }

            let a = without_column(&j, model.redundancy_joint());
            let ata = a.transpose() * a;
            let atb = a.transpose() * e;
            let mut improved = false;
            for _ in 0..12 {
                let damped = ata + Matrix6::identity() * mu;
                let Some(step) = damped.cholesky().map(|c| c.solve(&atb)) else {
                    mu *= 10.0;
                    continue;
                };
                let scale = (0.5 / step.amax().max(1e-300)).min(1.0);
                let mut next = q;
                for (col, &i) in self.free.iter().enumerate() {
                    next[i] += scale * step[col];
                }
                let (tip_next, j_next) = model.fk_jacobian(&next);
                let e_next = error(&tip_next);
                if e_next.norm() < norm {
                    slow = if e_next.norm() > 0.9 * norm { slow + 1 } else { 0 };
                    (q, j, e) = (next, j_next, e_next);
                    mu = (mu / 10.0).max(1e-15);
                    improved = true;
                    break;
                }
                mu *= 10.0;
            }
            if !improved {
                break;
            }
        }
        (q, e.norm())
    }

    /// Angles wrapped to one turn: the one nearest `near` when tracking, (-pi, pi] when not,
    /// then into the limits when another turn fits there.
    fn wrap(&self, model: &Model, q: &mut JointVector, near: Option<&JointVector>) {
        for &i in &self.free {
            if model.joints()[i].joint_type != JointType::Revolute {
                continue;
            }
            let centre = near.map_or(0.0, |n| n[i]);
            let mut v = centre + wrap_pi(q[i] - centre);
            let l = model.limits(i);
            for turn in [std::f64::consts::TAU, -std::f64::consts::TAU] {
                if !l.contains(v) && l.contains(v + turn) {
                    v += turn;
                }
            }
            q[i] = v;
        }
    }

    /// Continuation: Newton from `seed` alone (psi set), for a search that steps psi in small
    /// increments from a solution (`crate::clearance`). No cold start: a failure means the
    /// posture followed does not continue to this psi.
    pub(crate) fn continue_from(
        &self,
        model: &Model,
        target: &Pose,
        psi: f64,
        branch: Branch,
        seed: &JointVector,
    ) -> Result<JointVector> {
        let mut start = *seed;
        start[model.redundancy_joint()] = psi;
        let (mut q, miss) = self.newton(model, target, start);
        if miss > 1e-10 {
            return Err(Error::Unreachable {
                condition: format!(
                    "numerical IK: the posture followed does not reach the pose at psi = {psi:.6} rad (closest {miss:.3e})"
                ),
            });
        }
        self.wrap(model, &mut q, Some(seed));
        if self.branch_of(model, &q) != branch {
            return Err(Error::Unreachable {
                condition: format!(
                    "numerical IK: the posture followed leaves branch {branch} at psi = {psi:.6} rad"
                ),
            });
        }
        match self.limit_violation(model, &q) {
            Some(e) => Err(e),
            None => Ok(q),
        }
    }

    /// The first solved joint outside its limits at `q`, as the error that names it.
    fn limit_violation(&self, model: &Model, q: &JointVector) -> Option<Error> {
        let i = self.free.iter().copied().find(|&i| !model.limits(i).contains(q[i]))?;
        let l = model.limits(i);
        Some(Error::JointLimit {
            joint: model.joints()[i].name.clone(),
            value_rad: q[i],
            min_rad: l.lower,
            max_rad: l.upper,
        })
    }

    /// IK of `target` at `psi` on `branch`, trying `near` first when given; `thorough` adds
    /// the quasi-random seeds (searches that try many psi skip them: a branch missed at one
    /// psi is found at the next).
    pub(crate) fn solve(
        &self,
        model: &Model,
        target: &Pose,
        psi: f64,
        branch: Branch,
        near: Option<&JointVector>,
        thorough: bool,
    ) -> Result<JointVector> {
        let p = model.redundancy_joint();
        if !self.distinct(branch) {
            return Err(Error::Unreachable {
                condition: format!(
                    "branch {branch} repeats another: this arm has too few swing joints to tell it apart"
                ),
            });
        }
        let mut base = near.copied().unwrap_or_else(JointVector::zeros);
        base[p] = psi;
        let mut search = Search {
            model,
            target,
            psi,
            branch,
            near,
            best_miss: f64::INFINITY,
            outside: None,
            tried: 0,
            reached_pose: false,
        };
        let near_seed = near.map(|_| base);
        if let Some(seed) = near_seed
            && let Some(q) = self.attempt(&mut search, seed)
        {
            return Ok(q);
        }
        for (k, seed) in self.seeds(model, target, branch, &base, thorough).into_iter().enumerate() {
            if let Some(q) = self.attempt(&mut search, seed) {
                return Ok(q);
            }
            // Reachability at this psi does not depend on the seed: when half the seeds reach
            // the pose on no branch at all, the rest will not either.
            if k + 1 == UNREACHABLE_AFTER && !search.reached_pose {
                break;
            }
        }
        // Near singular surfaces the structured seeds can all land on neighbouring branches:
        // a fixed quasi-random (Halton) set over the limits follows, when the pose is within
        // reach at this psi (on the xArm 7 a branch can hold a second solution inside the
        // limits when the first found lies outside).
        let halton_seeds = if thorough && search.reached_pose { HALTON_SEEDS } else { 0 };
        for k in 1..=halton_seeds {
            if let Some(q) = self.attempt(&mut search, self.halton_seed(model, &base, k)) {
                return Ok(q);
            }
        }
        Err(search.exhausted())
    }

    /// Newton from `seed` for the search's pose, psi and branch: the solution when it
    /// converges on the branch inside the limits, `None` otherwise (what it learned kept in
    /// `search` for the error when no seed succeeds).
    fn attempt(&self, search: &mut Search<'_>, seed: JointVector) -> Option<JointVector> {
        let (model, target, psi, branch) = (search.model, search.target, search.psi, search.branch);
        let p = model.redundancy_joint();
        search.tried += 1;
        let (mut q, mut miss) = self.newton(model, target, seed);
        search.best_miss = search.best_miss.min(miss);
        // Converged on another branch: flip the differing flags (the closed form's
        // symmetries, exact on an ideal S-R-S arm, a close seed on one with offsets).
        for _ in 0..4 {
            if miss > 1e-10 {
                return None;
            }
            search.reached_pose = true;
            self.wrap(model, &mut q, search.near);
            let found = self.branch_of(model, &q);
            if found == branch {
                break;
            }
            // The flip may turn a joint next to the redundancy joint's place by pi, or the
            // redundancy joint itself: psi is held where it was asked.
            let mut flipped = self.flip(q, found, branch);
            flipped[p] = psi;
            (q, miss) = self.newton(model, target, flipped);
            search.best_miss = search.best_miss.min(miss);
        }
        if miss > 1e-10 {
            return None;
        }
        if self.branch_of(model, &q) != branch {
            return None;
        }
        if let Some(e) = self.limit_violation(model, &q) {
            search.outside.get_or_insert(e);
            return None;
        }
        Some(q)
    }

    /// The `k`-th quasi-random (Halton) seed: `base` with every solved joint spread over its
    /// limits (cut to one turn).
    fn halton_seed(&self, model: &Model, base: &JointVector, k: usize) -> JointVector {
        let mut seed = *base;
        for (d, &i) in self.free.iter().enumerate() {
            let l = model.limits(i);
            let (lo, hi) = (l.lower.max(-std::f64::consts::PI), l.upper.min(std::f64::consts::PI));
            seed[i] = lo + (hi - lo) * halton(k, PRIMES[d]);
        }
        seed
    }
}

/// One request of [`NumericIk::solve`] and what its attempts have found so far, for the
/// error when none succeeds.
struct Search<'a> {
    model: &'a Model,
    target: &'a Pose,
    psi: f64,
    branch: Branch,
    near: Option<&'a JointVector>,
    /// Smallest pose error of any Newton run.
    best_miss: f64,
    /// The first solution on the branch found outside the limits.
    outside: Option<Error>,
    /// Seeds tried.
    tried: usize,
    /// Whether some seed reached the pose (on any branch).
    reached_pose: bool,
}

impl Search<'_> {
    /// The error when every seed failed: the limit a solution on the branch violates, else
    /// why the pose was not reached on the branch. The residual is named only when the pose
    /// was not reached: solutions that reach it on other branches are not "does not reach".
    fn exhausted(self) -> Error {
        let Search { psi, branch, best_miss, tried, reached_pose, .. } = self;
        self.outside.unwrap_or_else(|| Error::Unreachable {
            condition: if reached_pose {
                format!(
                    "numerical IK: at psi = {psi:.6} rad every solution found from {tried} seeds lies on another branch than {branch}"
                )
            } else {
                format!(
                    "numerical IK: branch {branch} at psi = {psi:.6} rad does not reach the pose from {tried} seeds \
                     (closest {best_miss:.3e})"
                )
            },
        })
    }
}
