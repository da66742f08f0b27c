//! The sweep: determinism, broken scenarios, and the regression check.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("harness-sweep-{}-{name}", std::process::id()));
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

fn sweep(target: &Path, out: &Path, jobs: &str, extra: &[&str]) -> (i32, String, String) {
    let mut args =
        vec!["sweep", target.to_str().unwrap(), "--out", out.to_str().unwrap(), "--jobs", jobs, "--quiet"];
    args.extend_from_slice(extra);
    harness(&args)
}

fn read(p: PathBuf) -> Vec<u8> {
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn same_sweep_same_bytes_on_one_and_two_threads() {
    let scenario = root().join("scenarios/ci/paper.toml");
    let filter = ["--filter", "layout=frame,method=cp*,plant=physics*"];
    let (a, b, c) = (temp("det-a"), temp("det-b"), temp("det-c"));
    for (out, jobs) in [(&a, "2"), (&b, "2"), (&c, "1")] {
        let (code, _, stderr) = sweep(&scenario, out, jobs, &filter);
        assert_eq!(code, 0, "{stderr}");
    }
    for f in ["runs.csv", "segments.csv", "table5.csv", "table5.md"] {
        assert!(read(a.join(f)) == read(b.join(f)), "{f} differs between two runs");
        assert!(read(a.join(f)) == read(c.join(f)), "{f} differs between --jobs 2 and --jobs 1");
    }
    let runs = String::from_utf8(read(a.join("runs.csv"))).unwrap();
    assert_eq!(runs.lines().count(), 1 + 6, "cp and cp-opt (the paper's and with our landing) on two drives");
    let segments = String::from_utf8(read(a.join("segments.csv"))).unwrap();
    assert_eq!(segments.lines().count(), 1 + 6 * 8, "eight segments a run");
}

const GOOD: &str = r#"
[robot]
urdf = "ROOT/scenarios/robots/cp7.urdf"
[task]
p1_m = [0.6470142500145333, 0.0, 0.32574643749636667]
p2_m = [0.4994646902069464, 0.08619785339595142, 0.35401404210866827]
p3_m = [0.5035210597785205, -0.08619785339595137, 0.370239520394965]
speed_m_s = 0.05
tool_axis = "normal"
[layouts.none]
[sweep]
methods = ["cp"]
modes = ["kinematic"]
"#;

fn write_scenario(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text.replace("ROOT", root().to_str().unwrap())).unwrap();
}

#[test]
fn broken_scenarios_are_reported_and_the_rest_still_runs() {
    let dir = temp("broken");
    write_scenario(&dir, "a_good.toml", GOOD);
    write_scenario(
        &dir,
        "b_unknown_key.toml",
        &GOOD.replace("speed_m_s = 0.05", "speed_m_s = 0.05\ncolour = \"red\""),
    );
    write_scenario(&dir, "c_wrong_type.toml", &GOOD.replace("speed_m_s = 0.05", "speed_m_s = \"fast\""));
    write_scenario(
        &dir,
        "d_collinear.toml",
        &GOOD.replace(
            "p3_m = [0.5035210597785205, -0.08619785339595137, 0.370239520394965]",
            "p3_m = [0.3519151304, 0.17239570679, 0.3822816467]",
        ),
    );
    write_scenario(&dir, "e_missing_urdf.toml", &GOOD.replace("cp7.urdf", "no_such_robot.urdf"));
    // Runs that fail: a circle out of reach, and a box that swallows the arm's workspace.
    write_scenario(
        &dir,
        "f_unreachable.toml",
        &GOOD
            .replace("p1_m = [0.6470142500145333", "p1_m = [2.6470142500145333")
            .replace("p2_m = [0.4994646902069464", "p2_m = [2.4994646902069464")
            .replace("p3_m = [0.5035210597785205", "p3_m = [2.5035210597785205"),
    );
    write_scenario(
        &dir,
        "g_blocked.toml",
        &GOOD.replace(
            "[layouts.none]",
            "[[layouts.wall.boxes]]\nname = \"wall\"\ncentre_m = [0.3, 0.0, 0.5]\nsize_m = [0.4, 1.0, 0.8]",
        ),
    );
    let out = temp("broken-out");
    let (code, _, stderr) = sweep(&dir, &out, "2", &[]);
    // Refused scenario files make the exit status 2 (issue 19; it was 0), after the others ran.
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("6 scenario files skipped"), "{stderr}");
    for (file, what) in [
        ("b_unknown_key.toml", "colour"),
        ("c_wrong_type.toml", "speed_m_s"),
        ("d_collinear.toml", "collinear"),
        ("e_missing_urdf.toml", "no_such_robot.urdf"),
        // Issue 19: a box across the tool's path is refused at load with its name (it was
        // loaded, and every run failed with a plane message).
        ("g_blocked.toml", "obstacle \"wall\""),
        // Issue 19: a circle out of reach too, with the place (it was loaded, and its runs
        // failed or reported how far they got).
        ("f_unreachable.toml", "the circle leaves the arm's reach at t = 0.000 s, segment 1"),
    ] {
        let line = stderr
            .lines()
            .find(|l| l.contains(file))
            .unwrap_or_else(|| panic!("no message for {file}: {stderr}"));
        assert!(line.contains(what), "{file}: {line}");
    }
    assert!(
        stderr.contains("b_unknown_key.toml:") && stderr.contains("line "),
        "messages name the line: {stderr}"
    );
    let runs = String::from_utf8(read(out.join("runs.csv"))).unwrap();
    let good: Vec<&str> = runs.lines().filter(|l| l.contains(",a_good,")).collect();
    assert_eq!(good.len(), 1, "the good scenario's run is there");
    assert!(good.iter().all(|l| l.contains(",true,true,true,")), "{good:?}");
    assert!(stderr.contains("where the tool must pass"), "{stderr}");
    // The exit status of failed runs (1, or 0 with --allow-failures) is in tests/trust.rs.
}

