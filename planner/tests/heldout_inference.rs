//! Issue 39, what arms nobody here modelled taught: the inference refuses what it cannot know
//! (a gripper's joint is never an arm joint; a tiny dummy shape never sets the link radius;
//! every chain error names base_link and tip_link with values that give seven revolute
//! joints; a URDF whose tree loops is refused at once, naming a joint and its line), the map
//! covers the redundancy joint's whole range past +-pi, and the start keeps its margin.
//! Each arm is cp7 edited the way the held-out arms differ (Talos' six arm joints and a
//! gripper, TIAGo's branching base, the PR2's upper-arm roll of [-3.9, 0.8]).

mod common;

use std::path::{Path, PathBuf};

use planner::feasibility::FeasibilityMap;
use planner::methods::{MethodSettings, StartRule, Task};
use planner::path::{Circle, ToolAxis};
use robot::obstacles::{BoxSpec, Obstacle};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("planner-heldout-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn cp7_text() -> String {
    std::fs::read_to_string(common::robot_path("cp7.urdf")).unwrap()
}

/// cp7's URDF with `edit` applied, written as `name.urdf` with `settings` beside it.
fn write(dir: &Path, name: &str, urdf: &str, settings: &str) -> PathBuf {
    let path = dir.join(format!("{name}.urdf"));
    std::fs::write(&path, urdf).unwrap();
    std::fs::write(dir.join(format!("{name}.toml")), settings).unwrap();
    path
}

const GRIPPER: &str = r#"<link name="gripper_motor_link"/>
<joint name="gripper_joint" type="revolute">
  <parent link="cp7_tool"/><child link="gripper_motor_link"/>
  <axis xyz="1 0 0"/><limit lower="-1.0" upper="0.0" effort="1.0" velocity="1.0"/>
</joint>
</robot>"#;

#[test]
fn a_six_joint_arm_with_a_gripper_is_refused_naming_the_gripper_and_the_keys() {
    let dir = scratch("gripper");
    // Talos' left-arm file: its root is the first arm link, so six arm joints, then the gripper.
    let urdf = cp7_text().replace("</robot>", GRIPPER);
    let path = write(&dir, "six", &urdf, "base_link = \"cp7_link1\"\n");
    let err = planner::load_robot(&path).unwrap_err().to_string();
    assert!(err.contains("6 arm joints (cp7_joint2, cp7_joint3"), "{err}");
    assert!(err.contains("gripper_joint looks like a gripper's"), "{err}");
    assert!(err.contains("base_link") && err.contains("tip_link"), "{err}");
    // The same gripper under the whole arm is left out of the chain, not counted.
    let path = write(&dir, "seven", &urdf, "");
    let model = planner::load_robot(&path).unwrap();
    assert_eq!(model.joints()[6].name, "cp7_joint7");
    // The effort rule alone, for a joint whose name says nothing: the last joint of its
    // branch with 1 N m under an arm whose weakest joint has 10 (a tenth).
    let quiet = urdf.replace("gripper_joint", "j8").replace("gripper_motor_link", "l8");
    let path = write(&dir, "effort", &quiet, "base_link = \"cp7_link1\"\n");
    let err = planner::load_robot(&path).unwrap_err().to_string();
    assert!(err.contains("j8 looks like a gripper's (the last joint of its branch"), "{err}");
}

#[test]
fn an_ambiguous_tip_names_base_link_and_tip_link_with_the_values_that_work() {
    let dir = scratch("ambiguous");
    // A head on the base, as on TIAGo and the PR2: the walk for the tip branches.
    let head = r#"<link name="head_link"/>
<joint name="head_pan" type="revolute">
  <parent link="cp7_base"/><child link="head_link"/>
  <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="5" velocity="1"/>
</joint>
</robot>"#;
    let path = write(&dir, "headed", &cp7_text().replace("</robot>", head), "");
    let err = planner::load_robot(&path).unwrap_err().to_string();
    assert!(err.contains("the tip is ambiguous"), "{err}");
    assert!(
        err.contains("base_link = \"cp7_base\", tip_link = \"cp7_tool\" (cp7_joint1 ... cp7_joint7)"),
        "{err}"
    );
    let chains = planner::seven_joint_chains(&path).unwrap();
    assert_eq!(chains.len(), 1, "{chains:?}");
    // The suggestion loads.
    std::fs::write(dir.join("headed.toml"), "base_link = \"cp7_base\"\ntip_link = \"cp7_tool\"\n").unwrap();
    assert!(planner::load_robot(&path).is_ok());
}

#[test]
fn a_loop_in_the_tree_is_refused_at_once_with_the_joint_and_its_line() {
    let dir = scratch("loop");
    // The base's parent is the tool: every link has a parent, no root.
    let looped = cp7_text().replace(
        "</robot>",
        r#"<joint name="closing" type="fixed"><parent link="cp7_tool"/><child link="cp7_base"/></joint>
</robot>"#,
    );
    let path = write(&dir, "looped", &looped, "");
    let err = planner::load_robot(&path).unwrap_err().to_string();
    assert!(err.contains("closed loop"), "{err}");
    assert!(err.contains("looped.urdf:"), "the file and line: {err}");
    // A joint whose child is its parent.
    let own = cp7_text().replace("<child link=\"cp7_link2\"/>", "<child link=\"cp7_link1\"/>");
    let err = planner::load_robot(&write(&dir, "own", &own, "")).unwrap_err().to_string();
    assert!(err.contains("its own parent") && err.contains("cp7_joint2"), "{err}");
    // A link defined twice names the second definition's line.
    let twice = cp7_text().replace("</robot>", "<link name=\"cp7_link3\"/>\n</robot>");
    let err = planner::load_robot(&write(&dir, "twice", &twice, "")).unwrap_err().to_string();
    let line = twice.lines().count() - 1;
    assert!(err.contains(&format!("twice.urdf:{line}: link \"cp7_link3\" is defined twice")), "{err}");
    // Issue 53: a link no joint holds is a second root (it loaded as an obstacle at the origin).
    let orphan = cp7_text().replace("</robot>", "<link name=\"stray\"/>\n</robot>");
    let err = planner::load_robot(&write(&dir, "orphan", &orphan, "")).unwrap_err().to_string();
    let line = orphan.lines().count() - 1;
    assert!(
        err.contains(&format!("orphan.urdf:{line}:"))
            && err.contains("2 root links")
            && err.contains("stray"),
        "{err}"
    );
}

