//! Issue 41: the verdict checks the robot as its URDF describes it. A small box just beyond
//! the Panda's flange, where its fingers are and the methods' capsules are not (the methods are
//! told the capsules only here, `[robot] link_model = "capsules"`, so that they drive the
//! fingers into it): with the URDF's geometry the run is flagged with a contact of a finger (or
//! the hand) in kinematic and in physics runs; with `[robot] collision = "capsules"` the same
//! run reads clear.

mod common;

use common::{harness, rows};

fn scenario(dir: &std::path::Path, name: &str, collision: &str, box_centre: [f64; 3]) -> std::path::PathBuf {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let text = format!(
        "name = \"{name}\"\n[robot]\nurdf = \"{}\"\ncollision = \"{collision}\"\nlink_model = \"capsules\"\n\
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

/// The Panda scenario `free` in `dir` (its box far away), the start the methods take in it and
/// the point 85 mm beyond the flange there, among the fingers.
fn free_start_and_fingers(dir: &std::path::Path) -> (std::path::PathBuf, Vec<f64>, nalgebra::Point3<f64>) {
    let free = scenario(dir, "free", "urdf", [2.0, 2.0, 2.0]);
    let (code, stdout, stderr) = harness(&["layouts", free.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    let layouts: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let q: Vec<f64> = serde_json::from_value(layouts["fixed"][0]["start"]["q_rad"].clone()).unwrap();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let model = planner::load_robot(&root.join("scenarios/robots/franka_panda.urdf")).unwrap();
    let p = model.fk(&planner::JointVector::from_column_slice(&q)) * nalgebra::Point3::new(0.0, 0.0, 0.085);
    (free, q, p)
}

#[test]
fn a_box_among_the_fingers_is_a_contact_of_the_real_robot_and_not_of_the_capsules() {
    let dir = common::scratch("real-geometry", "fingers");
    // The start the methods take without the box, and the point 85 mm beyond the flange.
    let (_, _, p) = free_start_and_fingers(&dir);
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

/// An OBJ of two slabs 20 mm thick (20 mm square) facing each other across a 100 mm slot
/// along y, centred on the origin: concave (its hull, the slot filled, is 3.5 times its
/// volume).
fn slot_obj(dir: &std::path::Path) -> std::path::PathBuf {
    let mut text = String::new();
    let mut base = 0;
    for y0 in [-0.07, 0.05] {
        for i in 0..8 {
            let (x, y, z) = (i & 1, (i >> 1) & 1, (i >> 2) & 1);
            text.push_str(&format!(
                "v {} {} {}\n",
                -0.01 + 0.02 * x as f64,
                y0 + 0.02 * y as f64,
                -0.01 + 0.02 * z as f64
            ));
        }
        for f in [[1, 3, 4, 2], [5, 6, 8, 7], [1, 2, 6, 5], [3, 7, 8, 4], [1, 5, 7, 3], [2, 4, 8, 6]] {
            let f = f.map(|k| k + base);
            text.push_str(&format!("f {} {} {} {}\n", f[0], f[1], f[2], f[3]));
        }
        base += 8;
    }
    let path = dir.join("meshes/slot.obj");
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_mesh_obstacle_is_checked_as_its_convex_pieces_in_scene_and_runs() {
    let dir = common::scratch("real-geometry", "mesh-obstacle");
    slot_obj(&dir);
    let (free, q, fingers) = free_start_and_fingers(&dir);
    // The slot around the fingers (its gap along the base y, the fingers' opening direction
    // is not assumed: the gap is wide enough for the hand either way), and shifted by 60 mm
    // along y so that one slab cuts through them.
    let write = |name: &str, dy: f64| {
        let text = std::fs::read_to_string(&free).unwrap().replace(
            "[layouts.hand]\nboxes = [{ name = \"cube\", centre_m = [2, 2, 2], size_m = [0.02, 0.02, 0.02] }]",
            &format!(
                "[layouts.hand]\nmeshes = [{{ name = \"slot\", file = \"meshes/slot.obj\", centre_m = [{}, {}, {}] }}]",
                fingers.x,
                fingers.y + dy,
                fingers.z
            ),
        );
        assert!(text.contains("slot.obj"), "the layout was replaced");
        let path = dir.join(format!("{name}.toml"));
        std::fs::write(&path, text).unwrap();
        path
    };
    let inside = write("inside", 0.0);
    let q_arg = q.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(",");
    let (code, stdout, stderr) = harness(&["scene", inside.to_str().unwrap(), "--q", &q_arg]);
    assert_eq!(code, 0, "{stderr}");
    let scene: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let to_slot: Vec<(String, String, f64)> = scene["distances"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|d| d["obstacle"].as_str().unwrap().starts_with("slot"))
        .map(|d| {
            (
                d["link"].as_str().unwrap().into(),
                d["obstacle"].as_str().unwrap().into(),
                d["distance_m"].as_f64().unwrap(),
            )
        })
        .collect();
    let pieces: std::collections::BTreeSet<&str> = to_slot.iter().map(|d| d.1.as_str()).collect();
    assert!(pieces.len() >= 2, "the concave slot is checked as convex pieces: {pieces:?}");
    let finger =
        to_slot.iter().filter(|d| d.0 == "panda_leftfinger").map(|d| d.2).fold(f64::INFINITY, f64::min);
    assert!(finger > 0.0 && finger < 0.06, "a finger in the slot is clear of its slabs: {finger}");
    // One slab through the fingers: a contact of the real robot with a piece of the mesh, in
    // kinematic and physics runs.
    let through = write("through", 0.06);
    let out = dir.join("out-through");
    let (code, _, stderr) =
        harness(&["sweep", through.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 0, "{stderr}");
    for r in rows(&out.join("runs.csv")) {
        assert!(r["contacts"].parse::<usize>().unwrap() > 0, "{}: {r:?}", r["plant"]);
        assert!(r["flags"].contains("obstacle part 'slot/"), "{}", r["flags"]);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The same box as a link of the robot's own body (a post on its base) instead of a layout
/// obstacle: the verdict names it as the robot's own link, and in physics it is a collider
/// (the fingers are stopped by it as by the layout's box, not passed through as in a free run).
#[test]
fn a_fixed_link_of_the_robots_body_is_checked_and_is_a_physics_collider() {
    let dir = common::scratch("real-geometry", "body-post");
    let (free, _, p) = free_start_and_fingers(&dir);
    let robots = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/robots");
    // The URDF with a 20 mm post fixed to the base where the fingers start, and its settings
    // with the package folder made absolute.
    let urdf = std::fs::read_to_string(robots.join("franka_panda.urdf")).unwrap().replacen(
        "</robot>",
        &format!(
            "<link name=\"post\"><collision><geometry><box size=\"0.02 0.02 0.02\"/></geometry></collision></link>\n\
             <joint name=\"post_joint\" type=\"fixed\"><parent link=\"panda_link0\"/><child link=\"post\"/>\
             <origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/></joint>\n</robot>",
            p.x, p.y, p.z
        ),
        1,
    );
    std::fs::write(dir.join("panda_post.urdf"), urdf).unwrap();
    let settings = std::fs::read_to_string(robots.join("franka_panda.toml")).unwrap().replace(
        "package_paths = [\"packages\"]",
        &format!("package_paths = [{:?}]", robots.join("packages")),
    );
    std::fs::write(dir.join("panda_post.toml"), settings).unwrap();
    let body = dir.join("body.toml");
    let text = std::fs::read_to_string(&free).unwrap().replace(
        robots.join("franka_panda.urdf").to_str().unwrap(),
        dir.join("panda_post.urdf").to_str().unwrap(),
    );
    std::fs::write(&body, text).unwrap();
    let cube = scenario(&dir, "cube", "urdf", [p.x, p.y, p.z]);
    let mut err = std::collections::BTreeMap::new();
    for (name, path) in [("free", &free), ("body", &body), ("cube", &cube)] {
        let out = dir.join(format!("out-{name}"));
        let (code, _, stderr) =
            harness(&["sweep", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
        assert_eq!(code, 0, "{name}: {stderr}");
        for r in rows(&out.join("runs.csv")) {
            if name == "body" {
                assert!(r["contacts"].parse::<usize>().unwrap() > 0, "{r:?}");
                assert!(r["flags"].contains("the robot's own link 'post'"), "{}", r["flags"]);
            }
            err.insert((name, r["plant"].clone()), r["err_max_mm"].parse::<f64>().unwrap());
        }
    }
    let physics = |n: &'static str| err[&(n, "physics".to_string())];
    let (free_e, body_e, cube_e) = (physics("free"), physics("body"), physics("cube"));
    // Measured: free 10.9 mm, the post 162 mm, the layout's box 145 mm (the methods see the
    // post as they see the box, a part of the robot's body, but their capsules do not cover
    // the fingers: both runs press them into it).
    assert!(body_e > 3.0 * free_e, "the post stops the fingers in physics: {body_e} mm vs free {free_e} mm");
    assert!(cube_e > 3.0 * free_e, "as the layout's box does: {cube_e} mm vs free {free_e} mm");
    std::fs::remove_dir_all(&dir).ok();
}
