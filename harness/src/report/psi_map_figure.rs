//! The (t, psi) feasibility map as a picture (issue 33): time along x, psi along y, the cells
//! the start's branch cannot take shaded by their cause (no IK, each joint's limit, each
//! obstacle's safety distance), the band the start lies on in light green, the start marked,
//! and each method's psi trace drawn over it, so that a run flagged for its limits is seen
//! leaving the band and a layout's difficulty is seen at a glance.

use std::collections::BTreeMap;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::style::{Err, colour, de, legend_mark};
use planner::feasibility::bands::Band;
use planner::feasibility::{Cell, FeasibilityMap};

/// What the picture shows.
#[derive(Debug)]
pub struct PsiMapView<'a> {
    /// Title.
    pub title: String,
    /// The map.
    pub map: &'a FeasibilityMap,
    /// The start's band (its branch is the one drawn).
    pub band: Option<&'a Band>,
    /// The start psi [rad].
    pub start_psi_rad: Option<f64>,
    /// (label, (t [s], psi [rad]) samples) per run.
    pub traces: Vec<(String, Vec<(f64, f64)>)>,
}

fn shade(cell: Cell) -> RGBColor {
    match cell {
        Cell::Feasible => WHITE,
        Cell::Unknown => RGBColor(228, 228, 228),
        Cell::NoIk => RGBColor(150, 150, 150),
        Cell::Limit(i) => {
            // Blues, purples, greens and browns: never the grey of "no IK" nor an obstacle's red.
            const LIMITS: [RGBColor; 7] = [
                RGBColor(120, 160, 210),
                RGBColor(190, 150, 215),
                RGBColor(140, 200, 170),
                RGBColor(200, 170, 120),
                RGBColor(110, 190, 215),
                RGBColor(225, 160, 200),
                RGBColor(170, 190, 110),
            ];
            LIMITS[i as usize % LIMITS.len()]
        }
        Cell::SelfContact(_) => RGBColor(120, 70, 30),
        Cell::Obstacle(i) => {
            const REDS: [RGBColor; 4] = [
                RGBColor(230, 90, 80),
                RGBColor(240, 150, 60),
                RGBColor(200, 60, 140),
                RGBColor(170, 40, 40),
            ];
            REDS[i as usize % REDS.len()]
        }
    }
}

/// Draws the map of the start's branch (the first branch when there is no start).
///
/// # Errors
/// Drawing errors.
pub fn draw_psi_map<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    v: &PsiMapView<'_>,
) -> Result<(), Err> {
    root.fill(&WHITE).map_err(de)?;
    let map = v.map;
    let Some(branch) = v.band.map(|band| band.branch).or_else(|| map.startable().first().copied()) else {
        return root.present().map_err(de);
    };
    let (t0, t1) = (0.0, map.duration_s);
    let n_t = map.times_s.len();
    let n_psi = map.psi_rad.len();
    let dt = (t1 - t0) / (n_t - 1).max(1) as f64;
    let dpsi = map.psi_rad[1] - map.psi_rad[0];
    let (p0, p1) = (map.psi_rad[0] - dpsi / 2.0, map.psi_rad[n_psi - 1] + dpsi / 2.0);
    let mut chart = ChartBuilder::on(root)
        .margin(12)
        .caption(format!("{}: feasible psi on branch {branch}", v.title), ("sans-serif", 20))
        .x_label_area_size(36)
        .y_label_area_size(60)
        .right_y_label_area_size(0)
        .build_cartesian_2d(t0..t1, p0..p1)
        .map_err(de)?;
    chart.configure_mesh().disable_mesh().x_desc("time [s]").y_desc("psi [rad]").draw().map_err(de)?;
    let mut other_used = false;
    let mut used: BTreeMap<Cell, RGBColor> = BTreeMap::new();
    for k in 0..n_t {
        let (xa, xb) = ((map.times_s[k] - dt / 2.0).max(t0), (map.times_s[k] + dt / 2.0).min(t1));
        // Runs of equal shade along psi, one rectangle each.
        let mut j = 0;
        while j < n_psi {
            let cell = map.cell(branch, k, j);
            let in_band = v.band.is_some_and(|band| band.reach[k][j]);
            let mut end = j + 1;
            while end < n_psi
                && map.cell(branch, k, end) == cell
                && v.band.is_some_and(|band| band.reach[k][end]) == in_band
            {
                end += 1;
            }
            let c = fill_of(in_band, cell);
            if cell != Cell::Feasible {
                used.insert(cell, c);
            } else if !in_band {
                other_used = true;
            }
            if c != WHITE {
                let (ya, yb) = (map.psi_rad[j] - dpsi / 2.0, map.psi_rad[end - 1] + dpsi / 2.0);
                chart
                    .draw_series(std::iter::once(Rectangle::new([(xa, ya), (xb, yb)], c.filled())))
                    .map_err(de)?;
            }
            j = end;
        }
    }
    if v.band.is_some() {
        chart
            .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
            .map_err(de)?
            .label("the start's band")
            .legend(legend_mark(BAND_GREEN.stroke_width(8)));
    }
    if other_used {
        chart
            .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
            .map_err(de)?
            .label("feasible, not reachable from the start")
            .legend(legend_mark(OTHER_BAND.stroke_width(8)));
    }
    for (cell, c) in &used {
        chart
            .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
            .map_err(de)?
            .label(cell.describe(map))
            .legend(legend_mark(c.stroke_width(8)));
    }
    for (k, (label, pts)) in v.traces.iter().enumerate() {
        let c = colour(k);
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
            .map_err(de)?
            .label(label.as_str())
            .legend(legend_mark(c.stroke_width(2)));
    }
    if let Some(psi) = v.start_psi_rad {
        chart
            .draw_series(std::iter::once(Cross::new((0.0, psi), 8, BLACK.stroke_width(3))))
            .map_err(de)?
            .label("start")
            .legend(|(x, y)| Cross::new((x + 9, y), 5, BLACK.stroke_width(2)));
    }
    // Clear of the traces and the start, which the map's colours under it are not worth.
    let (labels, drawn) = legend_entries(v, map, &used, other_used);
    let labels: Vec<&str> = labels.iter().map(String::as_str).collect();
    super::legend::legend_clear_of(&mut chart, &labels, &drawn, Some(13))?;
    root.present().map_err(de)
}

