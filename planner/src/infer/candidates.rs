//! Which joint's angle parameterises the self-motion best: every joint is scored by what the
//! redundancy parameter must do, not by which closed form it admits.
//!
//! A redundancy joint is held at psi while the other six place the tip; psi must be free to
//! move the arm along its self-motion (the one-dimensional set of configurations with the same
//! tip pose). So, at configurations sampled over the workspace (quasi-random, every joint in
//! its range), the self-motion through each sample is followed with the candidate's angle as
//! its parameter (predictor `dq/dpsi` from the Jacobian with that column moved to the right,
//! Newton corrector on the exact chain), in both directions until a joint limit, a point where
//! the six other joints turn singular (the parameter stops moving along the self-motion), or
//! [`MAX_TRAVEL_RAD`]: the candidate's **feasible interval** at that pose. On a
//! shoulder-elbow-wrist arm the elbow's angle is fixed by the shoulder-wrist distance, so the
//! elbow's interval is empty wherever it is measured, whatever closed form holding it admits;
//! the upper-arm roll's interval spans the self-motion. The **conditioning** of the candidate
//! is the smallest singular value of the six other joints' Jacobian (linear rows divided by the
//! arm's reach) at the sample.
//!
//! The score is whether a candidate parameterises the self-motion: an interval wider than
//! [`PARAMETERISES_RAD`] at most (more than half) of the samples. The candidates that do tie on
//! it; among them a closed form wins (exact, 200 times faster IK, the paper's in-plane checks),
//! then the structural order (the upper-arm roll, the last joint, the joint nearest the
//! middle), then the larger share. When no joint parameterises the self-motion at most samples,
//! the one with the largest share wins. Measured on the bundled arms (`harness robot`): the
//! iiwa's upper-arm roll J3 88% (its elbow J4 0%), cp7's J4 75%, the xArm 7's J3 78%, the
//! Panda's J7 53% (its J3 84%, without the closed form).

use crate::fk::{others, without_column};
use crate::model::Model;
use robot::chain::{DOF, JointVector};

/// Samples over the workspace.
pub const SAMPLES: usize = 32;
/// How far the self-motion is followed each way [rad]: far enough to tell a parameter from a
/// non-parameter, short enough to keep loading an arm fast.
pub const MAX_TRAVEL_RAD: f64 = 0.75;
/// Step of the predictor [rad].
const STEP_RAD: f64 = 0.125;
/// A feasible interval at least this wide counts as parameterising the self-motion [rad].
pub const PARAMETERISES_RAD: f64 = 0.5;
/// Conditioning (scaled smallest singular value) below which the six other joints count as
/// singular while following the self-motion.
const SINGULAR: f64 = 1e-3;

/// How well one joint parameterises the self-motion.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// Joint index.
    pub joint: usize,
    /// Joint name.
    pub name: String,
    /// Whether holding it leaves the other six with the closed form.
    pub closed_form: bool,
    /// Share of the samples at which its feasible interval exceeds [`PARAMETERISES_RAD`].
    pub share: f64,
    /// Median feasible interval over the samples [rad] (at most `2 * MAX_TRAVEL_RAD`).
    pub median_interval_rad: f64,
    /// Median conditioning of the six other joints over the samples.
    pub median_conditioning: f64,
}

impl Candidate {
    /// One line for `harness robot`.
    pub fn describe(&self) -> String {
        format!(
            "{}: feasible interval > {PARAMETERISES_RAD} rad at {:.0}% of the samples (median {:.2} rad), conditioning {:.3}{}",
            self.name,
            100.0 * self.share,
            self.median_interval_rad,
            self.median_conditioning,
            if self.closed_form { ", closed form" } else { "" }
        )
    }
}

