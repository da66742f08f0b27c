//! Issue 53: reads and writes bounded. An input that is not a regular file (a FIFO, `/dev/zero`, a directory) is refused
//! with what it is and where it was named, never read (a FIFO blocked the harness forever,
//! `/dev/zero` was read until the kernel killed it); a `*.toml` in a swept folder that is one
//! is counted as a skipped scenario with its reason, and the folder's other scenarios run.

mod common;

use std::path::Path;
use std::process::Command;

fn mkfifo(path: &Path) {
    let _ = std::fs::remove_file(path);
    assert!(Command::new("mkfifo").arg(path).status().unwrap().success());
}

#[test]
fn fifos_and_devices_as_inputs_are_refused_with_what_they_are() {
    let dir = common::scratch("bounded-reads", "inputs");
    let fifo = dir.join("pipe.urdf");
    mkfifo(&fifo);
    let zero = dir.join("zero.stl");
    std::os::unix::fs::symlink("/dev/zero", &zero).unwrap();
    // The robot's URDF, its settings and an obstacle mesh, each in turn.
    let cases = [
        ("urdf", format!("[robot]\nurdf = \"{}\"\n", fifo.display()), "FIFO"),
        (
            "settings",
            format!(
                "[robot]\nurdf = \"{}\"\nsettings = \"{}\"\n",
                common::repo().join("scenarios/robots/cp7.urdf").display(),
                fifo.display()
            ),
            "FIFO",
        ),
    ];
    for (what, robot, expect) in cases {
        let path = common::cp7(&dir, what, "\"cp\"", "[layouts.none]", "");
        let text = std::fs::read_to_string(&path).unwrap();
        let head = text.split("[task]").next().unwrap().to_string();
        std::fs::write(&path, text.replacen(&head, &format!("name = \"{what}\"\n{robot}"), 1)).unwrap();
        let (code, _, err) = common::harness(&["sweep", path.to_str().unwrap(), "--list"]);
        assert_ne!(code, 0, "{what}: {err}");
        assert!(err.contains(expect) && err.contains("not a regular file"), "{what}: {err}");
    }
    let layouts = format!(
        "[[layouts.fixture.meshes]]\nname = \"fixture\"\nfile = \"{}\"\ncentre_m = [0.3, 0.3, 0.3]\n",
        zero.display()
    );
    let path = common::cp7(&dir, "mesh", "\"cp\"", &layouts, "");
    let (code, _, err) = common::harness(&["sweep", path.to_str().unwrap(), "--list"]);
    assert_ne!(code, 0, "{err}");
    assert!(err.contains("zero.stl") && err.contains("a device"), "{err}");
}

#[test]
fn a_fifo_named_toml_in_a_swept_folder_is_a_skipped_scenario_with_its_reason() {
    let dir = common::scratch("bounded-reads", "folder");
    common::cp7(&dir, "good", "\"cp\"", "[layouts.none]", "step_periods_s = [0.75]");
    mkfifo(&dir.join("bad.toml"));
    let out = dir.join("out");
    let (code, _, err) =
        common::harness(&["sweep", dir.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_ne!(code, 0, "a skipped scenario is not a clean sweep: {err}");
    assert!(err.contains("bad.toml") && err.contains("FIFO"), "{err}");
    let rows = common::rows(&out.join("runs.csv"));
    assert!(!rows.is_empty() && rows.iter().all(|r| r["scenario"] == "good"), "{rows:?}");
}

/// Issue 53: a file-size limit (as a full disk does) killed the sweep with SIGXFSZ, or the
/// sweep went on computing and said the finished runs were kept while few were; now the first
/// failed write stops new runs and the sweep ends non-zero naming what was not written.
#[test]
fn a_sweep_that_cannot_write_stops_starting_runs_and_says_what_was_not_kept() {
    let dir = common::scratch("bounded-io", "full");
    let scenario = common::cp7(
        &dir,
        "full",
        "\"common\", \"cp\", \"cp-opt\"",
        "[layouts.none]",
        "step_periods_s = [0.75, 1.5]",
    );
    let out = dir.join("out");
    let bin = env!("CARGO_BIN_EXE_harness");
    // 8 KB a file: the run files and the series are larger.
    let run = format!(
        "ulimit -f 8; exec {bin} sweep {} --out {} --quiet --jobs 1",
        scenario.display(),
        out.display()
    );
    let done = Command::new("bash").arg("-c").arg(&run).output().unwrap();
    let err = String::from_utf8_lossy(&done.stderr);
    assert!(
        done.status.code().is_some_and(|c| c != 0),
        "not killed by SIGXFSZ, a failure: {:?} {err}",
        done.status
    );
    assert!(
        err.contains("could not be written") && err.contains("--resume") && err.contains("no new run"),
        "{err}"
    );
}
