//! One run: a method and a plant in the closed loop for one turn of the circle
//! (`closed_loop`), what it records (`record`), the metrics of that (`metrics`), its cycles of the step
//! period (`cycles`), what marks it (`marks`: contacts, the safety distance, clamped commands, the planner's process), where its start transient ends (`settling`), its time series written and
//! read back (`series` the columns and CSV, `series_parquet`, `series_file` which of the two), what `harness run` writes for it (`summary`), and the one place a run is prepared and executed
//! (`pipeline`).
//!
//! Does not: read scenario files (`crate::scenario` gives the task), decide which runs a sweep
//! makes or store them (`crate::sweep`), or draw and tabulate results (`crate::report`).

pub mod closed_loop;
pub mod cycles;
pub mod marks;
pub mod metrics;
pub mod pipeline;
pub mod record;
pub mod series;
pub mod series_file;
pub mod series_parquet;
pub mod settling;
pub mod summary;
