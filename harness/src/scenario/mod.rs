//! Scenario files (TOML, SI units): robot, task, obstacle layouts, sweep axes and the tunable
//! settings. Every key, its unit and its default: `scenarios/README.md`.
//!
//! This wing reads and validates a scenario: the file's schema (`schema`), its axes (`axes`),
//! its obstacle layouts, fixed and generated (`layouts`, `family`, `random`, `shift`), and the
//! classification of generated layouts (`classify`). Does not: run anything (`crate::run`),
//! decide which runs a sweep makes (`crate::sweep`), or write outputs (`crate::report`).
//!
//! Any tunable in `[method]` and `[sim]` may be a list; each list is a sweep axis.

pub mod axes;
pub mod circle;
pub mod classify;
pub mod family;
pub mod geometry;
pub mod layouts;
pub mod maps;
pub mod method_section;
pub mod one_or_many;
pub mod path_file;
pub mod random;
pub mod schema;
pub mod shift;
pub mod source;
pub mod study;
mod task_checks;
pub mod task_path;
pub mod text;
pub mod variant;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::external::{ExternalSpec, Launch};
use anyhow::{Context, anyhow, bail};
use planner::methods::{MethodKind, MethodSettings};
use planner::path::Path as TaskPath;
use robot::obstacles::{LayoutSpec, Obstacle};

use self::axes::{check_tunables, method_settings_axis_of, sim_axis_of, task_axis_of};
pub use self::schema::{Mode, TaskVariant};
use self::schema::{ModeName, ScenarioFile};
pub use self::text::{EXCERPT_CHARS, excerpt, fnv1a, line_of_key};
pub use self::variant::Variant;

/// What a scenario's runs depend on besides the harness: the file's bytes, and the bytes of
/// every file an external planner's command names (its script or program), so that run ids
/// and `--resume` see a changed planner. Modules the program loads itself are not covered.
fn identity_bytes(text: &str, externals: &BTreeMap<String, crate::external::ExternalSpec>) -> Vec<u8> {
    let mut bytes = text.as_bytes().to_vec();
    for spec in externals.values() {
        for arg in &spec.command {
            let file = spec.cwd.join(arg);
            if file.is_file()
                && let Ok(content) = std::fs::read(&file)
            {
                bytes.extend_from_slice(arg.as_bytes());
                bytes.extend_from_slice(&content);
            }
        }
    }
    bytes
}

/// `[sweep] methods`, or every built-in method and every `[external.NAME]` of the file.
fn methods_of(
    file: &ScenarioFile,
    externals: &BTreeMap<String, crate::external::ExternalSpec>,
) -> Vec<MethodKind> {
    file.sweep.as_ref().and_then(|s| s.methods.clone()).map_or_else(
        || {
            MethodKind::ALL
                .into_iter()
                .chain(externals.values().map(|e| MethodKind::External(e.name)))
                .collect()
        },
        |m| m.into_iter().map(|m| m.0).collect(),
    )
}

