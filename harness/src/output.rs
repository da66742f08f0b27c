//! Writers for one run: the time series CSV and the summary JSON.

use std::io::Write;
use std::path::Path;

use anyhow::Context;
use serde_json::{Value, json};

use crate::closed_loop::RunRecord;
use crate::metrics::Metrics;

/// Column names of a run's time series (units in the names).
pub fn series_header() -> Vec<String> {
    let mut h: Vec<String> = [
        "t_s",
        "target_x_m",
        "target_y_m",
        "target_z_m",
        "actual_x_m",
        "actual_y_m",
        "actual_z_m",
        "err_mm",
        "path_err_mm",
        "ori_err_deg",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for prefix in ["q", "qdot", "qdot_cmd"] {
        for i in 1..=planner::DOF {
            let unit = if prefix == "q" { "rad" } else { "rad_s" };
            h.push(format!("{prefix}{i}_{unit}"));
        }
    }
    h.extend(["psi_rad", "clearance_mm", "contacts"].iter().map(|s| s.to_string()));
    h.extend((1..=planner::DOF).map(|i| format!("tau{i}_nm")));
    h
}

/// Fixed-point text with `decimals` places (deterministic, and no 1e-17 noise digits).
pub fn fixed(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') { s[1..].to_string() } else { s }
}

/// Time between written rows of the time series [s]; the metrics use every recorded tick.
pub const SERIES_TICK_S: f64 = 0.05;

/// Writes the time series of `record` as CSV to `out`, one row every [`SERIES_TICK_S`]:
/// positions to 1 nm, angles to 1e-9 rad, errors to 1 nm, drive torques to 1e-6 N m (empty
/// where the plant has no modelled torques).
///
/// # Errors
/// I/O errors.
pub fn write_series(record: &RunRecord, out: impl Write) -> anyhow::Result<()> {
    write_series_every(record, out, SERIES_TICK_S)
}

/// Time between written rows of the series of a generated layout's run [s]: hundreds of them
/// are summarised by the statistics, so their series are kept coarse.
pub const FAMILY_SERIES_TICK_S: f64 = 1.0;

/// [`write_series`] with a row every `tick_s` [s].
///
/// # Errors
/// I/O errors.
pub fn write_series_every(record: &RunRecord, out: impl Write, tick_s: f64) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record(series_header())?;
    let tick = record.samples.get(1).map_or(tick_s, |s| s.t_s - record.samples[0].t_s).max(1e-9);
    let every = ((tick_s / tick).round() as usize).max(1);
    let last = record.samples.len().saturating_sub(1);
    for (k, s) in record.samples.iter().enumerate() {
        if k % every != 0 && k != last {
            continue;
        }
        let mut row: Vec<String> = vec![
            fixed(s.t_s, 3),
            fixed(s.target_m.x, 9),
            fixed(s.target_m.y, 9),
            fixed(s.target_m.z, 9),
            fixed(s.actual_m.x, 9),
            fixed(s.actual_m.y, 9),
            fixed(s.actual_m.z, 9),
            fixed(s.err_m * 1e3, 6),
            fixed(s.path_err_m * 1e3, 6),
            fixed(s.ori_err_rad.to_degrees(), 6),
        ];
        for v in [&s.q, &s.qdot, &s.qdot_cmd] {
            row.extend(v.iter().map(|x| fixed(*x, 9)));
        }
        row.push(fixed(s.psi_rad, 9));
        row.push(if s.clearance_m.is_finite() { fixed(s.clearance_m * 1e3, 3) } else { String::new() });
        row.push(s.contacts.to_string());
        match &s.torque_nm {
            Some(tau) => row.extend(tau.iter().map(|x| fixed(*x, 6))),
            None => row.extend(std::iter::repeat_n(String::new(), planner::DOF)),
        }
        w.write_record(&row)?;
    }
    w.flush()?;
    Ok(())
}

/// `ok`, `flagged` (completed, but it left the joint limits or jumped IK branches:
/// [`Metrics::flags`]) or `failed` (no metrics).
pub fn status(metrics: Option<&Metrics>) -> &'static str {
    match metrics {
        None => "failed",
        Some(m) if !m.flags().is_empty() => "flagged",
        Some(_) => "ok",
    }
}

/// The run's counters (psi jumps, clamps, torques, interface violations) as JSON, or `null`
/// each for a failed run, whose counts cover only the part that ran.
pub fn counters_json(record: &RunRecord, metrics: Option<&Metrics>) -> Value {
    let done = metrics.is_some();
    let v = |x: Value| if done { x } else { Value::Null };
    json!({
        "psi_jumps": v(json!(record.psi_jumps)),
        "singular_commands": v(json!(record.singular_commands)),
        "clamped_commands": v(json!(record.clamped_commands)),
        "max_torque_ratio": v(json!(record.max_torque_ratio)),
        "torque_saturations": v(json!(record.torque_saturations)),
        "accel_limit_violations": v(json!(record.accel_limit_violations)),
        "jerk_limit_violations": v(json!(record.jerk_limit_violations)),
    })
}

/// The summary of one run: its identity, status, metrics (`null` when it failed), flags,
/// counters, timings and error.
pub fn summary_json(identity: Value, record: &RunRecord, metrics: Option<&Metrics>) -> Value {
    let recorded_until_s = record.samples.last().map(|s| s.t_s);
    json!({
        "run": identity,
        "status": status(metrics),
        "completed": record.completed,
        "metrics": metrics,
        "flags": metrics.map(Metrics::flags).unwrap_or_default(),
        "counters": counters_json(record, metrics),
        "recorded_until_s": recorded_until_s,
        "plan_time_us": record.plan_time_s * 1e6,
        "wall_time_s": record.wall_time_s,
        "warnings": record.warnings,
        "error": record.error,
    })
}

/// Writes `series.csv` and `summary.json` of one run into `dir`.
///
/// # Errors
/// I/O errors, with the path.
pub fn write_run(
    dir: &Path,
    identity: Value,
    record: &RunRecord,
    metrics: Option<&Metrics>,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let series = dir.join("series.csv");
    let file =
        std::fs::File::create(&series).with_context(|| format!("cannot write {}", series.display()))?;
    write_series(record, std::io::BufWriter::new(file))?;
    let summary = dir.join("summary.json");
    let text = serde_json::to_string_pretty(&summary_json(identity, record, metrics))?;
    std::fs::write(&summary, text + "\n").with_context(|| format!("cannot write {}", summary.display()))?;
    Ok(())
}
