//! Physics steps per second against the accuracy they buy.
//!
//! `cargo bench -p sim --bench step` times one 1 ms step per robot, with and without a frame
//! obstacle, for several solver settings, and first measures each setting's velocity tracking
//! and 10 s open-loop drift on the built-in exercise (written to
//! `target/criterion/sim_tradeoff.md`, the README's trade-off table).

use std::fmt::Write as _;
use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use planner::Model;
use sim::exercise::{command_at as exercise, frame_in_reach as frame, mid_range};
use sim::{Sim, SimParams};

fn load(file: &str) -> Model {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/robots").join(file);
    planner::load_robot(&path).unwrap()
}

/// (velocity tracking error after 50 ms [rad/s], open-loop tip drift over 10 s [m]).
fn accuracy(model: &Model, params: SimParams) -> (f64, f64) {
    let mut sim = Sim::new(model, &[], params).unwrap();
    let mut q_int = mid_range(model);
    sim.set_joint_positions(&q_int).unwrap();
    let (mut track, mut drift) = (0.0f64, 0.0f64);
    for k in 0..10_000 {
        let t = k as f64 * params.dt_s;
        let cmd = exercise(t);
        sim.command(&cmd).unwrap();
        sim.step().unwrap();
        q_int += cmd * params.dt_s;
        if t >= 0.05 {
            track = track.max((sim.joint_state().1 - cmd).amax());
        }
        drift = drift.max((sim.tip_pose().translation.vector - model.fk(&q_int).translation.vector).norm());
    }
    (track, drift)
}

fn settings() -> Vec<(&'static str, SimParams)> {
    let base = SimParams::default();
    vec![
        ("pgs4", SimParams { pgs_iterations: 4, ..base }),
        ("pgs8", SimParams { pgs_iterations: 8, ..base }),
        ("pgs16", SimParams { pgs_iterations: 16, ..base }),
        ("pgs24_default", base),
        (
            "pgs1_iter4_no_armature",
            SimParams {
                pgs_iterations: 1,
                solver_iterations: 4,
                armature_kg_m2: 0.0,
                motor_damping: 1e4,
                ..base
            },
        ),
    ]
}

fn benches(c: &mut Criterion) {
    let robots =
        [("cp7", load("cp7.urdf")), ("iiwa", load("kuka_iiwa.urdf")), ("panda", load("franka_panda.urdf"))];
    let mut table = String::from(
        "| setting | robot | velocity error after 50 ms [rad/s] | 10 s open-loop drift [mm] | meets acceptance |\n| --- | --- | --- | --- | --- |\n",
    );
    for (label, params) in settings() {
        for (name, model) in &robots {
            let (track, drift) = accuracy(model, params);
            let ok = track < 1e-3 && drift < 1e-3;
            writeln!(
                table,
                "| {label} | {name} | {track:.1e} | {:.3} | {} |",
                drift * 1e3,
                if ok { "yes" } else { "no" }
            )
            .unwrap();
        }
    }
    eprintln!("{table}");
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/criterion");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("sim_tradeoff.md"), &table).unwrap();

    let mut g = c.benchmark_group("sim_step");
    for (label, params) in settings() {
        for (name, model) in &robots {
            for (layout, obstacles) in [("free", Vec::new()), ("frame", frame(model))] {
                let mut sim = Sim::new(model, &obstacles, params).unwrap();
                sim.set_joint_positions(&mid_range(model)).unwrap();
                let mut k = 0u64;
                g.bench_function(format!("{name}_{layout}_{label}"), |b| {
                    b.iter(|| {
                        k += 1;
                        sim.command(&exercise(k as f64 * 1e-3)).unwrap();
                        sim.step().unwrap();
                        black_box(&sim);
                    })
                });
            }
        }
    }
    g.finish();
}

criterion_group!(step, benches);
criterion_main!(step);
