//! `harness scene SCENARIO [--layout L] [--method M --t T]`: the arm at the start every method
//! takes (or at time t of a method's run), the circle and the obstacles, as a picture in three
//! projections (`scene.png`, `scene.svg`) and as the report's 3D replay page (`replay.html`);
//! on stdout the configuration (joint values, tool pose, psi, branch), the links as `fk --links`
//! prints them and, per obstacle, the nearest link and its distance as the verdict measures them
//! (the URDF's collision shapes, or the capsule segment under the capsule model), so that a box
//! can be placed by looking and checked by number; with `--q`, every distance (`super::distances`).

use std::path::{Path, PathBuf};

use anyhow::anyhow;
use nalgebra::Vector3;
use planner::methods::MethodKind;
use serde_json::{Value, json};

use super::Failure;
use crate::report::pages::TableView;
use crate::report::scene_figure::{SceneData, draw_scene};
use crate::run::closed_loop;
use crate::run::pipeline::{self, RunKey};
use crate::run::series::Series;
use crate::scenario::Scenario;

/// What `harness scene` draws.
#[derive(Clone, Debug)]
pub struct SceneArgs<'a> {
    /// The scenario file.
    pub scenario: &'a Path,
    /// The layout (default: the scenario's first).
    pub layout: Option<&'a str>,
    /// The method whose run is drawn at `t` (needed with `t`).
    pub method: Option<MethodKind>,
    /// The instant of the run [s] (default: the start, nothing run).
    pub t: Option<f64>,
    /// Step period of the run (default: the scenario's first).
    pub step_period: Option<f64>,
    /// `kinematic` or `physics` (default: the scenario's first `[sweep] modes`).
    pub mode: Option<&'a str>,
    /// Output folder.
    pub out: &'a Path,
}

/// Replay frames every this many seconds (the report's series tick).
const REPLAY_TICK_S: f64 = 0.05;

/// Draws the scene and returns what it printed; exit 2 for bad input, 1 when there is no start
/// configuration or the run ended before `t`.
///
/// # Errors
/// `(exit code, error)`.
pub fn scene(args: &SceneArgs<'_>) -> Result<Value, Failure> {
    let input = |e: anyhow::Error| (2u8, e);
    let sc = Scenario::load(args.scenario).map_err(input)?;
    let layout = match args.layout {
        Some(l) => l.to_string(),
        None => sc.layout_names().into_iter().next().ok_or_else(|| input(anyhow!("no layout")))?,
    };
    let task = sc.task(&layout).map_err(input)?;
    let (_, mut settings) = sc.method_settings_axis().into_iter().next().expect("at least one combination");
    let (q, trace, series, when) = match (args.t, args.method) {
        (None, None) => {
            let start = planner::methods::initial_configuration(&task, &settings).map_err(|e| {
                (1, anyhow!("{}, layout {layout}: no start configuration: {e}", args.scenario.display()))
            })?;
            let p1 = sc.task_path.sample(0.0).pose.translation.vector;
            (start.q, Vec::new(), one_frame(start.q, p1), "the start".to_string())
        }
        (Some(_), None) => return Err(input(anyhow!("--t needs --method: the run whose instant to draw"))),
        (t, Some(method)) => run_instant(args, &sc, &layout, &mut settings, method, t)?,
    };
    let fk = super::fk::fk(&sc.model, q.as_slice()).map_err(input)?;
    let nearest = nearest_links(&sc, &layout, &q);
    let notes = scene_notes(&sc, &layout, &when, &q, &fk, &nearest, settings.safety_distance_m);
    std::fs::create_dir_all(args.out)
        .map_err(|e| input(anyhow!("cannot create {}: {e}", args.out.display())))?;
    let title = format!("Scene: {}, layout {layout}, {when}", sc.name);
    let data = SceneData { title: title.clone(), scenario: &sc, layout: &layout, q, trace, notes };
    let stem = args.out.join("scene");
    crate::report::style::render(
        &stem,
        (1200, 900),
        true,
        |r| draw_scene(r, &data),
        |r| draw_scene(r, &data),
    )
    .map_err(input)?;
    crate::report::replay::write_assets(args.out).map_err(input)?;
    let label = args.method.map_or_else(|| "start".to_string(), |m| m.name().to_string());
    let view = TableView { title, scenario: &sc, layout: &layout, runs: vec![(label, &series)] };
    crate::report::replay::write_page(args.out, "replay.html", "assets", None, &view).map_err(input)?;
    let files: Vec<PathBuf> =
        ["scene.png", "scene.svg", "replay.html"].iter().map(|f| args.out.join(f)).collect();
    Ok(json!({
        "scenario": sc.name,
        "robot": sc.model.name(),
        "layout": layout,
        "at": when,
        "q_rad": q.iter().copied().collect::<Vec<f64>>(),
        "configuration": fk,
        "links": super::fk::links(&sc.model, &q),
        "safety_distance_m": settings.safety_distance_m,
        "obstacles": nearest,
        "files": files,
    }))
}

