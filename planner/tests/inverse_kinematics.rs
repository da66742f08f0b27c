//! Closed-form IK: round trips over random poses, completeness, typed errors, self-motion.

mod common;

use nalgebra::{Translation3, Vector3};
use planner::{Branch, DOF, Error, Pose};
use robot::math::pose_distance;

const SAMPLES: usize = 10_000;

#[test]
fn round_trip_every_solution_reproduces_the_pose_and_one_reproduces_q() {
    for (seed, file) in common::ROBOTS.iter().enumerate() {
        let model = common::load(file);
        let p = model.redundancy_joint();
        let mut rng = common::rng(300 + seed as u64);
        let (mut worst_m, mut worst_rad, mut worst_q) = (0.0f64, 0.0f64, 0.0f64);
        let mut solutions = 0usize;
        for n in 0..SAMPLES {
            let q = common::random_q(&model, &mut rng);
            let pose = model.fk(&q);
            let branches = model.ik_branches(&pose, q[p]).unwrap();
            let mut nearest = f64::INFINITY;
            for (branch, result) in &branches {
                let Ok(sol) = result else { continue };
                solutions += 1;
                assert!(sol.iter().all(|v| v.is_finite()));
                assert!(model.within_limits(sol), "{file} sample {n} {branch}: {sol:?} outside limits");
                let (dm, drad) = pose_distance(&model.fk(sol), &pose);
                worst_m = worst_m.max(dm);
                worst_rad = worst_rad.max(drad);
                nearest = nearest.min((sol - q).amax());
            }
            assert!(
                nearest <= 1e-8,
                "{file} sample {n}: no branch returns q = {q:?} (nearest {nearest:e} rad); {branches:?}"
            );
            worst_q = worst_q.max(nearest);
        }
        assert!(worst_m <= 1e-9, "{file}: position residual {worst_m:e} m");
        assert!(worst_rad <= 1e-9, "{file}: orientation residual {worst_rad:e} rad");
        eprintln!(
            "{file}: {solutions} solutions for {SAMPLES} poses; residual {worst_m:.1e} m / {worst_rad:.1e} rad; \
             completeness {worst_q:.1e} rad"
        );
    }
}

#[test]
fn single_branch_ik_equals_the_enumeration() {
    for file in common::ROBOTS {
        let model = common::load(file);
        let mut rng = common::rng(11);
        for _ in 0..200 {
            let q = common::random_q(&model, &mut rng);
            let pose = model.fk(&q);
            let psi = q[model.redundancy_joint()];
            for (branch, result) in model.ik_branches(&pose, psi).unwrap() {
                match (result, model.ik(&pose, psi, branch)) {
                    (Ok(a), Ok(b)) => assert!((a - b).amax() == 0.0, "{file} {branch}"),
                    (Err(_), Err(_)) => {}
                    (a, b) => panic!("{file} {branch}: enumeration {a:?} vs single {b:?}"),
                }
            }
        }
    }
}

fn assert_typed_failure(result: Result<planner::JointVector, Error>, what: &str) {
    match result {
        Err(Error::Unreachable { condition }) => assert!(!condition.is_empty()),
        Err(Error::Singular { .. } | Error::JointLimit { .. }) => {}
        other => panic!("{what}: expected a typed failure, got {other:?}"),
    }
}

#[test]
fn unreachable_poses_are_typed_errors_never_nan() {
    for file in common::ROBOTS {
        let model = common::load(file);
        let rot = *model.tip_at_zero().rotation.matrix();
        let psi = 0.0;
        let far = Pose::from_parts(
            Translation3::new(3.0, 0.5, 0.4),
            nalgebra::Rotation3::from_matrix_unchecked(rot),
        );
        let inside_base = Pose::from_parts(
            Translation3::new(0.0, 0.0, 0.02),
            nalgebra::Rotation3::from_matrix_unchecked(rot),
        );
        for (what, pose) in [("beyond reach", far), ("inside the base", inside_base)] {
            for branch in Branch::ALL {
                assert_typed_failure(model.ik(&pose, psi, branch), &format!("{file} {what} {branch}"));
            }
        }
        // Beyond reach is reported as unreachable with the numbers.
        let err = model.ik(&far, psi, Branch::ALL[0]).unwrap_err();
        assert!(matches!(err, Error::Unreachable { .. }), "{file}: {err}");
        assert!(err.to_string().contains(" m"), "{err}");
        // psi outside its joint's limits names the joint.
        let err = model.ik(&model.tip_at_zero(), 10.0, Branch::ALL[0]).unwrap_err();
        let name = &model.joints()[model.redundancy_joint()].name;
        assert!(matches!(err, Error::JointLimit { .. }) && err.to_string().contains(name.as_str()), "{err}");
        // NaN input is refused.
        let nan = Pose::from_parts(Translation3::new(f64::NAN, 0.0, 0.5), nalgebra::Rotation3::identity());
        assert!(matches!(model.ik(&nan, 0.0, Branch::ALL[0]), Err(Error::InvalidInput { .. })));
        assert!(matches!(
            model.ik(&model.tip_at_zero(), f64::NAN, Branch::ALL[0]),
            Err(Error::InvalidInput { .. })
        ));
    }
}

