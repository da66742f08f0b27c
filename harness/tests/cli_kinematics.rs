//! The `harness robot | fk | ik` subcommands: JSON on stdout, exit codes, one-line errors.

use std::process::Command;

use serde_json::Value;

fn robot(file: &str) -> String {
    format!("{}/../scenarios/robots/{file}", env!("CARGO_MANIFEST_DIR"))
}

fn harness(args: &[&str]) -> (i32, Value, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_harness")).args(args).output().unwrap();
    let stdout = String::from_utf8(out.stdout).unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    let json = if stdout.trim().is_empty() { Value::Null } else { serde_json::from_str(&stdout).unwrap() };
    (out.status.code().unwrap(), json, stderr)
}

#[test]
fn robot_lists_joints_planes_and_redundancy_joint() {
    let (code, json, _) = harness(&["robot", "--robot", &robot("kuka_iiwa.urdf")]);
    assert_eq!(code, 0);
    assert_eq!(json["joints"].as_array().unwrap().len(), 7);
    assert_eq!(json["redundancy_joint"], "lbr_iiwa_joint_3");
    let planes = json["planes"].as_array().unwrap();
    assert_eq!(planes.len(), 4);
    assert_eq!(planes[1]["joints"], serde_json::json!(["lbr_iiwa_joint_3", "lbr_iiwa_joint_4"]));
    assert_eq!(planes[1]["kind"], "real");
}

