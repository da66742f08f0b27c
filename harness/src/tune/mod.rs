//! `harness tune`: a search over a method's tunables on a researcher's arms and obstacle
//! layouts, with objectives and constraints on the runs' metrics, checked on layouts the search
//! never saw.
//!
//! A worker claims a batch of trials in the journal (`journal`), asks the sampler (`sampler`)
//! for their values, runs every trial's training runs together in parallel (`evaluate`), and
//! appends each result. When every trial is done, one worker writes the outputs: trials.csv,
//! pareto.csv, best.toml, timing.csv, and the validation of the defaults against the best
//! setting (each point of the front) on the test layouts (`validate`) with its figures and
//! index.html (`figures`). The tune file's `[tune]` table is read by `spec`, with the search
//! space in `space` and the objectives and constraints in `objective`; trials are written and
//! ranked by `trials`; how a tune ended is `outcome`.
//!
//! Does not: write the sweep's tables (`crate::report`), plan or store sweep runs
//! (`crate::sweep`); it runs the closed loop itself (`crate::run`) on the scenarios' layouts
//! (`crate::scenario`).

pub mod best;
pub mod checked;
pub mod evaluate;
pub mod figures;
pub mod journal;
pub mod journal_line;
pub mod objective;
pub mod outcome;
pub mod sampler;
pub mod space;
pub mod spec;
pub mod trials;
pub mod validate;

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::Context;

use self::journal::Journal;
pub use self::outcome::TuneOutcome;
use self::spec::TuneSpec;
use self::trials::TrialResult;

/// What `harness tune` was asked to do.
#[derive(Clone, Debug)]
pub struct TuneArgs {
    /// The tune file.
    pub file: PathBuf,
    /// The output folder.
    pub out: PathBuf,
    /// Trials, overriding the file's.
    pub trials: Option<usize>,
    /// Continue the journal in `out` (and join other workers on it).
    pub resume: bool,
    /// This worker's name in the journal (a restarted worker takes back its unfinished claims).
    pub worker: String,
    /// Threads.
    pub jobs: usize,
    /// One line per batch on stderr.
    pub progress: bool,
    /// Set from outside to stop after the trials in progress (the Python package's Ctrl-C);
    /// `None`: the tune installs its own Ctrl-C handler (the CLI).
    pub stop: Option<Arc<AtomicBool>>,
}

/// What a Ctrl-C of `harness tune` says it does.
const INTERRUPTED: &str = "finishing the trials in progress (harness tune --resume continues)";

