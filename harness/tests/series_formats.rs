//! Issue 44: a sweep's series are Parquet by default and CSV on request (`--series csv` or the
//! scenario's `[sweep] series`); the harness reads either back (the figures' columns), `--resume`
//! reruns a run whose series is in the other format, and `merge` keeps the shards' format and
//! refuses shards of two.

use std::path::{Path, PathBuf};

use common::{repo, scratch};
use harness::run::series_file::{read_columns, read_series};

mod common;

/// Runs the `harness` binary: its exit code and what it wrote on both streams.
fn harness(args: &[&str]) -> (i32, String) {
    let (code, stdout, stderr) = common::harness(args);
    (code, stdout + &stderr)
}

/// `harness merge A B --out OUT`.
fn merge(a: &Path, b: &Path, out: &Path) -> (i32, String) {
    harness(&["merge", a.to_str().unwrap(), b.to_str().unwrap(), "--out", out.to_str().unwrap()])
}

/// The CI's paper scenario, fast and small: cp and cp-opt, both layouts, kinematic and the
/// impedance drive (8 runs); `extra` appended to its `[sweep]` table.
fn scenario(dir: &Path, extra: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("scenarios/ci/paper.toml"))
        .unwrap()
        .replace(
            "urdf = \"../robots/cp7.urdf\"",
            &format!("urdf = {:?}", repo().join("scenarios/robots/cp7.urdf")),
        )
        .replace("speed_m_s = 0.01", "speed_m_s = 0.05")
        .replace("drive = [\"ideal\", \"impedance\"]", "drive = \"impedance\"")
        .replace("end_of_step_corrections = [0, 2]", "end_of_step_corrections = 0")
        .replace(
            "methods = [\"common\", \"cp\", \"cp-opt\", \"diffik\"]",
            &format!("methods = [\"cp\", \"cp-opt\"]\n{extra}"),
        );
    let path = dir.join("small.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn sweep(target: &Path, out: &Path, extra: &[&str]) -> String {
    let mut args = vec!["sweep", target.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"];
    args.extend_from_slice(extra);
    let (code, text) = harness(&args);
    assert_eq!(code, 0, "{text}");
    text
}

fn series_files(out: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> =
        std::fs::read_dir(out.join("series")).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    files
}

fn extensions(out: &Path) -> Vec<String> {
    let mut e: Vec<String> =
        series_files(out).iter().map(|p| p.extension().unwrap().to_string_lossy().into_owned()).collect();
    e.dedup();
    e
}

#[test]
fn parquet_by_default_csv_on_request_and_both_read_back_alike() {
    let dir = scratch("series", "formats");
    let sc = scenario(&dir, "");
    let (parquet, csv) = (dir.join("parquet"), dir.join("csv"));
    sweep(&sc, &parquet, &[]);
    sweep(&sc, &csv, &["--series", "csv"]);
    assert_eq!(extensions(&parquet), ["parquet"]);
    assert_eq!(extensions(&csv), ["csv"]);
    let runs = std::fs::read_to_string(parquet.join("runs.csv")).unwrap();
    assert_eq!(runs.matches(".parquet").count(), 8, "runs.csv names each run's file");
    assert_eq!(runs.replace(".parquet", ".csv"), std::fs::read_to_string(csv.join("runs.csv")).unwrap());
    let (a, b) = (series_files(&parquet), series_files(&csv));
    assert_eq!(a.len(), 8);
    for (p, c) in a.iter().zip(&b) {
        assert_eq!(p.file_stem(), c.file_stem());
        let (pc, cc) = (read_columns(p).unwrap(), read_columns(c).unwrap());
        let names = |x: &[(String, Vec<f64>)]| x.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
        assert_eq!(names(&pc), names(&cc));
        assert_eq!(pc.len(), 41);
        for ((name, x), (_, y)) in pc.iter().zip(&cc) {
            assert_eq!(x.len(), y.len(), "{name}");
            assert!(x.len() > 20, "{name}");
            for (u, v) in x.iter().zip(y) {
                // Within one unit of the CSV's last digit (1e-9 at most places, 1e-3 for time
                // and clearance); NaN exactly where the CSV is empty.
                assert!(u.is_nan() == v.is_nan() && (u.is_nan() || (u - v).abs() <= 1e-3), "{name}: {u} {v}");
            }
        }
        let (ps, cs) = (read_series(p).unwrap(), read_series(c).unwrap());
        assert_eq!(ps.t, cs.t);
        assert!(ps.q.iter().zip(&cs.q).all(|(u, v)| u.iter().zip(v).all(|(x, y)| (x - y).abs() < 1e-9)));
    }
    // Written twice, the same bytes.
    let again = dir.join("again");
    sweep(&sc, &again, &["--jobs", "1"]);
    for (x, y) in a.iter().zip(series_files(&again)) {
        assert!(std::fs::read(x).unwrap() == std::fs::read(&y).unwrap(), "{}", x.display());
    }
    // The figures read the Parquet files.
    let (code, text) = harness(&["plot", parquet.to_str().unwrap()]);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("figure files"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_scenario_key_chooses_and_resume_and_merge_follow_the_format() {
    let dir = scratch("series", "resume");
    let sc = scenario(&dir, "series = \"csv\"");
    let out = dir.join("out");
    sweep(&sc, &out, &[]);
    assert_eq!(extensions(&out), ["csv"], "the scenario's [sweep] series");
    // Resumed in the other format: every run again (none has a Parquet series), the CSV gone.
    let text = sweep(&sc, &out, &["--resume", "--series", "parquet"]);
    assert!(text.starts_with("8 runs, 0 failed"), "{text}");
    assert_eq!(extensions(&out), ["parquet"]);
    // Resumed in the same format, or without --series (the folder's): nothing runs again.
    let text = sweep(&sc, &out, &["--resume", "--series", "parquet"]);
    assert!(text.starts_with("8 runs (8 resumed)"), "{text}");
    let text = sweep(&sc, &out, &["--resume"]);
    assert!(text.starts_with("8 runs (8 resumed)"), "{text}");
    assert_eq!(extensions(&out), ["parquet"], "the folder's --series kept");
    // Shards in CSV merge to CSV; shards of two formats are refused.
    let (s1, s2) = (dir.join("s1"), dir.join("s2"));
    sweep(&sc, &s1, &["--shard", "1/2"]);
    sweep(&sc, &s2, &["--shard", "2/2"]);
    let merged = dir.join("merged");
    let (code, text) = merge(&s1, &s2, &merged);
    assert_eq!(code, 0, "{text}");
    assert_eq!(extensions(&merged), ["csv"]);
    // --series csv on a shard of a CSV scenario agrees with a shard given nothing.
    let csv2 = dir.join("csv2");
    sweep(&sc, &csv2, &["--shard", "2/2", "--series", "csv"]);
    let (code, text) = merge(&s1, &csv2, &dir.join("m1"));
    assert_eq!(code, 0, "{text}");
    let s3 = dir.join("s3");
    sweep(&sc, &s3, &["--shard", "2/2", "--series", "parquet"]);
    let (code, text) = merge(&s1, &s3, &dir.join("m2"));
    assert_ne!(code, 0, "{text}");
    assert!(text.contains("--series"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}