/// A loaded, validated scenario.
#[derive(Debug)]
pub struct Scenario {
    /// The file.
    pub path: PathBuf,
    /// Name (file stem unless given).
    pub name: String,
    /// The file as parsed.
    pub file: ScenarioFile,
    /// The robot.
    pub model: planner::Model,
    /// The URDF path as resolved.
    pub urdf: PathBuf,
    /// The circle at the first speed (geometry, figures, the classification of layouts).
    pub task_path: TaskPath,
    /// The circle at every speed of `[task] speed_m_s` and radius scale of `radius_scale`, in
    /// the order of [`TaskVariant::circle`].
    pub task_paths: Vec<TaskPath>,
    /// Built obstacle layouts by name, fixed and generated (`FAMILY#k`).
    pub layouts: BTreeMap<String, Vec<Obstacle>>,
    /// What the methods avoid on each layout: its obstacles, then the robot's body links
    /// (`body`), as [`planner::methods::Task::obstacles`] holds them.
    pub worlds: BTreeMap<String, Vec<Obstacle>>,
    /// The robot's own body links as the methods see them (the links off the arm's chain
    /// that some link of the arm is checked against; empty for the capsule model).
    pub body: Vec<Obstacle>,
    /// Every layout's obstacles as specs (generated ones as drawn).
    pub layout_specs: BTreeMap<String, LayoutSpec>,
    /// Generated families: name -> member layout names, in order.
    pub families: BTreeMap<String, Vec<String>>,
    /// Class of every generated layout (`free`, `blocking`, `infeasible`).
    pub classes: BTreeMap<String, self::classify::Class>,
    /// FNV-1a hash of the file's bytes (and of its external planners' program files), for
    /// provenance, run ids and `--resume`.
    pub hash: u64,
    /// External planners by short name (`[external.NAME]`), resolved.
    pub externals: BTreeMap<String, crate::external::ExternalSpec>,
    /// What loaded but deserves a word (a `[method]` list some methods do not read), each
    /// naming the file, line and key.
    pub warnings: Vec<String>,
    /// The (t, psi) feasibility maps, one per layout, task variant and safety distance, built
    /// once and shared by every run (`maps`).
    pub maps: maps::MapCache,
    /// The robot's collision geometry, which the verdict checks (`None`: the capsule model,
    /// `[robot] collision = "capsules"` or a URDF without shapes on the arm; said in
    /// `warnings`).
    pub geometry: Option<std::sync::Arc<robot::geometry::RobotGeometry>>,
    /// The text it was read from and the folder its relative paths start from (the Python
    /// package's `to_dict`, `replace` and pickling read it: `source`).
    pub source: source::Source,
}

/// The external planners of `file` (each resolved against `dir`) and the methods of its
/// sweep; a method `ext:NAME` without its section is refused.
fn externals_of(
    file: &ScenarioFile,
    dir: &Path,
    at: &dyn Fn(&str, &str) -> String,
) -> anyhow::Result<(BTreeMap<String, ExternalSpec>, Vec<MethodKind>)> {
    let mut externals = BTreeMap::new();
    for (short, section) in &file.external {
        let section_name = format!("external.{short}");
        let spec = crate::external::spec::resolve(short, section, dir, &|key| at(&section_name, key))?;
        externals.insert(short.clone(), spec);
    }
    let methods = methods_of(file, &externals);
    for m in &methods {
        if let MethodKind::External(name) = m
            && !externals.contains_key(name.short())
        {
            bail!(
                "{}: {name} has no [external.{}] section in this file (it says how to start the planner)",
                at("sweep", "methods"),
                name.short()
            );
        }
    }
    Ok((externals, methods))
}

/// The robot of `file`: its URDF (relative to `dir`) with the settings file it names, or the
/// one beside the URDF.
fn robot_of(
    file: &ScenarioFile,
    dir: &Path,
    at: &dyn Fn(&str, &str) -> String,
) -> anyhow::Result<planner::Model> {
    let urdf = dir.join(&file.robot.urdf);
    match &file.robot.settings {
        Some(s) => {
            let settings =
                robot::settings::read_settings(&dir.join(s)).with_context(|| at("robot", "settings"))?;
            planner::load_robot_with(&urdf, &settings)
        }
        None => planner::load_robot(&urdf),
    }
    .with_context(|| at("robot", "urdf"))
}

