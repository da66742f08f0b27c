//! Leaving out of a step the limit constraints that cannot act, and iterating once when
//! nothing is left to solve (`SimParams::skip_inactive`, the default), must change nothing: the same joint states to the
//! bit as with everything on, through contacts and joint limits.

use std::path::PathBuf;

use planner::{JointVector, Model};
use robot::obstacles::Obstacle;
use sim::exercise::{command_at, frame_in_reach, frame_out_of_reach, mid_range};
use sim::{DriveKind, Sim, SimParams};

fn load(file: &str) -> Model {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/robots").join(file);
    planner::load_robot(&path).unwrap()
}

/// Joint states every 50 steps and contacts seen, for `steps` steps of `command(t)`.
fn trace(
    model: &Model,
    obstacles: &[Obstacle],
    params: SimParams,
    start: JointVector,
    steps: u64,
    command: impl Fn(f64) -> JointVector,
) -> (Vec<(JointVector, JointVector)>, usize) {
    let mut sim = Sim::new(model, obstacles, params).unwrap();
    sim.set_joint_positions(&start).unwrap();
    let mut out = Vec::new();
    let mut contacts = 0;
    for k in 0..steps {
        sim.command(&command(k as f64 * params.dt_s)).unwrap();
        sim.step().unwrap();
        if k % 50 == 0 {
            out.push(sim.joint_state());
            contacts += sim.clearances().contacts;
        }
    }
    (out, contacts)
}

#[test]
fn leaving_out_what_cannot_act_changes_no_bit_with_or_without_contact() {
    let mut contacts_seen = 0;
    for file in ["kuka_iiwa.urdf", "franka_panda.urdf"] {
        let model = load(file);
        for drive in [DriveKind::Ideal, DriveKind::Impedance, DriveKind::VelocityPi] {
            for obstacles in [Vec::new(), frame_in_reach(&model), frame_out_of_reach(&model)] {
                let lean = SimParams { drive, ..SimParams::default() };
                let full = SimParams { skip_inactive: false, ..lean };
                let (a, contacts) = trace(&model, &obstacles, lean, mid_range(&model), 2500, command_at);
                let (b, _) = trace(&model, &obstacles, full, mid_range(&model), 2500, command_at);
                assert_eq!(a, b, "{file}, {drive:?}, {} obstacle parts", obstacles.len());
                contacts_seen += contacts;
            }
        }
    }
    // The near frame is touched, so contacts are part of what was compared.
    assert!(contacts_seen > 0, "the exercise never touched the near frame");
}

#[test]
fn limits_far_away_are_left_out_of_the_steps_and_near_ones_kept() {
    let model = load("kuka_iiwa.urdf");
    let run = |start: JointVector| {
        let params = SimParams { drive: DriveKind::Impedance, ..SimParams::default() };
        let mut sim = Sim::new(&model, &frame_out_of_reach(&model), params).unwrap();
        sim.set_joint_positions(&start).unwrap();
        for k in 0..1000 {
            sim.command(&command_at(k as f64 * 1e-3)).unwrap();
            sim.step().unwrap();
        }
        sim.stats().limit_constraints_left_out
    };
    // Mid-range, 0.5 rad at most from the start: no joint comes near a limit.
    assert_eq!(run(mid_range(&model)), 7 * 1000);
    // J4 starting at its upper limit keeps its constraint while it is near.
    let mut start = mid_range(&model);
    start[3] = model.limits(3).upper;
    assert!(run(start) < 7 * 1000);
}

#[test]
fn a_joint_driven_into_its_limit_stops_there_exactly_as_with_every_limit_on() {
    let model = load("kuka_iiwa.urdf");
    let joint = 3;
    let limits = model.limits(joint);
    let mut start = mid_range(&model);
    start[joint] = limits.upper - 0.3;
    // Twice the speed needed to reach the limit in 1 s, for 2 s (clamped to the URDF limit).
    let push = |_: f64| JointVector::from_fn(|i, _| if i == joint { 0.6 } else { 0.0 });
    for drive in [DriveKind::Ideal, DriveKind::Impedance, DriveKind::VelocityPi] {
        let lean = SimParams { drive, ..SimParams::default() };
        let full = SimParams { skip_inactive: false, ..lean };
        let (a, _) = trace(&model, &[], lean, start, 2000, push);
        let (b, _) = trace(&model, &[], full, start, 2000, push);
        assert_eq!(a, b, "{drive:?}");
        let highest = a.iter().map(|(q, _)| q[joint]).fold(f64::NEG_INFINITY, f64::max);
        assert!(highest > limits.upper - 0.01, "{drive:?}: the joint never reached its limit ({highest})");
        assert!(
            highest < limits.upper + 0.01,
            "{drive:?}: the limit did not hold ({highest} > {})",
            limits.upper
        );
    }
}
