//! Issue 13: any 7-DOF URDF without a settings file. The settings are inferred (and the
//! inference equals the bundled files where they exist), `--write-settings` writes them, and
//! a sweep with only `link_radius_m` in the settings gives the bundled tables.

mod common;

use std::path::Path;

use common::{harness, repo};
use serde_json::Value;

fn scratch(name: &str) -> std::path::PathBuf {
    common::scratch("infer", name)
}

fn setting(file: &Path, key: &str) -> Option<String> {
    let text = std::fs::read_to_string(file).ok()?;
    let table: toml::Table = toml::from_str(&text).unwrap();
    table.get(key).map(|v| v.as_str().map_or_else(|| v.to_string(), str::to_string))
}

/// The settings files hidden: the robot still loads; the inferred tip and redundancy joint
/// are the bundled files' for every robot that has one, and the xArm 7 says why its IK is
/// numerical and which obstacle check it gets.
#[test]
fn robot_works_with_the_settings_files_hidden() {
    let dir = scratch("hidden");
    for file in ["cp7", "kuka_iiwa", "franka_panda", "xarm7"] {
        let urdf = dir.join(format!("{file}.urdf"));
        std::fs::copy(repo().join(format!("scenarios/robots/{file}.urdf")), &urdf).unwrap();
        let (code, out, err) = harness(&["robot", "--robot", urdf.to_str().unwrap()]);
        assert_eq!(code, 0, "{file}: {err}");
        let v: Value = serde_json::from_str(&out).unwrap();
        let bundled = repo().join(format!("scenarios/robots/{file}.toml"));
        for key in ["tip_link", "redundancy_joint"] {
            // The Panda's file names the flange (panda_link8); the rule follows its one fixed
            // joint on to panda_hand, where the fingers branch off.
            let expected = if file == "franka_panda" && key == "tip_link" {
                Some("panda_hand".into())
            } else {
                setting(&bundled, key)
            };
            if let Some(expected) = expected {
                assert_eq!(v[key].as_str().unwrap(), expected, "{file}: {key}");
            }
            let inferred = v["inferred"].as_array().unwrap();
            assert!(
                inferred.iter().any(|i| i["key"] == key && !i["why"].as_str().unwrap().is_empty()),
                "{file}: {key}"
            );
        }
        let numerical = file == "xarm7";
        assert_eq!(v["ik"]["solver"], if numerical { "numerical" } else { "closed-form" }, "{file}");
        assert_eq!(v["clearance_check"], if numerical { "capsules-3d" } else { "in-plane" }, "{file}");
        if numerical {
            let why = v["ik"]["closed_form_unavailable"].as_str().unwrap();
            assert!(
                why.contains("joint5, joint6, joint7 do not meet") && why.contains("7.600e-2 m"),
                "{why}"
            );
        }
        assert_eq!(v["link_radius_m"], 0.05, "{file}");
        if file == "cp7" {
            // Primitives (its tubes): the radius is the one that covers them, fitted as a
            // scenario fits it, said in the inferred keys.
            let inferred = v["inferred"].as_array().unwrap();
            let why = inferred.iter().find(|i| i["key"] == "link_radius_m").unwrap()["why"].as_str().unwrap();
            assert!(why.contains("capsule radius around the link segments"), "{why}");
        } else {
            // Meshes only: the documented default radius, with a warning.
            assert!(
                v["warnings"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|w| w.as_str().unwrap().contains("link_radius_m")),
                "{file}"
            );
        }
    }
}

