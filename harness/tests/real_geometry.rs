//! Issue 41: the verdict checks the robot as its URDF describes it. A small box just beyond
//! the Panda's flange, where its fingers are and the methods' capsules are not: with the URDF's
//! geometry the run is flagged with a contact of a finger (or the hand) in kinematic and in
//! physics runs; with `[robot] collision = "capsules"` the same run reads clear.

mod common;

use common::{harness, rows};

fn scenario(dir: &std::path::Path, name: &str, collision: &str, box_centre: [f64; 3]) -> std::path::PathBuf {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let text = format!(
        "name = \"{name}\"\n[robot]\nurdf = \"{}\"\ncollision = \"{collision}\"\n\
         [task]\np1_m = [0.5970142500145332, 0.0, 0.32574643749636667]\n\
         p2_m = [0.44946469020694635, 0.08619785339595142, 0.35401404210866827]\n\
         p3_m = [0.4535210597785204, -0.08619785339595137, 0.370239520394965]\n\
         speed_m_s = 0.05\ntool_axis = \"normal\"\n\
         [layouts.hand]\nboxes = [{{ name = \"cube\", centre_m = [{}, {}, {}], size_m = [0.02, 0.02, 0.02] }}]\n\
         [method]\nsafety_distance_m = 0.005\n[sweep]\nmethods = [\"cp-opt\"]\nmodes = [\"kinematic\", \"physics\"]\n",
        root.join("scenarios/robots/franka_panda.urdf").display(),
        box_centre[0],
        box_centre[1],
        box_centre[2]
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_box_among_the_fingers_is_a_contact_of_the_real_robot_and_not_of_the_capsules() {
    let dir = common::scratch("real-geometry", "fingers");
    // The start the methods take without the box, and the point 85 mm beyond the flange.
    let free = scenario(&dir, "free", "urdf", [2.0, 2.0, 2.0]);
    let (code, stdout, stderr) = harness(&["layouts", free.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    let layouts: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let q: Vec<f64> = serde_json::from_value(layouts["fixed"][0]["start"]["q_rad"].clone()).unwrap();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let model = planner::load_robot(&root.join("scenarios/robots/franka_panda.urdf")).unwrap();
    let p = model.fk(&planner::JointVector::from_column_slice(&q)) * nalgebra::Point3::new(0.0, 0.0, 0.085);
    let centre = [p.x, p.y, p.z];
    for (collision, contact) in [("urdf", true), ("capsules", false)] {
        let path = scenario(&dir, collision, collision, centre);
        let out = dir.join(format!("out-{collision}"));
        let (code, _, stderr) =
            harness(&["sweep", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
        assert_eq!(code, 0, "{collision}: {stderr}");
        let runs = rows(&out.join("runs.csv"));
        assert_eq!(runs.len(), 2, "kinematic and physics");
        for r in &runs {
            let contacts: usize = r["contacts"].parse().unwrap();
            assert_eq!(contacts > 0, contact, "{collision} {}: {r:?}", r["plant"]);
            if contact {
                assert_eq!(r["status"], "flagged");
                let flags = &r["flags"];
                assert!(
                    ["panda_leftfinger", "panda_rightfinger", "panda_hand"]
                        .iter()
                        .any(|l| flags.contains(&format!("link {l} and obstacle part 'cube'"))),
                    "{flags}"
                );
            }
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}
