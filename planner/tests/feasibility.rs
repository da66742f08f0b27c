//! Issue 33: the (t, psi) feasibility map. Against brute-force IK at random (t, psi) on a
//! closed-form arm with the paper's frame and on an arm of our own with shoulder, elbow and
//! wrist offsets (numerical IK); the start chosen for the whole turn where the start chosen
//! at P1 alone leaves a joint's limit later; a truly infeasible layout whose reason names the
//! obstacle; a pinned start whose band does not run around refused with where and why.

mod common;

use nalgebra::Vector3;
use planner::feasibility::{Cell, FeasibilityMap};
use planner::methods::{MethodSettings, Task};
use planner::path::{Circle, Path, ToolAxis};
use planner::{Branch, Kinematics, Model};
use rand::Rng;
use robot::obstacles::{BoxSpec, FrameSpec, Obstacle};

fn o7() -> Model {
    planner::load_robot(
        &std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../harness/tests/robots/o7.urdf"),
    )
    .unwrap()
}

fn o7_circle() -> Path {
    Circle::about(Vector3::new(0.6, 0.0, 0.05), 0.1, Vector3::new(0.0, 0.0, 1.0), 0.0, 0.01, ToolAxis::Normal)
        .unwrap()
        .into()
}

fn o7_box() -> Vec<Obstacle> {
    vec![
        BoxSpec { name: "box".into(), centre_m: [0.33, 0.12, 0.40], size_m: [0.1; 3], rpy_rad: [0.0; 3] }
            .build()
            .unwrap(),
    ]
}

fn paper_circle() -> Path {
    Circle::through(
        Vector3::new(0.6470142500145333, 0.0, 0.32574643749636667),
        Vector3::new(0.4994646902069464, 0.08619785339595142, 0.35401404210866827),
        Vector3::new(0.5035210597785205, -0.08619785339595137, 0.370239520394965),
        0.01,
        ToolAxis::Normal,
    )
    .unwrap()
    .into()
}

fn frame(centre: [f64; 3], rpy: [f64; 3], width: f64, height: f64, bar: f64, depth: f64) -> Obstacle {
    FrameSpec {
        name: "frame".into(),
        centre_m: centre,
        rpy_rad: rpy,
        outer_width_m: width,
        outer_height_m: height,
        bar_thickness_m: bar,
        depth_m: depth,
    }
    .build()
    .unwrap()
}

fn task<'a>(model: &'a Model, path: &'a Path, obstacles: &'a [Obstacle]) -> Task<'a> {
    Task { model, path, obstacles, teaching_points: 8, start_psi_rad: None, map: None }
}

/// What the map's definition says of (t, psi) on `branch`, evaluated directly: IK with every
/// joint `LIMIT_MARGIN_RAD` inside its limits and every link clear by the safety distance.
fn brute_force(model: &Model, t: &Task<'_>, time: f64, psi: f64, branch: Branch) -> bool {
    let settings = MethodSettings::default();
    let options = settings.clearance();
    let Ok(q) = model.ik(&t.path.sample(time).pose, psi, branch) else { return false };
    if model.limit_margin(&q) < planner::feasibility::LIMIT_MARGIN_RAD {
        return false;
    }
    let mut ws = Kinematics::new(model);
    t.obstacles.is_empty()
        || model.is_clear(
            model.kinematics(&q, &mut ws),
            t.obstacles,
            options.safety_distance_m,
            options.margin_m,
        )
}

/// At random (t, psi), the map's nearest cell against the brute force: they agree wherever the
/// cell and its eight neighbours agree with each other (away from a boundary, which the grid
/// resolves to one step); returns (checked, disagreements).
fn against_brute_force(model: &Model, t: &Task<'_>, samples: usize, seed: u64) -> (usize, usize) {
    let settings = MethodSettings::default();
    let options = settings.clearance();
    let map = FeasibilityMap::build_full(&t.problem(), options.safety_distance_m, options.margin_m);
    let mut rng = common::rng(seed);
    let (mut checked, mut wrong) = (0, 0);
    let branches = map.startable();
    assert!(!branches.is_empty());
    for _ in 0..samples {
        let branch = branches[rng.random_range(0..branches.len())];
        let time = rng.random_range(0.0..map.duration_s);
        let psi = rng.random_range(map.psi_rad[0]..map.psi_rad[map.psi_rad.len() - 1]);
        let k = map.time_index_after(time).min(map.times_s.len() - 1);
        let k = if k > 0 && (map.times_s[k] - time) > (time - map.times_s[k - 1]) { k - 1 } else { k };
        let j = map.psi_index(psi);
        let here = map.cell(branch, k, j) == Cell::Feasible;
        let (nk, nj) = (map.times_s.len() as i64, map.psi_rad.len() as i64);
        let interior = (-1..=1).all(|dk: i64| {
            (-1..=1).all(|dj: i64| {
                let (a, b) = (k as i64 + dk, j as i64 + dj);
                !(0..nk).contains(&a)
                    || !(0..nj).contains(&b)
                    || (map.cell(branch, a as usize, b as usize) == Cell::Feasible) == here
            })
        });
        if !interior {
            continue;
        }
        checked += 1;
        if brute_force(model, t, time, psi, branch) != here {
            wrong += 1;
            eprintln!(
                "disagreement at t = {time:.3} s (instant {:.3}), psi = {psi:.4} (sample {:.4}), {branch}: map {:?}",
                map.times_s[k],
                map.psi_rad[j],
                map.cell(branch, k, j)
            );
        }
    }
    (checked, wrong)
}

