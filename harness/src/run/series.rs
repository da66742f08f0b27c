//! A run's time series: the CSV writer (the columns, every 50 ms, fixed decimals) and the
//! reader the figures and the report use, and the fixed-point number format of every table.

use std::io::Write;
use std::path::Path;

use anyhow::{Context, anyhow};
use nalgebra::Vector3;

use super::record::{RunRecord, Sample};

/// A real column's value at a recorded instant (`None`: the CSV's cell is empty).
pub type RealOf = Box<dyn Fn(&Sample) -> Option<f64> + Send + Sync>;

/// How a series column's value is read off a recorded instant.
pub enum ColumnValue {
    /// A real number written with `decimals` places in the CSV; `None` where the CSV leaves the
    /// cell empty (a clearance without obstacles, torques the plant does not model).
    Real {
        /// Decimal places of the CSV.
        decimals: usize,
        /// Whether a binary file may put the CSV's cell on a binary grid
        /// (`super::series_parquet::on_grid`); not the time, a key that must read 0.05, not
        /// 0.0498046875.
        grid: bool,
        /// The value at an instant.
        get: RealOf,
    },
    /// A count (the contacts).
    Count(fn(&Sample) -> u64),
}

/// One column of a run's time series: its name (units in it) and its value. The CSV and the
/// Parquet writers both write these, in this order, so the two files cannot disagree on a
/// column.
#[derive(Debug)]
pub struct SeriesColumn {
    /// Column name, units in it (`q1_rad`).
    pub name: String,
    /// How it is read and written.
    pub value: ColumnValue,
}

impl std::fmt::Debug for ColumnValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ColumnValue::Real { decimals, grid, .. } => {
                write!(f, "Real {{ decimals: {decimals}, grid: {grid} }}")
            }
            ColumnValue::Count(_) => write!(f, "Count"),
        }
    }
}

fn real(
    name: impl Into<String>,
    decimals: usize,
    get: impl Fn(&Sample) -> Option<f64> + Send + Sync + 'static,
) -> SeriesColumn {
    SeriesColumn { name: name.into(), value: ColumnValue::Real { decimals, grid: true, get: Box::new(get) } }
}

/// The columns of a run's time series: positions to 1 nm, angles to 1e-9 rad, errors to 1 nm,
/// the clearance to 1 um, drive torques to 1e-6 N m.
pub fn series_columns() -> Vec<SeriesColumn> {
    let time = ColumnValue::Real { decimals: 3, grid: false, get: Box::new(|s| Some(s.t_s)) };
    let mut c = vec![SeriesColumn { name: "t_s".into(), value: time }];
    for (i, axis) in ["x", "y", "z"].into_iter().enumerate() {
        c.push(real(format!("target_{axis}_m"), 9, move |s| Some(s.target_m[i])));
    }
    for (i, axis) in ["x", "y", "z"].into_iter().enumerate() {
        c.push(real(format!("actual_{axis}_m"), 9, move |s| Some(s.actual_m[i])));
    }
    c.push(real("err_mm", 6, |s| Some(s.err_m * 1e3)));
    c.push(real("path_err_mm", 6, |s| Some(s.path_err_m * 1e3)));
    c.push(real("ori_err_deg", 6, |s| Some(s.ori_err_rad.to_degrees())));
    type Joints = fn(&Sample) -> &planner::JointVector;
    let joints: [(&str, &str, Joints); 3] =
        [("q", "rad", |s| &s.q), ("qdot", "rad_s", |s| &s.qdot), ("qdot_cmd", "rad_s", |s| &s.qdot_cmd)];
    for (prefix, unit, get) in joints {
        for i in 0..planner::DOF {
            c.push(real(format!("{prefix}{}_{unit}", i + 1), 9, move |s| Some(get(s)[i])));
        }
    }
    c.push(real("psi_rad", 9, |s| Some(s.psi_rad)));
    c.push(real("clearance_mm", 3, |s| s.clearance_m.is_finite().then_some(s.clearance_m * 1e3)));
    c.push(SeriesColumn { name: "contacts".into(), value: ColumnValue::Count(|s| s.contacts as u64) });
    for i in 0..planner::DOF {
        c.push(real(format!("tau{}_nm", i + 1), 6, move |s| s.torque_nm.map(|t| t[i])));
    }
    c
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
    let columns = series_columns();
    w.write_record(columns.iter().map(|c| c.name.as_str()))?;
    for s in every(&record.samples, tick_s) {
        let row = columns.iter().map(|c| match &c.value {
            ColumnValue::Real { decimals, get, .. } => {
                get(s).map_or_else(String::new, |v| fixed(v, *decimals))
            }
            ColumnValue::Count(get) => get(s).to_string(),
        });
        w.write_record(row)?;
    }
    w.flush()?;
    Ok(())
}