/// What the scene draws of an instant: the configuration, the tool's trace up to it, the
/// replay's series and the words for when it is.
type Instant = (planner::JointVector, Vec<nalgebra::Vector3<f64>>, Series, String);

/// The configuration, the tool's trace, the replay's series and the words for "when" of the
/// `method` run at `t` (0 when not given): the run executed as the sweep would.
fn run_instant(
    args: &SceneArgs<'_>,
    sc: &Scenario,
    layout: &str,
    settings: &mut planner::methods::MethodSettings,
    method: planner::methods::MethodKind,
    t: Option<f64>,
) -> Result<Instant, Failure> {
    let input = |e: anyhow::Error| (2u8, e);
    let layout = layout.to_string();
    settings.step_period_s = args.step_period.unwrap_or_else(|| sc.step_periods_s()[0]);
    let mode = super::run::mode_of(sc, args.mode).map_err(input)?;
    let (_, sim) = sc.sim_axis().into_iter().next().expect("at least one combination");
    let plant = crate::sweep::plan::plant_name(mode, sim.drive);
    let key = RunKey {
        layout: layout.clone(),
        task: sc.first_task(),
        method,
        settings: *settings,
        sim,
        mode,
        plant,
    };
    let (record, _) =
        pipeline::prepare(sc, &key).map_err(input)?.execute(&std::sync::atomic::AtomicBool::new(false));
    let t = t.unwrap_or(0.0);
    let duration = sc.task_path.duration_s();
    if !(0.0..=duration + 1e-9).contains(&t) {
        return Err(input(anyhow!("--t {t}: the circle runs from t = 0 to {duration:.3} s")));
    }
    let last = record.samples.last().map_or(f64::NEG_INFINITY, |s| s.t_s);
    if t > last + 1e-9 {
        let why = record.error.clone().unwrap_or_default();
        return Err((1, anyhow!("--t {t}: the {method} run ended at t = {last:.3} s: {why}")));
    }
    let upto: Vec<&closed_loop::Sample> = record.samples.iter().take_while(|s| s.t_s <= t + 1e-9).collect();
    let at = upto.last().copied().unwrap_or(&record.samples[0]);
    let label = format!("{method}, t = {:.3} s", at.t_s);
    Ok((at.q, upto.iter().map(|s| s.actual_m).collect(), Series::of(&record.samples, REPLAY_TICK_S), label))
}

/// The words beside the scene: scenario, psi and branch, q, the link radius and safety
/// distance, and each obstacle's distance from its nearest link.
fn scene_notes(
    sc: &Scenario,
    layout: &str,
    when: &str,
    q: &planner::JointVector,
    fk: &Value,
    nearest: &[Value],
    safety_distance_m: f64,
) -> Vec<String> {
    let mut notes = vec![
        format!("{} ({}), layout {layout}, {when}", sc.name, sc.model.name()),
        format!(
            "psi = {:.4} rad ({}), branch {}",
            fk["psi_rad"].as_f64().unwrap_or(f64::NAN),
            fk["redundancy_joint"].as_str().unwrap_or(""),
            fk["branch"].as_str().unwrap_or("-")
        ),
        format!("q [rad] = {}", q.iter().map(|v| format!("{v:.3}")).collect::<Vec<_>>().join(", ")),
        format!("link radius {:.3} m; safety distance {:.3} m", sc.model.link_radius_m(), safety_distance_m),
    ];
    if nearest.is_empty() {
        notes.push("no obstacles in this layout".into());
    }
    for n in nearest {
        let from = match n["link"].as_str() {
            Some(link) => format!("link {link} (its URDF collision shapes)"),
            None => format!("the surface of link segment {} (plane {})", n["segment"], n["plane"]),
        };
        notes.push(format!(
            "{}: {:.3} m from {from}",
            n["obstacle"].as_str().unwrap_or(""),
            n["distance_m"].as_f64().unwrap_or(f64::NAN),
        ));
    }
    notes
}

