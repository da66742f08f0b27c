//! `harness check` and `harness bless`: a sweep's tables against the golden ones (DESIGN 6.3).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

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

/// Files compared and copied.
pub const GOLDEN_FILES: [&str; 3] = ["runs.csv", "table5.csv", "stats.csv"];

type Row = BTreeMap<String, String>;

fn read_rows(path: &Path) -> anyhow::Result<Vec<Row>> {
    let mut r = csv::Reader::from_path(path).with_context(|| format!("cannot read {}", path.display()))?;
    let headers = r.headers()?.clone();
    let mut out = Vec::new();
    for rec in r.records() {
        let rec = rec.with_context(|| format!("{}: malformed row", path.display()))?;
        out.push(headers.iter().zip(rec.iter()).map(|(h, v)| (h.to_string(), v.to_string())).collect());
    }
    Ok(out)
}

fn key(row: &Row) -> String {
    ["scenario", "layout", "method", "variant", "mode", "plant", "step_period_s", "segment"]
        .iter()
        .map(|k| row.get(*k).cloned().unwrap_or_default())
        .collect::<Vec<_>>()
        .join(" / ")
}

/// Compares `out/runs.csv` with `golden/runs.csv` (and `stats.csv` when the golden folder has
/// one). Returns the report and whether it passed. Fails when an error column grows beyond
/// `rel * golden + abs_mm`, a run that passed now fails or is missing, a contact appears, the
/// ranking of the methods (by the largest error) changes within a table, or a family's median
/// or 90th-percentile error grows, its success rate drops or contacts appear.
///
/// # Errors
/// Unreadable files.
pub fn check(out: &Path, golden: &Path, tol: Tolerance) -> anyhow::Result<(String, bool)> {
    let new: BTreeMap<String, Row> =
        read_rows(&out.join("runs.csv"))?.into_iter().map(|r| (key(&r), r)).collect();
    let old: BTreeMap<String, Row> =
        read_rows(&golden.join("runs.csv"))?.into_iter().map(|r| (key(&r), r)).collect();
    let mut problems: Vec<[String; 5]> = Vec::new();
    let num = |r: &Row, c: &str| r.get(c).and_then(|v| v.parse::<f64>().ok());
    for (k, g) in &old {
        let Some(n) = new.get(k) else {
            problems.push([k.clone(), "run".into(), "present".into(), "missing".into(), "-".into()]);
            continue;
        };
        if g.get("completed").is_some_and(|v| v == "true") && n.get("completed").is_none_or(|v| v != "true") {
            problems.push([
                k.clone(),
                "completed".into(),
                "true".into(),
                format!("false: {}", n.get("error").cloned().unwrap_or_default()),
                "-".into(),
            ]);
            continue;
        }
        for col in ["err_max_mm", "err_max_after_start_mm", "err_rms_mm", "path_err_max_mm"] {
            if let (Some(a), Some(b)) = (num(g, col), num(n, col)) {
                let limit = a * (1.0 + tol.rel) + tol.abs_mm;
                if b > limit {
                    problems.push([
                        k.clone(),
                        col.into(),
                        format!("{a:.6}"),
                        format!("{b:.6}"),
                        format!("<= {limit:.6}"),
                    ]);
                }
            }
        }
        if num(g, "contacts") == Some(0.0) && num(n, "contacts").is_some_and(|c| c > 0.0) {
            problems.push([k.clone(), "contacts".into(), "0".into(), n["contacts"].clone(), "0".into()]);
        }
    }
    // The family statistics, when the golden folder has them.
    if golden.join("stats.csv").exists() && !out.join("stats.csv").exists() {
        problems.push(["stats.csv".into(), "file".into(), "present".into(), "missing".into(), "-".into()]);
    } else if golden.join("stats.csv").exists() {
        let stats_key = |r: &Row| {
            ["scenario", "family", "plant", "step_period_s", "method"]
                .iter()
                .map(|k| r.get(*k).cloned().unwrap_or_default())
                .collect::<Vec<_>>()
                .join(" / ")
        };
        let new: BTreeMap<String, Row> =
            read_rows(&out.join("stats.csv"))?.into_iter().map(|r| (stats_key(&r), r)).collect();
        let old: BTreeMap<String, Row> =
            read_rows(&golden.join("stats.csv"))?.into_iter().map(|r| (stats_key(&r), r)).collect();
        for (k, g) in &old {
            let Some(n) = new.get(k) else {
                problems.push([
                    format!("stats {k}"),
                    "row".into(),
                    "present".into(),
                    "missing".into(),
                    "-".into(),
                ]);
                continue;
            };
            for col in ["err_max_median_mm", "err_max_p90_mm"] {
                if let (Some(a), Some(b)) = (num(g, col), num(n, col)) {
                    let limit = a * (1.0 + tol.rel) + tol.abs_mm;
                    if b > limit {
                        problems.push([
                            format!("stats {k}"),
                            col.into(),
                            format!("{a:.6}"),
                            format!("{b:.6}"),
                            format!("<= {limit:.6}"),
                        ]);
                    }
                }
            }
            if let (Some(a), Some(b)) = (num(g, "success_rate"), num(n, "success_rate"))
                && b < a - 1e-9
            {
                problems.push([
                    format!("stats {k}"),
                    "success_rate".into(),
                    format!("{a}"),
                    format!("{b}"),
                    format!(">= {a}"),
                ]);
            }
            if num(g, "contacts") == Some(0.0) && num(n, "contacts").is_some_and(|c| c > 0.0) {
                problems.push([
                    format!("stats {k}"),
                    "contacts".into(),
                    "0".into(),
                    n["contacts"].clone(),
                    "0".into(),
                ]);
            }
        }
    }
    // Ranking of methods within each table, on the whole-run rows.
    let ranking = |rows: &BTreeMap<String, Row>| {
        let mut tables: BTreeMap<String, Vec<(f64, String)>> = BTreeMap::new();
        for r in rows.values().filter(|r| r.get("segment").is_some_and(|s| s == "all")) {
            let table = ["scenario", "layout", "plant"]
                .iter()
                .map(|c| r.get(*c).cloned().unwrap_or_default())
                .collect::<Vec<_>>()
                .join(" / ");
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
        tables
            .into_iter()
            .map(|(t, mut v)| {
                v.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
                (t, v)
            })
            .collect::<BTreeMap<_, _>>()
    };
    let (ro, rn) = (ranking(&old), ranking(&new));
    for (table, golden_order) in &ro {
        let Some(new_order) = rn.get(table) else { continue };
        let names = |v: &Vec<(f64, String)>| v.iter().map(|x| x.1.clone()).collect::<Vec<_>>();
        let (a, b) = (names(golden_order), names(new_order));
        // Near-ties (within the tolerance) do not count as a ranking change.
        let tied = |v: &Vec<(f64, String)>, i: usize| v[i + 1].0 <= v[i].0 * (1.0 + tol.rel) + tol.abs_mm;
        let differs = a.len() == b.len()
            && a.iter().zip(&b).enumerate().any(|(i, (x, y))| {
                x != y
                    && !(i + 1 < golden_order.len() && tied(golden_order, i))
                    && !(i > 0 && tied(golden_order, i - 1))
            });
        if differs {
            problems.push([
                table.clone(),
                "ranking".into(),
                a.join(" < "),
                b.join(" < "),
                "same order".into(),
            ]);
        }
    }
    let mut report = String::new();
    if problems.is_empty() {
        let _ = writeln!(
            report,
            "check passed: {} rows within {:.1}% + {} mm of {}",
            old.len(),
            tol.rel * 100.0,
            tol.abs_mm,
            golden.display()
        );
        return Ok((report, true));
    }
    let _ = writeln!(report, "check FAILED against {} ({} problems):", golden.display(), problems.len());
    let widths: Vec<usize> = (0..5)
        .map(|i| {
            problems
                .iter()
                .map(|p| p[i].len())
                .max()
                .unwrap_or(0)
                .max(["row", "column", "golden", "new", "allowed"][i].len())
        })
        .collect();
    let line = |cells: [&str; 5]| {
        cells.iter().zip(&widths).map(|(c, w)| format!("{c:<w$}")).collect::<Vec<_>>().join("  ")
    };
    let _ = writeln!(report, "{}", line(["row", "column", "golden", "new", "allowed"]));
    for p in &problems {
        let _ = writeln!(report, "{}", line([&p[0], &p[1], &p[2], &p[3], &p[4]]));
    }
    Ok((report, false))
}

/// Copies the sweep's tables in `out` over the golden ones.
///
/// # Errors
/// Missing tables or I/O errors.
pub fn bless(out: &Path, golden: &Path) -> anyhow::Result<Vec<String>> {
    std::fs::create_dir_all(golden).with_context(|| format!("cannot create {}", golden.display()))?;
    let mut copied = Vec::new();
    for f in GOLDEN_FILES {
        let from = out.join(f);
        if !from.exists() {
            bail!("{} has no {f}: run `harness sweep` first", out.display());
        }
        std::fs::copy(&from, golden.join(f))
            .with_context(|| format!("cannot copy {} to {}", from.display(), golden.display()))?;
        copied.push(golden.join(f).display().to_string());
    }
    Ok(copied)
}
