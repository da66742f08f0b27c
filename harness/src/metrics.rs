//! Metrics of one run: the numbers of the paper's Table 5 and the correctness columns.

use serde::{Deserialize, Serialize};

use crate::closed_loop::RunRecord;

/// Statistics of one stretch of a run (a teaching segment, or the whole circle).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SegmentStats {
    /// Largest time-synchronous position error [mm].
    pub err_max_mm: f64,
    /// RMS position error [mm].
    pub err_rms_mm: f64,
    /// Mean position error [mm].
    pub err_mean_mm: f64,
    /// Largest position error after the start transient (`t >= START_TRANSIENT_S`) [mm]:
    /// the path starts at full speed from rest, which no real drive can follow, so with a
    /// realistic plant the largest error is often set in the first tenth of a second.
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
    /// Largest joint acceleration over one recording tick, after the start transient [rad/s^2].
    pub max_joint_accel_rad_s2: f64,
}

impl SegmentStats {
    fn of(samples: &[&crate::closed_loop::Sample]) -> Self {
        let max =
            |f: &dyn Fn(&crate::closed_loop::Sample) -> f64| samples.iter().map(|s| f(s)).fold(0.0, f64::max);
        let n = samples.len().max(1) as f64;
        let min_clearance = samples.iter().map(|x| x.clearance_m).fold(f64::INFINITY, f64::min);
        let accel = samples
            .windows(2)
            .filter(|w| w[0].t_s >= START_TRANSIENT_S)
            .map(|w| ((w[1].qdot - w[0].qdot) / (w[1].t_s - w[0].t_s).max(1e-12)).amax())
            .fold(0.0, f64::max);
        Self {
            err_max_mm: max(&|x| x.err_m * 1e3),
            err_rms_mm: rms(samples.iter().map(|x| x.err_m * 1e3)),
            err_mean_mm: samples.iter().map(|x| x.err_m * 1e3).sum::<f64>() / n,
            err_max_after_start_mm: samples
                .iter()
                .filter(|x| x.t_s >= START_TRANSIENT_S)
                .map(|x| x.err_m * 1e3)
                .fold(0.0, f64::max),
            path_err_max_mm: max(&|x| x.path_err_m * 1e3),
            ori_err_max_deg: max(&|x| x.ori_err_rad.to_degrees()),
            min_clearance_mm: min_clearance.is_finite().then_some(min_clearance * 1e3),
            contacts: samples.iter().filter(|x| x.contacts > 0).count(),
            max_joint_speed_rad_s: max(&|x| x.qdot.amax()),
            max_joint_accel_rad_s2: accel,
        }
    }
}

/// The summary of a run: the whole circle's statistics (flattened into the JSON), the
/// correctness columns, and each teaching segment's statistics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// The whole circle as one stretch.
    #[serde(flatten)]
    pub whole: SegmentStats,
    /// Whether the full circle was run.
    pub completed: bool,
    /// No contact at any recorded instant.
    pub collision_free: bool,
    /// Every joint inside its limits at every recorded instant (1e-6 rad tolerance).
    pub limits_respected: bool,
    /// Per teaching segment.
    pub segments: Vec<SegmentStats>,
}

/// Start-from-rest window left out of the acceleration metric and of `err_max_after_start_mm` [s].
pub const START_TRANSIENT_S: f64 = 1.0;

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
    if n == 0 { 0.0 } else { (sum / n as f64).sqrt() }
}

impl Metrics {
    /// Metrics of `record` for `teaching_points` segments of a turn lasting `duration_s`.
    pub fn of(record: &RunRecord, model: &planner::Model, teaching_points: usize, duration_s: f64) -> Self {
        let all: Vec<_> = record.samples.iter().collect();
        let whole = SegmentStats::of(&all);
        let segment_s = duration_s / teaching_points as f64;
        let segments = (0..teaching_points)
            .map(|k| {
                let (a, b) = (k as f64 * segment_s, (k + 1) as f64 * segment_s);
                let last = k + 1 == teaching_points;
                let inside: Vec<_> = all
                    .iter()
                    .copied()
                    .filter(|x| x.t_s >= a - 1e-9 && (x.t_s < b - 1e-9 || (last && x.t_s <= b + 1e-9)))
                    .collect();
                SegmentStats::of(&inside)
            })
            .collect();
        let limits_respected = all.iter().all(|x| {
            (0..planner::DOF).all(|i| {
                let l = model.limits(i);
                x.q[i] >= l.lower - 1e-6 && x.q[i] <= l.upper + 1e-6
            })
        });
        Self {
            whole,
            completed: record.completed,
            collision_free: whole.contacts == 0,
            limits_respected,
            segments,
        }
    }
}
