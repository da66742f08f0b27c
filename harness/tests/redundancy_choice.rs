//! Issue 19: the redundancy joint is judged by what it must do. Over 7-DOF variants derived
//! from the bundled URDFs (wrist axes, shoulder axes and elbow offset by 6-20 mm) and the
//! unmodified arms, all without a settings file: the inferred joint parameterises the
//! self-motion (feasible interval wider than 0.5 rad at most sampled poses), and the bundled
//! circle of each base arm runs `cp-opt` within 1 mm with the joint limits respected.
//!
//! Fails on the behaviour before the issue: the iiwa with its J6 axis 10 mm off the wrist got
//! its elbow J4 ("nearest the middle that, held, leaves the closed form"), which does not move
//! along the self-motion at all (interval 0 rad), and `cp-opt` left the circle by 1.3 m.

mod common;

use std::path::{Path, PathBuf};

use harness::run::closed_loop::{self, Mode, RunSpec};
use harness::run::metrics::Metrics;
use harness::scenario::Scenario;
use planner::methods::{MethodKind, MethodSettings};

/// (name, bundled URDF, joint whose origin moves, original xyz, new xyz, bundled scenario).
const VARIANTS: [(&str, &str, &str, &str, &str, &str); 10] = [
    ("iiwa_wrist_10mm", "kuka_iiwa", "lbr_iiwa_joint_6", "0 0 0.2155", "0.01 0 0.2155", "iiwa"),
    ("iiwa_shoulder_7mm", "kuka_iiwa", "lbr_iiwa_joint_2", "0 0 0.2025", "0.007 0 0.2025", "iiwa"),
    ("iiwa_elbow_15mm", "kuka_iiwa", "lbr_iiwa_joint_4", "0 0 0.2155", "0.015 0 0.2155", "iiwa"),
    ("panda_wrist_12mm", "franka_panda", "panda_joint6", "0 0 0", "0 0.012 0", "panda"),
    ("cp7_elbow_20mm", "cp7", "cp7_joint4", "0 0 0.15", "0.02 0 0.15", "paper"),
    ("xarm7_shoulder_6mm", "xarm7", "joint2", "0 0 0", "0.006 0 0", "xarm7"),
    ("iiwa", "kuka_iiwa", "", "", "", "iiwa"),
    ("panda", "franka_panda", "", "", "", "panda"),
    ("cp7", "cp7", "", "", "", "paper"),
    ("xarm7", "xarm7", "", "", "", "xarm7"),
];

/// The bundled URDF with one joint's origin moved (the `xyz` after that joint's name).
fn variant_urdf(dir: &Path, name: &str, base: &str, joint: &str, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(common::repo().join(format!("scenarios/robots/{base}.urdf"))).unwrap();
    let text = if joint.is_empty() {
        text
    } else {
        let at =
            text.find(&format!("<joint name=\"{joint}\"")).unwrap_or_else(|| panic!("{joint} in {base}"));
        let old = format!("xyz=\"{from}\"");
        let offset = at + text[at..].find(&old).unwrap_or_else(|| panic!("{old} after {joint}"));
        format!("{}xyz=\"{to}\"{}", &text[..offset], &text[offset + old.len()..])
    };
    let path = dir.join(format!("{name}.urdf"));
    std::fs::write(&path, text).unwrap();
    path
}

