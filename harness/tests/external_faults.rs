//! Issue 24: every way an external planner can misbehave is a failed run whose error names
//! the planner, what it was asked, the time and the segment, and ends with the last lines of
//! its stderr; the process is killed and reaped (no child of this test process is left, not
//! even a zombie). A tiny misbehaving planner per fault: `tests/planners/faulty.py`.
//!
//! This file holds the tests that start planners from the test process itself, one at a time,
//! so that the zombie check sees only their children.

mod common;

use std::path::Path;

use harness::scenario::Scenario;

/// Children of this process (pid, state), from /proc.
fn children() -> Vec<(u32, String)> {
    let me = std::process::id().to_string();
    let mut out = Vec::new();
    for entry in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(stat) = std::fs::read_to_string(entry.path().join("stat")) else { continue };
        // pid (comm) state ppid ...: comm may hold spaces, so split after the last ')'.
        let Some(rest) = stat.rsplit_once(')').map(|(_, r)| r.trim().to_string()) else { continue };
        let fields: Vec<&str> = rest.split_whitespace().collect();
        if fields.get(1) == Some(&me.as_str()) {
            out.push((entry.file_name().to_string_lossy().parse().unwrap_or(0), fields[0].to_string()));
        }
    }
    out
}

fn planner_table(name: &str, args: &str, extra: &str) -> String {
    let faulty = common::repo().join("harness/tests/planners/faulty.py");
    format!(
        "[external.{name}]\ncommand = [\"python3\", \"{}\"{args}]\ntimeout_s = 1.0\n{extra}\n",
        faulty.display()
    )
}

fn run_one(scenario: &Path, method: &str) -> harness::run::closed_loop::RunRecord {
    common::run_kinematic(scenario, method, "none")
}

/// The tests of this file one at a time, so that each sees only its own children.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn every_fault_is_a_failed_run_that_names_it_and_leaves_no_process() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = common::scratch("external-faults", "each");
    let faults = [
        (
            "crash",
            vec![
                "exited with status 1 before answering `state`",
                "ZeroDivisionError: division by zero, on purpose",
            ],
        ),
        ("hang", vec!["no answer to `state` within 1 s (timeout_s); killed", "about to hang"]),
        ("garbage", vec!["answered `state` with a line that is not JSON", "`this is not json`"]),
        ("wrong_joints", vec!["answered `state` (tick 3) with 6 joint velocities in qdot_rad_s, expected 7"]),
        ("nan", vec!["answered `state` with NaN or Infinity, which JSON cannot carry", "NaN"]),
        ("early_exit", vec!["exited with status 0 before answering `state`", "about to early_exit"]),
        (
            "keep_stdout",
            vec![
                "exited with status 0 without answering `state`, and a process it started kept its stdout open for 1 s",
            ],
        ),
        ("error", vec!["reported an error instead of answering `state`: no solution for this pose"]),
    ];
    let mut tables = String::new();
    for (fault, _) in &faults {
        tables.push_str(&planner_table(fault, &format!(", \"{fault}\""), ""));
    }
    tables.push_str(&planner_table("hang_hello", ", \"hang_hello\"", ""));
    let methods: Vec<String> = faults.iter().map(|(f, _)| format!("\"ext:{f}\"")).collect();
    let scenario = common::cp7(&dir, "faults", &methods.join(", "), "[layouts.none]", &tables);
    for (fault, expected) in &faults {
        let record = run_one(&scenario, &format!("ext:{fault}"));
        let error = record.error.clone().unwrap_or_else(|| panic!("{fault}: the run did not fail"));
        assert!(!record.completed, "{fault}");
        assert!(error.starts_with("t = 0.030 s, segment 1 (0% of the circle): "), "{fault}: {error}");
        assert!(error.contains(&format!("external planner ext:{fault} (`python3 ")), "{fault}: {error}");
        assert!(error.contains("; its stderr ended: ") && error.contains("faulty.py: "), "{fault}: {error}");
        for e in expected {
            assert!(error.contains(e), "{fault}: {error}\nshould contain {e}");
        }
        assert!(!error.contains('\n'), "{fault}: one line: {error}");
        // Three commands were taken before the fault: the run is kept up to it.
        assert!(record.samples.len() >= 3, "{fault}: {} samples", record.samples.len());
        assert!(children().is_empty(), "{fault}: children left: {:?}", children());
    }
    let record = run_one(&scenario, "ext:hang_hello");
    let error = record.error.unwrap();
    assert!(
        error.contains("external planner ext:hang_hello")
            && error.contains("no answer to `hello` within 1 s"),
        "{error}"
    );
    assert!(children().is_empty(), "hang_hello: children left: {:?}", children());
}

