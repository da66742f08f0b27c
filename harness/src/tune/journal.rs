//! The journal of a tune, `journal.jsonl` in its folder: a header naming the tune (its hash),
//! then one line per claimed trial (worker, parameters) and one per finished trial. Every
//! read-modify-append holds an exclusive lock on the file (`File::lock`, flock on Linux, which
//! holds across the nodes of a shared file system that supports it), so several workers, on one
//! machine or on a cluster, share one journal; a worker killed mid-write leaves at most a torn
//! last line, which is skipped. Does not: decide what to claim (`super`).

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use super::journal_line::{Claim, Final, Header, JournalLine};
use super::spec::TuneSpec;
use super::trials::{TrialResult, params_from_json, params_json};
use anyhow::{Context, anyhow, bail};
use planner::methods::TunableValue;

/// The files a tune writes in its folder (removed when a tune starts afresh).
pub const OUTPUT_FILES: [&str; 9] = [
    "journal.jsonl",
    "trials.csv",
    "pareto.csv",
    "best.toml",
    "timing.csv",
    "validation.md",
    "validation.csv",
    "index.html",
    "summary.json",
];

/// The journal file of a tune folder.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
}

/// What the journal holds.
#[derive(Clone, Debug, Default)]
pub struct State {
    /// Claimed trials: worker and parameters.
    pub claims: BTreeMap<usize, (String, Vec<TunableValue>)>,
    /// Finished trials.
    pub results: BTreeMap<usize, TrialResult>,
    /// The worker that took the writing of the outputs, once every trial was done.
    pub finalised_by: Option<String>,
}

/// Lines to append, collected while the lock is held.
#[derive(Debug, Default)]
pub struct Appends {
    lines: Vec<JournalLine>,
}

impl Appends {
    /// A claim of trial `trial` by `worker` with `params`.
    pub fn claim(&mut self, spec: &TuneSpec, trial: usize, worker: &str, params: &[TunableValue]) {
        let params = params_json(spec, params);
        self.lines.push(JournalLine::Claim(Claim { params, trial, worker: worker.to_string() }));
    }
    /// A finished trial.
    pub fn result(&mut self, spec: &TuneSpec, r: &TrialResult) {
        self.lines.push(JournalLine::Result(r.to_line(spec)));
    }
    /// `worker` writes the outputs.
    pub fn finalise(&mut self, worker: &str) {
        self.lines.push(JournalLine::Final(Final { worker: worker.to_string() }));
    }
}

fn header(spec: &TuneSpec) -> Header {
    Header {
        batch_size: spec.batch_size,
        file: spec.path.display().to_string(),
        harness_version: crate::sweep::store::HARNESS_VERSION.to_string(),
        hash: format!("{:016x}", spec.hash),
        method: spec.method.name().to_string(),
        sampler: spec.sampler.name().to_string(),
        seed: spec.seed,
    }
}

impl Journal {
    /// The journal of folder `dir`: a fresh one (the folder's earlier tune outputs removed)
    /// unless `resume`, which continues the journal there (creating it if there is none) and
    /// refuses one written for another tune file or another version of it.
    ///
    /// # Errors
    /// I/O errors; a journal of another tune.
    pub fn open(dir: &Path, spec: &TuneSpec, resume: bool) -> anyhow::Result<Self> {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let path = dir.join("journal.jsonl");
        if !resume {
            for f in OUTPUT_FILES {
                let p = dir.join(f);
                if p.exists() {
                    std::fs::remove_file(&p).with_context(|| format!("cannot remove {}", p.display()))?;
                }
            }
            let figures = dir.join("figures");
            if figures.is_dir() {
                std::fs::remove_dir_all(&figures)
                    .with_context(|| format!("cannot remove {}", figures.display()))?;
            }
        }
        let journal = Self { path };
        let expected = header(spec);
        journal.locked(spec, |_, lines, appends| {
            let found = match lines.first() {
                None => {
                    appends.lines.push(JournalLine::Header(expected.clone()));
                    return Ok(());
                }
                Some(JournalLine::Header(h)) if h.continues(&expected) => return Ok(()),
                Some(JournalLine::Header(h)) => [h.file.as_str(), &h.hash, &h.harness_version],
                Some(_) => ["?"; 3],
            };
            bail!(
                "{} belongs to another tune ({} with hash {}, harness {}); this one is {} with hash {}: use another --out, or leave out --resume to start afresh",
                journal.path.display(),
                found[0],
                found[1],
                found[2],
                spec.path.display(),
                expected.hash,
            )
        })?;
        Ok(journal)
    }

    /// Runs `f` on the journal's state with the file locked, then appends what `f` collected.
    ///
    /// # Errors
    /// I/O errors, a journal line that does not read back, or `f`'s error.
    pub fn locked<R>(
        &self,
        spec: &TuneSpec,
        f: impl FnOnce(&mut State, &[JournalLine], &mut Appends) -> anyhow::Result<R>,
    ) -> anyhow::Result<R> {
        let mut file = OpenOptions::new()
            .create(true)
            .read(true)
            .append(true)
            .open(&self.path)
            .with_context(|| format!("cannot open {}", self.path.display()))?;
        file.lock().with_context(|| format!("cannot lock {}", self.path.display()))?;
        let out = self.locked_inner(spec, &mut file, f);
        let _ = file.unlock();
        out
    }

    fn locked_inner<R>(
        &self,
        spec: &TuneSpec,
        file: &mut File,
        f: impl FnOnce(&mut State, &[JournalLine], &mut Appends) -> anyhow::Result<R>,
    ) -> anyhow::Result<R> {
        let mut text = String::new();
        file.seek(SeekFrom::Start(0))?;
        file.read_to_string(&mut text).with_context(|| format!("cannot read {}", self.path.display()))?;
        let torn = !text.is_empty() && !text.ends_with('\n');
        let mut lines = Vec::new();
        let mut state = State::default();
        let all: Vec<&str> = text.lines().collect();
        for (i, line) in all.iter().enumerate() {
            let v: JournalLine = match serde_json::from_str(line) {
                Ok(v) => v,
                // A worker killed while writing leaves its last line torn; nothing was lost but
                // that line (the trial is claimed and runs again, or is claimed anew).
                Err(_) if i + 1 == all.len() && torn => continue,
                Err(e) => bail!("{}:{}: not a journal line: {e}", self.path.display(), i + 1),
            };
            let at = |e: anyhow::Error| anyhow!("{}:{}: {e:#}", self.path.display(), i + 1);
            match &v {
                JournalLine::Claim(c) => {
                    let params = params_from_json(spec, &c.params).map_err(at)?;
                    state.claims.insert(c.trial, (c.worker.clone(), params));
                }
                JournalLine::Result(line) => {
                    let r = TrialResult::from_line(spec, line).map_err(at)?;
                    state.results.insert(r.trial, r);
                }
                JournalLine::Final(f) => state.finalised_by = Some(f.worker.clone()),
                JournalLine::Header(_) | JournalLine::Other => {}
            }
            lines.push(v);
        }
        let mut appends = Appends::default();
        let out = f(&mut state, &lines, &mut appends)?;
        if !appends.lines.is_empty() {
            let mut bytes = Vec::new();
            if torn {
                bytes.push(b'\n');
            }
            for l in &appends.lines {
                bytes.extend(l.to_bytes()?);
                bytes.push(b'\n');
            }
            file.write_all(&bytes).with_context(|| format!("cannot append to {}", self.path.display()))?;
            file.sync_data().with_context(|| format!("cannot sync {}", self.path.display()))?;
        }
        Ok(out)
    }
}
