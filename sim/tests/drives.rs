//! The drive models: impedance step response against its second-order model, holding still
//! with gravity compensation, URDF friction in the torques, encoder-noise determinism, and
//! the gain checks.

use std::path::{Path, PathBuf};

use planner::{JointVector, Model};
use sim::drive::reference_configuration;
use sim::{DriveKind, Sim, SimParams};

const ROBOTS: [&str; 3] = ["cp7.urdf", "kuka_iiwa.urdf", "franka_panda.urdf"];

fn robots_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/robots")
}

fn load(file: &str) -> Model {
    planner::load_robot(&robots_dir().join(file)).unwrap()
}

/// cp7 with its URDF text changed by `edit`, written with its settings into a folder of its own.
fn cp7_edited(tag: &str, edit: impl Fn(String) -> String) -> Model {
    let dir = std::env::temp_dir().join(format!("sim_drives_{tag}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = std::fs::read_to_string(robots_dir().join("cp7.urdf")).unwrap();
    std::fs::write(dir.join("cp7.urdf"), edit(urdf)).unwrap();
    std::fs::copy(robots_dir().join("cp7.toml"), dir.join("cp7.toml")).unwrap();
    planner::load_robot(&dir.join(Path::new("cp7.urdf"))).unwrap()
}

fn params(drive: DriveKind) -> SimParams {
    SimParams { drive, ..SimParams::default() }
}

/// 10%-90% rise time of `x` (sampled every `dt`, first sample at `dt`) towards `target`,
/// with the crossings interpolated between samples [s].
fn rise_time(x: &[f64], dt: f64, target: f64) -> f64 {
    let crossing = |level: f64| {
        let y = level * target;
        let k = x.iter().position(|v| *v >= y).expect("reaches the level");
        let before = if k == 0 { 0.0 } else { x[k - 1] };
        (k as f64 + (y - before) / (x[k] - before)) * dt
    };
    crossing(0.9) - crossing(0.1)
}

#[test]
fn impedance_step_response_matches_the_second_order_model() {
    let model = load("cp7.urdf");
    let p = SimParams { gravity: false, joint_dynamics: false, ..params(DriveKind::Impedance) };
    let mut sim = Sim::new(&model, &[], p).unwrap();
    // The shoulder stretched out (J2 at 1.5 rad), where J1 is heavy and its drive underdamped:
    // a proper second-order response.
    let mut q0 = reference_configuration(&model);
    q0[1] = 1.5;
    sim.set_joint_positions(&q0).unwrap();
    let gains = *sim.drive_gains();
    // The joint's inertia here, with the others held.
    let inertia = sim.rigid_body_model().held_inertia(&q0, p.armature_kg_m2)[0];
    let (k, d) = (gains.stiffness_nm_rad[0], gains.damping_nm_s_rad[0]);
    // A step: the reference moves 0.001 rad in one drive tick (1 rad/s for 1 ms), then stays.
    let command = |t: f64| if t < 0.001 - 1e-12 { 1.0 } else { 0.0 };
    let (dt, seconds) = (p.dt_s, 0.6);
    let mut simulated = Vec::new();
    for step in 0..(seconds / dt) as usize {
        let t = step as f64 * dt;
        let mut c = JointVector::zeros();
        c[0] = command(t);
        sim.command(&c).unwrap();
        sim.step().unwrap();
        simulated.push(sim.joint_state().0[0] - q0[0]);
    }
    // The second-order model I x'' = tau as the firmware runs it: every tick the reference
    // takes the command (r += c dt) and tau = K (r - x) + D (c - x') is held for the tick; the
    // plant between ticks is integrated exactly (constant acceleration).
    let (mut x, mut v, mut r) = (0.0f64, 0.0f64, 0.0f64);
    let mut modelled = Vec::new();
    for step in 0..(seconds / dt) as usize {
        let c = command(step as f64 * dt);
        r += c * dt;
        let a = (k * (r - x) + d * (c - v)) / inertia;
        x += v * dt + 0.5 * a * dt * dt;
        v += a * dt;
        modelled.push(x);
    }
    let (ts, tm) = (rise_time(&simulated, dt, 0.001), rise_time(&modelled, dt, 0.001));
    // Several drive ticks: the dynamics are what is compared, not the one-tick step.
    assert!(tm > 0.005, "modelled rise time {tm} s");
    assert!(
        (ts / tm - 1.0).abs() < 0.10,
        "rise time {ts:.4} s simulated vs {tm:.4} s modelled (K {k:.0} N m/rad, D {d:.1} N m s/rad, I {inertia:.3} kg m^2)"
    );
    assert!((simulated.last().unwrap() - 0.001).abs() < 1e-5, "settles at {}", simulated.last().unwrap());
}

#[test]
fn gravity_compensated_arm_holds_still_for_2_s_with_a_zero_command() {
    for file in ROBOTS {
        let model = load(file);
        for drive in [DriveKind::Impedance, DriveKind::VelocityPi] {
            let mut sim = Sim::new(&model, &[], params(drive)).unwrap();
            let q0 = sim::exercise::mid_range(&model);
            sim.set_joint_positions(&q0).unwrap();
            sim.command(&JointVector::zeros()).unwrap();
            let mut worst = 0.0f64;
            for _ in 0..2000 {
                sim.step().unwrap();
                worst = worst.max((sim.joint_state().0 - q0).amax());
            }
            assert!(worst < 1e-4, "{file} {}: moved {worst:e} rad", drive.name());
            let ratio = sim.stats().max_torque_ratio.unwrap();
            assert!(ratio > 0.0 && ratio < 1.0, "{file}: holding torque ratio {ratio}");
        }
    }
}

#[test]
fn urdf_friction_changes_the_measured_torques() {
    let smooth = cp7_edited("smooth", |u| u);
    let rough = cp7_edited("rough", |u| u.replace("friction=\"0\"", "friction=\"2.0\""));
    assert_eq!(rough.joints()[0].dynamics.friction, 2.0);
    let torque_at_speed = |model: &Model| {
        let p = SimParams { gravity: false, ..params(DriveKind::Impedance) };
        let mut sim = Sim::new(model, &[], p).unwrap();
        sim.set_joint_positions(&reference_configuration(model)).unwrap();
        let mut c = JointVector::zeros();
        c[0] = 0.2;
        sim.command(&c).unwrap();
        let mut sum = 0.0;
        for k in 0..1000 {
            sim.step().unwrap();
            if k >= 500 {
                sum += sim.drive_torques().unwrap()[0];
            }
        }
        sum / 500.0
    };
    let (t_smooth, t_rough) = (torque_at_speed(&smooth), torque_at_speed(&rough));
    // Moving at a steady 0.2 rad/s, the drive must add the 2 N m the friction takes away.
    assert!(
        (t_rough - t_smooth - 2.0).abs() < 0.2,
        "J1 torque {t_smooth:.3} N m without friction, {t_rough:.3} N m with 2 N m of friction"
    );
}

#[test]
fn encoder_noise_is_seeded_same_seed_same_bits() {
    let model = load("kuka_iiwa.urdf");
    let run = |seed: u64| {
        let p = SimParams { joint_noise_rad: 1e-4, noise_seed: seed, ..params(DriveKind::Impedance) };
        let mut sim = Sim::new(&model, &[], p).unwrap();
        sim.set_joint_positions(&sim::exercise::mid_range(&model)).unwrap();
        for k in 0..500 {
            sim.command(&sim::exercise::command_at(k as f64 * 1e-3)).unwrap();
            sim.step().unwrap();
        }
        let (q, qd) = sim.joint_state();
        (q.iter().chain(qd.iter()).map(|v| v.to_bits()).collect::<Vec<_>>(), sim.measured_joint_state().0 - q)
    };
    let (a, noise_a) = run(5);
    let (b, _) = run(5);
    let (c, _) = run(6);
    assert_eq!(a, b, "same seed, same state bits");
    assert_ne!(a, c, "another seed, another run");
    assert!(noise_a.amax() > 0.0 && noise_a.amax() < 1e-3, "noise {noise_a:?}");
}

#[test]
fn unstable_gains_are_refused_naming_the_joint() {
    let model = load("franka_panda.urdf");
    let p = SimParams { armature_kg_m2: 0.0, ..params(DriveKind::Impedance) };
    let err = Sim::new(&model, &[], p).unwrap_err().to_string();
    assert!(err.contains("panda_joint") && err.contains("unstable"), "{err}");
    let p = SimParams { dt_s: 0.0015, ..params(DriveKind::Impedance) };
    let err = Sim::new(&model, &[], p).unwrap_err().to_string();
    assert!(err.contains("physics_step_s") && err.contains("whole number"), "{err}");
}
