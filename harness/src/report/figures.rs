//! `harness plot`: every figure of a finished sweep (under `OUT/figures/`), the replay page and
//! the strip of every table, and `index.html`. Reads only the sweep's outputs (`summary.json`,
//! `series/`, `table5.csv`) and the scenario files they name, so it works on any finished sweep.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::sweep::summary_file::SweepSummary;
use anyhow::Context;

use super::cycle_figures::draw_cycles;
use super::family_figures::family_figures;
use super::pages::{Figure, RunInfo, TablePages, TableView, table_stem};
use super::run_figures::{
    GroupData, draw_clearance, draw_err_vs_period, draw_err_vs_stiffness, draw_error, draw_joint_velocities,
    draw_path,
};
use super::style::{both, safe, sorted_lines};
use crate::run::series::Series;
use crate::run::series_file::read_series;
use crate::scenario::Scenario;

/// Draws every figure of the sweep in `out` into `out/figures/` as PNG (and SVG beside each
/// when `svg`) and writes `out/index.html`. Returns the number of figure files.
///
/// # Errors
/// Missing `summary.json`, unreadable series, drawing or I/O errors.
pub fn plot(out: &Path, svg: bool) -> anyhow::Result<usize> {
    let summary = SweepSummary::read(out)?;
    let mut scenarios: BTreeMap<String, Scenario> = BTreeMap::new();
    for s in &summary.scenarios {
        if let Ok(sc) = Scenario::load(&s.path) {
            scenarios.insert(s.name.clone(), sc);
        }
    }
    let runs = run_infos(out, &summary);
    // Generated layouts get the family figures, not figures of their own.
    let is_member = |r: &RunInfo| {
        scenarios.get(&r.scenario).map_or(r.layout.contains('#'), |sc| sc.family_of(&r.layout).is_some())
    };
    let (members, runs): (Vec<RunInfo>, Vec<RunInfo>) = runs.into_iter().partition(|r| is_member(r));
    let mut series: BTreeMap<PathBuf, Series> = BTreeMap::new();
    for r in &runs {
        if !series.contains_key(&r.series) {
            series.insert(r.series.clone(), read_series(&r.series)?);
        }
    }
    let cycles = super::cycle_figures::read_cycles(out)?;
    super::replay::write_assets(out)?;
    let mut p = Plotting {
        out,
        svg,
        scenarios: &scenarios,
        series: &series,
        cycles: &cycles,
        figures: Vec::new(),
        pages: Vec::new(),
    };
    // Groups by scenario, layout and plant; common runs join every step period.
    let mut keys: Vec<(String, String, String)> =
        runs.iter().map(|r| (r.scenario.clone(), r.layout.clone(), r.plant.clone())).collect();
    keys.sort();
    keys.dedup();
    for (scenario, layout, mode) in keys {
        let mine: Vec<&RunInfo> =
            runs.iter().filter(|r| r.scenario == scenario && r.layout == layout && r.plant == mode).collect();
        p.group_figures(&Group { scenario: &scenario, layout: &layout, mode: &mode }, &mine)?;
    }
    // Each fixed layout's (t, psi) feasibility map with the psi traces of its runs on the first
    // plant and at the first step period (issue 33).
    let mut layouts: Vec<(String, String)> =
        runs.iter().map(|r| (r.scenario.clone(), r.layout.clone())).collect();
    layouts.sort();
    layouts.dedup();
    for (scenario, layout) in layouts {
        let mine: Vec<&RunInfo> =
            runs.iter().filter(|r| r.scenario == scenario && r.layout == layout).collect();
        p.psi_map(&scenario, &layout, &mine)?;
    }
    let Plotting { mut figures, pages, .. } = p;
    family_figures(out, svg, &members, &scenarios, &mut figures)?;
    let studies = scenarios
        .iter()
        .filter_map(|(name, sc)| {
            sc.file.study.as_ref().map(|st| (name.clone(), (st.axis.clone(), st.paper_ratio)))
        })
        .collect();
    super::study_figures::study_figures(out, svg, &studies, &mut figures)?;
    super::index::write_index(out, &figures, &pages)?;
    Ok(figures.len() * if svg { 2 } else { 1 })
}

