//! `harness check` and `harness bless`: a sweep's tables against the golden ones (DESIGN 6.3).
//!
//! `bless` copies [`GOLDEN_FILES`] and `check` compares every one of them (`pieces.csv` piece
//! by piece, where the sweep has paths other than the circle): `runs.csv` run by
//! run (a missing or an extra run is one line), `segments.csv` segment by segment of the runs
//! both sweeps have, `table5.csv` row by row
//! (an edited golden Table 5 is caught), `stats.csv` family by family. The report is text for
//! people and, on request, JSON or JUnit XML for CI ([`Report::json`], [`Report::junit`]).
//! Neither command has a default golden folder: it is given, so that a `bless` typed in the
//! wrong directory cannot overwrite the project's golden tables by accident.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::run::summary::RunStatus;
use anyhow::{Context, bail};

/// Tolerances of [`check`].
#[derive(Clone, Copy, Debug)]
pub struct Tolerance {
    /// Allowed relative growth of an error column (default 0.05).
    pub rel: f64,
    /// Allowed absolute growth of an error column [mm] (default 0.001).
    pub abs_mm: f64,
}

impl Default for Tolerance {
    fn default() -> Self {
        Self { rel: 0.05, abs_mm: 0.001 }
    }
}

impl Tolerance {
    fn limit(&self, golden: f64) -> f64 {
        golden * (1.0 + self.rel) + self.abs_mm
    }
}

/// Files `bless` copies and `check` compares.
pub const GOLDEN_FILES: [&str; 5] = ["runs.csv", "segments.csv", "pieces.csv", "table5.csv", "stats.csv"];

type Row = BTreeMap<String, String>;

fn read_rows(path: &Path) -> anyhow::Result<Vec<Row>> {
    let text = robot::files::read_text(path, robot::files::TEXT_LIMIT)
        .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let headers = r.headers().with_context(|| format!("{}: malformed header", path.display()))?.clone();
    let mut out = Vec::new();
    for rec in r.records() {
        let rec = rec.with_context(|| format!("{}: malformed row", path.display()))?;
        out.push(headers.iter().zip(rec.iter()).map(|(h, v)| (h.to_string(), v.to_string())).collect());
    }
    Ok(out)
}

fn join_key(row: &Row, columns: &[&str]) -> String {
    columns.iter().map(|k| row.get(*k).cloned().unwrap_or_default()).collect::<Vec<_>>().join(" / ")
}

/// Identity of a run in `runs.csv`.
const RUN_KEY: [&str; 7] = ["scenario", "layout", "method", "variant", "mode", "plant", "step_period_s"];
/// Identity of a row of `segments.csv`: the run's id (which hashes its scenario file and key)
/// and the segment.
const SEGMENT_KEY: [&str; 2] = ["run_id", "segment"];
/// Identity of a row of `pieces.csv`: the run's id and the piece of its path.
const PIECE_KEY: [&str; 2] = ["run_id", "piece"];
/// Identity of a row of `table5.csv`.
const TABLE5_KEY: [&str; 5] = ["scenario", "layout", "step_period_s", "method", "plant"];
/// Identity of a row of `stats.csv`.
const STATS_KEY: [&str; 5] = ["scenario", "family", "plant", "step_period_s", "method"];

/// One thing that got worse, or went missing.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// The file it was found in (`runs.csv`, `table5.csv`, `stats.csv`).
    pub file: &'static str,
    /// The row (run, table row or family), with its segment where it has one.
    pub row: String,
    /// The column, or `run` / `row` / `file` for a missing or extra one.
    pub column: String,
    /// The golden value.
    pub golden: String,
    /// The new value.
    pub new: String,
    /// What would have passed.
    pub allowed: String,
}

