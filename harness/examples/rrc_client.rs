//! An external planner in Rust: resolved-rate control over the protocol of `docs/PROTOCOL.md`,
//! the client to copy when a planner must be fast (the protocol's round trip with it is the
//! README's "Your own planner" benchmark).
//!
//! `cargo build --release -p harness --example rrc_client`, then in a scenario:
//!
//! ```toml
//! [external.rrc_rs]
//! command = ["../target/release/examples/rrc_client"]
//! tunables = ["control_tick_s", "diffik_kp_per_s"]
//! ```
//!
//! It reads only what it needs of each message (serde ignores the rest) and answers
//! `qdot = J+ (v + kp e_pos, w + kp e_rot)` with the pseudo-inverse of the Jacobian the harness
//! sends. With `--hold` it answers zero velocities without computing anything, which measures
//! the protocol alone.

use std::io::{BufRead, Write};

use nalgebra::{Matrix3, SMatrix, Vector3, Vector6};
use serde::Deserialize;
use serde_json::json;

#[derive(Deserialize)]
struct Pose {
    position_m: [f64; 3],
    rotation: [[f64; 3]; 3],
}

#[derive(Deserialize)]
struct Twist {
    linear_m_s: [f64; 3],
    angular_rad_s: [f64; 3],
}

/// Every message the harness sends, as one flat struct: serde reads it in one pass (an
/// internally tagged enum would first buffer the whole message to find its `type`).
#[derive(Deserialize)]
struct Message {
    #[serde(rename = "type")]
    kind: String,
    // hello
    timing: Option<Timing>,
    tunables: Option<serde_json::Map<String, serde_json::Value>>,
    // state
    tool: Option<Pose>,
    target: Option<Pose>,
    target_twist: Option<Twist>,
    jacobian: Option<[[f64; 7]; 6]>,
}

#[derive(Deserialize)]
struct Timing {
    servo_tick_s: f64,
}

fn rotation(r: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| r[i][j])
}

/// `R_target R_actual^T` as a rotation vector (the harness's `rotation_error`).
fn rotation_error(target: &Matrix3<f64>, actual: &Matrix3<f64>) -> Vector3<f64> {
    let d = target * actual.transpose();
    let axis = Vector3::new(d[(2, 1)] - d[(1, 2)], d[(0, 2)] - d[(2, 0)], d[(1, 0)] - d[(0, 1)]);
    let s = 0.5 * axis.norm();
    let angle = s.atan2(0.5 * (d.trace() - 1.0));
    if 2.0 * s < 1e-15 { Vector3::zeros() } else { axis * (angle / (2.0 * s)) }
}

fn main() {
    let hold = std::env::args().any(|a| a == "--hold");
    let stdin = std::io::stdin();
    let mut out = std::io::stdout().lock();
    let mut kp = 10.0;
    let mut line = String::new();
    let mut reader = stdin.lock();
    loop {
        line.clear();
        if reader.read_line(&mut line).expect("stdin") == 0 {
            return;
        }
        let mut message: Message = match serde_json::from_str(&line) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("rrc_client: cannot read {line:?}: {e}");
                std::process::exit(1);
            }
        };
        let kind = std::mem::take(&mut message.kind);
        let answer = match (kind.as_str(), message) {
            ("hello", Message { timing: Some(timing), tunables, .. }) => {
                let gain = tunables
                    .as_ref()
                    .and_then(|t| t.get("diffik_kp_per_s"))
                    .and_then(serde_json::Value::as_f64)
                    .unwrap_or(10.0);
                kp = gain.min(1.0 / timing.servo_tick_s);
                json!({"type": "ready", "name": "rrc_client", "version": "1", "mode": "servo"})
            }
            ("state", _) if hold => {
                json!({"type": "command", "qdot_rad_s": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]})
            }
            (
                "state",
                Message {
                    tool: Some(tool),
                    target: Some(target),
                    target_twist: Some(target_twist),
                    jacobian: Some(jacobian),
                    ..
                },
            ) => {
                let j = SMatrix::<f64, 6, 7>::from_fn(|r, c| jacobian[r][c]);
                let dp = Vector3::from(target.position_m) - Vector3::from(tool.position_m);
                let dr = rotation_error(&rotation(&target.rotation), &rotation(&tool.rotation));
                let v = Vector3::from(target_twist.linear_m_s) + dp * kp;
                let w = Vector3::from(target_twist.angular_rad_s) + dr * kp;
                let twist = Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z);
                let jjt = j * j.transpose();
                let qdot = match jjt.cholesky() {
                    Some(c) => j.transpose() * c.solve(&twist),
                    None => {
                        let msg = json!({"type": "error", "message": "singular Jacobian"});
                        writeln!(out, "{msg}").and_then(|()| out.flush()).expect("stdout");
                        std::process::exit(1);
                    }
                };
                json!({"type": "command", "qdot_rad_s": qdot.as_slice()})
            }
            ("end", _) => return,
            (kind, _) => {
                eprintln!("rrc_client: a `{kind}` message without the fields it needs: {line:?}");
                std::process::exit(1);
            }
        };
        writeln!(out, "{answer}").and_then(|()| out.flush()).expect("stdout");
    }
}
