//! Issue 53: an enclosure around the arm given as one mesh (a hollow box: its outer skin and
//! the cell inside as an inward-facing shell) is its walls, not the solid block its hull is:
//! the layout is free and the run clear of it, where it was refused as overlapping the base.

mod common;

/// A binary STL of triangles.
fn write_stl(path: &std::path::Path, triangles: &[[[f32; 3]; 3]]) {
    let mut bytes = vec![0u8; 80];
    bytes.extend((triangles.len() as u32).to_le_bytes());
    for t in triangles {
        bytes.extend([0u8; 12]);
        for p in t {
            for c in p {
                bytes.extend(c.to_le_bytes());
            }
        }
        bytes.extend([0u8; 2]);
    }
    std::fs::write(path, bytes).unwrap();
}

/// A box's 12 triangles, facing out (or in, for a cavity).
fn box_triangles(lo: [f32; 3], hi: [f32; 3], inward: bool) -> Vec<[[f32; 3]; 3]> {
    let corner = |k: usize| [0, 1, 2].map(|a| if (k >> a) & 1 == 1 { hi[a] } else { lo[a] });
    let faces = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let mut out = Vec::new();
    for [a, b, c, d] in faces {
        for t in [[a, b, c], [a, c, d]] {
            let t = if inward { [t[0], t[2], t[1]] } else { t };
            out.push(t.map(corner));
        }
    }
    out
}

#[test]
fn a_hollow_box_around_the_arm_is_its_walls() {
    let dir = common::scratch("enclosure", "hollow");
    let mut triangles = box_triangles([-1.05, -1.05, -0.15], [1.05, 1.05, 1.5], false);
    triangles.extend(box_triangles([-1.0, -1.0, -0.1], [1.0, 1.0, 1.45], true));
    write_stl(&dir.join("cell.stl"), &triangles);
    let layouts =
        "[[layouts.cell.meshes]]\nname = \"cell\"\nfile = \"cell.stl\"\ncentre_m = [0.0, 0.0, 0.0]\n";
    let scenario = common::cp7(&dir, "cell", "\"cp\"", layouts, "");
    let (code, out, err) = common::harness(&["layouts", scenario.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["fixed"][0]["classification"]["class"], "free", "{out}");
    let run = dir.join("run");
    let (code, out, err) = common::harness(&[
        "run",
        scenario.to_str().unwrap(),
        "--method",
        "cp",
        "--layout",
        "cell",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let summary: serde_json::Value = serde_json::from_str(&out).unwrap();
    // The arm works 0.4-0.7 m from the base: the walls, 1 m away, are farther than that.
    let clearance = summary["metrics"]["min_clearance_mm"].as_f64().unwrap();
    assert!((150.0..1000.0).contains(&clearance), "{clearance} mm: {summary}");
    assert_eq!(summary["metrics"]["contacts"], 0, "{summary}");
}
