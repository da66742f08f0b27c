//! Issue 50: the robot's own body is an obstacle like any other, for the methods, the (t, psi)
//! map, the start and `harness layouts` as for the verdict and the physics. The paper's arm
//! with the CI paper scenario's frame built into its URDF (four box links fixed to its base)
//! and no obstacle of the layout runs as the plain arm does with the frame as the layout's
//! obstacle: the same class and start in `harness layouts`, the same tool errors, clearances
//! and contacts, run by run. A post of the body on the circle refuses the scenario, naming it.

mod common;

use common::{harness, repo, rows, scratch};
use robot::obstacles::FrameSpec;

/// The frame of `scenarios/ci/paper.toml`.
fn frame() -> FrameSpec {
    FrameSpec {
        name: "frame".into(),
        centre_m: [0.5143383078907675, -0.021016250986559043, 0.46173579846871854],
        rpy_rad: [-0.2701000872578433, 1.2999730462836883, -2.90696311293128],
        outer_width_m: 0.6,
        outer_height_m: 0.5,
        bar_thickness_m: 0.06,
        depth_m: 0.08,
    }
}

/// A box link `name` fixed to cp7's base at `centre`, turned by `rotation`, of `half` extents.
fn box_link(
    name: &str,
    centre: nalgebra::Vector3<f64>,
    rotation: &nalgebra::Matrix3<f64>,
    half: nalgebra::Vector3<f64>,
) -> String {
    let (r, p, y) = nalgebra::Rotation3::from_matrix_unchecked(*rotation).euler_angles();
    format!(
        "<link name=\"{name}\"><collision><geometry><box size=\"{} {} {}\"/></geometry></collision></link>\n\
         <joint name=\"{name}_joint\" type=\"fixed\"><parent link=\"cp7_base\"/><child link=\"{name}\"/>\
         <origin xyz=\"{:.17} {:.17} {:.17}\" rpy=\"{r:.17} {p:.17} {y:.17}\"/></joint>\n",
        2.0 * half.x,
        2.0 * half.y,
        2.0 * half.z,
        centre.x,
        centre.y,
        centre.z
    )
}

/// cp7's URDF with `links` added, written to `dir/name.urdf`.
fn cp7_with(dir: &std::path::Path, name: &str, links: &str) -> std::path::PathBuf {
    let urdf = std::fs::read_to_string(repo().join("scenarios/robots/cp7.urdf")).unwrap().replacen(
        "</robot>",
        &format!("{links}</robot>"),
        1,
    );
    let path = dir.join(format!("{name}.urdf"));
    std::fs::write(&path, urdf).unwrap();
    path
}