#[test]
fn the_map_agrees_with_brute_force_ik_away_from_its_boundaries() {
    let cp7 = common::load("cp7.urdf");
    let path = paper_circle();
    let frame = vec![frame(
        [0.5143383078907675, -0.021016250986559043, 0.46173579846871854],
        [-0.2701000872578433, 1.2999730462836883, -2.90696311293128],
        0.6,
        0.5,
        0.06,
        0.08,
    )];
    let (checked, wrong) = against_brute_force(&cp7, &task(&cp7, &path, &frame), 3000, 3);
    eprintln!("cp7 with the frame: {wrong} of {checked} interior samples disagree");
    // What the grid can miss: a feasible sliver narrower than one psi step inside a region the
    // samples exclude (seen: 1 in 2709, IK appearing over 0.03 rad beside a singular edge).
    assert!(checked > 1500 && wrong * 500 <= checked, "{wrong} of {checked}");
    let arm = o7();
    let (circle, boxes) = (o7_circle(), o7_box());
    let (checked, wrong) = against_brute_force(&arm, &task(&arm, &circle, &boxes), 600, 4);
    eprintln!("o7 with the box: {wrong} of {checked} interior samples disagree");
    // The numerical IK from cold seeds may find a solution the map's continuation does not
    // reach (and the other way round) only next to branch boundaries; away from them, none.
    assert!(checked > 250 && wrong * 100 <= checked, "{wrong} of {checked}");
}

#[test]
fn the_start_for_the_whole_turn_avoids_the_limit_a_start_at_p1_alone_reaches() {
    let arm = o7();
    let (circle, boxes) = (o7_circle(), o7_box());
    let t = task(&arm, &circle, &boxes);
    let settings = MethodSettings::default();
    let options = settings.clearance();
    let map = FeasibilityMap::build(&t.problem(), options.safety_distance_m, options.margin_m);
    // The start at P1 alone: per branch the psi farthest from the limits moved to the nearest
    // clear one, the branch with the largest limit margin there.
    let pose0 = circle.sample(0.0).pose;
    let (_, branch, psi) = Branch::ALL
        .into_iter()
        .filter_map(|b| {
            let far = arm.ik_best_psi(&pose0, b, Default::default()).ok()?;
            let c = arm.solve_clear(&pose0, far.psi, b, &boxes, &options).ok()?;
            Some((arm.limit_margin(&c.q), b, c.psi))
        })
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .unwrap();
    let band = map.band_at(branch, psi).expect("feasible at P1");
    assert!(!map.runs_around(&band), "the start at P1 alone runs around: the test needs another box");
    let (at, why) = map.why_it_ends(&band);
    assert!(at > 10.0 && why.contains("o7_w1's limit"), "{at}: {why}");
    let with = Task { map: Some(&map), ..t };
    let start = planner::methods::initial_configuration(&with, &settings).unwrap();
    let chosen = planner::methods::start::band_of(&map, &arm, &start).unwrap();
    assert!(map.runs_around(&chosen), "the start chosen for the whole turn has a band around it");
    // A pinned start where the band from P1 alone closes is refused with where and why, and a
    // start that works.
    let pinned = Task { start_psi_rad: Some(psi), ..with };
    let e = planner::methods::initial_configuration(&pinned, &settings).unwrap_err().to_string();
    assert!(
        e.contains("start_psi_rad") && e.contains("closes at t = ") && e.contains("o7_w1's limit"),
        "{e}"
    );
    assert!(e.contains("a start that works: psi = "), "{e}");
}

#[test]
fn an_infeasible_layout_says_where_the_last_band_closes_and_which_obstacle_closes_it() {
    let cp7 = common::load("cp7.urdf");
    let path = paper_circle();
    let wall = vec![frame(
        [0.5134593373591202, 0.03781211449278769, 0.4289123281630868],
        [-1.3219924354466728, -0.7854055915526791, 2.150077340693764],
        0.6273634396542891,
        0.4879213723685817,
        0.06273039507055467,
        0.09770477122564067,
    )];
    let t = task(&cp7, &path, &wall);
    match planner::methods::start::verdict(&t, &MethodSettings::default()) {
        planner::feasibility::bands::Verdict::Infeasible { at_s, reason } => {
            assert!(at_s > 40.0 && at_s < 50.0, "{at_s}");
            assert!(reason.contains("segment 7") && reason.contains("obstacle 'frame'"), "{reason}");
            assert!(!reason.contains("does not reach"), "{reason}");
        }
        other => panic!("not infeasible: {other:?}"),
    }
}
