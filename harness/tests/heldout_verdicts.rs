//! Issue 39: an arm its drives cannot hold never reads `ok`. The PR2's shoulder needs 123% of
//! its effort limit against gravity (a counterbalance the URDF leaves out); here cp7 with a
//! 30 kg tool does the same to its joint 2. Every physics run is flagged (`effort`; the
//! impedance drive `saturated N` with the ticks and the joint; the fall `implausible`), the
//! kinematic runs are results, `--fail-on effort` exits 1, and no flagged row is Table 5's best.
//! A plausibility bound of the scenario's own flags a run beyond it.

mod common;

use common::{harness, rows, scratch};

#[test]
fn an_arm_its_drives_cannot_hold_is_flagged_on_every_physics_row() {
    let dir = scratch("heldout_verdicts", "heavy");
    let urdf = common::heavy_cp7(&dir);
    let scenario = dir.join("heavy.toml");
    std::fs::write(
        &scenario,
        format!(
            r#"name = "heavy"
[robot]
urdf = "{}"
[task]
p1_m = [0.6470142500145333, 0.0, 0.32574643749636667]
p2_m = [0.4994646902069464, 0.08619785339595142, 0.35401404210866827]
p3_m = [0.5035210597785205, -0.08619785339595137, 0.370239520394965]
speed_m_s = 0.05
tool_axis = "normal"
[layouts.none]
[sweep]
methods = ["cp"]
modes = ["kinematic", "physics"]
[sim]
drive = ["ideal", "impedance"]
"#,
            urdf.display()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let (code, _, stderr) =
        harness(&["sweep", scenario.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 0, "{stderr}");
    let runs = rows(&out.join("runs.csv"));
    assert_eq!(runs.len(), 3);
    for r in &runs {
        let physics = r["mode"] == "physics";
        assert_eq!(
            r["status"] == "flagged",
            physics,
            "{} {}: {} {}",
            r["plant"],
            r["status"],
            r["flags"],
            r["err_max_mm"]
        );
        if physics {
            assert!(
                r["flags"].contains(
                    "holding the start against gravity needs more than the effort limit of cp7_joint2"
                ),
                "{}",
                r["flags"]
            );
        }
        if r["plant"] == "physics-impedance" {
            assert!(
                r["flags"].contains("the drive saturated: torque clipped to the effort limit on"),
                "{}",
                r["flags"]
            );
            assert!(r["flags"].contains("cp7_joint2"), "{}", r["flags"]);
        }
        if r["plant"] == "physics" {
            // The ideal drive records what it held against gravity.
            assert!(r["max_torque_ratio"].parse::<f64>().unwrap() > 1.0, "{}", r["max_torque_ratio"]);
        }
    }
    let table = std::fs::read_to_string(out.join("table5.md")).unwrap();
    let impedance = table.lines().find(|l| l.contains("physics-impedance")).expect("an impedance row");
    assert!(impedance.contains("saturated ") && impedance.contains("effort"), "{impedance}");
    assert!(!impedance.contains("**"), "a flagged row is never the best: {impedance}");
    // --fail-on effort fails the sweep on them.
    let again = dir.join("again");
    let (code, _, stderr) = harness(&[
        "sweep",
        scenario.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
        "--quiet",
        "--fail-on",
        "effort",
    ]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("2 runs carry a mark of --fail-on effort"), "{stderr}");
}

#[test]
fn a_run_beyond_the_plausibility_bound_is_flagged_implausible() {
    let dir = scratch("heldout_verdicts", "bound");
    // common's error between teaching points is about 2 mm at 5 cm/s: a 1 mm bound flags it,
    // cp's stays inside.
    let scenario = common::cp7(&dir, "bound", "\"common\", \"cp\"", "[layouts.none]", "");
    let text = std::fs::read_to_string(&scenario)
        .unwrap()
        .replace("[task]\n", "[task]\nplausible_error_m = 0.001\n");
    std::fs::write(&scenario, text).unwrap();
    let out = dir.join("out");
    let (code, _, stderr) =
        harness(&["sweep", scenario.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 0, "{stderr}");
    for r in rows(&out.join("runs.csv")) {
        let err: f64 = r["err_max_mm"].parse().unwrap();
        assert_eq!(r["flags"].contains("implausible"), err > 1.0, "{} {err} {}", r["method"], r["flags"]);
    }
    // A bound that is not a length is refused with its key.
    let bad = std::fs::read_to_string(&scenario)
        .unwrap()
        .replace("plausible_error_m = 0.001", "plausible_error_m = -1.0");
    std::fs::write(&scenario, bad).unwrap();
    let (code, _, stderr) =
        harness(&["sweep", scenario.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_ne!(code, 0);
    assert!(stderr.contains("[task] plausible_error_m: must be a positive length"), "{stderr}");
}
