//! Layout families (issue 11): deterministic generation, classification, counts that add up,
//! stable statistics, and bad specifications named with file, line and key.

mod common;

use std::path::{Path, PathBuf};

use common::{harness, repo as root};

use harness::scenario::Scenario;
use harness::scenario::classify::{Class, classify};
use planner::methods::{MethodSettings, Task};
use robot::obstacles::BoxSpec;

fn temp(name: &str) -> PathBuf {
    common::scratch("families", name)
}

/// The CI family scenario with its robot path made absolute and `edit` applied.
fn scenario(dir: &Path, file: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(root().join("scenarios/ci/families.toml")).unwrap().replace(
        "urdf = \"../robots/cp7.urdf\"",
        &format!("urdf = {:?}", root().join("scenarios/robots/cp7.urdf")),
    );
    let path = dir.join(file);
    std::fs::write(&path, edit(text)).unwrap();
    path
}

#[test]
fn same_seed_same_stats_bytes_on_one_and_two_threads_and_another_seed_other_layouts() {
    let dir = temp("determinism");
    let s = scenario(&dir, "f.toml", |t| t);
    let mut outputs = Vec::new();
    for (name, jobs) in [("a", "2"), ("b", "1")] {
        let out = dir.join(name);
        let (code, stdout, stderr) = harness(&[
            "sweep",
            s.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--jobs",
            jobs,
            "--quiet",
        ]);
        assert_eq!(code, 0, "{stdout} {stderr}");
        outputs.push(std::fs::read(out.join("stats.csv")).unwrap());
    }
    assert!(outputs[0] == outputs[1], "stats.csv differs between --jobs 2 and --jobs 1");
    assert!(String::from_utf8_lossy(&outputs[0]).lines().count() > 3, "stats has rows");
    let a = Scenario::load(&s).unwrap();
    let b = Scenario::load(&scenario(&dir, "g.toml", |t| t.replace("seed = 7", "seed = 8"))).unwrap();
    let c = Scenario::load(&scenario(&dir, "h.toml", |t| t)).unwrap();
    assert_eq!(a.layout_specs["rand#0"], c.layout_specs["rand#0"], "same seed, same layout");
    assert_ne!(a.layout_specs["rand#0"], b.layout_specs["rand#0"], "another seed, another layout");
}

