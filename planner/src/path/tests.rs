//! The general path's samples against their own derivatives, its blends, its rest-to-rest
//! ends and its orientation rules.

use nalgebra::{Rotation3, Vector3};

use super::*;

fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

fn spec(kind: &'static str, legs: Vec<Leg>, tool: ToolRule) -> PathSpec {
    PathSpec {
        kind,
        start: v(0.5, -0.1, 0.3),
        legs,
        // The second corner of the seam legs meets an arc: a stop there.
        blend_radii_m: vec![0.015, 0.0, 0.015],
        blend_required: vec![],
        closed: false,
        speed_m_s: 0.02,
        accel_m_s2: Some(0.05),
        tool,
        tool_roll_rad: 0.3,
        knots_at_pieces: false,
    }
}

fn seam_legs() -> Vec<Leg> {
    vec![
        Leg::Line { to: v(0.5, 0.05, 0.3) },
        Leg::Line { to: v(0.4, 0.05, 0.32) },
        Leg::ArcVia { via: v(0.35, 0.0, 0.33), to: v(0.4, -0.05, 0.34) },
    ]
}

/// Every kind and rule this module builds.
fn paths() -> Vec<Path> {
    let down = Rotation3::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
    let flat = vec![Leg::Line { to: v(0.5, 0.05, 0.3) }, Leg::Line { to: v(0.4, 0.05, 0.3) }];
    let mut closed = spec("segments", flat.clone(), ToolRule::Normal);
    closed.closed = true;
    closed.accel_m_s2 = None;
    closed.blend_radii_m = vec![0.015; 3];
    let mut closed_rest = closed.clone();
    closed_rest.accel_m_s2 = Some(0.05);
    let mut sharp = spec("segments", flat.clone(), ToolRule::Fixed(down));
    sharp.blend_radii_m = vec![0.0];
    let keys =
        ToolRule::AtPoints(vec![(0, down), (1, Rotation3::from_euler_angles(2.8, 0.2, 0.1)), (2, down)]);
    let specs = [
        spec("line", vec![Leg::Line { to: v(0.4, 0.1, 0.5) }], ToolRule::Fixed(down)),
        spec(
            "arc",
            vec![Leg::ArcVia { via: v(0.45, -0.05, 0.31), to: v(0.4, -0.1, 0.32) }],
            ToolRule::Radial,
        ),
        spec(
            "arc",
            vec![Leg::ArcCentre { centre: v(0.45, -0.1, 0.3), to: v(0.45, -0.05, 0.3) }],
            ToolRule::Normal,
        ),
        spec(
            "segments",
            seam_legs().into_iter().take(2).collect(),
            ToolRule::Seam(vec![v(0.0, 0.3, 1.0)], 0.7, 0.17),
        ),
        spec("segments", seam_legs(), ToolRule::Fixed(down)),
        // A surface normal per leg: turned from one to the next over the blend between them.
        spec(
            "segments",
            seam_legs().into_iter().take(2).collect(),
            ToolRule::Seam(vec![v(0.0, 0.0, 1.0), v(0.5, 0.0, 1.0)], 0.6, -0.1),
        ),
        spec("file", flat, keys),
        closed,
        closed_rest,
        sharp,
    ];
    specs
        .iter()
        .map(|s| Path::Pieces(Box::new(PiecewisePath::new(s).unwrap_or_else(|e| panic!("{}: {e}", s.kind)))))
        .collect()
}