/// Issue 40: without a cgroup (where the kernel offers none), a daemon that left the session
/// and scrubbed its environment is still found: reparented to the harness, its subreaper.
#[test]
fn without_a_cgroup_the_subreaper_finds_a_scrubbed_daemon() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = common::scratch("external-faults", "nocgroup");
    let table = planner_table("scrub", ", \"scrub\"", "");
    let scenario = common::cp7(&dir, "scrub", "\"ext:scrub\"", "[layouts.none]", &table);
    let out = dir.join("out");
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["run", scenario.to_str().unwrap(), "--method", "ext:scrub", "--layout", "none", "--out"])
        .arg(&out)
        .env("CP_HARNESS_NO_CGROUP", "1")
        .output()
        .unwrap();
    let summary: serde_json::Value = serde_json::from_slice(&output.stdout)
        .unwrap_or_else(|_| panic!("{}", String::from_utf8_lossy(&output.stderr)));
    let marks = summary["marks"].to_string();
    assert!(marks.contains("left `sleep 1001`"), "{marks}");
    assert!(!sleeping("1001"), "the daemon outlived its run");
}

/// Issue 53: the same fallback with two planners at once (`--jobs 2`): every daemon ends with
/// the sweep, and one that started while both ran is named with both (never as the other's
/// alone).
#[test]
fn without_a_cgroup_two_planners_at_once_leave_no_daemon_and_share_the_blame() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = common::scratch("external-faults", "nocgroup2");
    let tables = planner_table("one", ", \"scrub\"", "") + &planner_table("two", ", \"scrub\"", "");
    let scenario = common::cp7(&dir, "scrub2", "\"ext:one\", \"ext:two\"", "[layouts.none]", &tables);
    let out = dir.join("out");
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["sweep", scenario.to_str().unwrap(), "--quiet", "--jobs", "2", "--allow-failures", "--out"])
        .arg(&out)
        .env("CP_HARNESS_NO_CGROUP", "1")
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    assert!(!sleeping("1001"), "a daemon outlived the sweep");
    let table = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let named = table.matches("left `sleep 1001`").count();
    assert_eq!(named, 2, "each daemon named once: {table}");
    for line in table.lines().filter(|l| l.contains("left `sleep 1001`")) {
        let own = if line.contains(",ext:one,") { "ext:one" } else { "ext:two" };
        let other = if own == "ext:one" { "ext:two" } else { "ext:one" };
        // Named as this row's planner's, or as either's when both ran.
        for mark in line.split("; ").filter(|m| m.contains("left `sleep 1001`")) {
            assert!(
                mark.contains(&format!("external planner {own} left"))
                    || mark.contains(&format!(
                        "external planner {own} (or {other}, which also ran when it started) left"
                    )),
                "{mark}"
            );
        }
    }
}

