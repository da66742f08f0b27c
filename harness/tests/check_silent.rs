//! Issue 53 (the hostile trial): `harness check` passed where it compared nothing: a deleted
//! error column, a NaN or text cell, a duplicated row, a golden cell that is not a number, a
//! golden runs.csv of no rows. Each now fails, naming the file, the row and the column.

mod common;

use common::{cp7, harness, scratch};

fn edit(path: &std::path::Path, f: impl Fn(&mut Vec<Vec<String>>)) {
    let mut rows: Vec<Vec<String>> = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_path(path)
        .unwrap()
        .records()
        .map(|r| r.unwrap().iter().map(str::to_string).collect())
        .collect();
    f(&mut rows);
    let mut w = csv::Writer::from_path(path).unwrap();
    for r in rows {
        w.write_record(r).unwrap();
    }
    w.flush().unwrap();
}

fn column(rows: &[Vec<String>], name: &str) -> usize {
    rows[0].iter().position(|h| h == name).unwrap()
}

#[test]
fn a_check_that_would_compare_nothing_fails() {
    let dir = scratch("check_silent", "cases");
    let path = cp7(&dir, "sil", "\"cp\"", "[layouts.none]", "");
    let out = dir.join("out");
    let (code, _, err) =
        harness(&["sweep", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 0, "{err}");
    let golden = dir.join("golden");
    assert_eq!(harness(&["bless", out.to_str().unwrap(), "--golden", golden.to_str().unwrap()]).0, 0);
    type Case = (&'static str, bool, fn(&mut Vec<Vec<String>>), &'static str);
    let cases: [Case; 5] = [
        (
            "deleted column",
            false,
            |r| {
                let i = column(r, "err_max_mm");
                for row in r.iter_mut() {
                    row.remove(i);
                }
            },
            "column missing",
        ),
        (
            "NaN cell",
            false,
            |r| {
                let i = column(r, "err_max_mm");
                r[1][i] = "NaN".into();
            },
            "a finite number",
        ),
        (
            "duplicated row",
            false,
            |r| {
                let row = r[1].clone();
                r.insert(2, row);
            },
            "2 rows",
        ),
        (
            "golden text cell",
            true,
            |r| {
                let i = column(r, "err_rms_mm");
                r[1][i] = "fast".into();
            },
            "a golden number",
        ),
        ("golden of no rows", true, |r| r.truncate(1), "a golden table with rows"),
    ];
    for (name, in_golden, mutate, says) in cases {
        let (o, g) = (dir.join(format!("o-{name}")), dir.join(format!("g-{name}")));
        for (from, to) in [(&out, &o), (&golden, &g)] {
            std::fs::create_dir_all(to).unwrap();
            for f in ["runs.csv", "segments.csv", "table5.csv"] {
                std::fs::copy(from.join(f), to.join(f)).unwrap();
            }
        }
        edit(&(if in_golden { &g } else { &o }).join("runs.csv"), mutate);
        let (code, _, err) = harness(&["check", o.to_str().unwrap(), "--golden", g.to_str().unwrap()]);
        assert_eq!(code, 1, "{name}: {err}");
        assert!(err.contains("runs.csv") && err.contains(says), "{name}: {err}");
    }
}

/// Issue 53: a scenario named with a newline, or a layout named `=cmd`, went into every table
/// as it was (a row split for readers that ignore quotes, a formula for spreadsheets).
#[test]
fn names_that_would_break_a_row_or_run_as_a_formula_are_refused_where_written() {
    let dir = scratch("check_silent", "names");
    for (extra_name, layout, says) in [
        (
            "name = \"two\\nlines\"\n",
            "[layouts.none]",
            ":1: name: \"two\\nlines\" holds the control character",
        ),
        ("", "[layouts.\"=cmd\"]", "[layouts.=cmd]: \"=cmd\" starts with '='"),
        ("", "[layouts.\"@sum\"]", "starts with '@'"),
    ] {
        let path = cp7(&dir, "nm", "\"cp\"", layout, "");
        let text = std::fs::read_to_string(&path).unwrap();
        let text = if extra_name.is_empty() { text } else { text.replacen("name = \"nm\"\n", extra_name, 1) };
        std::fs::write(&path, text).unwrap();
        let out = dir.join("out");
        let (code, _, err) =
            harness(&["sweep", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
        assert_ne!(code, 0, "{layout}");
        assert!(err.contains(says), "{says}: {err}");
        assert!(err.lines().next().unwrap().contains(says), "the first line says it: {err}");
    }
}
