//! The decoupled 6R solver behind [`crate::Model::ik`].

use nalgebra::{Matrix3, Vector3};

use super::Branch;
use super::subproblem::{self, Failure};
use crate::error::{Error, Result};
use robot::chain::{ChainJoint, DOF, JointType, JointVector, Pose};
use robot::math::{rotation_about, wrap_into};

/// Largest miss [m] between axes that must meet in one point.
const INTERSECTION_TOL: f64 = 1e-8;

/// A joint axis line in the base frame.
#[derive(Clone, Copy, Debug)]
struct Axis {
    w: Vector3<f64>,
    p: Vector3<f64>,
}

impl Axis {
    fn moved(&self, r: &Matrix3<f64>, t: &Vector3<f64>) -> Axis {
        Axis { w: r * self.w, p: r * self.p + t }
    }

    fn reversed(&self) -> Axis {
        Axis { w: -self.w, p: self.p }
    }

    fn distance_to(&self, x: &Vector3<f64>) -> f64 {
        let d = x - self.p;
        (d - self.w * self.w.dot(&d)).norm()
    }
}

/// Which end of the held-psi 6R chain has the three intersecting axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Layout {
    /// Pair of axes at the base, triple (spherical wrist) at the tip: cp7, iiwa.
    WristLast,
    /// Triple (spherical shoulder) at the base, pair at the tip: the Panda with J7 held.
    /// Solved as the reversed chain, which is `WristLast`.
    ShoulderFirst,
}

/// Precomputed structure of the closed form for one robot and one redundancy joint.
#[derive(Clone, Debug)]
pub(crate) struct IkSolver {
    layout: Layout,
    psi: usize,
    /// The six joints other than psi, in chain order.
    others: [usize; 6],
    /// Every joint axis at q = 0.
    axes0: [Axis; DOF],
    /// Tip pose at q = 0.
    tip0: Pose,
    /// Intersection of the pair (solve-chain axes 0 and 1) at psi = 0, and whether it moves
    /// with psi (both axes after the psi joint).
    pair0: (Vector3<f64>, bool),
    /// Intersection of the triple (solve-chain axes 3, 4, 5) at psi = 0, and whether it moves.
    triple0: (Vector3<f64>, bool),
    /// Largest miss [m] of the real axes from the intersections the closed form assumes.
    defect_m: f64,
    /// The idealised axes the closed form inverts exactly: pair axes through the pair point,
    /// triple axes through the triple point, the others as in the URDF (q = 0).
    ideal0: [Axis; DOF],
}

/// Closest point between two lines and the distance between them; `None` when parallel.
fn intersect(a: &Axis, b: &Axis) -> Option<(Vector3<f64>, f64)> {
    let n = a.w.cross(&b.w);
    let nn = n.norm_squared();
    if nn < 1e-12 {
        return None;
    }
    let d = b.p - a.p;
    let ta = d.cross(&b.w).dot(&n) / nn;
    let tb = d.cross(&a.w).dot(&n) / nn;
    let pa = a.p + a.w * ta;
    let pb = b.p + b.w * tb;
    Some(((pa + pb) * 0.5, (pa - pb).norm()))
}

/// A closed-form solution before refinement.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Raw {
    /// Joint positions in chain order, inside the limits.
    pub(crate) q: JointVector,
    /// Product of the three steps' conditionings, in [0, 1]: how far from a singularity (the
    /// amplification of input errors grows like its inverse).
    pub(crate) conditioning: f64,
}

struct SolveChain {
    axes: [Axis; 6],
    base_from_tip_zero: Pose,
    target: Pose,
    pair: Vector3<f64>,
    triple: Vector3<f64>,
}