/// The start's band, and what is feasible but not reachable from the start.
const BAND_GREEN: RGBColor = RGBColor(205, 238, 205);
const OTHER_BAND: RGBColor = RGBColor(250, 243, 200);

/// The fill of a run of cells: the start's band, feasible elsewhere, or its cause's shade.
fn fill_of(in_band: bool, cell: Cell) -> RGBColor {
    match (in_band, cell) {
        (true, _) => BAND_GREEN,
        (false, Cell::Feasible) => OTHER_BAND,
        (false, _) => shade(cell),
    }
}

/// The legend's labels in the order the series were drawn, and what of the figure it must
/// not cover: the traces and the start.
fn legend_entries(
    v: &PsiMapView<'_>,
    map: &planner::feasibility::FeasibilityMap,
    used: &BTreeMap<Cell, RGBColor>,
    other_used: bool,
) -> (Vec<String>, Vec<Vec<(f64, f64)>>) {
    let mut labels: Vec<String> = Vec::new();
    if v.band.is_some() {
        labels.push("the start's band".into());
    }
    if other_used {
        labels.push("feasible, not reachable from the start".into());
    }
    labels.extend(used.keys().map(|cell| cell.describe(map)));
    labels.extend(v.traces.iter().map(|(label, _)| label.clone()));
    let mut drawn: Vec<Vec<(f64, f64)>> = v.traces.iter().map(|(_, pts)| pts.clone()).collect();
    if let Some(psi) = v.start_psi_rad {
        labels.push("start".into());
        drawn.push(vec![(0.0, psi)]);
    }
    (labels, drawn)
}

/// Draws the map of `task` (its own, or one built for `settings`) with the start the methods
/// take and `traces` to `<stem>.png` (and `<stem>.svg` when `svg`).
///
/// # Errors
/// Drawing or I/O errors.
pub fn write_psi_map(
    stem: &std::path::Path,
    svg: bool,
    title: &str,
    task: &planner::methods::Task<'_>,
    settings: &planner::methods::MethodSettings,
    traces: &[(String, Vec<(f64, f64)>)],
) -> anyhow::Result<()> {
    // Every cell, so that the picture shows what excludes psi where no band reaches too.
    let options = settings.clearance();
    let map = planner::feasibility::FeasibilityMap::build_full(
        &task.problem(),
        options.safety_distance_m,
        options.margin_m,
    );
    let start = planner::methods::initial_configuration(
        &planner::methods::Task { map: Some(&map), ..*task },
        settings,
    )
    .ok();
    let band = start.as_ref().and_then(|s| planner::methods::start::band_of(&map, task.model, s));
    let view = PsiMapView {
        title: title.to_string(),
        map: &map,
        band: band.as_ref(),
        start_psi_rad: start.map(|s| s.q[task.model.redundancy_joint()]),
        traces: traces.to_vec(),
    };
    super::style::render(stem, (1100, 600), svg, |r| draw_psi_map(r, &view), |r| draw_psi_map(r, &view))
}