/// Issue 40: reading a planner is bounded. A line past 16 MB fails the run at once (50 MB
/// without a newline took minutes before), a second answer to one message is a protocol
/// fault, bytes that are not text never reach a message as they are, a closed stdout says so.
#[test]
fn a_planner_that_floods_answers_twice_or_writes_bytes_fails_at_once_naming_it() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = common::scratch("external-faults", "bounded");
    let faults = [
        ("flood", "wrote more than 16 MB without a newline answering `state`"),
        ("twice", "wrote a second line after answering `state`"),
        ("binary", "answered `state` with a line that is not JSON"),
        ("close_stdout", "closed its stdout before answering `state`"),
        (
            "close_stdin",
            "could not be sent `state` (Broken pipe (os error 32)); it closed its stdin but kept running: killed",
        ),
    ];
    let mut tables = String::new();
    for (fault, _) in &faults {
        tables.push_str(&planner_table(fault, &format!(", \"{fault}\""), ""));
    }
    let methods: Vec<String> = faults.iter().map(|(f, _)| format!("\"ext:{f}\"")).collect();
    let scenario = common::cp7(&dir, "bounded", &methods.join(", "), "[layouts.none]", &tables);
    for (fault, expected) in &faults {
        let started = std::time::Instant::now();
        let record = run_one(&scenario, &format!("ext:{fault}"));
        let error = record.error.clone().unwrap_or_else(|| panic!("{fault}: the run did not fail"));
        assert!(error.contains(expected), "{fault}: {error}\nshould contain {expected}");
        assert!(!error.chars().any(char::is_control), "{fault}: a control character in {error:?}");
        // timeout_s is 1 s in these tables: well within three of it.
        assert!(started.elapsed().as_secs_f64() < 3.0, "{fault}: took {:?}", started.elapsed());
        assert!(children().is_empty(), "{fault}: children left: {:?}", children());
    }
    let error = run_one(&scenario, "ext:binary").error.unwrap();
    assert!(error.contains("\\u{0}") && error.contains("\\u{1b}"), "{error}");
}

/// Issue 53: a planner that never reads its stdin, sent a hello larger than a pipe holds
/// (200 kB of params), held the harness in `write_all` forever; the write is bounded by the
/// same `timeout_s` as an answer, and the run fails naming it.
#[test]
fn a_planner_that_does_not_read_fails_its_run_within_its_timeout() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = common::scratch("external-faults", "deaf");
    let blob = "x".repeat(200_000);
    let table = planner_table("deaf", ", \"deaf\"", &format!("params = {{ blob = \"{blob}\" }}"));
    let scenario = common::cp7(&dir, "deaf", "\"ext:deaf\"", "[layouts.none]", &table);
    let started = std::time::Instant::now();
    let record = run_one(&scenario, "ext:deaf");
    let error = record.error.unwrap_or_else(|| panic!("the run did not fail"));
    assert!(
        error.contains("could not be sent `hello`") && error.contains("within 1 s (timeout_s)"),
        "{error}"
    );
    assert!(started.elapsed().as_secs_f64() < 4.0, "took {:?}", started.elapsed());
    assert!(children().is_empty(), "children left: {:?}", children());
}

/// Issue 53: a planner answering every tick within its `timeout_s` (0.3 s of 1 s) made a run of
/// thousands of ticks take as many times 0.3 s; `run_timeout_s` bounds the whole run's wall
/// clock, and the run fails naming it, the tick and the time it took.
#[test]
fn a_planner_slower_than_its_run_budget_fails_its_run_naming_run_timeout_s() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = common::scratch("external-faults", "slow");
    let table = planner_table("slow", ", \"slow\"", "run_timeout_s = 1.0");
    let scenario = common::cp7(&dir, "slow", "\"ext:slow\"", "[layouts.none]", &table);
    let started = std::time::Instant::now();
    let record = run_one(&scenario, "ext:slow");
    let error = record.error.unwrap_or_else(|| panic!("the run did not fail"));
    assert!(
        error.contains("more than its budget of 1 s (run_timeout_s); killed")
            && error.contains("s of wall clock before `state` (tick "),
        "{error}"
    );
    // At most one answer (0.3 s) past the budget, and the samples up to it kept.
    assert!(started.elapsed().as_secs_f64() < 4.0, "took {:?}", started.elapsed());
    assert!((2..=8).contains(&record.samples.len()), "{} samples", record.samples.len());
    assert!(children().is_empty(), "children left: {:?}", children());
}

