//! Issue 20: the researcher's workbench. Each test says what the harness did before.

mod common;

use common::{cp7, harness, scratch};

/// The paper's window, as a `[layouts.frame]` table.
const FRAME: &str = r#"[[layouts.frame.frames]]
name = "frame"
centre_m = [0.5143383078907675, -0.021016250986559043, 0.46173579846871854]
rpy_rad = [-0.2701000872578433, 1.2999730462836883, -2.90696311293128]
outer_width_m = 0.6
outer_height_m = 0.5
bar_thickness_m = 0.06
depth_m = 0.08"#;

/// cp7 on the paper's circle, kinematic, at 5 cm/s, every method at T = 0.75 s, `method` as
/// its `[method]` table.
fn cp7_all_methods(dir: &std::path::Path, method: &str) -> std::path::PathBuf {
    cp7(
        dir,
        "bench",
        "\"common\", \"cp\", \"cp-opt\", \"diffik\"",
        "[layouts.none]",
        &format!("step_periods_s = [0.75]\n[method]\n{method}"),
    )
}

#[test]
fn table5_md_bolds_the_best_row_at_the_command_rate_only() {
    // Before: every row's `max` was bold, so no winner stood out.
    let dir = scratch("workbench", "bold");
    let scenario = cp7_all_methods(&dir, "");
    let out = dir.join("out");
    let (code, _, stderr) =
        harness(&["sweep", scenario.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 0, "{stderr}");
    let md = std::fs::read_to_string(out.join("table5.md")).unwrap();
    let rows: Vec<&str> = md
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| method") && !l.starts_with("| ---"))
        .collect();
    let bold: Vec<&str> = rows.iter().copied().filter(|l| l.starts_with("| **")).collect();
    assert_eq!(bold.len(), 1, "one best row in the one table: {bold:?}");
    assert_eq!(bold[0].matches("**").count(), 6, "method, max and max after 1 s: {}", bold[0]);
    // The 100 Hz resolved-rate controller tracks far better, but commands at its own rate.
    let servo = rows.iter().find(|l| l.starts_with("| diffik | ")).expect("diffik at its servo tick");
    assert!(!servo.contains("**"), "{servo}");
    let after_start =
        |l: &str| -> f64 { l.split('|').rev().nth(5).unwrap().trim().trim_matches('*').parse().unwrap() };
    let smallest = rows
        .iter()
        .filter(|l| !l.starts_with("| diffik | "))
        .map(|l| after_start(l))
        .fold(f64::INFINITY, f64::min);
    assert_eq!(after_start(bold[0]), smallest, "{bold:?}");
    assert!(after_start(servo) < smallest, "the reference is better here, and still not bold");
}

#[test]
fn run_names_the_layouts_on_a_wrong_name_and_says_which_list_values_it_took() {
    // Before: `run --layout boxx` said only that there was no such layout, and a scenario
    // with lists silently ran the first values.
    let dir = scratch("workbench", "run");
    let scenario = cp7_all_methods(&dir, "control_tick_s = [0.01, 0.75]");
    let s = scenario.to_str().unwrap();
    let (code, _, stderr) = harness(&["run", s, "--method", "cp", "--layout", "boxx"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("no layout \"boxx\"; the layouts are none"), "{stderr}");
    let out = dir.join("one");
    let (code, stdout, stderr) = harness(&[
        "run",
        s,
        "--method",
        "diffik",
        "--layout",
        "none",
        "--mode",
        "kinematic",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stderr.contains("has lists; this run takes the first value of each (control_tick_s=0.01)"),
        "{stderr}"
    );
    let summary: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(summary["run"]["tunables"]["control_tick_s"], 0.01, "{summary}");
    assert!(summary["run"]["tunables"]["diffik_kp_per_s"].is_number(), "{summary}");
}

/// Before: `harness layouts` classified generated layouts only, and said nothing of the start
/// configuration (a box in the way silently moved the start's elbow away from it).
#[test]
fn layouts_classifies_fixed_layouts_and_prints_the_start() {
    let dir = scratch("workbench", "layouts");
    let frame = format!("[layouts.none]\n{FRAME}");
    let file = cp7(&dir, "fixed", "\"cp-opt\"", &frame, "");
    let (code, stdout, stderr) = harness(&["layouts", file.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let fixed = v["fixed"].as_array().unwrap();
    let by =
        |name: &str| fixed.iter().find(|l| l["name"] == name).unwrap_or_else(|| panic!("{name} in {stdout}"));
    assert_eq!(by("none")["classification"]["class"], "free");
    let f = by("frame");
    assert_eq!(f["classification"]["class"], "blocking", "{f}");
    let t = f["classification"]["first_blocked_s"].as_f64().unwrap();
    assert!(t > 0.0, "{f}");
    let at = f["first_blocked_at"].as_str().unwrap();
    assert!(at.contains("segment") && at.contains(&format!("t = {t:.3} s")), "{at}");
    for l in fixed {
        let start = &l["start"];
        assert!(start["psi_rad"].as_f64().is_some() && start["branch"].as_str().is_some(), "{l}");
        assert_eq!(start["q_rad"].as_array().unwrap().len(), 7);
        assert!(start["q_rad"].as_array().unwrap().contains(&start["psi_rad"]), "psi is a joint value: {l}");
        assert_eq!(start["redundancy_joint"], "cp7_joint4");
    }
}

/// Before: a tunable could only be changed by editing the scenario file.
#[test]
fn run_set_changes_a_tunable_and_refuses_what_the_method_does_not_read() {
    let dir = scratch("workbench", "set");
    let file = cp7_all_methods(&dir, "");
    let out = dir.join("out");
    let run = |sets: &[&str]| {
        let mut args = vec![
            "run",
            file.to_str().unwrap(),
            "--method",
            "cp-opt",
            "--layout",
            "none",
            "--mode",
            "kinematic",
        ];
        args.extend(["--out", out.to_str().unwrap()]);
        for s in sets {
            args.extend(["--set", s]);
        }
        harness(&args)
    };
    let (code, stdout, stderr) = run(&["end_of_step_corrections=0", "compensation_gain=0.5"]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["run"]["tunables"]["end_of_step_corrections"], 0, "{stdout}");
    assert_eq!(v["run"]["tunables"]["compensation_gain"], 0.5, "{stdout}");
    let plain: serde_json::Value = serde_json::from_str(&run(&[]).1).unwrap();
    assert_ne!(plain["metrics"]["err_max_mm"], v["metrics"]["err_max_mm"], "the settings changed the run");
    for (set, expected) in [
        ("kp_per_s=3", "--set kp_per_s: cp-opt does not read it"),
        ("gain=3", "--set gain: unknown tunable"),
        ("compensation_gain=3", "--set compensation_gain: must be in [0, 2], got 3"),
        ("end_of_step_corrections=two", "--set end_of_step_corrections: \"two\" is not a whole number >= 0"),
        ("compensation_gain", "is not KEY=VALUE"),
    ] {
        let (code, _, stderr) = run(&[set]);
        assert_eq!(code, 2, "{set}: {stderr}");
        assert!(stderr.contains(expected), "{set}: expected {expected:?} in {stderr}");
    }
}

/// Before: no command printed where the links are; placing a box took hand-written FK.
#[test]
fn fk_links_prints_the_capsules_the_obstacle_checks_use() {
    let urdf = common::repo().join("scenarios/robots/kuka_iiwa.urdf");
    let (code, stdout, stderr) =
        harness(&["fk", "--robot", urdf.to_str().unwrap(), "--q", "0.1,0.5,0,-1.2,0,0.8,0", "--links"]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let links = &v["links"];
    assert!(links["link_radius_m"].as_f64().unwrap() > 0.0);
    let point = |p: &serde_json::Value| -> Vec<f64> {
        p.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
    };
    let joints = links["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 7);
    assert_eq!(point(&joints[0]["point_m"])[..2], [0.0, 0.0], "the first joint is on the base axis");
    let segments = links["segments"].as_array().unwrap();
    assert!(segments.len() >= 3, "{links}");
    // One polyline from the base to the tool: each segment starts where the last one ended.
    for w in segments.windows(2) {
        let (a, b) = (point(&w[0]["to_m"]), point(&w[1]["from_m"]));
        assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-9), "{a:?} {b:?}");
    }
    let last = point(&segments.last().unwrap()["to_m"]);
    let tip = point(&v["position_m"]);
    assert!(
        last.iter().zip(&tip).all(|(x, y)| (x - y).abs() < 1e-9),
        "the last segment ends at the tool: {last:?} {tip:?}"
    );
}

/// Before: the start psi was always chosen (and silently moved by an obstacle); now a scenario
/// can pin it, and a pinned psi the obstacles block is said, not moved.
#[test]
fn a_scenario_pins_the_start_psi() {
    let dir = scratch("workbench", "start_psi");
    let frame = FRAME;
    let starts = |psi: &str| {
        let file =
            cp7(&dir, "pinned", "\"cp-opt\"", &format!("start_psi_rad = {psi}\n[layouts.none]\n{frame}"), "");
        harness(&["layouts", file.to_str().unwrap()])
    };
    let (code, stdout, stderr) = starts("0.25");
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let by = |name: &str| v["fixed"].as_array().unwrap().iter().find(|l| l["name"] == name).unwrap().clone();
    assert_eq!(by("none")["start"]["psi_rad"], 0.25, "{stdout}");
    // The frame blocks the arm at P1 with psi = 0.25: said, with the nearest clear psi.
    let frame_start = by("frame")["start"].to_string();
    if by("frame")["start"]["psi_rad"] != 0.25 {
        assert!(
            frame_start.contains("start_psi_rad = 0.25 rad: the arm at P1 is not clear"),
            "{frame_start}"
        );
        assert_eq!(by("frame")["classification"]["class"], "infeasible");
    }
    let (code, _, stderr) = starts("4.0");
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("[task] start_psi_rad: 4 rad is outside the limits") && stderr.contains("cp7_joint4"),
        "{stderr}"
    );
}
