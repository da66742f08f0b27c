//! Forward kinematics composed plane by plane (paper eq. 7) and the geometric Jacobian from
//! the in-plane and inter-plane velocity relations (paper eqs. 11, 14-16).

use nalgebra::{Matrix3, Matrix6xX, Rotation3, SMatrix, Vector3};

use crate::decompose::PlaneRoll;
use crate::model::Model;
use robot::chain::{DOF, JointType, JointVector, Pose};
use robot::math::{SinCosTable, post_rotate_z, rotation_about_sc, sin_cos_table};

/// Geometric Jacobian, rows `[linear; angular]`, of the tip origin in the base frame.
pub type Jacobian = SMatrix<f64, 6, DOF>;

/// The six joints other than `p`, in chain order: the ones IK solves for with `p` held.
pub(crate) fn others(p: usize) -> impl Iterator<Item = usize> {
    (0..DOF).filter(move |&i| i != p)
}

/// The 6x6 part of `j` without joint `p`'s column (columns in [`others`] order).
pub(crate) fn without_column(j: &Jacobian, p: usize) -> nalgebra::Matrix6<f64> {
    let mut a = nalgebra::Matrix6::zeros();
    for (col, i) in others(p).enumerate() {
        a.set_column(col, &j.column(i));
    }
    a
}

/// Everything one configuration puts in the base frame, filled by [`Model::kinematics`].
///
/// Reuse one across calls so that hot loops do not allocate.
#[derive(Clone, Debug)]
pub struct Kinematics {
    /// Tip (tool) pose.
    pub tip: Pose,
    /// Frame of every plane after its roll: origin O_i, z along the roll axis, y the normal.
    pub plane_frames: Vec<Pose>,
    /// Centre of every joint: the plane origin for a roll joint, the URDF joint origin for a
    /// swing or prismatic joint [m].
    pub joint_points: [Vector3<f64>; DOF],
    /// Axis of every joint (unit).
    pub joint_axes: [Vector3<f64>; DOF],
    /// Per plane, the link polyline from its origin through its joint centres to its terminal
    /// [m]; consecutive points are the link segments the obstacle checks use.
    pub plane_points: Vec<Vec<Vector3<f64>>>,
    /// Every chain body's pose in the base frame, filled only when the model has covered links
    /// or a self-check ([`Model::covers`], [`Model::self_check`]: their shapes are placed from
    /// them).
    pub body_poses: [Pose; DOF],
}

impl Kinematics {
    /// An empty buffer sized for `model`.
    pub fn new(model: &Model) -> Self {
        Self {
            tip: Pose::identity(),
            plane_frames: vec![Pose::identity(); model.planes().len()],
            joint_points: [Vector3::zeros(); DOF],
            joint_axes: [Vector3::zeros(); DOF],
            plane_points: model.planes().iter().map(|p| Vec::with_capacity(p.elements.len() + 2)).collect(),
            body_poses: [Pose::identity(); DOF],
        }
    }

    /// Geometric Jacobian of the tip for these frames; see [`Model::jacobian`].
    pub fn jacobian(&self, model: &Model) -> Jacobian {
        jacobian_from(model, &self.tip, &self.joint_points, &self.joint_axes)
    }
}

/// Receives the frames of one FK pass; the no-op version compiles away for [`Model::fk`].
trait Record {
    fn plane(&mut self, _k: usize, _r: &Matrix3<f64>, _t: &Vector3<f64>) {}
    fn joint(&mut self, _k: usize, _i: usize, _point: Vector3<f64>, _axis: Vector3<f64>) {}
    fn terminal(&mut self, _k: usize, _point: Vector3<f64>) {}
}

struct NoRecord;
impl Record for NoRecord {}

/// Which chain body carries each segment of every plane's polyline, recorded on the walk with
/// the same merging of coincident points as [`Kinematics`]: a point's body is that of the
/// segment that starts at it (the child of the joint centred there, else the body the walk is
/// in: the previous joint's child, none before the first).
struct SegmentBodyRecord {
    points: Vec<Vec<(Vector3<f64>, Option<usize>)>>,
    current: Option<usize>,
}

