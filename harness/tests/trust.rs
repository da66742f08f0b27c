//! Issue 19: numbers that cannot mislead. One test per point of the issue; each says what the
//! harness did before (which made it fail on that behaviour).

mod common;

use std::path::{Path, PathBuf};

use common::{cp7, harness, repo, rows, scratch};

fn sweep(target: &Path, out: &Path, extra: &[&str]) -> (i32, String, String) {
    let mut args = vec!["sweep", target.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"];
    args.extend_from_slice(extra);
    harness(&args)
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// cp7 with a window no band of feasible psi gets it past (`common::WALL`),
/// kinematic `cp`: a run that fails, saying where the longest band closes.
fn xarm_wall(dir: &Path) -> PathBuf {
    let text = format!(
        r#"name = "wall"
[robot]
urdf = "{urdf}"
[task]
p1_m = [0.6470142500145333, 0.0, 0.32574643749636667]
p2_m = [0.4994646902069464, 0.08619785339595142, 0.35401404210866827]
p3_m = [0.5035210597785205, -0.08619785339595137, 0.370239520394965]
speed_m_s = 0.01
tool_axis = "normal"
{wall}[sweep]
methods = ["cp"]
step_periods_s = [0.75]
modes = ["kinematic"]
"#,
        urdf = repo().join("scenarios/robots/cp7.urdf").display(),
        wall = common::WALL
    );
    let path = dir.join("wall.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Before: a failed run had `err_max_mm 0.000000`, `collision_free true`, `limits_respected
/// true`, `contacts 0`, and `harness run` repeated every metric at the top level of its summary.
#[test]
fn a_failed_run_has_no_metric_and_no_boolean_that_reads_as_success() {
    let dir = scratch("trust", "failed");
    let path = xarm_wall(&dir);
    let out = dir.join("out");
    // A failed run makes the exit status 1 (before: 0), after every output is written;
    // --allow-failures makes it 0.
    let (code, _, err) = sweep(&path, &dir.join("strict"), &[]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("runs failed") && dir.join("strict/runs.csv").is_file(), "{err}");
    let (code, _, err) = sweep(&path, &out, &["--allow-failures"]);
    assert_eq!(code, 0, "{err}");
    let runs = rows(&out.join("runs.csv"));
    assert_eq!(runs.len(), 1, "a failed run is one row, not one per segment: {runs:?}");
    let r = &runs[0];
    for empty in [
        "err_max_mm",
        "err_rms_mm",
        "err_max_after_start_mm",
        "min_clearance_mm",
        "contacts",
        "collision_free",
        "limits_respected",
        "torque_saturations",
        "branch_jumps",
    ] {
        assert_eq!(r[empty], "", "{empty} of a failed run: {r:?}");
    }
    assert_eq!((r["completed"].as_str(), r["status"].as_str()), ("false", "failed"));
    // Its place: where the longest band of feasible psi closes.
    assert!(r["error"].contains("closes at t = 47.1 s, segment 7 (75% of the circle)"), "{}", r["error"]);
    let summary = json(&out.join("summary.json"));
    assert!(summary["runs"][0]["metrics"].is_null() && summary["runs"][0]["status"] == "failed");
    assert!(summary["runs"][0]["counters"]["psi_jumps"].is_null());
    let md = std::fs::read_to_string(out.join("table5.md")).unwrap();
    let row = md.lines().find(|l| l.starts_with("| cp |")).unwrap();
    assert!(
        row.contains("| failed | - | - | - | - | error: infeasible: no band of feasible psi"),
        "the message in the text column: {row}"
    );
    // `harness run`: exit 1, metrics null, no top-level copies.
    let run_out = dir.join("run");
    let (code, _, _) = harness(&[
        "run",
        path.to_str().unwrap(),
        "--method",
        "cp",
        "--layout",
        "wall",
        "--mode",
        "kinematic",
        "--out",
        run_out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    let s = json(&run_out.join("summary.json"));
    assert!(s["metrics"].is_null() && s.get("err_max_mm").is_none() && s["status"] == "failed", "{s}");
}

/// Before: a circle partly out of reach loaded; cp and cp-opt failed and common and diffik
/// came back `ok` with how far they got (5 and 110 mm).
#[test]
fn a_circle_out_of_reach_is_refused_at_load_with_its_place() {
    let dir = scratch("trust", "reach");
    let path = cp7(&dir, "far", "\"cp\"", "[layouts.none]", "");
    let text = std::fs::read_to_string(&path).unwrap().replace("[0.6470142500145333", "[0.9470142500145333");
    std::fs::write(&path, text).unwrap();
    let (code, _, err) = harness(&["layouts", path.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("far.toml:5: [task] p1_m: the circle leaves the arm's reach at t = "), "{err}");
    assert!(err.contains("segment") && err.contains("unreachable"), "{err}");
}

/// Before: a run that the kinematic mode flags for leaving its joint limits read `ok`,
/// `limits_respected = true`, in physics: the simulator's limit constraint held the joint at
/// exactly its limit (panda_joint2 at -1.8326 rad for 4 s of the circle, the command still
/// driving it on), and "outside by more than 1e-6 rad" never held (a new user's trial: the
/// Panda, a box over its forearm, `common`).
#[test]
fn a_joint_held_at_its_limit_in_physics_is_flagged_as_the_kinematic_mode_flags_it() {
    let dir = scratch("trust", "limit_stop");
    let urdf = repo().join("scenarios/robots/franka_panda.urdf");
    let path = dir.join("stop.toml");
    std::fs::write(
        &path,
        format!(
            r#"name = "stop"
[robot]
urdf = "{}"
[task]
centre_m = [0.45, -0.10, 0.40]
radius_m = 0.08
normal = [0, 0, 1]
speed_m_s = 0.02
tool_axis = "normal"
teaching_points = 6
[[layouts.box.boxes]]
name = "block"
centre_m = [0.26, -0.18, 0.66]
size_m = [0.10, 0.10, 0.10]
[sweep]
methods = ["common"]
step_periods_s = [0.5]
layouts = ["box"]
modes = ["kinematic", "physics"]
[method]
# The start farthest from the limits, which the box pushes onto joint 2's (the margin
# start keeps clear of it).
start_rule = "limits"
"#,
            urdf.display()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let (code, _, err) = sweep(&path, &out, &[]);
    assert_eq!(code, 0, "{err}");
    let runs = rows(&out.join("runs.csv"));
    assert_eq!(runs.len(), 2);
    for r in &runs {
        assert_eq!((r["status"].as_str(), r["limits_respected"].as_str()), ("flagged", "false"), "{r:?}");
        assert!(r["flags"].contains("joint panda_joint2"), "{}", r["flags"]);
    }
    let physics = runs.iter().find(|r| r["plant"] == "physics").unwrap();
    assert!(physics["flags"].contains("at its limit -1.8326 rad"), "{}", physics["flags"]);
}

/// Before: a run that left its joint limits printed as a result: one of the bundled random
/// layouts (`families.toml`, `rand#112`) makes every method swing psi past the limits in the
/// kinematic mode, and Table 5 showed 527 mm for cp-opt with nothing else.
#[test]
fn a_run_that_leaves_its_joint_limits_is_flagged_in_every_table_and_the_report() {
    // Since issue 33 the configuration-plane methods keep to a band of feasible psi; resolved-
    // rate control without its null-space task does not: on the test arm with offsets
    // (harness/tests/robots/o7.urdf) and a box beside its elbow it drives o7_w0 onto its stop.
    let dir = scratch("trust", "limits");
    let path = common::o7(
        &dir,
        "limits",
        r#""cp-opt", "diffik""#,
        common::O7_BOX,
        "[method]\ndiffik_at_step_period = false\ndiffik_null_gain = 0.0\nstart_rule = \"limits\"",
    );
    let out = dir.join("out");
    let (code, _, err) = sweep(&path, &out, &["--plot"]);
    assert_eq!(code, 0, "a flagged run is not a failed one: {err}");
    let all = rows(&out.join("runs.csv"));
    let cp_opt = all.iter().find(|r| r["method"] == "cp-opt").unwrap();
    assert_eq!((cp_opt["status"].as_str(), cp_opt["limits_respected"].as_str()), ("ok", "true"));
    let opt = all.iter().find(|r| r["method"] == "diffik").unwrap();
    assert_eq!(opt["status"], "flagged");
    assert_eq!(opt["limits_respected"], "false");
    assert!(opt["limit_violations"].parse::<usize>().unwrap() > 0);
    assert!(opt["flags"].contains("joint o7_w0") && opt["flags"].contains("segment"), "{}", opt["flags"]);
    let t5 = rows(&out.join("table5.csv")).into_iter().find(|r| r["method"] == "diffik (ours)").unwrap();
    // diffik also touches the box there (a flag of its own, first in the cell).
    assert!(
        t5["status"].starts_with("flagged: ") && t5["status"].contains("joint limits reached or left"),
        "{}",
        t5["status"]
    );
    let md = std::fs::read_to_string(out.join("table5.md")).unwrap();
    let line = md.lines().find(|l| l.starts_with("| diffik (ours) |")).unwrap();
    assert!(line.contains(&format!("limits {}", opt["limit_violations"])), "{line}");
    let flagged = rows(&out.join("runs.csv")).iter().filter(|r| r["status"] == "flagged").count();
    assert_eq!(json(&out.join("summary.json"))["runs_flagged"], flagged);
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let summary_row = html
        .lines()
        .find(|l| l.contains("<tr class=\"flagged\"><td class=\"text\">limits (o7)"))
        .expect("flagged summary row");
    assert!(!summary_row.contains(">diffik (ours)<"), "a flagged run is never the best: {summary_row}");
}

/// Before: nothing looked at the IK branch of the recorded configurations.
#[test]
fn a_change_of_ik_branch_is_counted_with_its_time() {
    use harness::run::closed_loop::{RunRecord, Sample};
    let sc = harness::scenario::Scenario::load(&repo().join("scenarios/iiwa.toml")).unwrap();
    let model = &sc.model;
    let task = sc.task("none").unwrap();
    let q = planner::JointVector::from_column_slice(&[0.2, 0.6, 0.3, -1.2, 0.4, 0.9, 0.1]);
    let here = model.branch_at(&q, 0.02).expect("clearly on a branch");
    let flipped = planner::Branch { wrist: !here.wrist, ..here };
    let other = model.ik(&model.fk(&q), q[model.redundancy_joint()], flipped).unwrap();
    assert_eq!(model.branch_at(&other, 0.02), Some(flipped));
    let sample = |t: f64, q: planner::JointVector| Sample {
        t_s: t,
        target_m: nalgebra::Vector3::zeros(),
        actual_m: nalgebra::Vector3::zeros(),
        err_m: 0.0,
        path_err_m: 0.0,
        ori_err_rad: 0.0,
        q,
        qdot: planner::JointVector::zeros(),
        qdot_cmd: planner::JointVector::zeros(),
        psi_rad: 0.0,
        clearance_m: f64::INFINITY,
        contacts: 0,
        avoiding: false,
        torque_nm: None,
    };
    let samples = (0..20).map(|k| sample(k as f64, if k < 10 { q } else { other })).collect();
    let record = RunRecord { samples, completed: true, ..RunRecord::default() };
    let m = harness::run::metrics::Metrics::of(&record, &task).unwrap();
    assert_eq!(m.branch_jumps, 1);
    let first = m.first_branch_jump.unwrap();
    assert!(first.contains(&format!("{here} to {flipped} at t = 10.000 s, segment 2")), "{first}");
    assert_eq!(
        harness::run::summary::RunStatus::of(Some(
            &harness::run::metrics::Metrics::of(&record, &task).unwrap()
        )),
        harness::run::summary::RunStatus::Flagged
    );
}

/// Before: `via` given to a sweep of cp alone loaded silently, and three values of
/// `compensation_gain` that all gave cp-opt 0.086520 mm made one of them "best".
#[test]
fn tunables_no_method_reads_are_refused_and_values_without_effect_are_no_choice() {
    let dir = scratch("trust", "tunables");
    let path = cp7(&dir, "via", "\"cp\"", "[layouts.none]", "[method]\nvia = \"rest\"");
    let (code, _, err) = harness(&["layouts", path.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains(":15: [method] via: no method of the sweep (cp) reads it; it is read by common"),
        "{err}"
    );
    let path = cp7(
        &dir,
        "gain",
        "\"cp\", \"cp-opt\"",
        "[layouts.none]",
        // With our end-of-step landing, cp-opt's gain is only a first guess the landing corrects.
        "[method]\ncompensation_gain = [0.5, 1.0, 1.5]\nend_of_step_corrections = 2",
    );
    let out = dir.join("out");
    let (code, _, err) = sweep(&path, &out, &["--plot"]);
    assert_eq!(code, 0, "{err}");
    let md = std::fs::read_to_string(out.join("table5.md")).unwrap();
    assert!(md.contains("`compensation_gain` (0.5, 1.0, 1.5) has no effect on cp-opt"), "{md}");
    assert!(md.contains("`compensation_gain` (0.5, 1.0, 1.5) changes cp in gain by up to"), "{md}");
    let effects = json(&out.join("summary.json"))["tunables"].clone();
    let opt = effects.as_array().unwrap().iter().find(|e| e["method"] == "cp-opt").unwrap();
    assert_eq!(opt["effect"], "none");
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let row = html.lines().find(|l| l.contains("<td class=\"text\">gain (")).unwrap();
    assert!(row.contains("cp-opt (3 settings tie)"), "a tie is named as one: {row}");
    assert!(html.contains("<li><code>compensation_gain</code> (0.5, 1.0, 1.5) on cp-opt in gain</li>"));
}

/// Before: the summary's best was diffik at its 100 Hz servo tick against cp-opt at T, on the
/// whole-circle error with the start transient in it.
#[test]
fn the_summary_compares_methods_at_the_same_command_rate_after_the_start() {
    let dir = scratch("trust", "summary");
    let path = cp7(&dir, "rate", "\"common\", \"cp\", \"cp-opt\", \"diffik\"", "[layouts.none]", "");
    let out = dir.join("out");
    let (code, _, err) = sweep(&path, &out, &["--plot"]);
    assert_eq!(code, 0, "{err}");
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("<th>best at T</th><th>its err_max after the start (whole circle)</th>"));
    assert!(html.contains("<th>diffik at its servo tick (reference)</th>"));
    let row = html.lines().find(|l| l.contains("<td class=\"text\">rate (")).unwrap();
    let cells: Vec<&str> = row.split("<td").collect();
    // scenario, layout, plant, T, best, ...: the best is not the servo-rate diffik.
    let best = cells[5];
    assert!(!best.contains(">diffik<"), "{row}");
    let t5 = rows(&out.join("table5.csv"));
    let after = |m: &str| {
        t5.iter().find(|r| r["method"] == m).unwrap()["err_max_after_start_mm"].parse::<f64>().unwrap()
    };
    let expected = ["common", "cp", "cp-opt", "diffik [control_tick_s=0.75] (ours)"]
        .into_iter()
        .min_by(|a, b| after(a).total_cmp(&after(b)))
        .unwrap();
    assert!(best.contains(&format!(">{expected}<")), "{expected}: {row}");
    assert!(
        after("diffik (ours)") < after(expected),
        "the 100 Hz reference is better still, and only a reference"
    );
}

/// Before: `check` never read table5.csv, listed a missing run once per segment, did not see
/// extra runs, had no machine-readable form, and `bless` defaulted to `results/golden`
/// relative to the working directory.
#[test]
fn check_compares_every_blessed_file_and_reports_each_run_once() {
    let dir = scratch("trust", "check");
    let path = cp7(&dir, "chk", "\"cp\", \"cp-opt\"", "[layouts.none]", "");
    let out = dir.join("out");
    assert_eq!(sweep(&path, &out, &[]).0, 0);
    let golden = dir.join("golden");
    let (code, _, err) = harness(&["bless", out.to_str().unwrap()]);
    assert_eq!(code, 2, "bless needs --golden: {err}");
    assert!(err.contains("--golden"), "{err}");
    assert_eq!(harness(&["bless", out.to_str().unwrap(), "--golden", golden.to_str().unwrap()]).0, 0);
    let check = |golden: &Path, extra: &[&str]| {
        let mut args = vec!["check", out.to_str().unwrap(), "--golden", golden.to_str().unwrap()];
        args.extend_from_slice(extra);
        harness(&args)
    };
    assert_eq!(check(&golden, &[]).0, 0);
    // A golden Table 5 edited to 0.010 mm fails.
    let edited = dir.join("edited");
    std::fs::create_dir_all(&edited).unwrap();
    for f in ["runs.csv", "table5.csv"] {
        std::fs::copy(golden.join(f), edited.join(f)).unwrap();
    }
    let mut t5 = csv::Reader::from_path(golden.join("table5.csv")).unwrap();
    let headers = t5.headers().unwrap().clone();
    let col = headers.iter().position(|h| h == "err_max_mm").unwrap();
    let mut w = csv::Writer::from_path(edited.join("table5.csv")).unwrap();
    w.write_record(&headers).unwrap();
    for rec in t5.records() {
        let rec = rec.unwrap();
        w.write_record(rec.iter().enumerate().map(|(i, v)| if i == col { "0.010000" } else { v })).unwrap();
    }
    w.flush().unwrap();
    let (code, _, err) = check(&edited, &[]);
    assert_eq!(code, 1);
    assert!(err.contains("table5.csv") && err.contains("err_max_mm") && err.contains("0.010000"), "{err}");
    // A run missing from the golden tables (all its rows) and one extra: one line each.
    let runs = std::fs::read_to_string(golden.join("runs.csv")).unwrap();
    let first_id = runs.lines().nth(1).unwrap().split(',').next().unwrap().to_string();
    let kept: Vec<&str> = runs.lines().filter(|l| !l.starts_with(&first_id)).collect();
    let fewer = dir.join("fewer");
    std::fs::create_dir_all(&fewer).unwrap();
    std::fs::write(fewer.join("runs.csv"), kept.join("\n") + "\n").unwrap();
    let extra: Vec<String> = runs.lines().map(|l| l.replace(",cp-opt,", ",cp-gone,")).collect();
    let more = dir.join("more");
    std::fs::create_dir_all(&more).unwrap();
    std::fs::write(more.join("runs.csv"), extra.join("\n") + "\n").unwrap();
    let (code, _, err) = check(&fewer, &[]);
    assert_eq!(code, 1);
    let lines: Vec<&str> = err.lines().filter(|l| l.contains(" run ")).collect();
    assert_eq!(lines.len(), 1, "one line for the extra run: {err}");
    assert!(lines[0].contains("extra"), "{err}");
    assert!(err.lines().nth(1).unwrap().starts_with("file"), "a header: {err}");
    let json_path = dir.join("check.json");
    let junit_path = dir.join("check.xml");
    let (code, _, _) =
        check(&more, &["--json", json_path.to_str().unwrap(), "--junit", junit_path.to_str().unwrap()]);
    assert_eq!(code, 1);
    let report = json(&json_path);
    assert_eq!(report["passed"], false);
    let missing: Vec<&serde_json::Value> =
        report["problems"].as_array().unwrap().iter().filter(|p| p["new"] == "missing").collect();
    assert_eq!(missing.len(), 1, "{report}");
    let xml = std::fs::read_to_string(&junit_path).unwrap();
    assert!(
        xml.starts_with("<?xml")
            && xml.contains("<testsuite name=\"runs.csv\"")
            && xml.contains("<failure message=\"run: golden present, new missing"),
        "{xml}"
    );
}

/// Before: a filter that matched nothing exited 0 and truncated the folder's runs.csv while
/// its old index.html and figures stayed.
#[test]
fn a_sweep_that_does_nothing_fails_and_an_output_folder_holds_one_sweep() {
    let dir = scratch("trust", "exit");
    let path = cp7(&dir, "ex", "\"cp\"", "[layouts.none]", "");
    let out = dir.join("out");
    assert_eq!(sweep(&path, &out, &[]).0, 0);
    let before = std::fs::read(out.join("runs.csv")).unwrap();
    let (code, _, err) = sweep(&path, &out, &["--filter", "layout=nope"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("matches none of the 1 runs"), "{err}");
    assert_eq!(std::fs::read(out.join("runs.csv")).unwrap(), before, "the folder is left as it was");
    // Stale outputs of an earlier sweep go; files the harness does not write stay.
    std::fs::create_dir_all(out.join("figures/old")).unwrap();
    std::fs::write(out.join("figures/old/T9_path.png"), b"old").unwrap();
    std::fs::write(out.join("index.html"), b"old").unwrap();
    std::fs::write(out.join("series/old_run.csv"), b"old").unwrap();
    std::fs::write(out.join("notes.txt"), b"mine").unwrap();
    assert_eq!(sweep(&path, &out, &[]).0, 0);
    assert!(!out.join("figures").exists() && !out.join("index.html").exists());
    assert!(!out.join("series/old_run.csv").exists());
    assert!(out.join("notes.txt").exists());
    // Every scenario file refused: non-zero, nothing written.
    std::fs::write(&path, "name = 1").unwrap();
    let (code, _, err) = sweep(&path, &dir.join("none"), &[]);
    assert_eq!(code, 2, "{err}");
    assert!(!dir.join("none").join("runs.csv").exists());
}

/// Before: a box around the robot's base loaded, and every run failed with a plane message.
#[test]
fn an_obstacle_on_the_base_is_refused_at_load_with_its_name() {
    let dir = scratch("trust", "base");
    let path = cp7(
        &dir,
        "base",
        "\"cp\"",
        "[[layouts.pillar.boxes]]\nname = \"pedestal\"\ncentre_m = [0.0, 0.0, 0.1]\nsize_m = [0.3, 0.3, 0.2]",
        "",
    );
    let (code, _, err) = harness(&["layouts", path.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("obstacle \"pedestal\" of layout \"pillar\"") && err.contains("base column"),
        "{err}"
    );
}
