//! A run's time series as Parquet, the default file of a sweep's `series/`: the CSV's columns
//! ([`super::series::series_columns`]), names, units and row order, in one row group, read by
//! pandas' and polars' `read_parquet`, DuckDB and Arrow as they are.
//!
//! Each real column is `DOUBLE`, nullable exactly where the CSV leaves a cell empty (a clearance
//! without obstacles, torques the plant does not model); `contacts` is `INT64`; the time is the
//! CSV's cell as a double ([`as_printed`]: 0.05, a key to join and filter on). Every other value
//! is the CSV's cell put on a binary grid ([`on_grid`]): the multiples of the largest power of two not
//! above the CSV's last digit (2^-30 ~ 0.93e-9 where the CSV prints 1e-9, 2^-20 where it prints
//! 1e-6, 2^-10 where it prints 1e-3). Printed at the CSV's decimals it is the CSV's cell, to the
//! character (for magnitudes below 5.2e5 at 9 places, 2.7e8 at 6: [`on_grid`]); it is within
//! one unit of that digit of the unrounded value; and its low mantissa bits are zero, which the
//! byte-stream-split encoding and zstd store in almost nothing (the bundled sweep's series: 195
//! MB as CSV, about 92 MB as unrounded doubles, 42.8 MB so). The
//! unrounded values at every recorded tick are the Python package's `Run.series`.
//!
//! Does not: choose the format (`super::series_file`) or name the file (`crate::sweep::plan`).

use std::io::Write;
use std::path::Path;
use std::sync::Arc;

use anyhow::{Context, anyhow, bail};
use parquet::basic::{Compression, Encoding, Repetition, Type as Physical, ZstdLevel};
use parquet::column::reader::{ColumnReader, get_typed_column_reader};
use parquet::data_type::{DoubleType, Int64Type};
use parquet::file::properties::{EnabledStatistics, WriterProperties};
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::{ColumnPath, Type};

use super::record::{RunRecord, Sample};
use super::series::{ColumnValue, every, fixed, series_columns};

/// zstd's level for the series: level 3 (zstd's default) is within 4% of level 9's size at a
/// fraction of its time.
const ZSTD_LEVEL: i32 = 3;

/// `v` as the CSV prints it with `decimals` places, read back (the double nearest the decimal:
/// what `pandas.read_csv` gives for the cell); NaN and infinities as they are, -0 as 0.
pub fn as_printed(v: f64, decimals: usize) -> f64 {
    if !v.is_finite() {
        return v;
    }
    fixed(v, decimals).parse::<f64>().unwrap_or(v)
}

/// `v` as the CSV prints it with `decimals` places (`super::series::fixed`), put on the binary
/// grid at least as fine as that (2^-b, b = ceil(decimals log2 10)); NaN and infinities as they
/// are, -0 as 0. The grid point is within 2^-(b+1) < half a unit of the printed decimal, so it
/// prints back as the same text while the printed decimal's own rounding to a double stays
/// inside the margin: for |v| below 2^19 (5.2e5) at 9 places, 2^28 at 6, 2^37 at 3 (a diverged
/// run's joint speeds can exceed the first: they may then print one unit off).
pub fn on_grid(v: f64, decimals: usize) -> f64 {
    if !v.is_finite() {
        return v;
    }
    let printed = as_printed(v, decimals);
    let bits = (decimals as f64 * std::f64::consts::LOG2_10).ceil() as i32;
    let scale = 2f64.powi(bits);
    if printed.abs() * scale >= 2f64.powi(52) {
        // Past 2^52 grid steps every double is on the grid already (and the product could
        // overflow): the printed value as it is.
        return printed;
    }
    // Scaling by a power of two is exact; only the rounding to an integer changes the value.
    (printed * scale).round() / scale + 0.0
}

/// The file's schema and writer settings for `columns`.
fn schema_and_properties(
    columns: &[super::series::SeriesColumn],
) -> anyhow::Result<(Arc<Type>, Arc<WriterProperties>)> {
    let mut fields = Vec::with_capacity(columns.len());
    let mut props = WriterProperties::builder()
        .set_compression(Compression::ZSTD(ZstdLevel::try_new(ZSTD_LEVEL)?))
        .set_dictionary_enabled(false)
        // Small files read whole: min/max statistics and page indexes would be a tenth of them.
        .set_statistics_enabled(EnabledStatistics::None)
        .set_offset_index_disabled(true);
    for c in columns {
        let (physical, repetition) = match c.value {
            ColumnValue::Real { .. } => {
                props =
                    props.set_column_encoding(ColumnPath::from(c.name.as_str()), Encoding::BYTE_STREAM_SPLIT);
                (Physical::DOUBLE, Repetition::OPTIONAL)
            }
            ColumnValue::Count(_) => (Physical::INT64, Repetition::REQUIRED),
        };
        fields.push(Arc::new(
            Type::primitive_type_builder(&c.name, physical).with_repetition(repetition).build()?,
        ));
    }
    let schema = Type::group_type_builder("series").with_fields(fields).build()?;
    Ok((Arc::new(schema), Arc::new(props.build())))
}

