//! Issue 51: the methods' tunables are declared once (`planner::methods::settings`, one table
//! that generates `MethodSettings` and `DESCRIPTORS`), and every consumer reads that table. The
//! proof that one entry suffices: for every entry, without naming any key here, the scenario's
//! `[method]` schema accepts it (a list where the table allows one, refused where it does not),
//! the sweep's axes label the runs by it (Table 5's labels), runs.csv has its column, each
//! method the table names reads it and Python's `Scenario.tunables` describes it with its
//! default; and the docs' table is the generated one.
//!
//! `TUNABLES_TABLE_BLESS=1 cargo test --release -p harness --test tunables_table` rewrites the
//! table in docs/outputs.md after a change to the entries.

mod common;

use harness::scenario::axes::method_settings_axis_of;
use harness::scenario::method_section::MethodSection;
use planner::methods::settings::{DESCRIPTORS, markdown_table};
use planner::methods::{MethodKind, TunableKind, TunableValue};

/// A second value of the entry's kind, other than its default.
fn other_value(kind: TunableKind, default: &TunableValue) -> TunableValue {
    match (kind, default) {
        (TunableKind::Real, TunableValue::Real(v)) => TunableValue::Real(v * 0.5 + 0.001),
        (TunableKind::Integer, TunableValue::Integer(v)) => {
            TunableValue::Integer(if *v == 5 { 7 } else { v + 1 })
        }
        (TunableKind::Bool, TunableValue::Bool(v)) => TunableValue::Bool(!v),
        (TunableKind::Choice(names), _) => TunableValue::Choice(names[1].to_string()),
        _ => panic!("a default of another kind: {default:?}"),
    }
}

#[test]
fn every_entry_of_the_table_reaches_every_consumer() {
    let columns = harness::report::tables::runs_columns();
    for d in DESCRIPTORS {
        let default = d.default_value();
        let other = other_value(d.kind, &default);
        // The schema takes one value; the axes label the runs by a list.
        let one: MethodSection = toml::from_str(&format!("{} = {default}", d.key)).unwrap();
        assert_eq!(one.values(d.key), Some(&[default.clone()][..]), "{}", d.key);
        let list = format!("{} = [{default}, {other}]", d.key);
        match toml::from_str::<MethodSection>(&list) {
            Ok(section) => {
                assert!(d.axis, "{}: a list was taken for a key that is not an axis", d.key);
                let labels: Vec<String> =
                    method_settings_axis_of(&section).iter().map(|(v, _)| v.label()).collect();
                assert_eq!(
                    labels,
                    vec![format!("{}={}", d.key, default.label()), format!("{}={}", d.key, other.label())],
                    "{}",
                    d.key
                );
                let settings = method_settings_axis_of(&section)[1].1;
                assert_eq!(settings.get(d.key), Some(other.clone()), "{}: the axis sets the field", d.key);
            }
            Err(e) => assert!(!d.axis, "{}: a list was refused: {e}", d.key),
        }
        assert!(columns.contains(&d.key), "runs.csv has no column {}", d.key);
        for m in MethodKind::ALL {
            assert_eq!(m.reads(d.key), d.read_by(m.name()), "{m} and {}", d.key);
            if d.read_by(m.name()) {
                let info =
                    harness::commands::run::tunable_info(m, &planner::methods::MethodSettings::default());
                assert_eq!(info[d.key]["default"], serde_json::json!(default), "Python's {m} {}", d.key);
                assert_eq!(info[d.key]["unit"], d.unit(), "Python's {m} {}", d.key);
            }
        }
    }
}

#[test]
fn the_docs_table_is_the_generated_one() {
    let path = common::repo().join("docs/outputs.md");
    let text = std::fs::read_to_string(&path).unwrap();
    let (begin, end) = ("<!-- tunables -->\n", "<!-- /tunables -->");
    let a = text.find(begin).expect("docs/outputs.md has <!-- tunables -->") + begin.len();
    let b = text[a..].find(end).expect("docs/outputs.md has <!-- /tunables -->") + a;
    let fresh = markdown_table();
    if std::env::var_os("TUNABLES_TABLE_BLESS").is_some() {
        std::fs::write(&path, format!("{}{fresh}{}", &text[..a], &text[b..])).unwrap();
        return;
    }
    assert!(
        text[a..b] == fresh,
        "docs/outputs.md's tunables table is stale: TUNABLES_TABLE_BLESS=1 cargo test --release -p harness --test tunables_table"
    );
}
