//! The samplers: which parameter values a trial gets. Each is a pure function of the seed, the
//! trial's index and (for TPE) the trials finished before its batch, so that a resumed or a
//! multi-worker tune proposes the same trials (grid and random always; TPE whenever the
//! finished trials are the same, which a single worker guarantees). Does not: run trials.
//!
//! TPE comes from the `tpe` crate (the Tree-structured Parzen Estimator of Bergstra et al.,
//! Optuna's default sampler; one univariate estimator per parameter, as in the original).
//! Several objectives are folded into one number per batch with random weights on the
//! augmented Chebyshev scalarisation of the normalised objectives (ParEGO, Knowles 2006), so
//! that successive batches pull towards different parts of the Pareto front.

use rand::{Rng, SeedableRng};
use rand10::SeedableRng as _;

use super::space::{Domain, Param, grid_values, whole};
use super::spec::{SamplerKind, TuneSpec};
use super::trials::TrialResult;
use crate::scenario::fnv1a;
use planner::methods::TunableValue;

fn seed_of(spec: &TuneSpec, what: &str, index: usize) -> u64 {
    fnv1a(format!("{}/{what}/{index}", spec.seed).as_bytes())
}

/// The random sampler's trial `index`: one seeded stream per trial.
pub fn random_trial(spec: &TuneSpec, index: usize) -> Vec<TunableValue> {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed_of(spec, "random", index));
    spec.space.iter().map(|p| p.at(rng.random::<f64>())).collect()
}

fn grid_trial(spec: &TuneSpec, index: usize) -> Vec<TunableValue> {
    let grids: Vec<Vec<TunableValue>> = spec.space.iter().map(|p| grid_values(p, spec.grid_points)).collect();
    let mut rest = index;
    let mut out = vec![TunableValue::Bool(false); grids.len()];
    // The last parameter varies fastest.
    for (k, g) in grids.iter().enumerate().rev() {
        out[k] = g[rest % g.len()].clone();
        rest /= g.len();
    }
    out
}

/// Where a value sits in the model's coordinate of `p` (the log for `log` ranges, the middle
/// of its unit bin for whole numbers, the index for choices), and that coordinate's range.
fn internal(p: &Param, v: &TunableValue) -> f64 {
    match &p.domain {
        Domain::Range { log: true, integer: false, .. } => p.number(v).ln(),
        Domain::Range { integer: true, .. } | Domain::Choices(_) => p.number(v) + 0.5,
        Domain::Range { .. } => p.number(v),
    }
}

fn internal_range(p: &Param) -> (f64, f64) {
    match &p.domain {
        Domain::Range { min, max, log: true, integer: false } => {
            (min.ln(), max.ln() + 1e-12 * (max.ln() - min.ln()).abs().max(1.0))
        }
        Domain::Range { min, max, integer: true, .. } => (*min, max + 1.0),
        Domain::Range { min, max, .. } => (*min, max + 1e-12 * (max - min).abs().max(1e-300)),
        Domain::Choices(c) => (0.0, c.len() as f64),
    }
}

fn from_internal(p: &Param, x: f64) -> TunableValue {
    match &p.domain {
        Domain::Range { min, max, log: true, integer: false } => {
            TunableValue::Real(x.exp().clamp(*min, *max))
        }
        Domain::Range { min, max, integer: true, .. } => whole(p, x.floor().clamp(*min, *max)),
        Domain::Range { min, max, .. } => TunableValue::Real(x.clamp(*min, *max)),
        Domain::Choices(c) => c[(x.floor().max(0.0) as usize).min(c.len() - 1)].clone(),
    }
}