/// Writes the time series of `record` as Parquet to `out`, the rows [`super::series::write_series_every`]
/// writes at `tick_s`.
///
/// # Errors
/// I/O errors.
pub fn write_parquet_every(record: &RunRecord, out: impl Write + Send, tick_s: f64) -> anyhow::Result<()> {
    let rows: Vec<&Sample> = every(&record.samples, tick_s).collect();
    let columns = series_columns();
    let (schema, props) = schema_and_properties(&columns)?;
    let mut file = SerializedFileWriter::new(out, schema, props)?;
    let mut group = file.next_row_group()?;
    for c in &columns {
        let mut column = group.next_column()?.ok_or_else(|| anyhow!("no column writer for {}", c.name))?;
        match &c.value {
            ColumnValue::Real { decimals, grid, get } => {
                let cells: Vec<Option<f64>> = rows.iter().map(|s| get(s)).collect();
                let put = |v: f64| if *grid { on_grid(v, *decimals) } else { as_printed(v, *decimals) };
                let values: Vec<f64> = cells.iter().flatten().map(|v| put(*v)).collect();
                let defined: Vec<i16> = cells.iter().map(|v| i16::from(v.is_some())).collect();
                column.typed::<DoubleType>().write_batch(&values, Some(&defined), None)?;
            }
            ColumnValue::Count(get) => {
                let values: Vec<i64> = rows.iter().map(|s| get(s) as i64).collect();
                column.typed::<Int64Type>().write_batch(&values, None, None)?;
            }
        }
        column.close()?;
    }
    group.close()?;
    file.close()?;
    Ok(())
}

/// Every column of a series Parquet file, in the file's order: name and values, a null as NaN
/// and integers as reals.
///
/// # Errors
/// An unreadable file, or a column of a type no series has.
pub fn read_parquet_columns(path: &Path) -> anyhow::Result<Vec<(String, Vec<f64>)>> {
    let file = std::fs::File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    let reader =
        SerializedFileReader::new(file).with_context(|| format!("{}: not a Parquet file", path.display()))?;
    let schema = reader.metadata().file_metadata().schema_descr_ptr();
    let mut columns: Vec<(String, Vec<f64>)> =
        schema.columns().iter().map(|c| (c.name().to_string(), Vec::new())).collect();
    for g in 0..reader.num_row_groups() {
        let group = reader.get_row_group(g).with_context(|| format!("{}: row group {g}", path.display()))?;
        let rows = usize::try_from(group.metadata().num_rows())
            .with_context(|| format!("{}: row group {g}: a negative row count", path.display()))?;
        for (k, (name, values)) in columns.iter_mut().enumerate() {
            let read = group
                .get_column_reader(k)
                .map_err(anyhow::Error::from)
                .and_then(|reader| read_column(reader, rows))
                .with_context(|| format!("{}: column {name}", path.display()))?;
            values.extend(read);
        }
    }
    Ok(columns)
}

/// The `rows` values of one column chunk, a null as NaN.
fn read_column(reader: ColumnReader, rows: usize) -> anyhow::Result<Vec<f64>> {
    let mut defined: Vec<i16> = Vec::with_capacity(rows);
    let out = match reader {
        ColumnReader::DoubleColumnReader(_) => {
            let mut r = get_typed_column_reader::<DoubleType>(reader);
            let mut values: Vec<f64> = Vec::with_capacity(rows);
            r.read_records(rows, Some(&mut defined), None, &mut values)?;
            with_nulls(values, &defined, rows)
        }
        ColumnReader::Int64ColumnReader(_) => {
            let mut r = get_typed_column_reader::<Int64Type>(reader);
            let mut values: Vec<i64> = Vec::with_capacity(rows);
            r.read_records(rows, Some(&mut defined), None, &mut values)?;
            with_nulls(values.into_iter().map(|v| v as f64).collect(), &defined, rows)
        }
        _ => bail!("neither DOUBLE nor INT64"),
    };
    if out.len() != rows {
        bail!("{} values for {rows} rows", out.len());
    }
    Ok(out)
}

/// `values` (the defined ones) spread over `rows` rows by the definition levels; a required
/// column (no levels) as it is.
fn with_nulls(values: Vec<f64>, defined: &[i16], rows: usize) -> Vec<f64> {
    if defined.is_empty() || values.len() == rows {
        return values;
    }
    let mut given = values.into_iter();
    defined.iter().map(|d| if *d > 0 { given.next().unwrap_or(f64::NAN) } else { f64::NAN }).collect()
}

#[cfg(test)]
mod tests {
    use super::on_grid;
    use crate::run::series::fixed;

    #[test]
    fn a_grid_value_prints_as_the_csv_cell_and_is_within_a_unit_of_the_value() {
        let mut checked = 0;
        for (decimals, unit) in [(3, 1e-3), (6, 1e-6), (9, 1e-9)] {
            let mut x: f64 = -3.7;
            while x < 3.7 {
                for v in [x, x * 100.0, x * 1e-7] {
                    let g = on_grid(v, decimals);
                    assert_eq!(fixed(g, decimals), fixed(v, decimals), "{v} -> {g} at {decimals} places");
                    assert!((g - v).abs() < unit, "{v} -> {g} at {decimals} places");
                    assert_eq!(on_grid(g, decimals), g, "the grid's points stay");
                    checked += 1;
                }
                x += 0.000_123_456_789_1;
            }
        }
        assert!(checked > 100_000);
        // Halfway cells of the CSV's rounding, where a grid of the value itself would print the
        // neighbouring digit.
        for v in [0.0005, 0.0015, 1.2345, 2.000_000_000_5, -0.000_000_000_5, 5.2e5 - 1e-9, 1e300, -7e15] {
            for decimals in [3, 6, 9] {
                assert_eq!(fixed(on_grid(v, decimals), decimals), fixed(v, decimals), "{v} at {decimals}");
            }
        }
        assert_eq!(on_grid(-1e-12, 9).to_bits(), 0f64.to_bits(), "-0 is 0");
        assert!(on_grid(f64::NAN, 9).is_nan());
        assert_eq!(on_grid(f64::INFINITY, 3), f64::INFINITY);
    }
}
