//! `study.csv` and `study.md`: the paper's comparison (the common method's largest error over
//! the configuration-plane methods') along the axis of every scenario with a `[study]` table
//! (`crate::scenario::study`), so that a reproduction states how much each guessed or chosen
//! setting moves the headline ratio instead of quoting one value of it (docs/REPRODUCTION.md).
//!
//! For each study scenario, each value of its axis and each context (layout, plant, step
//! period, circle, teaching points; the axis's own field left out), the row pairs the runs of
//! `common`, `cp` and `cp-opt` of that context and value (a method that does not depend on
//! the axis, such as `common` on the step period, pairs with every value). The error compared
//! is Table 5's ranking column, the largest error after the start transient. A failed run gives
//! no ratio, and a flagged run's ratio is marked, never silently used.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context;
use planner::methods::MethodKind;

use super::tables::method_label;
use crate::run::series::fixed;
use crate::scenario::Scenario;
use crate::scenario::study::StudySection;
use crate::sweep::execute::RunResult;
use crate::sweep::plan::fmt_period;

/// One compared value of a study.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyRow {
    /// The study scenario's name.
    pub scenario: String,
    /// Its choice (`[study] choice`).
    pub choice: String,
    /// The axis value, as printed.
    pub value: String,
    /// The axis value as a number, when it is one (for the figures).
    pub value_num: Option<f64>,
    /// Where the value was compared: the other fields (layout, plant, T).
    pub context: String,
    /// Ids of the three runs (common, cp, cp-opt).
    pub ids: [String; 3],
    /// Labels of the three runs (Table 5's).
    pub labels: [String; 3],
    /// Their largest errors after the start transient [mm] (`None`: failed).
    pub errors_mm: [Option<f64>; 3],
    /// Whether each run is flagged.
    pub flagged: [bool; 3],
    /// Each run's cycles and joint speeds (`None`: failed).
    pub digests: [Option<Digest>; 3],
}

/// What the paper's Fig. 15 and Fig. 18 show of a run: its cycles with and without obstacle
/// avoidance, and the amplitude of its joint speeds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Digest {
    /// Cycles in which obstacle avoidance moved psi, and the others.
    pub cycles: [usize; 2],
    /// The median of the cycles' largest errors, over each of the two kinds [mm] (`None` when
    /// there are none of that kind).
    pub median_err_mm: [Option<f64>; 2],
    /// RMS joint speed over the turn [rad/s].
    pub joint_speed_rms_rad_s: f64,
    /// Largest joint speed [rad/s].
    pub joint_speed_max_rad_s: f64,
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) })
}

fn digest(r: &RunResult) -> Option<Digest> {
    let m = r.metrics.as_ref()?;
    let kind = |avoiding: bool| -> Vec<f64> {
        m.cycles.iter().filter(|c| c.avoidance == avoiding).map(|c| c.err_max_mm).collect()
    };
    let (a, o) = (kind(true), kind(false));
    Some(Digest {
        cycles: [a.len(), o.len()],
        median_err_mm: [median(a), median(o)],
        joint_speed_rms_rad_s: m.whole.joint_speed_rms_rad_s,
        joint_speed_max_rad_s: m.whole.max_joint_speed_rad_s,
    })
}

impl StudyRow {
    /// common / cp and common / cp-opt (`None` when a run failed).
    pub fn ratios(&self) -> [Option<f64>; 2] {
        let [c, cp, opt] = self.errors_mm;
        let ratio = |d: Option<f64>| Some(c? / d.filter(|d| *d > 0.0)?);
        [ratio(cp), ratio(opt)]
    }
}

/// A run's field that studies compare along: its value as printed and as a number (`None`
/// when the run does not depend on it, so that it pairs with every value).
fn axis_value(r: &RunResult, sc: &Scenario, axis: &str) -> Option<(String, Option<f64>)> {
    let num = |v: f64, shown: String| Some((shown, Some(v)));
    match axis {
        "radius_m" => {
            let radius = sc.task_paths[r.plan.task.path].radius_m()?;
            num(radius, format!("{radius:.3}"))
        }
        "speed_m_s" => num(r.plan.task.speed_m_s, format!("{}", r.plan.task.speed_m_s)),
        "teaching_points" => {
            let n = r.plan.task.teaching_points;
            num(n as f64, n.to_string())
        }
        "step_period_s" => r.plan.step_period_s.and_then(|t| num(t, fmt_period(t))),
        "layout" => Some((r.plan.layout.clone(), None)),
        "plant" => Some((r.plan.plant.clone(), None)),
        key => {
            let v = r.plan.method.reads(key).then(|| r.plan.settings.get(key)).flatten()?;
            let n = match &v {
                planner::methods::TunableValue::Real(x) => Some(*x),
                planner::methods::TunableValue::Integer(x) => Some(*x as f64),
                _ => None,
            };
            Some((v.cell(), n))
        }
    }
}

