//! The simulator's step allocates nothing of its own (issue 22: "no allocation per step"):
//! every heap block a step takes is one that rapier takes for the same step without the
//! simulator around it.
//!
//! rapier 0.36.1 itself allocates every step: its solver's buffers, two `LU` factorisations of
//! the multibody's mass matrices, and its list of modified bodies, which the pipeline takes
//! (`RigidBodySet::take_modified`) so that the first body touched after a step starts a new
//! vector. So the floor is measured, not assumed: [`sim::exercise::bare_chain`] stepped by
//! rapier alone, as it is (the ideal drive's pattern: motors set on the joints, no body touched)
//! and with a torque set on every link body each step (the torque drives' pattern). Counted with
//! dhat's testing mode: blocks allocated over 1000 steps after 100 of warm-up, from the 1 kHz
//! exercise. The layouts are free and far: a frame in reach makes rapier's narrow phase
//! allocate while contacts come and go, which is rapier's too but not steady enough to compare.
//! Measured (rapier 0.36.1): 7 blocks a step with motors, 9 with torques set, ours the same.

use std::path::PathBuf;

use rapier3d_f64::prelude::*;
use sim::exercise::{bare_chain, command_at, frame_out_of_reach, mid_range};
use sim::{DriveKind, Sim, SimParams};

#[global_allocator]
static ALLOC: dhat::Alloc = dhat::Alloc;

const WARM_UP: u64 = 100;
const STEPS: u64 = 1000;

fn blocks_over(mut step: impl FnMut(u64)) -> u64 {
    for k in 0..WARM_UP {
        step(k);
    }
    let before = dhat::HeapStats::get().total_blocks;
    for k in WARM_UP..WARM_UP + STEPS {
        step(k);
    }
    dhat::HeapStats::get().total_blocks - before
}

/// rapier's own blocks over the steps, with or without a torque set on every link each step.
fn rapier_floor(torques: bool) -> u64 {
    let (mut world, links) = bare_chain();
    // Without gravity the unactuated chain moves only as the small torques push it; falling,
    // it whips round after half a second, and rapier then allocates twice the blocks a step.
    world.gravity = Vector::ZERO;
    blocks_over(|k| {
        if torques {
            for (i, h) in links.iter().enumerate() {
                let body = &mut world.bodies[*h];
                body.reset_torques(false);
                body.add_torque(Vector::new(0.01 * (k % 7 + i as u64) as f64, 0.0, 0.0), false);
            }
        }
        world.step();
    })
}

#[test]
fn issue_22_a_step_allocates_only_what_rapier_does() {
    let _profiler = dhat::Profiler::builder().testing().build();
    let floor_motors = rapier_floor(false);
    let floor_torques = rapier_floor(true);
    // The floor is rapier's, and it is not zero: if rapier stops allocating, this test should
    // be tightened to zero rather than keep passing on a larger margin.
    assert!(floor_motors > 0 && floor_torques >= floor_motors, "{floor_motors} {floor_torques}");
    for (robot, file) in [("iiwa", "kuka_iiwa.urdf"), ("panda", "franka_panda.urdf")] {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/robots").join(file);
        let model = planner::load_robot(&path).expect("bundled robot");
        for drive in [DriveKind::Ideal, DriveKind::Impedance, DriveKind::VelocityPi] {
            for (layout, obstacles) in [("free", Vec::new()), ("far", frame_out_of_reach(&model))] {
                let params = SimParams { drive, ..SimParams::default() };
                let mut sim = Sim::new(&model, &obstacles, params).expect("bundled robot builds");
                sim.set_joint_positions(&mid_range(&model)).expect("finite start");
                let ours = blocks_over(|k| {
                    sim.command(&command_at(k as f64 * params.dt_s)).expect("finite command");
                    sim.step().expect("stable step");
                });
                let floor = if drive == DriveKind::Ideal { floor_motors } else { floor_torques };
                // A block of ours per step (or every hundredth step) would add 10 or more; what
                // the margin admits is a buffer of rapier's or parry's growing once (the broad
                // phase's tree, when a capsule's bound first moves out of its loose box). Such a
                // growth can fall in the floor's own window too, so the margin runs both ways:
                // on the CI machine the bare chain once took 7004 blocks and ours 7001.
                assert!(
                    ours.abs_diff(floor) < STEPS / 100,
                    "{robot}, {drive:?}, {layout}: {ours} heap blocks over {STEPS} steps, rapier alone {floor}"
                );
            }
        }
    }
}
