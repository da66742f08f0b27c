//! Shared helpers of the harness's integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository root.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Runs the `harness` binary: (exit code, stdout, stderr); -1 when killed by a signal.
pub fn harness(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_harness")).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A fresh, empty folder for test `group`'s case `name` (one per process).
pub fn scratch(group: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("harness-{group}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// cp7 on the paper's circle, kinematic, at 5 cm/s (a short turn): `{methods}`, `{layouts}`,
/// `{extra}` appended at the end (tables of its own).
pub fn cp7(dir: &Path, name: &str, methods: &str, layouts: &str, extra: &str) -> PathBuf {
    let text = format!(
        r#"name = "{name}"
[robot]
urdf = "{urdf}"
[task]
p1_m = [0.6470142500145333, 0.0, 0.32574643749636667]
p2_m = [0.4994646902069464, 0.08619785339595142, 0.35401404210866827]
p3_m = [0.5035210597785205, -0.08619785339595137, 0.370239520394965]
speed_m_s = 0.05
tool_axis = "normal"
{layouts}
[sweep]
methods = [{methods}]
modes = ["kinematic"]
{extra}
"#,
        urdf = repo().join("scenarios/robots/cp7.urdf").display()
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}
