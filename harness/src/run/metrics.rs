//! Metrics of one run: the numbers of the paper's Table 5 and the correctness columns.

use serde::{Deserialize, Serialize};

pub use super::cycles::CycleStats;
use super::cycles::{cycles_of, rms};
pub use super::marks::RunMarks;
use super::record::RunRecord;

/// Statistics of one stretch of a run (a teaching segment, or the whole circle).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SegmentStats {
    /// Largest time-synchronous position error [mm].
    pub err_max_mm: f64,
    /// RMS position error [mm].
    pub err_rms_mm: f64,
    /// Mean position error [mm].
    pub err_mean_mm: f64,
    /// Largest position error after the start transient (from the run's
    /// `start_transient_s`, the drive's settling after the start step: `super::settling`;
    /// 0 for exact integration) [mm]: the path starts at full speed from rest, which no real
    /// drive can follow, so with a realistic plant the largest error is often set in the
    /// first tenth of a second.
    pub err_max_after_start_mm: f64,
    /// Largest distance of the tool from the circle [mm].
    pub path_err_max_mm: f64,
    /// Largest orientation error [deg].
    pub ori_err_max_deg: f64,
    /// Smallest link-obstacle clearance [mm] (`None` without obstacles).
    pub min_clearance_mm: Option<f64>,
    /// Recorded instants with a link in contact.
    pub contacts: usize,
    /// Largest measured joint speed [rad/s].
    pub max_joint_speed_rad_s: f64,
    /// RMS of the measured joint speeds over the recorded instants and the joints [rad/s]: the
    /// "overall amplitude of angular velocities" of the paper's Fig. 18.
    pub joint_speed_rms_rad_s: f64,
    /// Largest joint acceleration over one recording tick, after the start transient
    /// (`err_max_after_start_mm`'s) and never over the first tick, the step from rest that
    /// exact integration takes at once [rad/s^2].
    pub max_joint_accel_rad_s2: f64,
}

impl SegmentStats {
    fn of(samples: &[&super::record::Sample], start_s: f64) -> Self {
        let max =
            |f: &dyn Fn(&super::record::Sample) -> f64| samples.iter().map(|s| f(s)).fold(0.0, f64::max);
        let n = samples.len().max(1) as f64;
        let min_clearance = samples.iter().map(|x| x.clearance_m).fold(f64::INFINITY, f64::min);
        let accel = samples
            .windows(2)
            .filter(|w| w[0].t_s >= start_s && w[0].t_s > 0.0)
            .map(|w| ((w[1].qdot - w[0].qdot) / (w[1].t_s - w[0].t_s).max(1e-12)).amax())
            .fold(0.0, f64::max);
        Self {
            err_max_mm: max(&|x| x.err_m * 1e3),
            err_rms_mm: rms(samples.iter().map(|x| x.err_m * 1e3)),
            err_mean_mm: samples.iter().map(|x| x.err_m * 1e3).sum::<f64>() / n,
            err_max_after_start_mm: samples
                .iter()
                .filter(|x| x.t_s >= start_s)
                .map(|x| x.err_m * 1e3)
                .fold(0.0, f64::max),
            path_err_max_mm: max(&|x| x.path_err_m * 1e3),
            ori_err_max_deg: max(&|x| x.ori_err_rad.to_degrees()),
            min_clearance_mm: min_clearance.is_finite().then_some(min_clearance * 1e3),
            contacts: samples.iter().filter(|x| x.contacts > 0).count(),
            max_joint_speed_rad_s: max(&|x| x.qdot.amax()),
            joint_speed_rms_rad_s: rms(samples.iter().flat_map(|x| x.qdot.iter().copied())),
            max_joint_accel_rad_s2: accel,
        }
    }
}

