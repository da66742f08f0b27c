//! Issue 13, point 5: errors say where. A run that fails names the time, the teaching
//! segment and the share of the circle; its Table 5 row keeps the header's column count; a step
//! period longer than the circle and an invalid speed are refused at load with their keys.

mod common;

use std::path::PathBuf;

use common::harness;

fn scenario(name: &str, sweep: &str, speed: &str) -> PathBuf {
    let dir = common::scratch("where", name);
    let urdf = common::repo().join("scenarios/robots/cp7.urdf");
    let text = format!(
        r#"name = "{name}"

[robot]
urdf = "{urdf}"

[task]
p1_m = [0.6470142500145333, 0.0, 0.32574643749636667]
p2_m = [0.4994646902069464, 0.08619785339595142, 0.35401404210866827]
p3_m = [0.5035210597785205, -0.08619785339595137, 0.370239520394965]
speed_m_s = {speed}
tool_axis = "normal"
teaching_points = 8

{wall}
[sweep]
{sweep}
"#,
        urdf = urdf.display(),
        wall = common::WALL
    );
    let path = dir.join("where.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_failed_run_says_when_and_where_and_keeps_the_table_square() {
    let path = scenario(
        "fail",
        "methods = [\"cp\"]\nstep_periods_s = [0.75]\nlayouts = [\"wall\"]\nmodes = [\"kinematic\"]",
        "0.01",
    );
    let out = path.with_file_name("out");
    let (code, _, err) =
        harness(&["sweep", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    // A failed run makes the exit status 1 (issue 19), after every output is written.
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("runs failed") && err.contains("--allow-failures"), "{err}");
    let table = std::fs::read_to_string(out.join("table5.md")).unwrap();
    let header = table.lines().find(|l| l.starts_with("| method")).unwrap();
    let failed = table.lines().find(|l| l.contains(" failed | ")).expect("a failed row");
    let cells = |l: &str| l.trim().trim_matches('|').split('|').count();
    assert_eq!(cells(failed), cells(header), "{failed}");
    assert!(failed.contains("t = 47.1 s, segment 7 (75% of the circle)"), "{failed}");
    assert!(failed.contains("obstacle 'frame'") && failed.contains("branch s-e-w-"), "{failed}");
}

#[test]
fn a_step_period_longer_than_the_circle_is_refused_at_load() {
    let path =
        scenario("long", "methods = [\"cp\"]\nstep_periods_s = [0.75, 100.0]\nlayouts = [\"wall\"]", "0.01");
    let (_, _, err) = harness(&["layouts", path.to_str().unwrap()]);
    assert!(
        err.contains("[sweep] step_periods_s") && err.contains("longer than the circle's duration 62.832 s"),
        "{err}"
    );
}

#[test]
fn an_invalid_speed_names_speed_m_s() {
    let path = scenario("speed", "methods = [\"cp\"]", "-0.01");
    let (_, _, err) = harness(&["layouts", path.to_str().unwrap()]);
    assert!(err.contains("[task] speed_m_s") && !err.contains("p1_m"), "{err}");
}

/// Issue 53: an infinite point and a huge radius scale were blamed on `speed_m_s`, a box a
/// kilometre away "overlaps the robot's base column"; each names its own key.
#[test]
fn absurd_numbers_are_blamed_on_their_own_keys() {
    let cases = [
        ("inf_point", ("p1_m = [0.6470142500145333", "p1_m = [inf"), "[task] p1_m"),
        ("scale", ("teaching_points = 8", "teaching_points = 8\nradius_scale = 1e6"), "[task] radius_scale"),
        ("far_box", ("centre_m = [0.5134593373591202", "centre_m = [1e300"), "centre_m"),
    ];
    for (name, (from, to), key) in cases {
        let path = scenario(name, "methods = [\"cp\"]", "0.01");
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains(from), "{name}: the edit does not apply");
        std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
        let (code, _, err) = harness(&["layouts", path.to_str().unwrap()]);
        assert_ne!(code, 0, "{name}: {err}");
        assert!(
            err.contains(key) && !err.contains("speed_m_s") && !err.contains("base column"),
            "{name}: {err}"
        );
    }
}

/// Issue 53: a document whose root is not `<robot>` was refused for "no chain from a to a".
#[test]
fn a_document_that_is_not_a_urdf_says_so() {
    let dir = common::scratch("errors", "notrobot");
    let path = dir.join("notrobot.urdf");
    std::fs::write(&path, "<?xml version=\"1.0\"?>\n<notrobot name=\"x\"><link name=\"a\"/></notrobot>\n")
        .unwrap();
    let (code, _, err) = harness(&["robot", "--robot", path.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("notrobot.urdf:2: the root element is <notrobot>, not <robot>"), "{err}");
}

/// Issue 53: a `[collision] joints` value that is not a number, or beyond its joint's limits,
/// was taken (a finger placed where it cannot go); it is refused with the joint and its limits.
#[test]
fn an_off_chain_joint_value_outside_its_limits_is_refused() {
    let repo = common::repo();
    let robots = repo.join("scenarios/robots");
    for (value, says) in
        [("0.5", "= 0.5: outside the joint's limits [0, 0.04]"), ("nan", "= NaN: not a number")]
    {
        let dir = common::scratch("errors", &format!("fingers-{value}"));
        std::fs::copy(robots.join("franka_panda.urdf"), dir.join("franka_panda.urdf")).unwrap();
        let settings = std::fs::read_to_string(robots.join("franka_panda.toml")).unwrap().replace(
            "package_paths = [\"packages\"]",
            &format!(
                "package_paths = [{:?}]\njoints = {{ panda_finger_joint1 = {value} }}",
                robots.join("packages").display().to_string()
            ),
        );
        std::fs::write(dir.join("franka_panda.toml"), settings).unwrap();
        let (_, out, err) = harness(&["robot", "--robot", dir.join("franka_panda.urdf").to_str().unwrap()]);
        assert!(
            out.contains(&format!("[collision] joints: \\\"panda_finger_joint1\\\" {says}")),
            "{value}: {out} {err}"
        );
    }
}