/// A fixed obstacle in the base or on the tool's path fails every run the same way, and so
/// does a link of the robot's own body on the tool's path: refused here, with its name, instead
/// (with the smallest safety distance asked for).
fn refuse_blocking_obstacles(
    file: &ScenarioFile,
    entries: &BTreeMap<String, self::layouts::LayoutEntry>,
    obstacles: &BTreeMap<String, Vec<Obstacle>>,
    keep: &self::family::KeepOut<'_>,
    at: &dyn Fn(&str, &str) -> String,
) -> anyhow::Result<()> {
    let least_safety = method_settings_axis_of(&file.method)
        .iter()
        .map(|(_, s)| s.safety_distance_m)
        .fold(f64::INFINITY, f64::min);
    for link in keep.body {
        if let Some(why) = keep.body_blocks_every_run(link, least_safety) {
            bail!("{}: {} of the robot: {why}; no run could pass it", at("robot", "urdf"), link.described());
        }
    }
    for (name, entry) in entries {
        if !matches!(entry, self::layouts::LayoutEntry::Fixed(_)) {
            continue;
        }
        for o in obstacles.get(name).into_iter().flatten() {
            if let Some(why) = keep.blocks_every_run(o, least_safety) {
                bail!(
                    "{}: obstacle {:?} of layout {name:?}: {why}; no run could pass it",
                    at(&format!("layouts.{name}"), "centre_m"),
                    o.name
                );
            }
        }
    }
    Ok(())
}

/// The names the tables' rows are keyed by: the scenario's (its `name`, or the file's stem),
/// its layouts', the robot's. A control character or a first character a spreadsheet reads
/// as a formula is refused where the name is written ([`text::unfit_name`]).
fn check_names(
    name: &str,
    given: bool,
    layouts: &BTreeMap<String, Vec<Obstacle>>,
    model: &planner::Model,
    shown: &str,
    at: &dyn Fn(&str, &str) -> String,
) -> anyhow::Result<()> {
    if let Some(why) = text::unfit_name(name) {
        let place = if given { at("", "name") } else { format!("{shown}: the file's name") };
        bail!("{place}: {why}; it names the scenario's rows in every table");
    }
    for layout in layouts.keys() {
        // A family's layout is named FAMILY#k: its family's name is the one written.
        let written = layout.split('#').next().unwrap_or(layout);
        if let Some(why) = text::unfit_name(written) {
            bail!(
                "{}: {why}; it names the layout's rows in every table",
                at(&format!("layouts.{written}"), "")
            );
        }
    }
    if let Some(why) = text::unfit_name(model.name()) {
        bail!("{}: the URDF's robot name: {why}", at("robot", "urdf"));
    }
    Ok(())
}

