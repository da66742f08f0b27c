//! Issue 51: a sweep's `summary.json` is one serde type (`harness::sweep::summary_file`). The
//! file a sweep writes reads back into it and writes out again byte for byte (no key is lost
//! or added by the type), and its schema, every key path with the kinds of value it holds, is
//! pinned in `harness/tests/golden/summary_schema.txt`, so that a change to the file's form is
//! a change a reviewer sees.
//!
//! `SUMMARY_SCHEMA_BLESS=1 cargo test --release -p harness --test summary_schema` rewrites the
//! golden file after an intended change.

mod common;

use std::collections::{BTreeMap, BTreeSet};

use harness::sweep::summary_file::SweepSummary;
use serde_json::Value;

/// Every key path of `v` (`runs[].metrics.err_max_mm`) with the kinds of value found there.
fn paths(v: &Value, at: String, out: &mut BTreeMap<String, BTreeSet<&'static str>>) {
    let kind = match v {
        Value::Null => "null",
        Value::Bool(_) => "bool",
        Value::Number(_) => "number",
        Value::String(_) => "string",
        Value::Array(_) => "array",
        Value::Object(_) => "object",
    };
    out.entry(at.clone()).or_default().insert(kind);
    match v {
        Value::Array(items) => items.iter().for_each(|x| paths(x, format!("{at}[]"), out)),
        // The timings are keyed by run id: one path for all of them.
        Value::Object(map) if at.ends_with(".timings") => {
            map.values().for_each(|x| paths(x, format!("{at}.<run id>"), out));
        }
        Value::Object(map) => map.iter().for_each(|(k, x)| paths(x, format!("{at}.{k}"), out)),
        _ => {}
    }
}

#[test]
fn a_sweeps_summary_reads_into_its_type_and_back_byte_for_byte_and_keeps_its_schema() {
    let dir = common::scratch("summary-schema", "sweep");
    // Two methods, one of them over a list (a varying setting and the tunables' effect), and a
    // method with a safety distance; kinematic to be quick.
    common::cp7(
        &dir,
        "schema",
        r#""cp", "cp-opt""#,
        "[layouts.none]",
        "[method]\ncompensation_gain = [0.5, 1.0]\n",
    );
    let out = dir.join("out");
    let (code, _, err) =
        common::harness(&["sweep", dir.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 0, "{err}");
    let bytes = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let summary = SweepSummary::read(&out).unwrap();
    assert_eq!(summary.runs.len(), 4, "cp and cp-opt (both read the gain) at each gain");
    assert!(summary.runs.iter().any(|r| r.variant.get("compensation_gain") == Some("0.5")));
    assert_eq!(summary.to_json().unwrap(), bytes, "the type writes back what the sweep wrote");

    let mut found = BTreeMap::new();
    paths(&serde_json::from_str(&bytes).unwrap(), String::new(), &mut found);
    let fresh: String = found
        .iter()
        .map(|(p, kinds)| {
            format!(
                "{} {}\n",
                if p.is_empty() { "." } else { p },
                kinds.iter().copied().collect::<Vec<_>>().join("|")
            )
        })
        .collect();
    let golden = common::repo().join("harness/tests/golden/summary_schema.txt");
    if std::env::var_os("SUMMARY_SCHEMA_BLESS").is_some() {
        std::fs::write(&golden, &fresh).unwrap();
    }
    let stored = std::fs::read_to_string(&golden).unwrap_or_default();
    assert!(
        stored == fresh,
        "summary.json's schema changed; if intended: SUMMARY_SCHEMA_BLESS=1 cargo test --release -p harness --test summary_schema\n{}",
        diff(&stored, &fresh)
    );
}

/// The lines only one of the two texts has.
fn diff(old: &str, new: &str) -> String {
    let a: BTreeSet<&str> = old.lines().collect();
    let b: BTreeSet<&str> = new.lines().collect();
    let gone = a.difference(&b).map(|l| format!("- {l}"));
    let added = b.difference(&a).map(|l| format!("+ {l}"));
    gone.chain(added).collect::<Vec<_>>().join("\n")
}