/// The summary of a completed run: the whole circle's statistics (flattened into the JSON),
/// the correctness columns, and each teaching segment's statistics. A run that failed has no
/// metrics at all ([`Metrics::of`] gives `None`): nothing of a failed run may read as a result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// The whole circle as one stretch.
    #[serde(flatten)]
    pub whole: SegmentStats,
    /// No contact at any recorded instant.
    pub collision_free: bool,
    /// Every joint inside its limits at every recorded instant, by more than
    /// [`LIMIT_TOLERANCE_RAD`]: a joint held at its limit does not respect it.
    pub limits_respected: bool,
    /// Recorded instants with a joint at or outside its limits.
    pub limit_violations: usize,
    /// The first of them: joint, value, limit, time, segment and share of the circle.
    pub first_limit_violation: Option<String>,
    /// Checked instants (every [`BRANCH_EVERY`]-th recorded one) at which the arm's IK branch (`planner::Model::branch_at`: the
    /// closed form's solution that the configuration is, or the sign pattern of shoulder,
    /// elbow and wrist for the numerical IK) differs from the last determined one: the arm
    /// switched posture, which the methods never ask for (they keep the start's branch).
    pub branch_jumps: usize,
    /// The first of them: the branches, time, segment and share of the circle.
    pub first_branch_jump: Option<String>,
    /// Per teaching segment.
    pub segments: Vec<SegmentStats>,
    /// Per piece of a path other than the circle (lines, arcs, blends; `pieces.csv`): the
    /// samples whose target lies on the piece. Empty on the circle.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub pieces: Vec<SegmentStats>,
    /// Per cycle of the run's step period (the paper's Fig. 15: the error cycle by cycle).
    pub cycles: Vec<CycleStats>,
    /// Contacts, the safety distance, clamped commands, the planner's process and labels.
    #[serde(flatten)]
    pub marks: RunMarks,
}

/// How close to a limit a joint counts as at it [rad]: a joint held by the simulator's limit
/// constraint reads its limit to this, and no planner's deliberate approach comes closer.
pub const LIMIT_TOLERANCE_RAD: f64 = 1e-6;

/// The first joint of `q` at or outside its limits (within the tolerance of a limit, or past
/// it): index, value and the limit. A joint held at its limit is not inside it: the
/// simulator's limit constraint stops a joint that is driven on at exactly its limit (a run
/// that the kinematic mode shows leaving the limits reads `q = limit` for as long in physics),
/// and a real arm's controller stops the motion there (the Panda's joint-limit reflex).
fn at_or_outside_limits(model: &planner::Model, q: &planner::JointVector) -> Option<(usize, f64, f64)> {
    (0..planner::DOF).find_map(|i| {
        let l = model.limits(i);
        if q[i] <= l.lower + LIMIT_TOLERANCE_RAD {
            Some((i, q[i], l.lower))
        } else if q[i] >= l.upper - LIMIT_TOLERANCE_RAD {
            Some((i, q[i], l.upper))
        } else {
            None
        }
    })
}

/// Where `v` is against `limit` (within [`LIMIT_TOLERANCE_RAD`]: "at").
fn against_limit(v: f64, limit: f64) -> String {
    if (v - limit).abs() <= LIMIT_TOLERANCE_RAD {
        format!("at its limit {limit:.4} rad")
    } else {
        format!(
            "{:.4} rad {} its limit {limit:.4} rad",
            (v - limit).abs(),
            if v > limit { "above" } else { "below" }
        )
    }
}