#[test]
fn a_planner_that_cannot_be_started_is_one_line_naming_the_command() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = common::scratch("external-faults", "start");
    // Not found: refused when the scenario loads, with the file, line and key.
    let missing = "[external.gone]\ncommand = [\"no-such-planner-program\", \"--fast\"]\n";
    let scenario = common::cp7(&dir, "gone", "\"ext:gone\"", "[layouts.none]", missing);
    let err = format!("{:#}", Scenario::load(&scenario).unwrap_err());
    assert!(err.contains("gone.toml:") && err.contains("[external.gone] command"), "{err}");
    assert!(
        err.contains(
            "cannot find the program \"no-such-planner-program\" of `no-such-planner-program --fast`"
        ),
        "{err}"
    );
    // Found but not executable: the run fails with one line naming the command.
    let file = dir.join("planner.txt");
    std::fs::write(&file, "not a program").unwrap();
    let table = format!("[external.noexec]\ncommand = [\"{}\"]\n", file.display());
    let scenario = common::cp7(&dir, "noexec", "\"ext:noexec\"", "[layouts.none]", &table);
    let record = run_one(&scenario, "ext:noexec");
    let error = record.error.unwrap();
    assert!(error.starts_with("cannot start external planner ext:noexec (`"), "{error}");
    assert!(error.contains("planner.txt") && error.contains("Permission denied"), "{error}");
    assert!(!error.contains('\n'));
    // A planner that asks for the other mode than the scenario expects.
    let table = planner_table("wrongmode", ", \"none\"", "mode = \"plan\"");
    let scenario = common::cp7(&dir, "wrongmode", "\"ext:wrongmode\"", "[layouts.none]", &table);
    let error = run_one(&scenario, "ext:wrongmode").error.unwrap();
    assert!(
        error.contains("asked for servo mode in `ready`; the scenario's [external.wrongmode] mode is plan"),
        "{error}"
    );
    assert!(children().is_empty(), "children left: {:?}", children());
}

#[test]
fn a_plan_that_starts_away_from_the_start_names_the_joint() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = common::scratch("external-faults", "plan");
    let client = common::repo().join("clients/python");
    let planner = dir.join("offstart.py");
    std::fs::write(
        &planner,
        format!(
            r#"import sys
sys.path.insert(0, {client:?})
from harness_client import Planner, serve
class Off(Planner):
    mode = "plan"
    def plan(self, hello):
        q = list(hello["task"]["start_q_rad"])
        q[3] += 0.01
        return {{"t_s": [0.0, hello["task"]["duration_s"]], "q_rad": [q, q]}}
serve(Off())
"#,
            client = client.display().to_string()
        ),
    )
    .unwrap();
    let table =
        format!("[external.off]\ncommand = [\"python3\", \"{}\"]\nmode = \"plan\"\n", planner.display());
    let scenario = common::cp7(&dir, "off", "\"ext:off\"", "[layouts.none]", &table);
    let error = run_one(&scenario, "ext:off").error.unwrap();
    let joint = Scenario::load(&scenario).unwrap().model.joints()[3].name.clone();
    assert!(
        error.contains(&format!(
            "its trajectory starts 0.0100 rad from hello.task.start_q_rad at joint {joint}"
        )),
        "{error}"
    );
    assert!(children().is_empty(), "children left: {:?}", children());
}

/// Processes other than this one whose command line is `sleep 1000` and whose environment
/// carries a planner token of this test process.
fn detached_sleeps() -> Vec<u32> {
    let token = format!("CP_HARNESS_PLANNER={}-", std::process::id());
    let mut out = Vec::new();
    for entry in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = entry.file_name().to_string_lossy().parse::<u32>() else { continue };
        let cmd = std::fs::read(entry.path().join("cmdline")).unwrap_or_default();
        let env = std::fs::read(entry.path().join("environ")).unwrap_or_default();
        let ours = env.split(|b| *b == 0).any(|kv| kv.starts_with(token.as_bytes()));
        if cmd == b"sleep\x001000\x00" && ours {
            out.push(pid);
        }
    }
    out
}

