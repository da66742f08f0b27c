//! Which file a run's time series goes to and how it is read back: Parquet by default
//! (`super::series_parquet`), CSV on request (`--series csv`, `[sweep] series = "csv"`;
//! `super::series`), told apart when read by the file's extension, so the report, `harness plot`,
//! `merge` and `--resume` read a folder of either.

use std::path::Path;

pub use crate::scenario::schema::SeriesFormat;

use super::record::RunRecord;
use super::series::{Series, read_csv_columns, write_series_every};
use super::series_parquet::{read_parquet_columns, write_parquet_every};

/// The time series of `record` in `format`, a row every `tick_s` [s].
///
/// # Errors
/// Encoding errors.
pub fn series_bytes(format: SeriesFormat, record: &RunRecord, tick_s: f64) -> anyhow::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    match format {
        SeriesFormat::Parquet => write_parquet_every(record, &mut bytes, tick_s)?,
        SeriesFormat::Csv => write_series_every(record, &mut bytes, tick_s)?,
    }
    Ok(bytes)
}

/// Every column of a series file of either format (by its extension), in the file's order: a
/// null or empty cell as NaN, the contacts as reals.
///
/// # Errors
/// An unreadable file, or one that is neither `.parquet` nor `.csv`.
pub fn read_columns(path: &Path) -> anyhow::Result<Vec<(String, Vec<f64>)>> {
    match SeriesFormat::of_path(path) {
        Some(SeriesFormat::Parquet) => read_parquet_columns(path),
        Some(SeriesFormat::Csv) => read_csv_columns(path),
        None => anyhow::bail!("{}: a series file is .parquet or .csv", path.display()),
    }
}

/// Reads a series file of either format (the figures' and the report's columns).
///
/// # Errors
/// An unreadable file or missing columns.
pub fn read_series(path: &Path) -> anyhow::Result<Series> {
    Series::from_columns(&read_columns(path)?, path)
}