/// A scenario on `urdf` with the circle of the bundled scenario `base`, no obstacles, cp-opt; the
/// capsule model checks it, since the URDF variants are copies in a temporary folder without
/// their meshes (what is tested is the redundancy joint).
fn scenario(dir: &Path, name: &str, urdf: &Path, base: &str) -> PathBuf {
    let text = std::fs::read_to_string(common::repo().join(format!("scenarios/{base}.toml"))).unwrap();
    let bundled: toml::Value = toml::from_str(&text).unwrap();
    let task = &bundled["task"];
    let point = |k: &str| {
        task[k]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_float().unwrap().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let text = format!(
        "name = \"{name}\"\n[robot]\nurdf = \"{}\"\ncollision = \"capsules\"\n[task]\np1_m = [{}]\np2_m = [{}]\np3_m = [{}]\nspeed_m_s = 0.01\ntool_axis = \"normal\"\n[layouts.none]\n[sweep]\nmethods = [\"cp-opt\"]\nmodes = [\"kinematic\"]\n",
        urdf.display(),
        point("p1_m"),
        point("p2_m"),
        point("p3_m"),
    );
    // Not beside the URDF, where `<name>.toml` would be its settings file.
    let path = dir.join("scenarios").join(format!("{name}.toml"));
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn the_inferred_joint_parameterises_the_self_motion_and_cp_opt_follows_the_circle() {
    let dir = common::scratch("redundancy", "variants");
    let mut report = Vec::new();
    for (name, base, joint, from, to, scenario_base) in VARIANTS {
        let urdf = variant_urdf(&dir, name, base, joint, from, to);
        let model = planner::load_robot(&urdf).unwrap_or_else(|e| panic!("{name}: {e}"));
        let r = model.redundancy_joint();
        let scores = planner::infer::redundancy_candidates(&model);
        let chosen = &scores[r];
        assert!(
            planner::infer::candidates::parameterises(chosen),
            "{name}: {} does not parameterise the self-motion: {}",
            chosen.name,
            chosen.describe()
        );
        // The unmodified arms keep the joints of their settings files.
        if joint.is_empty() {
            let settings =
                robot::settings::read_settings(&common::repo().join(format!("scenarios/robots/{base}.toml")))
                    .unwrap();
            if let Some(named) = settings.redundancy_joint {
                assert_eq!(chosen.name, named, "{name}: the inference changed");
            }
        }
        let sc = Scenario::load(&scenario(&dir, name, &urdf, scenario_base))
            .unwrap_or_else(|e| panic!("{name}: {e:#}"));
        let task = sc.task("none").unwrap();
        let record = closed_loop::run(&RunSpec {
            task,
            method: MethodKind::CpOpt,
            settings: MethodSettings { step_period_s: 0.75, ..MethodSettings::default() },
            sim: sim::SimParams::default(),
            mode: Mode::Kinematic,
            record_tick_s: 0.01,
            external: None,
            plausible_error_m: None,
            geometry: None,
            acm: None,
        });
        assert!(record.error.is_none(), "{name}: {:?}", record.error);
        let m = Metrics::of(&record, &task).expect("completed");
        report.push(format!(
            "{name}: {} ({}, {}), cp-opt {:.3} mm",
            chosen.name,
            chosen.describe().split(": ").nth(1).unwrap_or(""),
            model.ik_kind().name(),
            m.whole.err_max_mm
        ));
        assert!(m.whole.err_max_mm < 1.0, "{name}: cp-opt {:.3} mm with {}", m.whole.err_max_mm, chosen.name);
        assert!(m.limits_respected && m.branch_jumps == 0, "{name}: {:?}", m.flags());
    }
    eprintln!("{}", report.join("\n"));
}

#[test]
fn a_settings_file_naming_the_elbow_loads_with_a_warning_naming_the_upper_arm_roll() {
    let dir = common::scratch("redundancy", "named");
    let urdf = variant_urdf(&dir, "iiwa", "kuka_iiwa", "", "", "");
    std::fs::write(dir.join("iiwa.toml"), "redundancy_joint = \"lbr_iiwa_joint_4\"\nlink_radius_m = 0.07\n")
        .unwrap();
    let model = planner::load_robot(&urdf).unwrap();
    let warning = model.warnings().iter().find(|w| w.contains("redundancy_joint")).expect("a warning");
    assert!(
        warning.contains("lbr_iiwa_joint_4")
            && warning.contains("0%")
            && warning.contains("\"lbr_iiwa_joint_3\""),
        "{warning}"
    );
    // `harness robot` prints every candidate's score and why the joint in use is there.
    let (code, out, err) = common::harness(&["robot", "--robot", urdf.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(json["redundancy_candidates"].as_array().unwrap().len(), 7);
    assert!(
        json["redundancy_joint_why"].as_str().unwrap().contains("would choose lbr_iiwa_joint_3"),
        "{json}"
    );
}