/// The CI paper scenario on `urdf` with the one layout `layout` (TOML of its table, after
/// `[layouts.L]`), cp, cp-opt and common, kinematic and physics.
fn scenario(dir: &std::path::Path, name: &str, urdf: &std::path::Path, layout: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(repo().join("scenarios/ci/paper.toml")).unwrap();
    let task = &text[text.find("[task]").unwrap()..text.find("[layouts.none]").unwrap()];
    let text = format!(
        "name = \"{name}\"\n[robot]\nurdf = \"{}\"\nsettings = \"{}\"\n{task}\n[layouts.L]\n{layout}\n\
         [sweep]\nmethods = [\"common\", \"cp\", \"cp-opt\"]\nstep_periods_s = [0.75]\nmodes = [\"kinematic\", \"physics\"]\n\
         [method]\nstart_rule = \"limits\"\n",
        urdf.display(),
        repo().join("scenarios/robots/cp7.toml").display()
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn layouts(path: &std::path::Path) -> serde_json::Value {
    let (code, stdout, stderr) = harness(&["layouts", path.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    v["fixed"][0].clone()
}

#[test]
fn the_frame_as_the_robots_body_is_the_frame_as_the_layouts_obstacle() {
    let dir = scratch("body-obstacle", "frame");
    let bars: String = frame()
        .build()
        .unwrap()
        .parts
        .iter()
        .map(|p| {
            box_link(
                &format!("frame_{}", p.name.rsplit('/').next().unwrap()),
                p.centre,
                &p.rotation,
                p.half_extents,
            )
        })
        .collect();
    let body_urdf = cp7_with(&dir, "cp7_frame", &bars);
    let plain = scenario(
        &dir,
        "plain",
        &repo().join("scenarios/robots/cp7.urdf"),
        &format!("frames = [{}]", toml_frame()),
    );
    let body = scenario(&dir, "body", &body_urdf, "");
    // The map, its class and its start see the body as they see the layout's frame.
    let (a, b) = (layouts(&plain), layouts(&body));
    assert_eq!(a["classification"]["class"], b["classification"]["class"], "{a} {b}");
    assert_eq!(a["start"], b["start"], "{a} {b}");
    assert_eq!(a["first_blocked_at"], b["first_blocked_at"]);
    // Blocking from the start (the limits start rides at the frame), the cause named as the
    // body's link where the layout's names its obstacle.
    assert_eq!(a["classification"]["class"], "blocking", "{a}");
    assert!(a["classification"]["cause"].as_str().unwrap().contains("obstacle 'frame'"), "{a}");
    assert!(b["classification"]["cause"].as_str().unwrap().contains("body link 'frame_"), "{b}");
    // The runs: the paper's methods avoid the body's bars as they avoid the frame's.
    let mut outs = Vec::new();
    for (name, path) in [("plain", &plain), ("body", &body)] {
        let out = dir.join(format!("out-{name}"));
        let (code, _, stderr) =
            harness(&["sweep", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
        assert_eq!(code, 0, "{name}: {stderr}");
        let mut r = rows(&out.join("runs.csv"));
        r.sort_by(|x, y| (&x["method_label"], &x["plant"]).cmp(&(&y["method_label"], &y["plant"])));
        outs.push(r);
    }
    assert_eq!(outs[0].len(), 6);
    for (p, q) in outs[0].iter().zip(&outs[1]) {
        let what = format!("{} {}", p["method_label"], p["plant"]);
        assert_eq!(p["status"], q["status"], "{what}");
        for column in ["err_max_mm", "err_mean_mm", "min_clearance_mm", "contacts", "psi_jumps"] {
            assert_eq!(p[column], q[column], "{what}: {column}");
        }
        assert!(p["min_clearance_mm"].parse::<f64>().unwrap() > 0.0, "{what} keeps clear");
    }
    // cp avoids by jumps, on the body as on the frame.
    assert!(outs[1].iter().any(|r| r["method"] == "cp" && r["psi_jumps"].parse::<u32>().unwrap() > 0));
    assert!(outs[1].iter().all(|r| r["flags"].is_empty()), "{:?}", outs[1]);
    std::fs::remove_dir_all(&dir).ok();
}

/// The frame of [`frame`] as a TOML inline table.
fn toml_frame() -> String {
    let f = frame();
    format!(
        "{{ name = \"frame\", centre_m = {:?}, rpy_rad = {:?}, outer_width_m = {}, outer_height_m = {}, bar_thickness_m = {}, depth_m = {} }}",
        f.centre_m, f.rpy_rad, f.outer_width_m, f.outer_height_m, f.bar_thickness_m, f.depth_m
    )
}

#[test]
fn a_post_of_the_body_on_the_circle_refuses_the_scenario_naming_it() {
    let dir = scratch("body-obstacle", "post");
    // P2 of the CI paper circle: the tool must pass through it.
    let p2 = nalgebra::Vector3::new(0.4994646902069464, 0.08619785339595142, 0.35401404210866827);
    let post = box_link("post", p2, &nalgebra::Matrix3::identity(), nalgebra::Vector3::new(0.01, 0.01, 0.01));
    let urdf = cp7_with(&dir, "cp7_post", &post);
    let path = scenario(&dir, "post", &urdf, "");
    let (code, _, stderr) = harness(&["layouts", path.to_str().unwrap()]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("[robot] urdf")
            && stderr.contains("body link 'post' of the robot")
            && stderr.contains("where the tool must pass"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