/// The outcome of [`check`].
#[derive(Clone, Debug)]
pub struct Report {
    /// The golden folder.
    pub golden: PathBuf,
    /// The sweep folder checked.
    pub out: PathBuf,
    /// Tolerances used.
    pub tolerance: Tolerance,
    /// Items compared per file: runs of `runs.csv`, rows of `table5.csv` and `stats.csv`.
    pub compared: Vec<(&'static str, Vec<String>)>,
    /// What failed, in file order.
    pub problems: Vec<Problem>,
}

fn num(r: &Row, c: &str) -> Option<f64> {
    r.get(c).and_then(|v| v.parse::<f64>().ok())
}

/// Compares the sweep in `out` with the golden tables in `golden`: every file of
/// [`GOLDEN_FILES`] that the golden folder has (a golden file the sweep lacks is a problem).
/// Fails when an error column grows beyond `rel * golden + abs_mm`, a run or row that passed
/// now fails or is flagged, a contact appears, the ranking of the methods (by the largest
/// error) changes within a table, a run or row is missing or extra, or a family's median or
/// 90th-percentile error grows, its success rate drops or contacts appear.
///
/// # Errors
/// A golden folder without `runs.csv`, or unreadable files.
pub fn check(out: &Path, golden: &Path, tol: Tolerance) -> anyhow::Result<Report> {
    // Present but not a file (a FIFO, a directory): read, and refused with what it is.
    if !golden.join("runs.csv").exists() {
        bail!(
            "{} has no runs.csv: not a golden folder (make one with `harness bless OUT --golden DIR`)",
            golden.display()
        );
    }
    if !out.join("runs.csv").exists() {
        bail!(
            "{} has no runs.csv: not a sweep output folder (run `harness sweep ... --out {}` first)",
            out.display(),
            out.display()
        );
    }
    let mut report = Report {
        golden: golden.to_owned(),
        out: out.to_owned(),
        tolerance: tol,
        compared: Vec::new(),
        problems: Vec::new(),
    };
    for file in GOLDEN_FILES {
        if !golden.join(file).exists() {
            continue;
        }
        if !out.join(file).exists() {
            report.problems.push(Problem {
                file,
                row: String::new(),
                column: "file".into(),
                golden: "present".into(),
                new: "missing".into(),
                allowed: "-".into(),
            });
            continue;
        }
        let old = read_rows(&golden.join(file))?;
        let new = read_rows(&out.join(file))?;
        // A golden table of no rows (an unbalanced quote reads the rest as one cell) would
        // compare nothing and pass.
        if old.is_empty() && (file == "runs.csv" || file == "table5.csv") {
            report.problems.push(Problem {
                file,
                row: String::new(),
                column: "rows".into(),
                golden: "none".into(),
                new: format!("{}", new.len()),
                allowed: "a golden table with rows: bless again".into(),
            });
            continue;
        }
        if file == "runs.csv" && old.first().is_some_and(|r| r.contains_key("segment")) {
            bail!(
                "{}: golden runs.csv has a row per segment (written by an older harness, before segments.csv); bless it again with `harness bless OUT --golden {}`",
                golden.join(file).display(),
                golden.display()
            );
        }
        let compared = match file {
            "runs.csv" => check_runs(&old, &new, tol, &mut report.problems),
            "segments.csv" => check_parts(Parts::SEGMENTS, &old, &new, tol, &mut report.problems),
            "pieces.csv" => check_parts(Parts::PIECES, &old, &new, tol, &mut report.problems),
            "table5.csv" => check_table5(&old, &new, tol, &mut report.problems),
            _ => check_stats(&old, &new, tol, &mut report.problems),
        };
        report.compared.push((file, compared));
    }
    Ok(report)
}

/// Missing and extra items of one file, one problem each; returns the golden keys.
fn presence(
    file: &'static str,
    what: &str,
    old: &BTreeMap<String, Vec<&Row>>,
    new: &BTreeMap<String, Vec<&Row>>,
    problems: &mut Vec<Problem>,
) {
    for k in old.keys().filter(|k| !new.contains_key(*k)) {
        problems.push(Problem {
            file,
            row: k.clone(),
            column: what.into(),
            golden: "present".into(),
            new: "missing".into(),
            allowed: "-".into(),
        });
    }
    for k in new.keys().filter(|k| !old.contains_key(*k)) {
        problems.push(Problem {
            file,
            row: k.clone(),
            column: what.into(),
            golden: "absent".into(),
            new: "extra".into(),
            allowed: "bless to accept".into(),
        });
    }
    // A key twice: only one of its rows would be compared.
    for (side, rows) in [("golden", old), ("new", new)] {
        for (k, v) in rows.iter().filter(|(_, v)| v.len() > 1) {
            problems.push(Problem {
                file,
                row: k.clone(),
                column: what.into(),
                golden: if side == "golden" { format!("{} rows", v.len()) } else { "1 row".into() },
                new: if side == "new" { format!("{} rows", v.len()) } else { "-".into() },
                allowed: "one row per key".into(),
            });
        }
    }
}

fn grouped<'a>(rows: impl IntoIterator<Item = &'a Row>, key: &[&str]) -> BTreeMap<String, Vec<&'a Row>> {
    let mut map: BTreeMap<String, Vec<&Row>> = BTreeMap::new();
    for r in rows {
        map.entry(join_key(r, key)).or_default().push(r);
    }
    map
}

