//! One line of a tune's journal (`journal.jsonl`), typed: the header naming the tune, a claim
//! of a trial, a finished trial, the worker that writes the outputs. Written through a JSON
//! value, whose maps are ordered by key (the file's order since the first journals), and read
//! back by serde: no field is looked up by name. A trial's parameters are a table by the tune
//! space's keys, which only the space reads (`super::trials::params_from_json`).

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

/// A journal line, by its `kind`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum JournalLine {
    /// The first line: which tune the journal is of.
    #[serde(rename = "tune")]
    Header(Header),
    /// A trial claimed by a worker.
    Claim(Claim),
    /// A finished trial.
    Result(ResultLine),
    /// The worker that took the writing of the outputs.
    Final(Final),
    /// A kind this version does not know (a later version's line): kept, not read.
    #[serde(other)]
    Other,
}

impl JournalLine {
    /// The line as the journal writes it (one line of JSON, keys in order).
    ///
    /// # Errors
    /// A value JSON cannot hold.
    pub fn to_bytes(&self) -> serde_json::Result<Vec<u8>> {
        serde_json::to_vec(&serde_json::to_value(self)?)
    }
}

/// The header: the tune file, its hash and the harness that runs it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Trials asked of the sampler at once.
    pub batch_size: usize,
    /// The tune file.
    pub file: String,
    /// The harness version that wrote the journal.
    pub harness_version: String,
    /// The tune file's hash (16 hex digits).
    pub hash: String,
    /// The method tuned.
    pub method: String,
    /// The sampler.
    pub sampler: String,
    /// The sampler's seed.
    pub seed: u64,
}

impl Header {
    /// Whether a journal with this header continues the tune of `expected` (the same file
    /// content and the same harness).
    pub fn continues(&self, expected: &Header) -> bool {
        self.hash == expected.hash && self.harness_version == expected.harness_version
    }
}

/// A claim: trial `trial` is `worker`'s, with `params`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    /// The parameters by the space's keys.
    pub params: Map<String, Value>,
    /// The trial's index.
    pub trial: usize,
    /// The worker.
    pub worker: String,
}

/// The worker that writes the outputs once every trial is done.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Final {
    /// The worker.
    pub worker: String,
}

/// A finished trial as the journal keeps it (`super::trials::TrialResult`, its parameters
/// by key).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResultLine {
    /// Per constraint, which runs break it (absent in the first journals).
    #[serde(default)]
    pub broken: Vec<String>,
    /// Training runs that failed.
    pub failed_runs: usize,
    /// No run failed, every objective has a value, every constraint holds.
    pub feasible: bool,
    /// The first failure, or why an objective has no value.
    pub note: Option<String>,
    /// Per objective, the aggregate over the training runs.
    pub objectives: Vec<Option<f64>>,
    /// The tuner's own time on the trial [s].
    pub overhead_s: f64,
    /// The parameters by the space's keys.
    pub params: Map<String, Value>,
    /// The trial's runs' wall time [s].
    pub run_time_s: f64,
    /// Training runs.
    pub runs: usize,
    /// The trial's index.
    pub trial: usize,
    /// Per constraint, the training runs that break it.
    pub violations: Vec<usize>,
    /// The worker that ran it.
    pub worker: String,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_reads_back_as_written_and_keeps_the_files_key_order() {
        let claim = JournalLine::Claim(Claim {
            params: Map::from_iter([("lookahead_s".to_string(), Value::from(0.5))]),
            trial: 3,
            worker: "w1".into(),
        });
        let bytes = claim.to_bytes().unwrap();
        assert_eq!(
            String::from_utf8(bytes.clone()).unwrap(),
            r#"{"kind":"claim","params":{"lookahead_s":0.5},"trial":3,"worker":"w1"}"#
        );
        assert_eq!(serde_json::from_slice::<JournalLine>(&bytes).unwrap(), claim);
        let later: JournalLine = serde_json::from_str(r#"{"kind":"pause","worker":"w2"}"#).unwrap();
        assert_eq!(later, JournalLine::Other);
        assert!(serde_json::from_str::<JournalLine>(r#"{"kind":"claim","trial":1}"#).is_err());
    }
}
