//! Issue 20: the researcher's workbench. Each test says what the harness did before.

mod common;

use common::{cp7, harness, repo, scratch};

/// The paper's window, as a `[layouts.frame]` table.
const FRAME: &str = common::PAPER_FRAME;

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
    assert_eq!(bold[0].matches("**").count(), 6, "method, max and max after start: {}", bold[0]);
    // The 100 Hz resolved-rate controller tracks far better, but commands at its own rate.
    let servo = rows.iter().find(|l| l.starts_with("| diffik (ours) | ")).expect("diffik at its servo tick");
    assert!(!servo.contains("**"), "{servo}");
    let after_start =
        |l: &str| -> f64 { l.split('|').rev().nth(5).unwrap().trim().trim_matches('*').parse().unwrap() };
    let smallest = rows
        .iter()
        .filter(|l| !l.starts_with("| diffik (ours) | "))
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
    // The step period too is the scenario's first (it was 0.75 s whatever the list, a period
    // the new user's scenario did not name).
    let periods = cp7(&dir, "periods", "\"cp-opt\"", "[layouts.none]", "step_periods_s = [0.5, 0.25]");
    let (code, stdout, stderr) = harness(&[
        "run",
        periods.to_str().unwrap(),
        "--method",
        "cp-opt",
        "--layout",
        "none",
        "--mode",
        "kinematic",
        "--out",
        dir.join("periods-out").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stderr.contains("first value of each (step_period_s=0.5)"), "{stderr}");
    let summary: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(summary["run"]["step_period_s"], 0.5, "{summary}");
}

