//! The error cycle by cycle (the paper's Fig. 15): per table, one panel per run with a bar per
//! cycle of its step period, the cycles in which obstacle avoidance moved psi drawn in their
//! own colour, read from the sweep's `cycles.csv` (`super::cycles`). Table 5's per-segment
//! maximum says how large the error gets; this figure says in which cycles, and whether they
//! are the avoidance cycles.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::style::{Err, colour, de, legend, legend_mark};

/// One cycle as drawn: start [s], length [s], largest error [mm], avoidance.
pub type CycleBar = (f64, f64, f64, bool);

/// Every run's cycles in `out/cycles.csv`, by run id (empty when the file is missing).
///
/// # Errors
/// An unreadable file or a missing column.
pub fn read_cycles(out: &Path) -> anyhow::Result<BTreeMap<String, Vec<CycleBar>>> {
    let path = out.join("cycles.csv");
    let mut map: BTreeMap<String, Vec<CycleBar>> = BTreeMap::new();
    if !path.exists() {
        return Ok(map);
    }
    let mut reader =
        csv::Reader::from_path(&path).with_context(|| format!("cannot read {}", path.display()))?;
    let header = reader.headers()?.clone();
    let col = |name: &str| {
        header.iter().position(|h| h == name).with_context(|| format!("{}: no column {name}", path.display()))
    };
    let (id, len, start, err, avoid) =
        (col("run_id")?, col("cycle_s")?, col("start_s")?, col("err_max_mm")?, col("avoidance")?);
    for row in reader.records() {
        let row = row?;
        let num = |k: usize| row[k].parse::<f64>().unwrap_or(f64::NAN);
        map.entry(row[id].to_string()).or_default().push((
            num(start),
            num(len),
            num(err),
            &row[avoid] == "true",
        ));
    }
    Ok(map)
}

/// One panel per run: the largest error of each cycle, avoidance cycles in orange.
///
/// # Errors
/// Drawing errors.
pub fn draw_cycles<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    runs: &[(String, &[CycleBar])],
) -> Result<(), Err> {
    root.fill(&WHITE).map_err(de)?;
    if runs.is_empty() {
        return root.present().map_err(de);
    }
    let panels = root.split_evenly((runs.len(), 1));
    for (panel, (label, cycles)) in panels.iter().zip(runs) {
        let t_end = cycles.iter().map(|c| c.0 + c.1).fold(1.0, f64::max);
        let e_max = cycles.iter().map(|c| c.2).filter(|e| e.is_finite()).fold(1e-4, f64::max);
        let mut chart = ChartBuilder::on(panel)
            .margin(8)
            .caption(format!("Largest error per cycle, {label}: {title}"), ("sans-serif", 16))
            .x_label_area_size(30)
            .y_label_area_size(64)
            .build_cartesian_2d(0.0..t_end, 0.0..e_max * 1.15)
            .map_err(de)?;
        chart
            .configure_mesh()
            .max_light_lines(1)
            .x_desc("time [s]")
            .y_desc("err_max [mm]")
            .draw()
            .map_err(de)?;
        for (avoiding, name, c) in
            [(false, "cycle", colour(0)), (true, "obstacle avoidance moved psi", colour(1))]
        {
            chart
                .draw_series(
                    cycles.iter().filter(|b| b.3 == avoiding && b.2.is_finite()).map(|b| {
                        Rectangle::new([(b.0 + 0.05 * b.1, 0.0), (b.0 + 0.95 * b.1, b.2)], c.filled())
                    }),
                )
                .map_err(de)?
                .label(name)
                .legend(legend_mark(c.stroke_width(6)));
        }
        legend(&mut chart, Some(SeriesLabelPosition::UpperRight), Some(13))?;
    }
    root.present().map_err(de)
}
