//! The path figure of a circle in any orientation (issue 20). Before: each projection took its
//! range from the target alone, so a horizontal circle's x-z and y-z panels spanned
//! micrometres (every tick read "0.35"), the actual path's spikes were drawn outside the axes
//! into the title, and the box was in no projection.

use plotters::prelude::{BitMapBackend, IntoDrawingArea};

use super::*;
use crate::report::plot_area::{TICKS, decimals, tick_label, ticks};
use crate::run::series::Series;

/// cp7 on a circle of radius 0.08 m about (0.55, 0, 0.35) with the given normal, and one box
/// 0.1 m beyond the circle where it starts.
fn scenario(name: &str, normal: [f64; 3]) -> Scenario {
    let dir = std::env::temp_dir().join(format!("harness-path-figure-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The circle in the centre form; the box on the radius through the start, beyond it.
    let n = Vector3::from(normal).normalize();
    let u = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let b = Vector3::new(0.55, 0.0, 0.35) + (u - n * n.dot(&u)).normalize() * 0.21;
    let text = format!(
        "[robot]\nurdf = \"{urdf}\"\n[task]\ncentre_m = [0.55, 0.0, 0.35]\nradius_m = 0.08\n\
         normal = [{}, {}, {}]\nspeed_m_s = 0.05\ntool_axis = \"normal\"\n[[layouts.box.boxes]]\n\
         name = \"box\"\ncentre_m = [{}, {}, {}]\nsize_m = [0.06, 0.06, 0.06]\n",
        normal[0],
        normal[1],
        normal[2],
        b.x,
        b.y,
        b.z,
        urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/robots/cp7.urdf"),
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    Scenario::load(&path).unwrap()
}

/// The target of `sc`'s circle every 50 ms, and an "actual" path 0.2 mm off it with two
/// samples a metre away (a blow-up), which must not be drawn outside the axes.
fn series(sc: &Scenario) -> Series {
    let c = &sc.task_path;
    let t: Vec<f64> = (0..).map(|k| f64::from(k) * 0.05).take_while(|t| *t <= c.duration_s()).collect();
    let target: Vec<Vector3<f64>> = t.iter().map(|t| c.sample(*t).pose.translation.vector).collect();
    let mut actual: Vec<Vector3<f64>> =
        target.iter().zip(&t).map(|(p, t)| p + Vector3::repeat(2e-4 * (7.0 * t).sin())).collect();
    let n = actual.len();
    actual[n / 3] += Vector3::new(0.0, 0.0, 1.0);
    actual[2 * n / 3] += Vector3::new(-1.0, 0.5, 0.0);
    Series {
        err_mm: vec![0.2; n],
        q: vec![[0.0; planner::DOF]; n],
        qdot: vec![[0.0; planner::DOF]; n],
        clearance_mm: vec![f64::NAN; n],
        t,
        target,
        actual,
    }
}

const SIZE: (u32, u32) = (1200, 900);

fn draw(sc: &Scenario, s: &Series) -> (Vec<u8>, Vec<(PixelArea, Rect)>) {
    crate::report::style::register_font();
    let mut buf = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    let areas = {
        let root = BitMapBackend::with_buffer(&mut buf, SIZE).into_drawing_area();
        let g = GroupData {
            title: "test".into(),
            runs: vec![("cp-opt".into(), s)],
            start_transient_s: vec![0.0],
            scenario: Some(sc),
            layout: "box".into(),
            safety_mm: vec![10.0],
        };
        draw_path_areas(&root, &g).unwrap()
    };
    (buf, areas)
}

fn pixel(buf: &[u8], x: i32, y: i32) -> (u8, u8, u8) {
    let i = ((y as u32 * SIZE.0 + x as u32) * 3) as usize;
    (buf[i], buf[i + 1], buf[i + 2])
}

#[test]
fn path_figures_of_horizontal_vertical_and_tilted_circles() {
    for (name, normal) in
        [("horizontal", [0.0, 0.0, 1.0]), ("vertical", [-1.0, 0.0, 0.0]), ("tilted", [0.5, 0.3, 0.8])]
    {
        let sc = scenario(name, normal);
        let s = series(&sc);
        let (buf, areas) = draw(&sc, &s);
        assert_eq!(areas.len(), 4, "{name}: three projections and the circle's plane");
        let run = colour(0);
        let inside = |x: i32, y: i32| {
            areas.iter().any(|((xs, ys), _)| {
                (xs.start - 3..xs.end + 3).contains(&x) && (ys.start - 3..ys.end + 3).contains(&y)
            })
        };
        let (mut drawn, mut outside) = (0, Vec::new());
        for y in 0..SIZE.1 as i32 {
            for x in 0..SIZE.0 as i32 {
                if pixel(&buf, x, y) == (run.0, run.1, run.2) {
                    drawn += 1;
                    if !inside(x, y) {
                        outside.push((x, y));
                    }
                }
            }
        }
        assert!(drawn > 500, "{name}: the actual path is drawn ({drawn} pixels)");
        assert!(
            outside.is_empty(),
            "{name}: drawn outside the plot areas at {:?}",
            &outside[..outside.len().min(5)]
        );
        for (k, ((xs, ys), r)) in areas.iter().enumerate() {
            // Equal aspect: the same metres per pixel on both axes, in the circle's plane too
            // (it was a square range on a wide panel: the circle an ellipse).
            let (mx, my) = (
                (r.0.end - r.0.start) / f64::from(xs.end - xs.start),
                (r.1.end - r.1.start) / f64::from(ys.end - ys.start),
            );
            assert!((mx / my - 1.0).abs() < 0.03, "{name}, panel {k}: {mx} vs {my} m per pixel");
            if k == 3 {
                continue;
            }
            // Labelled, distinct ticks on both axes.
            for range in [&r.0, &r.1] {
                let d = decimals(range, TICKS);
                let labels: Vec<String> = ticks(range, TICKS).iter().map(|v| tick_label(*v, d)).collect();
                let distinct: std::collections::BTreeSet<&String> = labels.iter().collect();
                assert!(labels.len() >= 3 && distinct.len() == labels.len(), "{name}, panel {k}: {labels:?}");
            }
            // The box, in every projection.
            let grey = (ys.start..ys.end)
                .flat_map(|y| (xs.start..xs.end).map(move |x| (x, y)))
                .filter(|(x, y)| matches!(pixel(&buf, *x, *y), (r, g, b) if r == g && g == b && (220..=235).contains(&r)))
                .count();
            assert!(grey > 50, "{name}, panel {k}: the box is not drawn ({grey} pixels)");
        }
        // Nothing but white in the margins between the title and the panels (the title is text).
        let top = areas.iter().map(|((_, ys), _)| ys.start).min().unwrap();
        for y in 0..top.min(40) {
            for x in 0..SIZE.0 as i32 {
                let (r, g, b) = pixel(&buf, x, y);
                assert!(r == g && g == b, "{name}: a coloured pixel in the title strip at ({x}, {y})");
            }
        }
    }
}
