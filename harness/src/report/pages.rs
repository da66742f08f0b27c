//! The types the report's pages share: a table's runs as its replay page and strip show them,
//! a figure, a table's pages, a run as `summary.json` lists it, and the stem of a table's
//! files.

use std::path::PathBuf;

use super::style::safe;
use crate::run::series::Series;
use crate::scenario::Scenario;

/// One table's runs (scenario, layout, plant, step period), as its replay page and its strip
/// show them.
#[derive(Debug)]
pub struct TableView<'a> {
    /// Title line.
    pub title: String,
    /// The scenario (robot, circle, layouts).
    pub scenario: &'a Scenario,
    /// The layout.
    pub layout: &'a str,
    /// (label, series) per method.
    pub runs: Vec<(String, &'a Series)>,
}

/// A figure of the report.
#[derive(Clone, Debug)]
pub struct Figure {
    /// The section it belongs to (`scenario, layout L, plant`, or a family's).
    pub section: String,
    /// Path without extension, relative to the output folder (`.png` and `.svg` exist).
    pub file: String,
    /// Caption.
    pub caption: String,
}

/// The replay page and strip of one table.
#[derive(Clone, Debug)]
pub struct TablePages {
    /// Scenario name.
    pub scenario: String,
    /// Layout.
    pub layout: String,
    /// Plant.
    pub plant: String,
    /// Step period as written in the tables (`0.75`), empty when none.
    pub period: String,
    /// Replay page, relative to the output folder.
    pub replay: String,
    /// Strip, relative path without extension.
    pub strip: String,
}

/// The figure and page stem of a table: `scenario__layout__plant__T0.75`.
pub fn table_stem(scenario: &str, layout: &str, plant: &str, tag: &str) -> String {
    format!("{}__{}__{}__{tag}", safe(scenario), safe(layout), safe(plant))
}

/// A run as listed in `summary.json`.
#[derive(Clone, Debug)]
pub struct RunInfo {
    /// Run id (`runs.csv`'s `run_id`).
    pub id: String,
    /// Scenario name.
    pub scenario: String,
    /// Layout.
    pub layout: String,
    /// Method label (`cp-opt [compensation_gain=0.5]`).
    pub label: String,
    /// Plant.
    pub plant: String,
    /// Step period [s], `None` for runs without one.
    pub period: Option<f64>,
    /// The `drive_gain_scale` of the run's variant, when it varies.
    pub gain_scale: Option<f64>,
    /// Its line in the figure against the stiffness: the method and the rest of its variant.
    pub stiffness_line: String,
    /// Its series file.
    pub series: PathBuf,
    /// Its largest error [mm].
    pub err_max_mm: Option<f64>,
    /// Its largest error after the start transient [mm]: what Table 5 and the summary rank
    /// by, and so what the figures against the step period and the stiffness draw.
    pub err_after_start_mm: Option<f64>,
    /// Where its start transient ends [s] (0 for exact integration; older summaries: none).
    pub start_transient_s: Option<f64>,
    /// The safety distance its method keeps [mm] (`None`: a method without one, or a failed
    /// run).
    pub safety_mm: Option<f64>,
}