/// The completed runs of a summary as the figures need them.
fn run_infos(out: &Path, summary: &SweepSummary) -> Vec<RunInfo> {
    summary
        .runs
        .iter()
        .filter(|r| r.error.is_none())
        .map(|r| RunInfo {
            id: r.id.clone(),
            scenario: r.scenario.clone(),
            layout: r.layout.clone(),
            // Table 5's label (what of it is ours included); older summaries have none.
            label: if !r.label.is_empty() {
                r.label.clone()
            } else if r.variant.is_empty() {
                r.method.clone()
            } else {
                format!("{} [{}]", r.method, r.variant)
            },
            plant: if r.plant.is_empty() { r.mode.clone() } else { r.plant.clone() },
            gain_scale: r.varied_number("drive_gain_scale"),
            stiffness_line: match r.variant.without("drive_gain_scale") {
                rest if rest.is_empty() => r.method.clone(),
                rest => format!("{} [{rest}]", r.method),
            },
            period: r.step_period_s,
            series: out.join(&r.series),
            err_max_mm: r.metrics.as_ref().map(|m| m.whole.err_max_mm),
            err_after_start_mm: r.metrics.as_ref().map(|m| m.whole.err_max_after_start_mm),
            start_transient_s: r.start_transient_s,
            safety_mm: r.metrics.as_ref().and_then(|m| m.marks.safety_distance_mm),
        })
        .collect()
}

/// What the figures of one sweep draw from, and what they have drawn.
struct Plotting<'a> {
    out: &'a Path,
    svg: bool,
    scenarios: &'a BTreeMap<String, Scenario>,
    series: &'a BTreeMap<PathBuf, Series>,
    cycles: &'a BTreeMap<String, Vec<super::cycle_figures::CycleBar>>,
    figures: Vec<Figure>,
    pages: Vec<TablePages>,
}

/// A scenario, layout and plant: the figures of one table section.
struct Group<'a> {
    scenario: &'a str,
    layout: &'a str,
    mode: &'a str,
}

impl Group<'_> {
    /// The folder of its figures under `out`.
    fn dir(&self, out: &Path) -> PathBuf {
        out.join("figures").join(safe(self.scenario)).join(safe(self.layout)).join(safe(self.mode))
    }

    /// The figure file `name` of its folder, relative to `out`.
    fn file(&self, name: &str) -> String {
        format!("figures/{}/{}/{}/{name}", safe(self.scenario), safe(self.layout), safe(self.mode))
    }
}