fn grew(
    file: &'static str,
    row: &str,
    col: &str,
    a: f64,
    b: f64,
    tol: Tolerance,
    problems: &mut Vec<Problem>,
) {
    let limit = tol.limit(a);
    if b > limit {
        problems.push(Problem {
            file,
            row: row.to_string(),
            column: col.into(),
            golden: format!("{a:.6}"),
            new: format!("{b:.6}"),
            allowed: format!("<= {limit:.6}"),
        });
    }
}

/// Compares `col` of the golden row `g` with the new row `n`: a growth past the tolerance is a
/// problem, and so is every way the comparison could silently not happen: the column gone from
/// the new file, a new cell that is empty or not a finite number where the golden one is, a
/// golden cell that is not a number. A golden file without the column (written before it
/// existed) and an empty golden cell (a failed run's) compare nothing.
fn compared(
    file: &'static str,
    row: &str,
    col: &str,
    g: &Row,
    n: &Row,
    tol: Tolerance,
    problems: &mut Vec<Problem>,
) {
    let Some(golden) = g.get(col).map(|v| v.trim()).filter(|v| !v.is_empty()) else { return };
    let problem = |golden: String, new: String, allowed: &str| Problem {
        file,
        row: row.to_string(),
        column: col.into(),
        golden,
        new,
        allowed: allowed.into(),
    };
    let finite = |v: &str| v.parse::<f64>().ok().filter(|x| x.is_finite());
    let Some(a) = finite(golden) else {
        problems.push(problem(golden.to_string(), "-".into(), "a golden number: bless again"));
        return;
    };
    match n.get(col).map(|v| v.trim()) {
        None => problems.push(problem(format!("{a:.6}"), "column missing".into(), "the column")),
        Some(v) => match finite(v) {
            Some(b) => grew(file, row, col, a, b, tol, problems),
            None => problems.push(problem(
                format!("{a:.6}"),
                if v.is_empty() { "empty".into() } else { v.to_string() },
                "a finite number",
            )),
        },
    }
}

/// A contact where the golden row had none.
fn new_contacts(file: &'static str, row: &str, g: &Row, n: &Row, problems: &mut Vec<Problem>) {
    if num(g, "contacts") == Some(0.0) && num(n, "contacts").is_some_and(|c| c > 0.0) {
        problems.push(Problem {
            file,
            row: row.to_string(),
            column: "contacts".into(),
            golden: "0".into(),
            new: n["contacts"].clone(),
            allowed: "0".into(),
        });
    }
}

/// `ok` unless the run failed or was flagged (older golden files have no `status`: a run
/// without an error reads as `ok`).
fn run_status(r: &Row) -> RunStatus {
    match r.get("status").and_then(|s| RunStatus::of_cell(s)) {
        Some(s) => s,
        None if r.get("error").is_some_and(|e| !e.is_empty()) => RunStatus::Failed,
        None => RunStatus::Ok,
    }
}

/// The error columns compared run by run and segment by segment.
const ERROR_COLUMNS: [&str; 4] = ["err_max_mm", "err_max_after_start_mm", "err_rms_mm", "path_err_max_mm"];

fn check_runs(old: &[Row], new: &[Row], tol: Tolerance, problems: &mut Vec<Problem>) -> Vec<String> {
    let (old_runs, new_runs) = (grouped(old, &RUN_KEY), grouped(new, &RUN_KEY));
    presence("runs.csv", "run", &old_runs, &new_runs, problems);
    for (k, g) in &old_runs {
        let (Some(g), Some(n)) = (g.first(), new_runs.get(k).and_then(|n| n.first())) else { continue };
        let (gs, ns) = (run_status(g), run_status(n));
        if gs != RunStatus::Failed && ns != gs {
            let detail = if ns == RunStatus::Failed { n.get("error") } else { n.get("flags") };
            problems.push(Problem {
                file: "runs.csv",
                row: k.clone(),
                column: "status".into(),
                golden: gs.to_string(),
                new: format!("{ns}: {}", detail.cloned().unwrap_or_default()),
                allowed: "same".into(),
            });
            continue;
        }
        for col in ERROR_COLUMNS {
            compared("runs.csv", k, col, g, n, tol, problems);
        }
        new_contacts("runs.csv", k, g, n, problems);
    }
    ranking(old, new, tol, problems);
    old_runs.into_keys().collect()
}