#[test]
fn write_settings_writes_what_was_inferred_and_never_overwrites() {
    let dir = scratch("write");
    let urdf = dir.join("xarm7.urdf");
    std::fs::copy(repo().join("scenarios/robots/xarm7.urdf"), &urdf).unwrap();
    let (code, _, err) = harness(&["robot", "--robot", urdf.to_str().unwrap(), "--write-settings"]);
    assert_eq!(code, 0, "{err}");
    let written = dir.join("xarm7.toml");
    assert_eq!(setting(&written, "tip_link").as_deref(), Some("link_eef"));
    assert_eq!(setting(&written, "redundancy_joint").as_deref(), Some("joint3"));
    assert_eq!(setting(&written, "link_radius_m").as_deref(), Some("0.05"));
    let before = std::fs::read(&written).unwrap();
    let (code, _, err) = harness(&["robot", "--robot", urdf.to_str().unwrap(), "--write-settings"]);
    assert_ne!(code, 0);
    assert!(err.contains("xarm7.toml") && err.contains("not overwritten"), "{err}");
    assert_eq!(std::fs::read(&written).unwrap(), before);
    // The written file loads and gives the same model.
    let (code, out, err) = harness(&["robot", "--robot", urdf.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["inferred"].as_array().unwrap().len(), 0);
    assert_eq!(v["redundancy_joint"], "joint3");
}

/// The CI iiwa scenario with a settings file that holds only `link_radius_m`: the same
/// tables, byte for byte, as with the bundled settings (runs.csv but for its `acm`, which says
/// the pairs were computed here and read from the settings there).
#[test]
fn only_link_radius_in_the_settings_gives_the_same_tables() {
    let dir = scratch("radius");
    std::fs::create_dir_all(dir.join("robots")).unwrap();
    std::fs::create_dir_all(dir.join("ci")).unwrap();
    std::fs::copy(repo().join("scenarios/robots/kuka_iiwa.urdf"), dir.join("robots/kuka_iiwa.urdf")).unwrap();
    // Its collision meshes, which the URDF names relative to itself (the allowed pairs are
    // computed, as the bundled settings' were).
    std::fs::create_dir_all(dir.join("robots/meshes")).unwrap();
    for e in std::fs::read_dir(repo().join("scenarios/robots/meshes")).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), dir.join("robots/meshes").join(e.file_name())).unwrap();
    }
    let radius = setting(&repo().join("scenarios/robots/kuka_iiwa.toml"), "link_radius_m").unwrap();
    std::fs::write(dir.join("robots/kuka_iiwa.toml"), format!("link_radius_m = {radius}\n")).unwrap();
    std::fs::copy(repo().join("scenarios/ci/iiwa.toml"), dir.join("ci/iiwa.toml")).unwrap();
    let (ours, bundled) = (dir.join("out-inferred"), dir.join("out-bundled"));
    for (scenario, out) in
        [(dir.join("ci/iiwa.toml"), &ours), (repo().join("scenarios/ci/iiwa.toml"), &bundled)]
    {
        let (code, _, err) =
            harness(&["sweep", scenario.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
        assert_eq!(code, 0, "{err}");
    }
    for table in ["table5.md", "runs.csv"] {
        let read = |dir: &std::path::Path| {
            let text = std::fs::read_to_string(dir.join(table)).unwrap();
            if table != "runs.csv" {
                return text;
            }
            let mut r = csv::Reader::from_reader(text.as_bytes());
            let acm = r.headers().unwrap().iter().position(|h| h == "acm").expect("runs.csv has acm");
            r.records()
                .map(|row| {
                    row.unwrap()
                        .iter()
                        .enumerate()
                        .filter(|(k, _)| *k != acm)
                        .map(|(_, c)| c)
                        .collect::<Vec<_>>()
                        .join(",")
                })
                .collect::<Vec<_>>()
                .join("\n")
        };
        let (a, b) = (read(&ours), read(&bundled));
        assert!(!a.is_empty());
        assert_eq!(a, b, "{table}");
    }
}

/// Issue 50: `harness robot` fits the methods' link model as a scenario does. The iiwa with its
/// meshes and no settings file: the radius inferred from the collision shapes (the median of
/// the links' covering radii) is the same in `harness robot` and in a scenario's `harness
/// scene`, and so are the links the capsules leave uncovered.
#[test]
fn robot_and_a_scenario_fit_the_same_link_model() {
    let dir = scratch("fitted");
    std::fs::copy(repo().join("scenarios/robots/kuka_iiwa.urdf"), dir.join("kuka_iiwa.urdf")).unwrap();
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    for e in std::fs::read_dir(repo().join("scenarios/robots/meshes")).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), dir.join("meshes").join(e.file_name())).unwrap();
    }
    let urdf = dir.join("kuka_iiwa.urdf");
    let (code, out, err) = harness(&["robot", "--robot", urdf.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let robot: Value = serde_json::from_str(&out).unwrap();
    let inferred = robot["inferred"].as_array().unwrap();
    let why = inferred.iter().find(|i| i["key"] == "link_radius_m").unwrap()["why"].as_str().unwrap();
    assert!(why.contains("capsule radius around the link segments"), "{why}");
    assert!(!robot["collision"]["covered_links"].as_array().unwrap().is_empty(), "{robot}");
    // Meshes only: the loader's radius defaulted, and said so; the fit to the meshes answers it.
    let unfitted = planner::load_robot(&urdf).unwrap();
    let said = unfitted.radius_warning().expect("the default radius is warned of").to_string();
    assert!(unfitted.warnings().contains(&said), "{:?}", unfitted.warnings());
    assert!(!robot["warnings"].to_string().contains("link_radius_m defaults to"), "{}", robot["warnings"]);
    let scenario = dir.join("s.toml");
    std::fs::write(
        &scenario,
        format!(
            "[robot]\nurdf = \"{}\"\n[task]\ncentre_m = [0.55, 0.0, 0.35]\nradius_m = 0.1\nnormal = [0, 0, 1]\n\
             speed_m_s = 0.02\ntool_axis = \"normal\"\n[layouts.none]\n",
            urdf.display()
        ),
    )
    .unwrap();
    let picture = dir.join("scene");
    let (code, out, err) = harness(&[
        "scene",
        scenario.to_str().unwrap(),
        "--layout",
        "none",
        "--out",
        picture.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("link_radius_m defaults to"), "{err}");
    let scene: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(scene["links"]["link_radius_m"], robot["link_radius_m"], "{}", scene["links"]);
    std::fs::remove_dir_all(&dir).ok();
}