impl Plotting<'_> {
    /// The figures of one scenario, layout and plant: per step period, then the error against
    /// the period and against the stiffness.
    fn group_figures(&mut self, g: &Group<'_>, mine: &[&RunInfo]) -> anyhow::Result<()> {
        let mut periods: Vec<f64> = mine.iter().filter_map(|r| r.period).collect();
        periods.sort_by(|a, b| b.total_cmp(a));
        periods.dedup();
        let dir = g.dir(self.out);
        std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
        for t in periods.iter().copied().chain(if periods.is_empty() { Some(f64::NAN) } else { None }) {
            self.period_figures(g, mine, t)?;
        }
        self.err_vs_period(g, mine, &periods)?;
        self.err_vs_stiffness(g, mine, &periods)
    }

    /// The figures of one step period `t` (`NaN`: runs without one): path, error, joint
    /// velocities, cycles, clearance, and the table's replay and strip.
    fn period_figures(&mut self, g: &Group<'_>, mine: &[&RunInfo], t: f64) -> anyhow::Result<()> {
        let (out, svg, series, cycles) = (self.out, self.svg, self.series, self.cycles);
        let (scenario, layout, mode) = (g.scenario, g.layout.to_string(), g.mode.to_string());
        let sc = self.scenarios.get(scenario);
        let section = format!("{scenario}, layout {layout}, {mode}");
        let dir = g.dir(out);
        let has_obstacles = sc.and_then(|s| s.layouts.get(&layout)).is_some_and(|o| !o.is_empty());
        let figures = &mut self.figures;
        let mut group: Vec<&RunInfo> =
            mine.iter().copied().filter(|r| r.period.is_none() || r.period == Some(t)).collect();
        group.sort_by(|a, b| a.label.cmp(&b.label));
        let mut safety_mm: Vec<f64> = group.iter().filter_map(|r| r.safety_mm).collect();
        safety_mm.sort_by(f64::total_cmp);
        safety_mm.dedup();
        let data = GroupData {
            title: if t.is_nan() {
                format!("{scenario}, {layout}, {mode}")
            } else {
                format!("{scenario}, {layout}, {mode}, T = {} s", crate::sweep::plan::fmt_period(t))
            },
            runs: group.iter().map(|r| (r.label.clone(), &series[&r.series])).collect(),
            start_transient_s: group.iter().map(|r| r.start_transient_s.unwrap_or(0.0)).collect(),
            scenario: sc,
            layout: layout.clone(),
            safety_mm,
        };
        let tag =
            if t.is_nan() { "all".to_string() } else { format!("T{}", crate::sweep::plan::fmt_period(t)) };
        let rel =
            |name: &str| format!("figures/{}/{}/{}/{tag}_{name}", safe(scenario), safe(&layout), safe(&mode));
        both!(&dir.join(format!("{tag}_path")), (1200, 900), svg, draw_path, &data)?;
        figures.push(Figure {
            section: section.clone(),
            file: rel("path"),
            caption: format!("Target vs actual tool path, {}", data.title),
        });
        both!(&dir.join(format!("{tag}_error")), (1100, 500), svg, draw_error, &data)?;
        figures.push(Figure {
        section: section.clone(),
        file: rel("error"),
        caption: format!(
            "Position error vs time, {} (a coloured vertical line: where that run's start transient, the drive's settling, ends)",
            data.title
        ),
    });
        if data.runs.iter().any(|(l, _)| l.starts_with("cp")) {
            both!(
                &dir.join(format!("{tag}_joint_velocities")),
                (1100, 700),
                svg,
                draw_joint_velocities,
                &data
            )?;
            figures.push(Figure {
                section: section.clone(),
                file: rel("joint_velocities"),
                caption: format!("Joint velocities of cp and cp-opt, {}", data.title),
            });
        }
        let cycle_runs: Vec<(String, &[super::cycle_figures::CycleBar])> =
            group.iter().filter_map(|r| cycles.get(&r.id).map(|c| (r.label.clone(), c.as_slice()))).collect();
        if !cycle_runs.is_empty() {
            let height = 60 + 190 * cycle_runs.len() as u32;
            both!(
                &dir.join(format!("{tag}_cycles")),
                (1100, height),
                svg,
                draw_cycles,
                &data.title,
                &cycle_runs
            )?;
            figures.push(Figure {
                section: section.clone(),
                file: rel("cycles"),
                caption: format!("Largest error per cycle of the step period (Fig. 15), {}", data.title),
            });
        }
        if has_obstacles {
            both!(&dir.join(format!("{tag}_clearance")), (1100, 500), svg, draw_clearance, &data)?;
            figures.push(Figure {
                section: section.clone(),
                file: rel("clearance"),
                caption: format!("Clearance vs time, {}", data.title),
            });
        }
        // The table's 3D replay and static strip.
        if let (Some(sc), false) = (sc, t.is_nan()) {
            self.table_pages(g, sc, &data, &tag, t)?;
        }
        Ok(())
    }

    /// The 3D replay page and the static strip of one table (step period `t`, tag `tag`).
    fn table_pages(
        &mut self,
        g: &Group<'_>,
        sc: &Scenario,
        data: &GroupData<'_>,
        tag: &str,
        t: f64,
    ) -> anyhow::Result<()> {
        let (scenario, layout, mode) = (g.scenario, g.layout, g.mode);
        let out = self.out;
        let stem = table_stem(scenario, layout, mode, tag);
        let replay_file = format!("replay/{stem}.html");
        let view = TableView { title: data.title.clone(), scenario: sc, layout, runs: data.runs.clone() };
        super::replay::write_page(out, &replay_file, "../assets", Some("../index.html"), &view)?;
        super::strip::write_strip(out, &stem, &view)?;
        self.pages.push(TablePages {
            scenario: scenario.to_string(),
            layout: layout.to_string(),
            plant: mode.to_string(),
            period: crate::sweep::plan::fmt_period(t),
            replay: replay_file,
            strip: format!("strips/{stem}"),
        });
        Ok(())
    }

    /// The largest error against the step period (when there are several), one line a method.
    fn err_vs_period(&mut self, g: &Group<'_>, mine: &[&RunInfo], periods: &[f64]) -> anyhow::Result<()> {
        let mut lines: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
        for r in mine {
            let Some(e) = r.err_after_start_mm else { continue };
            match r.period {
                Some(t) => lines.entry(r.label.clone()).or_default().push((t, e)),
                None => {
                    let pts = lines.entry(r.label.clone()).or_default();
                    pts.extend(periods.iter().map(|t| (*t, e)));
                }
            }
        }
        if periods.len() > 1 {
            let lines = sorted_lines(lines);
            let title = format!("{}, {}, {}", g.scenario, g.layout, g.mode);
            both!(
                &g.dir(self.out).join("err_vs_period"),
                (1000, 550),
                self.svg,
                draw_err_vs_period,
                &title,
                &lines
            )?;
            self.figures.push(Figure {
                section: format!("{}, layout {}, {}", g.scenario, g.layout, g.mode),
                file: g.file("err_vs_period"),
                caption: format!("Largest error against the step period, {title}"),
            });
        }
        Ok(())
    }

    /// The largest error against the drive stiffness, per step period, when the gains vary.
    fn err_vs_stiffness(&mut self, g: &Group<'_>, mine: &[&RunInfo], periods: &[f64]) -> anyhow::Result<()> {
        for t in periods {
            let mut lines: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
            for r in mine.iter().filter(|r| r.period.is_none() || r.period == Some(*t)) {
                let (Some(scale), Some(e)) = (r.gain_scale, r.err_after_start_mm) else { continue };
                lines.entry(r.stiffness_line.clone()).or_default().push((scale, e));
            }
            if !lines.values().any(|p| p.len() > 1) {
                continue;
            }
            let lines = sorted_lines(lines);
            let period = crate::sweep::plan::fmt_period(*t);
            let title = format!("{}, {}, {}, T = {period} s", g.scenario, g.layout, g.mode);
            let name = format!("T{period}_err_vs_stiffness");
            both!(
                &g.dir(self.out).join(&name),
                (1000, 550),
                self.svg,
                draw_err_vs_stiffness,
                &title,
                &lines
            )?;
            self.figures.push(Figure {
                section: format!("{}, layout {}, {}", g.scenario, g.layout, g.mode),
                file: g.file(&name),
                caption: format!("Largest error against drive stiffness, {title}"),
            });
        }
        Ok(())
    }

    /// A fixed layout's (t, psi) feasibility map with the psi traces of its runs on the first
    /// plant (kinematic first) and at the first step period.
    fn psi_map(&mut self, scenario: &str, layout: &str, mine: &[&RunInfo]) -> anyhow::Result<()> {
        let Some(sc) = self.scenarios.get(scenario) else { return Ok(()) };
        let Some(plant) = mine.iter().map(|r| r.plant.clone()).min_by_key(|p| (p != "kinematic", p.clone()))
        else {
            return Ok(());
        };
        let first_period = sc.step_periods_s().first().copied();
        let psi_joint = sc.model.redundancy_joint();
        let mut traces: Vec<(String, Vec<(f64, f64)>)> = mine
            .iter()
            .filter(|r| r.plant == plant && (r.period.is_none() || r.period == first_period))
            .filter_map(|r| {
                let s = self.series.get(&r.series)?;
                Some((r.label.clone(), s.t.iter().zip(&s.q).map(|(t, q)| (*t, q[psi_joint])).collect()))
            })
            .collect();
        traces.sort_by(|a, b| a.0.cmp(&b.0));
        let settings = sc.method_settings_axis().first().map(|(_, s)| *s).unwrap_or_default();
        let map = sc.feasibility(layout, &sc.first_task(), &settings)?;
        let task = planner::methods::Task { map: Some(&map), ..sc.task(layout)? };
        let dir = self.out.join("figures").join(safe(scenario)).join(safe(layout));
        std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let title = format!("{scenario}, layout {layout}, {plant}");
        super::psi_map_figure::write_psi_map(
            &dir.join("psi_map"),
            self.svg,
            &title,
            &task,
            &settings,
            &traces,
        )?;
        self.figures.push(Figure {
            section: format!("{scenario}, layout {layout}, {plant}"),
            file: format!("figures/{}/{}/psi_map", safe(scenario), safe(layout)),
            caption: format!("Feasible psi over the turn and each run's psi, {title}"),
        });
        Ok(())
    }
}
