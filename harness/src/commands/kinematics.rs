//! `harness robot | fk | ik`: the planner's model and kinematics on the command line.

use anyhow::{Context, anyhow, bail};
use nalgebra::{Matrix3, Rotation3, Translation3};
use planner::redundancy::{PsiSearch, Solution};
use planner::{Branch, DOF, JointVector, Model, PlaneRoll, Pose};
use serde_json::{Value, json};

/// Description of the robot: joints, configuration planes, redundancy joint.
pub fn robot(model: &Model) -> Value {
    let names: Vec<&str> = model.joints().iter().map(|j| j.name.as_str()).collect();
    let planes: Vec<Value> = model
        .planes()
        .iter()
        .map(|p| {
            let mut joints = Vec::new();
            let roll = match p.roll {
                PlaneRoll::Joint(j) => {
                    joints.push(names[j]);
                    json!({ "joint": names[j] })
                }
                PlaneRoll::FixedTwist { angle_rad } => {
                    json!({ "fixed_twist_deg": angle_rad.to_degrees() })
                }
            };
            joints.extend(p.elements.iter().map(|e| names[e.joint]));
            json!({
                "joints": joints,
                "kind": if p.is_virtual() { "virtual" } else { "real" },
                "roll": roll,
                "bias_m": p.bias_m(),
            })
        })
        .collect();
    let limits: Vec<Value> = model
        .joints()
        .iter()
        .map(|j| {
            json!({
                "name": j.name,
                "lower_rad": j.limits.lower,
                "upper_rad": j.limits.upper,
                "velocity_rad_s": j.limits.velocity,
                "effort_nm": j.limits.effort,
                "damping_nm_s_rad": j.dynamics.damping,
                "friction_nm": j.dynamics.friction,
            })
        })
        .collect();
    // Every joint scored as the redundancy parameter (planner::infer::candidates), and why
    // the one used won: inferred, or named in the settings file.
    let scores = planner::infer::redundancy_candidates(model);
    let candidates: Vec<Value> = scores
        .iter()
        .map(|c| {
            json!({
                "joint": c.name,
                "parameterises": planner::infer::candidates::parameterises(c),
                "share_of_samples_wider_than_0_5_rad": c.share,
                "median_interval_rad": c.median_interval_rad,
                "median_conditioning": c.median_conditioning,
                "closed_form": c.closed_form,
            })
        })
        .collect();
    let why = model.inferred().iter().find(|i| i.key == "redundancy_joint").map_or_else(
        || {
            let (best, why) = planner::infer::candidates::choose(&scores, model.upper_arm_roll());
            if best == model.redundancy_joint() {
                format!("named in the settings file; the scores agree: {why}")
            } else {
                format!("named in the settings file; the scores would choose {why}")
            }
        },
        |i| i.why.clone(),
    );
    json!({
        "robot": model.name(),
        "joints": names,
        "planes": planes,
        "redundancy_joint": names[model.redundancy_joint()],
        "redundancy_joint_why": why,
        "redundancy_candidates": candidates,
        "tip_link": model.chain().tip_link,
        "link_radius_m": model.link_radius_m(),
        "limits": limits,
        "drives": drives(model),
        "inferred": model.inferred().iter().map(|i| json!({ "key": i.key, "value": i.value, "why": i.why })).collect::<Vec<_>>(),
        "warnings": model.warnings(),
        "ik": {
            "solver": model.ik_kind().name(),
            "closed_form_unavailable": model.closed_form_unavailable(),
        },
        "clearance_check": model.clearance_check().name(),
        "planes_unavailable": model.planes_unavailable(),
    })
}

/// Writes the settings file of `urdf` (beside it, `<name>.toml`) with the settings `model`
/// inferred, each with its reason as a comment; an existing file is never overwritten.
pub fn write_settings(urdf: &std::path::Path, model: &Model) -> anyhow::Result<std::path::PathBuf> {
    let path = planner::settings_path_for(urdf);
    if path.exists() {
        bail!("{}: exists; not overwritten (remove it to infer again)", path.display());
    }
    let mut text = format!(
        "# Planner settings for {}, written by `harness robot --write-settings` from what it inferred.\n\
         # Edit freely: every key given here overrides the inference.\n",
        urdf.file_name().map_or_else(|| urdf.display().to_string(), |n| n.to_string_lossy().into_owned())
    );
    for w in model.warnings() {
        text.push_str(&format!("# warning: {w}\n"));
    }
    if let Some(why) = model.closed_form_unavailable() {
        text.push_str(&format!("# IK: numerical ({why})\n"));
    }
    for i in model.inferred() {
        text.push_str(&format!("\n# {}\n{} = {}\n", i.why, i.key, i.value));
    }
    std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}