#[test]
fn every_kind_differentiates_to_its_velocity_acceleration_and_angular_velocity() {
    for (i, path) in paths().iter().enumerate() {
        let d = path.duration_s();
        let h = 1e-4;
        let mut checked = 0;
        for k in 1..400 {
            let t = d * f64::from(k) / 400.0 + 1e-3;
            if t + h >= d {
                continue;
            }
            let p = |t: f64| path.sample(t).pose.translation.vector;
            let s = path.sample(t);
            // Where a piece joins or a ramp ends between t - h and t + h the acceleration
            // jumps and the difference quotients are one-sided; those instants are skipped
            // (the joins are checked for C1 in the next test).
            let smooth_here = (path.sample(t + h).acceleration - path.sample(t - h).acceleration).norm()
                < 1e-3 * s.acceleration.norm().max(1e-6)
                && path.piece_at(t - h) == path.piece_at(t + h);
            if !smooth_here {
                continue;
            }
            let vel = (p(t + h) - p(t - h)) / (2.0 * h);
            let scale = s.velocity.norm().max(1e-3);
            assert!((vel - s.velocity).norm() < 1e-6 * scale, "path {i} t = {t}: {vel} vs {}", s.velocity);
            let vd = (path.sample(t + h).velocity - path.sample(t - h).velocity) / (2.0 * h);
            assert!(
                (vd - s.acceleration).norm() < 1e-6 * s.acceleration.norm().max(1e-3),
                "path {i} t = {t}"
            );
            let r = |t: f64| *path.sample(t).pose.rotation.matrix();
            let dr = (r(t + h) - r(t - h)) / (2.0 * h) * r(t).transpose();
            let w = Vector3::new(dr[(2, 1)], dr[(0, 2)], dr[(1, 0)]);
            assert!(
                (w - s.angular_velocity).norm() < 1e-6,
                "path {i} t = {t}: {w} vs {}",
                s.angular_velocity
            );
            checked += 1;
        }
        assert!(checked > 300, "path {i}: only {checked} instants away from joins");
    }
}

#[test]
fn pieces_join_tangentially_and_open_paths_rest_at_both_ends() {
    for (i, path) in paths().iter().enumerate() {
        let Path::Pieces(p) = path else { unreachable!() };
        for k in 1..p.pieces().len() {
            let (a, b) = (p.pieces()[k - 1], p.pieces()[k]);
            assert!((a.end() - b.start).norm() < 1e-12, "path {i}: C0 between piece {k} and {}", k + 1);
            let t = p.timing().time_at(p.piece_start_m(k));
            let (before, after) = (path.sample(t - 1e-9).velocity, path.sample(t + 1e-9).velocity);
            assert!(
                (before - after).norm() < 1e-6 * before.norm().max(1e-6),
                "path {i}: speed continuous at {k}"
            );
        }
        let end = path.sample(path.duration_s());
        if p.timing().rest_to_rest() {
            assert!(
                path.sample(0.0).velocity.norm() < 1e-15 && end.velocity.norm() < 1e-12,
                "path {i} rests"
            );
        }
        assert!(path.distance_to(&end.pose.translation.vector) < 1e-12);
        let times = path.teaching_times(8);
        assert_eq!(times.len(), 9);
        assert_eq!(times[8], path.duration_s());
    }
}

#[test]
fn the_seam_frame_is_the_documented_construction() {
    let n = v(0.0, 0.3, 1.0).normalize();
    let (work, travel) = (0.7, 0.17);
    let path =
        PiecewisePath::new(&spec("segments", seam_legs(), ToolRule::Seam(vec![n], work, travel))).unwrap();
    for k in 0..50 {
        let t = path.duration_s() * f64::from(k) / 49.0;
        let s = path.sample(t);
        // Undo the roll and the tilts: tool x is the travel direction, tool z is -n with the
        // travel's component removed.
        let untilted = s.pose.rotation
            * Rotation3::from_axis_angle(&Vector3::z_axis(), -0.3)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), -travel)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), -work);
        let x = untilted * Vector3::x();
        let z = untilted * Vector3::z();
        if s.velocity.norm() > 1e-9 {
            assert!((x - s.velocity.normalize()).norm() < 1e-9, "tool x along the travel");
        }
        let expect = -(n - x * n.dot(&x)).normalize();
        assert!((z - expect).norm() < 1e-9, "tool z against the surface normal");
        // The work angle alone tilts tool z away from that by itself, about the travel.
        let tilted = untilted * Rotation3::from_axis_angle(&Vector3::x_axis(), work) * Vector3::z();
        assert!((tilted.dot(&expect) - work.cos()).abs() < 1e-9);
    }
}

