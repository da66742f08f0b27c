//! Issue 51: house rules read from the sources. No library function is over 100 lines
//! (outside test modules and vendor/), each piece named for what it does; and the report, the
//! merge and the tuner read a sweep's `summary.json` through its type
//! (`harness::sweep::summary_file::SweepSummary`), never by looking keys up in untyped JSON.
//!
//! The function lengths are measured on the tokens: comments, strings (raw ones too) and
//! character literals are blanked first, so that a brace in a format string does not count;
//! a function runs from its `fn` line to the line of its body's closing brace. The measure is
//! shown on a small made-up source first.

mod common;

use std::path::Path;

/// Longest function allowed [lines].
const MAX_FUNCTION_LINES: usize = 100;

/// `text` with comments, strings and character literals replaced by spaces (newlines kept),
/// so that only code's braces and keywords remain.
fn blank(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = b.to_vec();
    let mut i = 0;
    let clear = |out: &mut Vec<u8>, from: usize, to: usize| {
        for c in &mut out[from..to.min(b.len())] {
            if *c != b'\n' {
                *c = b' ';
            }
        }
    };
    while i < b.len() {
        match b[i] {
            b'/' if b.get(i + 1) == Some(&b'/') => {
                let end = text[i..].find('\n').map_or(b.len(), |n| i + n);
                clear(&mut out, i, end);
                i = end;
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                let end = text[i + 2..].find("*/").map_or(b.len(), |n| i + 2 + n + 2);
                clear(&mut out, i, end);
                i = end;
            }
            b'r' if matches!(b.get(i + 1), Some(b'#') | Some(b'"'))
                && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_')) =>
            {
                let hashes = b[i + 1..].iter().take_while(|c| **c == b'#').count();
                if b.get(i + 1 + hashes) != Some(&b'"') {
                    i += 1;
                    continue;
                }
                let close = format!("\"{}", "#".repeat(hashes));
                let start = i + 2 + hashes;
                let end = text[start..].find(&close).map_or(b.len(), |n| start + n + close.len());
                clear(&mut out, i, end);
                i = end;
            }
            b'"' => {
                let mut j = i + 1;
                while j < b.len() && b[j] != b'"' {
                    j += if b[j] == b'\\' { 2 } else { 1 };
                }
                clear(&mut out, i, j + 1);
                i = j + 1;
            }
            b'\'' => {
                // A character literal ('x', '\n', '\u{7f}'), not a lifetime ('a).
                let end = if b.get(i + 1) == Some(&b'\\') {
                    text[i + 2..].find('\'').map(|n| i + 2 + n + 1)
                } else if b.get(i + 2) == Some(&b'\'') {
                    Some(i + 3)
                } else {
                    None
                };
                match end {
                    Some(e) => {
                        clear(&mut out, i, e);
                        i = e;
                    }
                    None => i += 1,
                }
            }
            _ => i += 1,
        }
    }
    String::from_utf8(out).expect("ASCII blanks keep UTF-8")
}

/// Every function with a body in `text` outside `#[cfg(test)]` modules: its name, first line
/// and length in lines.
fn functions(text: &str) -> Vec<(String, usize, usize)> {
    let code = blank(text);
    let b = code.as_bytes();
    let line_of = |at: usize| code[..at].matches('\n').count() + 1;
    // The byte ranges of test modules.
    let mut skip: Vec<(usize, usize)> = Vec::new();
    for (at, _) in code.match_indices("#[cfg(test)]") {
        let rest = code[at..].trim_start_matches("#[cfg(test)]").trim_start();
        if rest.starts_with("mod ")
            && let Some(open) = code[at..].find('{').map(|n| at + n)
        {
            skip.push((at, matching(b, open)));
        }
    }
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(n) = code[from..].find("fn ") {
        let at = from + n;
        from = at + 3;
        if at > 0 && (b[at - 1].is_ascii_alphanumeric() || b[at - 1] == b'_') {
            continue;
        }
        if skip.iter().any(|(a, z)| (*a..*z).contains(&at)) {
            continue;
        }
        let name: String = code[at + 3..].chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        if name.is_empty() {
            continue;
        }
        // The body: the first `{` outside parentheses and brackets, unless a `;` comes first.
        let (mut paren, mut j) = (0i32, at + 3);
        let open = loop {
            match b.get(j) {
                None => break None,
                Some(b'(') | Some(b'[') => paren += 1,
                Some(b')') | Some(b']') => paren -= 1,
                Some(b';') if paren == 0 => break None,
                Some(b'{') if paren == 0 => break Some(j),
                _ => {}
            }
            j += 1;
        };
        if let Some(open) = open {
            let close = matching(b, open);
            out.push((name, line_of(at), line_of(close) - line_of(at) + 1));
        }
    }
    out
}

