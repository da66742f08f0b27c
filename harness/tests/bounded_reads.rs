//! Issue 53: an input that is not a regular file (a FIFO, `/dev/zero`, a directory) is refused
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
