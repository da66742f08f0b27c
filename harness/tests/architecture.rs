//! Issue 21: the harness in wings that call only downward, `commands` -> `report` -> `sweep`
//! -> `run` -> `scenario`, no two files importing each other, no file above 600 lines.
//!
//! The imports are read from the sources (`crate::...` and `super::...` paths outside
//! comments and test modules), each resolved to the file of the longest module path it names.
//! The checker is shown to catch a reintroduced circle on a small made-up tree first.

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The wings in calling order, top first.
const WINGS: [&str; 7] = ["commands", "tune", "report", "sweep", "run", "scenario", "external"];
/// Largest file allowed [lines].
const MAX_LINES: usize = 600;

/// Module path of a source file relative to `src` (`report/mod.rs` -> `report`,
/// `report/style.rs` -> `report::style`).
fn module_of(relative: &str) -> String {
    let path = relative.trim_end_matches(".rs");
    let path = path.strip_suffix("/mod").unwrap_or(path);
    path.replace('/', "::")
}

/// The modules each file refers to (`crate::a::b::C` -> the longest of `a::b`, `a` that is a
/// module; `super::x` relative to the file's parent), without itself.
fn edges(files: &BTreeMap<String, String>) -> BTreeMap<String, BTreeSet<String>> {
    let modules: BTreeSet<String> = files.keys().map(|f| module_of(f)).collect();
    let resolve = |segments: &[&str]| -> Option<String> {
        (1..=segments.len()).rev().map(|n| segments[..n].join("::")).find(|m| modules.contains(m))
    };
    let mut out = BTreeMap::new();
    for (file, text) in files {
        let me = module_of(file);
        let is_mod_rs = file.ends_with("mod.rs") || file == "lib.rs" || file == "main.rs";
        let parent: Vec<&str> = {
            let mut p: Vec<&str> = me.split("::").collect();
            if !is_mod_rs {
                p.pop();
            }
            p
        };
        let mut targets = BTreeSet::new();
        for line in text.lines() {
            let code = line.trim_start();
            if code.starts_with("#[cfg(test)]") {
                break;
            }
            if code.starts_with("//") {
                continue;
            }
            for (prefix, base) in [
                ("crate::", Vec::new()),
                ("super::", parent.clone()),
                ("self::", {
                    let mut own: Vec<&str> = me.split("::").collect();
                    if !is_mod_rs {
                        own.pop();
                    }
                    own
                }),
            ] {
                let mut rest = code;
                while let Some(at) = rest.find(prefix) {
                    let preceded = rest[..at].chars().last().is_some_and(|c| c.is_alphanumeric() || c == '_');
                    let tail = &rest[at + prefix.len()..];
                    rest = tail;
                    if preceded {
                        continue;
                    }
                    let path: Vec<&str> = tail
                        .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                        .next()
                        .unwrap_or("")
                        .split("::")
                        .filter(|s| !s.is_empty())
                        .collect();
                    let mut segments = base.clone();
                    segments.extend(path);
                    if let Some(m) = resolve(&segments)
                        && m != me
                    {
                        targets.insert(m);
                    }
                }
            }
        }
        out.insert(me, targets);
    }
    out
}