impl Scenario {
    /// Reads and validates the scenario at `path`; errors name the file, line and key.
    ///
    /// # Errors
    /// Unreadable file, TOML or schema errors (unknown keys, wrong types), impossible values
    /// (collinear circle points, bad obstacles, settings out of range), unloadable robot.
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let text = robot::files::read_text(path, robot::files::TEXT_LIMIT)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::parse(&source::Source { text, dir: dir.to_path_buf(), path: path.to_path_buf(), lines: true })
    }

    /// Reads and validates a scenario given as TOML text whose relative paths are relative to
    /// `dir` (the Python package's `loads` and `Scenario.from_dict`); messages name `label`
    /// (and the line, when `lines`) where a file's would name the file.
    ///
    /// # Errors
    /// As [`Scenario::load`].
    pub fn from_text(text: &str, dir: &Path, label: &str, lines: bool) -> anyhow::Result<Self> {
        let dir = std::path::absolute(dir).unwrap_or_else(|_| dir.to_path_buf());
        Self::parse(&source::Source { text: text.to_string(), path: dir.join(label), dir, lines })
    }

    fn parse(src: &source::Source) -> anyhow::Result<Self> {
        let (text, path, dir) = (&src.text, src.path.as_path(), src.dir.as_path());
        let shown = src.shown();
        let file: ScenarioFile =
            toml::from_str(text).map_err(|e| anyhow!("{shown}: {}", src.toml_error(&e)))?;
        let at = |section: &str, key: &str| src.at(section, key);
        let (externals, methods) = externals_of(&file, dir, &at)?;
        let study_axis = file.study.as_ref().map(|s| s.axis.as_str());
        let warnings = check_tunables(&file.method, &methods, study_axis, &at)?;
        if let Some(study) = &file.study {
            study.validate().map_err(|e| anyhow!("{}: {e}", at("study", "axis")))?;
        }
        let urdf = dir.join(&file.robot.urdf);
        let mut model = robot_of(&file, dir, &at)?;
        let t = &file.task;
        let (circles, teaching_configurations, unreached) = self::task_checks::paths(t, dir, &model, &at)?;
        let task_path = circles[0].clone();
        let mut warnings: Vec<String> = warnings.into_iter().chain(unreached).collect();
        warnings.extend(model.warnings().iter().map(|w| self::geometry::urdf_warning(&at, w)));
        warnings.extend(
            planner::infer::check_redundancy_joint_along(&model, &teaching_configurations)
                .map(|w| self::geometry::urdf_warning(&at, &w)),
        );
        if file.layouts.is_empty() {
            bail!("{shown}: at least one [layouts.NAME] table is needed (an empty one means no obstacles)");
        }
        let mut entries = BTreeMap::new();
        for (name, value) in &file.layouts {
            entries.insert(name.clone(), self::layouts::parse_entry(name, value.clone(), dir, &at)?);
        }
        // Generated layouts are classified with the methods' first settings (safety distance).
        let first_settings =
            method_settings_axis_of(&file.method).into_iter().next().map(|(_, s)| s).unwrap_or_default();
        first_settings.validate().map_err(|(key, reason)| anyhow!("{}: {reason}", at("method", key)))?;
        self::task_checks::check_steps(&file, &at)?;
        let geometry = self::geometry::geometry_of(
            &file,
            dir,
            &mut model,
            first_settings.safety_distance_m,
            &at,
            &mut warnings,
        )?;
        let body = match &geometry {
            Some(g) => g.body_obstacles().map_err(|e| anyhow!("{}: {e}", at("robot", "urdf")))?,
            None => Vec::new(),
        };
        let keep = self::family::KeepOut {
            model: &model,
            circle: &task_path,
            safety_distance_m: first_settings.safety_distance_m,
            body: &body,
        };
        self::task_checks::check_task_keys(t, &model, &at)?;
        let built = self::layouts::build(
            &entries,
            &keep,
            t.teaching_points.0[0],
            t.start_psi_rad,
            &first_settings,
            &at,
        )?;
        refuse_blocking_obstacles(&file, &entries, &built.obstacles, &keep, &at)?;
        let worlds = built.obstacles.iter().map(|(name, o)| (name.clone(), keep.world(o))).collect();
        let layouts = built.obstacles;
        let shortest = circles.iter().map(TaskPath::duration_s).fold(f64::INFINITY, f64::min);
        let defined = |l: &str| layouts.contains_key(l) || built.families.contains_key(l);
        self::task_checks::check_sweep(&file, shortest, &defined, &at)?;
        let name = file.name.clone().unwrap_or_else(|| src.default_name());
        check_names(&name, file.name.is_some(), &layouts, &model, &shown, &at)?;
        let scenario = Self {
            path: path.to_owned(),
            name,
            file,
            model,
            urdf,
            task_path,
            task_paths: circles,
            layouts,
            worlds,
            body,
            layout_specs: built.specs,
            families: built.families,
            classes: built.classes,
            hash: fnv1a(&identity_bytes(text, &externals)),
            externals,
            warnings,
            maps: maps::MapCache::default(),
            geometry,
            source: src.clone(),
        };
        let first_variant = scenario.first_task();
        let safety = first_settings.clearance().safety_distance_m;
        for (layout, map) in built.maps {
            let key = maps::key(&layout, first_variant.path, first_variant.teaching_points, safety);
            scenario.maps.insert(key, map);
        }
        scenario.check_axes(&at)?;
        Ok(scenario)
    }

    /// Every combination of the `[method]` and `[sim]` lists checked: the settings in range,
    /// each simulator built once, so that bad values and unstable drive gains are refused when
    /// the file loads, with the key's line.
    fn check_axes(&self, at: &dyn Fn(&str, &str) -> String) -> anyhow::Result<()> {
        for settings in self.method_settings_axis() {
            settings.1.validate().map_err(|(key, reason)| anyhow!("{}: {reason}", at("method", key)))?;
        }
        for (_, params) in self.sim_axis() {
            if let Err(e) = sim::Sim::new(&self.model, &[], params) {
                let key = match &e {
                    sim::SimError::InvalidParameter { key, .. } => *key,
                    _ => "",
                };
                bail!("{}: {e}", at("sim", key));
            }
        }
        Ok(())
    }

    /// Methods of the sweep.
    pub fn methods(&self) -> Vec<MethodKind> {
        methods_of(&self.file, &self.externals)
    }

    /// How a run of `method` on `layout` and `plant` starts its planner, when it is external;
    /// the seed is fixed by the scenario file, the layout, the method and the plant.
    pub fn launch<'a>(&'a self, method: MethodKind, layout: &'a str, plant: &'a str) -> Option<Launch<'a>> {
        self.external_of(method).map(|spec| self.launch_of(spec, method, layout, plant))
    }

    /// [`Scenario::launch`] of the planner `spec` (an in-process one's, say) as `method`.
    pub fn launch_of<'a>(
        &'a self,
        spec: &'a ExternalSpec,
        m: MethodKind,
        layout: &'a str,
        plant: &'a str,
    ) -> Launch<'a> {
        let seed = fnv1a(format!("{:016x}/{layout}/{m}/{plant}", self.hash).as_bytes());
        Launch {
            spec,
            urdf: &self.urdf,
            layout,
            plant,
            seed,
            echo_stderr: false,
            in_process: None,
            geometry: self.geometry.as_deref(),
        }
    }

    /// Whether `method`'s runs do not depend on the step period T: `common` (which tracks at
    /// its control tick) and an external planner asked every control tick (`tick = "control"`,
    /// the default). Such a method gets one run, not one per T.
    pub fn runs_free_of_step_period(&self, method: MethodKind) -> bool {
        match method {
            MethodKind::Common => true,
            MethodKind::External(_) => {
                self.external_of(method).is_none_or(|e| e.tick != crate::external::spec::Tick::StepPeriod)
            }
            _ => false,
        }
    }

    /// The `[external.NAME]` planner of an `ext:NAME` method.
    pub fn external_of(&self, method: MethodKind) -> Option<&crate::external::ExternalSpec> {
        match method {
            MethodKind::External(name) => self.externals.get(name.short()),
            _ => None,
        }
    }

    /// The file format of the runs' time series (`[sweep] series`, default Parquet).
    pub fn series_format(&self) -> schema::SeriesFormat {
        self.file.sweep.as_ref().and_then(|s| s.series).unwrap_or_default()
    }

    /// Step periods of the sweep [s] (default [0.75]).
    pub fn step_periods_s(&self) -> Vec<f64> {
        self.file.sweep.as_ref().and_then(|s| s.step_periods_s.clone()).unwrap_or_else(|| vec![0.75])
    }

    /// Layouts of the sweep: the `[sweep] layouts` (a family name standing for all its
    /// members), or every fixed layout and every family member.
    pub fn layout_names(&self) -> Vec<String> {
        let named = self.file.sweep.as_ref().and_then(|s| s.layouts.clone()).unwrap_or_else(|| {
            self.layouts
                .keys()
                .filter(|l| !l.contains('#'))
                .cloned()
                .chain(self.families.keys().cloned())
                .collect()
        });
        named
            .into_iter()
            .flat_map(|l| match self.families.get(&l) {
                Some(members) => members.clone(),
                None => vec![l],
            })
            .collect()
    }

    /// The family a layout belongs to, if it is generated.
    pub fn family_of<'a>(&self, layout: &'a str) -> Option<&'a str> {
        layout.split_once('#').map(|(f, _)| f).filter(|f| self.families.contains_key(*f))
    }

    /// Whether `layout` is a generated layout classified infeasible (not run).
    pub fn is_infeasible(&self, layout: &str) -> bool {
        matches!(self.classes.get(layout), Some(self::classify::Class::Infeasible { .. }))
    }

    /// Modes of the sweep.
    pub fn modes(&self) -> Vec<Mode> {
        self.file.sweep.as_ref().and_then(|s| s.modes.clone()).map_or_else(
            || vec![Mode::Physics],
            |m| {
                m.into_iter()
                    .map(|m| match m {
                        ModeName::Physics => Mode::Physics,
                        ModeName::Kinematic => Mode::Kinematic,
                    })
                    .collect()
            },
        )
    }

    /// Where the verdict's allowed pairs came from, each file named from the scenario's folder:
    /// the same words however the scenario was given (a sharded sweep's nodes give absolute
    /// paths); runs.csv's `acm` column and every run's record (`None`: the capsule model).
    pub fn acm_shown(&self) -> Option<String> {
        self.geometry.as_ref().map(|g| g.acm.shown_from(self.path.parent().unwrap_or(Path::new(""))))
    }

    /// Recording tick [s].
    pub fn record_tick_s(&self) -> f64 {
        self.file.sim.record_tick_s.unwrap_or(0.01)
    }

    /// Every combination of the `[method]` lists, with a label of the keys that vary
    /// (`via=rest,compensation_gain=0.5`; empty when nothing varies). The step period is set
    /// per run.
    pub fn method_settings_axis(&self) -> Vec<(Variant, MethodSettings)> {
        method_settings_axis_of(&self.file.method)
    }

    /// Every combination of the `[sim]` lists, labelled like [`Self::method_settings_axis`].
    pub fn sim_axis(&self) -> Vec<(Variant, sim::SimParams)> {
        sim_axis_of(&self.file.sim)
    }

    /// Every combination of the `[task]` lists, with a label of the keys that vary
    /// (`speed_m_s=0.02,teaching_points=4`; empty when nothing varies).
    pub fn task_axis(&self) -> Vec<(Variant, TaskVariant)> {
        task_axis_of(&self.file.task)
    }

    /// The first task variant (first speed, first number of teaching points).
    pub fn first_task(&self) -> TaskVariant {
        self.task_axis()[0].1
    }

    /// The task for `layout` at the first speed and number of teaching points.
    ///
    /// # Errors
    /// Unknown layout.
    pub fn task(&self, layout: &str) -> anyhow::Result<planner::methods::Task<'_>> {
        self.task_variant(layout, &self.first_task())
    }

    /// The task for `layout` in `variant`.
    ///
    /// # Errors
    /// Unknown layout.
    pub fn task_variant(
        &self,
        layout: &str,
        variant: &TaskVariant,
    ) -> anyhow::Result<planner::methods::Task<'_>> {
        let obstacles = self.worlds.get(layout).ok_or_else(|| {
            let names: Vec<&str> = self.layouts.keys().map(String::as_str).collect();
            anyhow!("{}: no layout {layout:?}; the layouts are {}", self.path.display(), names.join(", "))
        })?;
        Ok(planner::methods::Task {
            model: &self.model,
            path: &self.task_paths[variant.path],
            obstacles,
            teaching_points: variant.teaching_points,
            start_psi_rad: self.file.task.start_psi_rad,
            map: None,
        })
    }

    /// The feasibility map of `layout` in `variant` for the safety distance of `settings`,
    /// built the first time it is asked for and shared after.
    ///
    /// # Errors
    /// Unknown layout.
    pub fn feasibility(
        &self,
        layout: &str,
        variant: &TaskVariant,
        settings: &planner::methods::MethodSettings,
    ) -> anyhow::Result<maps::MapHandle> {
        let task = self.task_variant(layout, variant)?;
        let options = settings.clearance();
        let key = maps::key(layout, variant.path, variant.teaching_points, options.safety_distance_m);
        Ok(self.maps.get(key, || {
            planner::feasibility::FeasibilityMap::build(
                &task.problem(),
                options.safety_distance_m,
                options.margin_m,
            )
        }))
    }
}