impl IkSolver {
    /// Detects the closed-form structure for `psi` in `joints`.
    pub(crate) fn new(
        joints: &[ChainJoint],
        zero_frames: &[Pose],
        tip0: Pose,
        psi: usize,
    ) -> Result<Self, String> {
        if joints.len() != DOF {
            return Err(format!("needs {DOF} joints, found {}", joints.len()));
        }
        if let Some(j) = joints.iter().find(|j| j.joint_type != JointType::Revolute) {
            return Err(format!("joint {} is prismatic; the closed form covers revolute arms", j.name));
        }
        let axes0: [Axis; DOF] = std::array::from_fn(|i| Axis {
            w: zero_frames[i].rotation * joints[i].axis.into_inner(),
            p: zero_frames[i].translation.vector,
        });
        let mut others = [0; 6];
        for (slot, i) in others.iter_mut().zip((0..DOF).filter(|&i| i != psi)) {
            *slot = i;
        }
        let names =
            |idx: &[usize]| idx.iter().map(|&i| joints[i].name.as_str()).collect::<Vec<_>>().join(", ");
        let meet = |idx: &[usize], axes: &[Axis; DOF]| -> Result<(Vector3<f64>, f64), String> {
            let (p, miss) = intersect(&axes[idx[0]], &axes[idx[1]])
                .ok_or_else(|| format!("axes of {} are parallel", names(&idx[..2])))?;
            let worst = idx.iter().map(|&i| axes[i].distance_to(&p)).fold(miss, f64::max);
            if worst > INTERSECTION_TOL {
                return Err(format!("axes of {} do not meet in one point (miss {worst:.3e} m)", names(idx)));
            }
            Ok((p, worst))
        };
        let try_layout = |layout: Layout| -> Result<IkSolver, String> {
            let (pair_idx, triple_idx) = match layout {
                Layout::WristLast => ([others[0], others[1]], [others[3], others[4], others[5]]),
                Layout::ShoulderFirst => ([others[5], others[4]], [others[2], others[1], others[0]]),
            };
            let (pair, pair_miss) = meet(&pair_idx, &axes0)?;
            let (triple, triple_miss) = meet(&triple_idx, &axes0)?;
            let moves = |idx: &[usize]| idx.iter().all(|&i| i > psi);
            let mut solver = IkSolver {
                layout,
                psi,
                others,
                axes0,
                tip0,
                pair0: (pair, moves(&pair_idx)),
                triple0: (triple, moves(&triple_idx)),
                defect_m: pair_miss.max(triple_miss),
                ideal0: axes0,
            };
            for &i in &pair_idx {
                solver.ideal0[i].p = pair;
            }
            for &i in &triple_idx {
                solver.ideal0[i].p = triple;
            }
            // The intersections must survive any psi: check at a generic angle.
            for psi_test in [0.7, -1.9] {
                let (r, t) = solver.psi_motion(psi_test);
                let moved: [Axis; DOF] =
                    std::array::from_fn(|i| if i > psi { axes0[i].moved(&r, &t) } else { axes0[i] });
                for (idx, (point0, moves)) in
                    [(&pair_idx[..], solver.pair0), (&triple_idx[..], solver.triple0)]
                {
                    let point = if moves { r * point0 + t } else { point0 };
                    let worst = idx.iter().map(|&i| moved[i].distance_to(&point)).fold(0.0, f64::max);
                    solver.defect_m = solver.defect_m.max(worst);
                    if worst > INTERSECTION_TOL {
                        return Err(format!(
                            "axes of {} stop meeting in one point when {} moves (miss {worst:.3e} m)",
                            names(idx),
                            joints[psi].name
                        ));
                    }
                }
            }
            Ok(solver)
        };
        try_layout(Layout::WristLast).or_else(|wrist_last| {
            try_layout(Layout::ShoulderFirst).map_err(|shoulder_first| {
                format!(
                    "with {} held, neither the pair-then-spherical-wrist form ({wrist_last}) nor \
                     the spherical-shoulder-then-pair form ({shoulder_first}) applies",
                    joints[psi].name
                )
            })
        })
    }