/// `SAMPLES` configurations spread over the joint ranges (a Halton sequence, bases 2 to 17,
/// continuous joints over one turn): the same every time.
pub fn workspace_samples(model: &Model) -> Vec<JointVector> {
    const BASES: [usize; DOF] = [2, 3, 5, 7, 11, 13, 17];
    let halton = |mut k: usize, b: usize| {
        let (mut f, mut x) = (1.0, 0.0);
        while k > 0 {
            f /= b as f64;
            x += f * (k % b) as f64;
            k /= b;
        }
        x
    };
    (1..=SAMPLES)
        .map(|k| {
            JointVector::from_fn(|i, _| {
                let l = model.limits(i);
                let (lo, hi) = l.sampled_range();
                // Keep a little off the limits, where every interval is cut by the limit itself.
                let margin = 0.05 * (hi - lo);
                lo + margin + (hi - lo - 2.0 * margin) * halton(k, BASES[i])
            })
        })
        .collect()
}

/// The arm's reach at q = 0: distance from the base to the tip along the joint origins [m].
fn reach(model: &Model) -> f64 {
    let (frames, tip) = model.chain().zero_frames();
    let mut points: Vec<_> = frames.iter().map(|f| f.translation.vector).collect();
    points.push(tip.translation.vector);
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum::<f64>().max(0.1)
}

/// Scaled smallest singular value of the six joints other than `r` at `q`.
fn conditioning(model: &Model, q: &JointVector, r: usize, reach_m: f64) -> f64 {
    let mut a = without_column(&model.jacobian(q), r);
    for row in 0..3 {
        let scaled = a.row(row) / reach_m;
        a.set_row(row, &scaled);
    }
    a.singular_values().min()
}

/// How far the self-motion through `q0` can be followed with joint `r` as its parameter, in
/// the direction `dir` (+1 or -1), up to [`MAX_TRAVEL_RAD`].
fn travel(model: &Model, q0: &JointVector, r: usize, dir: f64, reach_m: f64) -> f64 {
    let target = model.fk(q0);
    let mut q = *q0;
    let mut done = 0.0;
    while done < MAX_TRAVEL_RAD - 1e-12 {
        let h = STEP_RAD.min(MAX_TRAVEL_RAD - done);
        if conditioning(model, &q, r, reach_m) < SINGULAR {
            break;
        }
        let j = model.jacobian(&q);
        let Some(x) = without_column(&j, r).lu().solve(&(-j.column(r))) else { break };
        let mut next = q;
        next[r] += dir * h;
        for (col, i) in others(r).enumerate() {
            next[i] += dir * h * x[col];
        }
        // A self-motion that needs a large turn of the other joints for a small step of the
        // parameter is running into a point where the parameter stops.
        if (next - q).amax() > 4.0 * STEP_RAD || !x.iter().all(|v| v.is_finite()) {
            break;
        }
        let mut converged = false;
        for _ in 0..8 {
            let e = robot::math::pose_error(&target, &model.fk(&next));
            if e.norm() < 1e-10 {
                converged = true;
                break;
            }
            let Some(d) = without_column(&model.jacobian(&next), r).lu().solve(&e) else { break };
            for (col, i) in others(r).enumerate() {
                next[i] += d[col];
            }
        }
        if !converged || !model.within_limits(&next) || (next - q).amax() > 4.0 * STEP_RAD {
            break;
        }
        q = next;
        done += h;
    }
    done
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { 0.0 } else { v[v.len() / 2] }
}

/// The score of joint `r` at the configurations `samples` (each is its own start).
pub fn score(model: &Model, samples: &[JointVector], r: usize, closed_form: bool) -> Candidate {
    let reach_m = reach(model);
    let intervals: Vec<f64> = samples
        .iter()
        .map(|q| travel(model, q, r, 1.0, reach_m) + travel(model, q, r, -1.0, reach_m))
        .collect();
    let wide = intervals.iter().filter(|w| **w > PARAMETERISES_RAD).count();
    Candidate {
        joint: r,
        name: model.joints()[r].name.clone(),
        closed_form,
        share: wide as f64 / samples.len().max(1) as f64,
        median_interval_rad: median(intervals),
        median_conditioning: median(samples.iter().map(|q| conditioning(model, q, r, reach_m)).collect()),
    }
}

