//! Paths other than the circle (issue 52): a polyline from a CSV on a robot of its own runs
//! every method on both plants and writes pieces.csv; every bad input is refused in one line
//! that names the file, the line and the key, and the piece or corner.

mod common;

use common::{harness, repo, rows, scratch};

/// A scenario `name` in `dir` on `urdf` with the `[task]` lines `task` (any path keys).
fn scenario(dir: &std::path::Path, name: &str, urdf: &str, task: &str, modes: &str) -> std::path::PathBuf {
    let text = format!(
        r#"name = "{name}"
[robot]
urdf = "{urdf}"
[task]
{task}
teaching_points = 6
[layouts.none]
[sweep]
methods = ["common", "cp", "cp-opt", "diffik"]
step_periods_s = [0.75]
modes = [{modes}]
"#,
        urdf = repo().join(urdf).display()
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_polyline_from_a_csv_runs_every_method_on_both_plants_with_its_pieces() {
    let dir = scratch("task_paths", "csv");
    // Three legs, the orientation from the file at each point (tool z down, turning 0.3 rad
    // about it along the way).
    std::fs::write(
        dir.join("seam.csv"),
        "x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad\n0.55,0.10,0.40,3.14159,0,0\n0.60,-0.05,0.40,3.14159,0,0.1\n0.50,-0.12,0.42,3.14159,0,0.2\n0.48,0.0,0.46,3.14159,0,0.3\n",
    )
    .unwrap();
    let path = scenario(
        &dir,
        "csv",
        "scenarios/robots/kuka_iiwa.urdf",
        "path = \"file\"\nfile = \"seam.csv\"\nblend_radius_m = 0.01\nspeed_m_s = 0.03\naccel_m_s2 = 0.1\nplausible_error_m = 0.05",
        "\"kinematic\", \"physics\"",
    );
    let out = dir.join("out");
    let (code, _, stderr) =
        harness(&["sweep", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 0, "{stderr}");
    let runs = rows(&out.join("runs.csv"));
    assert_eq!(runs.len(), 10, "five method rows on two plants");
    for r in &runs {
        assert_eq!(r["status"], "ok", "{}: {}", r["method_label"], r["flags"]);
        assert_eq!(r["path"], "file");
        assert_eq!(r["radius_m"], "", "a radius only for circles");
        let length: f64 = r["path_length_m"].parse().unwrap();
        assert!(length > 0.3 && length < 0.4, "{length}");
    }
    let pieces = rows(&out.join("pieces.csv"));
    // Three lines and two blends per run.
    assert_eq!(pieces.len(), 10 * 5);
    let kinds: Vec<&str> = pieces.iter().take(5).map(|p| p["kind"].as_str()).collect();
    assert_eq!(kinds, ["line", "blend", "line", "blend", "line"]);
    let total: f64 = pieces.iter().take(5).map(|p| p["length_m"].parse::<f64>().unwrap()).sum();
    assert!((total - runs[0]["path_length_m"].parse::<f64>().unwrap()).abs() < 1e-5);
    let md = std::fs::read_to_string(out.join("table5.md")).unwrap();
    assert!(md.contains("# Per piece") && md.contains("2 blend"), "{md}");
}

#[test]
fn a_seam_with_a_surface_normal_per_leg_turns_the_torch_between_them() {
    // A weld along a plate (normal up), then up a slope (normal tilted 30 deg): the torch
    // turns from one normal to the other through the blend.
    let dir = scratch("task_paths", "normals");
    let task = "path = \"segments\"\nstart_m = [0.6, 0.1, 0.4]\nsegments = [{ line = true, to_m = [0.6, -0.05, 0.4], surface_normal_m = [0, 0, 1] }, { line = true, to_m = [0.5, -0.05, 0.45], surface_normal_m = [-0.5, 0, 0.866] }]\nblend_radius_m = 0.01\nspeed_m_s = 0.02\naccel_m_s2 = 0.1\ntool_axis = \"seam\"\nwork_angle_rad = 0.3\ntool_roll_rad = -1.5707963267948966\nplausible_error_m = 0.05";
    let path = scenario(&dir, "normals", "scenarios/robots/kuka_iiwa.urdf", task, "\"kinematic\"");
    let out = dir.join("out");
    let (code, _, stderr) =
        harness(&["sweep", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 0, "{stderr}");
    let runs = rows(&out.join("runs.csv"));
    let diffik = runs.iter().find(|r| r["method_label"] == "diffik (ours)").unwrap();
    assert_eq!(diffik["status"], "ok", "{}", diffik["flags"]);
    // The torch turns by about 90 degrees in the 16 mm blend (0.8 s): resolved-rate control
    // lags it by under a degree.
    assert!(diffik["ori_err_max_deg"].parse::<f64>().unwrap() < 1.0, "it follows the turning torch");
}

#[test]
fn every_bad_path_is_refused_in_one_line_naming_its_place() {
    let dir = scratch("task_paths", "bad");
    std::fs::write(dir.join("short.csv"), "0.5,0,0.3\n0.5,0.1\n").unwrap();
    std::fs::write(dir.join("one.csv"), "x_m,y_m,z_m\n0.5,0,0.3\n").unwrap();
    std::fs::write(dir.join("nan.csv"), "0.5,0,0.3\n0.5,0.1,NaN\n").unwrap();
    let line = "path = \"line\"\nfrom_m = [0.5, 0.1, 0.3]\nto_m = [0.5, -0.1, 0.3]\nspeed_m_s = 0.02";
    let bent = "path = \"segments\"\nstart_m = [0.5, 0.1, 0.3]\nsegments = [{ line = true, to_m = [0.5, -0.1, 0.3] }, { line = true, to_m = [0.4, -0.1, 0.35] }, { line = true, to_m = [0.4, 0.0, 0.45] }]\nspeed_m_s = 0.02\naccel_m_s2 = 0.1";
    let cases: Vec<(String, &str, &str)> = vec![
        (
            "path = \"line\"\nfrom_m = [0.5, 0.1, 0.3]\nto_m = [0.5, 0.1, 0.3]\nspeed_m_s = 0.02\naccel_m_s2 = 0.1".into(),
            "[task] to_m",
            "piece 1 (line): a line of zero length",
        ),
        (
            "path = \"arc\"\np1_m = [0.5, 0.1, 0.3]\nvia_m = [0.5, 0.0, 0.3]\np3_m = [0.5, -0.1, 0.3]\nspeed_m_s = 0.02\naccel_m_s2 = 0.1".into(),
            "[task] p3_m",
            "collinear",
        ),
        (
            format!("{bent}\nblend_radius_m = 0.5"),
            "[task] blend_radius_m",
            "corner 1 (between piece 1 and piece 2)",
        ),
        (format!("{bent}\nblend_radius_m = 0.5"), "[task] blend_radius_m", "at every blended corner alike"),
        (format!("{bent}\ntool_axis = \"normal\""), "[task] tool_axis", "leaves the plane"),
        (format!("{line}\naccel_m_s2 = 0.1\ntool_axis = \"radial\""), "[task] tool_axis", "radial"),
        (line.into(), "[task] accel_m_s2", "starts and ends at rest"),
        (
            "path = \"file\"\nfile = \"short.csv\"\nspeed_m_s = 0.02\naccel_m_s2 = 0.1".into(),
            "short.csv:2",
            "2 values",
        ),
        (
            "path = \"file\"\nfile = \"one.csv\"\nspeed_m_s = 0.02\naccel_m_s2 = 0.1".into(),
            "one.csv",
            "at least two",
        ),
        (
            "path = \"file\"\nfile = \"nan.csv\"\nspeed_m_s = 0.02\naccel_m_s2 = 0.1".into(),
            "nan.csv:2",
            "finite",
        ),
        (format!("{line}\naccel_m_s2 = 0.1\np2_m = [0.5, 0, 0.3]"), "[task] p2_m", "belongs to path = \"circle\""),
        (
            // Four legs and three blends: seven pieces for six teaching points.
            format!(
                "{}\nblend_radius_m = 0.01\nteaching_points_at = \"pieces\"",
                bent.replace("to_m = [0.4, 0.0, 0.45] }]", "to_m = [0.4, 0.0, 0.45] }, { line = true, to_m = [0.45, 0.05, 0.45] }]")
            ),
            "[task] teaching_points",
            "the path has 7 pieces",
        ),
        (
            bent.replace("{ line = true, to_m = [0.5, -0.1, 0.3] }", "{ line = true, to_m = [0.5, -0.1, 0.3], surface_normal_m = [0, 0, 1] }"),
            "[task] segments (segment 1)",
            "belongs to tool_axis = \"seam\"",
        ),
    ];
    for (k, (task, place, says)) in cases.iter().enumerate() {
        let path = scenario(&dir, &format!("bad{k}"), "scenarios/robots/cp7.urdf", task, "\"kinematic\"");
        let (code, _, stderr) =
            harness(&["run", path.to_str().unwrap(), "--method", "cp", "--layout", "none"]);
        assert_ne!(code, 0, "{task}");
        assert!(stderr.contains(place) && stderr.contains(says), "case {k}: {task}\n{stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "one line: {stderr}");
        let file = format!("bad{k}.toml:");
        assert!(stderr.contains(&file) || stderr.contains(".csv"), "names the file: {stderr}");
    }
}

#[test]
fn a_path_out_of_reach_fails_its_runs_where_it_leaves_the_reach() {
    // Unlike the circle (refused at load), a path is the user's task as it is: each run fails
    // with its place, the scenario warns once, the sweep says runs failed.
    let dir = scratch("task_paths", "reach");
    let task = "path = \"line\"\nfrom_m = [0.5, 0.1, 0.3]\nto_m = [1.5, 0.1, 0.3]\nspeed_m_s = 0.02\naccel_m_s2 = 0.1";
    let path = scenario(&dir, "far", "scenarios/robots/cp7.urdf", task, "\"kinematic\"");
    let out = dir.join("out");
    let (code, _, stderr) =
        harness(&["sweep", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("[task] path: the path leaves the arm's reach at t = ")
            && stderr.contains("its runs fail there"),
        "{stderr}"
    );
    let runs = rows(&out.join("runs.csv"));
    assert_eq!(runs.len(), 5);
    for r in &runs {
        assert_eq!(r["status"], "failed");
        assert!(
            r["error"].contains("piece 1 (line)") && r["error"].contains("% of the path, s = "),
            "{}",
            r["error"]
        );
        assert_eq!(r["err_max_mm"], "", "a failed run has no metric");
    }
}

#[test]
fn check_compares_pieces_piece_by_piece() {
    let dir = scratch("task_paths", "check");
    let task = "path = \"segments\"\nstart_m = [0.55, 0.1, 0.42]\nsegments = [{ line = true, to_m = [0.55, 0.1, 0.32] }, { line = true, to_m = [0.5, -0.05, 0.42] }]\nblend_radius_m = 0.02\nspeed_m_s = 0.03\naccel_m_s2 = 0.1\nplausible_error_m = 0.05";
    let path = scenario(&dir, "chk", "scenarios/robots/cp7.urdf", task, "\"kinematic\"");
    let out = dir.join("out");
    let (code, _, stderr) =
        harness(&["sweep", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 0, "{stderr}");
    let golden = dir.join("golden");
    assert_eq!(harness(&["bless", out.to_str().unwrap(), "--golden", golden.to_str().unwrap()]).0, 0);
    assert!(golden.join("pieces.csv").is_file(), "bless keeps pieces.csv");
    let check = || harness(&["check", out.to_str().unwrap(), "--golden", golden.to_str().unwrap()]);
    let (code, stdout, _) = check();
    assert_eq!(code, 0);
    assert!(stdout.contains("pieces (pieces.csv)"), "{stdout}");
    // A golden blend edited to a micrometre: the new sweep's error there grew.
    let text = std::fs::read_to_string(golden.join("pieces.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = header.iter().position(|h| *h == "err_max_mm").unwrap();
    let row = lines.iter().position(|l| l.contains(",2,blend,")).unwrap();
    let mut cells: Vec<String> = lines[row].split(',').map(str::to_string).collect();
    cells[col] = "0.001000".into();
    lines[row] = cells.join(",");
    std::fs::write(golden.join("pieces.csv"), lines.join("\n") + "\n").unwrap();
    let (code, _, err) = check();
    assert_eq!(code, 1);
    assert!(
        err.contains("pieces.csv") && err.contains("piece 2 (blend)") && err.contains("err_max_mm"),
        "{err}"
    );
}