impl Metrics {
    /// Metrics of `record` on the circle of `task`, or `None` when the run did not complete
    /// (an error, an interruption): a failed run has no metrics.
    pub fn of(record: &RunRecord, task: &planner::methods::Task<'_>) -> Option<Self> {
        if !record.completed || record.error.is_some() {
            return None;
        }
        let model = task.model;
        let all: Vec<_> = record.samples.iter().collect();
        let start_s = record.start_transient_s;
        let whole = SegmentStats::of(&all, start_s);
        let teaching_points = task.teaching_points;
        // Teaching segments equally long in time on the circle (and at constant speed), else
        // between the teaching instants.
        let segment_s = task.path.duration_s() / teaching_points as f64;
        let knots = task.path.teaching_times(teaching_points);
        let bounds = |k: usize| {
            if task.path.uniform_knots() {
                (k as f64 * segment_s, (k + 1) as f64 * segment_s)
            } else {
                (knots[k], knots[k + 1])
            }
        };
        let stretch = |a: f64, b: f64, last: bool| {
            let inside: Vec<_> = all
                .iter()
                .copied()
                .filter(|x| x.t_s >= a - 1e-9 && (x.t_s < b - 1e-9 || (last && x.t_s <= b + 1e-9)))
                .collect();
            SegmentStats::of(&inside, start_s)
        };
        let segments = (0..teaching_points)
            .map(|k| {
                let (a, b) = bounds(k);
                stretch(a, b, k + 1 == teaching_points)
            })
            .collect();
        let spans = task.path.piece_spans_s();
        let pieces =
            spans.windows(2).enumerate().map(|(k, w)| stretch(w[0], w[1], k + 2 == spans.len())).collect();
        let place = |t: f64| task.path.place(t, teaching_points);
        let mut limit_violations = 0;
        let mut first_limit_violation = None;
        for x in &all {
            if let Some((i, v, limit)) = at_or_outside_limits(model, &x.q) {
                limit_violations += 1;
                first_limit_violation.get_or_insert_with(|| {
                    format!(
                        "joint {} at {v:.4} rad, {} at {}",
                        model.joints()[i].name,
                        against_limit(v, limit),
                        place(x.t_s)
                    )
                });
            }
        }
        let (branch_jumps, first_branch_jump) = branch_jumps(model, &all, &place);
        let cycles = cycles_of(&all, record.cycle_s, task.path.duration_s());
        let marks = RunMarks::of(record, whole.contacts, whole.err_max_mm, &place, task.path.kind());
        Some(Self {
            whole,
            collision_free: whole.contacts == 0,
            limits_respected: limit_violations == 0,
            limit_violations,
            first_limit_violation,
            branch_jumps,
            first_branch_jump,
            segments,
            pieces,
            cycles,
            marks,
        })
    }

    /// What flags this run as not a plain result, one phrase each (empty for a clean run): a
    /// contact with an obstacle, joint limits reached or left, IK branch jumps.
    pub fn flags(&self) -> Vec<String> {
        let mut out: Vec<String> = self.marks.first_contact.iter().cloned().collect();
        if let Some(first) = &self.first_limit_violation {
            out.push(format!(
                "joint limits reached or left at {} recorded instants, first: {first}",
                self.limit_violations
            ));
        }
        if let Some(first) = &self.first_branch_jump {
            out.push(format!("IK branch changed {} times, first: {first}", self.branch_jumps));
        }
        out.extend(self.marks.flags());
        out
    }

    /// Table 5's flags column: short tokens of the flags and the marks (`contact 1164`,
    /// `limits 12`, `branch 1`, `safety 14.7 mm`, `clamped 1`, `process`).
    pub fn tokens(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.marks.first_contact.is_some() {
            out.push(format!("contact {}", self.whole.contacts));
        }
        if self.limit_violations > 0 {
            out.push(format!("limits {}", self.limit_violations));
        }
        if self.branch_jumps > 0 {
            out.push(format!("branch {}", self.branch_jumps));
        }
        out.extend(self.marks.tokens(self.whole.min_clearance_mm));
        out
    }
}

/// Changes of the IK branch between consecutive recorded instants. Near a branch boundary
/// (the wrist or elbow straight, the wrist centre over the shoulder axis) the sign pattern is
/// undetermined, so the branch is compared only between instants that are clearly inside one
/// (a hysteresis: the branch held is the last clearly determined one).
fn branch_jumps(
    model: &planner::Model,
    samples: &[&super::record::Sample],
    place: &dyn Fn(f64) -> String,
) -> (usize, Option<String>) {
    let mut held: Option<planner::Branch> = None;
    let mut jumps = 0;
    let mut first = None;
    // Every `BRANCH_EVERY`-th instant: a posture change cannot come and go between two of
    // them without joint speeds the other columns show.
    for x in samples.iter().step_by(BRANCH_EVERY) {
        let Some(b) = model.branch_near(&x.q, BRANCH_MARGIN, held) else { continue };
        if let Some(h) = held
            && h != b
        {
            jumps += 1;
            first.get_or_insert_with(|| format!("{h} to {b} at {}", place(x.t_s)));
        }
        held = Some(b);
    }
    (jumps, first)
}

/// Recorded instants between two branch checks (50 ms at the default recording tick).
pub const BRANCH_EVERY: usize = 5;