#[test]
fn a_tip_link_the_settings_name_wrongly_is_blamed_on_the_settings_file_and_its_line() {
    let dir = scratch("ghost");
    let path = write(&dir, "ghost", &cp7_text(), "# a comment\ntip_link = \"ghost\"\n");
    let err = planner::load_robot(&path).unwrap_err().to_string();
    assert!(
        err.starts_with(&format!("{}: line 2, key `tip_link`", dir.join("ghost.toml").display())),
        "{err}"
    );
}

#[test]
fn a_dummy_shape_under_a_centimetre_never_sets_the_link_radius() {
    let dir = scratch("dummy");
    // TIAGo's tool link carries a 5 mm cylinder; cp7's links have no primitives of their own.
    let dummy = cp7_text().replace(
        "<link name=\"cp7_tool\">",
        "<link name=\"cp7_tool\"><collision><geometry><cylinder radius=\"0.005\" length=\"0.005\"/></geometry></collision>",
    );
    assert_ne!(dummy, cp7_text(), "cp7_tool is written as <link name=\"cp7_tool\">");
    let model = planner::load_robot(&write(&dir, "dummy", &dummy, "")).unwrap();
    assert!(model.link_radius_m() >= planner::loader::MIN_SHAPE_RADIUS_M, "{}", model.link_radius_m());
}

/// cp7 with its redundancy joint's limits [-3.9, 0.8] (the PR2's upper-arm roll).
fn wide_cp7(dir: &Path) -> planner::Model {
    let urdf = cp7_text().replace(
        r#"<limit lower="-2.094395" upper="2.094395" velocity="2.0" effort="60"/>"#,
        r#"<limit lower="-3.9" upper="0.8" velocity="2.0" effort="60"/>"#,
    );
    let settings = std::fs::read_to_string(common::robot_path("cp7.toml")).unwrap();
    planner::load_robot(&write(dir, "wide", &urdf, &settings)).unwrap()
}

fn paper_circle() -> planner::path::Path {
    Circle::through(
        nalgebra::Vector3::new(0.6470142500145333, 0.0, 0.32574643749636667),
        nalgebra::Vector3::new(0.4994646902069464, 0.08619785339595142, 0.35401404210866827),
        nalgebra::Vector3::new(0.5035210597785205, -0.08619785339595137, 0.370239520394965),
        0.01,
        ToolAxis::Normal,
    )
    .unwrap()
    .into()
}

#[test]
fn the_map_covers_the_redundancy_joint_past_minus_pi() {
    let dir = scratch("wide");
    let model = wide_cp7(&dir);
    let circle = paper_circle();
    let task = Task {
        model: &model,
        path: &circle,
        obstacles: &[],
        teaching_points: 8,
        start_psi_rad: None,
        map: None,
    };
    let map = FeasibilityMap::build(&task.problem(), 0.02, 0.0);
    assert_eq!(map.psi_rad[0], -3.9);
    assert_eq!(*map.psi_rad.last().unwrap(), 0.8);
    let step = map.psi_rad[1] - map.psi_rad[0];
    assert!(step <= planner::feasibility::PSI_STEP_RAD[0] + 1e-12, "{step}");
}

#[test]
fn the_margin_start_keeps_farther_from_the_band_edges_than_the_limits_start() {
    // A box beside cp7's elbow on the paper's circle: the start farthest from the limits sits
    // near the box's band; the margin rule's start keeps a larger distance to every edge.
    let model = common::load("cp7.urdf");
    let circle = paper_circle();
    let obstacles: Vec<Obstacle> = vec![
        BoxSpec {
            name: "box".into(),
            centre_m: [0.30, 0.16, 0.30],
            size_m: [0.06, 0.06, 0.30],
            rpy_rad: [0.0; 3],
        }
        .build()
        .unwrap(),
    ];
    let task = Task {
        model: &model,
        path: &circle,
        obstacles: &obstacles,
        teaching_points: 8,
        start_psi_rad: None,
        map: None,
    };
    let settings = MethodSettings::default();
    let map =
        FeasibilityMap::build(&task.problem(), settings.safety_distance_m, settings.clearance().margin_m);
    let with_map = Task { map: Some(&map), ..task };
    let held = |rule: StartRule| {
        let s = planner::methods::initial_configuration(
            &with_map,
            &MethodSettings { start_rule: rule, ..settings },
        )
        .unwrap();
        let band = map.band_at(s.branch, s.q[model.redundancy_joint()]).unwrap();
        let j = map.psi_index(s.q[model.redundancy_joint()]);
        map.held_margins(&band)[j]
    };
    let (margin, limits) = (held(StartRule::Margin), held(StartRule::Limits));
    assert!(margin > limits, "margin rule {margin} samples, limits rule {limits}");
    assert!(margin >= 2, "{margin}");
}