#[test]
fn check_fails_on_lowered_golden_errors_and_new_contacts() {
    let dir = temp("check");
    write_scenario(
        &dir,
        "s.toml",
        &GOOD.replace("methods = [\"cp\"]", "methods = [\"common\", \"cp\", \"cp-opt\"]"),
    );
    let out = temp("check-out");
    let (code, _, stderr) = sweep(&dir, &out, "2", &[]);
    assert_eq!(code, 0, "{stderr}");
    let golden = temp("check-golden");
    let (code, _, stderr) = harness(&["bless", out.to_str().unwrap(), "--golden", golden.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    let (code, stdout, stderr) =
        harness(&["check", out.to_str().unwrap(), "--golden", golden.to_str().unwrap()]);
    assert_eq!(code, 0, "unchanged tables pass: {stderr}");
    assert!(stdout.contains("check passed"));

    // Golden errors lowered by 10%: the current errors look 11% worse.
    let runs = String::from_utf8(read(golden.join("runs.csv"))).unwrap();
    let mut lines = runs.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let scale = [col("err_max_mm"), col("err_rms_mm"), col("path_err_max_mm")];
    let lowered: Vec<String> = std::iter::once(header.join(","))
        .chain(lines.map(|l| {
            l.split(',')
                .enumerate()
                .map(|(i, v)| {
                    if scale.contains(&i) {
                        format!("{:.6}", v.parse::<f64>().unwrap() * 0.9)
                    } else {
                        v.to_string()
                    }
                })
                .collect::<Vec<_>>()
                .join(",")
        }))
        .collect();
    let lowered_dir = temp("check-lowered");
    std::fs::write(lowered_dir.join("runs.csv"), lowered.join("\n") + "\n").unwrap();
    let (code, _, stderr) =
        harness(&["check", out.to_str().unwrap(), "--golden", lowered_dir.to_str().unwrap()]);
    assert_eq!(code, 1, "lowered golden errors must fail");
    assert!(
        stderr.contains("check FAILED") && stderr.contains("err_max_mm") && stderr.contains("golden"),
        "{stderr}"
    );

    // A contact appears in the new tables.
    let contact_col = col("contacts");
    let touched: Vec<String> = runs
        .lines()
        .enumerate()
        .map(|(k, l)| {
            if k == 1 {
                l.split(',')
                    .enumerate()
                    .map(|(i, v)| if i == contact_col { "3".to_string() } else { v.to_string() })
                    .collect::<Vec<_>>()
                    .join(",")
            } else {
                l.to_string()
            }
        })
        .collect();
    let touched_out = temp("check-touched");
    std::fs::write(touched_out.join("runs.csv"), touched.join("\n") + "\n").unwrap();
    let (code, _, stderr) =
        harness(&["check", touched_out.to_str().unwrap(), "--golden", golden.to_str().unwrap()]);
    assert_eq!(code, 1, "a new contact must fail");
    assert!(stderr.contains("contacts"), "{stderr}");
}

/// Ctrl-C (SIGINT), and SIGTERM as Slurm's scancel or a shutdown sends it (issue 53), stop the
/// sweep after the runs in progress, with every run's row.
#[test]
fn ctrl_c_and_sigterm_keep_what_finished() {
    for signal in ["-INT", "-TERM"] {
        interrupted_keeps_what_finished(signal);
    }
}

fn interrupted_keeps_what_finished(signal: &str) {
    let scenario = root().join("scenarios/ci/paper.toml");
    let out = temp(&format!("interrupt{signal}"));
    let child = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["sweep", scenario.to_str().unwrap(), "--out", out.to_str().unwrap(), "--jobs", "1", "--quiet"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Interrupt once the first run has finished: its run file is written (the store writes
    // each finished run to runs/<id>.json.gz, renamed into place whole).
    let started = std::time::Instant::now();
    let first_run = || {
        std::fs::read_dir(out.join("runs")).is_ok_and(|d| {
            d.filter_map(Result::ok).any(|e| e.file_name().to_string_lossy().ends_with(".json.gz"))
        })
    };
    while !first_run() {
        assert!(started.elapsed() < std::time::Duration::from_secs(120), "no run finished in 120 s");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let status = Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    // An interrupted sweep is not a success (issue 19): exit 1, what finished written.
    assert_eq!(output.status.code(), Some(1), "{signal}: {stderr}");
    assert!(stderr.contains("(interrupted)") && stderr.contains("--resume"), "{signal}: {stderr}");
    let runs = String::from_utf8(read(out.join("runs.csv"))).unwrap();
    let all_rows: Vec<&str> = runs.lines().skip(1).collect();
    let (_, list, _) = harness(&["sweep", scenario.to_str().unwrap(), "--list"]);
    let expected: usize = list.lines().last().unwrap().split(' ').next().unwrap().parse().unwrap();
    assert_eq!(all_rows.len(), expected, "every run has a row");
    let done = all_rows.iter().filter(|l| l.contains(",true,true,true,")).count();
    let skipped = all_rows.iter().filter(|l| l.contains("interrupted")).count();
    assert!(done >= 1 && skipped >= 1, "finished {done}, skipped {skipped}: {all_rows:?}");
}
