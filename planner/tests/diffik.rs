//! The resolved-rate baseline `diffik` (issue 15): its damped least-squares inverse and
//! null-space task against their definitions.

mod common;

use common::{ROBOTS, load, random_q, rng};
use nalgebra::Vector6;
use planner::JointVector;
use planner::methods::diffik::{SINGULAR_REGION, avoidance_velocity, damped_pseudo_inverse};
use planner::methods::{self, MethodKind, MethodSettings, Task};
use planner::path::{Circle, ToolAxis};
use robot::obstacles::BoxSpec;

#[test]
fn away_from_singularities_j_qdot_equals_the_twist_null_space_included() {
    for file in ROBOTS {
        let model = load(file);
        let mut r = rng(15);
        let wall = BoxSpec {
            name: "wall".into(),
            centre_m: [0.45, 0.1, 0.4],
            size_m: [0.1, 0.6, 0.6],
            rpy_rad: [0.0; 3],
        }
        .build()
        .unwrap();
        let parts: Vec<_> = wall.parts.iter().map(|p| p.parry()).collect();
        let mut checked = 0;
        let mut with_null = 0;
        while checked < 2000 {
            let q = random_q(&model, &mut r);
            let j = model.jacobian(&q);
            let sigma_min = j.svd(false, false).singular_values.min();
            if sigma_min < 1.5 * SINGULAR_REGION {
                continue;
            }
            let (pinv, damped) = damped_pseudo_inverse(&j, 0.04);
            assert!(!damped, "{file}: damped away from singularities");
            let twist = Vector6::from_fn(|i, _| ((i * 7 + checked) as f64 * 0.37).sin() * 0.1);
            let z = avoidance_velocity(&model, &q, &parts, 0.3, 0.5);
            with_null += usize::from(z.amax() > 0.0);
            let qdot = pinv * twist + (z - pinv * (j * z));
            let residual = (j * qdot - twist).norm() / twist.norm();
            assert!(residual < 1e-9, "{file}: |J qdot - twist| / |twist| = {residual:e} at {q:?}");
            checked += 1;
        }
        assert!(with_null > 100, "{file}: the null-space term was active in only {with_null} samples");
    }
}

#[test]
fn far_from_obstacles_and_limits_diffik_is_the_plain_damped_least_squares_solution() {
    let model = load("cp7.urdf");
    // The paper's circle, an obstacle 5 m away, the start at mid-range of every joint's limits.
    let path = Circle::through(
        [0.6470142500145333, 0.0, 0.32574643749636667].into(),
        [0.4994646902069464, 0.08619785339595142, 0.35401404210866827].into(),
        [0.5035210597785205, -0.08619785339595137, 0.370239520394965].into(),
        0.01,
        ToolAxis::Normal,
    )
    .unwrap()
    .into();
    let far = BoxSpec { name: "far".into(), centre_m: [5.0, 5.0, 5.0], size_m: [0.2; 3], rpy_rad: [0.0; 3] }
        .build()
        .unwrap();
    let obstacles = vec![far];
    let task = Task {
        model: &model,
        path: &path,
        obstacles: &obstacles,
        teaching_points: 8,
        start_psi_rad: None,
        map: None,
    };
    let settings = MethodSettings::default();
    let start = methods::initial_configuration(&task, &settings).unwrap();
    let mut method = methods::build(MethodKind::DiffIk, task, start, settings).unwrap();
    let q = start.q;
    let margin = (0..7)
        .map(|i| model.limits(i).margin(q[i]) / (model.limits(i).upper - model.limits(i).lower))
        .fold(1.0, f64::min);
    assert!(margin > 0.1, "the start is near a limit ({margin})");
    let parts: Vec<_> = obstacles[0].parts.iter().map(|p| p.parry()).collect();
    assert_eq!(
        avoidance_velocity(&model, &q, &parts, settings.diffik_influence_m, settings.diffik_null_gain),
        JointVector::zeros()
    );
    let command = method.command(0.0, &q).unwrap();
    // The plain controller: J# (v + Kp e) with the same inverse.
    let target = path.sample(0.0);
    let (actual, j) = model.fk_jacobian(&q);
    let kp = settings.diffik_kp_per_s.min(1.0 / settings.control_tick_s);
    let v = target.velocity + (target.pose.translation.vector - actual.translation.vector) * kp;
    let w = target.angular_velocity + robot::math::rotation_error(&target.pose, &actual) * kp;
    let (pinv, _) = damped_pseudo_inverse(&j, settings.diffik_damping);
    let plain = pinv * Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z);
    assert!((command.qdot - plain).amax() < 1e-15, "{:?} vs {plain:?}", command.qdot);
}

#[test]
fn near_a_singularity_the_damping_bounds_the_joint_speeds() {
    let model = load("kuka_iiwa.urdf");
    // The iiwa stretched straight up: the elbow and the wrist are singular.
    let q = JointVector::from([0.0, 0.0, 0.0, 1e-4, 0.0, 1e-4, 0.0]);
    let j = model.jacobian(&q);
    let (pinv, damped) = damped_pseudo_inverse(&j, 0.04);
    assert!(damped);
    let twist = Vector6::new(0.0, 0.0, 0.01, 0.0, 0.0, 0.0);
    let qdot = pinv * twist;
    assert!(qdot.amax() < 10.0, "damped command {qdot:?}");
}
