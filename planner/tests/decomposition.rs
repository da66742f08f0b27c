//! The automatic configuration-plane decomposition reproduces DESIGN 3.2's table.

mod common;

use planner::{PlaneRoll, Role};

fn plane_names(file: &str) -> Vec<Vec<String>> {
    let m = common::load(file);
    m.planes()
        .iter()
        .map(|p| {
            let mut names = Vec::new();
            match p.roll {
                PlaneRoll::Joint(j) => names.push(m.joints()[j].name.clone()),
                PlaneRoll::FixedTwist { angle_rad } => {
                    names.push(format!("twist {:.1}", angle_rad.to_degrees().abs()))
                }
            }
            names.extend(p.elements.iter().map(|e| m.joints()[e.joint].name.clone()));
            names
        })
        .collect()
}

#[test]
fn cp7_planes_follow_the_paper() {
    let planes = plane_names("cp7.urdf");
    assert_eq!(
        planes,
        vec![
            vec!["cp7_joint1", "cp7_joint2", "cp7_joint3"],
            vec!["twist 90.0", "cp7_joint4"],
            vec!["cp7_joint5", "cp7_joint6"],
            vec!["cp7_joint7"],
        ]
    );
    let m = common::load("cp7.urdf");
    assert_eq!(m.role(0), Role::Roll);
    assert_eq!(m.role(3), Role::Swing);
    assert_eq!(m.joints()[m.redundancy_joint()].name, "cp7_joint4");
}

#[test]
fn iiwa_planes_pair_roll_and_swing() {
    let planes = plane_names("kuka_iiwa.urdf");
    let expected: Vec<Vec<String>> = [vec![1, 2], vec![3, 4], vec![5, 6], vec![7]]
        .iter()
        .map(|g| g.iter().map(|i| format!("lbr_iiwa_joint_{i}")).collect())
        .collect();
    assert_eq!(planes, expected);
}

#[test]
fn panda_planes_carry_the_offsets() {
    let planes = plane_names("franka_panda.urdf");
    let expected: Vec<Vec<String>> = [vec![1, 2], vec![3, 4], vec![5, 6], vec![7]]
        .iter()
        .map(|g| g.iter().map(|i| format!("panda_joint{i}")).collect())
        .collect();
    assert_eq!(planes, expected);
    let m = common::load("franka_panda.urdf");
    // P2 holds the 0.0825 m elbow offset in-plane, P3 the 0.088 m wrist offset; no bias.
    let p2 = &m.planes()[1];
    assert!((p2.elements[0].centre.x.abs() - 0.0825).abs() < 1e-9, "{:?}", p2.elements[0].centre);
    let p3 = &m.planes()[2];
    assert!((p3.terminal.x.abs() - 0.088).abs() < 1e-9, "{:?}", p3.terminal);
    assert!(m.planes().iter().all(|p| !p.is_virtual()));
}

#[test]
fn a_plane_override_that_contradicts_the_geometry_names_the_joint() {
    let mut settings = robot::settings::read_settings(&common::robot_path("kuka_iiwa.toml")).unwrap();
    settings.planes = Some(vec![
        (1..=3).map(|i| format!("lbr_iiwa_joint_{i}")).collect(),
        (4..=7).map(|i| format!("lbr_iiwa_joint_{i}")).collect(),
    ]);
    let err = planner::load_robot_with(&common::robot_path("kuka_iiwa.urdf"), &settings).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("lbr_iiwa_joint_3"), "{msg}");
}

#[test]
fn a_matching_override_gives_the_same_planes() {
    let mut settings = robot::settings::read_settings(&common::robot_path("cp7.toml")).unwrap();
    settings.planes = Some(vec![
        vec!["cp7_joint1".into(), "cp7_joint2".into(), "cp7_joint3".into()],
        vec!["cp7_joint4".into()],
        vec!["cp7_joint5".into(), "cp7_joint6".into()],
        vec!["cp7_joint7".into()],
    ]);
    let forced = planner::load_robot_with(&common::robot_path("cp7.urdf"), &settings).unwrap();
    let auto = common::load("cp7.urdf");
    assert_eq!(forced.planes(), auto.planes());
}

#[test]
fn an_undecomposable_chain_is_refused_with_the_joint_and_reason() {
    // Two parallel swing axes at the base: nothing can be the first plane's roll joint.
    let urdf = r#"<robot name="bad">
      <link name="b"/><link name="l1"/><link name="l2"/>
      <joint name="s1" type="revolute"><parent link="b"/><child link="l1"/>
        <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
      <joint name="s2" type="revolute"><parent link="l1"/><child link="l2"/>
        <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
    </robot>"#;
    let robot = urdf_rs::read_from_string(urdf).unwrap();
    let chain = robot::urdf::chain_from_urdf(&robot, None, "l2").unwrap();
    let err = planner::decompose::decompose(&chain, None).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("joint s1"), "{msg}");
    assert!(msg.contains("roll"), "{msg}");
}
