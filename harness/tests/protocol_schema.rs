//! Issue 34: `docs/protocol.schema.json` is the JSON Schema generated from the protocol's Rust
//! types (`harness::external::protocol::schema`), and every message of real runs (servo and
//! plan mode, a planner's error, the harness's `hello`, `state` with proximity pairs, `end`)
//! validates against it; a message the harness refuses (an unknown key, a null for a number)
//! does not.
//!
//! `PROTOCOL_SCHEMA_BLESS=1 cargo test --release -p harness --test protocol_schema` rewrites the
//! file after a change to the messages.

mod common;

use harness::external::protocol::schema;

fn schema_path() -> std::path::PathBuf {
    common::repo().join("docs/protocol.schema.json")
}

#[test]
fn the_checked_in_schema_is_the_generated_one() {
    let fresh = serde_json::to_string_pretty(&schema()).unwrap() + "\n";
    if std::env::var_os("PROTOCOL_SCHEMA_BLESS").is_some() {
        std::fs::write(schema_path(), &fresh).unwrap();
    }
    let stored = std::fs::read_to_string(schema_path()).unwrap_or_default();
    assert!(
        stored == fresh,
        "docs/protocol.schema.json is stale: PROTOCOL_SCHEMA_BLESS=1 cargo test --release -p harness --test protocol_schema"
    );
    let v = schema();
    for k in ["hello", "ready", "state", "command", "trajectory", "end", "error"] {
        assert!(v["$defs"][k].is_object(), "$defs.{k}");
    }
    assert_eq!(v["$schema"], "https://json-schema.org/draft/2020-12/schema");
}

/// The compiled schema and its root.
fn compiled() -> (boon::Schemas, boon::SchemaIndex) {
    let mut schemas = boon::Schemas::new();
    let mut compiler = boon::Compiler::new();
    compiler.add_resource("protocol.schema.json", schema()).unwrap();
    let index = compiler.compile("protocol.schema.json", &mut schemas).unwrap();
    (schemas, index)
}

fn run_recorded(dir: &std::path::Path, name: &str, fault: &str, layout: &str) -> Vec<serde_json::Value> {
    let recorder = common::repo().join("harness/tests/planners/recorder.py");
    let log = dir.join(format!("{name}.jsonl"));
    let table = format!(
        "[external.{name}]\ncommand = [\"python3\", \"{}\", \"{fault}\", \"{}\"]\nproximity_m = 0.3\n",
        recorder.display(),
        log.display()
    );
    let layouts = "[layouts.none]\n[[layouts.box.boxes]]\nname = \"post\"\ncentre_m = [0.30, 0.16, 0.30]\nsize_m = [0.06, 0.06, 0.30]\n";
    let scenario = common::cp7(dir, name, &format!("\"ext:{name}\""), layouts, &table);
    let record = common::run_kinematic(&scenario, &format!("ext:{name}"), layout);
    assert_eq!(record.error.is_none(), fault != "error", "{name}: {:?}", record.error);
    std::fs::read_to_string(&log).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect()
}

#[test]
fn every_message_of_real_runs_validates_against_the_schema() {
    let dir = common::scratch("protocol-schema", "runs");
    let (schemas, index) = compiled();
    let mut seen = std::collections::BTreeSet::new();
    for (name, fault, layout) in
        [("servo", "servo", "box"), ("plan", "plan", "none"), ("error", "error", "none")]
    {
        let messages = run_recorded(&dir, name, fault, layout);
        assert!(messages.len() >= 4, "{name}: {} messages", messages.len());
        for m in &messages {
            let kind = m["type"].as_str().unwrap().to_string();
            if let Err(e) = schemas.validate(m, index) {
                panic!("{name}: a `{kind}` message does not validate: {e:#}\n{m}");
            }
            if kind == "state" && !m["proximity"].as_array().unwrap().is_empty() {
                seen.insert("state with proximity".to_string());
            }
            seen.insert(kind);
        }
    }
    for k in ["hello", "ready", "state", "state with proximity", "command", "trajectory", "end", "error"] {
        assert!(seen.contains(k), "no `{k}` message was seen: {seen:?}");
    }
    // What the harness refuses, the schema refuses too.
    let refused = [
        serde_json::json!({"type": "command", "qdot_rad_s": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], "psi_target_rad": 0.3}),
        serde_json::json!({"type": "command", "qdot_rad_s": [0.0, null, 0.0, 0.0, 0.0, 0.0, 0.0]}),
        serde_json::json!({"type": "ready", "name": "x", "mode": "sometimes"}),
        serde_json::json!({"type": "hullo"}),
    ];
    for m in &refused {
        assert!(schemas.validate(m, index).is_err(), "the schema takes {m}");
    }
}

#[test]
fn hello_says_the_path_and_keeps_version_1_on_the_circle() {
    let dir = common::scratch("protocol-schema", "paths");
    let (schemas, index) = compiled();
    // The circle: version 1, every version-1 field a number.
    let circle = run_recorded(&dir, "circle", "servo", "none");
    let hello = &circle[0];
    assert_eq!(hello["protocol"], 1);
    assert_eq!(hello["task"]["path"], "circle");
    assert!(hello["task"]["radius_m"].is_f64() && hello["task"]["normal"].is_array());
    // A line: version 2, the circle's own fields null, the path and its length said.
    let recorder = common::repo().join("harness/tests/planners/recorder.py");
    let log = dir.join("line.jsonl");
    let text = format!(
        "name = \"line\"\n[robot]\nurdf = \"{}\"\n[task]\npath = \"line\"\nfrom_m = [0.55, 0.1, 0.35]\nto_m = [0.55, -0.1, 0.35]\nspeed_m_s = 0.05\naccel_m_s2 = 0.2\n[layouts.none]\n[sweep]\nmethods = [\"ext:line\"]\nmodes = [\"kinematic\"]\n[external.line]\ncommand = [\"python3\", \"{}\", \"servo\", \"{}\"]\n",
        common::repo().join("scenarios/robots/cp7.urdf").display(),
        recorder.display(),
        log.display()
    );
    let scenario = dir.join("line.toml");
    std::fs::write(&scenario, text).unwrap();
    let record = common::run_kinematic(&scenario, "ext:line", "none");
    assert!(record.error.is_none(), "{:?}", record.error);
    let messages: Vec<serde_json::Value> =
        std::fs::read_to_string(&log).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let hello = &messages[0];
    assert_eq!(hello["protocol"], 2);
    assert_eq!(hello["task"]["path"], "line");
    assert!((hello["task"]["length_m"].as_f64().unwrap() - 0.2).abs() < 1e-12);
    assert!(hello["task"]["radius_m"].is_null() && hello["task"]["normal"].is_null());
    assert_eq!(hello["task"]["tool_axis"], "fixed");
    for m in &messages {
        if let Err(e) = schemas.validate(m, index) {
            panic!("a `{}` message does not validate: {e:#}\n{m}", m["type"]);
        }
    }
}