/// How clearly inside a branch a configuration of an arm on the numerical IK must be for its
/// branch to count (the normalised sign quantities of `planner::Model::branch_of_clear`).
pub const BRANCH_MARGIN: f64 = 0.02;

/// The numbers of a run that a search may name as objective or constraint (`harness tune`):
/// the columns of runs.csv's `all` row, each with whether it is a yes/no (read as 1 or 0).
pub const RUN_METRICS: [(&str, bool); 30] = [
    ("err_max_mm", false),
    ("err_rms_mm", false),
    ("err_mean_mm", false),
    ("err_max_after_start_mm", false),
    ("path_err_max_mm", false),
    ("ori_err_max_deg", false),
    ("min_clearance_mm", false),
    ("contacts", false),
    ("max_joint_speed_rad_s", false),
    ("joint_speed_rms_rad_s", false),
    ("max_joint_accel_rad_s2", false),
    ("max_torque_ratio", false),
    ("torque_saturations", false),
    ("accel_limit_violations", false),
    ("jerk_limit_violations", false),
    ("limit_violations", false),
    ("branch_jumps", false),
    ("psi_jumps", false),
    ("singular_commands", false),
    ("clamped_commands", false),
    ("completed", true),
    ("collision_free", true),
    ("limits_respected", true),
    ("safety_respected", true),
    ("process_clean", true),
    ("drive_unsaturated", true),
    ("within_effort", true),
    ("plausible", true),
    ("flagged", true),
    ("marked", true),
];

/// Whether `name` is one of [`RUN_METRICS`].
pub fn is_run_metric(name: &str) -> bool {
    RUN_METRICS.iter().any(|(k, _)| *k == name)
}

/// The value of metric `name` ([`RUN_METRICS`]) for one run: `None` when the run failed (a
/// failed run has no metric, only `completed` = 0), when the metric is not measured on this
/// plant (`max_torque_ratio` of the ideal drive) or the name is unknown. The smallest clearance
/// of a layout without obstacles is infinite.
pub fn run_metric(record: &RunRecord, metrics: Option<&Metrics>, name: &str) -> Option<f64> {
    let yes = |b: bool| if b { 1.0 } else { 0.0 };
    if name == "completed" {
        return Some(yes(metrics.is_some()));
    }
    let m = metrics?;
    let w = &m.whole;
    Some(match name {
        "err_max_mm" => w.err_max_mm,
        "err_rms_mm" => w.err_rms_mm,
        "err_mean_mm" => w.err_mean_mm,
        "err_max_after_start_mm" => w.err_max_after_start_mm,
        "path_err_max_mm" => w.path_err_max_mm,
        "ori_err_max_deg" => w.ori_err_max_deg,
        "min_clearance_mm" => w.min_clearance_mm.unwrap_or(f64::INFINITY),
        "contacts" => w.contacts as f64,
        "max_joint_speed_rad_s" => w.max_joint_speed_rad_s,
        "joint_speed_rms_rad_s" => w.joint_speed_rms_rad_s,
        "max_joint_accel_rad_s2" => w.max_joint_accel_rad_s2,
        "max_torque_ratio" => record.max_torque_ratio?,
        "torque_saturations" => record.torque_saturations as f64,
        "accel_limit_violations" => record.accel_limit_violations as f64,
        "jerk_limit_violations" => record.jerk_limit_violations as f64,
        "limit_violations" => m.limit_violations as f64,
        "branch_jumps" => m.branch_jumps as f64,
        "psi_jumps" => record.psi_jumps as f64,
        "singular_commands" => record.singular_commands as f64,
        "clamped_commands" => record.clamped_commands as f64,
        "collision_free" => yes(m.collision_free),
        "limits_respected" => yes(m.limits_respected),
        "safety_respected" => yes(m.marks.inside_safety_distance.is_none() && m.collision_free),
        "process_clean" => yes(m.marks.process.is_empty()),
        "drive_unsaturated" => yes(m.marks.saturated.is_none()),
        "within_effort" => yes(m.marks.over_effort.is_none()),
        "plausible" => yes(m.marks.implausible.is_none()),
        "flagged" => yes(!m.flags().is_empty()),
        "marked" => yes(!m.marks.marks().is_empty()),
        _ => return None,
    })
}
