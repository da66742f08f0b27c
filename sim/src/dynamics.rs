//! The arm's rigid-body model as the drives' firmware knows it: the same masses and inertias
//! the simulation uses, in closed form, independent of rapier.
//!
//! Two things need it: gravity compensation (every joint-torque controller of a real arm adds
//! the model's gravity torques, as the Panda's and the iiwa's firmware do), and the default
//! gain rules, which size damping and bandwidth from each joint's effective inertia. It is
//! also what the tests hold rapier against (energy, holding still).

use nalgebra::{SMatrix, Vector3};
use planner::{DOF, JointVector, Model};
use robot::chain::{Chain, Inertial, JointType};

use crate::build::{body_inertial_or_shell, shell_missing_warning};

/// Joint-space inertia matrix [kg m^2] (7 x 7).
pub type MassMatrix = SMatrix<f64, DOF, DOF>;

/// Gravity along -z of the robot base [m/s^2] (the same vector the simulation uses).
pub const GRAVITY_M_S2: f64 = 9.81;

struct Frames {
    com: [Vector3<f64>; DOF],
    axis: [Vector3<f64>; DOF],
    origin: [Vector3<f64>; DOF],
}

/// Masses and inertias of the moving bodies, on the planner's chain.
#[derive(Clone, Debug)]
pub struct RigidBodyModel {
    chain: Chain,
    inertials: Vec<Inertial>,
    warnings: Vec<String>,
}

impl RigidBodyModel {
    /// The bodies of `model` with their URDF inertials, or the aluminium shells the simulator
    /// derives where a body has none (with the same warning as the simulator).
    pub fn new(model: &Model) -> Self {
        let chain = model.chain().clone();
        let segments = chain.link_segments();
        let mut missing = Vec::new();
        let inertials = chain
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| {
                let segment = segments.iter().find(|s| s.body == i);
                body_inertial_or_shell(&j.child, segment, model.link_radius_m(), &mut missing)
            })
            .collect();
        let warnings = shell_missing_warning(&chain.robot, &missing).into_iter().collect();
        Self { chain, inertials, warnings }
    }

    /// Mass properties of every moving body in its joint frame, base -> tip.
    pub fn inertials(&self) -> &[Inertial] {
        &self.inertials
    }

    /// Warnings about derived inertials.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Every body's centre of mass, and every joint's axis and origin, in the base frame at `q`.
    fn frames(&self, q: &JointVector) -> Frames {
        let mut f = Frames {
            com: [Vector3::zeros(); DOF],
            axis: [Vector3::zeros(); DOF],
            origin: [Vector3::zeros(); DOF],
        };
        for (i, pose) in self.chain.body_poses_iter(q).enumerate() {
            f.com[i] = pose.rotation * self.inertials[i].com_body + pose.translation.vector;
            f.axis[i] = pose.rotation * self.chain.joints[i].axis.into_inner();
            f.origin[i] = pose.translation.vector;
        }
        f
    }

    /// The joint torques that hold the arm still against gravity at `q` [N m]: the
    /// generalised gravity force with the sign flipped, `g(q)` of `M qdd + C qd + g = tau`.
    /// Zero when `gravity` is false.
    pub fn gravity_torques(&self, q: &JointVector, gravity: bool) -> JointVector {
        if !gravity {
            return JointVector::zeros();
        }
        let Frames { com, axis, origin } = self.frames(q);
        let g = Vector3::new(0.0, 0.0, -GRAVITY_M_S2);
        JointVector::from_fn(|j, _| {
            if self.chain.joints[j].joint_type != JointType::Revolute {
                return 0.0;
            }
            (j..DOF)
                .map(|i| -(axis[j].cross(&(com[i] - origin[j]))).dot(&(g * self.inertials[i].mass_kg)))
                .sum()
        })
    }

    /// Joint-space inertia matrix at `q` (rigid bodies only, no armature) [kg m^2]:
    /// `sum_i m_i Jv_i^T Jv_i + Jw_i^T I_i Jw_i` with the Jacobians of every body's centre of
    /// mass.
    pub fn mass_matrix(&self, q: &JointVector) -> MassMatrix {
        let Frames { com, axis, origin } = self.frames(q);
        let poses = self.chain.body_poses(q);
        let mut m = MassMatrix::zeros();
        for i in 0..DOF {
            let r = poses[i].rotation.matrix();
            let inertia = r * self.inertials[i].inertia_body * r.transpose();
            let jv: Vec<Vector3<f64>> = (0..=i).map(|j| axis[j].cross(&(com[i] - origin[j]))).collect();
            for a in 0..=i {
                for b in 0..=i {
                    m[(a, b)] +=
                        self.inertials[i].mass_kg * jv[a].dot(&jv[b]) + axis[a].dot(&(inertia * axis[b]));
                }
            }
        }
        m
    }

    /// Effective inertia of every joint at `q` with the other joints held [kg m^2]: the mass
    /// matrix's diagonal plus the drive armature. What a decoupled joint controller sees.
    pub fn held_inertia(&self, q: &JointVector, armature_kg_m2: f64) -> [f64; DOF] {
        let m = self.mass_matrix(q);
        std::array::from_fn(|j| m[(j, j)] + armature_kg_m2)
    }

    /// Apparent inertia of every joint at `q` with the other joints free [kg m^2]:
    /// `1 / (M + armature)^-1_jj`, never larger than [`Self::held_inertia`]; what bounds the
    /// stability of an explicit joint controller.
    pub fn free_inertia(&self, q: &JointVector, armature_kg_m2: f64) -> [f64; DOF] {
        let m = self.mass_matrix(q) + MassMatrix::identity() * armature_kg_m2;
        match m.try_inverse() {
            Some(inv) => std::array::from_fn(|j| 1.0 / inv[(j, j)]),
            None => [0.0; DOF],
        }
    }

    /// Kinetic energy `qd^T (M + armature) qd / 2` at `q`, `qdot` [J].
    pub fn kinetic_energy(&self, q: &JointVector, qdot: &JointVector, armature_kg_m2: f64) -> f64 {
        let m = self.mass_matrix(q) + MassMatrix::identity() * armature_kg_m2;
        0.5 * qdot.dot(&(m * qdot))
    }

    /// Potential energy of gravity `sum m_i g z_i` at `q` [J].
    pub fn potential_energy(&self, q: &JointVector) -> f64 {
        let com = self.frames(q).com;
        (0..DOF).map(|i| self.inertials[i].mass_kg * GRAVITY_M_S2 * com[i].z).sum()
    }
}
