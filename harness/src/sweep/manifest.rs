//! Manifests and provenance: what a sweep (or one shard of it) was asked to do, written as
//! `manifest.json` before its first run (the harness version, the scenario files with their
//! hashes, the filter, the whole run list and its own shard's part), and where and how it ran
//! (git revision, command line, machine, threads, UTC start), which goes to the per-shard
//! section of `summary.json`.

use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::{Deserialize, Serialize};

use super::store::write_atomic;
use crate::scenario::Scenario;

/// Name of the manifest file in an output folder.
pub const MANIFEST: &str = "manifest.json";

/// A scenario file of the sweep as the manifest records it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ScenarioEntry {
    /// Scenario name.
    pub name: String,
    /// Canonical path of the file.
    pub path: PathBuf,
    /// FNV-1a hash of its bytes (16 hex digits).
    pub hash: String,
}

/// Where and how a shard ran (not part of the deterministic outputs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// `git rev-parse HEAD` of the working directory, or `unknown`.
    pub git_revision: String,
    /// The command line.
    pub command_line: Vec<String>,
    /// Host name, OS, architecture, logical CPUs.
    pub machine: Machine,
    /// Worker threads.
    pub jobs: usize,
    /// When the shard started, UTC (`2026-12-14T03:20:00Z`).
    #[serde(default)]
    pub started_utc: String,
}

/// The machine a shard ran on. The fields are in alphabetical order: the manifest writes them
/// in this order, as it did when this was an ordered JSON map.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Machine {
    /// `x86_64`, `aarch64`.
    pub arch: String,
    /// Logical CPUs.
    pub cpus: usize,
    /// Host name.
    pub hostname: String,
    /// `linux`, `macos`.
    pub os: String,
}

/// `secs` since the Unix epoch as an ISO 8601 UTC time (civil-from-days, Hinnant's algorithm).
pub fn utc(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z", rem / 3600, rem % 3600 / 60, rem % 60)
}

impl Provenance {
    /// This process's provenance.
    pub fn here(jobs: usize) -> Self {
        let hostname = std::fs::read_to_string("/proc/sys/kernel/hostname")
            .map(|s| s.trim().to_string())
            .or_else(|_| std::env::var("HOSTNAME"))
            .unwrap_or_else(|_| "unknown".into());
        Self {
            git_revision: git_revision(),
            command_line: std::env::args().collect(),
            machine: Machine {
                hostname,
                os: std::env::consts::OS.to_string(),
                arch: std::env::consts::ARCH.to_string(),
                cpus: std::thread::available_parallelism().map_or(1, |n| n.get()),
            },
            jobs,
            started_utc: utc(std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs())),
        }
    }
}

/// What a sweep (or one shard of it) was asked to do.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Harness version.
    pub harness_version: String,
    /// The scenario target as given.
    pub target: PathBuf,
    /// The `--filter` expression.
    pub filter: Option<String>,
    /// The `--series` format, over the scenarios' `[sweep] series`.
    #[serde(default)]
    pub series: Option<crate::run::series_file::SeriesFormat>,
    /// The scenario files that loaded, in load order.
    pub scenarios: Vec<ScenarioEntry>,
    /// Messages of the scenario files that did not load.
    pub scenario_errors: Vec<String>,
    /// This shard (`K/N`; `1/1` for an unsharded sweep).
    pub shard: String,
    /// Ids of every run of the whole sweep, in key order.
    pub run_ids: Vec<String>,
    /// Ids of this shard's runs.
    pub shard_run_ids: Vec<String>,
    /// Where it ran.
    pub provenance: Provenance,
}

impl Manifest {
    /// Reads `dir/manifest.json`.
    ///
    /// # Errors
    /// A missing or unreadable manifest, named.
    pub fn read(dir: &Path) -> anyhow::Result<Self> {
        let path = dir.join(MANIFEST);
        let text = match robot::files::read_text(&path, robot::files::TEXT_LIMIT) {
            Ok(text) => text,
            Err(robot::files::ReadError::Io(e)) if e.kind() == std::io::ErrorKind::NotFound => {
                anyhow::bail!("{} has no {MANIFEST}: not a sweep output folder", dir.display())
            }
            Err(e) => anyhow::bail!("cannot read {}: {e}", path.display()),
        };
        serde_json::from_str(&text).with_context(|| format!("{}: not a manifest", path.display()))
    }

    /// Writes it to `dir/manifest.json`.
    ///
    /// # Errors
    /// I/O errors.
    pub fn write(&self, dir: &Path) -> anyhow::Result<()> {
        write_atomic(&dir.join(MANIFEST), (serde_json::to_string_pretty(self)? + "\n").as_bytes())
    }
}

/// The scenario entries of loaded scenarios.
pub fn scenario_entries(scenarios: &[Scenario]) -> Vec<ScenarioEntry> {
    scenarios
        .iter()
        .map(|s| ScenarioEntry {
            name: s.name.clone(),
            path: std::fs::canonicalize(&s.path).unwrap_or_else(|_| s.path.clone()),
            hash: format!("{:016x}", s.hash),
        })
        .collect()
}

/// `git rev-parse HEAD` of the working directory, or `unknown`.
pub fn git_revision() -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map_or_else(|| "unknown".into(), |o| String::from_utf8_lossy(&o.stdout).trim().to_string())
}

#[cfg(test)]
mod tests {
    #[test]
    fn utc_dates_are_civil() {
        assert_eq!(super::utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(super::utc(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(super::utc(1_797_206_399), "2026-12-13T23:59:59Z");
    }
}
