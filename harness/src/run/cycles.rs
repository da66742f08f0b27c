//! A run's cycles of its step period ([`CycleStats`]): computed from the recorded instants
//! with the metrics, and their CSV form (`cycles.csv` of `harness run`, the columns the sweep's
//! `cycles.csv` shares). Per cycle: the largest error, the psi change, the joint-speed
//! amplitude and whether obstacle avoidance moved psi (the paper's Fig. 15 and Fig. 18).

use std::path::Path;

use anyhow::Context;
use serde::{Deserialize, Serialize};

use super::record::Sample;
use super::series::fixed;

/// One cycle of the step period: `[k T, (k + 1) T)` (the last one ends with the turn).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CycleStats {
    /// Which cycle, from 1.
    pub cycle: usize,
    /// When it starts [s].
    pub start_s: f64,
    /// Largest time-synchronous position error in it [mm].
    pub err_max_mm: f64,
    /// Psi at its end minus psi at its start [rad].
    pub psi_change_rad: f64,
    /// Largest measured joint speed in it [rad/s].
    pub joint_speed_max_rad_s: f64,
    /// RMS of the measured joint speeds in it, over instants and joints [rad/s].
    pub joint_speed_rms_rad_s: f64,
    /// Whether obstacle avoidance shaped a command in force during it (psi moved for an
    /// obstacle, or `diffik`'s null-space task pushed a link away: `planner::methods::Command::avoiding`).
    pub avoidance: bool,
}

/// Root mean square of `values` (0 for none).
pub(super) fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
    if n == 0 { 0.0 } else { (sum / n as f64).sqrt() }
}

/// The cycles of `samples` (in time order) at period `cycle_s`.
pub(super) fn cycles_of(samples: &[&Sample], cycle_s: f64, duration_s: f64) -> Vec<CycleStats> {
    if !(cycle_s > 0.0) || samples.is_empty() {
        return Vec::new();
    }
    let count = ((duration_s / cycle_s) - 1e-9).ceil().max(1.0) as usize;
    let mut out = Vec::with_capacity(count);
    let mut i = 0;
    for k in 0..count {
        let (a, b) = (k as f64 * cycle_s, (k + 1) as f64 * cycle_s);
        let last = k + 1 == count;
        let from = i;
        while i < samples.len() && (samples[i].t_s < b - 1e-9 || last) {
            i += 1;
        }
        let inside = &samples[from..i];
        let Some(first) = inside.first() else { continue };
        // Psi at the cycle's end: the next cycle's first instant, or the turn's last.
        let end = samples.get(i).unwrap_or(inside.last().expect("not empty"));
        out.push(CycleStats {
            cycle: k + 1,
            start_s: a,
            err_max_mm: inside.iter().map(|x| x.err_m * 1e3).fold(0.0, f64::max),
            psi_change_rad: end.psi_rad - first.psi_rad,
            joint_speed_max_rad_s: inside.iter().map(|x| x.qdot.amax()).fold(0.0, f64::max),
            joint_speed_rms_rad_s: rms(inside.iter().flat_map(|x| x.qdot.iter().copied())),
            avoidance: inside.iter().any(|x| x.avoiding),
        });
    }
    out
}

/// Columns of `cycles.csv`.
pub const CYCLE_COLUMNS: [&str; 15] = [
    "run_id",
    "scenario",
    "layout",
    "method_label",
    "source",
    "plant",
    "step_period_s",
    "cycle_s",
    "cycle",
    "start_s",
    "err_max_mm",
    "psi_change_rad",
    "joint_speed_max_rad_s",
    "joint_speed_rms_rad_s",
    "avoidance",
];

/// The cells of one cycle after the run's identity.
pub fn cycle_cells(c: &CycleStats) -> [String; 7] {
    [
        c.cycle.to_string(),
        fixed(c.start_s, 3),
        fixed(c.err_max_mm, 6),
        fixed(c.psi_change_rad, 9),
        fixed(c.joint_speed_max_rad_s, 6),
        fixed(c.joint_speed_rms_rad_s, 6),
        c.avoidance.to_string(),
    ]
}

/// Writes one run's `cycles.csv` (`harness run`): the same columns without the run's identity.
///
/// # Errors
/// I/O errors.
pub fn write_run_cycles_csv(path: &Path, cycles: &[CycleStats]) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_path(path).with_context(|| format!("cannot write {}", path.display()))?;
    w.write_record(&CYCLE_COLUMNS[8..])?;
    for c in cycles {
        w.write_record(cycle_cells(c))?;
    }
    w.flush()?;
    Ok(())
}
