//! Steps one bundled robot through the built-in exercise and prints the time per step; for
//! instruction counts that do not depend on a noisy clock, `valgrind --tool=callgrind
//! target/release/examples/exercise_steps iiwa impedance near 5000 [everything_on]`, divided by
//! the steps. `scripts/physics_bench.py` runs it alternately with MuJoCo for its headline row.

use std::path::PathBuf;

use sim::exercise::{command_at, frame_in_reach, frame_out_of_reach, mid_range};
use sim::{DriveKind, Sim, SimParams};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: exercise_steps cp7|iiwa|panda|xarm7 ideal|impedance|velocity_pi free|near|far STEPS [everything_on]";
    let [robot, drive, layout, steps] = [0, 1, 2, 3].map(|i| args.get(i).cloned().unwrap_or_default());
    let file = match robot.as_str() {
        "cp7" => "cp7.urdf",
        "iiwa" => "kuka_iiwa.urdf",
        "panda" => "franka_panda.urdf",
        "xarm7" => "xarm7.urdf",
        _ => panic!("{usage}"),
    };
    let drive = match drive.as_str() {
        "ideal" => DriveKind::Ideal,
        "impedance" => DriveKind::Impedance,
        "velocity_pi" => DriveKind::VelocityPi,
        _ => panic!("{usage}"),
    };
    let steps: u64 = steps.parse().expect(usage);
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/robots").join(file);
    let model = planner::load_robot(&path).expect("bundled robot");
    let obstacles = match layout.as_str() {
        "free" => Vec::new(),
        "near" => frame_in_reach(&model),
        "far" => frame_out_of_reach(&model),
        _ => panic!("{usage}"),
    };
    let skip_inactive = args.get(4).map(String::as_str) != Some("everything_on");
    let params = SimParams { drive, skip_inactive, ..SimParams::default() };
    let mut sim = Sim::new(&model, &obstacles, params).expect("bundled robot builds");
    sim.set_joint_positions(&mid_range(&model)).expect("finite start");
    let started = std::time::Instant::now();
    for k in 0..steps {
        sim.command(&command_at(k as f64 * params.dt_s)).expect("finite command");
        sim.step().expect("stable step");
    }
    let per_step_us = started.elapsed().as_secs_f64() / steps.max(1) as f64 * 1e6;
    let (q, _) = sim.joint_state();
    println!(
        "{steps} steps, {per_step_us:.3} us/step, q = {:?}, clearance {:.6} m",
        q.as_slice(),
        sim.clearances().min_distance_m
    );
}