#[test]
fn runs_and_infeasible_layouts_add_up_to_the_family() {
    let dir = temp("counts");
    let s = scenario(&dir, "f.toml", |t| t.replace("count = 6", "count = 12"));
    let out = dir.join("out");
    let (code, stdout, stderr) =
        harness(&["sweep", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 0, "{stdout} {stderr}");
    let sc = Scenario::load(&s).unwrap();
    let infeasible = sc.families["rand"].iter().filter(|m| sc.is_infeasible(m)).count();
    assert!(infeasible > 0 && infeasible < 12, "{infeasible} of 12 infeasible: the test needs both kinds");
    let mut rows = csv::Reader::from_path(out.join("stats.csv")).unwrap();
    let headers = rows.headers().unwrap().clone();
    let col = |name: &str| headers.iter().position(|h| h == name).unwrap();
    let mut checked = 0;
    for row in rows.records() {
        let row = row.unwrap();
        let n = |c: &str| row[col(c)].parse::<usize>().unwrap();
        assert_eq!(n("run") + n("infeasible"), n("layouts"), "{row:?}");
        if &row[col("family")] == "rand" {
            assert_eq!(n("infeasible"), infeasible);
            assert_eq!(n("layouts"), 12);
            checked += 1;
        }
    }
    assert_eq!(checked, 3, "a row per method");
    // runs.csv has no rows for the infeasible layouts.
    let runs = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    for m in sc.families["rand"].iter().filter(|m| sc.is_infeasible(m)) {
        assert!(!runs.contains(&format!(",{m},")), "infeasible {m} was run");
    }
}

#[test]
fn an_obstacle_on_the_start_pose_is_infeasible_with_its_reason() {
    let sc = Scenario::load(&root().join("scenarios/paper.toml")).unwrap();
    let p1 = sc.task_path.sample(0.0).pose.translation.vector;
    let on_start =
        BoxSpec { name: "on_start".into(), centre_m: p1.into(), size_m: [0.08; 3], rpy_rad: [0.0; 3] }
            .build()
            .unwrap();
    let obstacles = vec![on_start];
    let task = Task {
        model: &sc.model,
        path: &sc.task_path,
        obstacles: &obstacles,
        teaching_points: 8,
        start_psi_rad: None,
        map: None,
    };
    match classify(&task, &MethodSettings::default()) {
        Class::Infeasible { reason, at_s } => {
            assert!(reason.contains("start is blocked") && reason.contains("on_start"), "{reason}");
            assert_eq!(at_s, Some(0.0));
        }
        other => panic!("classified {other:?}"),
    }
    // The paper's own frame needs psi to move from the start farthest from the limits (the
    // paper's, `limits`); the start with the largest margin holds clear of it all along.
    let frame = sc.task("frame").unwrap();
    let limits =
        MethodSettings { start_rule: planner::methods::StartRule::Limits, ..MethodSettings::default() };
    assert!(matches!(classify(&frame, &limits), Class::Blocking { .. }));
    assert_eq!(classify(&frame, &MethodSettings::default()), Class::Free);
    let none = sc.task("none").unwrap();
    assert_eq!(classify(&none, &MethodSettings::default()), Class::Free);
}

#[test]
fn bad_family_specifications_name_the_file_the_line_and_the_key() {
    let dir = temp("bad");
    for (file, edit, key) in [
        ("count0.toml", ("count = 6", "count = 0"), "count"),
        ("minmax.toml", ("size_min_m = [0.04, 0.04, 0.04]", "size_min_m = [0.2, 0.04, 0.04]"), "size_min_m"),
        ("base.toml", ("base = \"frame\"", "base = \"no_such_layout\""), "base"),
        ("unknown.toml", ("seed = 7", "seed = 7\ncolour = \"red\""), "colour"),
        (
            "region.toml",
            (
                "centre_min_m = [-0.4, -0.4, -0.3]\ncentre_max_m = [0.4, 0.4, 0.4]",
                "centre_min_m = [0.0, 0.0, 0.0]\ncentre_max_m = [0.0, 0.0, 0.0]",
            ),
            "centre_min_m",
        ),
        // Issue 53: a step of 1 nm over 2 m was two billion layouts, allocated before a word.
        (
            "tiny_step.toml",
            ("distances_m = [-0.02, 0.0, 0.02]", "from_m = -1.0\nto_m = 1.0\nstep_m = 1e-9"),
            "step_m",
        ),
    ] {
        let path = scenario(&dir, file, |t| {
            assert!(t.contains(edit.0), "{file}: the edit does not apply");
            t.replace(edit.0, edit.1)
        });
        let err = format!("{:#}", Scenario::load(&path).unwrap_err());
        assert!(err.contains(file) && err.contains(key), "{file}: {err}");
        let line: usize = err
            .split(file)
            .nth(1)
            .and_then(|r| r.strip_prefix(':'))
            .and_then(|r| r.split(':').next())
            .and_then(|l| l.trim().parse().ok())
            .unwrap_or(0);
        assert!(line > 0, "{file}: no line in {err}");
    }
}

#[test]
fn speed_and_teaching_points_lists_are_task_axes_labelled_in_the_tables() {
    let dir = temp("task-axes");
    let path = dir.join("axes.toml");
    let text = std::fs::read_to_string(root().join("scenarios/paper.toml"))
        .unwrap()
        .replace(
            "urdf = \"robots/cp7.urdf\"",
            &format!("urdf = {:?}", root().join("scenarios/robots/cp7.urdf")),
        )
        .replace("speed_m_s = 0.01", "speed_m_s = [0.04, 0.08]")
        .replace("teaching_points = 8", "teaching_points = [4, 8]")
        .replace("end_of_step_corrections = [0, 2]", "end_of_step_corrections = 0");
    std::fs::write(&path, text).unwrap();
    let out = dir.join("out");
    let (code, stdout, stderr) = harness(&[
        "sweep",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--filter",
        "layout=none,method=cp-opt,step_period_s=0.75,plant=kinematic",
    ]);
    assert_eq!(code, 0, "{stdout} {stderr}");
    let runs = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let all: Vec<&str> = runs.lines().skip(1).collect();
    assert_eq!(all.len(), 4, "two speeds times two teaching-point counts: {all:?}");
    for label in ["speed_m_s=0.04,teaching_points=4", "speed_m_s=0.08,teaching_points=8"] {
        assert!(all.iter().any(|l| l.contains(label)), "no run labelled {label}");
    }
    // Four segments for the four-point runs, eight for the others (in segments.csv; runs.csv
    // has one row a run).
    let per_segment = std::fs::read_to_string(out.join("segments.csv")).unwrap();
    let segments = |label: &str| per_segment.lines().filter(|l| l.contains(&format!("[{label}]"))).count();
    assert_eq!(segments("speed_m_s=0.04,teaching_points=4"), 4);
    assert_eq!(segments("speed_m_s=0.04,teaching_points=8"), 8);
    let table = std::fs::read_to_string(out.join("table5.md")).unwrap();
    assert!(table.contains("cp-opt [speed_m_s=0.08,teaching_points=4]"), "{table}");
}

/// Issue 53: a shift family of more layouts than a family may hold is refused, whether a
/// list or a grid gives them.
#[test]
fn a_shift_family_beyond_the_member_cap_is_refused() {
    let dir = temp("cap");
    let list = vec!["0.001"; harness::scenario::random::MAX_MEMBERS + 1].join(", ");
    let path = scenario(&dir, "list.toml", |t| {
        t.replace("distances_m = [-0.02, 0.0, 0.02]", &format!("distances_m = [{list}]"))
    });
    let err = format!("{:#}", Scenario::load(&path).unwrap_err());
    assert!(err.contains("list.toml") && err.contains("more than a family may hold"), "{err}");
}