/// Runs (this worker's share of) the tune of `args.file` into `args.out`.
///
/// # Errors
/// A refused tune file, a journal of another tune, I/O errors.
pub fn tune(args: &TuneArgs) -> anyhow::Result<TuneOutcome> {
    let mut spec = TuneSpec::load(&args.file)?;
    if let Some(n) = args.trials {
        spec.set_trials(n)?;
    }
    for w in spec.scenarios.iter().flat_map(|s| &s.warnings) {
        eprintln!("harness: warning: {w}");
    }
    let journal = Journal::open(&args.out, &spec, args.resume)?;
    let (claimed, finished) = journal.locked(&spec, |state, _, _| {
        Ok((state.claims.keys().next_back().map_or(0, |k| k + 1), state.results.len()))
    })?;
    if claimed > spec.trials {
        anyhow::bail!(
            "{} holds {claimed} trials; {} trials would leave some out (give --trials {claimed} or more, or another --out)",
            args.out.join("journal.jsonl").display(),
            spec.trials
        );
    }
    if args.resume && args.progress {
        if claimed == 0 {
            eprintln!(
                "harness: no trials in {} yet: starting afresh",
                args.out.join("journal.jsonl").display()
            );
        } else {
            eprintln!(
                "harness: resuming: {finished} of {} trials finished in the journal, {} to run",
                spec.trials,
                spec.trials - finished
            );
        }
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(args.jobs.max(1)).build()?;
    let train = evaluate::runs_of(&spec, &spec.train);
    let stop = crate::sweep::execute::stop_flag(args.stop.as_ref(), INTERRUPTED);
    if args.progress {
        eprintln!(
            "harness: tuning {} of {} ({} sampler, seed {}): {} trials of {} training runs each, in batches of {}",
            spec.method,
            spec.path.display(),
            spec.sampler.name(),
            spec.seed,
            spec.trials,
            train.len(),
            spec.batch_size
        );
    }
    loop {
        if stop.load(Ordering::Relaxed) {
            return Ok(TuneOutcome::Interrupted);
        }
        let asked = Instant::now();
        let batch = claim_batch(&journal, &spec, &args.worker)?;
        if batch.is_empty() {
            break;
        }
        run_batch(&journal, &spec, args, &pool, &train, &batch, asked.elapsed().as_secs_f64())?;
    }
    finalise(&journal, &spec, args, &pool)
}

/// A trial's parameter values.
type Params = Vec<planner::methods::TunableValue>;

/// The trials `worker` runs next, claimed in the journal: its own unfinished claims first (a
/// restarted worker finishes what it had claimed, with the values it drew), else the next
/// batch the sampler asks for; empty when every trial is claimed.
fn claim_batch(journal: &Journal, spec: &TuneSpec, worker: &str) -> anyhow::Result<Vec<(usize, Params)>> {
    journal.locked(spec, |state, _, appends| {
        let mine: Vec<(usize, Params)> = state
            .claims
            .iter()
            .filter(|(i, (w, _))| *w == worker && !state.results.contains_key(i) && **i < spec.trials)
            .map(|(i, (_, p))| (*i, p.clone()))
            .collect();
        if !mine.is_empty() {
            return Ok(mine);
        }
        let next = state.claims.keys().next_back().map_or(0, |k| k + 1);
        if next >= spec.trials {
            return Ok(Vec::new());
        }
        let count = spec.batch_size.min(spec.trials - next);
        let finished: Vec<TrialResult> = state.results.values().cloned().collect();
        let params = sampler::ask(spec, next, count, &finished);
        let claimed: Vec<(usize, Params)> =
            params.into_iter().enumerate().map(|(k, p)| (next + k, p)).collect();
        for (i, p) in &claimed {
            appends.claim(spec, *i, worker, p);
        }
        Ok(claimed)
    })
}

/// Runs a claimed batch on the training runs and appends its results to the journal (with the
/// share of the time spent asking and writing); `ask_s` is the time the claim took.
fn run_batch(
    journal: &Journal,
    spec: &TuneSpec,
    args: &TuneArgs,
    pool: &rayon::ThreadPool,
    train: &[evaluate::TuneRun],
    batch: &[(usize, Params)],
    ask_s: f64,
) -> anyhow::Result<()> {
    let configs: Vec<Option<Params>> = batch.iter().map(|(_, p)| Some(p.clone())).collect();
    let evaluated = pool.install(|| evaluate::evaluate(spec, train, &configs));
    let written = Instant::now();
    let results: Vec<TrialResult> = batch
        .iter()
        .zip(evaluated)
        .map(|((i, p), (outcomes, wall))| {
            let mut r = evaluate::summarise(spec, *i, p.clone(), train, &outcomes);
            r.run_time_s = wall;
            r.worker = args.worker.clone();
            r
        })
        .collect();
    journal.locked(spec, |_, _, appends| {
        let write_s = written.elapsed().as_secs_f64();
        for r in &results {
            let mut r = r.clone();
            r.overhead_s = (ask_s + write_s) / batch.len() as f64;
            appends.result(spec, &r);
        }
        Ok(())
    })?;
    if args.progress {
        let first = batch.first().map_or(0, |b| b.0);
        let feasible = results.iter().filter(|r| r.feasible).count();
        eprintln!(
            "harness: trials {first}..{} of {} done ({feasible} feasible)",
            first + batch.len() - 1,
            spec.trials
        );
    }
    Ok(())
}

/// Once every trial is claimed: the last worker to finish writes the outputs, once; the others
/// say who does, or which trials still run elsewhere.
fn finalise(
    journal: &Journal,
    spec: &TuneSpec,
    args: &TuneArgs,
    pool: &rayon::ThreadPool,
) -> anyhow::Result<TuneOutcome> {
    let state = journal.locked(spec, |state, _, appends| {
        let done = (0..spec.trials).all(|i| state.results.contains_key(&i));
        let take = done && state.finalised_by.as_ref().is_none_or(|w| *w == args.worker);
        if take && state.finalised_by.is_none() {
            appends.finalise(&args.worker);
        }
        Ok((done, take, state.clone()))
    })?;
    let (done, take, state) = state;
    if !done {
        let open: Vec<String> = (0..spec.trials)
            .filter(|i| !state.results.contains_key(i))
            .map(|i| match state.claims.get(&i) {
                Some((w, _)) => format!("{i} ({w})"),
                None => i.to_string(),
            })
            .collect();
        return Ok(TuneOutcome::LeftToOthers {
            message: format!(
                "worker {}: nothing left to claim; trials still running elsewhere: {} (the last worker writes the outputs; a killed worker's trials run again when it is restarted with --resume --worker NAME)",
                args.worker,
                open.join(", ")
            ),
        });
    }
    if !take {
        return Ok(TuneOutcome::LeftToOthers {
            message: format!(
                "every trial is done; worker {} writes the outputs",
                state.finalised_by.unwrap_or_default()
            ),
        });
    }
    let results: Vec<TrialResult> = (0..spec.trials).filter_map(|i| state.results.get(&i).cloned()).collect();
    let done =
        pool.install(|| validate::finish(spec, &args.out, &results)).context("writing the tune's outputs")?;
    let front = trials::ranked_front(spec, &results);
    figures::write(&args.out, spec, &results, &front, &done.checked, &done.markdown)
        .context("drawing the tune's figures")?;
    Ok(done.outcome)
}
