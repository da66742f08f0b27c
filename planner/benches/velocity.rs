//! Velocity distribution against an SVD pseudo-inverse, and `solve_clear` on a frame layout.
//!
//! `cargo bench -p planner --bench velocity`

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Matrix3, Rotation3, Vector3, Vector6};
use planner::clearance::ClearanceOptions;
use planner::velocity::DistributeOptions;
use planner::{Branch, JointVector, Kinematics, Model, Pose};
use rand::{Rng, SeedableRng};
use robot::obstacles::{FrameSpec, Obstacle};

fn load(file: &str) -> Model {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/robots").join(file);
    planner::load_robot(&path).unwrap()
}

/// Where a window's bar crosses the arm: the link between two joint centres, the fraction
/// along it, and the plane whose normal the bar is perpendicular to.
struct Crossing {
    from: usize,
    to: usize,
    fraction: f64,
    plane: usize,
}

/// A window whose bar crosses a link at `q0` so that psi must change to clear it.
fn blocked(model: &Model, q0: &JointVector, at: &Crossing) -> (Pose, Vec<Obstacle>, Branch) {
    let pose = model.fk(q0);
    let mut ws = Kinematics::new(model);
    let kin = model.kinematics(q0, &mut ws);
    let (a, b) = (kin.joint_points[at.from], kin.joint_points[at.to]);
    let along = (b - a).normalize();
    let normal = kin.plane_frames[at.plane].rotation * Vector3::y();
    let bar = along.cross(&normal).normalize();
    let r = Matrix3::from_columns(&[bar, along, bar.cross(&along)]);
    let rpy = Rotation3::from_matrix_unchecked(r).euler_angles();
    let centre = a + (b - a) * at.fraction + along * (0.2 - 0.025);
    let frame = FrameSpec {
        name: "window".into(),
        centre_m: centre.into(),
        rpy_rad: [rpy.0, rpy.1, rpy.2],
        outer_width_m: 0.5,
        outer_height_m: 0.4,
        bar_thickness_m: 0.05,
        depth_m: 0.06,
    };
    let p = model.redundancy_joint();
    let branch = model
        .ik_branches(&pose, q0[p])
        .unwrap()
        .into_iter()
        .find(|(_, r)| r.as_ref().is_ok_and(|s| (s - q0).amax() < 1e-8))
        .unwrap()
        .0;
    (pose, vec![frame.build().unwrap()], branch)
}

fn benches(c: &mut Criterion) {
    let robots = [
        (
            "cp7",
            load("cp7.urdf"),
            [0.2, 0.5, 1.1, 0.0, 0.3, 0.9, 0.1],
            Crossing { from: 3, to: 4, fraction: 0.5, plane: 0 },
        ),
        (
            "iiwa",
            load("kuka_iiwa.urdf"),
            [0.2, 0.6, 0.3, -1.2, 0.3, 0.9, 0.1],
            Crossing { from: 2, to: 3, fraction: 0.8, plane: 0 },
        ),
        (
            "panda",
            load("franka_panda.urdf"),
            [0.2, 0.3, 0.1, -1.8, 0.2, 1.6, 0.4],
            Crossing { from: 1, to: 3, fraction: 0.8, plane: 0 },
        ),
    ];
    let mut g = c.benchmark_group("distribute");
    for (name, model, _, _) in &robots {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(9);
        let cases: Vec<(JointVector, Vector6<f64>)> = (0..256)
            .map(|_| {
                let q = JointVector::from_fn(|i, _| {
                    let l = model.limits(i);
                    rng.random_range(l.lower..=l.upper)
                });
                (q, Vector6::from_fn(|_, _| rng.random_range(-0.1..0.1)))
            })
            .collect();
        let options = DistributeOptions::default();
        let mut i = 0;
        g.bench_function(format!("{name}/configuration_planes"), |b| {
            b.iter(|| {
                i = (i + 1) % cases.len();
                black_box(model.distribute(&cases[i].0, &cases[i].1, 0.1, &options))
            })
        });
        let mut i = 0;
        g.bench_function(format!("{name}/svd_pseudo_inverse"), |b| {
            b.iter(|| {
                i = (i + 1) % cases.len();
                let j = model.jacobian(&cases[i].0);
                black_box(j.svd(true, true).solve(&cases[i].1, 1e-9))
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("solve_clear");
    let options = ClearanceOptions::default();
    for (name, model, q0, crossing) in &robots {
        let q0 = JointVector::from_row_slice(q0);
        let (pose, obstacles, branch) = blocked(model, &q0, crossing);
        let psi0 = q0[model.redundancy_joint()];
        let first = model.solve_clear(&pose, psi0, branch, &obstacles, &options);
        match &first {
            Ok(c) => eprintln!("solve_clear {name}: psi {psi0:.3} -> {:.4} rad", c.psi),
            Err(e) => eprintln!("solve_clear {name}: {e}"),
        }
        g.bench_function(format!("{name}/blocked_start"), |b| {
            b.iter(|| black_box(model.solve_clear(&pose, psi0, branch, &obstacles, &options)))
        });
        if let Ok(cleared) = first {
            g.bench_function(format!("{name}/already_clear"), |b| {
                b.iter(|| black_box(model.solve_clear(&pose, cleared.psi, branch, &obstacles, &options)))
            });
        }
    }
    g.finish();
}

criterion_group!(velocity, benches);
criterion_main!(velocity);
