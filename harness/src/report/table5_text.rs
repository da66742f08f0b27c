//! The fixed text of Table 5 (`super::tables`): the header of `table5.csv` and the start of
//! `table5.md`, which say what the columns mean.

use std::fmt::Write as _;

/// The header of `table5.csv`: one error column per segment of the longest table, so that
/// every row has the same columns.
pub(crate) fn table5_header(max_segments: usize) -> Vec<String> {
    let mut header: Vec<String> =
        ["scenario", "robot", "layout", "step_period_s", "method", "source", "plant", "run_id"]
            .iter()
            .map(|s| s.to_string())
            .collect();
    header.extend((1..=max_segments).map(|k| format!("seg{k}_err_max_mm")));
    header.extend(
        [
            "err_max_mm",
            "err_max_after_start_mm",
            "err_mean_mm",
            "min_clearance_mm",
            "contacts",
            "limit_violations",
            "branch_jumps",
            "status",
            "at_step_period",
        ]
        .iter()
        .map(|s| s.to_string()),
    );
    header
}

/// The start of `table5.md`: its title, what the columns mean, and the tunables given as
/// lists, so that the tables are read as intended.
pub(crate) fn table5_preamble(effects: &[super::tunables::Effect], other_paths: bool) -> String {
    let mut md =
        String::from("# Table 5: largest tool position error per segment between teaching points [mm]\n\n");
    md.push_str("Time-synchronous error |s(t) - x(t)|; `max` over the whole circle, `max after start` without the start transient (the circle starts at full speed from rest, which no real drive follows at once; the transient ends where the drive has settled after the start step, runs.csv `start_transient_s`, measured by holding the first command on a copy of the plant; at once for exact integration), `mean` its time average; clearance in mm (3D, link surfaces to obstacles). Plant: `kinematic` = exact integration of the commands, `physics` = rapier with the ideal drive, `physics-<drive>` = rapier with that drive model. `flags`: `contact N` = N recorded instants with a link in contact with an obstacle, `limits N` = N recorded instants with a joint at or outside its limits (held at its limit stop counts), `branch N` = N changes of the IK branch (such a run is flagged: not a plain result, see runs.csv `flags`); `safety C mm` = the smallest clearance C was inside the method's safety distance, `clamped N` = N joint commands clamped to the velocity limit, `process` = an external planner's process ended badly (such a run is marked: a result with something to know, see runs.csv `marks`); a failed run has no numbers, only its error. **Bold**: the best row of its plant at the table's command rate (smallest `max after start`; resolved-rate control and external planners at their own servo tick are references, not contenders; flagged and failed rows are never the best; ties are all bold).\n");
    if other_paths {
        md.push_str("\nOn a path other than the circle (runs.csv `path`) `max` is over the whole path, which starts and ends at rest (its start transient is that of the drive at rest), and the segments are between teaching points equally spaced over arc length; the per-piece tables after Table 5 give each line, arc and blend its own largest error.\n");
    }
    if !effects.is_empty() {
        md.push_str("\nTunables given as lists (a tunable without effect is not a choice, whichever row is smallest):\n\n");
        for e in effects {
            let _ = writeln!(md, "- {}", e.describe());
        }
    }
    md
}