/// Whether a `sleep SECONDS` runs now (a daemon whose environment holds no token).
fn sleeping(seconds: &str) -> bool {
    let cmd = format!("sleep\x00{seconds}\x00");
    std::fs::read_dir("/proc").unwrap().flatten().any(|e| {
        std::fs::read(e.path().join("cmdline")).is_ok_and(|c| c == cmd.as_bytes())
            && std::fs::read_to_string(e.path().join("stat")).is_ok_and(|s| !s.contains(") Z "))
    })
}

#[test]
fn a_planner_that_ends_badly_completes_its_run_with_a_mark_and_leaves_no_process() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = common::scratch("external-faults", "marks");
    let cases = [
        ("detach", "left `sleep 1000`"),
        ("scrub", "left `sleep 1001`"),
        ("linger", "was still running 2 s after `end` (the grace time): killed"),
        ("exit3", "exited with status 3 after `end`"),
    ];
    let mut tables = String::new();
    for (fault, _) in &cases {
        tables.push_str(&planner_table(fault, &format!(", \"{fault}\""), ""));
    }
    tables.push_str(&planner_table("clamp", ", \"clamp\"", ""));
    let methods: Vec<String> =
        cases.iter().map(|(f, _)| format!("\"ext:{f}\"")).chain(["\"ext:clamp\"".into()]).collect();
    let scenario = common::cp7(&dir, "marks", &methods.join(", "), "[layouts.none]", &tables);
    let sc = Scenario::load(&scenario).unwrap();
    let task = sc.task("none").unwrap();
    for (fault, expected) in &cases {
        let record = run_one(&scenario, &format!("ext:{fault}"));
        assert!(record.completed && record.error.is_none(), "{fault}: {:?}", record.error);
        let marks = record.process_marks.join(" | ");
        assert!(marks.contains(&format!("external planner ext:{fault} ")), "{fault}: {marks}");
        assert!(marks.contains(expected), "{fault}: {marks}\nshould contain {expected}");
        let metrics = harness::run::metrics::Metrics::of(&record, &task).unwrap();
        // These planners command zero velocity: the tool stays at P1 while the path goes
        // round, which the plausibility bound flags (issue 39); the process marks stay.
        assert_eq!(
            harness::run::summary::RunStatus::of(Some(&metrics)),
            harness::run::summary::RunStatus::Flagged,
            "{fault}"
        );
        assert!(
            metrics.flags().iter().any(|f| f.starts_with("implausible")),
            "{fault}: {:?}",
            metrics.flags()
        );
        assert!(metrics.marks.marks().iter().any(|m| m.contains(expected)), "{fault}");
        assert!(children().is_empty(), "{fault}: children left: {:?}", children());
        assert!(
            detached_sleeps().is_empty(),
            "{fault}: a detached sleep outlived its run: {:?}",
            detached_sleeps()
        );
        assert!(!sleeping("1001"), "{fault}: the daemon with a scrubbed environment outlived its run");
    }
    // One command of 1e300 rad/s: clamped to the limit, counted, marked.
    let record = run_one(&scenario, "ext:clamp");
    assert!(record.completed, "{:?}", record.error);
    assert_eq!(record.clamped_commands, 1);
    let metrics = harness::run::metrics::Metrics::of(&record, &task).unwrap();
    assert_eq!(
        harness::run::summary::RunStatus::of(Some(&metrics)),
        harness::run::summary::RunStatus::Flagged
    );
    assert_eq!(metrics.tokens(), vec!["implausible".to_string(), "clamped 1".to_string()]);
}

