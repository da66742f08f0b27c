//! Issue 53: an enclosure around the arm given as one mesh is judged by its pieces, not its
//! hull: a hollow box (its outer skin and the cell inside as an inward-facing shell) is its
//! walls, and an open bin (one closed shell, concave, decomposed) is refused only where a
//! piece itself, not the box around it, reaches the base. The layout is free and the run
//! clear of it, where both were refused as overlapping the base.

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

/// An open-top bin as one closed shell: floor 5 cm thick 10 cm below the base, walls 5 cm
/// thick 1 m from it, 1 m high.
fn bin_triangles() -> Vec<[[f32; 3]; 3]> {
    let (o, i, top, bottom, floor) = (1.05f32, 1.0f32, 1.0f32, -0.15f32, -0.1f32);
    let ring = |h: f32, z: f32| [[-h, -h, z], [h, -h, z], [h, h, z], [-h, h, z]];
    let (ob, ot, it, ib) = (ring(o, bottom), ring(o, top), ring(i, top), ring(i, floor));
    let quad = |a: [f32; 3], b: [f32; 3], c: [f32; 3], d: [f32; 3]| [[a, b, c], [a, c, d]];
    let mut out: Vec<[[f32; 3]; 3]> = quad(ob[0], ob[3], ob[2], ob[1]).to_vec();
    for k in 0..4 {
        let n = (k + 1) % 4;
        out.extend(quad(ob[k], ob[n], ot[n], ot[k]));
        out.extend(quad(ot[k], ot[n], it[n], it[k]));
        out.extend(quad(it[k], it[n], ib[n], ib[k]));
    }
    out.extend(quad(ib[0], ib[1], ib[2], ib[3]));
    out
}

#[test]
fn a_hollow_box_and_an_open_bin_around_the_arm_are_their_walls() {
    let mut hollow = box_triangles([-1.05, -1.05, -0.15], [1.05, 1.05, 1.5], false);
    hollow.extend(box_triangles([-1.0, -1.0, -0.1], [1.0, 1.0, 1.45], true));
    enclosure_is_clear("hollow", &hollow);
    enclosure_is_clear("bin", &bin_triangles());
}

fn enclosure_is_clear(name: &str, triangles: &[[[f32; 3]; 3]]) {
    let dir = common::scratch("enclosure", name);
    write_stl(&dir.join("cell.stl"), triangles);
    let layouts =
        "[[layouts.cell.meshes]]\nname = \"cell\"\nfile = \"cell.stl\"\ncentre_m = [0.0, 0.0, 0.0]\n";
    let scenario = common::cp7(&dir, "cell", "\"cp\"", layouts, "");
    let (code, out, err) = common::harness(&["layouts", scenario.to_str().unwrap()]);
    assert_eq!(code, 0, "{name}: {err}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["fixed"][0]["classification"]["class"], "free", "{name}: {out}");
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
    assert_eq!(code, 0, "{name}: {err}");
    let summary: serde_json::Value = serde_json::from_str(&out).unwrap();
    // The arm works 0.4-0.7 m from the base: the walls, 1 m away, are farther than that.
    let clearance = summary["metrics"]["min_clearance_mm"].as_f64().unwrap();
    assert!((150.0..1000.0).contains(&clearance), "{name}: {clearance} mm: {summary}");
    assert_eq!(summary["metrics"]["contacts"], 0, "{name}: {summary}");
}
