//! Issue 34: a start the drives can barely hold says so. A run whose start needs more than 90%
//! of a joint's URDF effort limit against gravity carries a warning naming the joint and the
//! share (summary.json `warnings`); the bundled cp7 start does not.

mod common;

use common::{harness, scratch};

fn warnings(scenario: &std::path::Path, out: &std::path::Path) -> Vec<String> {
    let (code, stdout, stderr) = harness(&[
        "run",
        scenario.to_str().unwrap(),
        "--method",
        "cp",
        "--layout",
        "none",
        "--mode",
        "physics",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(code == 0 || code == 1, "{stderr}");
    let summary: serde_json::Value = serde_json::from_str(&stdout).unwrap_or_else(|_| {
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
    });
    summary["warnings"].as_array().unwrap().iter().map(|w| w.as_str().unwrap().to_string()).collect()
}

#[test]
fn a_start_held_at_more_than_90_percent_of_an_effort_limit_is_warned_of() {
    let dir = scratch("heavy_start", "tool");
    let robots = common::repo().join("scenarios/robots");
    // A 30 kg tool on cp7's last link: holding the start takes joint 2 beyond 90% of its
    // 150 N m (12 kg takes 88%).
    common::heavy_cp7(&dir);
    let plain = common::cp7(&dir, "plain", "\"cp\"", "[layouts.none]", "");
    let text = std::fs::read_to_string(&plain)
        .unwrap()
        .replace(&robots.join("cp7.urdf").display().to_string(), &dir.join("cp7.urdf").display().to_string());
    let heavy_scenario = dir.join("heavy.toml");
    std::fs::write(&heavy_scenario, text).unwrap();

    let quiet = warnings(&plain, &dir.join("plain_out"));
    assert!(!quiet.iter().any(|w| w.contains("effort limit")), "{quiet:?}");
    let loud = warnings(&heavy_scenario, &dir.join("heavy_out"));
    let held: Vec<&String> = loud.iter().filter(|w| w.contains("of its effort limit")).collect();
    assert!(!held.is_empty(), "{loud:?}");
    assert!(
        held[0].starts_with("joint cp7_joint") && held[0].contains("to hold the start against gravity"),
        "{held:?}"
    );
}
