//! Issue 24: external planners in sweeps. A planner that fails leaves every other run of the
//! sweep byte-identical to a sweep without it; a sweep with an external planner gives the
//! same bytes on one and two threads and after `--resume`; the Python resolved-rate example reproduces `diffik`'s
//! Table 5 within 5% (the acceptance's bound), with physics, with and without the frame.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// runs.csv as rows keyed by method label, each a map of column -> cell.
fn rows(out: &Path) -> BTreeMap<String, BTreeMap<String, String>> {
    let mut reader = csv::Reader::from_path(out.join("runs.csv")).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            let row: BTreeMap<String, String> =
                header.iter().cloned().zip(r.iter().map(String::from)).collect();
            (format!("{}/{}/{}", row["layout"], row["method_label"], row["plant"]), row)
        })
        .collect()
}

fn tables(rrc: &Path, faulty: &Path) -> String {
    format!(
        r#"[external.rrc]
command = ["python3", "{}"]
tunables = ["control_tick_s", "diffik_kp_per_s", "diffik_damping", "diffik_influence_m", "diffik_null_gain"]
proximity_m = 0.1
[external.crash]
command = ["python3", "{}", "crash"]
"#,
        rrc.display(),
        faulty.display()
    )
}

#[test]
fn a_failing_planner_changes_no_other_run_and_sweeps_are_the_same_on_one_and_two_threads() {
    let dir = common::scratch("external", "isolation");
    let repo = common::repo();
    let extra =
        tables(&repo.join("clients/python/examples/rrc.py"), &repo.join("harness/tests/planners/faulty.py"));
    let scenario =
        common::cp7(&dir, "ext", r#""cp-opt", "diffik", "ext:rrc", "ext:crash""#, "[layouts.none]", &extra);
    let folder = scenario.parent().unwrap().to_str().unwrap().to_string();
    let out = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let (code, _, stderr) =
        common::harness(&["sweep", &folder, "--out", &out("all"), "--quiet", "--jobs", "2"]);
    assert_eq!(code, 1, "a sweep with a failed run exits 1: {stderr}");
    let all = rows(&dir.join("all"));
    let crash = &all["none/ext:crash/kinematic"];
    assert_eq!(crash["status"], "failed");
    assert!(
        crash["error"].contains("external planner ext:crash") && crash["error"].contains("ZeroDivisionError"),
        "{crash:?}"
    );
    assert_eq!(crash["err_max_mm"], "", "a failed run has no metric");
    // table5.md shows the start of the error and its end, the Python exception (the whole
    // traceback made a cell of several hundred characters); runs.csv keeps all of it.
    let md = read(&dir.join("all/table5.md"));
    let cell =
        md.lines().find(|l| l.starts_with("| ext:crash |")).and_then(|l| l.split("error: ").nth(1)).unwrap();
    assert!(crash["error"].chars().count() > 400 && cell.chars().count() < 360, "{cell}");
    assert!(
        cell.starts_with("t = 0.030 s, segment 1") && cell.contains("external planner ext:crash"),
        "{cell}"
    );
    assert!(
        cell.contains("ZeroDivisionError: division by zero, on purpose (the whole error is in runs.csv)"),
        "{cell}"
    );
    assert_eq!(all["none/ext:rrc/kinematic"]["status"], "ok");
    // The same file without the failing planner (a filter keeps the file, hence the run ids).
    for method in ["cp-opt", "diffik"] {
        let name = format!("only-{method}");
        let (code, _, stderr) = common::harness(&[
            "sweep",
            &folder,
            "--out",
            &out(&name),
            "--quiet",
            "--filter",
            &format!("method={method}"),
        ]);
        assert_eq!(code, 0, "{stderr}");
        let alone = rows(&dir.join(&name));
        assert!(!alone.is_empty());
        for (key, row) in &alone {
            assert_eq!(&all[key], row, "{key}");
        }
        for entry in std::fs::read_dir(dir.join(&name).join("series")).unwrap().flatten() {
            let twin = dir.join("all/series").join(entry.file_name());
            assert_eq!(
                std::fs::read(entry.path()).unwrap(),
                std::fs::read(&twin).unwrap(),
                "{:?}",
                entry.file_name()
            );
        }
    }
    // Resuming the finished folder runs nothing again and writes the same tables.
    let before = read(&dir.join("all/runs.csv"));
    let (_, stdout, stderr) =
        common::harness(&["sweep", &folder, "--out", &out("all"), "--jobs", "2", "--resume"]);
    let said = format!("{stdout}{stderr}");
    assert!(said.contains("5 runs (") && said.contains("resumed)"), "{said}");
    assert_eq!(rows(&dir.join("all")).len(), 5);
    assert_eq!(read(&dir.join("all/runs.csv")), before, "runs.csv is deterministic: no wall times in it");
    // One thread against two: the same bytes.
    let (_, _, _) = common::harness(&["sweep", &folder, "--out", &out("one"), "--quiet", "--jobs", "1"]);
    for file in ["runs.csv", "segments.csv", "table5.csv"] {
        assert_eq!(read(&dir.join("one").join(file)), read(&dir.join("all").join(file)), "{file}");
    }
    let series = dir.join("all/series");
    let rrc = std::fs::read_dir(&series)
        .unwrap()
        .flatten()
        .find(|e| e.file_name().to_string_lossy().contains("ext_rrc"));
    let rrc = rrc.expect("ext:rrc has a series file").file_name();
    assert_eq!(
        std::fs::read(series.join(&rrc)).unwrap(),
        std::fs::read(dir.join("one/series").join(&rrc)).unwrap()
    );
}

#[test]
fn the_python_resolved_rate_planner_reproduces_diffik_within_five_percent() {
    let dir = common::scratch("external", "rrc");
    let repo = common::repo();
    let extra =
        tables(&repo.join("clients/python/examples/rrc.py"), &repo.join("harness/tests/planners/faulty.py"));
    let layouts = format!("[layouts.none]\n{}", common::PAPER_FRAME);
    let extra = format!("{extra}[method]\ndiffik_at_step_period = false\n[sim]\ndrive = \"impedance\"\n");
    let scenario = common::cp7(&dir, "rrc", r#""diffik", "ext:rrc""#, &layouts, &extra);
    // The whole paper circle, with physics; the capsule model, so that `state.proximity` is
    // what diffik's own avoidance reads (the port is held to it, not to the URDF's shapes).
    let text = read(&scenario)
        .replace("speed_m_s = 0.05", "speed_m_s = 0.01")
        .replace("[\"kinematic\"]", "[\"physics\"]")
        .replace("[robot]\n", "[robot]\ncollision = \"capsules\"\n");
    std::fs::write(&scenario, text).unwrap();
    let out = dir.join("out");
    let (code, _, stderr) = common::harness(&[
        "sweep",
        scenario.parent().unwrap().to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let mut reader = csv::Reader::from_path(out.join("segments.csv")).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let mut err: BTreeMap<(String, String, String), f64> = BTreeMap::new();
    for r in reader.records() {
        let r = r.unwrap();
        let key =
            (r[col("layout")].to_string(), r[col("segment")].to_string(), r[col("method_label")].to_string());
        err.insert(key, r[col("err_max_mm")].parse().unwrap());
    }
    let mut compared = 0;
    for ((layout, segment, method), builtin) in &err {
        if method != "diffik (ours)" {
            continue;
        }
        let ours = err[&(layout.clone(), segment.clone(), "ext:rrc".to_string())];
        assert!(
            (ours - builtin).abs() <= 0.05 * builtin,
            "{layout} segment {segment}: ext:rrc {ours} mm, diffik {builtin} mm"
        );
        compared += 1;
    }
    assert_eq!(compared, 16, "two layouts of eight segments");
}
