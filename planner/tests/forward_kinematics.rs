//! FK composed plane by plane against an independent URDF implementation (openrr's `k`
//! crate, its own URDF parser and quaternion transforms), and the Jacobian against central
//! finite differences of FK.

mod common;

use nalgebra::{Matrix3, Vector3};
use planner::{DOF, JointVector, Kinematics};
use robot::math::rotation_angle_between;

const SAMPLES: usize = 1000;

#[test]
fn fk_agrees_with_the_k_crate_to_1e_12() {
    for (seed, file) in common::ROBOTS.iter().enumerate() {
        let model = common::load(file);
        let chain = k::Chain::<f64>::from_urdf_file(common::robot_path(file)).unwrap();
        let tip = model.chain().tip_link.clone();
        let serial = k::SerialChain::from_end(chain.find_link(&tip).unwrap());
        assert_eq!(serial.dof(), DOF, "{file}");
        let mut rng = common::rng(100 + seed as u64);
        let (mut worst_m, mut worst_rad) = (0.0f64, 0.0f64);
        for _ in 0..SAMPLES {
            let q = common::random_q(&model, &mut rng);
            serial.set_joint_positions(q.as_slice()).unwrap();
            let reference = serial.end_transform();
            let ours = model.fk(&q);
            let t = reference.translation.vector;
            let r = reference.rotation.to_rotation_matrix();
            let p_ref = Vector3::new(t.x, t.y, t.z);
            let m = r.matrix();
            let r_ref = Matrix3::from_fn(|i, j| m[(i, j)]);
            worst_m = worst_m.max((ours.translation.vector - p_ref).norm());
            worst_rad = worst_rad.max(rotation_angle_between(ours.rotation.matrix(), &r_ref));
        }
        assert!(worst_m <= 1e-12, "{file}: position differs by {worst_m:e} m");
        assert!(worst_rad <= 1e-12, "{file}: orientation differs by {worst_rad:e} rad");
    }
}

#[test]
fn kinematics_buffer_and_fk_agree() {
    for file in common::ROBOTS {
        let model = common::load(file);
        let mut ws = Kinematics::new(&model);
        let mut rng = common::rng(7);
        for _ in 0..50 {
            let q = common::random_q(&model, &mut rng);
            let tip = model.kinematics(&q, &mut ws).tip;
            let fk = model.fk(&q);
            assert!((tip.translation.vector - fk.translation.vector).norm() < 1e-15);
            // The last plane's polyline ends at the tip.
            let last = ws.plane_points.last().unwrap().last().unwrap();
            assert!((last - fk.translation.vector).norm() < 1e-15, "{file}");
        }
    }
}

/// Orientation difference as a rotation vector, `log(R_b R_a^T)` for nearby rotations.
fn small_rotation(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Vector3<f64> {
    let d = b * a.transpose();
    0.5 * Vector3::new(d[(2, 1)] - d[(1, 2)], d[(0, 2)] - d[(2, 0)], d[(1, 0)] - d[(0, 1)])
}

#[test]
fn jacobian_matches_central_differences() {
    let h = 1e-6;
    for (seed, file) in common::ROBOTS.iter().enumerate() {
        let model = common::load(file);
        let mut rng = common::rng(200 + seed as u64);
        let mut worst = 0.0f64;
        for _ in 0..SAMPLES {
            let q = common::random_q(&model, &mut rng);
            let j = model.jacobian(&q);
            for i in 0..DOF {
                let mut dq = JointVector::zeros();
                dq[i] = h;
                let plus = model.fk(&(q + dq));
                let minus = model.fk(&(q - dq));
                let lin = (plus.translation.vector - minus.translation.vector) / (2.0 * h);
                let ang = small_rotation(minus.rotation.matrix(), plus.rotation.matrix()) / (2.0 * h);
                let col = j.column(i);
                let err = (col.fixed_rows::<3>(0) - lin).norm().max((col.fixed_rows::<3>(3) - ang).norm());
                worst = worst.max(err);
            }
        }
        assert!(worst < 1e-7, "{file}: Jacobian differs from finite differences by {worst:e}");
    }
}
