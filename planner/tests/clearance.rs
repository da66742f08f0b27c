//! In-plane obstacle checks against exact 3D distances, section geometry, and `solve_clear`.

mod common;

use nalgebra::{Matrix3, Rotation3, Vector2, Vector3};
use parry3d_f64::math::Vector as V3;
use parry3d_f64::shape::Segment;
use planner::clearance::{ClearanceOptions, section};
use planner::{Branch, Kinematics, Model};
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, RngAlgorithm, RngSeed};
use rand::Rng;
use robot::obstacles::{FrameSpec, Obstacle, Part};

/// Exact 3D distance [m] between a link segment (the capsule's axis) and a part.
fn distance_3d(a: &Vector3<f64>, b: &Vector3<f64>, part: &Part) -> f64 {
    let (pose, cuboid) = part.parry();
    let seg = Segment::new(V3::new(a.x, a.y, a.z), V3::new(b.x, b.y, b.z));
    parry3d_f64::query::distance(&parry3d_f64::math::Pose::IDENTITY, &seg, &pose, &cuboid).unwrap().distance
}

fn frame_at(name: &str, centre: Vector3<f64>, rpy: [f64; 3]) -> Obstacle {
    FrameSpec {
        name: name.into(),
        centre_m: centre.into(),
        rpy_rad: rpy,
        outer_width_m: 0.5,
        outer_height_m: 0.4,
        bar_thickness_m: 0.05,
        depth_m: 0.06,
    }
    .build()
    .unwrap()
}

#[test]
fn in_plane_check_never_calls_a_penetrating_link_clear() {
    let safety = 0.02;
    for (seed, file) in common::ROBOTS.iter().enumerate() {
        let model = common::load(file);
        let r = model.link_radius_m();
        let h = r + safety;
        let mut rng = common::rng(500 + seed as u64);
        let mut ws = Kinematics::new(&model);
        let (mut penetrating, mut false_alarms, mut worst_excess) = (0usize, 0usize, 0.0f64);
        for n in 0..5000 {
            let q = common::random_q(&model, &mut rng);
            let kin = model.kinematics(&q, &mut ws).clone();
            // A frame near a random link point, in a random orientation.
            let links: Vec<(Vector3<f64>, Vector3<f64>)> =
                kin.plane_points.iter().flat_map(|p| p.windows(2).map(|w| (w[0], w[1]))).collect();
            let (a, b) = links[rng.random_range(0..links.len())];
            let on_link = a + (b - a) * rng.random_range(0.0..1.0);
            let jitter = Vector3::from_fn(|_, _| rng.random_range(-0.25..0.25));
            let rpy = [rng.random_range(-3.0..3.0), rng.random_range(-1.5..1.5), rng.random_range(-3.0..3.0)];
            let obstacle = frame_at("f", on_link + jitter, rpy);
            let report = model.check_clearance(&kin, std::slice::from_ref(&obstacle), safety);
            for part in &obstacle.parts {
                for (k, pts) in kin.plane_points.iter().enumerate() {
                    for (link, w) in pts.windows(2).enumerate() {
                        let d3 = distance_3d(&w[0], &w[1], part);
                        let in_plane = report
                            .pairs
                            .iter()
                            .find(|p| p.plane == k && p.link == link && p.obstacle == part.name)
                            .map_or(f64::INFINITY, |p| p.clearance_m);
                        if d3 < r {
                            penetrating += 1;
                            assert!(
                                in_plane < 0.0,
                                "{file} sample {n}: plane {k} link {link} penetrates {} by {:.4} m in 3D, \
                                 in-plane clearance {in_plane}",
                                part.name,
                                r - d3
                            );
                        }
                        if in_plane < 0.0 && d3 >= r {
                            false_alarms += 1;
                            // Conservative only within the safety distance plus the bevel bound.
                            worst_excess = worst_excess.max(d3 - r - safety);
                            assert!(
                                d3 - r < safety + 0.13 * h,
                                "{file} sample {n}: interference reported {:.4} m clear in 3D",
                                d3 - r
                            );
                        }
                    }
                }
            }
        }
        assert!(penetrating > 500, "{file}: the sample set must exercise penetration ({penetrating})");
        eprintln!(
            "{file}: {penetrating} penetrating pairs, {false_alarms} conservative reports (worst {worst_excess:.4} m past the safety distance)"
        );
    }
}

