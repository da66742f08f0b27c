//! Issue 53: the fuzzers' new surfaces. Hundreds of byte-level mutations each of a binary STL
//! obstacle mesh (its header's triangle count, its records), an SRDF and the CSV tables
//! `harness check` reads: nothing panics, and every refusal is an error that names the file
//! (cargo-fuzz needs a nightly toolchain; these run in CI instead, `regression_corpus.rs`).

mod common;

use std::panic::{AssertUnwindSafe, catch_unwind};

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// `bytes` with one to three random edits: a byte replaced, removed, doubled or inserted, a
/// 32-bit word overwritten with an extreme value (a count, a float), or the data cut.
fn mutate(bytes: &[u8], rng: &mut Pcg64) -> Vec<u8> {
    let mut b = bytes.to_vec();
    let pool: &[u8] = b"\x00\x1b\x7f\xff\xfe\"<>/=,:-+.eE0123456789 nNaI\n";
    for _ in 0..rng.random_range(1..=3) {
        if b.is_empty() {
            b.push(b'<');
        }
        let at = rng.random_range(0..b.len());
        match rng.random_range(0..6) {
            0 => b[at] = pool[rng.random_range(0..pool.len())],
            1 => {
                b.remove(at);
            }
            2 => b.insert(at, b[at]),
            3 => b.insert(at, pool[rng.random_range(0..pool.len())]),
            4 => {
                let words: [[u8; 4]; 5] = [
                    u32::MAX.to_le_bytes(),
                    0x7fff_ffffu32.to_le_bytes(),
                    f32::NAN.to_le_bytes(),
                    f32::MAX.to_le_bytes(),
                    0u32.to_le_bytes(),
                ];
                let w = words[rng.random_range(0..words.len())];
                for (k, byte) in w.iter().enumerate() {
                    if let Some(slot) = b.get_mut(at + k) {
                        *slot = *byte;
                    }
                }
            }
            _ => b.truncate(at),
        }
    }
    b
}

/// A binary STL of a tetrahedron 0.1 m across.
fn tetrahedron_stl() -> Vec<u8> {
    let p = [[0.0f32, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]];
    let faces = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
    let mut out = vec![0u8; 80];
    out.extend(4u32.to_le_bytes());
    for f in faces {
        out.extend([0u8; 12]);
        for v in f {
            for c in p[v] {
                out.extend(c.to_le_bytes());
            }
        }
        out.extend([0u8; 2]);
    }
    out
}

#[test]
fn mutated_binary_stl_meshes_never_panic_and_name_the_obstacle_and_file() {
    let dir = common::scratch("mutated-files", "stl");
    let file = dir.join("part.stl");
    let good = tetrahedron_stl();
    let mut rng = Pcg64::seed_from_u64(53);
    let (mut loaded, mut refused) = (0, 0);
    for k in 0..600 {
        let bytes = if k == 0 { good.clone() } else { mutate(&good, &mut rng) };
        std::fs::write(&file, &bytes).unwrap();
        let spec = robot::obstacles::MeshSpec {
            name: "part".into(),
            file: file.clone(),
            centre_m: [0.5, 0.0, 0.3],
            rpy_rad: [0.0; 3],
            scale: [1.0; 3],
        };
        let result = catch_unwind(AssertUnwindSafe(|| spec.build()))
            .unwrap_or_else(|_| panic!("mutation {k} panicked: {bytes:?}"));
        match result {
            Ok(o) => {
                assert!(!o.parts.is_empty(), "mutation {k}: an obstacle without parts");
                loaded += 1;
            }
            Err(e) => {
                assert!(e.contains("\"part\"") && e.contains("part.stl"), "mutation {k}: {e}");
                assert!(!e.contains('\n'), "mutation {k}: one line: {e}");
                refused += 1;
            }
        }
    }
    assert!(loaded >= 1 && refused >= 100, "loaded {loaded}, refused {refused}");
}

#[test]
fn mutated_srdfs_never_panic_and_name_the_file() {
    let dir = common::scratch("mutated-files", "srdf");
    let urdf = common::repo().join("scenarios/robots/cp7.urdf");
    let model = planner::load_robot(&urdf).unwrap();
    let good = "<?xml version=\"1.0\"?>\n<robot name=\"cp7\">\n  <disable_collisions link1=\"cp7_base\" link2=\"cp7_link1\" reason=\"Adjacent\"/>\n  <disable_collisions link1=\"cp7_link1\" link2=\"cp7_link2\" reason=\"Adjacent\"/>\n</robot>\n";
    let file = dir.join("arm.srdf");
    let mut rng = Pcg64::seed_from_u64(54);
    let (mut loaded, mut refused) = (0, 0);
    for k in 0..300 {
        let bytes = if k == 0 { good.as_bytes().to_vec() } else { mutate(good.as_bytes(), &mut rng) };
        std::fs::write(&file, &bytes).unwrap();
        let options = robot::geometry::GeometryOptions { srdf: Some(file.clone()), ..Default::default() };
        let result = catch_unwind(AssertUnwindSafe(|| {
            robot::geometry::RobotGeometry::load(&urdf, model.chain(), &options)
        }))
        .unwrap_or_else(|_| panic!("mutation {k} panicked: {}", String::from_utf8_lossy(&bytes)));
        match result {
            Ok(_) => loaded += 1,
            Err(e) => {
                let e = format!("{e:#}");
                assert!(e.contains("arm.srdf"), "mutation {k}: {e}");
                refused += 1;
            }
        }
    }
    assert!(loaded >= 1 && refused >= 50, "loaded {loaded}, refused {refused}");
}