/// The one number TPE minimises per finished trial: the signed objective, or with several the
/// augmented Chebyshev scalarisation with `weights` of the objectives normalised over the
/// feasible history; infeasible trials are worst (+inf).
fn scalar(spec: &TuneSpec, history: &[&TrialResult], weights: &[f64]) -> Vec<f64> {
    let n = spec.objectives.len();
    let mut lo = vec![f64::INFINITY; n];
    let mut hi = vec![f64::NEG_INFINITY; n];
    for t in history.iter().filter(|t| t.feasible) {
        for (k, o) in spec.objectives.iter().enumerate() {
            let v = o.signed(t.objectives[k].unwrap_or(f64::INFINITY));
            lo[k] = lo[k].min(v);
            hi[k] = hi[k].max(v);
        }
    }
    history
        .iter()
        .map(|t| {
            if !t.feasible {
                return f64::INFINITY;
            }
            let f: Vec<f64> = spec
                .objectives
                .iter()
                .enumerate()
                .map(|(k, o)| {
                    let v = o.signed(t.objectives[k].unwrap_or(f64::INFINITY));
                    if n == 1 { v } else { (v - lo[k]) / (hi[k] - lo[k]).max(1e-12) }
                })
                .collect();
            if n == 1 {
                return f[0];
            }
            let max = f.iter().zip(weights).map(|(v, w)| v * w).fold(f64::NEG_INFINITY, f64::max);
            max + 0.05 * f.iter().zip(weights).map(|(v, w)| v * w).sum::<f64>()
        })
        .collect()
}

/// The parameter values of trials `first..first + count`, given the trials finished so far
/// (TPE learns from those with an index below `first`).
pub fn ask(spec: &TuneSpec, first: usize, count: usize, finished: &[TrialResult]) -> Vec<Vec<TunableValue>> {
    match spec.sampler {
        SamplerKind::Grid => (first..first + count).map(|i| grid_trial(spec, i)).collect(),
        SamplerKind::Random => (first..first + count).map(|i| random_trial(spec, i)).collect(),
        SamplerKind::Tpe => {
            let mut history: Vec<&TrialResult> = finished.iter().filter(|t| t.trial < first).collect();
            history.sort_by_key(|t| t.trial);
            // The start-up trials are the random sampler's, so the two compare trial for trial.
            let n_random = (first..first + count).filter(|i| *i < spec.startup_trials).count();
            let mut out: Vec<Vec<TunableValue>> =
                (first..first + n_random).map(|i| random_trial(spec, i)).collect();
            if out.len() < count {
                out.extend(tpe_batch(spec, first + n_random, count - n_random, &history));
            }
            out
        }
    }
}

fn tpe_batch(
    spec: &TuneSpec,
    first: usize,
    count: usize,
    history: &[&TrialResult],
) -> Vec<Vec<TunableValue>> {
    if history.is_empty() {
        return (first..first + count).map(|i| random_trial(spec, i)).collect();
    }
    let mut rng = rand10::rngs::StdRng::seed_from_u64(seed_of(spec, "tpe", first));
    // ParEGO's weights for this batch: uniform on the simplex.
    let mut weights: Vec<f64> =
        spec.objectives.iter().map(|_| -(1.0 - rand10::RngExt::random::<f64>(&mut rng)).ln()).collect();
    let total: f64 = weights.iter().sum();
    weights.iter_mut().for_each(|w| *w /= total);
    let values = scalar(spec, history, &weights);
    let mut optimisers: Vec<(tpe::TpeOptimizer, &Param)> = spec
        .space
        .iter()
        .map(|p| {
            let (a, b) = internal_range(p);
            let range = tpe::range(a, b).expect("the checked space has min < max");
            let estimator = if matches!(p.domain, Domain::Choices(_)) {
                tpe::histogram_estimator()
            } else {
                tpe::parzen_estimator()
            };
            let mut o = tpe::TpeOptimizer::new(estimator, range);
            for (t, v) in history.iter().zip(&values) {
                let x = internal(p, &t.params[spec.space.iter().position(|q| q.key == p.key).unwrap_or(0)]);
                // A value the model cannot place (outside its range after an edit) is left out.
                let _ = o.tell(x.clamp(a, b - (b - a) * 1e-12), *v);
            }
            (o, p)
        })
        .collect();
    (0..count)
        .map(|_| {
            optimisers
                .iter_mut()
                .map(|(o, p)| match o.ask(&mut rng) {
                    Ok(x) => from_internal(p, x),
                    Err(_) => p.at(rand10::RngExt::random::<f64>(&mut rng)),
                })
                .collect()
        })
        .collect()
}