/// A run's context: the fields a study holds fixed (the axis's own left out, `None` for a run
/// that does not depend on the step period).
fn context(r: &RunResult, axis: &str) -> [Option<String>; 5] {
    let keep = |field: &str, v: String| (axis != field).then_some(v);
    [
        keep("layout", r.plan.layout.clone()),
        keep("plant", r.plan.plant.clone()),
        if axis == "step_period_s" { None } else { r.plan.step_period_s.map(fmt_period) },
        keep("radius_m", r.plan.task.path.to_string()),
        keep("teaching_points", r.plan.task.teaching_points.to_string()),
    ]
}

fn matches(a: &[Option<String>; 5], b: &[Option<String>; 5]) -> bool {
    a.iter().zip(b).all(|(x, y)| x.is_none() || y.is_none() || x == y)
}

/// The rows of one study scenario `si`.
fn rows_of(si: usize, sc: &Scenario, study: &StudySection, results: &[RunResult]) -> Vec<StudyRow> {
    let mine: Vec<&RunResult> = results.iter().filter(|r| r.plan.scenario == si).collect();
    let of = |m: MethodKind| mine.iter().copied().filter(move |r| r.plan.method == m);
    // Values in the order the runs give them (numbers ascending, names as they come).
    let mut values: Vec<(String, Option<f64>)> = Vec::new();
    for r in &mine {
        if let Some(v) = axis_value(r, sc, &study.axis)
            && !values.contains(&v)
        {
            values.push(v);
        }
    }
    if values.iter().all(|(_, n)| n.is_some()) {
        values.sort_by(|a, b| a.1.unwrap_or(0.0).total_cmp(&b.1.unwrap_or(0.0)));
    }
    let contexts: BTreeSet<[Option<String>; 5]> =
        of(MethodKind::CpOpt).map(|r| context(r, &study.axis)).collect();
    let mut rows = Vec::new();
    for ctx in &contexts {
        for (value, value_num) in &values {
            let pick = |m: MethodKind| -> Vec<&RunResult> {
                of(m)
                    .filter(|r| matches(&context(r, &study.axis), ctx))
                    .filter(|r| axis_value(r, sc, &study.axis).is_none_or(|(v, _)| &v == value))
                    .collect()
            };
            for c in pick(MethodKind::Common) {
                for cp in pick(MethodKind::Cp) {
                    for opt in pick(MethodKind::CpOpt) {
                        let runs = [c, cp, opt];
                        rows.push(StudyRow {
                            scenario: sc.name.clone(),
                            choice: study.choice.clone(),
                            value: value.clone(),
                            value_num: *value_num,
                            context: describe_context(ctx),
                            ids: runs.map(|r| r.plan.id.clone()),
                            labels: runs.map(method_label),
                            errors_mm: runs
                                .map(|r| r.metrics.as_ref().map(|m| m.whole.err_max_after_start_mm)),
                            flagged: runs.map(|r| r.metrics.as_ref().is_some_and(|m| !m.flags().is_empty())),
                            digests: runs.map(digest),
                        });
                    }
                }
            }
        }
    }
    rows
}

/// `layout frame, kinematic, T = 0.75 s` (the circle and teaching points are in the labels).
fn describe_context(ctx: &[Option<String>; 5]) -> String {
    let mut parts = Vec::new();
    if let Some(l) = &ctx[0] {
        parts.push(format!("layout {l}"));
    }
    if let Some(p) = &ctx[1] {
        parts.push(p.clone());
    }
    if let Some(t) = &ctx[2] {
        parts.push(format!("T = {t} s"));
    }
    parts.join(", ")
}

/// Every study row of the sweep, in scenario order.
pub fn rows(results: &[RunResult], scenarios: &[Scenario]) -> Vec<StudyRow> {
    scenarios
        .iter()
        .enumerate()
        .filter_map(|(si, sc)| sc.file.study.as_ref().map(|st| rows_of(si, sc, st, results)))
        .flatten()
        .collect()
}

