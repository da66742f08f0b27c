//! Figures: one rendered figure checked pixel by pixel and in SVG, and a sweep's index page.

use std::path::PathBuf;

use harness::report::run_figures::{GroupData, draw_error};
use harness::report::style::render;
use harness::run::series::Series;
use nalgebra::Vector3;

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("harness-plot-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn synthetic(scale: f64) -> Series {
    let t: Vec<f64> = (0..600).map(|k| k as f64 * 0.1).collect();
    Series {
        err_mm: t.iter().map(|t| scale * (1.0 + (t * 0.8).sin().abs())).collect(),
        target: t.iter().map(|t| Vector3::new(t.cos(), t.sin(), 0.0)).collect(),
        actual: t.iter().map(|t| Vector3::new(t.cos(), t.sin(), 0.001)).collect(),
        q: t.iter().map(|t| std::array::from_fn(|j| (t + j as f64).cos() * 0.5)).collect(),
        qdot: t.iter().map(|t| std::array::from_fn(|j| (t + j as f64).sin() * 0.05)).collect(),
        clearance_mm: vec![f64::NAN; t.len()],
        t,
    }
}

#[test]
fn an_error_figure_has_its_size_content_and_labels() {
    let (a, b) = (synthetic(0.1), synthetic(0.01));
    let data = GroupData {
        title: "test".into(),
        runs: vec![("cp".into(), &a), ("cp-opt".into(), &b)],
        start_transient_s: vec![0.3, 0.0],
        scenario: None,
        layout: "none".into(),
        safety_mm: vec![20.0],
    };
    let dir = temp("one");
    let stem = dir.join("error");
    render(&stem, (900, 450), true, |r| draw_error(r, &data), |r| draw_error(r, &data)).unwrap();
    let img = image::open(dir.join("error.png")).unwrap().to_luma8();
    assert_eq!(img.dimensions(), (900, 450));
    let pixels: Vec<f64> = img.pixels().map(|p| f64::from(p.0[0])).collect();
    let mean = pixels.iter().sum::<f64>() / pixels.len() as f64;
    let variance = pixels.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / pixels.len() as f64;
    assert!(variance > 100.0, "the figure looks blank (variance {variance})");
    let svg = std::fs::read_to_string(dir.join("error.svg")).unwrap();
    // plotters writes each <text> element's content on its own line.
    let texts: Vec<&str> = svg.lines().map(str::trim).collect();
    assert!(texts.contains(&"cp") && texts.contains(&"cp-opt"), "series labels missing from the SVG");
    assert!(texts.contains(&"time [s]"), "axis label missing");
}

#[test]
fn plot_draws_every_run_of_a_sweep_and_an_index_page() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let dir = temp("sweep");
    let text = std::fs::read_to_string(root.join("scenarios/ci/paper.toml"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with("modes = ") && !l.starts_with("drive = "))
        .collect::<Vec<_>>()
        .join("\n")
        .replace(
            "urdf = \"../robots/cp7.urdf\"",
            &format!("urdf = \"{}\"", root.join("scenarios/robots/cp7.urdf").display()),
        )
        .replace("speed_m_s = 0.01", "speed_m_s = 0.05")
        .replace("step_periods_s = [0.75]", "step_periods_s = [0.75, 0.25]\nmodes = [\"kinematic\"]");
    std::fs::write(dir.join("s.toml"), text).unwrap();
    let out = dir.join("out");
    let args = harness::sweep::runner::SweepArgs::new(dir.join("s.toml"), out.clone(), 2);
    let (outcome, finished) = harness::sweep::runner::sweep(&args).unwrap();
    assert_eq!(outcome.failed_runs, 0);
    harness::report::write_outputs(&out, &finished).unwrap();
    // PNG only by default: each SVG is as large as its PNG and shows the same (issue 44).
    let n = harness::report::figures::plot(&out, false).unwrap();
    assert!(n > 0);
    assert!(!out.join("figures/ci-paper/none/kinematic/T0.75_error.svg").exists(), "SVG only on request");
    let index = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(
        index.contains("<a href=\"figures/ci-paper/none/kinematic/T0.75_error.png\">"),
        "PNG-only figures link to their PNG"
    );
    let n_both = harness::report::figures::plot(&out, true).unwrap();
    assert_eq!(n_both, 2 * n, "--svg adds one SVG beside every PNG");
    for layout in ["none", "frame"] {
        for tag in ["T0.75", "T0.25"] {
            for fig in ["path", "error", "joint_velocities"] {
                let f = out.join(format!("figures/ci-paper/{layout}/kinematic/{tag}_{fig}.png"));
                assert!(f.exists(), "missing {}", f.display());
            }
        }
        assert!(out.join(format!("figures/ci-paper/{layout}/kinematic/err_vs_period.svg")).exists());
    }
    assert!(out.join("figures/ci-paper/frame/kinematic/T0.75_clearance.png").exists());
    let index = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(index.contains("<table>") && index.contains("<img src=\"figures/"));
    assert!(!index.contains("<script"), "no scripts in the page");
    assert!(!index.contains("http://") && !index.contains("https://"), "relative links only");
}
