//! Closed-form IK against the `k` crate's numerical (Jacobian, SVD) IK on the same poses.
//!
//! `cargo bench -p planner --bench ik`; `python3 scripts/bench_table.py` turns criterion's
//! estimates into the README table. Success rates are printed before the timings.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use k::InverseKinematicsSolver;
use planner::{Branch, JointVector, Model, Pose};
use rand::{Rng, SeedableRng};
use robot::math::pose_distance;

const POSES: usize = 1000;
const TOL: f64 = 1e-9;

struct Case {
    name: &'static str,
    model: Model,
    qs: Vec<JointVector>,
    poses: Vec<Pose>,
    branches: Vec<Branch>,
    arm: k::SerialChain<f64>,
}

fn case(name: &'static str, file: &str) -> Case {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/robots").join(file);
    let model = planner::load_robot(&path).unwrap();
    let chain = k::Chain::<f64>::from_urdf_file(&path).unwrap();
    let arm = k::SerialChain::from_end(chain.find_link(&model.chain().tip_link).unwrap());
    let mut rng = rand_pcg::Pcg64::seed_from_u64(42);
    let p = model.redundancy_joint();
    let (mut qs, mut poses, mut branches) = (Vec::new(), Vec::new(), Vec::new());
    while qs.len() < POSES {
        let q = JointVector::from_fn(|i, _| {
            let l = model.limits(i);
            rng.random_range(l.lower..=l.upper)
        });
        let pose = model.fk(&q);
        let found = model
            .ik_branches(&pose, q[p])
            .unwrap()
            .into_iter()
            .find(|(_, r)| r.as_ref().is_ok_and(|s| (s - q).amax() < 1e-8));
        let Some((b, _)) = found else { continue };
        qs.push(q);
        poses.push(pose);
        branches.push(b);
    }
    Case { name, model, qs, poses, branches, arm }
}

fn k_pose(p: &Pose) -> k::Isometry3<f64> {
    let t = p.translation.vector;
    let r = p.rotation.matrix();
    let m = k::nalgebra::Matrix3::from_fn(|i, j| r[(i, j)]);
    k::Isometry3::from_parts(
        k::Translation3::new(t.x, t.y, t.z),
        k::UnitQuaternion::from_rotation_matrix(&k::nalgebra::Rotation3::from_matrix_unchecked(m)),
    )
}

fn mid_range(model: &Model) -> Vec<f64> {
    (0..planner::DOF).map(|i| 0.5 * (model.limits(i).lower + model.limits(i).upper)).collect()
}

fn k_solver() -> k::JacobianIkSolver<f64> {
    k::JacobianIkSolver::new(TOL, TOL, 1.0, 100)
}

fn report_success(c: &Case) {
    let p = c.model.redundancy_joint();
    let ours = c
        .poses
        .iter()
        .zip(&c.qs)
        .filter(|(pose, q)| {
            c.model.ik_all(pose, q[p]).unwrap().iter().any(|s| {
                let (dm, dr) = pose_distance(&c.model.fk(&s.q), pose);
                dm <= TOL && dr <= TOL
            })
        })
        .count();
    let solver = k_solver();
    let seed = mid_range(&c.model);
    let theirs = c
        .poses
        .iter()
        .filter(|pose| {
            c.arm.set_joint_positions_clamped(&seed);
            solver.solve(&c.arm, &k_pose(pose)).is_ok()
        })
        .count();
    eprintln!(
        "success {}: closed form {ours}/{POSES}, k JacobianIkSolver (seed mid-range, tol {TOL:e}) {theirs}/{POSES}",
        c.name
    );
}

fn benches(cr: &mut Criterion) {
    let cases = [case("cp7", "cp7.urdf"), case("iiwa", "kuka_iiwa.urdf"), case("panda", "franka_panda.urdf")];
    for c in &cases {
        report_success(c);
    }
    let mut g = cr.benchmark_group("ik_closed_form");
    for c in &cases {
        let p = c.model.redundancy_joint();
        let mut i = 0;
        g.bench_function(c.name, |b| {
            b.iter(|| {
                i = (i + 1) % POSES;
                black_box(c.model.ik(&c.poses[i], c.qs[i][p], c.branches[i]))
            })
        });
    }
    g.finish();
    let mut g = cr.benchmark_group("ik_all_branches");
    for c in &cases {
        let p = c.model.redundancy_joint();
        let mut i = 0;
        g.bench_function(c.name, |b| {
            b.iter(|| {
                i = (i + 1) % POSES;
                black_box(c.model.ik_branches(&c.poses[i], c.qs[i][p]))
            })
        });
    }
    g.finish();
    let mut g = cr.benchmark_group("fk");
    for c in &cases {
        let mut i = 0;
        g.bench_function(c.name, |b| {
            b.iter(|| {
                i = (i + 1) % POSES;
                black_box(c.model.fk(&c.qs[i]))
            })
        });
    }
    g.finish();
    let mut g = cr.benchmark_group("ik_k_numerical");
    g.sample_size(20);
    for c in &cases {
        let solver = k_solver();
        let seed = mid_range(&c.model);
        let targets: Vec<_> = c.poses.iter().map(k_pose).collect();
        let mut i = 0;
        g.bench_function(c.name, |b| {
            b.iter(|| {
                i = (i + 1) % POSES;
                c.arm.set_joint_positions_clamped(&seed);
                black_box(solver.solve(&c.arm, &targets[i]).is_ok())
            })
        });
    }
    g.finish();
}

criterion_group!(ik, benches);
criterion_main!(ik);
