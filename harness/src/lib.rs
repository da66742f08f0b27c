//! The harness library: where the planner and the simulator meet, in wings that call only
//! downward, `commands` -> `tune` -> `report` -> `sweep` -> `run` -> `scenario` -> `external`:
//!
//! - [`scenario`]: the scenario file (schema, axes, fixed and generated obstacle layouts, the
//!   classification of generated ones);
//! - [`run`]: one run, a method and a plant in the closed loop for one turn, its metrics, its
//!   time series (written and read back);
//! - [`sweep`]: the plan (expansion, filters, run ids), its execution, shards, the crash-safe
//!   store and resume, manifests and provenance, the merge of shard folders, the output folder;
//! - [`report`]: runs.csv and Table 5, summary.json, statistics over layout families, the
//!   effect of tunable lists, figures, index.html, replays and strips, the golden check;
//! - [`tune`]: `harness tune`, a search over a method's tunables with objectives and
//!   constraints on the runs' metrics, a journal several workers share, and the validation of
//!   the best setting on held-out layouts;
//! - [`external`]: planners of the user's, child processes driven over JSON lines
//!   (`docs/PROTOCOL.md`), below `run` and beside `scenario`;
//! - [`commands`]: one thin module per subcommand of the `harness` binary (whose `main.rs` only
//!   parses the command line).
//!
//! `harness/tests/architecture.rs` fails when an import goes up a wing or two files import
//! each other. Does not: kinematics or physics of its own (`planner`, `sim`).
//!
//! Dependencies and why: `planner` (the method), `sim` (the physics), `serde`/`serde_json`
//! (JSON output), `toml` (scenario files), `csv` (tables and time series), `nalgebra` (poses
//! at the boundary), `anyhow` (error context), `rayon` (runs in parallel), `indicatif` (the progress bar), `ctrlc`
//! (Ctrl-C keeps what finished), `nix` (an external planner's process group killed safely), `plotters` (figures, PNG and SVG, with an embedded DejaVu font),
//! `clap` (the CLI, in the binary only), `rand` + `rand_pcg` (the seeded streams of generated
//! layouts, bootstrap intervals and the random sampler), `tpe` (the model-based sampler of
//! `harness tune`: TPE is what Optuna, the field's usual tuner, uses by default, and this crate is
//! a small, dependency-light implementation by the author of Optuna's Rust port) with `rand10`
//! (the rand version it takes), `parry3d-f64` (the keep-out rules of generated layouts), `flate2`
//! (gzip: the run files and the replay pages' data, lossless), `base64` (a replay page's gzipped
//! data as text in the page).

#![deny(missing_docs)]

pub mod commands;
pub mod external;
pub mod report;
pub mod run;
pub mod scenario;
pub mod sweep;
pub mod tune;