fn part_strategy() -> impl Strategy<Value = Part> {
    (
        prop::array::uniform3(-0.5f64..0.5),
        prop::array::uniform3(-3.1f64..3.1),
        prop::array::uniform3(0.01f64..0.3),
    )
        .prop_map(|(c, rpy, half)| {
            Part::new(
                "p".into(),
                Vector3::from(c),
                *Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).matrix(),
                Vector3::from(half),
            )
        })
}

fn plane_strategy() -> impl Strategy<Value = planner::Pose> {
    (prop::array::uniform3(-0.2f64..0.2), prop::array::uniform3(-3.1f64..3.1)).prop_map(|(o, rpy)| {
        planner::Pose::from_parts(
            Vector3::from(o).into(),
            Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]),
        )
    })
}

/// Signed distance of a point from the bevelled grown box: max over its 26 face planes,
/// recomputed here from the box itself (not from the part's cached planes).
fn polytope_excess(x: &Vector3<f64>, part: &Part, h: f64) -> f64 {
    let mut worst = f64::NEG_INFINITY;
    for dx in -1i32..=1 {
        for dy in -1i32..=1 {
            for dz in -1i32..=1 {
                if (dx, dy, dz) == (0, 0, 0) {
                    continue;
                }
                let m = Vector3::new(f64::from(dx), f64::from(dy), f64::from(dz)).normalize();
                let n = part.rotation * m;
                let b = n.dot(&part.centre) + m.abs().dot(&part.half_extents) + h;
                worst = worst.max(n.dot(x) - b);
            }
        }
    }
    worst
}

fn to_world(plane: &planner::Pose, p: &Vector2<f64>) -> Vector3<f64> {
    plane.transform_point(&Vector3::new(p.x, 0.0, p.y).into()).coords
}

fn box_distance(x: &Vector3<f64>, part: &Part) -> f64 {
    let local = part.rotation.transpose() * (x - part.centre);
    let outside = (local.abs() - part.half_extents).map(|v| v.max(0.0));
    outside.norm()
}

proptest! {
    #![proptest_config(Config {
        cases: 400,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(20261212),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct("tests/clearance.proptest-regressions"))),
        ..Config::default()
    })]

    #[test]
    fn section_vertices_lie_on_the_plane_and_the_grown_box(part in part_strategy(), plane in plane_strategy(), h in 0.0f64..0.1) {
        if let Some(poly) = section(&part, h, &plane) {
            prop_assert!(poly.len() >= 3);
            let normal: Vector3<f64> = plane.rotation * Vector3::y();
            for p in &poly {
                let x = to_world(&plane, p);
                prop_assert!((x - plane.translation.vector).dot(&normal).abs() < 1e-12);
                // On the surface of the bevelled grown box ...
                prop_assert!(polytope_excess(&x, &part, h).abs() < 1e-9, "excess {}", polytope_excess(&x, &part, h));
                // ... which lies between the exact rounded box and 1.128 h from the box.
                let d = box_distance(&x, &part);
                prop_assert!(d >= h - 1e-9 && d <= 1.129 * h + 1e-9, "distance {d} for h {h}");
            }
        }
    }

    #[test]
    fn section_area_matches_monte_carlo(part in part_strategy(), plane in plane_strategy(), h in 0.0f64..0.1, seed in 0u64..1000) {
        if let Some(poly) = section(&part, h, &plane) {
            let area = 0.5 * poly.iter().zip(poly.iter().cycle().skip(1)).map(|(a, b)| a.x * b.y - b.x * a.y).sum::<f64>();
            prop_assert!(area > 0.0, "counter-clockwise");
            let (lo, hi) = poly.iter().fold((Vector2::repeat(f64::INFINITY), Vector2::repeat(f64::NEG_INFINITY)), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
            let bbox = (hi - lo).product();
            let mut rng = common::rng(seed);
            let n = 4000;
            let inside = (0..n).filter(|_| {
                let p = Vector2::new(rng.random_range(lo.x..=hi.x), rng.random_range(lo.y..=hi.y));
                polytope_excess(&to_world(&plane, &p), &part, h) <= 0.0
            }).count();
            let estimate = bbox * inside as f64 / n as f64;
            let frac = inside as f64 / n as f64;
            let sigma = bbox * (frac * (1.0 - frac) / n as f64).sqrt();
            prop_assert!((estimate - area).abs() <= 4.0 * sigma + 1e-9 * bbox, "area {area} vs Monte-Carlo {estimate} +- {sigma}");
        }
    }
}