/// Columns of `study.csv`.
pub const STUDY_COLUMNS: [&str; 15] = [
    "scenario",
    "choice",
    "value",
    "context",
    "common_label",
    "cp_label",
    "cp_opt_label",
    "common_err_mm",
    "cp_err_mm",
    "cp_opt_err_mm",
    "common_over_cp",
    "common_over_cp_opt",
    "common_flagged",
    "cp_flagged",
    "cp_opt_flagged",
];

fn ratio_text(v: Option<f64>, flagged: bool) -> String {
    match v {
        None => "failed".into(),
        Some(r) if flagged => format!("{r:.1} (flagged)"),
        Some(r) => format!("{r:.1}"),
    }
}

/// `lo - hi` of the ratios that are numbers, or `-`.
fn span(values: impl Iterator<Item = Option<f64>>) -> String {
    let v: Vec<f64> = values.flatten().collect();
    if v.is_empty() {
        return "-".into();
    }
    let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(*x), b.max(*x)));
    if (hi - lo).abs() < 0.05 { format!("{lo:.1}") } else { format!("{lo:.1} - {hi:.1}") }
}

/// Writes `study.csv` and `study.md` when the sweep has study scenarios; returns whether it did.
///
/// # Errors
/// I/O errors.
pub fn write(
    csv_path: &Path,
    md_path: &Path,
    results: &[RunResult],
    scenarios: &[Scenario],
) -> anyhow::Result<bool> {
    let rows = rows(results, scenarios);
    if !scenarios.iter().any(|s| s.file.study.is_some()) {
        return Ok(false);
    }
    let mut w =
        csv::Writer::from_path(csv_path).with_context(|| format!("cannot write {}", csv_path.display()))?;
    w.write_record(STUDY_COLUMNS)?;
    for r in &rows {
        let [a, b] = r.ratios();
        let cell = |v: Option<f64>| v.map_or_else(String::new, |v| fixed(v, 6));
        let mut row = vec![r.scenario.clone(), r.choice.clone(), r.value.clone(), r.context.clone()];
        row.extend(r.labels.iter().cloned());
        row.extend(r.errors_mm.map(cell));
        row.extend([cell(a), cell(b)]);
        row.extend(r.flagged.map(|f| f.to_string()));
        w.write_record(&row)?;
    }
    w.flush()?;
    std::fs::write(md_path, markdown(&rows, scenarios))
        .with_context(|| format!("cannot write {}", md_path.display()))?;
    Ok(true)
}

/// The study as Markdown: the summary table (one row per choice: the paper's words, ours, whose,
/// the ratios' range and at our default), then one table per choice.
pub fn markdown(rows: &[StudyRow], scenarios: &[Scenario]) -> String {
    let mut md = String::from(
        "| choice | the paper says | our choice | whose | common / cp | common / cp-opt | at our choice (cp, cp-opt) | within the paper's range (cp; cp-opt) |\n| --- | --- | --- | --- | ---: | ---: | ---: | --- |\n",
    );
    let studies: Vec<(&Scenario, &StudySection)> =
        scenarios.iter().filter_map(|s| s.file.study.as_ref().map(|st| (s, st))).collect();
    for (sc, st) in &studies {
        write_summary_row(&mut md, rows, sc, st);
    }
    for (sc, st) in &studies {
        write_choice_table(&mut md, rows, sc, st);
    }
    for (sc, _) in studies.iter().filter(|(_, st)| st.cycles) {
        write_cycles_table(&mut md, rows, sc);
    }
    md
}

