//! Issue 33 from the command line, on an arm of our own with shoulder, elbow and wrist offsets
//! (harness/tests/robots/o7.urdf, numerical IK): with a box beside the elbow's loop, where the
//! start chosen at P1 alone leaves o7_w1's limit later, every run of common, cp and cp-opt
//! completes inside the limits on the start the map chooses; `harness layouts` does not call
//! the layout infeasible and draws its map; a sweep with `--plot` writes each layout's
//! `psi_map.png`.

mod common;

use common::{harness, scratch};

fn o7_scenario(dir: &std::path::Path) -> std::path::PathBuf {
    common::o7(dir, "o7", r#""common", "cp", "cp-opt""#, &format!("[layouts.none]\n{}", common::O7_BOX), "")
}

#[test]
fn an_arm_with_offsets_runs_every_method_inside_its_limits_and_its_map_is_drawn() {
    let dir = scratch("feasibility", "o7");
    let path = o7_scenario(&dir);
    let plots = dir.join("maps");
    let (code, stdout, stderr) =
        harness(&["layouts", path.to_str().unwrap(), "--plot", plots.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    for l in v["fixed"].as_array().unwrap() {
        assert_ne!(l["classification"]["class"], "infeasible", "{l}");
        assert!(l["map"]["instants"].as_u64().unwrap() >= 64, "{l}");
    }
    for layout in ["none", "box"] {
        assert!(plots.join(format!("{layout}_psi_map.png")).exists(), "{layout}");
    }
    let out = dir.join("out");
    let (code, _, stderr) =
        harness(&["sweep", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet", "--plot"]);
    assert_eq!(code, 0, "{stderr}");
    let rows = common::rows(&out.join("runs.csv"));
    assert_eq!(rows.len(), 6);
    for r in &rows {
        // common's knots keep the safety distance, its polynomials between them need not
        // (a mark, not a flag); the configuration-plane methods keep it throughout.
        let status = if r["method"] == "common" && r["marks"].starts_with("inside the safety distance") {
            "marked"
        } else {
            "ok"
        };
        assert_eq!((r["status"].as_str(), r["limits_respected"].as_str()), (status, "true"), "{r:?}");
        let bound = match r["method"].as_str() {
            "cp-opt" => 0.5,
            "cp" => 1.0,
            _ => 50.0,
        };
        let err: f64 = r["err_max_mm"].parse().unwrap();
        assert!(err < bound, "{} on {}: {err} mm", r["method"], r["layout"]);
    }
    for layout in ["none", "box"] {
        assert!(out.join(format!("figures/o7/{layout}/psi_map.png")).exists(), "{layout}");
    }
}