impl SegmentBodyRecord {
    fn push(&mut self, k: usize, point: Vector3<f64>, body: Option<usize>) {
        let pts = &mut self.points[k];
        match pts.last_mut() {
            Some(last) if (last.0 - point).norm() <= 1e-12 => last.1 = body.or(last.1),
            _ => pts.push((point, body)),
        }
    }
}

impl Record for SegmentBodyRecord {
    fn plane(&mut self, k: usize, _r: &Matrix3<f64>, t: &Vector3<f64>) {
        self.points[k].clear();
        self.points[k].push((*t, self.current));
    }
    fn joint(&mut self, k: usize, i: usize, point: Vector3<f64>, _axis: Vector3<f64>) {
        self.current = Some(i);
        self.push(k, point, Some(i));
    }
    fn terminal(&mut self, k: usize, point: Vector3<f64>) {
        self.push(k, point, None);
    }
}

/// Joint centres and axes only: what the Jacobian needs, without allocation.
struct JointFrames {
    points: [Vector3<f64>; DOF],
    axes: [Vector3<f64>; DOF],
}

impl Record for JointFrames {
    fn joint(&mut self, _k: usize, i: usize, point: Vector3<f64>, axis: Vector3<f64>) {
        self.points[i] = point;
        self.axes[i] = axis;
    }
}

fn jacobian_from(
    model: &Model,
    tip: &Pose,
    points: &[Vector3<f64>; DOF],
    axes: &[Vector3<f64>; DOF],
) -> Jacobian {
    let p = tip.translation.vector;
    let mut j = Jacobian::zeros();
    for i in 0..DOF {
        let w = axes[i];
        let (lin, ang) = match model.joints()[i].joint_type {
            JointType::Revolute => (w.cross(&(p - points[i])), w),
            JointType::Prismatic => (w, Vector3::zeros()),
        };
        j.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
        j.fixed_view_mut::<3, 1>(3, i).copy_from(&ang);
    }
    j
}

impl Record for Kinematics {
    fn plane(&mut self, k: usize, r: &Matrix3<f64>, t: &Vector3<f64>) {
        self.plane_frames[k] = Pose::from_parts((*t).into(), Rotation3::from_matrix_unchecked(*r));
        self.plane_points[k].clear();
        self.plane_points[k].push(*t);
    }
    fn joint(&mut self, k: usize, i: usize, point: Vector3<f64>, axis: Vector3<f64>) {
        self.joint_points[i] = point;
        self.joint_axes[i] = axis;
        let pts = &mut self.plane_points[k];
        if pts.last().is_none_or(|last| (last - point).norm() > 1e-12) {
            pts.push(point);
        }
    }
    fn terminal(&mut self, k: usize, point: Vector3<f64>) {
        let pts = &mut self.plane_points[k];
        if pts.last().is_none_or(|last| (last - point).norm() > 1e-12) {
            pts.push(point);
        }
    }
}

impl Model {
    /// Tip pose for `q` [rad], in the base frame.
    pub fn fk(&self, q: &JointVector) -> Pose {
        self.walk(q, &sin_cos_table(q), &mut NoRecord)
    }

    /// [`Model::fk`] with the sines and cosines of `q` already computed.
    pub(crate) fn fk_sc(&self, q: &JointVector, sc: &SinCosTable) -> Pose {
        self.walk(q, sc, &mut NoRecord)
    }

