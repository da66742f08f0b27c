//! Velocity distribution: exact twist, the psi rate, and damping near singularities.

mod common;

use nalgebra::Vector6;
use planner::velocity::DistributeOptions;
use rand::Rng;

const SAMPLES: usize = 10_000;

#[test]
fn distribution_reproduces_the_twist_and_the_psi_rate() {
    let options = DistributeOptions::default();
    for (seed, file) in common::ROBOTS.iter().enumerate() {
        let model = common::load(file);
        let p = model.redundancy_joint();
        let mut rng = common::rng(400 + seed as u64);
        let (mut worst, mut checked) = (0.0f64, 0usize);
        for _ in 0..SAMPLES {
            let q = common::random_q(&model, &mut rng);
            let twist = Vector6::from_fn(|_, _| rng.random_range(-1.0..1.0));
            let psi_rate = rng.random_range(-1.0..1.0);
            let d = model.distribute(&q, &twist, psi_rate, &options).unwrap();
            assert!(d.qdot.iter().all(|v| v.is_finite()));
            if d.singular {
                continue;
            }
            checked += 1;
            let residual = (model.jacobian(&q) * d.qdot - twist).norm() / twist.norm();
            worst = worst.max(residual);
            // Component along the self-motion: qdot = x + psi_rate * v with x zero on psi.
            assert_eq!(d.qdot[p], psi_rate);
            if let Ok(v) = model.self_motion(&q) {
                let x = d.qdot - v * psi_rate;
                assert!(x[p].abs() < 1e-15);
                let rest = model.jacobian(&q) * x - twist;
                assert!(rest.norm() <= 1e-8 * twist.norm() * (1.0 + v.norm()), "{file}: {rest:?}");
            }
        }
        assert!(worst <= 1e-9, "{file}: |J qdot - twist| / |twist| = {worst:e}");
        assert!(checked > SAMPLES * 95 / 100, "{file}: only {checked} non-singular samples");
    }
}

#[test]
fn singular_configurations_are_finite_and_flagged() {
    let options = DistributeOptions::default();
    for file in common::ROBOTS {
        let model = common::load(file);
        // q = 0: the arm stands straight, the wrist point on the base axis.
        let q = planner::JointVector::zeros();
        let twist = Vector6::new(0.1, 0.05, -0.02, 0.1, 0.0, 0.2);
        let d = model.distribute(&q, &twist, 0.3, &options).unwrap();
        assert!(d.singular, "{file}: straight arm not flagged (conditioning {})", d.conditioning);
        assert!(d.qdot.iter().all(|v| v.is_finite()), "{file}: {:?}", d.qdot);
        assert!(d.qdot.norm() < 1e3, "{file}: damped result too large {:?}", d.qdot);
    }
}

#[test]
fn non_finite_input_is_refused() {
    let model = common::load("cp7.urdf");
    let q = planner::JointVector::repeat(0.3);
    let twist = Vector6::new(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0);
    assert!(model.distribute(&q, &twist, 0.0, &DistributeOptions::default()).is_err());
}
