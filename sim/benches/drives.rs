//! Cost of a physics step per drive model, in one run: `cargo bench -p sim --bench drives`,
//! then `python3 scripts/bench_table.py` for the table with the ratios against `ideal`.
//!
//! Every step runs the drive tick (1 kHz at the default 1 ms physics step): the ideal drive
//! sets seven rapier motor targets, the torque drives compute the model's gravity torques and
//! apply seven joint torques, and `rate_limited` adds libfranka's filter.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use planner::Model;
use sim::exercise::{command_at as exercise, mid_range};
use sim::{DriveKind, Interface, Sim, SimParams};

fn load(file: &str) -> Model {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/robots").join(file);
    planner::load_robot(&path).unwrap()
}

fn benches(c: &mut Criterion) {
    let robots =
        [("cp7", load("cp7.urdf")), ("iiwa", load("kuka_iiwa.urdf")), ("panda", load("franka_panda.urdf"))];
    let base = SimParams::default();
    let drives = [
        ("ideal", base),
        ("impedance", SimParams { drive: DriveKind::Impedance, ..base }),
        ("velocity_pi", SimParams { drive: DriveKind::VelocityPi, ..base }),
        (
            "impedance_rate_limited",
            SimParams { drive: DriveKind::Impedance, interface: Interface::RateLimited, ..base },
        ),
    ];
    let mut g = c.benchmark_group("sim_drive");
    for (name, model) in &robots {
        for (label, params) in drives {
            let mut sim = Sim::new(model, &[], params).unwrap();
            sim.set_joint_positions(&mid_range(model)).unwrap();
            let mut k = 0u64;
            g.bench_function(format!("{name}_{label}"), |b| {
                b.iter(|| {
                    k += 1;
                    sim.command(&exercise(k as f64 * 1e-3)).unwrap();
                    sim.step().unwrap();
                    black_box(&sim);
                })
            });
        }
    }
    g.finish();
}

criterion_group!(drives, benches);
criterion_main!(drives);