/// The per-run parts a file holds row by row: teaching segments (`segments.csv`) or the
/// pieces of a path other than the circle (`pieces.csv`).
#[derive(Clone, Copy)]
struct Parts {
    file: &'static str,
    what: &'static str,
    key: &'static [&'static str; 2],
}

impl Parts {
    const SEGMENTS: Parts = Parts { file: "segments.csv", what: "segment", key: &SEGMENT_KEY };
    const PIECES: Parts = Parts { file: "pieces.csv", what: "piece", key: &PIECE_KEY };
}

/// Part by part (segment or piece): an error that grew, or a contact that appeared. A part
/// missing or extra is reported only where its run is in both sweeps (a missing run is one
/// line, in runs.csv); a run that now fails has no parts and is reported there too.
fn check_parts(
    parts: Parts,
    old: &[Row],
    new: &[Row],
    tol: Tolerance,
    problems: &mut Vec<Problem>,
) -> Vec<String> {
    let (old_rows, new_rows) = (grouped(old, parts.key), grouped(new, parts.key));
    let ids = |rows: &[Row]| -> std::collections::BTreeSet<String> {
        rows.iter().map(|r| r.get("run_id").cloned().unwrap_or_default()).collect()
    };
    let (old_ids, new_ids) = (ids(old), ids(new));
    let shared = |r: &&Row| r.get("run_id").is_some_and(|id| old_ids.contains(id) && new_ids.contains(id));
    let (old_both, new_both) =
        (grouped(old.iter().filter(shared), parts.key), grouped(new.iter().filter(shared), parts.key));
    presence(parts.file, parts.what, &old_both, &new_both, problems);
    for (k, g) in &old_rows {
        let (Some(g), Some(n)) = (g.first(), new_rows.get(k).and_then(|n| n.first())) else { continue };
        let kind = g.get("kind").map_or_else(String::new, |k| format!(" ({k})"));
        let label = format!(
            "{} / {} / {} / T={} / {} {}{kind}",
            g.get("scenario").cloned().unwrap_or_default(),
            g.get("layout").cloned().unwrap_or_default(),
            g.get("method_label").cloned().unwrap_or_default(),
            g.get("step_period_s").cloned().unwrap_or_default(),
            parts.what,
            g.get(parts.what).cloned().unwrap_or_default(),
        );
        for col in ERROR_COLUMNS {
            compared(parts.file, &label, col, g, n, tol, problems);
        }
        new_contacts(parts.file, &label, g, n, problems);
    }
    old_rows.into_keys().collect()
}

/// The order of the methods by the largest error within each table (scenario, layout,
/// plant), on the whole-run rows; near-ties within the tolerance do not count.
fn ranking(old: &[Row], new: &[Row], tol: Tolerance, problems: &mut Vec<Problem>) {
    let order = |rows: &[Row]| {
        let mut tables: BTreeMap<String, Vec<(f64, String)>> = BTreeMap::new();
        for r in rows {
            let table = join_key(r, &["scenario", "layout", "plant"]);
            let label = format!(
                "{} {}",
                r.get("method").cloned().unwrap_or_default(),
                r.get("variant").cloned().unwrap_or_default()
            )
            .trim()
            .to_string();
            let label = format!("{label} T={}", r.get("step_period_s").cloned().unwrap_or_default());
            tables.entry(table).or_default().push((num(r, "err_max_mm").unwrap_or(f64::INFINITY), label));
        }
        for v in tables.values_mut() {
            v.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
        }
        tables
    };
    let (ro, rn) = (order(old), order(new));
    for (table, golden_order) in &ro {
        let Some(new_order) = rn.get(table) else { continue };
        let names = |v: &Vec<(f64, String)>| v.iter().map(|x| x.1.clone()).collect::<Vec<_>>();
        let (a, b) = (names(golden_order), names(new_order));
        let tied = |v: &Vec<(f64, String)>, i: usize| v[i + 1].0 <= tol.limit(v[i].0);
        let differs = a.len() == b.len()
            && a.iter().zip(&b).enumerate().any(|(i, (x, y))| {
                x != y
                    && !(i + 1 < golden_order.len() && tied(golden_order, i))
                    && !(i > 0 && tied(golden_order, i - 1))
            });
        if differs {
            problems.push(Problem {
                file: "runs.csv",
                row: table.clone(),
                column: "ranking".into(),
                golden: a.join(" < "),
                new: b.join(" < "),
                allowed: "same order".into(),
            });
        }
    }
}

