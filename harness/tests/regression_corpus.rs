//! Issue 40: the regression corpus (`harness/tests/corpus/`), every input that ever hung,
//! crashed or was blamed on the wrong file, run as a user would: `harness robot`, `harness
//! run`, and a folder sweep that also holds an untouched scenario. Each ends within 60 s
//! without a panic, an abort or a stack overflow; each refusal is one line naming the file at
//! fault (the URDF or the settings file, with its line, not the scenario's `[robot] urdf`);
//! the untouched scenario's rows are written. The protocol reader's entry point
//! (`harness::external::channel::parse_answer`) takes the corpus's lines and thousands of
//! mutations of a valid answer without a panic, and never quotes a control character.
//!
//! cargo-fuzz needs a nightly toolchain, which this project's machines do not have; the
//! mutation tests here and in `mutated_inputs.rs` are what CI runs instead (README, "Tests").

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

fn corpus() -> PathBuf {
    common::repo().join("harness/tests/corpus")
}

/// Runs the harness with `args`, killed after 60 s: (exit code, stderr); a hang panics.
fn bounded(args: &[&str]) -> (i32, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || std::io::read_to_string(stderr).unwrap_or_default());
    let until = Instant::now() + Duration::from_secs(60);
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if Instant::now() > until {
            let _ = child.kill();
            panic!("harness {args:?} hung for 60 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let err = reader.join().unwrap();
    // No panic (101), no abort or stack overflow (a signal: no code).
    let code = status.code().unwrap_or_else(|| panic!("harness {args:?} died of a signal: {err}"));
    assert_ne!(code, 101, "harness {args:?} panicked: {err}");
    (code, err)
}

fn files(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    out.sort();
    out
}

#[test]
fn every_robot_of_the_corpus_loads_or_is_refused_naming_its_file_and_line() {
    for urdf in files(&corpus().join("robots"), "urdf") {
        let name = urdf.file_stem().unwrap().to_string_lossy().into_owned();
        let (code, err) = bounded(&["robot", "--robot", urdf.to_str().unwrap()]);
        match name.as_str() {
            "cp7" | "zero_velocity" => assert_eq!(code, 0, "{name}: {err}"),
            "ghost_tip" => {
                assert_eq!(code, 2, "{name}");
                assert!(err.contains("ghost_tip.toml: line 5, key `tip_link`"), "{name}: {err}");
            }
            _ => {
                assert_eq!(code, 2, "{name}: {err}");
                // The file and a line number (urdf-rs's own messages name none: issue 53).
                let at = format!("{name}.urdf:");
                let line = err.rsplit_once(&at).and_then(|(_, rest)| rest.chars().next());
                assert!(
                    line.is_some_and(|c| c.is_ascii_digit()),
                    "{name}: not blamed on its URDF's line: {err}"
                );
            }
        }
        assert_eq!(err.trim_end().lines().count().min(1), usize::from(!err.trim().is_empty()), "{name}");
        assert!(err.lines().all(|l| l.chars().count() < 2000), "{name}: a huge message: {err}");
    }
}

#[test]
fn a_folder_sweep_of_the_corpus_writes_the_untouched_scenario_and_names_every_refusal() {
    let out = common::scratch("corpus", "sweep");
    let scenarios = corpus().join("scenarios");
    let (code, err) =
        bounded(&["sweep", scenarios.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 2, "refused files exit 2: {err}");
    let runs = common::rows(&out.join("runs.csv"));
    assert!(!runs.is_empty() && runs.iter().all(|r| r["scenario"] == "untouched"), "{runs:?}");
    assert!(runs.iter().all(|r| r["status"] == "ok"), "{runs:?}");
    let skipped: Vec<&str> = err.lines().filter(|l| l.starts_with("harness: scenario skipped: ")).collect();
    assert_eq!(skipped.len(), files(&scenarios, "toml").len() - 1, "{err}");
    for line in &skipped {
        assert!(line.chars().count() < 2000, "a huge message: {line}");
        if let Some(rest) = line.split("[robot] urdf: ").nth(1) {
            // Blamed on the robot's own file and its line, not on the scenario's key alone.
            assert!(rest.contains(".urdf:") || rest.contains(".toml: line"), "{line}");
        }
    }
    // Each refused scenario alone: `harness run` ends at once with its message.
    for file in files(&scenarios, "toml").iter().filter(|f| !f.ends_with("untouched.toml")) {
        let (code, err) = bounded(&[
            "run",
            file.to_str().unwrap(),
            "--method",
            "cp",
            "--layout",
            "none",
            "--out",
            out.join("run").to_str().unwrap(),
        ]);
        assert_eq!(code, 2, "{}: {err}", file.display());
    }
}

/// `text` with one random byte-level edit: a byte replaced, removed, doubled or inserted (a
/// control byte, a quote, a brace, a digit), or the text cut.
fn mutate(text: &str, rng: &mut Pcg64) -> String {
    let mut b = text.as_bytes().to_vec();
    let pool = b"\x00\x1b\x7f\"{}[],:-+.eE0123456789 nNaI\xff\xfe";
    if b.is_empty() {
        return "{".into();
    }
    let at = rng.random_range(0..b.len());
    match rng.random_range(0..5) {
        0 => b[at] = pool[rng.random_range(0..pool.len())],
        1 => {
            b.remove(at);
        }
        2 => b.insert(at, b[at]),
        3 => b.insert(at, pool[rng.random_range(0..pool.len())]),
        _ => b.truncate(at),
    }
    String::from_utf8_lossy(&b).into_owned()
}

#[test]
fn the_protocol_reader_takes_the_corpus_and_mutated_answers_without_a_panic() {
    let text = std::fs::read_to_string(corpus().join("protocol/lines.json")).unwrap();
    let lines: Vec<String> = serde_json::from_str(&text).unwrap();
    let check = |line: &str| match harness::external::channel::parse_answer(line, "state") {
        Ok(_) => true,
        Err(e) => {
            assert!(!e.chars().any(char::is_control), "a control character in {e:?}");
            assert!(e.chars().count() < 1000, "a huge message ({} chars)", e.chars().count());
            false
        }
    };
    let parsed = lines.iter().filter(|l| check(l)).count();
    assert!(parsed >= 1 && parsed < lines.len(), "{parsed} of {} lines parse", lines.len());
    // Mutations of a valid command, several edits deep.
    let valid = r#"{"type": "command", "qdot_rad_s": [0.1, -0.2, 0.0, 1e-3, 2.5, -0.0, 0.3], "labels": {"avoiding": true}}"#;
    let mut rng = Pcg64::seed_from_u64(40);
    let mut refused = 0;
    for _ in 0..MUTATIONS {
        let mut line = valid.to_string();
        for _ in 0..rng.random_range(1..4) {
            line = mutate(&line, &mut rng);
        }
        refused += usize::from(!check(&line));
    }
    assert!(refused > MUTATIONS / 3, "the mutations do not bite: {refused} refused of {MUTATIONS}");
}

/// Mutated answers the protocol reader takes per `cargo test` (README, "Tests").
const MUTATIONS: usize = 20_000;
