//! What `harness check` prints and writes: the report for people, as JSON and as JUnit XML
//! for CI. The comparison itself is `check`'s; this file only formats its [`Report`].

use std::fmt::Write as _;

use serde_json::{Value, json};

use super::check::{Problem, Report};
use super::style::esc;

impl Report {
    /// Whether nothing got worse and nothing is missing or extra.
    pub fn passed(&self) -> bool {
        self.problems.is_empty()
    }

    /// The report for people: one line when it passed, else a header and one aligned line per
    /// problem.
    pub fn text(&self) -> String {
        let mut report = String::new();
        let counts: Vec<String> =
            self.compared.iter().map(|(f, rows)| format!("{} {}", rows.len(), noun(f))).collect();
        if self.passed() {
            let _ = writeln!(
                report,
                "check passed: {} within {:.1}% + {} mm of {}",
                counts.join(", "),
                self.tolerance.rel * 100.0,
                self.tolerance.abs_mm,
                self.golden.display()
            );
            return report;
        }
        let _ = writeln!(
            report,
            "check FAILED against {} ({} problem{}; compared {}):",
            self.golden.display(),
            self.problems.len(),
            if self.problems.len() == 1 { "" } else { "s" },
            counts.join(", ")
        );
        let cells = |p: &Problem| {
            [
                p.file.to_string(),
                p.row.clone(),
                p.column.clone(),
                p.golden.clone(),
                p.new.clone(),
                p.allowed.clone(),
            ]
        };
        let header = ["file", "row", "column", "golden", "new", "allowed"];
        let widths: Vec<usize> = (0..6)
            .map(|i| self.problems.iter().map(|p| cells(p)[i].len()).max().unwrap_or(0).max(header[i].len()))
            .collect();
        let line = |c: [String; 6]| {
            c.iter()
                .zip(&widths)
                .map(|(c, w)| format!("{c:<w$}"))
                .collect::<Vec<_>>()
                .join("  ")
                .trim_end()
                .to_string()
        };
        let _ = writeln!(report, "{}", line(header.map(String::from)));
        for p in &self.problems {
            let _ = writeln!(report, "{}", line(cells(p)));
        }
        report
    }

    /// The report as JSON: `passed`, the folders, tolerances, what was compared and every
    /// problem with its file, row, column, golden, new and allowed values.
    pub fn json(&self) -> Value {
        json!({
            "passed": self.passed(),
            "golden": self.golden,
            "out": self.out,
            "tolerance": { "rel": self.tolerance.rel, "abs_mm": self.tolerance.abs_mm },
            "compared": self.compared.iter().map(|(f, rows)| (f.to_string(), json!(rows.len()))).collect::<serde_json::Map<_, _>>(),
            "problems": self.problems.iter().map(|p| json!({
                "file": p.file, "row": p.row, "column": p.column,
                "golden": p.golden, "new": p.new, "allowed": p.allowed,
            })).collect::<Vec<_>>(),
        })
    }

    /// The report as JUnit XML: one test suite per file, one test case per compared run or
    /// row, failed with its problems (CI systems show these as test results).
    pub fn junit(&self) -> String {
        let mut xml = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
        let total: usize = self.compared.iter().map(|(_, r)| r.len()).sum::<usize>()
            + self.problems.iter().filter(|p| p.row.is_empty()).count();
        let failed_cases = |file: &str, rows: &[String]| {
            rows.iter()
                .filter(|r| self.problems.iter().any(|p| p.file == file && row_of(&p.row) == r.as_str()))
                .count()
        };
        let failures: usize = self.compared.iter().map(|(f, rows)| failed_cases(f, rows)).sum();
        let _ =
            writeln!(xml, "<testsuites name=\"harness check\" tests=\"{total}\" failures=\"{failures}\">");
        for (file, rows) in &self.compared {
            let _ = writeln!(
                xml,
                "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{}\">",
                esc(file),
                rows.len(),
                failed_cases(file, rows)
            );
            for r in rows {
                let mine: Vec<&Problem> = self
                    .problems
                    .iter()
                    .filter(|p| p.file == *file && row_of(&p.row) == r.as_str())
                    .collect();
                let _ = write!(xml, "    <testcase classname=\"{}\" name=\"{}\"", esc(file), esc(r));
                if mine.is_empty() {
                    xml.push_str("/>\n");
                    continue;
                }
                xml.push_str(">\n");
                for p in mine {
                    let _ = writeln!(
                        xml,
                        "      <failure message=\"{}: golden {}, new {}, allowed {}\"/>",
                        esc(&p.column),
                        esc(&p.golden),
                        esc(&p.new),
                        esc(&p.allowed)
                    );
                }
                xml.push_str("    </testcase>\n");
            }
            xml.push_str("  </testsuite>\n");
        }
        xml.push_str("</testsuites>\n");
        xml
    }
}

fn noun(file: &str) -> &'static str {
    match file {
        "runs.csv" => "runs (runs.csv)",
        "segments.csv" => "segments (segments.csv)",
        "pieces.csv" => "pieces (pieces.csv)",
        "table5.csv" => "Table 5 rows (table5.csv)",
        _ => "family rows (stats.csv)",
    }
}

/// The row a problem belongs to without its segment or piece (`... / segment 3`, `... /
/// piece 2 (blend)`), which groups a run's problems into one JUnit test case.
fn row_of(row: &str) -> &str {
    row.split_once(" / segment ").or_else(|| row.split_once(" / piece ")).map_or(row, |(r, _)| r)
}
