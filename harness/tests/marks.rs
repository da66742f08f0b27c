//! Issue 34: every problem leaves a mark where people look. A `diffik` without its null-space
//! avoidance runs through the paper's frame: the run is `flagged` in runs.csv (the contacts,
//! the first time, the link and the obstacle), in Table 5's status and flags columns and in
//! summary.json's counts; the sweep exits 0 by default (a contact is a result) and 1 with
//! `--fail-on contact` (or `flagged`), naming the run. `--fail-on` refuses a name it does not
//! know.

mod common;

use common::{PAPER_FRAME, harness, rows};

#[test]
fn a_collision_is_flagged_where_the_rows_are_read_and_can_fail_the_sweep() {
    let dir = common::scratch("marks", "collision");
    let path = common::cp7(
        &dir,
        "collide",
        "\"diffik\", \"cp-opt\"",
        PAPER_FRAME,
        "[method]\ndiffik_null_gain = 0.0\n# The paper's start, near the frame.\nstart_rule = \"limits\"\n",
    );
    let out = dir.join("out");
    let args = ["sweep", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"];
    let (code, _, stderr) = harness(&args);
    assert_eq!(code, 0, "a contact is a result, not a failure: {stderr}");
    let runs = rows(&out.join("runs.csv"));
    let diffik = runs.iter().find(|r| r["method"] == "diffik").unwrap();
    assert_eq!(diffik["status"], "flagged", "{diffik:?}");
    assert_eq!(diffik["collision_free"], "false");
    let contacts: usize = diffik["contacts"].parse().unwrap();
    assert!(contacts > 100, "{contacts}");
    let flags = &diffik["flags"];
    assert!(
        flags.starts_with(&format!(
            "in contact with an obstacle at {contacts} recorded instants, first at t = "
        )) && flags.contains("segment")
            && flags.contains("link cp7_link")
            && flags.contains("obstacle part 'frame/"),
        "{flags}"
    );
    let cp_opt = runs.iter().find(|r| r["method"] == "cp-opt").unwrap();
    assert_eq!((cp_opt["status"].as_str(), cp_opt["marks"].as_str()), ("ok", ""), "{cp_opt:?}");
    assert_eq!(cp_opt["safety_distance_mm"], "20.000");
    // Table 5: the status cell and the flags column.
    let t5 = rows(&out.join("table5.csv"));
    let row = t5.iter().find(|r| r["method"] == "diffik (ours)").unwrap();
    assert!(row["status"].starts_with("flagged: in contact with an obstacle"), "{}", row["status"]);
    let md = std::fs::read_to_string(out.join("table5.md")).unwrap();
    let line = md.lines().find(|l| l.starts_with("| diffik (ours) |")).unwrap();
    assert!(line.trim_end().ends_with(&format!("| contact {contacts} |")), "{line}");
    // The summary's counts.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    // diffik at its servo tick and at the step period: both collide.
    assert_eq!(runs.iter().filter(|r| r["method"] == "diffik").count(), 2);
    assert_eq!(summary["runs_flagged"], 2);
    assert_eq!(summary["runs_with_contacts"], 2);
    assert_eq!(summary["runs_marked"], 0);
    // --fail-on: the same sweep (resumed: nothing runs again) exits 1 and names the run.
    for marks in ["contact", "flagged", "safety,marked"] {
        let mut with = args.to_vec();
        with.extend(["--resume", "--fail-on", marks]);
        let (code, _, stderr) = harness(&with);
        assert_eq!(code, 1, "--fail-on {marks}: {stderr}");
        assert!(
            stderr.contains("2 runs carry a mark of --fail-on") && stderr.contains(&diffik["run_id"]),
            "{stderr}"
        );
    }
    let mut with = args.to_vec();
    with.extend(["--resume", "--fail-on", "limits,branch,clamped,process"]);
    assert_eq!(harness(&with).0, 0, "no run carries those marks");
    with.pop();
    with.push("collisions");
    let (code, _, stderr) = harness(&with);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("unknown mark \"collisions\" for --fail-on; expected one of contact, limits"),
        "{stderr}"
    );
}
