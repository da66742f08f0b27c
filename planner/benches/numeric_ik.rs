//! The numerical IK (for arms without the closed form) against the closed form on the iiwa,
//! in one run: success rate on 10,000 random reachable poses (printed first), then the time per
//! solve of the closed form, the numerical solver from a cold start, and the numerical solver
//! tracking (seeded 0.01 rad away, as the methods call it).
//!
//! `cargo bench -p planner --bench numeric_ik`

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use planner::{Branch, JointVector, Model, Pose};
use rand::{Rng, SeedableRng};
use robot::math::pose_distance;

const POSES: usize = 10_000;

struct Case {
    closed: Model,
    numeric: Model,
    qs: Vec<JointVector>,
    poses: Vec<Pose>,
    branches: Vec<Branch>,
    /// The closed form's own label of the branch that reproduces q.
    closed_branches: Vec<Branch>,
}

fn case() -> Case {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/robots/kuka_iiwa.urdf");
    let closed = planner::load_robot(&path).unwrap();
    let numeric = planner::load_robot(&path).unwrap().with_numerical_ik();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(42);
    let p = closed.redundancy_joint();
    let (mut qs, mut poses, mut branches, mut closed_branches) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    while qs.len() < POSES {
        let q = JointVector::from_fn(|i, _| {
            let l = closed.limits(i);
            rng.random_range(l.lower..=l.upper)
        });
        let pose = closed.fk(&q);
        let label = closed
            .ik_branches(&pose, q[p])
            .unwrap()
            .into_iter()
            .find(|(_, r)| r.as_ref().is_ok_and(|s| (s - q).amax() < 1e-6))
            .map_or(Branch::ALL[0], |(b, _)| b);
        closed_branches.push(label);
        poses.push(pose);
        branches.push(numeric.branch_of(&q));
        qs.push(q);
    }
    Case { closed, numeric, qs, poses, branches, closed_branches }
}

fn success(model: &Model, c: &Case, tracking: bool) -> (usize, f64) {
    let p = model.redundancy_joint();
    let mut ok = 0;
    let mut worst = 0.0f64;
    let labels =
        if model.ik_kind() == planner::IkKind::ClosedForm { &c.closed_branches } else { &c.branches };
    for ((q, pose), b) in c.qs.iter().zip(&c.poses).zip(labels) {
        let r = if tracking {
            model.ik_near(pose, q[p], *b, &q.map(|v| v + 0.01))
        } else {
            model.ik(pose, q[p], *b)
        };
        if let Ok(s) = r {
            let (dp, dr) = pose_distance(&model.fk(&s), pose);
            if dp.max(dr) < 1e-9 {
                ok += 1;
            }
            worst = worst.max(dp.max(dr));
        }
    }
    (ok, worst)
}

fn bench(cr: &mut Criterion) {
    let c = case();
    for (name, model, tracking) in [
        ("closed-form", &c.closed, false),
        ("numerical cold", &c.numeric, false),
        ("numerical tracking", &c.numeric, true),
    ] {
        let (ok, worst) = success(model, &c, tracking);
        println!(
            "iiwa {name}: {ok}/{POSES} poses reproduced to 1e-9 ({:.2}%), worst {worst:.1e}",
            100.0 * ok as f64 / POSES as f64
        );
    }
    let p = c.closed.redundancy_joint();
    let mut group = cr.benchmark_group("iiwa_ik_per_solve");
    let n = 200;
    group.bench_function("closed_form", |b| {
        b.iter(|| {
            for k in 0..n {
                let _ = black_box(c.closed.ik(&c.poses[k], c.qs[k][p], c.closed_branches[k]));
            }
        })
    });
    group.bench_function("numerical_cold", |b| {
        b.iter(|| {
            for k in 0..n {
                let _ = black_box(c.numeric.ik(&c.poses[k], c.qs[k][p], c.branches[k]));
            }
        })
    });
    group.bench_function("numerical_tracking", |b| {
        b.iter(|| {
            for k in 0..n {
                let near = c.qs[k].map(|v| v + 0.01);
                let _ = black_box(c.numeric.ik_near(&c.poses[k], c.qs[k][p], c.branches[k], &near));
            }
        })
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