/// The simulated drives of `model`: the gains each torque drive uses (from the settings'
/// `[drive]` or the rules of `sim::drive`, with their source and the inertias the rules used,
/// with the default armature), and the command interface's limits.
fn drives(model: &Model) -> Value {
    let armature = sim::SimParams::default().armature_kg_m2;
    let bodies = sim::RigidBodyModel::new(model);
    let g = sim::DriveGains::of(model, &bodies, armature);
    let limits = sim::interface::InterfaceLimits::of(model);
    let sources = g.sources.map(|s| s.name());
    json!({
        "armature_kg_m2": armature,
        "impedance_stiffness_nm_rad": g.stiffness_nm_rad,
        "impedance_damping_nm_s_rad": g.damping_nm_s_rad,
        "velocity_gain_nm_s_rad": g.velocity_gain_nm_s_rad,
        "velocity_integral_gain_nm_rad": g.integral_gain_nm_rad,
        "sources": {
            "impedance_stiffness": sources[0],
            "impedance_damping": sources[1],
            "velocity_gain": sources[2],
            "velocity_integral_gain": sources[3],
        },
        "heaviest_inertia_kg_m2": g.heaviest_inertia_kg_m2,
        "lightest_inertia_kg_m2": g.lightest_inertia_kg_m2,
        "free_inertia_kg_m2": g.free_inertia_kg_m2,
        "interface_velocity_limit_rad_s": limits.velocity_rad_s,
        "interface_acceleration_limit_rad_s2": limits.acceleration_rad_s2,
        "interface_jerk_limit_rad_s3": limits.jerk_rad_s3,
        "inertials_derived": bodies.warnings(),
    })
}

/// Parses exactly `n` comma-separated values given to `flag`.
fn exactly<const N: usize>(flag: &str, values: &[f64]) -> anyhow::Result<[f64; N]> {
    let arr: [f64; N] = values
        .try_into()
        .map_err(|_| anyhow!("{flag} needs {N} comma-separated values, got {}", values.len()))?;
    if let Some(v) = arr.iter().find(|v| !v.is_finite()) {
        bail!("{flag}: {v} is not a finite number");
    }
    Ok(arr)
}

/// One finite value per joint, given to `flag`.
///
/// # Errors
/// When `values` does not have one finite value per joint.
pub fn joint_vector(flag: &str, values: &[f64]) -> anyhow::Result<JointVector> {
    Ok(JointVector::from(exactly::<DOF>(flag, values)?))
}

/// Tip pose for the joint values `q`.
///
/// # Errors
/// When `q` does not have one finite value per joint.
pub fn fk(model: &Model, q: &[f64]) -> anyhow::Result<Value> {
    let q = JointVector::from(exactly::<DOF>("--q", q)?);
    let pose = model.fk(&q);
    let r = pose.rotation.matrix();
    Ok(json!({
        "position_m": [pose.translation.x, pose.translation.y, pose.translation.z],
        "rotation": (0..3).map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]).collect::<Vec<_>>(),
    }))
}

/// Builds a pose from a position and a row-major rotation matrix. Matrices typed with a few
/// digits are accepted when within 1e-3 of a rotation, and replaced by the nearest rotation.
///
/// # Errors
/// Wrong value counts, non-finite values, or a matrix farther than 1e-3 from a rotation.
pub fn pose_from_args(position: &[f64], rotation: &[f64]) -> anyhow::Result<Pose> {
    let p = exactly::<3>("--position", position)?;
    let r = exactly::<9>("--rotation", rotation)?;
    let m = Matrix3::from_row_slice(&r);
    let defect = (m.transpose() * m - Matrix3::identity()).amax();
    if defect > 1e-3 || m.determinant() < 0.0 {
        bail!(
            "--rotation is not a proper rotation matrix (|R^T R - I| = {defect:.2e}, det = {:.6})",
            m.determinant()
        );
    }
    let nearest = Rotation3::from_matrix_eps(&m, 1e-15, 100, Rotation3::identity());
    Ok(Pose::from_parts(Translation3::new(p[0], p[1], p[2]), nearest))
}

fn solution_json(model: &Model, s: &Solution) -> Value {
    json!({
        "q": s.q.as_slice(),
        "psi": s.psi,
        "branch": s.branch.to_string(),
        "limit_margin_rad": model.limit_margin(&s.q),
    })
}