    /// The joints of the three intersecting axes (the triple) and the other three non-psi
    /// joints (the pair and the middle joint), in chain order: the two groups of the
    /// plane-by-plane velocity distribution.
    pub(crate) fn velocity_groups(&self) -> ([usize; 3], [usize; 3]) {
        let o = self.others;
        match self.layout {
            Layout::WristLast => ([o[3], o[4], o[5]], [o[0], o[1], o[2]]),
            Layout::ShoulderFirst => ([o[0], o[1], o[2]], [o[3], o[4], o[5]]),
        }
    }

    /// Largest miss [m] of the URDF's axes from the intersections the closed form assumes
    /// (URDFs written with rounded angles such as 1.57079632679 miss them by about 1e-12 m).
    pub(crate) fn defect_m(&self) -> f64 {
        self.defect_m
    }

    /// Tip pose of the idealised chain (see `ideal0`) by the product of exponentials:
    /// the forward map the closed form inverts exactly.
    pub(crate) fn fk_ideal(&self, sc: &robot::math::SinCosTable) -> Pose {
        let mut r = Matrix3::identity();
        let mut t = Vector3::zeros();
        for (a, &(s, c)) in self.ideal0.iter().zip(sc.iter()) {
            let ri = robot::math::rotation_about_sc(&a.w, s, c);
            let ti = a.p - ri * a.p;
            t += r * ti;
            r *= ri;
        }
        Pose::from_parts(t.into(), nalgebra::Rotation3::from_matrix_unchecked(r)) * self.tip0
    }

    /// Rotation and translation of the rigid motion of the psi joint by `psi`.
    fn psi_motion(&self, psi: f64) -> (Matrix3<f64>, Vector3<f64>) {
        let a = &self.axes0[self.psi];
        let r = rotation_about(&a.w, psi);
        let t = a.p - r * a.p;
        (r, t)
    }

    fn solve_chain(&self, target: &Pose, psi: f64) -> SolveChain {
        let (r, t) = self.psi_motion(psi);
        let axis = |i: usize| {
            if i > self.psi { self.axes0[i].moved(&r, &t) } else { self.axes0[i] }
        };
        let point = |(p, moves): (Vector3<f64>, bool)| if moves { r * p + t } else { p };
        // Held psi as a constant motion to the right of every other joint (axes after psi are
        // carried by it): T = e0 ... e5 E M.
        let base_from_tip =
            Pose::from_parts(t.into(), nalgebra::Rotation3::from_matrix_unchecked(r)) * self.tip0;
        let o = self.others;
        match self.layout {
            Layout::WristLast => SolveChain {
                axes: o.map(axis),
                base_from_tip_zero: base_from_tip,
                target: *target,
                pair: point(self.pair0),
                triple: point(self.triple0),
            },
            Layout::ShoulderFirst => SolveChain {
                axes: [o[5], o[4], o[3], o[2], o[1], o[0]].map(|i| axis(i).reversed()),
                base_from_tip_zero: Pose::identity(),
                target: base_from_tip * target.inverse(),
                pair: point(self.pair0),
                triple: point(self.triple0),
            },
        }
    }

