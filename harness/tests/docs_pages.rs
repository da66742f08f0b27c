//! Issue 34: every `harness` command the documentation pages show in a `sh` block is run, so
//! that the pages cannot go stale: each must exit 0 (a command that is meant to fail is not
//! shown in a `sh` block). The commands run from the repository's root with the built
//! `harness` first on PATH (`cargo run --release -p harness --` is the same binary); every
//! `--out DIR` goes to a scratch folder, so nothing is written into the repository; a `tune`
//! runs two trials (its full run is the page's own measurement). `text` blocks are templates
//! for the reader's own files and are not run.

mod common;

use std::path::Path;
use std::process::Command;

/// The `sh` blocks' commands of one page, continuation lines joined, comments dropped.
fn commands(page: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut in_sh = false;
    let mut pending = String::new();
    for line in page.lines() {
        if let Some(info) = line.strip_prefix("```") {
            in_sh = !in_sh && info.trim() == "sh";
            continue;
        }
        if !in_sh || line.trim_start().starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let text = line.trim_end();
        if let Some(head) = text.strip_suffix('\\') {
            pending.push_str(head);
            continue;
        }
        pending.push_str(text);
        out.push(std::mem::take(&mut pending));
    }
    out
}

/// `command` as the test runs it: through the built binary, `--out` in `scratch`, a short tune.
fn adapted(command: &str, scratch: &Path, k: usize) -> String {
    let mut words: Vec<String> = command
        .replace("cargo run --release -p harness -- ", "harness ")
        .split_whitespace()
        .map(str::to_string)
        .collect();
    for i in 0..words.len() {
        if words[i] == "--out" && i + 1 < words.len() {
            words[i + 1] = scratch.join(format!("out{k}")).join(&words[i + 1]).display().to_string();
        }
    }
    if words.first().map(String::as_str) == Some("harness")
        && words.get(1).map(String::as_str) == Some("tune")
    {
        words.extend(["--trials".to_string(), "2".to_string()]);
    }
    words.join(" ")
}

#[test]
fn every_command_the_pages_show_runs() {
    let repo = common::repo();
    let scratch = common::scratch("docs-pages", "all");
    let bin = Path::new(env!("CARGO_BIN_EXE_harness")).parent().unwrap().to_path_buf();
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap_or_default());
    let mut pages: Vec<_> = std::fs::read_dir(repo.join("docs"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    pages.push(repo.join("README.md"));
    pages.sort();
    let mut ran = 0;
    for page in &pages {
        let text = std::fs::read_to_string(page).unwrap();
        for command in commands(&text) {
            if !command.starts_with("harness ") && !command.starts_with("cargo run --release -p harness -- ")
            {
                continue;
            }
            let run = adapted(&command, &scratch, ran);
            std::fs::create_dir_all(scratch.join(format!("out{ran}"))).unwrap();
            let out = Command::new("bash")
                .arg("-c")
                .arg(&run)
                .current_dir(&repo)
                .env("PATH", &path)
                .output()
                .unwrap();
            assert!(
                out.status.success(),
                "{}: `{command}` exited {:?}\n{}",
                page.display(),
                out.status.code(),
                String::from_utf8_lossy(&out.stderr)
            );
            ran += 1;
        }
    }
    assert!(ran >= 10, "only {ran} commands found in the pages' sh blocks");
}