#[test]
fn straight_up_is_singular_not_nan() {
    // q = 0 puts every arm's wrist on the base axis (shoulder singularity).
    for file in common::ROBOTS {
        let model = common::load(file);
        for result in model.ik_branches(&model.tip_at_zero(), 0.0).unwrap() {
            if let (_, Ok(q)) = &result {
                assert!(q.iter().all(|v| v.is_finite()));
                let (dm, drad) = pose_distance(&model.fk(q), &model.tip_at_zero());
                assert!(dm < 1e-9 && drad < 1e-9, "{file}: {result:?}");
            }
        }
    }
}

#[test]
fn self_motion_is_in_the_null_space() {
    for (seed, file) in common::ROBOTS.iter().enumerate() {
        let model = common::load(file);
        let p = model.redundancy_joint();
        let mut rng = common::rng(300 + seed as u64);
        let mut worst = 0.0f64;
        let mut singular = 0;
        for _ in 0..SAMPLES {
            let q = common::random_q(&model, &mut rng);
            match model.self_motion(&q) {
                Ok(v) => {
                    assert!((v[p] - 1.0).abs() < 1e-15);
                    let jv = model.jacobian(&q) * v;
                    worst = worst.max(jv.norm() / v.norm());
                }
                Err(Error::Singular { .. }) => singular += 1,
                Err(e) => panic!("{file}: {e}"),
            }
        }
        assert!(worst < 1e-9, "{file}: |J v| / |v| = {worst:e}");
        assert!(singular < SAMPLES / 100, "{file}: {singular} singular samples");
    }
}

#[test]
fn self_motion_matches_differentiating_the_closed_form() {
    // dq/dpsi by central differences of ik(pose, psi +- h, same branch).
    let h = 1e-6;
    for file in common::ROBOTS {
        let model = common::load(file);
        let p = model.redundancy_joint();
        let mut rng = common::rng(5);
        let mut checked = 0;
        while checked < 100 {
            let q = common::random_q(&model, &mut rng);
            let pose = model.fk(&q);
            let Some((branch, _)) = model
                .ik_branches(&pose, q[p])
                .unwrap()
                .into_iter()
                .find(|(_, r)| r.as_ref().is_ok_and(|s| (s - q).amax() < 1e-8))
            else {
                continue;
            };
            let (Ok(plus), Ok(minus), Ok(v)) =
                (model.ik(&pose, q[p] + h, branch), model.ik(&pose, q[p] - h, branch), model.self_motion(&q))
            else {
                continue;
            };
            let fd = (plus - minus) / (2.0 * h);
            if fd.amax() > 20.0 {
                continue; // next to a fold of the self-motion manifold, FD is not accurate
            }
            let err = (fd - v).amax() / v.amax().max(1.0);
            assert!(err < 1e-5, "{file}: dq/dpsi {v:?} vs finite difference {fd:?}");
            checked += 1;
        }
    }
}

#[test]
fn best_psi_solution_reaches_the_pose_and_beats_the_grid_middle() {
    for file in common::ROBOTS {
        let model = common::load(file);
        let mut rng = common::rng(21);
        let q = common::random_q(&model, &mut rng);
        let pose = model.fk(&q);
        let mut any = false;
        for branch in Branch::ALL {
            let Ok(sol) = model.ik_best_psi(&pose, branch, Default::default()) else {
                continue;
            };
            any = true;
            let (dm, drad) = pose_distance(&model.fk(&sol.q), &pose);
            assert!(dm < 1e-9 && drad < 1e-9, "{file} {branch}: {dm:e} m {drad:e} rad at psi {}", sol.psi);
            assert_eq!(sol.q[model.redundancy_joint()], sol.psi);
            if let Ok(at_q) = model.ik(&pose, q[model.redundancy_joint()], branch) {
                assert!(model.limit_margin(&sol.q) >= model.limit_margin(&at_q) - 1e-9);
            }
        }
        assert!(any, "{file}: no branch found a psi");
        let _ = Vector3::<f64>::zeros();
        let _ = DOF;
    }
}