/// Per obstacle part of `layout`, then per link of the robot's own body, the nearest link at
/// `q` and its distance [m] as the verdict measures it: the robot's collision geometry (the
/// moving link), or under the capsule model the link segment (numbered from 1 as
/// `links.segments` lists them, with its plane) and the distance from its capsule's surface; 0
/// or less when they touch.
fn nearest_links(sc: &Scenario, layout: &str, q: &planner::JointVector) -> Vec<Value> {
    if let Some(g) = &sc.geometry {
        let obstacles = sc.layouts.get(layout).map_or(&[][..], Vec::as_slice);
        let d = g.distances(sc.model.chain(), q, obstacles);
        let parts = obstacles.iter().flat_map(|o| o.parts.iter()).map(|p| (p.name.as_str(), false));
        let body = sc.body.iter().map(|o| (o.name.as_str(), true));
        return parts
            .chain(body)
            .map(|(name, body_link)| {
                let best = d.obstacles.iter().filter(|e| e.1 == name).min_by(|a, b| a.2.total_cmp(&b.2));
                let mut entry = json!({
                    "obstacle": name,
                    "distance_m": best.map_or(f64::INFINITY, |e| e.2),
                    "link": best.map(|e| e.0.clone()),
                });
                if body_link {
                    entry["body_link"] = json!(true);
                }
                entry
            })
            .collect();
    }
    capsule_nearest_links(sc, layout, q)
}

/// [`nearest_links`] under the capsule model.
fn capsule_nearest_links(sc: &Scenario, layout: &str, q: &planner::JointVector) -> Vec<Value> {
    use parry3d_f64::math::{Pose as P3, Vector as V3};
    use parry3d_f64::shape::Capsule;
    let mut ws = planner::Kinematics::new(&sc.model);
    let kin = sc.model.kinematics(q, &mut ws);
    let r = sc.model.link_radius_m();
    let parts = sc.layouts.get(layout).into_iter().flatten().flat_map(|o| o.parts.iter());
    parts
        .map(|part| {
            let (pose, cuboid) = part.parry();
            // Segments numbered as `fk --links` lists them: one polyline from the base, plane
            // after plane.
            let mut best = (f64::INFINITY, 0, 0);
            let segments =
                kin.plane_points.iter().enumerate().flat_map(|(k, pts)| pts.windows(2).map(move |w| (k, w)));
            for (j, (k, w)) in segments.enumerate() {
                {
                    let capsule =
                        Capsule::new(V3::new(w[0].x, w[0].y, w[0].z), V3::new(w[1].x, w[1].y, w[1].z), r);
                    let d = parry3d_f64::query::distance(&P3::IDENTITY, &capsule, &pose, &cuboid)
                        .map_or(f64::INFINITY, |d| d.distance);
                    if d < best.0 {
                        best = (d, k, j);
                    }
                }
            }
            json!({ "obstacle": part.name, "distance_m": best.0, "segment": best.2 + 1, "plane": best.1 + 1 })
        })
        .collect()
}

/// A replay of one frame: the arm standing at `q` with the tool at `tool`.
fn one_frame(q: planner::JointVector, tool: Vector3<f64>) -> Series {
    Series {
        t: vec![0.0],
        target: vec![tool],
        actual: vec![tool],
        err_mm: vec![0.0],
        q: vec![q.into()],
        qdot: vec![[0.0; planner::DOF]],
        clearance_mm: vec![f64::NAN],
    }
}
