//! A run's time series: the CSV writer (the columns, every 50 ms, fixed decimals) and the
//! reader the figures and the report use, and the fixed-point number format of every table.

use std::io::Write;
use std::path::Path;

use anyhow::{Context, anyhow};
use nalgebra::Vector3;

use super::record::{RunRecord, Sample};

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
    for s in every(&record.samples, tick_s) {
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

/// The recorded instants a series keeps at `tick_s`: every k-th (k the tick over the recording
/// tick) and the last.
fn every(samples: &[Sample], tick_s: f64) -> impl Iterator<Item = &Sample> {
    let tick = samples.get(1).map_or(tick_s, |s| s.t_s - samples[0].t_s).max(1e-9);
    let every = ((tick_s / tick).round() as usize).max(1);
    let last = samples.len().saturating_sub(1);
    samples.iter().enumerate().filter(move |(k, _)| k % every == 0 || *k == last).map(|(_, s)| s)
}

/// A run's series at every recorded tick, unrounded, column by column (the Python package's
/// `Run.series`): name (units in it), width (1, 3 for a position, 7 for the joints) and values
/// row-major. `clearance_mm` is NaN without obstacles, `tau_nm` NaN where the plant models no
/// torques, `avoiding` 1 where the command in force was an avoidance move.
pub fn arrays(samples: &[Sample]) -> Vec<(&'static str, usize, Vec<f64>)> {
    type Get = fn(&Sample) -> Vec<f64>;
    let columns: [(&'static str, usize, Get); 14] = [
        ("t_s", 1, |s| vec![s.t_s]),
        ("target_m", 3, |s| s.target_m.iter().copied().collect()),
        ("actual_m", 3, |s| s.actual_m.iter().copied().collect()),
        ("err_mm", 1, |s| vec![s.err_m * 1e3]),
        ("path_err_mm", 1, |s| vec![s.path_err_m * 1e3]),
        ("ori_err_deg", 1, |s| vec![s.ori_err_rad.to_degrees()]),
        ("q_rad", planner::DOF, |s| s.q.iter().copied().collect()),
        ("qdot_rad_s", planner::DOF, |s| s.qdot.iter().copied().collect()),
        ("qdot_cmd_rad_s", planner::DOF, |s| s.qdot_cmd.iter().copied().collect()),
        ("psi_rad", 1, |s| vec![s.psi_rad]),
        ("clearance_mm", 1, |s| vec![if s.clearance_m.is_finite() { s.clearance_m * 1e3 } else { f64::NAN }]),
        ("contacts", 1, |s| vec![s.contacts as f64]),
        ("avoiding", 1, |s| vec![f64::from(u8::from(s.avoiding))]),
        ("tau_nm", planner::DOF, |s| match &s.torque_nm {
            Some(t) => t.iter().copied().collect(),
            None => vec![f64::NAN; planner::DOF],
        }),
    ];
    columns
        .into_iter()
        .map(|(name, width, get)| (name, width, samples.iter().flat_map(get).collect()))
        .collect()
}

/// One run's time series as read back from `series/<run>.csv`.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Time [s].
    pub t: Vec<f64>,
    /// Target and actual tool positions [m].
    pub target: Vec<Vector3<f64>>,
    /// Measured tool positions [m].
    pub actual: Vec<Vector3<f64>>,
    /// Position error [mm].
    pub err_mm: Vec<f64>,
    /// Joint positions [rad].
    pub q: Vec<[f64; planner::DOF]>,
    /// Joint velocities [rad/s].
    pub qdot: Vec<[f64; planner::DOF]>,
    /// Clearance [mm] (NaN without obstacles).
    pub clearance_mm: Vec<f64>,
}

impl Series {
    /// The series of recorded `samples` at `tick_s`, the instants [`write_series_every`] keeps,
    /// without the CSV's rounding (a clearance without obstacles is NaN, as read back).
    pub fn of(samples: &[Sample], tick_s: f64) -> Self {
        let mut out = Series::default();
        for x in every(samples, tick_s) {
            out.t.push(x.t_s);
            out.target.push(x.target_m);
            out.actual.push(x.actual_m);
            out.err_mm.push(x.err_m * 1e3);
            out.q.push(x.q.into());
            out.qdot.push(x.qdot.into());
            out.clearance_mm.push(if x.clearance_m.is_finite() { x.clearance_m * 1e3 } else { f64::NAN });
        }
        out
    }
}

/// Reads a series CSV.
///
/// # Errors
/// Unreadable file or missing columns.
pub fn read_series(path: &Path) -> anyhow::Result<Series> {
    let mut r = csv::Reader::from_path(path).with_context(|| format!("cannot read {}", path.display()))?;
    let h = r.headers()?.clone();
    let col = |name: &str| {
        h.iter().position(|c| c == name).ok_or_else(|| anyhow!("{}: no column {name}", path.display()))
    };
    let (t, tx, ax, err, clear) =
        (col("t_s")?, col("target_x_m")?, col("actual_x_m")?, col("err_mm")?, col("clearance_mm")?);
    let qd = col("qdot1_rad_s")?;
    let q0 = col("q1_rad")?;
    let mut s = Series::default();
    for rec in r.records() {
        let rec = rec?;
        let f = |i: usize| rec.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(f64::NAN);
        s.t.push(f(t));
        s.target.push(Vector3::new(f(tx), f(tx + 1), f(tx + 2)));
        s.actual.push(Vector3::new(f(ax), f(ax + 1), f(ax + 2)));
        s.err_mm.push(f(err));
        s.q.push(std::array::from_fn(|i| f(q0 + i)));
        s.qdot.push(std::array::from_fn(|i| f(qd + i)));
        s.clearance_mm.push(f(clear));
    }
    Ok(s)
}
