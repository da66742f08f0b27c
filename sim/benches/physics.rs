//! The physics step as the harness uses it, for the comparison with MuJoCo.
//!
//! `cargo bench -p sim --bench physics` times one 1 ms step of every bundled robot with every
//! drive (ideal, impedance, velocity PI), without obstacles, with a frame near the arm and with
//! the same frame out of reach, on the built-in exercise (mid-range start, sinusoidal joint
//! velocity commands). It also writes `target/criterion/physics_scenes.json`: everything
//! `scripts/physics_bench.py` needs to build the same arms in MuJoCo (the inertials the
//! simulator uses, armature, joint damping and friction, limits, link capsules, obstacle parts,
//! drive gains, the start). `python3 scripts/physics_bench.py` runs this benchmark and MuJoCo
//! in one go and prints the ratio table of the README.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use planner::Model;
use robot::obstacles::Obstacle;
use serde_json::{Value, json};
use sim::exercise::{command_at as exercise, frame_in_reach, frame_out_of_reach, mid_range};
use sim::{DriveKind, Sim, SimParams};

const ROBOTS: [(&str, &str); 4] = [
    ("cp7", "cp7.urdf"),
    ("iiwa", "kuka_iiwa.urdf"),
    ("panda", "franka_panda.urdf"),
    ("xarm7", "xarm7.urdf"),
];

fn robot_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/robots")
}

fn drives() -> [(&'static str, SimParams); 3] {
    let base = SimParams::default();
    [
        ("ideal", base),
        ("impedance", SimParams { drive: DriveKind::Impedance, ..base }),
        ("velocity_pi", SimParams { drive: DriveKind::VelocityPi, ..base }),
    ]
}

fn layouts(model: &Model) -> [(&'static str, Vec<Obstacle>); 3] {
    [("free", Vec::new()), ("near", frame_in_reach(model)), ("far", frame_out_of_reach(model))]
}

fn vec3(v: &nalgebra::Vector3<f64>) -> Value {
    json!([v.x, v.y, v.z])
}

/// What MuJoCo needs to build the arm exactly as the simulator has it.
fn scene(name: &str, file: &str, model: &Model) -> Value {
    let params = SimParams { drive: DriveKind::Impedance, ..SimParams::default() };
    let sim = Sim::new(model, &[], params).expect("bundled robot builds");
    let chain = model.chain();
    let gains = sim.drive_gains();
    let joints: Vec<Value> = chain
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            json!({
                "name": j.name, "link": j.child.link,
                "lower_rad": j.limits.lower, "upper_rad": j.limits.upper,
                "effort_nm": j.limits.effort, "velocity_rad_s": j.limits.velocity,
                "damping_nm_s_rad": j.dynamics.damping, "friction_nm": j.dynamics.friction,
                "stiffness_nm_rad": gains.stiffness_nm_rad[i],
                "drive_damping_nm_s_rad": gains.damping_nm_s_rad[i],
                "velocity_gain_nm_s_rad": gains.velocity_gain_nm_s_rad[i],
                "integral_gain_nm_rad": gains.integral_gain_nm_rad[i],
            })
        })
        .collect();
    let bodies: Vec<Value> = sim
        .rigid_body_model()
        .inertials()
        .iter()
        .zip(&chain.joints)
        .map(|(b, j)| {
            let i = b.inertia_body;
            json!({
                "link": j.child.link, "mass_kg": b.mass_kg, "com_m": vec3(&b.com_body),
                "inertia_kg_m2": [i[(0, 0)], i[(1, 1)], i[(2, 2)], i[(0, 1)], i[(0, 2)], i[(1, 2)]],
            })
        })
        .collect();
    let capsules: Vec<Value> = chain
        .link_segments()
        .iter()
        .map(|s| json!({"link": chain.joints[s.body].child.link, "start_m": vec3(&s.start_body), "end_m": vec3(&s.end_body)}))
        .collect();
    let layouts: serde_json::Map<String, Value> = layouts(model)
        .into_iter()
        .map(|(label, obstacles)| {
            let parts: Vec<Value> = obstacles
                .iter()
                .flat_map(|o| o.parts.iter())
                .map(|p| {
                    json!({
                        "name": p.name, "centre_m": vec3(&p.centre),
                        "rotation": p.rotation.transpose().as_slice().to_vec(),
                        "half_extents_m": vec3(&p.half_extents),
                    })
                })
                .collect();
            (label.to_string(), Value::Array(parts))
        })
        .collect();
    let start = mid_range(model);
    json!({
        "robot": name,
        "urdf": robot_dir().join(file).canonicalize().expect("bundled URDF").display().to_string(),
        "dt_s": params.dt_s, "gravity_m_s2": 9.81, "armature_kg_m2": params.armature_kg_m2,
        "link_radius_m": model.link_radius_m(),
        "joints": joints, "bodies": bodies, "capsules": capsules, "layouts": layouts,
        "start_rad": start.as_slice().to_vec(),
        "command": "0.3 sin(2 pi (0.1 + 0.03 i) t) rad/s on joint i",
    })
}

fn benches(c: &mut Criterion) {
    let robots: Vec<(&str, &str, Model)> = ROBOTS
        .iter()
        .map(|(name, file)| {
            (*name, *file, planner::load_robot(&robot_dir().join(file)).expect("bundled robot"))
        })
        .collect();
    let scenes: Vec<Value> = robots.iter().map(|(name, file, model)| scene(name, file, model)).collect();
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/criterion");
    std::fs::create_dir_all(&dir).expect("target/criterion");
    std::fs::write(dir.join("physics_scenes.json"), serde_json::to_string_pretty(&scenes).expect("json"))
        .expect("write physics_scenes.json");

    let mut g = c.benchmark_group("physics_step");
    g.sample_size(20).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_millis(1500));
    for (name, _, model) in &robots {
        for (drive, params) in drives() {
            for (layout, obstacles) in layouts(model) {
                let mut cases = vec![(format!("{name}_{drive}_{layout}"), params)];
                // What leaving out the constraints that cannot act buys (iiwa).
                if *name == "iiwa" {
                    let everything = SimParams { skip_inactive: false, ..params };
                    cases.push((format!("{name}_{drive}_{layout}_everything_on"), everything));
                }
                for (label, params) in cases {
                    let mut sim = Sim::new(model, &obstacles, params).expect("bundled robot builds");
                    sim.set_joint_positions(&mid_range(model)).expect("finite start");
                    let mut k = 0u64;
                    g.bench_function(label, |b| {
                        b.iter(|| {
                            k += 1;
                            sim.command(&exercise(k as f64 * 1e-3)).expect("finite command");
                            sim.step().expect("stable step");
                            black_box(&sim);
                        })
                    });
                }
            }
        }
    }
    g.finish();
}

criterion_group!(physics, benches);
criterion_main!(physics);