/// One choice's row of the summary table: the paper's words, ours, whose, the ratios' range,
/// their values at our default and where they lie within the paper's claim.
fn write_summary_row(md: &mut String, rows: &[StudyRow], sc: &Scenario, st: &StudySection) {
    let mine: Vec<&StudyRow> = rows.iter().filter(|r| r.scenario == sc.name).collect();
    let at_default: Vec<&&StudyRow> =
        mine.iter().filter(|r| st.default.as_deref() == Some(r.value.as_str())).collect();
    let default_cell = if at_default.is_empty() {
        "-".to_string()
    } else {
        at_default
            .iter()
            .map(|r| {
                let [a, b] = r.ratios();
                format!(
                    "{}, {}",
                    ratio_text(a, r.flagged[0] || r.flagged[1]),
                    ratio_text(b, r.flagged[0] || r.flagged[2])
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    // The values (and where) at which a ratio lies within the paper's claim.
    let several = mine.iter().map(|r| &r.context).collect::<BTreeSet<_>>().len() > 1;
    let within = |k: usize| -> String {
        let Some([lo, hi]) = st.paper_ratio else { return "-".into() };
        let hits: Vec<String> = mine
            .iter()
            .filter(|r| r.ratios()[k].is_some_and(|v| v >= lo && v <= hi))
            .map(|r| if several { format!("{} ({})", r.value, r.context) } else { r.value.clone() })
            .collect();
        if hits.is_empty() { "none".into() } else { hits.join(", ") }
    };
    let _ = writeln!(
        md,
        "| {} | \"{}\" | {} | {} | {} | {} | {} | {}; {} |",
        st.choice,
        st.paper.replace('|', "/"),
        st.ours.replace('|', "/"),
        st.whose.name(),
        span(mine.iter().map(|r| r.ratios()[0])),
        span(mine.iter().map(|r| r.ratios()[1])),
        default_cell,
        within(0),
        within(1)
    );
}

/// One choice's own table: per value and context, the three runs, their errors and the two
/// ratios, our default marked.
fn write_choice_table(md: &mut String, rows: &[StudyRow], sc: &Scenario, st: &StudySection) {
    let _ = writeln!(md, "\n### {} (`{}`, axis `{}`)\n", st.choice, sc.name, st.axis);
    md.push_str("| value | where | common | cp | cp-opt | common [mm] | cp [mm] | cp-opt [mm] | common / cp | common / cp-opt |\n| --- | --- | --- | --- | --- | ---: | ---: | ---: | ---: | ---: |\n");
    for r in rows.iter().filter(|r| r.scenario == sc.name) {
        let [a, b] = r.ratios();
        let err = |k: usize| {
            r.errors_mm[k].map_or_else(
                || "failed".into(),
                |e| {
                    if r.flagged[k] { format!("{e:.3} (flagged)") } else { format!("{e:.3}") }
                },
            )
        };
        let mark = if st.default.as_deref() == Some(r.value.as_str()) { " (default)" } else { "" };
        let _ = writeln!(
            md,
            "| {}{mark} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.value,
            r.context,
            r.labels[0],
            r.labels[1],
            r.labels[2],
            err(0),
            err(1),
            err(2),
            ratio_text(a, r.flagged[0] || r.flagged[1]),
            ratio_text(b, r.flagged[0] || r.flagged[2]),
        );
    }
}

/// The cycles and joint speeds of a study that asks for them (the paper's Fig. 15 and Fig.
/// 18), one line per run.
fn write_cycles_table(md: &mut String, rows: &[StudyRow], sc: &Scenario) {
    let _ = writeln!(
        md,
        "\n### Cycles and joint speeds (`{}`, the paper's Fig. 15 and Fig. 18)\n\nPer run: the cycles of the step period in which obstacle avoidance moved psi and the others, the median of their largest errors, and the joint speeds' RMS and peak over the turn.\n",
        sc.name
    );
    md.push_str("| value | where | method | avoidance cycles | other cycles | median err, avoidance [mm] | median err, others [mm] | joint speed RMS [rad/s] | peak [rad/s] |\n| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |\n");
    let mut seen = BTreeSet::new();
    for r in rows.iter().filter(|r| r.scenario == sc.name) {
        for k in 0..3 {
            // A run that does not depend on the axis pairs with every value: once is enough.
            if !seen.insert((r.context.clone(), r.ids[k].clone())) {
                continue;
            }
            let Some(d) = r.digests[k] else {
                let _ = writeln!(md, "| {} | {} | {} | failed | | | | | |", r.value, r.context, r.labels[k]);
                continue;
            };
            let med = |v: Option<f64>| v.map_or_else(|| "-".into(), |e| format!("{e:.3}"));
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {:.4} | {:.4} |",
                r.value,
                r.context,
                r.labels[k],
                d.cycles[0],
                d.cycles[1],
                med(d.median_err_mm[0]),
                med(d.median_err_mm[1]),
                d.joint_speed_rms_rad_s,
                d.joint_speed_max_rad_s
            );
        }
    }
}