#[test]
fn the_stderr_tail_keeps_the_message_a_node_error_prints_first() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = common::scratch("external-faults", "node");
    let table = planner_table("node_error", ", \"node_error\"", "");
    let scenario = common::cp7(&dir, "node", "\"ext:node_error\"", "[layouts.none]", &table);
    let error = run_one(&scenario, "ext:node_error").error.unwrap();
    assert!(error.contains("its stderr said first: Error: boom, as Node prints it; and ended: "), "{error}");
    assert!(error.contains("Node.js v20.20.2"), "{error}");
    assert!(error.len() < 2000, "bounded: {} characters", error.len());
    assert!(children().is_empty(), "children left: {:?}", children());
}

/// Issue 53: a planner that sets a new label on every command (900,000 in a long run) listed
/// every one in its run's marks, one runs.csv cell of 36 MB; the first of them are listed, with
/// their number.
#[test]
fn a_planner_with_a_label_a_tick_is_listed_in_part() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = common::scratch("external-faults", "labels");
    let tables = planner_table("labels", ", \"labels\"", "");
    let scenario = common::cp7(&dir, "labels", "\"ext:labels\"", "[layouts.none]", &tables);
    let record = run_one(&scenario, "ext:labels");
    assert!(record.completed, "{:?}", record.error);
    let n = harness::external::session::MAX_LABELS;
    assert_eq!(record.planner_labels.len(), n + 1, "{:?}", record.planner_labels.last());
    assert!(
        record.planner_labels[0].contains("labelled 1 commands `label_000000`"),
        "{}",
        record.planner_labels[0]
    );
    let last = record.planner_labels.last().unwrap();
    assert!(last.contains("different labels; the first 20 by name are listed"), "{last}");
    assert!(children().is_empty(), "children left: {:?}", children());
}

/// The processes (anywhere on the machine) whose command line holds `token`.
fn processes_with(token: &str) -> Vec<u32> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir("/proc").unwrap().filter_map(Result::ok) {
        let Ok(pid) = entry.file_name().to_string_lossy().parse::<u32>() else { continue };
        let Ok(cmdline) = std::fs::read(entry.path().join("cmdline")) else { continue };
        if String::from_utf8_lossy(&cmdline).contains(token) {
            out.push(pid);
        }
    }
    out
}

/// Issue 53: SIGTERM (and Ctrl-C) end a sweep whose planner hangs at once, not after its
/// `timeout_s`: the wait for the planner gives up, the planner is killed, and its run is
/// interrupted (not stored: a resume runs it again), not failed.
#[test]
fn sigterm_ends_a_sweep_waiting_on_a_hung_planner_at_once_and_leaves_no_planner() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = common::scratch("external-faults", "sigterm");
    let token = format!("sigterm-token-{}", std::process::id());
    let faulty = common::repo().join("harness/tests/planners/faulty.py");
    let table = format!(
        "[external.hang]\ncommand = [\"python3\", \"{}\", \"hang\", \"{token}\"]\ntimeout_s = 30.0\n",
        faulty.display()
    );
    let scenario = common::cp7(&dir, "sigterm", "\"ext:hang\"", "[layouts.none]", &table);
    let out = dir.join("out");
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["sweep", scenario.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while processes_with(&token).is_empty() {
        assert!(started.elapsed() < std::time::Duration::from_secs(60), "the planner never started");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    // The planner hangs at its third tick, a few milliseconds after it starts.
    std::thread::sleep(std::time::Duration::from_millis(500));
    let signalled = std::time::Instant::now();
    let status =
        std::process::Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let output = child.wait_with_output().unwrap();
    let took = signalled.elapsed();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(took < std::time::Duration::from_secs(5), "the sweep took {took:?} to stop: {stderr}");
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("(interrupted)") && stderr.contains("--resume"), "{stderr}");
    assert!(processes_with(&token).is_empty(), "planners left: {:?}", processes_with(&token));
    let runs = std::fs::read_dir(out.join("runs")).map_or(0, |d| d.count());
    assert_eq!(runs, 0, "the interrupted run was stored");
    let table = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert!(table.contains("interrupted while waiting for its answer to `state`"), "{table}");
}
