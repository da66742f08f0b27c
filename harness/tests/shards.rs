//! Sharded sweeps (issue 12): shards merged equal the unsharded sweep byte for byte, every run
//! lands in exactly one shard, a killed sweep resumes with only its unfinished runs, and merge
//! refuses what does not fit together.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

use harness::scenario::Scenario;
use harness::sweep::plan::{self as sweep, Filter};
use harness::sweep::shard::{self, Shard};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("harness-shards-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn harness(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_harness")).args(args).output().unwrap();
    (
        out.status.code().unwrap(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

/// The CI's paper scenario, five times faster along the circle: 12 short runs (three methods,
/// two layouts, kinematic and physics).
fn scenario(dir: &Path, speed: &str) -> PathBuf {
    let text = std::fs::read_to_string(root().join("scenarios/ci/paper.toml"))
        .unwrap()
        .replace(
            "urdf = \"../robots/cp7.urdf\"",
            &format!("urdf = {:?}", root().join("scenarios/robots/cp7.urdf")),
        )
        .replace("speed_m_s = 0.01", &format!("speed_m_s = {speed}"))
        .replace("drive = [\"ideal\", \"impedance\"]", "drive = \"impedance\"")
        .replace("end_of_step_corrections = [0, 2]", "end_of_step_corrections = 0")
        .replace(
            "methods = [\"common\", \"cp\", \"cp-opt\", \"diffik\"]",
            "methods = [\"common\", \"cp\", \"cp-opt\"]",
        );
    let path = dir.join("fast.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn sweep(target: &Path, out: &Path, extra: &[&str]) -> String {
    let mut args = vec!["sweep", target.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"];
    args.extend_from_slice(extra);
    let (code, stdout, stderr) = harness(&args);
    assert_eq!(code, 0, "{stdout} {stderr}");
    stdout
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// `summary.json` without its per-shard section (timings and machines).
fn summary_without_shards(dir: &Path) -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_slice(&read(&dir.join("summary.json"))).unwrap();
    v.as_object_mut().unwrap().remove("shards");
    v
}

fn assert_same_outputs(a: &Path, b: &Path) {
    for f in ["runs.csv", "segments.csv", "table5.csv", "table5.md"] {
        assert!(
            read(&a.join(f)) == read(&b.join(f)),
            "{f} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
    assert_eq!(summary_without_shards(a), summary_without_shards(b), "summary.json differs");
    let series = |d: &Path| -> BTreeSet<String> {
        std::fs::read_dir(d.join("series"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect()
    };
    assert_eq!(series(a), series(b));
    for name in series(a) {
        assert!(
            read(&a.join("series").join(&name)) == read(&b.join("series").join(&name)),
            "series {name} differs"
        );
    }
}

#[test]
fn three_shards_merged_equal_the_unsharded_sweep_byte_for_byte() {
    let dir = temp("merge");
    let s = scenario(&dir, "0.05");
    let whole = dir.join("whole");
    sweep(&s, &whole, &["--jobs", "2"]);
    let shards: Vec<PathBuf> = (1..=3).map(|k| dir.join(format!("shard-{k}"))).collect();
    for (k, out) in shards.iter().enumerate() {
        sweep(&s, out, &["--jobs", "1", "--shard", &format!("{}/3", k + 1)]);
    }
    let merged = dir.join("merged");
    let mut args = vec!["merge"];
    args.extend(shards.iter().map(|p| p.to_str().unwrap()));
    args.extend(["--out", merged.to_str().unwrap()]);
    let (code, stdout, stderr) = harness(&args);
    assert_eq!(code, 0, "{stdout} {stderr}");
    assert!(stdout.contains("merged 12 runs from 3 shards"), "{stdout}");
    assert_same_outputs(&whole, &merged);
    // The per-shard section keeps where and how long each shard ran.
    let summary: serde_json::Value = serde_json::from_slice(&read(&merged.join("summary.json"))).unwrap();
    let sections = summary["shards"].as_array().unwrap();
    assert_eq!(sections.len(), 3);
    for (k, section) in sections.iter().enumerate() {
        assert_eq!(section["shard"], format!("{}/3", k + 1));
        assert!(section["wall_time_s"].as_f64().unwrap() > 0.0);
        assert!(section["machine"]["hostname"].is_string() && section["jobs"] == 1);
        assert!(section["command_line"].as_array().unwrap().iter().any(|a| a == "--shard"));
    }
    let timed: usize = sections.iter().map(|s| s["timings"].as_object().unwrap().len()).sum();
    assert_eq!(timed, 12, "every run's timing is kept by the shard that ran it");

    // Merge refuses a missing shard, naming the missing runs.
    let (code, _, stderr) = harness(&[
        "merge",
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
        "--out",
        dir.join("incomplete").to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    let manifest3: serde_json::Value =
        serde_json::from_slice(&read(&shards[2].join("manifest.json"))).unwrap();
    let missing = manifest3["shard_run_ids"][0].as_str().unwrap();
    assert!(stderr.contains("missing") && stderr.contains(missing), "{stderr}");

    // ... and shards of a different scenario file.
    let other = temp("merge-other");
    let s2 = scenario(&other, "0.06");
    sweep(&s2, &other.join("shard-3"), &["--jobs", "1", "--shard", "3/3"]);
    let (code, _, stderr) = harness(&[
        "merge",
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
        other.join("shard-3").to_str().unwrap(),
        "--out",
        dir.join("mixed").to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(stderr.contains("different scenario files"), "{stderr}");

    // ... a shard whose manifest names no shard (issue 53: 5/2 was merged) ...
    let merge3 = |shards: &[PathBuf], out: &str| {
        let mut args = vec!["merge".to_string()];
        args.extend(shards.iter().map(|p| p.to_str().unwrap().to_string()));
        args.extend(["--out".to_string(), dir.join(out).to_str().unwrap().to_string()]);
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        harness(&refs)
    };
    let bad = dir.join("bad-shard");
    copy_dir(&shards[2], &bad);
    let text = std::fs::read_to_string(bad.join("manifest.json")).unwrap().replace("\"3/3\"", "\"5/2\"");
    std::fs::write(bad.join("manifest.json"), text).unwrap();
    let (code, _, stderr) = merge3(&[shards[0].clone(), shards[1].clone(), bad], "bad-shard-out");
    assert_eq!(code, 1);
    assert!(stderr.contains("manifest.json") && stderr.contains("need 1 <= K <= N"), "{stderr}");
    // ... and a run file another harness wrote (its checksum made anew, as that harness would).
    let foreign = dir.join("foreign");
    copy_dir(&shards[2], &foreign);
    let run_file = std::fs::read_dir(foreign.join("runs")).unwrap().next().unwrap().unwrap().path();
    let text = harness::sweep::store::read_run_file(&run_file).unwrap();
    let mut run: harness::sweep::store::StoredRun = serde_json::from_str(&text).unwrap();
    run.harness_version = "0.0.1".into();
    run.checksum = run.content_checksum();
    // Written back as an earlier harness wrote its run files: plain JSON, which is read too.
    std::fs::remove_file(&run_file).unwrap();
    std::fs::write(run_file.with_extension(""), serde_json::to_vec(&run).unwrap()).unwrap();
    let (code, _, stderr) = merge3(&[shards[0].clone(), shards[1].clone(), foreign], "foreign-out");
    assert_eq!(code, 1);
    assert!(stderr.contains("was made by harness 0.0.1"), "{stderr}");
}

/// A copy of the folder `from` (files and subfolders) at `to`.
fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

#[test]
fn every_run_lands_in_exactly_one_shard_for_any_shard_count() {
    let dir = temp("partition");
    let sc = Scenario::load(&scenario(&dir, "0.05")).unwrap();
    let scenarios = vec![sc];
    let plans = sweep::expand(&scenarios, &Filter::default());
    assert_eq!(plans.len(), 12);
    for n in 1..=plans.len() {
        let mut seen = BTreeSet::new();
        let mut loads = Vec::new();
        for k in 1..=n {
            let mine = shard::select(plans.clone(), &scenarios, Shard { index: k, count: n });
            loads.push(mine.iter().map(|p| shard::expected_cost(p, &scenarios)).sum::<f64>());
            for p in mine {
                assert!(seen.insert(p.id.clone()), "run {} in two shards of {n}", p.key);
            }
        }
        assert_eq!(seen.len(), plans.len(), "every run in some shard of {n}");
        // Balanced: no shard carries more than the lightest one plus the largest single run.
        let largest = plans.iter().map(|p| shard::expected_cost(p, &scenarios)).fold(0.0, f64::max);
        let (lo, hi) = loads.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &l| (a.min(l), b.max(l)));
        assert!(hi <= lo + largest + 1e-9, "{n} shards: loads {loads:?}");
    }
    let (code, stdout, _) =
        harness(&["sweep", dir.join("fast.toml").to_str().unwrap(), "--list", "--shard", "2/5"]);
    assert_eq!(code, 0);
    let last = stdout.lines().last().unwrap();
    assert!(last.ends_with("in shard 2/5 of 12 runs"), "{last}");
}

#[test]
fn a_killed_sweep_resumes_with_only_its_unfinished_runs() {
    let dir = temp("resume");
    let s = scenario(&dir, "0.05");
    let clean = dir.join("clean");
    sweep(&s, &clean, &["--jobs", "2"]);
    let out = dir.join("killed");
    let mut child = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["sweep", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--jobs", "1", "--quiet"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let finished = |d: &Path| {
        std::fs::read_dir(d.join("runs")).map_or(0, |r| {
            r.filter(|e| e.as_ref().is_ok_and(|e| !e.file_name().to_string_lossy().starts_with('.'))).count()
        })
    };
    let started = std::time::Instant::now();
    while finished(&out) < 3 && started.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap(); // SIGKILL: no handler runs, nothing is tidied up.
    child.wait().unwrap();
    let kept = finished(&out);
    assert!((3..12).contains(&kept), "{kept} runs finished before the kill");
    assert!(!out.join("runs.csv").exists(), "the killed sweep wrote no tables");
    let stdout = sweep(&s, &out, &["--jobs", "2", "--resume"]);
    assert!(stdout.contains(&format!("12 runs ({kept} resumed)")), "{stdout}");
    let summary: serde_json::Value = serde_json::from_slice(&read(&out.join("summary.json"))).unwrap();
    assert_eq!(summary["shards"][0]["resumed"], kept);
    assert_same_outputs(&clean, &out);
    // Resuming a complete folder runs nothing.
    let stdout = sweep(&s, &out, &["--jobs", "2", "--resume"]);
    assert!(stdout.contains("12 runs (12 resumed)"), "{stdout}");
    // Issue 53: a truncated series and one with a flipped byte are not trusted: their runs
    // run again, and the outputs are the clean sweep's.
    let mut series: Vec<_> =
        std::fs::read_dir(out.join("series")).unwrap().flatten().map(|e| e.path()).collect();
    series.sort();
    let bytes = read(&series[0]);
    std::fs::write(&series[0], &bytes[..bytes.len() / 2]).unwrap();
    let mut flipped = read(&series[1]);
    let mid = flipped.len() / 2;
    flipped[mid] ^= 0x01;
    std::fs::write(&series[1], &flipped).unwrap();
    let stdout = sweep(&s, &out, &["--jobs", "2", "--resume"]);
    assert!(stdout.contains("12 runs (10 resumed)"), "{stdout}");
    assert_same_outputs(&clean, &out);
    // Issue 54: run files are gzipped; a truncated one and one with a flipped byte (its CRC)
    // run again, and a plain run file (an earlier harness's) is read as it is.
    let mut runs: Vec<_> = std::fs::read_dir(out.join("runs")).unwrap().flatten().map(|e| e.path()).collect();
    runs.sort();
    assert!(runs.iter().all(|p| p.to_string_lossy().ends_with(".json.gz")), "{runs:?}");
    let bytes = read(&runs[0]);
    std::fs::write(&runs[0], &bytes[..bytes.len() / 2]).unwrap();
    let mut flipped = read(&runs[1]);
    let mid = flipped.len() / 2;
    flipped[mid] ^= 0x01;
    std::fs::write(&runs[1], &flipped).unwrap();
    let plain = harness::sweep::store::read_run_file(&runs[2]).unwrap();
    std::fs::remove_file(&runs[2]).unwrap();
    std::fs::write(runs[2].with_extension(""), plain).unwrap();
    let stdout = sweep(&s, &out, &["--jobs", "2", "--resume"]);
    assert!(stdout.contains("12 runs (10 resumed)"), "{stdout}");
    assert_same_outputs(&clean, &out);
    // The plain one was resumed as it is (not written again).
    assert!(runs[2].with_extension("").exists() && !runs[2].exists());
}