/// Before: `harness layouts` classified generated layouts only, and said nothing of the start
/// configuration (a box in the way silently moved the start's elbow away from it).
#[test]
fn layouts_classifies_fixed_layouts_and_prints_the_start() {
    let dir = scratch("workbench", "layouts");
    let frame = format!("[layouts.none]\n{FRAME}");
    // The paper's start (`limits`), which the frame blocks.
    let file = cp7(&dir, "fixed", "\"cp-opt\"", &frame, "[method]\nstart_rule = \"limits\"\n");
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

/// A run as a data-frame library reads `runs.csv`: typed columns, empty cells as missing.
#[derive(serde::Deserialize)]
struct RunRow {
    run_id: String,
    method: String,
    method_label: String,
    mode: String,
    plant: String,
    drive: Option<String>,
    interface: Option<String>,
    physics_step_s: Option<f64>,
    step_period_s: Option<f64>,
    speed_m_s: f64,
    teaching_points: usize,
    compensation_gain: Option<f64>,
    control_tick_s: Option<f64>,
    err_max_mm: Option<f64>,
    err_max_after_start_mm: Option<f64>,
    completed: bool,
    limits_respected: Option<bool>,
    status: String,
    series: String,
}

/// A row of `segments.csv`.
#[derive(serde::Deserialize)]
struct SegmentRow {
    run_id: String,
    segment: usize,
    err_max_mm: f64,
}

fn typed<T: serde::de::DeserializeOwned>(path: &std::path::Path) -> Vec<T> {
    csv::Reader::from_path(path).unwrap().deserialize().map(|r| r.unwrap()).collect()
}

#[test]
fn runs_csv_is_one_typed_row_per_run_and_joins_table5() {
    // Before: runs.csv mixed per-run and per-segment rows (`segment` = 1..n and `all`), packed
    // the tunables into one quoted `variant`, named the drive only inside `plant`, and left
    // `step_period_s` empty where table5.csv said 0.5.
    let dir = scratch("workbench", "typed");
    let scenario = cp7(
        &dir,
        "typed",
        "\"common\", \"cp-opt\", \"diffik\"",
        "[layouts.none]",
        "step_periods_s = [0.75, 0.5]\n[method]\ncompensation_gain = [0.5, 1.0]\n[sim]\ndrive = \"impedance\"",
    );
    let text = std::fs::read_to_string(&scenario).unwrap();
    std::fs::write(
        &scenario,
        text.replace("modes = [\"kinematic\"]", "modes = [\"kinematic\", \"physics\"]"),
    )
    .unwrap();
    let out = dir.join("out");
    let (code, _, stderr) =
        harness(&["sweep", scenario.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 0, "{stderr}");
    let runs: Vec<RunRow> = typed(&out.join("runs.csv"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(runs.len() as u64, summary["runs_total"].as_u64().unwrap(), "one row per run");
    let ids: std::collections::BTreeSet<&str> = runs.iter().map(|r| r.run_id.as_str()).collect();
    assert_eq!(ids.len(), runs.len(), "run_id is a key");
    for r in &runs {
        assert_ne!(r.status, "failed", "{}", r.method_label);
        assert!(r.completed && r.limits_respected.is_some() && r.err_max_after_start_mm.is_some());
        // The row leads to its time series (before: only summary.json named the file).
        assert!(out.join(&r.series).is_file(), "{}", r.series);
        assert_eq!((r.speed_m_s, r.teaching_points), (0.05, 8));
        match r.mode.as_str() {
            "physics" => {
                assert_eq!(r.drive.as_deref(), Some("impedance"));
                assert_eq!(r.interface.as_deref(), Some("direct"));
                assert_eq!(r.physics_step_s, Some(0.001));
                assert_eq!(r.plant, "physics-impedance");
            }
            _ => assert!(r.drive.is_none() && r.interface.is_none() && r.physics_step_s.is_none()),
        }
        // A tunable is a column of its own, filled where the method reads it.
        assert_eq!(r.compensation_gain.is_some(), r.method == "cp-opt", "{}", r.method_label);
        assert_eq!(r.control_tick_s.is_some(), r.method != "cp-opt", "{}", r.method_label);
        // The step period is the run's: none for a run that does not depend on it.
        let at_servo = r.method == "common" || r.control_tick_s == Some(0.01);
        assert_eq!(r.step_period_s.is_none(), at_servo, "{}", r.method_label);
    }
    assert_eq!(runs.iter().filter(|r| r.method == "cp-opt").count(), 2 * 2 * 2, "periods x gains x modes");
    // Table 5 rows join runs.csv by run_id: the same label, plant, step period and numbers.
    let table5: Vec<std::collections::BTreeMap<String, String>> = typed(&out.join("table5.csv"));
    assert!(table5.len() > runs.len(), "a run without a step period is in the table of each");
    for t in &table5 {
        let r = runs.iter().find(|r| r.run_id == t["run_id"]).expect("table5 run_id in runs.csv");
        assert_eq!((t["method"].as_str(), t["plant"].as_str()), (r.method_label.as_str(), r.plant.as_str()));
        if let Some(period) = r.step_period_s {
            assert_eq!(t["step_period_s"].parse::<f64>().unwrap(), period);
        }
        assert_eq!(t["err_max_mm"].parse::<f64>().ok(), r.err_max_mm);
        assert_eq!(t["at_step_period"] == "false", r.method == "diffik" && r.step_period_s.is_none());
    }
    // Per-segment rows in segments.csv: teaching_points a run, the whole's largest error theirs.
    let segments: Vec<SegmentRow> = typed(&out.join("segments.csv"));
    for r in &runs {
        let mine: Vec<&SegmentRow> = segments.iter().filter(|s| s.run_id == r.run_id).collect();
        assert_eq!(
            mine.iter().map(|s| s.segment).collect::<Vec<_>>(),
            (1..=r.teaching_points).collect::<Vec<_>>()
        );
        let largest = mine.iter().map(|s| s.err_max_mm).fold(0.0, f64::max);
        assert!((largest - r.err_max_mm.unwrap()).abs() < 1e-6, "{}: {largest}", r.method_label);
    }
}

#[test]
fn the_circle_by_centre_radius_and_normal_is_the_circle_through_its_points() {
    // Before: the circle could only be given as three points.
    let dir = scratch("workbench", "centre_form");
    let (centre, radius, normal, start) = ([0.55, 0.0, 0.35], 0.08, [0.25, 0.1, 0.96], 0.4);
    let centre_form = format!(
        "centre_m = {centre:?}\nradius_m = {radius}\nnormal = {normal:?}\nstart_angle_rad = {start}\ntool_roll_rad = 0.3"
    );
    // The same circle by three points: the start (the base x axis projected onto the plane,
    // turned by the start angle about the normal) and two more a third of a turn apart.
    let n = nalgebra::Vector3::from(normal).normalize();
    let u = (nalgebra::Vector3::x() - n * n.x).normalize();
    let v = n.cross(&u);
    let p = |a: f64| {
        let q = nalgebra::Vector3::from(centre) + (u * (start + a).cos() + v * (start + a).sin()) * radius;
        format!("[{}, {}, {}]", q.x, q.y, q.z)
    };
    let third = 2.0 * std::f64::consts::PI / 3.0;
    let point_form =
        format!("p1_m = {}\np2_m = {}\np3_m = {}\ntool_roll_rad = 0.3", p(0.0), p(third), p(2.0 * third));
    let mut tables = Vec::new();
    for (name, circle) in [("points", point_form), ("centre", centre_form)] {
        let path = cp7(&dir, name, "\"cp-opt\"", "[layouts.none]", "step_periods_s = [0.75]");
        let text = std::fs::read_to_string(&path).unwrap();
        let start = text.find("p1_m").unwrap();
        let end = text.find("speed_m_s").unwrap();
        std::fs::write(&path, format!("{}{circle}\n{}", &text[..start], &text[end..])).unwrap();
        let out = dir.join(format!("out-{name}"));
        let (code, _, stderr) =
            harness(&["sweep", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
        assert_eq!(code, 0, "{name}: {stderr}");
        let md = std::fs::read_to_string(out.join("table5.md")).unwrap();
        tables.push(md.replace(&format!("## {name} "), "## X "));
    }
    assert_eq!(tables[0], tables[1], "the same runs to the micrometre");

    // One form, whole: mixed or incomplete forms are refused naming the key.
    for (circle, key, says) in [
        (format!("{}\nradius_m = 0.1", p(0.0).replace('[', "p1_m = [")), "radius_m", "not both"),
        ("centre_m = [0.55, 0.0, 0.35]\nnormal = [0, 0, 1]".to_string(), "radius_m", "missing"),
        ("centre_m = [0.55, 0.0, 0.35]\nradius_m = 0.08\nnormal = [0, 0, 0]".to_string(), "normal", "zero"),
        ("tool_roll_rad = 0.1".to_string(), "p1_m", "no circle"),
    ] {
        let path = cp7(&dir, "bad", "\"cp-opt\"", "[layouts.none]", "");
        let text = std::fs::read_to_string(&path).unwrap();
        let (start, end) = (text.find("p1_m").unwrap(), text.find("speed_m_s").unwrap());
        std::fs::write(&path, format!("{}{circle}\n{}", &text[..start], &text[end..])).unwrap();
        let (code, _, stderr) =
            harness(&["run", path.to_str().unwrap(), "--method", "cp-opt", "--layout", "none"]);
        assert_ne!(code, 0, "{circle}");
        assert!(stderr.contains(&format!("[task] {key}")) && stderr.contains(says), "{circle}: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "one line: {stderr}");
    }
}

#[test]
fn scene_draws_the_start_and_measures_what_the_run_measures() {
    // Before: no command showed where the links are; a box was placed by hand-written
    // forward kinematics and three attempts.
    let dir = scratch("workbench", "scene");
    let scenario = repo().join("scenarios/iiwa.toml");
    let out = dir.join("scene");
    let (code, stdout, stderr) =
        harness(&["scene", scenario.to_str().unwrap(), "--layout", "frame", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    let scene: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let png = image::open(out.join("scene.png")).unwrap();
    assert_eq!((png.width(), png.height()), (1200, 900));
    assert!(out.join("scene.svg").is_file() && out.join("assets/three-replay.min.js").is_file());
    let replay = std::fs::read_to_string(out.join("replay.html")).unwrap();
    let data = harness::report::replay::page_data(&replay).unwrap();
    assert!(data["chain"]["joints"].as_array().is_some_and(|j| j.len() == 7), "{data}");
    // Every relative link of the page leads to a file (it once linked back to a report's
    // index.html that a scene folder does not have).
    for link in replay.split(['"', '\'']).filter(|s| s.ends_with(".html") || s.ends_with(".js")) {
        assert!(out.join(link).is_file(), "replay.html links to {link}, which is not there");
    }
    // The start is the run's first sample: the same joint values and the same clearance.
    let (code, _, stderr) = harness(&[
        "run",
        scenario.to_str().unwrap(),
        "--method",
        "cp-opt",
        "--layout",
        "frame",
        "--mode",
        "kinematic",
        "--out",
        dir.join("run").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let series: Vec<std::collections::BTreeMap<String, String>> = typed(&dir.join("run/series.csv"));
    let first = &series[0];
    let fk = &scene["configuration"];
    let ik_args = fk["ik_args"].as_str().unwrap();
    assert!(ik_args.contains(&format!("--psi {:?}", fk["psi_rad"].as_f64().unwrap())), "{ik_args}");
    let psi: f64 = first["psi_rad"].parse().unwrap();
    assert!((fk["psi_rad"].as_f64().unwrap() - psi).abs() < 1e-8, "{fk} vs {psi}");
    let nearest = scene["obstacles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o["distance_m"].as_f64().unwrap())
        .fold(f64::INFINITY, f64::min);
    let clearance_mm: f64 = first["clearance_mm"].parse().unwrap();
    assert!((nearest * 1e3 - clearance_mm).abs() < 6e-4, "scene {nearest} m, run {clearance_mm} mm");
    let (body, layout): (Vec<&serde_json::Value>, Vec<&serde_json::Value>) =
        scene["obstacles"].as_array().unwrap().iter().partition(|o| o["body_link"] == true);
    assert_eq!(layout.len(), 4, "the frame's four bars");
    assert!(
        body.iter().any(|o| o["obstacle"] == "lbr_iiwa_link_0"),
        "the robot's base, a body link: {body:?}"
    );

    // At an instant of a run, and refusals.
    let (code, stdout, stderr) = harness(&[
        "scene",
        scenario.to_str().unwrap(),
        "--layout",
        "frame",
        "--method",
        "cp-opt",
        "--t",
        "20",
        "--mode",
        "kinematic",
        "--out",
        dir.join("at20").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let at: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(at["at"], "cp-opt, t = 20.000 s");
    let row = series.iter().find(|r| r["t_s"] == "20.000").expect("a sample at 20 s");
    assert!(
        (at["configuration"]["psi_rad"].as_f64().unwrap() - row["psi_rad"].parse::<f64>().unwrap()).abs()
            < 1e-8
    );
    let (code, _, stderr) = harness(&["scene", scenario.to_str().unwrap(), "--t", "3"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("--t needs --method"), "{stderr}");
    let (code, _, stderr) = harness(&[
        "scene",
        scenario.to_str().unwrap(),
        "--method",
        "cp-opt",
        "--t",
        "1000",
        "--out",
        dir.join("late").to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("the circle runs from t = 0 to 62.832 s"), "{stderr}");
}

#[test]
fn the_readme_walkthrough_scenario_says_what_the_readme_says() {
    // docs/getting-started.md "Your first scenario": the margin start keeps the arm away from
    // the box (free; without it the margin start is on another branch, farther from the
    // robot's base); from the start farthest from the limits the box takes that branch's psi
    // and the rule starts on the margin start's branch instead, free too.
    let path = repo().join("docs/walkthrough/my_circle.toml");
    let layouts = |path: &std::path::Path| {
        let (code, stdout, stderr) = harness(&["layouts", path.to_str().unwrap()]);
        assert_eq!(code, 0, "{stderr}");
        let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        let layout =
            |name: &str| v["fixed"].as_array().unwrap().iter().find(|l| l["name"] == name).unwrap().clone();
        (layout("none"), layout("box"))
    };
    let psi = |l: &serde_json::Value| l["start"]["psi_rad"].as_f64().unwrap();
    let branch = |l: &serde_json::Value| l["start"]["branch"].as_str().unwrap().to_string();
    let (free, boxed) = layouts(&path);
    assert_eq!(free["classification"]["class"], "free");
    assert_eq!(boxed["classification"]["class"], "free");
    assert!((psi(&free) - 2.094).abs() < 5e-4 && branch(&free) == "s-e-w+", "{free}");
    assert!((psi(&boxed) - 1.134).abs() < 5e-4 && branch(&boxed) == "s-e+w+", "{boxed}");
    // The file's second start rule, alone.
    let dir = scratch("workbench", "walkthrough");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("start_rule = [\"margin\", \"limits\"]", "start_rule = \"limits\"")
        .replace(
            "../../scenarios/robots/kuka_iiwa.urdf",
            &repo().join("scenarios/robots/kuka_iiwa.urdf").display().to_string(),
        );
    let limits = dir.join("my_circle.toml");
    std::fs::write(&limits, text).unwrap();
    let (free, boxed) = layouts(&limits);
    assert_eq!(free["classification"]["class"], "free");
    assert_eq!(boxed["classification"]["class"], "free");
    assert!((psi(&free) - 1.571).abs() < 5e-4 && branch(&free) == "s+e+w+", "{free}");
    assert!((psi(&boxed) - 1.065).abs() < 5e-4 && branch(&boxed) == "s-e+w+", "{boxed}");
}

#[test]
fn layouts_warns_of_a_start_on_an_ik_branch_boundary() {
    // Before: a vertical circle for the Panda whose start has the wrist at its singular value
    // loaded silently; every method then changed branch (cp-opt 1186 mm, flagged).
    let dir = scratch("workbench", "boundary");
    let text = format!(
        "[robot]\nurdf = \"{}\"\n[task]\ncentre_m = [0.5, 0.0, 0.4]\nradius_m = 0.08\nnormal = [0, {{}}, 0]\n\
         speed_m_s = 0.02\nteaching_points = 6\ntool_axis = \"normal\"\n[layouts.none]\n\
         [method]\nstart_rule = \"limits\"\n",
        repo().join("scenarios/robots/franka_panda.urdf").display()
    );
    let mut warned = Vec::new();
    for y in ["1", "-1"] {
        let path = dir.join(format!("y{y}.toml"));
        std::fs::write(&path, text.replace("{}", y)).unwrap();
        let (code, stdout, stderr) = harness(&["layouts", path.to_str().unwrap()]);
        assert_eq!(code, 0, "{stderr}");
        let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        warned.push(v["fixed"][0]["start"]["warning"].as_str().map(str::to_string));
    }
    assert!(warned[0].as_deref().is_some_and(|w| w.contains("boundary between IK branches")), "{warned:?}");
    assert_eq!(warned[1], None, "the other side of the same circle starts inside a branch");
}