    /// Fills `ws` with every plane frame, joint centre and axis (and the bodies' poses, for a
    /// model with covered links) for `q` and returns it.
    pub fn kinematics<'w>(&self, q: &JointVector, ws: &'w mut Kinematics) -> &'w Kinematics {
        ws.tip = self.walk(q, &sin_cos_table(q), ws);
        if self.needs_body_poses() {
            for (k, p) in self.chain.body_poses_iter(q).enumerate() {
                ws.body_poses[k] = p;
            }
        }
        ws
    }

    /// Per plane, per segment of its polyline, the chain body that carries it (see
    /// [`crate::links::SegmentBodies`]); the same structure at every configuration.
    pub(crate) fn compute_segment_bodies(&self) -> crate::links::SegmentBodies {
        let q = JointVector::zeros();
        let mut rec = SegmentBodyRecord { points: vec![Vec::new(); self.planes().len()], current: None };
        self.walk(&q, &sin_cos_table(&q), &mut rec);
        rec.points
            .into_iter()
            .map(|pts| pts.iter().take(pts.len().saturating_sub(1)).map(|(_, b)| *b).collect())
            .collect()
    }

    /// Geometric Jacobian for `q`: rows `[linear; angular]`, linear part of the tip origin,
    /// both in the base frame.
    ///
    /// Column of a swing joint j in plane i: its in-plane terminal velocity `w_j x (P_i - c_j)`
    /// (paper eq. 11) plus what plane i's terminal motion carries to the tip,
    /// `w_j x (p_tip - P_i)` (eqs. 14-16); the sum is `w_j x (p_tip - c_j)`. A roll joint
    /// moves its whole plane about z_i through O_i.
    pub fn jacobian(&self, q: &JointVector) -> Jacobian {
        self.fk_jacobian(q).1
    }

    /// Tip pose, joint centres and joint axes for `q` (no allocation).
    pub(crate) fn joint_frames(&self, q: &JointVector) -> (Pose, [Vector3<f64>; DOF], [Vector3<f64>; DOF]) {
        let mut frames = JointFrames { points: [Vector3::zeros(); DOF], axes: [Vector3::zeros(); DOF] };
        let tip = self.walk(q, &sin_cos_table(q), &mut frames);
        (tip, frames.points, frames.axes)
    }

    /// Tip pose and Jacobian for `q` in one pass (no allocation).
    pub fn fk_jacobian(&self, q: &JointVector) -> (Pose, Jacobian) {
        let mut frames = JointFrames { points: [Vector3::zeros(); DOF], axes: [Vector3::zeros(); DOF] };
        let tip = self.walk(q, &sin_cos_table(q), &mut frames);
        let j = jacobian_from(self, &tip, &frames.points, &frames.axes);
        (tip, j)
    }

    /// Dynamic-size copy of [`Model::jacobian`] for generic linear algebra.
    pub fn jacobian_dyn(&self, q: &JointVector) -> Matrix6xX<f64> {
        let j = self.jacobian(q);
        Matrix6xX::from_iterator(DOF, j.iter().copied())
    }

    /// One pass base -> tip: per plane `Rz(theta_roll) * Planar_i(q) * C_i` (paper eq. 7;
    /// eq. 10's bias is the y component of the joint centres; a fixed twist is part of C).
    fn walk(&self, q: &JointVector, sc: &SinCosTable, rec: &mut impl Record) -> Pose {
        let first = &self.decomposition.planes[0].base_from_plane_zero;
        let mut r = *first.rotation.matrix();
        let mut t = first.translation.vector;
        for (k, plane) in self.decomposition.planes.iter().enumerate() {
            if let PlaneRoll::Joint(j) = plane.roll {
                post_rotate_z(&mut r, sc[j].0, sc[j].1);
                rec.plane(k, &r, &t);
                rec.joint(k, j, t, r.column(2).into_owned());
            } else {
                rec.plane(k, &r, &t);
            }
            // In-plane chain in plane coordinates.
            let mut lr = Matrix3::identity();
            let mut lt = Vector3::zeros();
            let mut prev = Vector3::zeros();
            for e in &plane.elements {
                lt += lr * (e.centre - prev);
                prev = e.centre;
                rec.joint(k, e.joint, t + r * lt, r * (lr * e.axis));
                match e.joint_type {
                    JointType::Revolute => lr *= rotation_about_sc(&e.axis, sc[e.joint].0, sc[e.joint].1),
                    JointType::Prismatic => lt += lr * e.axis * q[e.joint],
                }
            }
            lt += lr * (plane.terminal - prev);
            t += r * lt;
            r = r * lr * plane.terminal_rotation;
            rec.terminal(k, t);
        }
        Pose::from_parts(t.into(), Rotation3::from_matrix_unchecked(r))
    }
}