fn check_table5(old: &[Row], new: &[Row], tol: Tolerance, problems: &mut Vec<Problem>) -> Vec<String> {
    let (old_rows, new_rows) = (grouped(old, &TABLE5_KEY), grouped(new, &TABLE5_KEY));
    presence("table5.csv", "row", &old_rows, &new_rows, problems);
    for (k, g) in &old_rows {
        let (Some(g), Some(n)) = (g.first(), new_rows.get(k).and_then(|n| n.first())) else { continue };
        let status = |r: &Row| r.get("status").and_then(|s| RunStatus::of_cell(s));
        let (gs, ns) = (status(g), status(n));
        if gs != Some(RunStatus::Failed) && ns != gs {
            problems.push(Problem {
                file: "table5.csv",
                row: k.clone(),
                column: "status".into(),
                golden: gs.map(|s| s.to_string()).unwrap_or_default(),
                new: n.get("status").cloned().unwrap_or_default(),
                allowed: "same".into(),
            });
            continue;
        }
        for col in g.keys() {
            let is_error = col.starts_with("seg") && col.ends_with("_err_max_mm")
                || ["err_max_mm", "err_max_after_start_mm", "err_mean_mm"].contains(&col.as_str());
            if is_error {
                compared("table5.csv", k, col, g, n, tol, problems);
            }
        }
        new_contacts("table5.csv", k, g, n, problems);
    }
    old_rows.into_keys().collect()
}

fn check_stats(old: &[Row], new: &[Row], tol: Tolerance, problems: &mut Vec<Problem>) -> Vec<String> {
    let (old_rows, new_rows) = (grouped(old, &STATS_KEY), grouped(new, &STATS_KEY));
    presence("stats.csv", "row", &old_rows, &new_rows, problems);
    for (k, g) in &old_rows {
        let (Some(g), Some(n)) = (g.first(), new_rows.get(k).and_then(|n| n.first())) else { continue };
        for col in ["err_max_median_mm", "err_max_p90_mm"] {
            compared("stats.csv", k, col, g, n, tol, problems);
        }
        if let (Some(a), Some(b)) = (num(g, "success_rate"), num(n, "success_rate"))
            && b < a - 1e-9
        {
            problems.push(Problem {
                file: "stats.csv",
                row: k.clone(),
                column: "success_rate".into(),
                golden: format!("{a}"),
                new: format!("{b}"),
                allowed: format!(">= {a}"),
            });
        }
        new_contacts("stats.csv", k, g, n, problems);
    }
    old_rows.into_keys().collect()
}

/// Copies the sweep's tables in `out` ([`GOLDEN_FILES`]; `stats.csv` when the sweep has
/// families) over the golden ones in `golden`, removing a golden file the sweep no longer
/// writes, so that the golden folder is exactly what `check` will compare.
///
/// # Errors
/// A folder that is not a finished sweep, or I/O errors.
pub fn bless(out: &Path, golden: &Path) -> anyhow::Result<Vec<String>> {
    if !out.join("manifest.json").is_file() || !out.join("runs.csv").is_file() {
        bail!(
            "{} is not a finished sweep (no manifest.json and runs.csv): run `harness sweep` first",
            out.display()
        );
    }
    if same_folder(out, golden) {
        bail!("--golden {} is the sweep's own folder", golden.display());
    }
    std::fs::create_dir_all(golden).with_context(|| format!("cannot create {}", golden.display()))?;
    let mut copied = Vec::new();
    for f in GOLDEN_FILES {
        let (from, to) = (out.join(f), golden.join(f));
        if !from.exists() {
            if f == "runs.csv" || f == "table5.csv" {
                bail!("{} has no {f}: run `harness sweep` first", out.display());
            }
            if to.exists() {
                std::fs::remove_file(&to).with_context(|| format!("cannot remove {}", to.display()))?;
            }
            continue;
        }
        std::fs::copy(&from, &to)
            .with_context(|| format!("cannot copy {} to {}", from.display(), golden.display()))?;
        copied.push(to.display().to_string());
    }
    Ok(copied)
}

fn same_folder(a: &Path, b: &Path) -> bool {
    matches!((std::fs::canonicalize(a), std::fs::canonicalize(b)), (Ok(a), Ok(b)) if a == b)
}