#[test]
fn mutated_tables_given_to_check_never_panic() {
    let golden = common::repo().join("results/golden");
    let out = common::scratch("mutated-files", "check");
    let mut rng = Pcg64::seed_from_u64(55);
    let tables = ["runs.csv", "table5.csv", "segments.csv", "stats.csv"];
    let mut failed = 0;
    for k in 0..200 {
        for t in tables {
            std::fs::copy(golden.join(t), out.join(t)).unwrap();
        }
        let victim = tables[k % tables.len()];
        let good = std::fs::read(golden.join(victim)).unwrap();
        // Edits anywhere in a table of tens of kilobytes: a few at once.
        let mut bytes = good.clone();
        for _ in 0..rng.random_range(1..=4) {
            bytes = mutate(&bytes, &mut rng);
        }
        std::fs::write(out.join(victim), &bytes).unwrap();
        let tol = harness::report::check::Tolerance { rel: 0.05, abs_mm: 0.001 };
        let result = catch_unwind(AssertUnwindSafe(|| harness::report::check::check(&out, &golden, tol)))
            .unwrap_or_else(|_| panic!("mutation {k} of {victim} panicked"));
        if let Err(e) = result {
            let e = format!("{e:#}");
            assert!(e.contains(victim) || e.contains(&out.display().to_string()), "mutation {k}: {e}");
            failed += 1;
        }
    }
    assert!(failed < 200, "every mutation was an error: the check never read a table");
}

/// Issue 54: run files are gzipped. Mutations of a run file's gzip bytes (its header, its
/// deflate stream, its CRC) and of the JSON inside: reading never panics, and each is either
/// read or refused with a reason.
#[test]
fn mutated_run_files_never_panic() {
    use std::io::Write as _;
    let dir = common::scratch("mutated-files", "runfiles");
    let text = "{\"harness_version\":\"0.1.0\",\"id\":\"abc\",\"key\":\"k\",\"record\":{}}\n";
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    gz.write_all(text.as_bytes()).unwrap();
    let good = gz.finish().unwrap();
    let mut rng = Pcg64::seed_from_u64(56);
    let (mut read, mut refused) = (0, 0);
    for k in 0..400 {
        let (name, bytes) = if k % 2 == 0 {
            ("run.json.gz", mutate(&good, &mut rng))
        } else {
            ("run.json", mutate(text.as_bytes(), &mut rng))
        };
        let path = dir.join(name);
        std::fs::write(&path, &bytes).unwrap();
        let result = catch_unwind(AssertUnwindSafe(|| harness::sweep::store::read_run_file(&path)))
            .unwrap_or_else(|_| panic!("mutation {k} of {name} panicked"));
        match result {
            Ok(t) => {
                let _ = serde_json::from_str::<harness::sweep::store::StoredRun>(&t);
                read += 1;
            }
            Err(e) => {
                assert!(!format!("{e:#}").is_empty());
                refused += 1;
            }
        }
    }
    assert!(read >= 100 && refused >= 50, "read {read}, refused {refused}");
}

/// Issue 53: mutated URDFs (a byte replaced, removed, doubled or inserted anywhere): loading
/// never panics, every refusal names the file, and nearly every one its line (urdf-rs names
/// none; `robot::urdf` finds the element).
#[test]
fn mutated_urdfs_never_panic_and_name_the_file_and_mostly_the_line() {
    let dir = common::scratch("mutated-files", "urdf");
    let good = std::fs::read(common::repo().join("harness/tests/corpus/robots/cp7.urdf")).unwrap();
    std::fs::copy(common::repo().join("harness/tests/corpus/robots/cp7.toml"), dir.join("arm.toml")).unwrap();
    let file = dir.join("arm.urdf");
    let mut rng = Pcg64::seed_from_u64(57);
    let (mut loaded, mut refused, mut with_line) = (0, 0, 0);
    for k in 0..300 {
        let bytes = mutate(&good, &mut rng);
        std::fs::write(&file, &bytes).unwrap();
        let result = catch_unwind(AssertUnwindSafe(|| planner::load_robot(&file)))
            .unwrap_or_else(|_| panic!("mutation {k} panicked: {}", String::from_utf8_lossy(&bytes)));
        match result {
            Ok(_) => loaded += 1,
            Err(e) => {
                let mut e_chain = e.to_string();
                let mut source = std::error::Error::source(&e);
                while let Some(s) = source {
                    e_chain.push_str(&format!(": {s}"));
                    source = s.source();
                }
                let e = e_chain;
                assert!(e.contains("arm.urdf") || e.contains("arm.toml"), "mutation {k}: {e}");
                refused += 1;
                let line = e.rsplit_once("arm.urdf:").and_then(|(_, r)| r.chars().next());
                let placed = line.is_some_and(|c| c.is_ascii_digit())
                    || e.contains("arm.toml")
                    || e.contains(": line ");
                if !placed && std::env::var_os("SHOW_UNPLACED").is_some() {
                    eprintln!("unplaced: {e}");
                }
                with_line += usize::from(placed);
            }
        }
    }
    assert!(loaded >= 1 && refused >= 50, "loaded {loaded}, refused {refused}");
    assert!(with_line * 10 >= refused * 9, "{with_line} of {refused} refusals name a line");
}
