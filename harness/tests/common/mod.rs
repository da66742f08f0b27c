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

/// The rows of a CSV file (runs.csv, table5.csv, ...), each a map from column to cell.
pub fn rows(path: &Path) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut reader = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header = reader.headers().unwrap().clone();
    reader
        .records()
        .map(|r| header.iter().zip(r.unwrap().iter()).map(|(h, v)| (h.to_string(), v.to_string())).collect())
        .collect()
}

/// The paper's window (`scenarios/paper.toml`'s layout `frame`), as a `[layouts.frame]` table.
pub const PAPER_FRAME: &str = r#"[[layouts.frame.frames]]
name = "frame"
centre_m = [0.5143383078907675, -0.021016250986559043, 0.46173579846871854]
rpy_rad = [-0.2701000872578433, 1.2999730462836883, -2.90696311293128]
outer_width_m = 0.6
outer_height_m = 0.5
bar_thickness_m = 0.06
depth_m = 0.08
"#;

/// A window no band of feasible psi gets cp7 past on the paper's circle (the feasibility map
/// closes the longest at 75% of the circle; ci/families.toml's rand#0 has it), as a
/// `[layouts.wall]` table.
pub const WALL: &str = r#"[[layouts.wall.frames]]
name = "frame"
centre_m = [0.5134593373591202, 0.03781211449278769, 0.4289123281630868]
rpy_rad = [-1.3219924354466728, -0.7854055915526791, 2.150077340693764]
outer_width_m = 0.6273634396542891
outer_height_m = 0.4879213723685817
bar_thickness_m = 0.06273039507055467
depth_m = 0.09770477122564067
"#;

/// A fresh, empty folder for test `group`'s case `name` (one per process).
pub fn scratch(group: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("harness-{group}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A kinematic scenario `name` in `dir` for the robot at `urdf` (relative to the repository)
/// and the `[task]` lines `task`: `{methods}`, `{layouts}`, `{extra}` appended at the end.
fn kinematic(
    dir: &Path,
    name: &str,
    urdf: &str,
    task: &str,
    methods: &str,
    layouts: &str,
    extra: &str,
) -> PathBuf {
    let text = format!(
        r#"name = "{name}"
[robot]
urdf = "{urdf}"
[task]
{task}tool_axis = "normal"
{layouts}
[sweep]
methods = [{methods}]
modes = ["kinematic"]
{extra}
"#,
        urdf = repo().join(urdf).display()
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// cp7 on the paper's circle, kinematic, at 5 cm/s (a short turn): `{methods}`, `{layouts}`,
/// `{extra}` appended at the end (tables of its own).
pub fn cp7(dir: &Path, name: &str, methods: &str, layouts: &str, extra: &str) -> PathBuf {
    let task = "p1_m = [0.6470142500145333, 0.0, 0.32574643749636667]
p2_m = [0.4994646902069464, 0.08619785339595142, 0.35401404210866827]
p3_m = [0.5035210597785205, -0.08619785339595137, 0.370239520394965]
speed_m_s = 0.05
";
    kinematic(dir, name, "scenarios/robots/cp7.urdf", task, methods, layouts, extra)
}

/// The box beside the elbow's loop of the arm with offsets, as a `[layouts.box]` table: from
/// the start at P1 alone, psi would close on o7_w0's limit later in the turn (issue 33).
pub const O7_BOX: &str = r#"[[layouts.box.boxes]]
name = "box"
centre_m = [0.33, 0.12, 0.40]
size_m = [0.1, 0.1, 0.1]
"#;

/// The test arm with shoulder, elbow and wrist offsets (`harness/tests/robots/o7.urdf`, no
/// closed form) on a horizontal circle of 0.1 m, kinematic: `{methods}`, `{layouts}`, `{extra}`
/// appended at the end, as [`cp7`].
pub fn o7(dir: &Path, name: &str, methods: &str, layouts: &str, extra: &str) -> PathBuf {
    let task = "centre_m = [0.6, 0.0, 0.05]
radius_m = 0.1
normal = [0.0, 0.0, 1.0]
speed_m_s = 0.01
";
    kinematic(dir, name, "harness/tests/robots/o7.urdf", task, methods, layouts, extra)
}

/// One kinematic run of `method` on `layout` of the scenario file at `scenario`, with the first
/// value of every axis, in this process (so that a test sees the planner processes it starts):
/// `harness run` in memory.
pub fn run_kinematic(scenario: &Path, method: &str, layout: &str) -> harness::run::closed_loop::RunRecord {
    use harness::commands::run::{RunRequest, execute};
    let sc = harness::scenario::Scenario::load(scenario).unwrap();
    let request = RunRequest { mode: Some("kinematic"), ..RunRequest::new(method.parse().unwrap(), layout) };
    execute(&sc, &request).unwrap().record
}

/// cp7 with a 30 kg tool on its last link (0.3 kg in the URDF) written into `dir` with its
/// settings beside it: holding the start takes joint 2 past its 150 N m effort limit.
pub fn heavy_cp7(dir: &Path) -> PathBuf {
    let robots = repo().join("scenarios/robots");
    let urdf = std::fs::read_to_string(robots.join("cp7.urdf")).unwrap();
    let last = urdf.rfind("<mass value=\"0.3\"/>").expect("cp7's last link mass");
    let heavy =
        format!("{}<mass value=\"30.0\"/>{}", &urdf[..last], &urdf[last + "<mass value=\"0.3\"/>".len()..]);
    std::fs::write(dir.join("cp7.urdf"), heavy).unwrap();
    std::fs::copy(robots.join("cp7.toml"), dir.join("cp7.toml")).unwrap();
    dir.join("cp7.urdf")
}