/// IK solutions for `pose`: with `psi`, at that psi (the branch farthest from the limits, or
/// every branch with `all`); without, per branch the psi farthest from the limits (the best
/// branch, or every branch with `all`).
///
/// # Errors
/// When no branch reaches the pose: the message of the first branch's failure.
pub fn ik(model: &Model, pose: &Pose, psi: Option<f64>, all: bool) -> anyhow::Result<Value> {
    let mut solutions: Vec<Solution> = Vec::new();
    let mut first_error = None;
    match psi {
        Some(psi) => {
            for (branch, result) in model.ik_branches(pose, psi)? {
                match result {
                    Ok(q) => solutions.push(Solution { q, psi, branch }),
                    Err(e) => {
                        first_error.get_or_insert(format!("{branch}: {e}"));
                    }
                }
            }
        }
        None => {
            for branch in Branch::ALL {
                match model.ik_best_psi(pose, branch, PsiSearch::default()) {
                    Ok(s) => solutions.push(s),
                    Err(e) => {
                        first_error.get_or_insert(format!("{branch}: {e}"));
                    }
                }
            }
        }
    }
    if solutions.is_empty() {
        return Err(anyhow!(first_error.unwrap_or_default())).context("no IK solution");
    }
    if !all {
        let best = solutions
            .iter()
            .copied()
            .max_by(|a, b| model.limit_margin(&a.q).total_cmp(&model.limit_margin(&b.q)))
            .expect("not empty");
        solutions = vec![best];
    }
    Ok(json!({ "solutions": solutions.iter().map(|s| solution_json(model, s)).collect::<Vec<_>>() }))
}

/// Reads an obstacle layout table (TOML) from `path`.
///
/// # Errors
/// Unreadable file, or a message with the file, line and key of the first problem.
pub fn read_obstacles(path: &std::path::Path) -> anyhow::Result<Vec<planner::obstacles::Obstacle>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let spec: planner::obstacles::LayoutSpec = toml::from_str(&text)
        .map_err(|e| anyhow!("{}: {}", path.display(), planner::settings::describe_toml_error(&text, &e)))?;
    spec.build().map_err(|e| anyhow!("{}: {e}", path.display()))
}

/// The psi nearest to `psi_prev` that keeps every plane clear of `obstacles` (on `branch`, or
/// on the branch that needs the smallest change), with the per-plane clearances.
///
/// # Errors
/// When no branch reaches the pose clear of the obstacles: the first branch's reason.
pub fn clear(
    model: &Model,
    pose: &Pose,
    obstacles: &[planner::obstacles::Obstacle],
    psi_prev: f64,
    branch: Option<Branch>,
    options: &planner::clearance::ClearanceOptions,
) -> anyhow::Result<Value> {
    let branches: Vec<Branch> = match branch {
        Some(b) => vec![b],
        None => Branch::ALL.to_vec(),
    };
    let mut best: Option<(Branch, planner::clearance::Cleared)> = None;
    let mut first_error = None;
    for b in branches {
        match model.solve_clear(pose, psi_prev, b, obstacles, options) {
            Ok(c) => {
                let better = best.as_ref().is_none_or(|(_, o)| {
                    let (d, od) = ((c.psi - psi_prev).abs(), (o.psi - psi_prev).abs());
                    d < od - 1e-12
                        || (d <= od + 1e-12 && c.report.min_clearance_m() > o.report.min_clearance_m())
                });
                if better {
                    best = Some((b, c));
                }
            }
            Err(e) => {
                first_error.get_or_insert(format!("{b}: {e}"));
            }
        }
    }
    let Some((b, c)) = best else {
        return Err(anyhow!(first_error.unwrap_or_default())).context("no clear configuration");
    };
    let planes = c.report.per_plane_m(model.planes().len());
    let finite = |v: f64| if v.is_finite() { json!(v) } else { Value::Null };
    Ok(json!({
        "q": c.q.as_slice(),
        "psi": c.psi,
        "branch": b.to_string(),
        "safety_distance_m": options.safety_distance_m,
        "min_clearance_m": finite(c.report.min_clearance_m()),
        "planes": planes.iter().enumerate().map(|(k, &v)| json!({ "plane": format!("P{}", k + 1), "min_clearance_m": finite(v) })).collect::<Vec<_>>(),
        "pairs": c.report.pairs.iter().map(|p| json!({
            "plane": format!("P{}", p.plane + 1),
            "link": p.link,
            "obstacle": p.obstacle,
            "clearance_m": p.clearance_m,
        })).collect::<Vec<_>>(),
    }))
}
