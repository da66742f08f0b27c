//! The built-in exercise of `harness simcheck`, the simulator tests and the step benchmark:
//! a mid-range start, sinusoidal joint velocity commands, and a frame obstacle in reach.

use planner::obstacles::{FrameSpec, Obstacle};
use planner::{JointVector, Model};

/// Start of the exercise: 0.2 rad above the middle of every joint's range [rad].
pub fn mid_range(model: &Model) -> JointVector {
    JointVector::from_fn(|i, _| {
        let l = model.limits(i);
        0.5 * (l.lower + l.upper) + 0.2
    })
}

/// The command at `t` [s]: every joint on its own sine (0.1-0.28 Hz, 0.3 rad/s amplitude),
/// starting at zero velocity, so that no step is needed at the start [rad/s].
pub fn command_at(t: f64) -> JointVector {
    JointVector::from_fn(|i, _| 0.3 * (2.0 * std::f64::consts::PI * (0.1 + 0.03 * i as f64) * t).sin())
}

/// A window obstacle in front of the arm, around where its tool is at [`mid_range`].
pub fn frame_in_reach(model: &Model) -> Vec<Obstacle> {
    window(model, 0.0)
}

/// The same window as [`frame_in_reach`], moved 3 m further along the base x axis: out of
/// every bundled arm's reach, so that benchmarks can tell the cost of an obstacle that is
/// there from that of one that is near.
pub fn frame_out_of_reach(model: &Model) -> Vec<Obstacle> {
    window(model, 3.0)
}

/// The exercise's window, shifted by `dx_m` along the base x axis.
fn window(model: &Model, dx_m: f64) -> Vec<Obstacle> {
    let tip = model.fk(&mid_range(model)).translation.vector;
    let frame = FrameSpec {
        name: "window".into(),
        centre_m: [tip.x * 0.8 + dx_m, tip.y * 0.8, tip.z],
        rpy_rad: [0.0, 1.2, 0.3],
        outer_width_m: 0.6,
        outer_height_m: 0.5,
        bar_thickness_m: 0.06,
        depth_m: 0.06,
    };
    vec![frame.build().expect("valid frame")]
}
