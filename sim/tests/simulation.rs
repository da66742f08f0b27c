//! The simulator against the planner's kinematics, velocity tracking, drift, robustness and
//! determinism, on all three robots.

use std::path::PathBuf;

use planner::{JointVector, Model};
use rand::{Rng, SeedableRng};
use sim::{Sim, SimParams};

const ROBOTS: [&str; 3] = ["cp7.urdf", "kuka_iiwa.urdf", "franka_panda.urdf"];

fn load(file: &str) -> Model {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/robots").join(file);
    planner::load_robot(&path).unwrap()
}

use sim::exercise::{command_at as exercise, frame_in_reach, mid_range};

#[test]
fn link_poses_equal_planner_fk() {
    for file in ROBOTS {
        let model = load(file);
        let mut sim = Sim::new(&model, &[], SimParams::default()).unwrap();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(1);
        for _ in 0..20 {
            let q = JointVector::from_fn(|i, _| {
                let l = model.limits(i);
                rng.random_range(l.lower..=l.upper)
            });
            sim.set_joint_positions(&q).unwrap();
            let (q_sim, qdot) = sim.joint_state();
            assert!((q_sim - q).amax() < 1e-12, "{file}: state {q_sim:?} vs {q:?}");
            assert_eq!(qdot.amax(), 0.0);
            for (i, (ours, theirs)) in model.chain().body_poses(&q).iter().zip(sim.link_poses()).enumerate() {
                let (dm, drad) = robot::math::pose_distance(ours, &theirs);
                assert!(dm < 1e-9 && drad < 1e-9, "{file} body {i}: {dm:e} m {drad:e} rad");
            }
            let (dm, drad) = robot::math::pose_distance(&model.fk(&q), &sim.tip_pose());
            assert!(dm < 1e-9 && drad < 1e-9, "{file} tip: {dm:e} m {drad:e} rad");
        }
    }
}

#[test]
fn constant_commands_are_tracked_within_1e_3_after_50_ms() {
    for file in ROBOTS {
        let model = load(file);
        let mut sim = Sim::new(&model, &[], SimParams::default()).unwrap();
        sim.set_joint_positions(&mid_range(&model)).unwrap();
        let command = JointVector::from_fn(|i, _| if i % 2 == 0 { 0.2 } else { -0.15 });
        assert_eq!(sim.command(&command).unwrap(), 0);
        let mut worst = 0.0f64;
        for k in 0..500 {
            sim.step().unwrap();
            if k >= 50 {
                worst = worst.max((sim.joint_state().1 - command).amax());
            }
        }
        assert!(worst < 1e-3, "{file}: velocity error {worst:e} rad/s after 50 ms");
    }
}

#[test]
fn commands_above_the_velocity_limit_saturate_and_are_counted() {
    for file in ROBOTS {
        let model = load(file);
        let mut sim = Sim::new(&model, &[], SimParams::default()).unwrap();
        sim.set_joint_positions(&mid_range(&model)).unwrap();
        let limit = model.limits(0).velocity;
        let mut command = JointVector::zeros();
        command[0] = 3.0 * limit;
        assert_eq!(sim.command(&command).unwrap(), 1);
        assert_eq!(sim.stats().clamped_commands, 1);
        for _ in 0..200 {
            sim.step().unwrap();
        }
        let v = sim.joint_state().1[0];
        assert!((v - limit).abs() < 1e-3, "{file}: joint 1 at {v} rad/s, limit {limit}");
    }
}

#[test]
fn open_loop_tip_stays_within_1_mm_of_integrated_commands_for_10_s() {
    for file in ROBOTS {
        let model = load(file);
        let params = SimParams::default();
        let mut sim = Sim::new(&model, &[], params).unwrap();
        let mut q_int = mid_range(&model);
        sim.set_joint_positions(&q_int).unwrap();
        let mut drift = 0.0f64;
        for k in 0..10_000 {
            let cmd = exercise(k as f64 * params.dt_s);
            sim.command(&cmd).unwrap();
            sim.step().unwrap();
            q_int += cmd * params.dt_s;
            drift =
                drift.max((sim.tip_pose().translation.vector - model.fk(&q_int).translation.vector).norm());
        }
        assert!(drift < 1e-3, "{file}: tip drifted {:.3} mm from the integrated commands", drift * 1e3);
    }
}

