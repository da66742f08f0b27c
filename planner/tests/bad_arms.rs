//! Issue 13, point 4: arms the planner cannot take get a one-line error that names the joint
//! (or the count) and what the planner expects. Each case is cp7's URDF with one change,
//! loaded without a settings file (everything inferred).

mod common;

use std::path::PathBuf;

fn with_change(name: &str, change: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(common::robot_path("cp7.urdf")).unwrap();
    let changed = change(text.clone());
    assert_ne!(changed, text, "{name}: the change did not apply");
    let dir = std::env::temp_dir().join(format!("planner-bad-arm-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("arm.urdf");
    std::fs::write(&path, changed).unwrap();
    path
}

fn error_of(name: &str, change: impl Fn(String) -> String) -> String {
    let path = with_change(name, change);
    match planner::load_robot(&path) {
        Ok(_) => panic!("{name}: loaded"),
        Err(e) => {
            let text = e.to_string();
            assert!(!text.contains('\n'), "{name}: not one line: {text}");
            text
        }
    }
}

fn joint_type(joint: &str, from: &str, to: &str) -> impl Fn(String) -> String {
    let (a, b) = (format!("name=\"{joint}\" type=\"{from}\""), format!("name=\"{joint}\" type=\"{to}\""));
    move |t: String| t.replace(&a, &b)
}

#[test]
fn six_actuated_joints_name_the_count_and_the_joints() {
    let e = error_of("six", joint_type("cp7_joint7", "revolute", "fixed"));
    assert!(
        e.contains("has 6 actuated joints") && e.contains("cp7_joint6") && e.contains("expects 7"),
        "{e}"
    );
}

#[test]
fn eight_actuated_joints_name_the_count_and_the_extra_joint() {
    let e = error_of("eight", |t| {
        t.replace(
            "<joint name=\"cp7_tool_joint\" type=\"fixed\">",
            "<joint name=\"cp7_tool_joint\" type=\"revolute\"><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"10\"/>",
        )
    });
    // (10 N m, as the wrist above it: 1 N m at the end of the arm would read as a gripper's.)
    assert!(
        e.contains("8 actuated joints") && e.contains("cp7_tool_joint") && e.contains("expects 7"),
        "{e}"
    );
}

#[test]
fn prismatic_joints_in_the_chain_are_refused() {
    let e = error_of("prismatic", joint_type("cp7_joint4", "revolute", "prismatic"));
    assert!(
        e.contains("joint cp7_joint4") && e.contains("prismatic") && e.contains("expects 7 revolute"),
        "{e}"
    );
}

#[test]
fn mimic_joints_in_the_chain_are_refused() {
    let e = error_of("mimic", |t| {
        t.replacen(
            "<child link=\"cp7_link3\"/>",
            "<child link=\"cp7_link3\"/>\n    <mimic joint=\"cp7_joint2\" multiplier=\"1\"/>",
            1,
        )
    });
    assert!(e.contains("joint cp7_joint3") && e.contains("mimic") && e.contains("cp7_joint2"), "{e}");
}

#[test]
fn floating_and_planar_joints_in_the_chain_are_refused() {
    for kind in ["floating", "planar"] {
        let e = error_of(kind, joint_type("cp7_joint5", "revolute", kind));
        assert!(e.contains("joint cp7_joint5") && e.contains("expects revolute"), "{kind}: {e}");
    }
}

#[test]
fn a_tip_not_below_the_base_is_refused() {
    let path = with_change("upside", |t| t.replace("<robot name=\"cp7\">", "<robot name=\"cp7\"> "));
    let settings = planner::RobotSettings {
        base_link: Some("cp7_link3".into()),
        tip_link: Some("cp7_link1".into()),
        ..Default::default()
    };
    let Err(e) = planner::load_robot_with(&path, &settings) else { panic!("loaded") };
    let e = e.to_string();
    assert!(e.contains("the tip cp7_link1 is not below the base cp7_link3"), "{e}");
}

#[test]
fn a_closed_loop_is_refused() {
    let e = error_of("loop", |t| {
        t.replace(
            "</robot>",
            "  <joint name=\"cp7_back\" type=\"fixed\"><parent link=\"cp7_link5\"/><child link=\"cp7_link2\"/></joint>\n</robot>",
        )
    });
    assert!(e.contains("cp7_link2") && e.contains("closed loop") && e.contains("cp7_back"), "{e}");
}

#[test]
fn continuous_joints_are_revolute_joints_without_limits() {
    let path = with_change("continuous", joint_type("cp7_joint1", "revolute", "continuous"));
    let model = planner::load_robot(&path).unwrap();
    let l = model.limits(0);
    assert!(l.lower == f64::NEG_INFINITY && l.upper == f64::INFINITY);
    let q = planner::JointVector::from_fn(|i, _| if i == 0 { 4.0 } else { 0.3 });
    assert!(model.within_limits(&q));
    let pose = model.fk(&q);
    let p = model.redundancy_joint();
    let s = model
        .ik(&pose, q[p], model.branch_of(&q))
        .or_else(|_| model.ik_all(&pose, q[p]).map(|v| v.first().map(|s| s.q).expect("a solution")));
    let (dp, dr) = robot::math::pose_distance(&model.fk(&s.unwrap()), &pose);
    assert!(dp < 1e-9 && dr < 1e-9);
}
