//! The numerical IK (arms without the closed form): round trips on the xArm 7, and the same
//! answers as the closed form on the iiwa, where both exist.

mod common;

use common::{load, random_q, rng};
use planner::{Branch, IkKind};

/// Smallest singular value of the Jacobian's six columns other than the redundancy joint's:
/// how much q a pose error leaves open with psi held.
fn sigma_min_of_the_six(model: &planner::Model, q: &planner::JointVector) -> f64 {
    let j = model.jacobian(q);
    let p = model.redundancy_joint();
    let a = nalgebra::Matrix6::from_fn(|r, c| j[(r, if c < p { c } else { c + 1 })]);
    a.singular_values().min()
}

#[test]
fn xarm7_has_no_closed_form_and_says_why() {
    let model = load("xarm7.urdf");
    assert_eq!(model.ik_kind(), IkKind::Numerical);
    let why = model.closed_form_unavailable().expect("no closed form");
    assert!(why.contains("do not meet") && why.contains("joint7"), "{why}");
    assert_eq!(model.clearance_check(), planner::ClearanceCheck::Capsules3d);
}

/// 10,000 random configurations: the IK at their psi on their branch reproduces the pose to
/// 1e-9 (position [m] and orientation [rad]) from a cold start, and q itself when tracking
/// from a seed 0.01 rad away. (A cold start may return the branch's other solution: J7's
/// offset lets the wrist centre move on a circle, so a sign region can hold two.)
#[test]
fn xarm7_round_trips_ten_thousand_poses() {
    let model = load("xarm7.urdf");
    let p = model.redundancy_joint();
    let wrap = robot::math::wrap_pi;
    let mut r = rng(13);
    let (mut failed, mut worst_pose, mut other, mut tracking_worst, mut folds) = (0, 0.0f64, 0, 0.0f64, 0);
    let n = 10_000;
    for k in 0..n {
        let q = random_q(&model, &mut r);
        let pose = model.fk(&q);
        let branch = model.branch_of(&q);
        match model.ik(&pose, q[p], branch) {
            Ok(s) => {
                let (dp, dr) = robot::math::pose_distance(&model.fk(&s), &pose);
                worst_pose = worst_pose.max(dp.max(dr));
                other += usize::from((s - q).map(wrap).amax() > 1e-6);
            }
            Err(_) => failed += 1,
        }
        let near = q.map(|v| v + 0.01 * ((k % 7) as f64 - 3.0) / 3.0);
        if let Ok(s) = model.ik_near(&pose, q[p], branch, &near) {
            // What a pose error of ~1e-13 leaves of q scales with 1/sigma_min of the six.
            let sigma = sigma_min_of_the_six(&model, &q);
            let dq = (s - q).map(wrap).amax();
            // Within a fold (sigma_min < 1e-3, where the branch's two solutions merge) a seed
            // 0.01 rad away may sit nearer the other one; everywhere else tracking holds on.
            if sigma < 1e-3 {
                folds += usize::from(dq > 1e-6);
            } else {
                tracking_worst = tracking_worst.max(dq * sigma.min(1.0));
            }
        }
    }
    eprintln!(
        "xarm7: {failed} failed, {other} the branch's other solution, pose {worst_pose:e}, tracking q {tracking_worst:e}, {folds} in folds"
    );
    assert!(worst_pose < 1e-9, "pose error {worst_pose:e}");
    assert!(failed * 1000 <= n, "{failed} of {n} failed");
    assert!(tracking_worst < 1e-9, "tracking left the solution it followed: {tracking_worst:e}");
    assert!(folds * 1000 <= n, "{folds} fold cases");
}

/// Where the closed form exists, the numerical solver finds the same solutions: every
/// closed-form branch's q at the same psi, asked for by its sign pattern.
#[test]
fn numerical_equals_closed_form_on_the_iiwa() {
    let closed = load("kuka_iiwa.urdf");
    let numeric = load("kuka_iiwa.urdf").with_numerical_ik();
    let p = closed.redundancy_joint();
    let mut r = rng(5);
    let (mut compared, mut worst) = (0, 0.0f64);
    for _ in 0..300 {
        let q = random_q(&closed, &mut r);
        let pose = closed.fk(&q);
        let solutions = closed.ik_all(&pose, q[p]).unwrap();
        let patterns: std::collections::BTreeSet<Branch> =
            solutions.iter().map(|s| numeric.branch_of(&s.q)).collect();
        assert_eq!(patterns.len(), solutions.len(), "closed-form branches share a sign pattern");
        for s in solutions {
            let n = numeric.ik(&pose, q[p], numeric.branch_of(&s.q)).unwrap();
            // Both reach the pose to ~1e-13; what that leaves of q scales with 1/sigma_min.
            let sigma = sigma_min_of_the_six(&closed, &s.q);
            worst = worst.max((n - s.q).amax() * sigma.min(1.0));
            compared += 1;
        }
    }
    eprintln!("iiwa: {compared} solutions compared, worst {worst:e} rad");
    assert!(compared > 600);
    assert!(worst < 1e-8, "{worst:e}");
}