/// cp7 reaching forwards with psi = 0; a frame whose bottom bar crosses the J4-J5 link there,
/// in the arm's plane: only a change of psi (which swings that link out of the plane) clears it.
fn blocked_cp7() -> (Model, planner::Pose, Vec<Obstacle>, Branch) {
    let model = common::load("cp7.urdf");
    let q0 = planner::JointVector::from_row_slice(&[0.2, 0.5, 1.1, 0.0, 0.3, 0.9, 0.1]);
    let pose = model.fk(&q0);
    let mut ws = Kinematics::new(&model);
    let kin = model.kinematics(&q0, &mut ws);
    let (j4, j5) = (kin.joint_points[3], kin.joint_points[4]);
    let along = (j5 - j4).normalize();
    let normal = kin.plane_frames[0].rotation * Vector3::y();
    let bar = along.cross(&normal).normalize();
    let r = Matrix3::from_columns(&[bar, along, bar.cross(&along)]);
    let rpy = Rotation3::from_matrix_unchecked(r).euler_angles();
    let centre = (j4 + j5) * 0.5 + along * (0.2 - 0.025);
    let obstacles = vec![frame_at("window", centre, [rpy.0, rpy.1, rpy.2])];
    let branch = model
        .ik_branches(&pose, 0.0)
        .unwrap()
        .into_iter()
        .find(|(_, r)| r.as_ref().is_ok_and(|s| (s - q0).amax() < 1e-9))
        .unwrap()
        .0;
    (model, pose, obstacles, branch)
}

fn clear_in_3d(model: &Model, q: &planner::JointVector, obstacles: &[Obstacle]) -> f64 {
    let mut ws = Kinematics::new(model);
    let kin = model.kinematics(q, &mut ws);
    let mut worst = f64::INFINITY;
    for pts in &kin.plane_points {
        for w in pts.windows(2) {
            for part in obstacles.iter().flat_map(|o| o.parts.iter()) {
                worst = worst.min(distance_3d(&w[0], &w[1], part) - model.link_radius_m());
            }
        }
    }
    worst
}

#[test]
fn solve_clear_finds_the_nearest_clear_psi() {
    let (model, pose, obstacles, branch) = blocked_cp7();
    let options = ClearanceOptions::default();
    let q0 = model.ik(&pose, 0.0, branch).unwrap();
    assert!(clear_in_3d(&model, &q0, &obstacles) < 0.0, "psi = 0 must collide");
    let cleared = model.solve_clear(&pose, 0.0, branch, &obstacles, &options).unwrap();
    assert!(clear_in_3d(&model, &cleared.q, &obstacles) >= 0.0, "the result must be clear in 3D");
    let (dm, drad) = robot::math::pose_distance(&model.fk(&cleared.q), &pose);
    assert!(dm < 1e-9 && drad < 1e-9);
    assert!(cleared.report.min_clearance_m() >= options.margin_m);
    // No clear psi on a fine grid is nearer than the one found (up to the bisection tolerance).
    let mut ws = Kinematics::new(&model);
    let found = cleared.psi.abs();
    let mut k = 0;
    loop {
        let psi = k as f64 * 1e-3;
        if psi > found - options.tolerance_rad {
            break;
        }
        for s in [psi, -psi] {
            if let Ok(q) = model.ik(&pose, s, branch) {
                let report = model.check_clearance(
                    model.kinematics(&q, &mut ws),
                    &obstacles,
                    options.safety_distance_m,
                );
                assert!(
                    report.min_clearance_m() < options.margin_m,
                    "psi = {s} is clear, nearer than {}",
                    cleared.psi
                );
            }
        }
        k += 1;
    }
    eprintln!("solve_clear: psi 0 -> {:.5} rad", cleared.psi);
}

#[test]
fn unclearable_layouts_name_the_obstacle_and_plane() {
    let (model, pose, _, branch) = blocked_cp7();
    // A box swallowing the whole elbow region: no psi clears it.
    let q0 = model.ik(&pose, 0.0, branch).unwrap();
    let mut ws = Kinematics::new(&model);
    let elbow = model.kinematics(&q0, &mut ws).joint_points[2];
    let blob = robot::obstacles::BoxSpec {
        name: "blob".into(),
        centre_m: elbow.into(),
        size_m: [0.5, 0.5, 0.5],
        rpy_rad: [0.0; 3],
    }
    .build()
    .unwrap();
    let err = model.solve_clear(&pose, 0.0, branch, &[blob], &ClearanceOptions::default()).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, planner::Error::Blocked { .. }), "{msg}");
    assert!(msg.contains("blob") && msg.contains("plane P"), "{msg}");
}