    /// Solves for `psi` and every branch accepted by `want`, calling `emit` once per wanted
    /// branch (in no particular order).
    pub(crate) fn solve(
        &self,
        joints: &[ChainJoint],
        target: &Pose,
        psi: f64,
        want: impl Fn(Branch) -> bool,
        mut emit: impl FnMut(Branch, Result<Raw>),
    ) {
        if !joints[self.psi].limits.contains(psi) {
            let err = || self.psi_limit_error(joints, psi);
            Branch::ALL.into_iter().filter(|&b| want(b)).for_each(|b| emit(b, Err(err())));
            return;
        }
        let c = self.solve_chain(target, psi);
        let name = |solve_index: usize| joints[self.robot_joint(solve_index)].name.as_str();
        let branch = |pair: bool, elbow: bool, triple: bool| match self.layout {
            Layout::WristLast => Branch { shoulder: pair, elbow, wrist: triple },
            Layout::ShoulderFirst => Branch { shoulder: triple, elbow, wrist: pair },
        };
        let signs = [true, false];
        let [a0, a1, a2, ..] = c.axes;

        // Step 1, the in-plane triangle: the distance between the pair point and the triple
        // point fixes the middle joint.
        let triple_in_tip = c.base_from_tip_zero.inverse_transform_point(&c.triple.into()).coords;
        let triple_target = c.target.transform_point(&triple_in_tip.into()).coords;
        let delta = (triple_target - c.pair).norm();
        let u2 = c.triple - a2.p;
        let v2 = c.pair - a2.p;
        let r_target_tip = c.target.rotation.matrix() * c.base_from_tip_zero.rotation.matrix().transpose();
        for elbow in signs {
            let wanted = |pair: bool| signs.iter().any(|&t| want(branch(pair, elbow, t)));
            if !signs.iter().any(|&p| wanted(p)) {
                continue;
            }
            let e = match subproblem::at_distance(&a2.w, &u2, &v2, delta, elbow) {
                Ok(e) => e,
                Err(f) => {
                    for (pair, triple) in [(true, true), (true, false), (false, true), (false, false)] {
                        let b = branch(pair, elbow, triple);
                        if want(b) {
                            emit(b, Err(self.elbow_error(f, &a2, &u2, &v2, delta, psi, name(2), joints)));
                        }
                    }
                    continue;
                }
            };
            let r2 = e.angle.matrix(&a2.w);
            let y = r2 * u2 + a2.p;
            // Step 2, spatial vector projection of the pair.
            for pair in signs {
                if !wanted(pair) {
                    continue;
                }
                let sh = match subproblem::two_axes(
                    &a0.w,
                    &a1.w,
                    &(y - c.pair),
                    &(triple_target - c.pair),
                    pair,
                ) {
                    Ok(sh) => sh,
                    Err(f) => {
                        for triple in signs {
                            let b = branch(pair, elbow, triple);
                            if want(b) {
                                emit(b, Err(pair_error(f, name(0), name(1))));
                            }
                        }
                        continue;
                    }
                };
                let r012 = sh.first.matrix(&a0.w) * sh.second.matrix(&a1.w) * r2;
                let rw = r012.transpose() * r_target_tip;
                // Step 3, the triple: subproblem 2 on the last axis, subproblem 1 for the last joint.
                for triple in signs {
                    let b = branch(pair, elbow, triple);
                    if !want(b) {
                        continue;
                    }
                    emit(b, self.solve_triple(joints, psi, &c.axes, &rw, &e, &sh, triple));
                }
            }
        }
    }

    /// Step 3 of [`IkSolver::solve`], the triple: subproblem 2 on the last axis, subproblem 1
    /// for the last joint, after the elbow (`elbow`) and the pair (`pair`) are solved; `rw` is
    /// the rotation the triple must produce. Its own function so that `solve` reads as the
    /// three steps' loops.
    #[allow(clippy::too_many_arguments)] // private: the solve's intermediate results
    fn solve_triple(
        &self,
        joints: &[ChainJoint],
        psi: f64,
        axes: &[Axis; 6],
        rw: &Matrix3<f64>,
        elbow: &subproblem::AtDistance,
        pair: &subproblem::TwoAxes,
        triple: bool,
    ) -> Result<Raw> {
        let [_, _, _, a3, a4, a5] = axes;
        subproblem::two_axes(&a3.w, &a4.w, &a5.w, &(rw * a5.w), triple)
            .and_then(|wr| {
                let r34 = wr.first.matrix(&a3.w) * wr.second.matrix(&a4.w);
                let v = perpendicular_to(&a5.w);
                let (last, c5) =
                    subproblem::rotate_onto_conditioned(&a5.w, &v, &(r34.transpose() * (rw * v)))?;
                Ok(([pair.first, pair.second, elbow.angle, wr.first, wr.second, last], wr.separation.min(c5)))
            })
            .map_err(|_| Error::Singular {
                condition: format!(
                    "axes of joints {} and {} are aligned (wrist singularity)",
                    joints[self.robot_joint(3)].name,
                    joints[self.robot_joint(5)].name
                ),
            })
            .and_then(|(angles, wrist_sep)| {
                let q = self.assemble(joints, psi, &angles.map(|a| a.angle()))?;
                Ok(Raw { q, conditioning: elbow.separation * pair.separation * wrist_sep })
            })
    }