/// The index of the brace closing the one at `open`.
fn matching(b: &[u8], open: usize) -> usize {
    let mut depth = 0;
    for (k, c) in b.iter().enumerate().skip(open) {
        match c {
            b'{' => depth += 1,
            b'}' => {
                depth -= 1;
                if depth == 0 {
                    return k;
                }
            }
            _ => {}
        }
    }
    b.len()
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn the_measure_skips_strings_comments_and_test_modules() {
    let src = r##"
/// A doc comment with a brace {
fn short() -> String {
    let s = "a { brace } and { another";
    let r = r#"raw { "# ;
    let c = '{';
    format!("{s}{r}{c}") // a } here
}

trait T { fn declared(&self); }

fn long<'a>(x: &'a [u8; 3]) -> usize {
    let mut n = 0;
    n += 1;
    n += x.len();
    n
}

#[cfg(test)]
mod tests {
    fn in_a_test() {}
}
"##;
    let found = functions(src);
    assert_eq!(found, vec![("short".to_string(), 3, 6), ("long".to_string(), 12, 6)]);
}

#[test]
fn no_library_function_is_over_100_lines() {
    let repo = common::repo();
    let mut files = Vec::new();
    for crate_dir in ["robot/src", "planner/src", "sim/src", "harness/src", "python/src"] {
        rust_files(&repo.join(crate_dir), &mut files);
    }
    let mut long = Vec::new();
    for path in &files {
        let text = std::fs::read_to_string(path).unwrap();
        for (name, line, lines) in functions(&text) {
            if lines > MAX_FUNCTION_LINES {
                long.push(format!(
                    "{}:{line} {name} ({lines} lines)",
                    path.strip_prefix(&repo).unwrap().display()
                ));
            }
        }
    }
    assert!(files.len() > 100, "the sources were found");
    assert!(long.is_empty(), "functions over {MAX_FUNCTION_LINES} lines:\n{}", long.join("\n"));
}

/// Issue 51: summary.json, a run's summary and the tuner's journal are read through their
/// types (`SweepSummary`, `RunSummary`, `JournalLine`), never by looking up keys in a JSON value.
#[test]
fn the_report_merge_and_tuner_read_summaries_through_their_type() {
    let repo = common::repo().join("harness/src");
    let mut files = Vec::new();
    for dir in ["report", "tune"] {
        rust_files(&repo.join(dir), &mut files);
    }
    files.push(repo.join("sweep/merge.rs"));
    // The Python package's run reads `harness run`'s summary through its type too.
    files.push(common::repo().join("python/src/run.rs"));
    let mut untyped = Vec::new();
    for path in &files {
        let text = std::fs::read_to_string(path).unwrap();
        let code = blank(&text);
        for pattern in ["Value = serde_json::from", "from_str::<Value>", "from_str::<serde_json::Value>"] {
            if code.contains(pattern) {
                untyped.push(format!("{}: {pattern}", path.display()));
            }
        }
        for pattern in ["summary[\"", "summary.get(\"", "[\"metrics\"]", "and_then(Value::as_"] {
            if text.contains(pattern) {
                untyped.push(format!("{}: {pattern}", path.display()));
            }
        }
        // Keys looked up in a JSON value: `v["metrics"]`, `.get("runs")` on a Value.
        if code.contains("serde_json::Value") && code.contains(".as_object()") {
            untyped.push(format!("{}: reads a JSON object", path.display()));
        }
    }
    assert!(untyped.is_empty(), "summary.json read without its type:\n{}", untyped.join("\n"));
}

#[test]
fn clap_is_only_in_the_binary() {
    let root = common::repo().join("harness/src");
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    let library: Vec<String> = files
        .iter()
        .filter(|p| !p.ends_with("main.rs"))
        .filter(|p| blank(&std::fs::read_to_string(p).unwrap()).contains("clap::"))
        .map(|p| p.display().to_string())
        .collect();
    assert!(library.is_empty(), "the library names clap (parse the command line in main.rs): {library:?}");
}