#[test]
fn velocity_distribution_of_the_xarm7_is_exact() {
    let model = load("xarm7.urdf");
    let mut r = rng(3);
    for _ in 0..500 {
        let q = random_q(&model, &mut r);
        let twist = nalgebra::Vector6::from_fn(|i, _| (i as f64 * 0.37 + q[0]).sin() * 0.1);
        let d = model.distribute(&q, &twist, 0.2, &Default::default()).unwrap();
        assert_eq!(d.qdot[model.redundancy_joint()], 0.2);
        if !d.singular {
            let err = (model.jacobian(&q) * d.qdot - twist).norm();
            assert!(err < 1e-9, "{err:e}");
        }
    }
}

/// An arm no plane rule covers: the iiwa with the two joints whose origin is "rpy 90 deg,
/// 0.2155 m up" (J3 and J6) tilted 30 degrees off the right angle (Jaco-like). It loads one joint per plane with the reason kept, its FK equals
/// the `k` crate's on the same URDF, and the numerical IK round-trips its poses.
#[test]
fn an_arm_without_configuration_planes_loads_one_joint_per_plane() {
    let text = std::fs::read_to_string(common::robot_path("kuka_iiwa.urdf")).unwrap();
    let tilted = text.replace(
        "<origin rpy=\"1.57079632679 0 0\" xyz=\"0 0 0.2155\"/>",
        "<origin rpy=\"1.0471975512 0 0\" xyz=\"0 0 0.2155\"/>",
    );
    assert_ne!(tilted, text);
    let dir = std::env::temp_dir().join(format!("planner-tilted-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("tilted.urdf");
    std::fs::write(&path, &tilted).unwrap();
    let model = planner::load_robot(&path).unwrap();
    let why = model.planes_unavailable().expect("no plane rule applies");
    assert!(why.contains("cannot decompose into configuration planes at joint lbr_iiwa_joint_"), "{why}");
    assert_eq!(model.planes().len(), 7);
    assert_eq!(model.clearance_check(), planner::ClearanceCheck::Capsules3d);
    // The closed form needs intersecting axes, not right angles: it still applies here; the
    // numerical solver is checked on the same arm.
    assert_eq!(model.ik_kind(), IkKind::ClosedForm);
    let numeric = planner::load_robot(&path).unwrap().with_numerical_ik();

    let chain = k::Chain::<f64>::from_urdf_file(&path).unwrap();
    let arm = k::SerialChain::from_end(chain.find_link(&model.chain().tip_link).unwrap());
    let p = model.redundancy_joint();
    let mut r = rng(21);
    let (mut worst_fk, mut worst_ik, mut failed) = (0.0f64, 0.0f64, 0);
    for _ in 0..500 {
        let q = random_q(&model, &mut r);
        arm.set_joint_positions_clamped(q.as_slice());
        let reference = arm.end_transform();
        let ours = model.fk(&q);
        // `k` has its own nalgebra: compare component by component.
        let t = reference.translation.vector;
        let dp = (nalgebra::Vector3::new(t.x, t.y, t.z) - ours.translation.vector).norm();
        let rr = reference.rotation.to_rotation_matrix();
        let mut dr = 0.0f64;
        for i in 0..3 {
            for j in 0..3 {
                dr = dr.max((rr[(i, j)] - ours.rotation.matrix()[(i, j)]).abs());
            }
        }
        worst_fk = worst_fk.max(dp).max(dr);
        match numeric.ik(&ours, q[p], numeric.branch_of(&q)) {
            Ok(s) => {
                let (dp, dr) = robot::math::pose_distance(&model.fk(&s), &ours);
                worst_ik = worst_ik.max(dp.max(dr));
                // At the psi asked for (a flip of the joints beside the redundancy joint once
                // returned psi + pi, with the pose right).
                assert!((s[p] - q[p]).abs() < 1e-12, "psi {} asked, {} returned", q[p], s[p]);
            }
            Err(_) => failed += 1,
        }
        let closed = model.ik_all(&ours, q[p]).unwrap();
        assert!(closed.iter().any(|s| (s.q - q).amax() < 1e-6), "the closed form misses q");
    }
    eprintln!("tilted iiwa: FK vs k {worst_fk:e}, IK pose {worst_ik:e}, {failed} of 500 failed");
    assert!(worst_fk < 1e-12, "{worst_fk:e}");
    assert!(worst_ik < 1e-9, "{worst_ik:e}");
    assert!(failed <= 1, "{failed} failed");
}
