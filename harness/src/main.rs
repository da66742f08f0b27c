//! The `harness` command line. See `harness --help`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use harness::commands;
use harness::sweep::runner::SweepArgs;
use harness::sweep::shard::Shard;

/// `--series`: a format's name, listed in `--help` (the library knows no command line).
fn series_format() -> impl clap::builder::TypedValueParser<Value = commands::sweep::SeriesFormat> {
    use {clap::builder::TypedValueParser as _, commands::sweep::SeriesFormat as F};
    clap::builder::PossibleValuesParser::new(F::ALL.map(F::extension)).map(|n| F::named(&n).expect("listed"))
}

/// Simulation-in-the-loop evaluation of configuration-plane trajectory planning.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Print the robot's joints, configuration planes and redundancy joint as JSON, with the
    /// settings inferred from the URDF (and why), the IK solver and the obstacle check used.
    Robot {
        /// URDF file; its planner settings (`<name>.toml`) are found beside it, and inferred
        /// when there is none.
        #[arg(long)]
        robot: PathBuf,
        /// Write the settings file beside the URDF (`<name>.toml`) with what was inferred and
        /// the pairs of links allowed to touch (`[collision] allowed`); an existing file keeps
        /// everything it has and only gets the pairs it lacks.
        #[arg(long)]
        write_settings: bool,
        /// A readable page instead of JSON (the same facts, with what the fields mean).
        #[arg(long)]
        pretty: bool,
        /// A folder that holds package folders, for the URDF's `package://` mesh paths
        /// (repeatable; searched before `ROS_PACKAGE_PATH`).
        #[arg(long = "package-path")]
        package_paths: Vec<PathBuf>,
        /// An SRDF whose `<disable_collisions>` are the pairs allowed to touch.
        #[arg(long)]
        srdf: Option<PathBuf>,
        /// The planner settings file, when it is not beside the URDF (a scenario's `[robot]
        /// settings`).
        #[arg(long)]
        settings: Option<PathBuf>,
    },
    /// Forward kinematics: tip pose for joint values, as JSON.
    Fk {
        /// URDF file; its planner settings (`<name>.toml`) are found beside it.
        #[arg(long)]
        robot: PathBuf,
        /// The planner settings file, when it is not beside the URDF (`[robot] settings`).
        #[arg(long)]
        settings: Option<PathBuf>,
        /// Joint values q1,...,q7 [rad].
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true, required = true)]
        q: Vec<f64>,
        /// Print only the arguments of `harness ik` that solve back to q (`--position ...
        /// --rotation ... --psi ...`), for `harness ik --robot R $(harness fk ... --ik-args)`.
        #[arg(long)]
        ik_args: bool,
        /// Also print the arm as the obstacle checks see it (`links`): every joint's centre and
        /// axis and every link segment (capsule axis) in the base frame, with the link radius.
        #[arg(long)]
        links: bool,
    },
    /// Inverse kinematics with the redundancy parameter psi, as JSON: the closed form where
    /// the robot has one, the numerical IK where not (`harness robot` says which).
    Ik {
        /// URDF file; its planner settings (`<name>.toml`) are found beside it.
        #[arg(long)]
        robot: PathBuf,
        /// The planner settings file, when it is not beside the URDF (`[robot] settings`).
        #[arg(long)]
        settings: Option<PathBuf>,
        /// Tip position x,y,z in the base frame [m].
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true, required = true)]
        position: Vec<f64>,
        /// Tip rotation matrix r11,r12,...,r33, row-major.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true, required = true)]
        rotation: Vec<f64>,
        /// Redundancy parameter: the angle of the robot's redundancy joint [rad]. Without it,
        /// each branch uses the psi that keeps every joint farthest from its limits.
        #[arg(long, allow_negative_numbers = true)]
        psi: Option<f64>,
        /// Print every branch's solution instead of the one farthest from the limits.
        #[arg(long)]
        all: bool,
        /// Only this IK branch (`s+e-w+`, as `fk` and `ik` print them).
        #[arg(long, allow_hyphen_values = true)]
        branch: Option<String>,
    },
    /// The psi nearest to a previous one at which every configuration plane is clear of the
    /// obstacles (in-plane check, DESIGN 3.5), as JSON.
    Clear {
        /// URDF file; its planner settings (`<name>.toml`) are found beside it.
        #[arg(long)]
        robot: PathBuf,
        /// The planner settings file, when it is not beside the URDF (`[robot] settings`).
        #[arg(long)]
        settings: Option<PathBuf>,
        /// Obstacle layout table (TOML: `[[boxes]]`, `[[frames]]`; see scenarios/README.md).
        #[arg(long)]
        obstacles: PathBuf,
        /// Tip position x,y,z in the base frame [m].
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true, required = true)]
        position: Vec<f64>,
        /// Tip rotation matrix r11,r12,...,r33, row-major.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true, required = true)]
        rotation: Vec<f64>,
        /// Previous redundancy parameter [rad]; the search starts here.
        #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
        psi_prev: f64,
        /// Branch (like s+e-w+); default: the branch that needs the smallest psi change.
        #[arg(long)]
        branch: Option<planner::Branch>,
        /// Distance kept between link surfaces and obstacles [m].
        #[arg(long, default_value_t = 0.02)]
        safety_distance_m: f64,
    },
    /// One run of a scenario: a method on a layout at a step period, for one full circle;
    /// writes `series.csv` and `summary.json` into `--out`.
    Run {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// `common`, `cp`, `cp-opt`, `diffik`, or `ext:NAME` for the scenario's `[external.NAME]`.
        #[arg(long)]
        method: planner::methods::MethodKind,
        /// Obstacle layout name from the scenario.
        #[arg(long)]
        layout: String,
        /// Step period of cp / cp-opt [s] (default: the scenario's first `[sweep]
        /// step_periods_s`).
        #[arg(long)]
        step_period: Option<f64>,
        /// Via rule of `common` (`heuristic`, `rest`, `path`); default: the scenario's first.
        #[arg(long)]
        via: Option<planner::methods::ViaRule>,
        /// `physics` or `kinematic` (exact integration of the commands); default: the
        /// scenario's first `[sweep] modes` (physics when it names none).
        #[arg(long)]
        mode: Option<String>,
        /// Drive of the physics mode: `ideal`, `impedance` or `velocity_pi` (default: the
        /// scenario's first `[sim] drive`).
        #[arg(long)]
        drive: Option<String>,
        /// Output folder.
        #[arg(long, default_value = "results/run")]
        out: PathBuf,
        /// A tunable on top of the scenario's `[method]`, `KEY=VALUE` (repeatable: `--set
        /// compensation_gain=0.5 --set end_of_step_corrections=0`); `run.tunables` lists all.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Expand every scenario of a folder (or one file) into its runs, run them in parallel,
    /// and write runs.csv, table5.csv, table5.md, series/ and summary.json.
    Sweep {
        /// Scenario file, or folder whose *.toml files are scenarios.
        target: PathBuf,
        /// Output folder.
        #[arg(long, default_value = "results")]
        out: PathBuf,
        /// Worker threads (default: every core).
        #[arg(long)]
        jobs: Option<usize>,
        /// Only runs matching key=pattern,... (keys: scenario, robot, layout, method,
        /// step_period_s, variant, mode, plant; `*` in patterns); matching none is an error.
        #[arg(long)]
        filter: Option<String>,
        /// Exit with 0 even when runs failed (their rows say why). Without it a failed run
        /// makes the exit status 1; a refused scenario file always makes it 2, and a filter
        /// that matches nothing is an error before anything is written.
        #[arg(long)]
        allow_failures: bool,
        /// Also exit with 1 when a run carries one of these marks (comma-separated: contact,
        /// limits, branch, flagged = any of those three, safety, clamped, process, marked =
        /// any flag or mark; README "Marks"). Default: none, the rows mark them.
        #[arg(long, value_delimiter = ',', value_name = "MARKS")]
        fail_on: Vec<commands::fail_on::FailOn>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Also draw the figures (PNG) and index.html (as `harness plot OUT`).
        #[arg(long)]
        plot: bool,
        /// Draw every figure as SVG too, beside its PNG (implies --plot).
        #[arg(long)]
        svg: bool,
        /// The file format of the runs' time series under OUT/series (default: the scenario's
        /// `[sweep] series`, else parquet).
        #[arg(long, value_parser = series_format())]
        series: Option<commands::sweep::SeriesFormat>,
        /// Run only shard K of N (`--shard 2/3`): a deterministic part of the run list,
        /// balanced by expected cost; merge the shards' folders with `harness merge`.
        #[arg(long)]
        shard: Option<Shard>,
        /// Skip the runs already complete in the output folder (same scenario file, same
        /// harness version); run the others and rewrite the tables.
        #[arg(long)]
        resume: bool,
        /// Print the run ids (of the shard, with `--shard`) and their count; run nothing.
        #[arg(long)]
        list: bool,
    },
    /// Search a method's tunables (the `[tune]` table of a scenario file) on training layouts,
    /// validate the best setting against the defaults on held-out test layouts, and write
    /// trials.csv, pareto.csv, best.toml, validation.md and index.html into `--out`
    Tune {
        /// Scenario file with a `[tune]` table.
        file: PathBuf,
        /// Output folder (holds the journal; a fresh tune clears the tune's files in it).
        #[arg(long, default_value = "results/tune")]
        out: PathBuf,
        /// Trials, overriding the file's `trials`.
        #[arg(long)]
        trials: Option<usize>,
        /// Continue the journal in the output folder: after a kill, or as one more worker on
        /// the same journal (every worker of a cluster job passes it).
        #[arg(long)]
        resume: bool,
        /// This worker's name in the journal; a worker restarted under its name finishes the
        /// trials it had claimed.
        #[arg(long, default_value = "main")]
        worker: String,
        /// Worker threads (default: every core); the results do not depend on it.
        #[arg(long)]
        jobs: Option<usize>,
        /// No line per batch.
        #[arg(long)]
        quiet: bool,
    },
    /// Merge the output folders of a sharded sweep into the tables, series and summary the
    /// unsharded sweep would have written.
    Merge {
        /// The shards' output folders.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Output folder of the merged sweep.
        #[arg(long)]
        out: PathBuf,
        /// Also draw the figures (PNG) and index.html.
        #[arg(long)]
        plot: bool,
        /// Draw every figure as SVG too, beside its PNG (implies --plot).
        #[arg(long)]
        svg: bool,
        /// Exit with 0 even when runs failed (without it a failed run makes the status 1).
        #[arg(long)]
        allow_failures: bool,
        /// Also exit with 1 when a run carries one of these marks (as `sweep --fail-on`).
        #[arg(long, value_delimiter = ',', value_name = "MARKS")]
        fail_on: Vec<commands::fail_on::FailOn>,
    },
    /// Print every obstacle layout of a scenario, generated families with the class of each
    /// member (free, blocking, infeasible, with the reason), as JSON; run nothing.
    Layouts {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Also draw each fixed layout's (t, psi) feasibility map with the start into this
        /// folder (`LAYOUT_psi_map.png` and `.svg`).
        #[arg(long, value_name = "DIR")]
        plot: Option<PathBuf>,
    },
    /// Draw the arm at the start (or at time --t of a --method's run) with the circle and the
    /// obstacles: OUT/scene.png and scene.svg in three projections, OUT/replay.html in 3D; print
    /// the configuration and each obstacle's nearest link and distance.
    Scene {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Layout (default: the scenario's first).
        #[arg(long)]
        layout: Option<String>,
        /// The method whose run to draw at --t (`common`, `cp`, `cp-opt`, `diffik`, `ext:NAME`).
        #[arg(long)]
        method: Option<planner::methods::MethodKind>,
        /// Instant of the run [s] (default: the start, where nothing is run).
        #[arg(long)]
        t: Option<f64>,
        /// Step period of the run [s] (default: the scenario's first).
        #[arg(long)]
        step_period: Option<f64>,
        /// `kinematic` or `physics` (default: the scenario's first `[sweep] modes`).
        #[arg(long)]
        mode: Option<String>,
        /// Output folder.
        #[arg(long, default_value = "results/scene")]
        out: PathBuf,
        /// Joint values q1,...,q7 [rad]: print every distance the verdict checks at them (each
        /// moving link to each obstacle and body link, each self pair) as JSON, not a drawing.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        q: Option<Vec<f64>>,
    },
    /// Draw the figures of a finished sweep (PNG and SVG under OUT/figures) and OUT/index.html.
    Plot {
        /// Sweep output folder.
        out: PathBuf,
        /// Draw every figure as SVG too, beside its PNG.
        #[arg(long)]
        svg: bool,
    },
    /// Compare a sweep's tables (runs.csv, table5.csv, stats.csv) with the golden ones; exit 1
    /// with one line per problem on a regression, a missing or an extra run.
    Check {
        /// Sweep output folder.
        out: PathBuf,
        /// Folder of the golden tables (no default: CI names its own, e.g. results/golden).
        #[arg(long)]
        golden: PathBuf,
        /// Allowed relative growth of an error.
        #[arg(long, default_value_t = 0.05)]
        rel_tol: f64,
        /// Allowed absolute growth of an error [mm].
        #[arg(long, default_value_t = 0.001)]
        abs_tol_mm: f64,
        /// Also write the report as JSON to this file (`passed`, `problems`, ...).
        #[arg(long)]
        json: Option<PathBuf>,
        /// Also write the report as JUnit XML to this file (one test case per run and row).
        #[arg(long)]
        junit: Option<PathBuf>,
    },
    /// Make a sweep's tables (runs.csv, table5.csv, stats.csv) the golden ones.
    Bless {
        /// Sweep output folder.
        out: PathBuf,
        /// Folder of the golden tables (no default, so that a bless in the wrong directory
        /// cannot overwrite a project's golden tables).
        #[arg(long)]
        golden: PathBuf,
    },
    /// Run a built-in exercise in the simulator (sinusoidal joint velocity commands from a
    /// mid-range start) and print tracking error, FK agreement, open-loop drift and speed.
    Simcheck {
        /// URDF file; its planner settings (`<name>.toml`) are found beside it.
        #[arg(long)]
        robot: PathBuf,
        /// The planner settings file, when it is not beside the URDF (`[robot] settings`).
        #[arg(long)]
        settings: Option<PathBuf>,
        /// Length of the exercise [s].
        #[arg(long, default_value_t = 10.0)]
        seconds: f64,
        /// Release the arm with the drives off instead (gravity, armature and the URDF's joint
        /// damping and friction only) and record the joints every millisecond.
        #[arg(long)]
        passive: bool,
        /// Start configuration q1,...,q7 of `--passive` [rad] (default: mid-range).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        q0: Option<Vec<f64>>,
        /// Start velocities of `--passive` [rad/s] (default: at rest).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        qdot0: Option<Vec<f64>>,
        /// Reflected rotor inertia of every joint [kg m^2].
        #[arg(long, default_value_t = 0.1)]
        armature: f64,
        /// Physics step [s].
        #[arg(long, default_value_t = 0.001)]
        physics_step: f64,
        /// Gravity off.
        #[arg(long)]
        no_gravity: bool,
        /// Leave out the URDF's joint damping and friction.
        #[arg(long)]
        no_joint_dynamics: bool,
        /// `--passive`: CSV of the joints (`t_s` and one column per URDF joint, every ms).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// What a command prints on success: one JSON object, or lines of text.
enum Output {
    Json(serde_json::Value),
    Text(String),
}

/// Exit codes (ripgrep's): 0 success, 1 the computation found no answer or a check failed,
/// 2 bad input or I/O.
fn run(cli: Cli) -> Result<Output, commands::Failure> {
    let input = |e: anyhow::Error| (2, e);
    match cli.command {
        Command::Plot { out, svg } => commands::plot::plot(&out, svg).map(Output::Text),
        Command::Layouts { scenario, plot } => {
            commands::layouts::layouts(&scenario, plot.as_deref()).map(Output::Json).map_err(input)
        }
        Command::Scene { scenario, layout, q: Some(q), .. } => {
            commands::distances::distances(&scenario, layout.as_deref(), &q).map(Output::Json)
        }
        Command::Scene { scenario, layout, method, t, step_period, mode, out, q: None } => {
            commands::scene::scene(&commands::scene::SceneArgs {
                scenario: &scenario,
                layout: layout.as_deref(),
                method,
                t,
                step_period,
                mode: mode.as_deref(),
                out: &out,
            })
            .map(Output::Json)
        }
        Command::Merge { shards, out, plot, svg, allow_failures, fail_on } => {
            commands::merge::merge(&shards, &out, plot, svg, allow_failures, &fail_on).map(Output::Text)
        }
        Command::Sweep {
            target,
            out,
            jobs,
            filter,
            allow_failures,
            fail_on,
            quiet,
            plot,
            svg,
            series,
            shard,
            resume,
            list,
        } => {
            let jobs = commands::jobs_or_cores(jobs);
            let args = SweepArgs {
                target,
                out,
                jobs,
                filter,
                progress: !quiet,
                shard: shard.unwrap_or(Shard::WHOLE),
                resume,
                stop: None,
                on_run: None,
                series,
            };
            if list {
                return commands::sweep::list(&args).map(Output::Text);
            }
            commands::sweep::sweep(&args, plot, svg, allow_failures, &fail_on).map(Output::Text)
        }
        Command::Tune { file, out, trials, resume, worker, jobs, quiet } => {
            let jobs = commands::jobs_or_cores(jobs);
            let args = commands::tune::TuneArgs {
                file,
                out,
                trials,
                resume,
                worker,
                jobs,
                progress: !quiet,
                stop: None,
            };
            commands::tune::tune(&args).map(Output::Text)
        }
        Command::Check { out, golden, rel_tol, abs_tol_mm, json, junit } => {
            let tol = harness::report::check::Tolerance { rel: rel_tol, abs_mm: abs_tol_mm };
            commands::check::check(&out, &golden, tol, json.as_ref(), junit.as_ref()).map(Output::Text)
        }
        Command::Bless { out, golden } => commands::check::bless(&out, &golden).map(Output::Text),
        Command::Run { scenario, method, layout, step_period, via, mode, drive, out, set } => {
            commands::run::run(&commands::run::RunArgs {
                scenario: &scenario,
                request: commands::run::RunRequest {
                    step_period,
                    via,
                    mode: mode.as_deref(),
                    drive: drive.as_deref(),
                    set: &set,
                    ..commands::run::RunRequest::new(method, &layout)
                },
                out: &out,
            })
            .map(Output::Json)
        }
        tool @ (Command::Robot { .. }
        | Command::Fk { .. }
        | Command::Ik { .. }
        | Command::Simcheck { .. }
        | Command::Clear { .. }) => robot_tool(tool),
    }
}

/// The robot tools (`robot`, `fk`, `ik`, `simcheck`, `clear`): one robot, no scenario.
fn robot_tool(command: Command) -> Result<Output, commands::Failure> {
    let input = |e: anyhow::Error| (2, e);
    match command {
        Command::Robot { robot, write_settings, pretty, package_paths, srdf, settings } => {
            let args = commands::collision::RobotArgs {
                urdf: &robot,
                settings: settings.as_deref(),
                write_settings,
                package_paths: &package_paths,
                srdf: srdf.as_deref(),
            };
            let d = commands::collision::describe_command(&args)?;
            let page = || commands::robot::pretty(&d) + &commands::collision::pretty(&d["collision"]);
            Ok(if pretty { Output::Text(page()) } else { Output::Json(d) })
        }
        Command::Fk { robot, settings, q, ik_args, links } => {
            let model = commands::load_robot_with(&robot, settings.as_deref()).map_err(input)?;
            if ik_args {
                commands::fk::ik_args(&model, &q).map(Output::Text).map_err(input)
            } else {
                let mut out = commands::fk::fk(&model, &q).map_err(input)?;
                if links {
                    let q = planner::JointVector::from_iterator(q.iter().copied());
                    out["links"] = commands::fk::links(&model, &q);
                }
                Ok(Output::Json(out))
            }
        }
        Command::Ik { robot, settings, position, rotation, psi, all, branch } => {
            let model = commands::load_robot_with(&robot, settings.as_deref()).map_err(input)?;
            let pose = commands::args::pose_from_args(&position, &rotation).map_err(input)?;
            let branch = branch
                .map(|b| b.parse::<planner::Branch>().map_err(|e| input(anyhow::anyhow!("--branch: {e}"))))
                .transpose()?;
            commands::ik::ik(&model, &pose, psi, all, branch).map(Output::Json).map_err(|e| (1, e))
        }
        Command::Simcheck {
            robot,
            settings,
            seconds,
            passive,
            q0,
            qdot0,
            armature,
            physics_step,
            no_gravity,
            no_joint_dynamics,
            out,
        } => {
            let model = commands::load_robot_with(&robot, settings.as_deref()).map_err(input)?;
            let params = sim::SimParams {
                armature_kg_m2: armature,
                dt_s: physics_step,
                gravity: !no_gravity,
                joint_dynamics: !no_joint_dynamics,
                ..sim::SimParams::default()
            };
            if passive {
                let joints = |flag: &str, v: Option<Vec<f64>>, default: planner::JointVector| match v {
                    Some(v) => commands::args::joint_vector(flag, &v),
                    None => Ok(default),
                };
                let args = commands::simcheck::PassiveArgs {
                    q0: joints("--q0", q0, sim::exercise::mid_range(&model)).map_err(input)?,
                    qdot0: joints("--qdot0", qdot0, planner::JointVector::zeros()).map_err(input)?,
                    seconds,
                    params,
                    out,
                };
                return commands::simcheck::passive(&model, &args).map(Output::Json).map_err(|e| (1, e));
            }
            commands::simcheck::simcheck(&model, seconds, params).map(Output::Json).map_err(|e| (1, e))
        }
        Command::Clear {
            robot,
            settings,
            obstacles,
            position,
            rotation,
            psi_prev,
            branch,
            safety_distance_m,
        } => {
            let model = commands::load_robot_with(&robot, settings.as_deref()).map_err(input)?;
            let obstacles = commands::args::read_obstacles(&obstacles).map_err(input)?;
            let pose = commands::args::pose_from_args(&position, &rotation).map_err(input)?;
            let options = planner::clearance::ClearanceOptions {
                safety_distance_m,
                ..planner::clearance::ClearanceOptions::default()
            };
            commands::clear::clear(&model, &pose, &obstacles, psi_prev, branch, &options)
                .map(Output::Json)
                .map_err(|e| (1, e))
        }
        _ => unreachable!("run() hands only the robot tools over"),
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(Output::Json(value)) => {
            println!("{value}");
            ExitCode::SUCCESS
        }
        Ok(Output::Text(text)) => {
            println!("{text}");
            ExitCode::SUCCESS
        }
        Err((code, e)) => {
            eprintln!("harness: {}", commands::message_of(&e));
            ExitCode::from(code)
        }
    }
}
