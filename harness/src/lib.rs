//! The harness library: where the planner and the simulator meet.
//!
//! Does: the command implementations behind the `harness` binary (robot inspection and
//! kinematics on the command line for now; scenarios, the closed loop, sweeps, tables and
//! figures as the issues land). Does not: kinematics or physics of its own (`planner`, `sim`).
//!
//! Dependencies and why: `planner` (the method), `sim` (the physics), `serde`/`serde_json`
//! (JSON output), `toml` (scenario files), `csv` (tables and time series), `nalgebra` (poses
//! at the boundary), `anyhow` (error context), `rayon` (runs in parallel), `indicatif` (the progress bar), `ctrlc`
//! (Ctrl-C keeps what finished), `plotters` (figures, PNG and SVG, with an embedded DejaVu font),
//! `clap` (the CLI, in the binary only), `rand` + `rand_pcg` (the seeded streams of generated
//! layouts and bootstrap intervals), `parry3d-f64` (the keep-out rules of generated layouts).

#![deny(missing_docs)]

pub mod check;
pub mod closed_loop;
pub mod commands;
pub mod layouts;
pub mod merge;
pub mod metrics;
pub mod output;
pub mod output_dir;
pub mod plot;
pub mod report;
pub mod run_store;
pub mod scenario;
pub mod shard;
pub mod stats;
pub mod sweep;
pub mod tables;
pub mod tunables;
