//! A sweep: the plan (scenarios expanded into runs, filters, run ids: `plan`), its execution in
//! parallel (`execute`), shards (`shard`), the crash-safe store of finished runs and resume
//! (`store`), manifests and provenance (`manifest`), the merge of shard folders (`merge`), its `summary.json` as one type (`summary_file`), the
//! output folder it owns (`output_dir`), and the whole sequence for `harness sweep`
//! (`runner`).
//!
//! Does not: run the closed loop itself (`crate::run`), read scenario files
//! (`crate::scenario`), or write tables, statistics, figures and reports (`crate::report`): a
//! sweep hands its finished runs back (`execute::Finished`) for the report to write.

pub mod execute;
pub mod manifest;
pub mod merge;
pub mod output_dir;
pub mod plan;
pub mod runner;
pub mod shard;
pub mod store;
pub mod summary_file;
