//! The robot's collision geometry (robot::geometry) on the bundled Panda: its meshes found
//! through the settings' package folder, the hand moving with the tip, the allowed pairs, and
//! distances that agree with an independent placement. The check against coal is
//! `scripts/geometry_check.py` (in CI).

use std::path::{Path, PathBuf};

use planner::{JointVector, Model};
use robot::geometry::{Anchor, GeometryOptions, RobotGeometry};
use robot::obstacles::{BoxSpec, Obstacle};

fn robots() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/robots")
}

fn panda() -> (Model, RobotGeometry) {
    let urdf = robots().join("franka_panda.urdf");
    let model = planner::load_robot(&urdf).expect("panda loads");
    let geometry =
        RobotGeometry::load(&urdf, model.chain(), &GeometryOptions::default()).expect("panda geometry");
    (model, geometry)
}

#[test]
fn the_panda_hand_and_fingers_move_with_the_tip_and_link0_stays() {
    let (model, g) = panda();
    let anchor = |l: &str| g.link(l).unwrap_or_else(|| panic!("{l} has shapes")).anchor;
    assert_eq!(anchor("panda_link0"), Anchor::Base);
    for l in ["panda_hand", "panda_leftfinger", "panda_rightfinger"] {
        assert_eq!(anchor(l), Anchor::Body(6), "{l}");
    }
    assert_eq!(g.mesh_files().len(), 10);
    // The hand's frame is panda_link8's turned about z (panda_hand_joint): placed from the
    // URDF tree on the chain's last body, its origin is the tip the planner's FK gives.
    let q = JointVector::from_column_slice(&[0.3, -0.4, 0.2, -2.0, 0.1, 1.6, 0.7]);
    let bodies = model.chain().body_poses(&q);
    let hand = bodies[6] * g.link("panda_hand").expect("hand").anchor_from_link;
    let tip = model.fk(&q);
    assert!((hand.translation.vector - tip.translation.vector).norm() < 1e-12);
    assert!((hand.rotation.matrix().column(2) - tip.rotation.matrix().column(2)).norm() < 1e-12);
    // The allowed pairs include every joint's neighbours and never a pair that can touch at q.
    assert!(g.allowed.contains("panda_link3", "panda_link4"));
    assert!(g.allowed.contains("panda_hand", "panda_leftfinger"));
    assert!(
        g.self_pairs().any(|p| p == ("panda_link1", "panda_link7") || p == ("panda_link1", "panda_hand"))
    );
}

#[test]
fn a_box_around_the_hand_is_a_contact_of_the_hand_and_a_far_box_is_not() {
    let (model, g) = panda();
    let q = JointVector::from_column_slice(&[0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8]);
    let tip = model.fk(&q).translation.vector;
    // 8 cm beyond the flange along its z axis, where the hand is and the capsules are not.
    let hand = model.fk(&q) * nalgebra::Point3::new(0.0, 0.0, 0.08);
    let boxed = |centre: [f64; 3]| -> Obstacle {
        BoxSpec { name: "b".into(), centre_m: centre, size_m: [0.04; 3], rpy_rad: [0.0; 3] }
            .build()
            .expect("a box")
    };
    let near = [boxed([hand.x, hand.y, hand.z])];
    let v = g.verdict(model.chain(), &q, &near);
    assert!(v.contacts > 0, "the hand is inside the box: {v:?}");
    let nearest = v.nearest.as_ref().map(|(l, _)| l.as_str());
    assert!(matches!(nearest, Some("panda_hand" | "panda_leftfinger" | "panda_rightfinger")), "{v:?}");
    let far = [boxed([tip.x + 1.0, tip.y, tip.z])];
    let v = g.verdict(model.chain(), &q, &far);
    assert_eq!(v.contacts, 0);
    // The verdict's pruned minimum is the exact minimum over every pair.
    let d = g.distances(model.chain(), &q, &far);
    let exact = d.obstacles.iter().map(|e| e.2).fold(f64::INFINITY, f64::min);
    assert_eq!(v.min_distance_m, exact);
    assert!(exact > 0.3 && exact < 1.0, "{exact}");
}

#[test]
fn a_mesh_that_is_not_found_names_the_link_the_file_and_the_folders() {
    let urdf = robots().join("franka_panda.urdf");
    let model = planner::load_robot(&urdf).expect("panda loads");
    // A settings file without the package folder: the package cannot be found.
    let dir = std::env::temp_dir().join(format!("geometry-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let settings = dir.join("bare.toml");
    std::fs::write(&settings, "tip_link = \"panda_link8\"\n").unwrap();
    let options = GeometryOptions {
        package_paths: vec![dir.join("nowhere")],
        settings_file: Some(settings),
        ..GeometryOptions::default()
    };
    let e = RobotGeometry::load(&urdf, model.chain(), &options).expect_err("no package folder").to_string();
    assert!(e.contains("link panda_link0"), "{e}");
    assert!(
        e.contains("package://example-robot-data/robots/panda_description/meshes/collision/link0.stl"),
        "{e}"
    );
    assert!(
        e.contains("nowhere/example-robot-data/robots/panda_description/meshes/collision/link0.stl"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `state.proximity`'s pairs (`RobotGeometry::proximity`) are the verdict's distances of the
/// pairs nearer than the range, with nearest points on the link whose distance to the obstacle
/// is that distance, at random configurations of the Panda beside a box.
#[test]
fn proximity_lists_the_verdicts_near_pairs_with_their_nearest_points() {
    let (model, g) = panda();
    let obstacles = [BoxSpec {
        name: "b".into(),
        centre_m: [0.45, 0.1, 0.35],
        size_m: [0.2, 0.1, 0.3],
        rpy_rad: [0.0, 0.0, 0.4],
    }
    .build()
    .expect("a box")];
    let (pose, cuboid) = obstacles[0].parts[0].parry();
    let mut placed = Default::default();
    let mut state: u64 = 7;
    let mut listed = 0;
    for _ in 0..200 {
        let q = JointVector::from_iterator(model.joints().iter().map(|j| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let u = (state >> 11) as f64 / (1u64 << 53) as f64;
            j.limits.lower + u * (j.limits.upper - j.limits.lower)
        }));
        let within = 0.1;
        let near = g.proximity(model.chain(), &q, &obstacles, within, &mut placed);
        let all = g.distances(model.chain(), &q, &obstacles);
        let expected: Vec<(&str, &str, f64)> = all
            .obstacles
            .iter()
            .filter(|d| d.2 < within)
            .map(|(l, o, d)| (l.as_str(), o.as_str(), *d))
            .collect();
        assert_eq!(near.len(), expected.len(), "the same pairs at {q:?}");
        for (n, (link, obstacle, d)) in near.iter().zip(&expected) {
            assert_eq!((g.links[n.link].name.as_str(), n.obstacle.as_str()), (*link, *obstacle));
            assert!((n.distance_m - d).abs() < 1e-9, "{link}-{obstacle}: {} vs {d}", n.distance_m);
            if n.distance_m > 1e-6 && n.obstacle == "b" {
                // The nearest point is that far from the box, and the normal points at it.
                let p = parry3d_f64::math::Vector::new(n.point_m.x, n.point_m.y, n.point_m.z);
                let to_box = parry3d_f64::query::PointQuery::distance_to_point(&cuboid, &pose, p, true);
                assert!((to_box - n.distance_m).abs() < 1e-6, "{link}: {to_box} vs {}", n.distance_m);
                assert!((n.normal.norm() - 1.0).abs() < 1e-9);
            }
        }
        listed += near.len();
    }
    assert!(listed > 20, "the box is near the arm often enough to test: {listed} pairs");
}
