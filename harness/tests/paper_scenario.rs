//! The three methods on the paper's scenario, closed loop with the simulator (issue 7).

use std::path::PathBuf;

use harness::run::closed_loop::{self, Mode, RunSpec};
use harness::run::metrics::Metrics;
use harness::scenario::Scenario;
use planner::Kinematics;
use planner::methods::{self, MethodKind, MethodSettings, ViaRule};

fn scenario() -> Scenario {
    Scenario::load(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper.toml")).unwrap()
}

/// The scenario's own settings (its first combination): the paper's start rule, `limits`.
fn paper_settings(sc: &Scenario) -> MethodSettings {
    sc.method_settings_axis()[0].1
}

fn run(sc: &Scenario, layout: &str, method: MethodKind, settings: MethodSettings, mode: Mode) -> Metrics {
    let task = sc.task(layout).unwrap();
    let record = closed_loop::run(&RunSpec {
        task,
        method,
        settings,
        sim: sim::SimParams::default(),
        mode,
        record_tick_s: 0.01,
        external: None,
        plausible_error_m: None,
        geometry: None,
        acm: None,
    });
    assert!(record.error.is_none(), "{layout} {method}: {:?}", record.error);
    Metrics::of(&record, &task).expect("a completed run has metrics")
}

#[test]
fn with_psi_held_the_arm_would_hit_the_frame_for_a_fifth_of_the_circle() {
    let sc = scenario();
    let task = sc.task("frame").unwrap();
    let start = methods::initial_configuration(&task, &paper_settings(&sc)).unwrap();
    let psi = start.q[sc.model.redundancy_joint()];
    let mut ws = Kinematics::new(&sc.model);
    let n = 400;
    let hits = (0..n)
        .filter(|k| {
            let t = task.path.duration_s() * *k as f64 / n as f64;
            let q = sc.model.ik(&task.path.sample(t).pose, psi, start.branch).unwrap();
            sc.model.capsule_clearance(sc.model.kinematics(&q, &mut ws), task.obstacles).contacts > 0
        })
        .count();
    let fraction = hits as f64 / n as f64;
    assert!(fraction >= 0.2, "held psi hits the frame during only {:.0}% of the circle", fraction * 100.0);
}

#[test]
fn frame_layout_at_0_75_s_cp_opt_is_clear_six_times_better_and_smoother() {
    let sc = scenario();
    let settings = paper_settings(&sc);
    let common = run(
        &sc,
        "frame",
        MethodKind::Common,
        MethodSettings { via: ViaRule::Heuristic, ..settings },
        Mode::Physics,
    );
    let cp = run(&sc, "frame", MethodKind::Cp, settings, Mode::Physics);
    let opt = run(&sc, "frame", MethodKind::CpOpt, settings, Mode::Physics);
    assert_eq!(cp.whole.contacts, 0, "cp touched the frame");
    assert_eq!(opt.whole.contacts, 0, "cp-opt touched the frame");
    assert!(
        opt.whole.err_max_mm * 6.0 <= common.whole.err_max_mm,
        "cp-opt {:.4} mm vs common {:.4} mm: not six times better",
        opt.whole.err_max_mm,
        common.whole.err_max_mm
    );
    assert!(
        opt.whole.max_joint_accel_rad_s2 < cp.whole.max_joint_accel_rad_s2,
        "cp-opt {:.3} rad/s^2 vs cp {:.3}: not smoother",
        opt.whole.max_joint_accel_rad_s2,
        cp.whole.max_joint_accel_rad_s2
    );
}

#[test]
fn free_layout_every_method_finishes_within_the_limits() {
    let sc = scenario();
    for method in MethodKind::ALL {
        let m = run(&sc, "none", method, paper_settings(&sc), Mode::Physics);
        assert!(m.limits_respected && m.branch_jumps == 0, "{method}: {:?}", m.flags());
        assert_eq!(m.segments.len(), 8);
    }
}

#[test]
fn errors_of_cp_and_cp_opt_shrink_with_the_step_period() {
    let sc = scenario();
    for method in [MethodKind::Cp, MethodKind::CpOpt] {
        let errors: Vec<f64> = [0.75, 0.5, 0.25, 0.1]
            .iter()
            .map(|&t| {
                run(
                    &sc,
                    "none",
                    method,
                    MethodSettings { step_period_s: t, ..paper_settings(&sc) },
                    Mode::Physics,
                )
                .whole
                .err_max_mm
            })
            .collect();
        assert!(
            errors.windows(2).all(|w| w[1] < w[0]),
            "{method}: max errors {errors:?} do not decrease with T"
        );
    }
}

#[test]
fn kinematic_mode_agrees_with_the_design_estimate_in_order_of_magnitude() {
    // DESIGN 4.2: heuristic 2.2 mm, rest 12.8 mm, path 0.07 mm, cp-opt 0.09 mm at T = 0.75 s.
    let sc = scenario();
    let cases = [
        (MethodKind::Common, ViaRule::Heuristic, 2.2),
        (MethodKind::Common, ViaRule::Rest, 12.8),
        (MethodKind::Common, ViaRule::Path, 0.07),
        (MethodKind::CpOpt, ViaRule::Heuristic, 0.09),
    ];
    for (method, via, estimate) in cases {
        let m = run(&sc, "none", method, MethodSettings { via, ..paper_settings(&sc) }, Mode::Kinematic);
        let decades = (m.whole.err_max_mm / estimate).log10().abs();
        assert!(decades < 1.0, "{method} {via}: {:.4} mm vs estimate {estimate} mm", m.whole.err_max_mm);
    }
}
