//! The tuner's sampler benchmark (issue 23), not a timed test: on a tune file's first
//! objective, per seed, the random sampler's best of `N` trials (default 200), and how many
//! trials TPE needs to reach it (at most `N`); the median over the seeds; and the tuner's
//! overhead per trial (asking the sampler) against the trial's run time.
//!
//! ```text
//! cargo run --release -p harness --example sampler_bench -- [TUNE_FILE] [N] [SEEDS]
//! ```
//!
//! Default: `scenarios/ci/tune_bench.toml` (cp7, kinematic, the CI family at 5 cm/s), 200
//! trials, 5 seeds. The
//! file's constraints hold; an infeasible trial never counts as reaching anything.

use std::path::PathBuf;
use std::time::Instant;

use harness::tune::evaluate::{evaluate, runs_of, summarise};
use harness::tune::sampler;
use harness::tune::spec::{SamplerKind, TuneSpec};
use harness::tune::trials::TrialResult;

/// Runs `n` trials with the spec's sampler; returns the signed objective of each trial (inf
/// when infeasible) and the seconds spent asking and running.
fn search(spec: &TuneSpec, n: usize, stop_at: Option<f64>) -> (Vec<f64>, f64, f64) {
    let runs = runs_of(spec, &spec.train);
    let o = &spec.objectives[0];
    let mut done: Vec<TrialResult> = Vec::new();
    let mut values = Vec::new();
    let (mut ask_s, mut run_s) = (0.0, 0.0);
    while done.len() < n {
        let first = done.len();
        let count = spec.batch_size.min(n - first);
        let t = Instant::now();
        let params = sampler::ask(spec, first, count, &done);
        ask_s += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let configs: Vec<_> = params.iter().cloned().map(Some).collect();
        let out = evaluate(spec, &runs, &configs);
        run_s += t.elapsed().as_secs_f64();
        for (k, (p, (outcomes, _))) in params.into_iter().zip(out).enumerate() {
            let r = summarise(spec, first + k, p, &runs, &outcomes);
            values.push(if r.feasible {
                o.signed(r.objectives[0].unwrap_or(f64::INFINITY))
            } else {
                f64::INFINITY
            });
            done.push(r);
        }
        if let Some(target) = stop_at
            && values.iter().any(|v| *v <= target)
        {
            break;
        }
    }
    (values, ask_s, run_s)
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let file = PathBuf::from(args.first().map_or("scenarios/ci/tune_bench.toml", String::as_str));
    let n: usize = args.get(1).map_or(Ok(200), |s| s.parse())?;
    let seeds: u64 = args.get(2).map_or(Ok(5), |s| s.parse())?;
    let mut spec = TuneSpec::load(&file)?;
    spec.objectives.truncate(1);
    println!(
        "{}: {} on {} training runs per trial, batches of {}, {} start-up trials for TPE",
        file.display(),
        spec.objectives[0].column(),
        runs_of(&spec, &spec.train).len(),
        spec.batch_size,
        spec.startup_trials
    );
    println!(
        "| seed | random: best of {n} | TPE: trials to reach it | TPE best in those | ask per trial [ms] | run per trial [ms] | overhead |"
    );
    println!("| ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
    let mut needed = Vec::new();
    let (mut ask_total, mut run_total, mut trials_total) = (0.0, 0.0, 0usize);
    for seed in 0..seeds {
        spec.seed = seed;
        spec.sampler = SamplerKind::Random;
        let (random, a1, r1) = search(&spec, n, None);
        let target = random.iter().copied().fold(f64::INFINITY, f64::min);
        spec.sampler = SamplerKind::Tpe;
        let (tpe, a2, r2) = search(&spec, n, Some(target));
        let reached = tpe.iter().position(|v| *v <= target).map(|i| i + 1);
        needed.push(reached.unwrap_or(n + 1));
        let best = tpe.iter().copied().fold(f64::INFINITY, f64::min);
        let trials = random.len() + tpe.len();
        let (ask, run) = (a1 + a2, r1 + r2);
        ask_total += ask;
        run_total += run;
        trials_total += trials;
        println!(
            "| {seed} | {target:.6} | {} | {best:.6} | {:.3} | {:.1} | {:.3}% |",
            reached.map_or_else(|| format!("not in {n}"), |k| k.to_string()),
            1e3 * ask / trials as f64,
            1e3 * run / trials as f64,
            100.0 * ask / run
        );
    }
    needed.sort_unstable();
    let median = needed[needed.len() / 2];
    println!(
        "median over {seeds} seeds: TPE needs {} trials to reach the random sampler's best of {n}; tuner overhead {:.3} ms per trial against {:.1} ms of runs ({:.3}%)",
        if median > n { format!("more than {n}") } else { median.to_string() },
        1e3 * ask_total / trials_total as f64,
        1e3 * run_total / trials_total as f64,
        100.0 * ask_total / run_total
    );
    Ok(())
}