#[test]
fn fk_then_ik_round_trips_on_the_command_line() {
    let q = [0.3, -0.4, 0.5, -1.2, 0.4, 1.1, -0.6];
    let q_arg = q.map(|v| v.to_string()).join(",");
    let urdf = robot("franka_panda.urdf");
    let (code, fk, _) = harness(&["fk", "--robot", &urdf, "--q", &q_arg]);
    assert_eq!(code, 0);
    let pos: Vec<String> = fk["position_m"].as_array().unwrap().iter().map(|v| v.to_string()).collect();
    let rot: Vec<String> = fk["rotation"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|row| row.as_array().unwrap().iter().map(|v| v.to_string()))
        .collect();
    let (code, ik, stderr) = harness(&[
        "ik",
        "--robot",
        &urdf,
        "--position",
        &pos.join(","),
        "--rotation",
        &rot.join(","),
        "--psi",
        "-0.6",
        "--all",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let solutions = ik["solutions"].as_array().unwrap();
    let found = solutions.iter().any(|s| {
        let got: Vec<f64> = s["q"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        got.iter().zip(q).all(|(a, b)| (a - b).abs() < 1e-8)
    });
    assert!(found, "{ik}");
    for s in solutions {
        assert!(s["branch"].as_str().unwrap().starts_with('s'));
    }
    // Without --psi: one solution, the psi chosen for the limit margin.
    let (code, best, _) =
        harness(&["ik", "--robot", &urdf, "--position", &pos.join(","), "--rotation", &rot.join(",")]);
    assert_eq!(code, 0);
    assert_eq!(best["solutions"].as_array().unwrap().len(), 1);
    assert!(best["solutions"][0]["limit_margin_rad"].as_f64().unwrap() > 0.0);
}

#[test]
fn errors_are_one_line_with_exit_codes() {
    let urdf = robot("cp7.urdf");
    let (code, json, stderr) = harness(&[
        "ik",
        "--robot",
        &urdf,
        "--position",
        "5,0,0",
        "--rotation",
        "1,0,0,0,1,0,0,0,1",
        "--psi",
        "0",
    ]);
    assert_eq!(code, 1);
    assert!(json.is_null());
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("unreachable"), "{stderr}");

    let (code, _, stderr) = harness(&["fk", "--robot", &urdf, "--q", "1,2"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("--q needs 7"), "{stderr}");

    let (code, _, stderr) = harness(&["robot", "--robot", "no/such.urdf"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("no/such.urdf"), "{stderr}");

    let (code, _, stderr) =
        harness(&["ik", "--robot", &urdf, "--position", "0.5,0,0.5", "--rotation", "1,0,0,0,2,0,0,0,1"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("rotation"), "{stderr}");
}

#[test]
fn clear_swings_the_arm_out_of_the_window() {
    let obstacles = format!("{}/../scenarios/obstacles/cp7_window.toml", env!("CARGO_MANIFEST_DIR"));
    let args = [
        "clear",
        "--robot",
        &robot("cp7.urdf"),
        "--obstacles",
        &obstacles,
        "--position",
        "0.72446,0.22321,0.65776",
        "--rotation",
        "-0.86712,0.17348,0.46691,0.39702,-0.32535,0.85821,0.30079,0.92954,0.21324",
        "--psi-prev",
        "0",
    ];
    let (code, json, stderr) = harness(&args);
    assert_eq!(code, 0, "{stderr}");
    assert!(json["psi"].as_f64().unwrap().abs() > 0.1, "psi must move off 0: {json}");
    assert!(json["min_clearance_m"].as_f64().unwrap() >= 0.0);
    assert_eq!(json["planes"].as_array().unwrap().len(), 4);
}

#[test]
fn a_broken_obstacle_file_names_file_line_and_key() {
    let dir = std::env::temp_dir().join(format!("harness-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bad.toml");
    std::fs::write(
        &file,
        "[[boxes]]\nname = \"b\"\ncentre_m = [0, 0, 0]\nsize_m = [0.1, 0.1, 0.1]\ncolor = \"red\"\n",
    )
    .unwrap();
    let (code, _, stderr) = harness(&[
        "clear",
        "--robot",
        &robot("cp7.urdf"),
        "--obstacles",
        file.to_str().unwrap(),
        "--position",
        "0.5,0,0.5",
        "--rotation",
        "1,0,0,0,1,0,0,0,1",
    ]);
    assert_eq!(code, 2);
    assert!(stderr.contains("bad.toml") && stderr.contains("line 5") && stderr.contains("color"), "{stderr}");
}

#[test]
fn run_writes_the_series_and_the_summary() {
    let scenario = format!("{}/../scenarios/paper.toml", env!("CARGO_MANIFEST_DIR"));
    let out = std::env::temp_dir().join(format!("harness-run-{}", std::process::id()));
    let args = [
        "run",
        &scenario,
        "--method",
        "cp-opt",
        "--layout",
        "none",
        "--step-period",
        "0.75",
        "--mode",
        "kinematic",
        "--out",
        out.to_str().unwrap(),
    ];
    let (code, json, stderr) = harness(&args);
    assert_eq!(code, 0, "{stderr}");
    for key in [
        "err_max_mm",
        "err_rms_mm",
        "path_err_max_mm",
        "ori_err_max_deg",
        "min_clearance_mm",
        "contacts",
        "max_joint_speed_rad_s",
        "max_joint_accel_rad_s2",
        "limits_respected",
        "branch_jumps",
        "segments",
    ] {
        assert!(json["metrics"].get(key).is_some(), "summary lacks metrics.{key}: {json}");
        // Issue 19: one copy of each metric (today's summary also repeats them at the top).
        assert!(json.get(key).is_none(), "summary repeats {key} at the top level: {json}");
    }
    assert_eq!(json["status"], "ok");
    assert_eq!(json["completed"], true);
    assert_eq!(json["metrics"]["segments"].as_array().unwrap().len(), 8);
    assert!(json["metrics"]["err_max_mm"].as_f64().unwrap() < 0.5);
    let series = std::fs::read_to_string(out.join("series.csv")).unwrap();
    assert!(series.starts_with("t_s,target_x_m"));
    assert!(series.lines().count() > 1000);
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(written["run"]["method"], "cp-opt");
    // Bad input is exit code 2 with the reason.
    let (code, _, stderr) =
        harness(&["run", &scenario, "--method", "cp", "--layout", "nope", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(stderr.contains("nope"), "{stderr}");
}

#[test]
fn issue_20_fk_prints_psi_branch_and_the_ik_arguments_that_solve_back() {
    // Before: fk printed the rotation as nested rows while ik wanted nine flat values, no psi
    // and no branch, and accepted joint values outside the limits silently.
    for file in ["kuka_iiwa.urdf", "xarm7.urdf"] {
        let urdf = robot(file);
        // Inside the limits, away from the middle (where wrist and elbow can be singular).
        let (_, r, _) = harness(&["robot", "--robot", &urdf]);
        let limits = r["limits"].as_array().unwrap();
        let q: [f64; 7] = std::array::from_fn(|i| {
            let (lo, hi) =
                (limits[i]["lower_rad"].as_f64().unwrap(), limits[i]["upper_rad"].as_f64().unwrap());
            0.5 * (lo + hi) + [0.3, -0.25, 0.2, -0.3, 0.25, 0.3, -0.2][i] * (hi - lo) * 0.5
        });
        let q_arg = q.map(|v| v.to_string()).join(",");
        let (code, fk, _) = harness(&["fk", "--robot", &urdf, "--q", &q_arg]);
        assert_eq!(code, 0);
        assert!(fk["branch"].is_string(), "{file}: {fk}");
        assert_eq!(fk["rotation_row_major"].as_array().unwrap().len(), 9);
        assert_eq!(fk["warnings"].as_array().unwrap().len(), 0);
        let out = Command::new(env!("CARGO_BIN_EXE_harness"))
            .args(["fk", "--robot", &urdf, "--q", &q_arg, "--ik-args"])
            .output()
            .unwrap();
        let args: Vec<String> =
            String::from_utf8(out.stdout).unwrap().split_whitespace().map(str::to_string).collect();
        // Exactly the printed arguments: one solution, q itself.
        let mut ik_args = vec!["ik".to_string(), "--robot".into(), urdf.clone()];
        ik_args.extend(args);
        let refs: Vec<&str> = ik_args.iter().map(String::as_str).collect();
        let (code, ik, stderr) = harness(&refs);
        assert_eq!(code, 0, "{file}: {stderr}");
        assert_eq!(ik["solutions"].as_array().unwrap().len(), 1, "{file}: {ik}");
        let back = ik["solutions"].as_array().unwrap().iter().find(|s| {
            let got: Vec<f64> = s["q"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            got.iter().zip(q).all(|(a, b)| (a - b).abs() < 1e-6)
        });
        let back = back.unwrap_or_else(|| panic!("{file}: q not among {ik}"));
        assert_eq!(back["branch"], fk["branch"], "{file}");
        assert_eq!(back["psi"].as_f64().unwrap(), fk["psi_rad"].as_f64().unwrap());
    }
    let (code, fk, _) = harness(&["fk", "--robot", &robot("kuka_iiwa.urdf"), "--q", "0,0,0,-2.5,0,0,0"]);
    assert_eq!(code, 0);
    let warnings = fk["warnings"].as_array().unwrap();
    assert_eq!(warnings.len(), 1);
    assert!(warnings[0].as_str().unwrap().starts_with("lbr_iiwa_joint_4: -2.5 rad outside"), "{warnings:?}");
}

#[test]
fn issue_20_robot_pretty_is_a_readable_page_that_explains_its_fields() {
    // Before: one 3.5 KB JSON line whose bias_m, kind and branch names were not explained.
    let out = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["robot", "--robot", &robot("kuka_iiwa.urdf"), "--pretty"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let page = String::from_utf8(out.stdout).unwrap();
    for expected in [
        "Redundancy joint (its angle is psi): lbr_iiwa_joint_3",
        "real = every joint centre in the plane, virtual = offset sideways by bias",
        "IK branches are named s+-e+-w+-",
        "lbr_iiwa_joint_4",
    ] {
        assert!(page.contains(expected), "missing {expected:?} in\n{page}");
    }
    assert!(page.lines().count() > 20 && page.lines().all(|l| l.len() < 400), "{page}");
}
