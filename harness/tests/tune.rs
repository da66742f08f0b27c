//! Issue 23: `harness tune`. Same seed and batch size give the same trials on 1 and 2 threads
//! and with two workers on one journal; a tune killed with SIGKILL resumes to the same bytes;
//! every bad input is one named line; a constraint no trial meets is said, not turned into a
//! best setting.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{cp7, harness, scratch};

const LAYOUTS: &str = r#"
[layouts.rand.random]
count = 6
seed = 7
[[layouts.rand.random.frames]]
count = 1
relative_to = "circle"
centre_min_m = [-0.096, -0.081, 0.052]
centre_max_m = [0.024, 0.039, 0.172]
normal = [-0.841, -0.475, 0.258]
normal_cone_deg = 25.0
outer_width_min_m = 0.5
outer_width_max_m = 0.7
outer_height_min_m = 0.45
outer_height_max_m = 0.6
bar_thickness_min_m = 0.04
bar_thickness_max_m = 0.07
depth_min_m = 0.05
depth_max_m = 0.1
"#;

fn tune_table(sampler: &str, trials: usize, constraints: &str) -> String {
    format!(
        r#"step_periods_s = [0.75, 0.25]
[tune]
method = "cp-opt"
train_layouts = ["rand#1..2"]
test_layouts = ["rand#3"]
sampler = "{sampler}"
trials = {trials}
batch_size = 3
startup_trials = 3
seed = 5
constraints = [{constraints}]

[tune.space]
compensation_gain = {{ min = 0.2, max = 2.0 }}
psi_rate_max_rad_s = {{ min = 0.05, max = 0.8, log = true }}
end_of_step_corrections = {{ min = 0, max = 3 }}
acceleration_adjustment = {{ choices = [true, false] }}

[[tune.objectives]]
metric = "err_max_after_start_mm"
aggregate = "p90"
direction = "minimize"

[[tune.objectives]]
metric = "max_joint_accel_rad_s2"
aggregate = "max"
"#
    )
}

fn tune_file(dir: &Path, sampler: &str, trials: usize, constraints: &str) -> PathBuf {
    cp7(dir, "tune", r#""cp-opt""#, LAYOUTS, &tune_table(sampler, trials, constraints))
}

const OUTPUTS: [&str; 5] = ["trials.csv", "pareto.csv", "best.toml", "validation.md", "validation.csv"];

fn read(dir: &Path, f: &str) -> String {
    std::fs::read_to_string(dir.join(f)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(f).display()))
}