/// The recorded instants a series keeps at `tick_s`: every k-th (k the tick over the recording
/// tick) and the last.
pub fn every(samples: &[Sample], tick_s: f64) -> impl Iterator<Item = &Sample> {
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

/// One run's time series as read back from `series/<run>.parquet` or `.csv`
/// (`super::series_file::read_series`): the columns the figures and the report draw.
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

impl Series {
    /// The series of the columns of a series file ([`read_csv_columns`],
    /// `super::series_parquet::read_parquet_columns`), `path` naming it in errors.
    ///
    /// # Errors
    /// A column missing.
    pub fn from_columns(columns: &[(String, Vec<f64>)], path: &Path) -> anyhow::Result<Self> {
        let col = |name: &str| {
            columns
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, v)| v.as_slice())
                .ok_or_else(|| anyhow!("{}: no column {name}", path.display()))
        };
        let xyz = |prefix: &str| -> anyhow::Result<[&[f64]; 3]> {
            Ok([
                col(&format!("{prefix}_x_m"))?,
                col(&format!("{prefix}_y_m"))?,
                col(&format!("{prefix}_z_m"))?,
            ])
        };
        let joints = |prefix: &str, unit: &str| -> anyhow::Result<Vec<&[f64]>> {
            (1..=planner::DOF).map(|i| col(&format!("{prefix}{i}_{unit}"))).collect()
        };
        let (t, target, actual) = (col("t_s")?, xyz("target")?, xyz("actual")?);
        let (q, qdot) = (joints("q", "rad")?, joints("qdot", "rad_s")?);
        let at = |c: &[f64], k: usize| c.get(k).copied().unwrap_or(f64::NAN);
        let point = |c: &[&[f64]; 3], k: usize| Vector3::new(at(c[0], k), at(c[1], k), at(c[2], k));
        Ok(Series {
            t: t.to_vec(),
            target: (0..t.len()).map(|k| point(&target, k)).collect(),
            actual: (0..t.len()).map(|k| point(&actual, k)).collect(),
            err_mm: col("err_mm")?.to_vec(),
            q: (0..t.len()).map(|k| std::array::from_fn(|i| at(q[i], k))).collect(),
            qdot: (0..t.len()).map(|k| std::array::from_fn(|i| at(qdot[i], k))).collect(),
            clearance_mm: col("clearance_mm")?.to_vec(),
        })
    }
}

/// Every column of a series CSV, in the file's order: name and values, an empty or
/// unreadable cell as NaN.
///
/// # Errors
/// An unreadable file.
pub fn read_csv_columns(path: &Path) -> anyhow::Result<Vec<(String, Vec<f64>)>> {
    let mut r = csv::Reader::from_path(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut columns: Vec<(String, Vec<f64>)> = r
        .headers()
        .with_context(|| format!("cannot read {}", path.display()))?
        .iter()
        .map(|h| (h.to_string(), Vec::new()))
        .collect();
    for rec in r.records() {
        let rec = rec.with_context(|| format!("cannot read {}", path.display()))?;
        for (k, (_, values)) in columns.iter_mut().enumerate() {
            values.push(rec.get(k).and_then(|v| v.parse::<f64>().ok()).unwrap_or(f64::NAN));
        }
    }
    Ok(columns)
}