#[test]
fn a_normal_per_leg_holds_on_its_leg_and_turns_over_the_blend() {
    let (n1, n2) = (v(0.0, 0.0, 1.0), v(0.5, 0.0, 1.0).normalize());
    let mut s =
        spec("segments", seam_legs().into_iter().take(2).collect(), ToolRule::Seam(vec![n1, n2], 0.0, 0.0));
    s.tool_roll_rad = 0.0;
    let path = PiecewisePath::new(&s).unwrap();
    let z_against = |t: f64, n: Vector3<f64>| {
        let x = path.sample(t).pose.rotation * Vector3::x();
        let z = path.sample(t).pose.rotation * Vector3::z();
        (z + (n - x * n.dot(&x)).normalize()).norm()
    };
    assert!(z_against(0.5, n1) < 1e-12, "leg 1 against its own normal");
    assert!(z_against(path.duration_s() - 0.5, n2) < 1e-12, "leg 2 against its own");
    assert_eq!(path.pieces().len(), 3);
}

#[test]
fn teaching_points_at_the_pieces_include_every_piece_end_and_keep_the_count() {
    let mut s = spec("segments", seam_legs(), ToolRule::Fixed(Rotation3::identity()));
    s.knots_at_pieces = true;
    let path = PiecewisePath::new(&s).unwrap();
    let pieces = path.pieces().len();
    assert_eq!(path.min_teaching_points(), pieces);
    for n in [pieces, pieces + 1, 12, 40] {
        let times = path.teaching_times(n);
        assert_eq!(times.len(), n + 1, "n = {n}");
        assert!(times.windows(2).all(|w| w[0] < w[1]), "increasing");
        for k in 0..pieces {
            let t = path.timing().time_at(path.piece_start_m(k));
            assert!(times.iter().any(|x| (x - t).abs() < 1e-9), "piece {} starts at a knot", k + 1);
        }
        assert_eq!(times[n], path.duration_s());
    }
}

#[test]
fn rules_that_do_not_fit_the_path_are_refused_naming_the_piece() {
    let down = Rotation3::identity();
    let line = spec("line", vec![Leg::Line { to: v(0.4, 0.1, 0.5) }], ToolRule::Normal);
    assert!(PiecewisePath::new(&line).unwrap_err().to_string().contains("straight line"));
    let radial = spec("line", vec![Leg::Line { to: v(0.4, 0.1, 0.5) }], ToolRule::Radial);
    assert!(PiecewisePath::new(&radial).unwrap_err().to_string().contains("radial"));
    let bent = spec("segments", seam_legs(), ToolRule::Normal);
    let err = PiecewisePath::new(&bent).unwrap_err().to_string();
    // Pieces are counted as pieces.csv counts them: line, blend, line, arc.
    assert!(err.contains("piece 4 (arc)") && err.contains("leaves the plane"), "{err}");
    let mut open = spec("line", vec![Leg::Line { to: v(0.4, 0.1, 0.5) }], ToolRule::Fixed(down));
    open.accel_m_s2 = None;
    assert!(PiecewisePath::new(&open).unwrap_err().to_string().contains("accel_m_s2"));
    let zero = spec("line", vec![Leg::Line { to: v(0.5, -0.1, 0.3) }], ToolRule::Fixed(down));
    assert!(PiecewisePath::new(&zero).unwrap_err().to_string().contains("zero length"));
    let along =
        spec("line", vec![Leg::Line { to: v(0.5, -0.1, 0.5) }], ToolRule::Seam(vec![Vector3::z()], 0.0, 0.0));
    assert!(PiecewisePath::new(&along).unwrap_err().to_string().contains("along the surface normal"));
}

#[test]
fn the_circle_is_a_path_like_any_other() {
    let c = Circle::through(v(0.6, 0.0, 0.4), v(0.5, 0.1, 0.42), v(0.4, 0.0, 0.45), 0.01, ToolAxis::Normal)
        .unwrap();
    let path = Path::from(c.clone());
    assert_eq!(path.sample(3.3), c.sample(3.3));
    assert_eq!(path.teaching_times(8), c.teaching_times(8));
    assert_eq!(path.kind(), "circle");
    assert!((path.length_m() - path.duration_s() * 0.01).abs() < 1e-12);
    assert_eq!(path.radius_m(), Some(c.radius_m));
}