/// A circle of imports, as `a -> b -> a`, if there is one.
fn circle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<String> {
    fn visit(
        node: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<String> {
        state.insert(node.to_string(), 1);
        stack.push(node.to_string());
        for next in graph.get(node).into_iter().flatten() {
            match state.get(next.as_str()).copied().unwrap_or(0) {
                1 => {
                    let from = stack.iter().position(|s| s == next).unwrap_or(0);
                    let mut path = stack[from..].to_vec();
                    path.push(next.clone());
                    return Some(path.join(" -> "));
                }
                0 => {
                    if let Some(c) = visit(next, graph, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(node.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for node in graph.keys() {
        if state.get(node.as_str()).copied().unwrap_or(0) == 0
            && let Some(c) = visit(node, graph, &mut state, &mut Vec::new())
        {
            return Some(c);
        }
    }
    None
}

/// Imports that go up a wing: `report::x -> commands::y`.
fn upward(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<String> {
    let rank = |m: &str| WINGS.iter().position(|w| m.split("::").next() == Some(*w));
    let mut out = Vec::new();
    for (from, targets) in graph {
        for to in targets {
            if let (Some(a), Some(b)) = (rank(from), rank(to))
                && b < a
            {
                out.push(format!("{from} -> {to}"));
            }
        }
    }
    out
}

fn sources(dir: &Path, root: &Path, out: &mut BTreeMap<String, String>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, root, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let relative = path.strip_prefix(root).unwrap().to_string_lossy().replace('\\', "/");
            out.insert(relative, std::fs::read_to_string(&path).unwrap());
        }
    }
}

#[test]
fn the_checker_catches_a_circle_and_an_import_up_a_wing() {
    let tree = |files: &[(&str, &str)]| -> BTreeMap<String, String> {
        files.iter().map(|(f, t)| (f.to_string(), t.to_string())).collect()
    };
    let fine = tree(&[
        ("report/mod.rs", "pub mod tables;\npub mod style;\nuse self::tables::write;"),
        ("report/tables.rs", "use super::style::fixed;\nuse crate::sweep::plan::RunPlan;"),
        ("report/style.rs", "// crate::report::tables is only named in a comment\npub fn fixed() {}"),
        ("sweep/mod.rs", "pub mod plan;"),
        ("sweep/plan.rs", "pub struct RunPlan;"),
    ]);
    let g = edges(&fine);
    assert_eq!(g["report::tables"], ["report::style", "sweep::plan"].iter().map(|s| s.to_string()).collect());
    assert_eq!(circle(&g), None);
    assert!(upward(&g).is_empty());
    // The merge calling the sweep command's writer, as before issue 21.
    let mut bad = fine.clone();
    bad.insert("report/style.rs".into(), "use crate::report::tables::write;".into());
    bad.insert("sweep/plan.rs".into(), "fn f() { crate::report::tables::write() }".into());
    let g = edges(&bad);
    assert_eq!(circle(&g).as_deref(), Some("report::tables -> report::style -> report::tables"));
    assert_eq!(upward(&g), vec!["sweep::plan -> report::tables".to_string()]);
}

#[test]
fn the_harness_wings_call_only_downward_and_no_two_files_import_each_other() {
    let root = common::repo().join("harness/src");
    let mut files = BTreeMap::new();
    sources(&root, &root, &mut files);
    for w in WINGS {
        let doc = files.get(&format!("{w}/mod.rs")).unwrap_or_else(|| panic!("no {w}/mod.rs"));
        assert!(
            doc.starts_with("//!") && doc.contains("Does not"),
            "{w}/mod.rs says what it does and does not do"
        );
    }
    let graph = edges(&files);
    assert!(
        graph.values().map(BTreeSet::len).sum::<usize>() > 50,
        "the checker reads the imports: {graph:?}"
    );
    assert_eq!(circle(&graph), None, "an import circle");
    assert_eq!(upward(&graph), Vec::<String>::new(), "imports up a wing");
    // main.rs is the command line only: it calls the commands (and names their argument types).
    let main_refs: Vec<&str> = files["main.rs"]
        .lines()
        .filter(|l| l.contains("harness::") && !l.trim_start().starts_with("//"))
        .filter(|l| {
            !l.contains("harness::commands")
                && !l.contains("SweepArgs")
                && !l.contains("Shard")
                && !l.contains("Tolerance")
        })
        .collect();
    assert!(main_refs.is_empty(), "main.rs reaches past the commands: {main_refs:?}");
    let long: Vec<String> = files
        .iter()
        .filter(|(_, t)| t.lines().count() > MAX_LINES)
        .map(|(f, t)| format!("{f}: {} lines", t.lines().count()))
        .collect();
    assert!(long.is_empty(), "files above {MAX_LINES} lines: {long:?}");
}

/// Issue 33: the planner's files import one way too (the model and the inference of its
/// settings imported each other, with fk.rs in the loop), and none is above the size limit;
/// the same for the robot crate's (issue 51).
#[test]
fn the_planners_and_the_robots_files_import_one_way() {
    for (krate, least_edges) in [("planner", 30), ("robot", 15)] {
        let root = common::repo().join(krate).join("src");
        let mut files = BTreeMap::new();
        sources(&root, &root, &mut files);
        let graph = edges(&files);
        assert!(
            graph.values().map(BTreeSet::len).sum::<usize>() > least_edges,
            "the checker reads the {krate}'s imports: {graph:?}"
        );
        assert_eq!(circle(&graph), None, "an import circle in the {krate} crate");
        let long: Vec<String> = files
            .iter()
            .filter(|(_, t)| t.lines().count() > MAX_LINES)
            .map(|(f, t)| format!("{f}: {} lines", t.lines().count()))
            .collect();
        assert!(long.is_empty(), "{krate} files above {MAX_LINES} lines: {long:?}");
    }
}

/// The `[dependencies]` of a workspace crate's manifest that are workspace crates.
fn workspace_dependencies(krate: &str) -> BTreeSet<String> {
    let manifest = std::fs::read_to_string(common::repo().join(krate).join("Cargo.toml")).unwrap();
    let table: toml::Table = manifest.parse().unwrap();
    let deps = table.get("dependencies").and_then(|d| d.as_table()).cloned().unwrap_or_default();
    ["robot", "planner", "sim", "harness"]
        .into_iter()
        .filter(|c| deps.contains_key(*c))
        .map(String::from)
        .collect()
}

/// Issue 51: the robot (its URDF, settings, chain, collision geometry, allowed pairs,
/// obstacles) is a crate of its own below the planner: it depends on no other crate of the
/// workspace and names none in its code, while the planner, the simulator and the harness
/// build on it.
#[test]
fn the_robot_crate_is_below_the_planner() {
    assert!(workspace_dependencies("robot").is_empty(), "{:?}", workspace_dependencies("robot"));
    for krate in ["planner", "sim", "harness"] {
        assert!(workspace_dependencies(krate).contains("robot"), "{krate} does not build on robot");
    }
    assert!(!workspace_dependencies("planner").contains("sim"), "the planner depends on the simulator");
    let root = common::repo().join("robot/src");
    let mut files = BTreeMap::new();
    sources(&root, &root, &mut files);
    assert!(files.contains_key("geometry/mod.rs") && files.contains_key("urdf/mod.rs"), "{:?}", files.keys());
    for (file, text) in &files {
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for upper in ["planner::", "sim::", "harness::"] {
                assert!(!code.contains(upper), "robot/src/{file}:{}: names {upper}: {line}", n + 1);
            }
        }
    }
}