    /// The error of a psi outside the redundancy joint's limits, given for every wanted
    /// branch (no branch is solved there).
    fn psi_limit_error(&self, joints: &[ChainJoint], psi: f64) -> Error {
        let psi_joint = &joints[self.psi];
        Error::JointLimit {
            joint: psi_joint.name.clone(),
            value_rad: psi,
            min_rad: psi_joint.limits.lower,
            max_rad: psi_joint.limits.upper,
        }
    }

    /// Chain index of the joint at `solve_index` of the solve chain.
    fn robot_joint(&self, solve_index: usize) -> usize {
        match self.layout {
            Layout::WristLast => self.others[solve_index],
            Layout::ShoulderFirst => self.others[5 - solve_index],
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn elbow_error(
        &self,
        failure: Failure,
        a2: &Axis,
        u: &Vector3<f64>,
        v: &Vector3<f64>,
        delta: f64,
        psi: f64,
        elbow: &str,
        joints: &[ChainJoint],
    ) -> Error {
        match failure {
            Failure::Degenerate => Error::Singular {
                condition: format!("joint {elbow} cannot change the shoulder-to-wrist distance at this psi"),
            },
            Failure::NoSolution { .. } => {
                let axial = a2.w.dot(&(u - v));
                let nu = (u - a2.w * a2.w.dot(u)).norm();
                let nv = (v - a2.w * a2.w.dot(v)).norm();
                let min = (axial * axial + (nu - nv).powi(2)).sqrt();
                let max = (axial * axial + (nu + nv).powi(2)).sqrt();
                Error::Unreachable {
                    condition: format!(
                        "the wrist point is {delta:.6} m from the shoulder point; with {} = {psi:.6} rad, \
                         joint {elbow} reaches only [{min:.6}, {max:.6}] m",
                        joints[self.psi].name
                    ),
                }
            }
        }
    }

    /// Puts the six solved angles and psi into chain order, wrapped into the joint limits.
    fn assemble(&self, joints: &[ChainJoint], psi: f64, thetas: &[f64; 6]) -> Result<JointVector> {
        let mut q = JointVector::zeros();
        q[self.psi] = psi;
        for (k, &theta) in thetas.iter().enumerate() {
            let i = self.robot_joint(k);
            let l = &joints[i].limits;
            q[i] = wrap_into(theta, l.lower, l.upper).ok_or_else(|| Error::JointLimit {
                joint: joints[i].name.clone(),
                value_rad: robot::math::wrap_pi(theta),
                min_rad: l.lower,
                max_rad: l.upper,
            })?;
        }
        Ok(q)
    }
}

/// A unit vector perpendicular to the unit vector `w`.
fn perpendicular_to(w: &Vector3<f64>) -> Vector3<f64> {
    let trial = if w.x.abs() < 0.6 { Vector3::x() } else { Vector3::y() };
    w.cross(&trial).normalize()
}

fn pair_error(failure: Failure, first: &str, second: &str) -> Error {
    match failure {
        Failure::Degenerate => Error::Singular {
            condition: format!("the wrist point lies on the axis of joint {first} (shoulder singularity)"),
        },
        Failure::NoSolution { excess } => Error::Unreachable {
            condition: format!(
                "joints {first} and {second} cannot point the arm at the target (miss {excess:.3e} m^2)"
            ),
        },
    }
}
