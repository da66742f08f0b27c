//! What the (t, psi) feasibility map costs against a kinematic run of the same layout (issue
//! 33, README "Feasibility map: cost"). For each case, medians over repetitions: the map's cells
//! of the start's branch and the start's band (a fresh map each time), choosing the start on a
//! map already built (the candidates of the rule before the map, checked on it), and a
//! kinematic cp-opt run given the map (so that the run's figure holds no map).
//!
//!     cargo run --release -p harness --example map_cost [REPETITIONS]

use std::time::Instant;

use harness::run::closed_loop::{self, Mode, RunSpec};
use harness::scenario::Scenario;
use planner::feasibility::FeasibilityMap;
use planner::methods::{MethodKind, Task};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let reps: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(5);
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let cases = [
        ("scenarios/paper.toml", "none"),
        ("scenarios/paper.toml", "frame"),
        ("scenarios/paper.toml", "post"),
        ("scenarios/iiwa.toml", "frame"),
        ("scenarios/xarm7.toml", "none"),
        ("scenarios/xarm7.toml", "frame"),
    ];
    println!(
        "| scenario | layout | IK | the map's cells and band [ms] | choosing the start on it [ms] | kinematic cp-opt run [ms] | map / run |"
    );
    println!("| --- | --- | --- | ---: | ---: | ---: | ---: |");
    for (file, layout) in cases {
        let sc = Scenario::load(&root.join(file)).unwrap();
        let settings = sc.method_settings_axis()[0].1;
        let options = settings.clearance();
        let task = sc.task(layout).unwrap();
        let (mut map_ms, mut start_ms) = (Vec::new(), Vec::new());
        let mut kept = None;
        for _ in 0..reps {
            // The start on a map built before (what choosing it costs without the map's cells)...
            let prebuilt =
                FeasibilityMap::build(&task.problem(), options.safety_distance_m, options.margin_m);
            let with = Task { map: Some(&prebuilt), ..task };
            let start = planner::methods::initial_configuration(&with, &settings).unwrap();
            let started = Instant::now();
            std::hint::black_box(planner::methods::initial_configuration(&with, &settings).unwrap());
            start_ms.push(started.elapsed().as_secs_f64() * 1e3);
            // ... and the map's cells of the start's branch and its band, on a fresh map.
            let started = Instant::now();
            let map = FeasibilityMap::build(&task.problem(), options.safety_distance_m, options.margin_m);
            std::hint::black_box(planner::methods::start::band_of(&map, task.model, &start));
            map_ms.push(started.elapsed().as_secs_f64() * 1e3);
            kept = Some(map);
        }
        let map = kept.unwrap();
        let mut run_ms = Vec::new();
        for _ in 0..reps {
            let spec = RunSpec {
                task: Task { map: Some(&map), ..task },
                method: MethodKind::CpOpt,
                settings,
                sim: sc.sim_axis()[0].1,
                mode: Mode::Kinematic,
                record_tick_s: sc.record_tick_s(),
                external: None,
                plausible_error_m: None,
                geometry: None,
                acm: None,
            };
            let started = Instant::now();
            let record = closed_loop::run(&spec);
            assert!(record.error.is_none(), "{file} {layout}: {:?}", record.error);
            run_ms.push(started.elapsed().as_secs_f64() * 1e3);
        }
        let (m, st, r) = (median(map_ms), median(start_ms), median(run_ms));
        println!(
            "| {file} | {layout} | {} | {m:.1} | {st:.1} | {r:.1} | {:.0}% |",
            sc.model.ik_kind().name(),
            100.0 * m / r
        );
    }
}