/// Every joint's score, in chain order; `closed_form(r)` says whether holding joint `r`
/// leaves the closed form.
pub fn score_all(
    model: &Model,
    samples: &[JointVector],
    closed_form: &dyn Fn(usize) -> bool,
) -> Vec<Candidate> {
    (0..DOF).map(|r| score(model, samples, r, closed_form(r))).collect()
}

/// Whether a candidate parameterises the self-motion: its interval exceeds
/// [`PARAMETERISES_RAD`] at most (more than half) of the sampled poses.
pub fn parameterises(c: &Candidate) -> bool {
    c.share > 0.5
}

/// The structural preference among candidates that tie: the upper-arm roll (the second
/// configuration plane's roll joint), then the last joint, then the joint nearest the middle.
fn structural_rank(joint: usize, upper_arm_roll: Option<usize>) -> usize {
    if Some(joint) == upper_arm_roll {
        0
    } else if joint == DOF - 1 {
        1
    } else {
        2 + (2 * joint).abs_diff(DOF - 1)
    }
}

/// The winner among `candidates` by the rule of the module doc, and why, in one sentence.
pub fn choose(candidates: &[Candidate], upper_arm_roll: Option<usize>) -> (usize, String) {
    let qualified: Vec<&Candidate> = candidates.iter().filter(|c| parameterises(c)).collect();
    let rank = |c: &Candidate| structural_rank(c.joint, upper_arm_roll);
    let pool: Vec<&Candidate> =
        if qualified.is_empty() { candidates.iter().collect() } else { qualified.clone() };
    let winner = pool
        .iter()
        .copied()
        .min_by(|a, b| {
            if qualified.is_empty() {
                // Nothing parameterises the self-motion at most poses: the widest.
                return b.share.total_cmp(&a.share).then(b.closed_form.cmp(&a.closed_form));
            }
            b.closed_form.cmp(&a.closed_form).then(rank(a).cmp(&rank(b))).then(b.share.total_cmp(&a.share))
        })
        .expect("seven candidates");
    let pct = |c: &Candidate| format!("{:.0}%", 100.0 * c.share);
    let why = if qualified.is_empty() {
        format!(
            "{}: no joint parameterises the self-motion at most sampled poses; this one at the most ({} of {SAMPLES}, interval > {PARAMETERISES_RAD} rad)",
            winner.name,
            pct(winner)
        )
    } else {
        let others: Vec<String> = qualified
            .iter()
            .filter(|c| c.joint != winner.joint)
            .map(|c| format!("{} {}", c.name, pct(c)))
            .collect();
        let closed_too: Vec<&str> = qualified
            .iter()
            .filter(|c| c.joint != winner.joint && c.closed_form)
            .map(|c| c.name.as_str())
            .collect();
        let reason = if winner.closed_form && closed_too.is_empty() {
            "held, the other six have the closed form (the only one of them)".to_string()
        } else if winner.closed_form {
            format!(
                "held, the other six have the closed form, as with {}; of those, it comes first by structure (the upper-arm roll, the last joint, the joint nearest the middle), whatever the share",
                closed_too.join(", ")
            )
        } else if others.is_empty() {
            "the only one".to_string()
        } else {
            "none of them has the closed form; by structure".to_string()
        };
        let role = match rank(winner) {
            0 => " (the upper-arm roll)",
            1 => " (the last joint)",
            _ => "",
        };
        format!(
            "{}{role}: parameterises the self-motion (interval > {PARAMETERISES_RAD} rad at {} of {SAMPLES} sampled poses){}; {reason}",
            winner.name,
            pct(winner),
            if others.is_empty() { String::new() } else { format!(", as do {}", others.join(", ")) },
        )
    };
    (winner.joint, why)
}
