//! The resolved-rate baseline in the closed loop (issue 15): its null-space task is what keeps
//! it off the paper's frame.

use std::path::PathBuf;

use harness::run::closed_loop::{self, Mode, RunSpec};
use harness::run::metrics::Metrics;
use harness::scenario::Scenario;
use planner::methods::{MethodKind, MethodSettings};

fn run(sc: &Scenario, settings: MethodSettings, mode: Mode, drive: sim::DriveKind) -> Metrics {
    let task = sc.task("frame").unwrap();
    let record = closed_loop::run(&RunSpec {
        task,
        method: MethodKind::DiffIk,
        settings,
        sim: sim::SimParams { drive, ..sim::SimParams::default() },
        mode,
        record_tick_s: 0.01,
        external: None,
        plausible_error_m: None,
        geometry: None,
        acm: None,
    });
    assert!(record.error.is_none(), "{:?}", record.error);
    Metrics::of(&record, &task).expect("a completed run has metrics")
}

#[test]
fn near_the_frame_the_null_space_task_keeps_diffik_clear_where_plain_dls_hits() {
    let sc =
        Scenario::load(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper.toml")).unwrap();
    // paper.toml's start (the rule that starts near the frame, as the paper's Fig. 15(a)).
    let paper =
        MethodSettings { start_rule: planner::methods::StartRule::Limits, ..MethodSettings::default() };
    let plain =
        run(&sc, MethodSettings { diffik_null_gain: 0.0, ..paper }, Mode::Kinematic, sim::DriveKind::Ideal);
    let with_null = run(&sc, paper, Mode::Kinematic, sim::DriveKind::Ideal);
    assert!(plain.whole.contacts > 0, "plain damped least squares should hit the frame");
    let (a, b) = (plain.whole.min_clearance_mm.unwrap(), with_null.whole.min_clearance_mm.unwrap());
    assert!(
        with_null.whole.contacts == 0 && b > 20.0,
        "with the null-space task: {b:.1} mm, {} contacts",
        with_null.whole.contacts
    );
    assert!(b > a, "clearance {b} mm with the task against {a} mm without");
    // Both track the circle to micrometres: the task lives in the null space.
    assert!(plain.whole.err_max_mm < 0.01 && with_null.whole.err_max_mm < 0.01);
    // On the impedance drive it stays clear too.
    let physics = run(&sc, paper, Mode::Physics, sim::DriveKind::Impedance);
    assert!(physics.collision_free, "{} contacts on the impedance drive", physics.whole.contacts);
}