fn tune(file: &Path, out: &Path, extra: &[&str]) -> (i32, String, String) {
    let mut args = vec!["tune", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"];
    args.extend(extra);
    harness(&args)
}

#[test]
fn same_seed_and_batch_give_the_same_trials_on_one_and_two_threads() {
    let dir = scratch("tune", "threads");
    let file = tune_file(&dir, "tpe", 7, r#""contacts == 0""#);
    let (a, b) = (dir.join("one"), dir.join("two"));
    let (code, stdout, stderr) = tune(&file, &a, &["--jobs", "1"]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let (code, _, stderr) = tune(&file, &b, &["--jobs", "2"]);
    assert_eq!(code, 0, "{stderr}");
    for f in OUTPUTS {
        assert_eq!(read(&a, f), read(&b, f), "{f} differs between --jobs 1 and --jobs 2");
    }
    let trials = read(&a, "trials.csv");
    assert_eq!(trials.lines().count(), 8, "a header and seven trials:\n{trials}");
    // The start-up trials are the random sampler's; the model proposes the rest.
    let random = dir.join("random");
    let file_r =
        cp7(&dir, "tune_random", r#""cp-opt""#, LAYOUTS, &tune_table("random", 7, r#""contacts == 0""#));
    assert_eq!(tune(&file_r, &random, &[]).0, 0);
    let first = |t: &str| t.lines().take(4).map(String::from).collect::<Vec<_>>();
    assert_eq!(first(&trials), first(&read(&random, "trials.csv")));
    assert_ne!(
        trials,
        read(&random, "trials.csv"),
        "TPE proposed the random sampler's trials after the start-up"
    );
    let md = read(&a, "validation.md");
    assert!(md.contains("paired ratio") && md.contains("| defaults | test |"), "{md}");
    for f in [
        "index.html",
        "figures/history.svg",
        "figures/front.svg",
        "figures/slice_compensation_gain.svg",
        "timing.csv",
    ] {
        assert!(a.join(f).is_file(), "{f} missing");
    }
}

#[test]
fn a_killed_tune_resumes_to_the_same_bytes() {
    let dir = scratch("tune", "resume");
    let file = tune_file(&dir, "tpe", 9, r#""contacts == 0""#);
    let whole = dir.join("whole");
    assert_eq!(tune(&file, &whole, &["--jobs", "1"]).0, 0);

    let killed = dir.join("killed");
    let mut child = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["tune", file.to_str().unwrap(), "--out", killed.to_str().unwrap(), "--quiet", "--jobs", "1"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // SIGKILL once the first batch is in the journal and before the last.
    let started = Instant::now();
    loop {
        let journal = std::fs::read_to_string(killed.join("journal.jsonl")).unwrap_or_default();
        let results = journal.matches("\"kind\":\"result\"").count();
        if results >= 3 {
            assert!(results < 9, "the tune finished before it could be killed; make it longer");
            break;
        }
        assert!(started.elapsed() < Duration::from_secs(120), "no trial finished in 2 minutes");
        std::thread::sleep(Duration::from_millis(10));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!killed.join("trials.csv").exists(), "a killed tune wrote its outputs");
    let (code, _, stderr) = tune(&file, &killed, &["--jobs", "2", "--resume"]);
    assert_eq!(code, 0, "{stderr}");
    for f in OUTPUTS {
        assert_eq!(read(&whole, f), read(&killed, f), "{f}: killed and resumed differs from uninterrupted");
    }
    // A journal belongs to its tune: another file is refused, not mixed in.
    let other = cp7(&dir, "other", r#""cp-opt""#, LAYOUTS, &tune_table("tpe", 4, r#""contacts == 0""#));
    let (code, _, stderr) = tune(&other, &killed, &["--resume"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("belongs to another tune"), "{stderr}");
}

#[test]
fn two_workers_on_one_journal_run_the_trials_one_worker_runs() {
    let dir = scratch("tune", "workers");
    let file = tune_file(&dir, "random", 9, r#""contacts == 0""#);
    let single = dir.join("single");
    assert_eq!(tune(&file, &single, &["--jobs", "1"]).0, 0);
    let shared = dir.join("shared");
    let spawn = |worker: &str| {
        Command::new(env!("CARGO_BIN_EXE_harness"))
            .args([
                "tune",
                file.to_str().unwrap(),
                "--out",
                shared.to_str().unwrap(),
                "--quiet",
                "--jobs",
                "1",
            ])
            .args(["--resume", "--worker", worker])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn("a"), spawn("b"));
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    assert!(a.status.success() && b.status.success(), "{a:?} {b:?}");
    let journal = read(&shared, "journal.jsonl");
    let by = |w: &str| journal.matches(&format!("\"worker\":\"{w}\"")).count();
    assert!(by("a") > 0 && by("b") > 0, "both workers claimed trials:\n{journal}");
    for f in OUTPUTS {
        assert_eq!(read(&single, f), read(&shared, f), "{f}: two workers differ from one");
    }
}

#[test]
fn a_constraint_no_trial_meets_is_reported_not_a_best_setting() {
    let dir = scratch("tune", "infeasible");
    let file = tune_file(&dir, "random", 3, r#""contacts == 0", "err_max_mm <= 0""#);
    let out = dir.join("out");
    let (code, stdout, stderr) = tune(&file, &out, &[]);
    assert_eq!(code, 1, "{stdout}{stderr}");
    assert!(
        stderr.contains("no trial met the constraints")
            && stderr.contains("\"err_max_mm <= 0\" broken in 3 of 3 trials"),
        "{stderr}"
    );
    // Issue 33: which runs break it and by how much, in the message and in trials.csv.
    let named = stderr.split("\"err_max_mm <= 0\" broken in 3 of 3 trials").nth(1).unwrap_or_default();
    assert!(named.contains("err_max_mm = ") && named.contains("(in 3 trials)"), "{stderr}");
    let trials = read(&out, "trials.csv");
    assert!(trials.lines().next().unwrap().contains("broken_by[err_max_mm <= 0]"), "{trials}");
    assert!(trials.lines().nth(1).unwrap().contains(": err_max_mm = "), "{trials}");
    assert!(!out.join("best.toml").exists(), "best.toml written for an infeasible tune");
    let md = read(&out, "validation.md");
    assert!(md.contains("No setting to recommend"), "{md}");
    assert!(
        read(&out, "trials.csv").lines().skip(1).all(|l| l.contains(",false,")),
        "a trial marked feasible"
    );
}

#[test]
fn every_bad_input_is_one_line_naming_file_line_and_key() {
    let dir = scratch("tune", "bad");
    let good = tune_table("random", 3, r#""contacts == 0""#);
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "unknown parameter",
            good.replace("compensation_gain = {", "gain = {"),
            "[tune.space] gain: unknown parameter",
        ),
        (
            "not read by the method",
            good.replace("compensation_gain = {", "kp_per_s = {"),
            "[tune.space] kp_per_s: cp-opt does not read it",
        ),
        (
            "min above max",
            good.replace("min = 0.2, max = 2.0", "min = 2.0, max = 0.2"),
            "min 2 is not below max 0.2",
        ),
        (
            "log with min <= 0",
            good.replace("min = 0.05, max = 0.8", "min = 0.0, max = 0.8"),
            "log = true needs min > 0",
        ),
        (
            "out of the method's range",
            good.replace("min = 0.2, max = 2.0", "min = 0.2, max = 3.0"),
            "outside what cp-opt accepts",
        ),
        (
            "unknown metric",
            good.replace("\"err_max_after_start_mm\"", "\"err_worst\""),
            "[[tune.objectives]] #1 metric: unknown metric",
        ),
        (
            "unknown aggregate",
            good.replace("aggregate = \"p90\"", "aggregate = \"p95\""),
            "#1 aggregate: unknown aggregate \"p95\"",
        ),
        (
            "bad constraint",
            good.replace("\"contacts == 0\"", "\"contacts about 0\""),
            "[tune] constraints: constraint \"contacts about 0\" does not parse",
        ),
        (
            "unknown constraint metric",
            good.replace("\"contacts == 0\"", "\"crashes == 0\""),
            "unknown metric \"crashes\"",
        ),
        (
            "empty training set",
            good.replace("train_layouts = [\"rand#1..2\"]", "train_layouts = []"),
            "[tune] train_layouts: no layout to run",
        ),
        (
            "overlap",
            good.replace("test_layouts = [\"rand#3\"]", "test_layouts = [\"rand#2..3\"]"),
            "[tune] test_layouts: layout rand#2",
        ),
        ("member out of the family", good.replace("rand#1..2", "rand#1..9"), "has 6 members"),
        (
            "unknown sampler",
            good.replace("sampler = \"random\"", "sampler = \"bayes\""),
            "[tune] sampler: unknown sampler",
        ),
        ("unknown key", good.replace("seed = 5", "seed = 5\nseeds = 3"), "unknown field `seeds`"),
        (
            "a bound of a whole-number key that is not whole",
            good.replace("end_of_step_corrections = { min = 0,", "end_of_step_corrections = { min = 0.5,"),
            "[tune.space] end_of_step_corrections: min 0.5 is not a whole number",
        ),
        (
            "a choice of the wrong kind",
            good.replace("choices = [true, false]", "choices = [true, 2]"),
            "[tune.space] acceleration_adjustment: choice 2 is not true or false",
        ),
    ];
    for (what, table, expected) in cases {
        let file = cp7(&dir, "bad", r#""cp-opt""#, LAYOUTS, &table);
        let (code, _, stderr) = tune(&file, &dir.join("out"), &[]);
        assert_eq!(code, 2, "{what}: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{what}: one line, got {stderr}");
        assert!(stderr.contains(expected), "{what}: expected {expected:?} in {stderr}");
        let text = std::fs::read_to_string(&file).unwrap();
        let named = stderr.contains(&format!("{}:", file.display()));
        assert!(named, "{what}: the file is named in {stderr}");
        // The line named holds the key (or is its table's header).
        // `FILE:LINE: [section] key: ...`, or the TOML parser's `FILE: line LINE, column C: ...`.
        let rest = stderr.split(&format!("{}:", file.display())).nth(1).unwrap_or_default();
        let rest = rest.trim_start().strip_prefix("line ").unwrap_or(rest);
        let line: usize = rest
            .split([':', ','])
            .next()
            .and_then(|n| n.trim().parse().ok())
            .unwrap_or_else(|| panic!("{what}: no line number in {stderr}"));
        assert!(line > 0 && line <= text.lines().count(), "{what}: line {line} in {stderr}");
    }
}
