//! The rate limiter against its limits on arbitrary command streams (property test, fixed
//! seed).

use planner::JointVector;
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, RngAlgorithm, RngSeed};
use sim::interface::{CommandMonitor, InterfaceLimits, RateLimiter};

fn limits_strategy() -> impl Strategy<Value = InterfaceLimits> {
    (
        prop::array::uniform7(0.5f64..3.0),
        prop::array::uniform7(2.0f64..30.0),
        prop::array::uniform7(0.05f64..1.0),
    )
        .prop_map(|(v, a, jerk_fraction)| InterfaceLimits {
            velocity_rad_s: v,
            acceleration_rad_s2: a,
            // jerk / acceleration at most 1 / tick (1000 1/s), as `validate` requires.
            jerk_rad_s3: std::array::from_fn(|i| a[i] * 1000.0 * jerk_fraction[i]),
        })
}

/// A stream of held commands: (value per joint, ticks held), values beyond the limits too.
fn stream_strategy() -> impl Strategy<Value = Vec<([f64; 7], usize)>> {
    prop::collection::vec((prop::array::uniform7(-6.0f64..6.0), 1usize..300), 1..20)
}

proptest! {
    #![proptest_config(Config {
        cases: 200,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(20261214),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct("tests/interface.proptest-regressions"))),
        ..Config::default()
    })]

    #[test]
    fn rate_limiter_never_exceeds_its_limits(limits in limits_strategy(), stream in stream_strategy()) {
        let dt = 1e-3;
        let mut limiter = RateLimiter::new(limits, dt);
        let mut monitor = CommandMonitor::new(limits, dt);
        let (mut v0, mut a0) = (JointVector::zeros(), JointVector::zeros());
        for (value, ticks) in stream {
            for _ in 0..ticks {
                let v = limiter.filter(&JointVector::from(value));
                monitor.observe(&v);
                let a = (v - v0) / dt;
                let j = (a - a0) / dt;
                for i in 0..7 {
                    let eps = 1e-9;
                    prop_assert!(v[i].abs() <= limits.velocity_rad_s[i] * (1.0 + eps), "joint {i} v {} > {}", v[i], limits.velocity_rad_s[i]);
                    prop_assert!(a[i].abs() <= limits.acceleration_rad_s2[i] * (1.0 + eps), "joint {i} a {} > {}", a[i], limits.acceleration_rad_s2[i]);
                    prop_assert!(j[i].abs() <= limits.jerk_rad_s3[i] * (1.0 + 1e-6), "joint {i} jerk {} > {}", j[i], limits.jerk_rad_s3[i]);
                }
                v0 = v;
                a0 = a;
            }
        }
        // What the limiter lets through never counts as a violation.
        prop_assert_eq!((monitor.accel_violations, monitor.jerk_violations), (0, 0));
    }
}