#[test]
fn sixty_seconds_of_random_commands_near_a_frame_stay_finite() {
    for (seed, file) in ROBOTS.iter().enumerate() {
        let model = load(file);
        let obstacles = frame_in_reach(&model);
        let mut sim = Sim::new(&model, &obstacles, SimParams::default()).unwrap();
        sim.set_joint_positions(&mid_range(&model)).unwrap();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed as u64);
        let mut command = JointVector::zeros();
        let (mut contact_ticks, mut deepest) = (0usize, 0.0f64);
        for k in 0..60_000 {
            if k % 200 == 0 {
                command = JointVector::from_fn(|i, _| {
                    rng.random_range(-0.8..0.8) * model.limits(i).velocity.min(2.0)
                });
            }
            sim.command(&command).unwrap();
            sim.step().unwrap_or_else(|e| panic!("{file} at step {k}: {e}"));
            if k % 10 == 0 {
                let c = sim.clearances();
                assert!(c.min_distance_m.is_finite());
                if c.contacts > 0 {
                    contact_ticks += 1;
                    deepest = deepest.max(c.deepest_penetration_m);
                }
            }
        }
        let (q, qdot) = sim.joint_state();
        assert!(q.iter().chain(qdot.iter()).all(|v| v.is_finite()));
        assert!(model.limits(0).contains(q[0]) || (q[0] - model.limits(0).upper).abs() < 0.05);
        assert!(contact_ticks > 0, "{file}: the random walk must touch the frame at least once");
        assert!(deepest < 0.1, "{file}: penetration {deepest} m, the contacts must push back");
        eprintln!("{file}: contact in {contact_ticks} of 6000 checks, deepest {:.1} mm", deepest * 1e3);
    }
}

#[test]
fn two_runs_are_bit_identical() {
    for file in ROBOTS {
        let model = load(file);
        let run = || {
            let mut sim = Sim::new(&model, &frame_in_reach(&model), SimParams::default()).unwrap();
            sim.set_joint_positions(&mid_range(&model)).unwrap();
            let mut trace = Vec::with_capacity(20_000 * 7);
            for k in 0..10_000 {
                sim.command(&exercise(k as f64 * 1e-3)).unwrap();
                sim.step().unwrap();
                let (q, qdot) = sim.joint_state();
                trace.extend(q.iter().chain(qdot.iter()).map(|v| v.to_bits()));
            }
            trace
        };
        assert!(run() == run(), "{file}: trajectories differ");
    }
}

#[test]
fn missing_inertials_are_derived_and_reported_once() {
    let panda = load("franka_panda.urdf");
    let sim = Sim::new(&panda, &[], SimParams::default()).unwrap();
    assert_eq!(sim.warnings().len(), 1, "{:?}", sim.warnings());
    assert!(sim.warnings()[0].contains("panda_link1"));
    assert!(sim.moving_mass_kg() > 3.0 && sim.moving_mass_kg() < 30.0, "{}", sim.moving_mass_kg());
    let iiwa = Sim::new(&load("kuka_iiwa.urdf"), &[], SimParams::default()).unwrap();
    assert!(iiwa.warnings().is_empty());
    assert!((iiwa.moving_mass_kg() - 17.5).abs() < 1e-9);
}

#[test]
fn bad_parameters_name_the_key() {
    let model = load("cp7.urdf");
    let params = SimParams { dt_s: 0.0, ..SimParams::default() };
    let err = Sim::new(&model, &[], params).unwrap_err();
    assert!(err.to_string().contains("physics_step_s"), "{err}");
}
