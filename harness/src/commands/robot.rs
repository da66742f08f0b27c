//! `harness robot`: the planner's model of a robot (joints, planes, the redundancy joint and
//! every candidate's score, limits, drives, what was inferred and why) as JSON, and
//! `--write-settings`.

use anyhow::{Context, bail};
use planner::{Model, PlaneRoll};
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
        "base_link": model.chain().base.link,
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
    let path = robot::settings::settings_path_for(urdf);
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

/// Writes the settings file of `urdf` when the robot does not load (`error`): the keys that
/// choose the chain, commented, one pair for each chain of seven revolute joints the URDF has
/// (`planner::seven_joint_chains`), and the error; an existing file is never overwritten.
/// Returns the path and the error to report (the command still fails: nothing was inferred).
pub fn write_partial_settings(
    urdf: &std::path::Path,
    error: &anyhow::Error,
) -> anyhow::Result<std::path::PathBuf> {
    let path = robot::settings::settings_path_for(urdf);
    if path.exists() {
        bail!("{}: exists; not overwritten (remove it to infer again)", path.display());
    }
    let chains = planner::seven_joint_chains(urdf)?;
    let mut text = format!(
        "# Planner settings for {}, written by `harness robot --write-settings`: the robot did not load,\n\
         # so nothing else was inferred. Why:\n# {}\n",
        urdf.file_name().map_or_else(|| urdf.display().to_string(), |n| n.to_string_lossy().into_owned()),
        format!("{error:#}").replace('\n', "\n# ")
    );
    if chains.is_empty() {
        text.push_str(
            "\n# No seven consecutive revolute arm joints in this URDF: give base_link and tip_link by hand.\n\
             # base_link = \"\"\n# tip_link = \"\"\n",
        );
    } else {
        text.push_str(
            "\n# Ambiguous: base_link and tip_link. Uncomment one pair (each gives seven revolute joints):\n",
        );
        for c in &chains {
            text.push_str(&format!(
                "\n# {} ... {}\n# base_link = {:?}\n# tip_link = {:?}\n",
                c.first_joint, c.last_joint, c.base_link, c.tip_link
            ));
        }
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

/// [`robot`]'s JSON as a page a person reads (`harness robot --pretty`): the same facts, with
/// what the less obvious fields mean.
pub fn pretty(d: &Value) -> String {
    use std::fmt::Write as _;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{}: {} joints, tip link {}, link radius {:.3} m (capsules around the link segments)",
        text(&d["robot"]),
        d["joints"].as_array().map_or(0, Vec::len),
        text(&d["tip_link"]),
        num(&d["link_radius_m"])
    );
    let _ = writeln!(
        o,
        "IK: {}{}; obstacle check: {} (in-plane = the paper's sections in the configuration planes, 3d = capsule distances)",
        text(&d["ik"]["solver"]),
        d["ik"]["closed_form_unavailable"]
            .as_str()
            .map_or_else(String::new, |w| format!(" (no closed form: {w})")),
        text(&d["clearance_check"])
    );
    let _ = writeln!(o, "\nRedundancy joint (its angle is psi): {}", text(&d["redundancy_joint"]));
    let _ = writeln!(o, "  why: {}", text(&d["redundancy_joint_why"]));
    let _ = writeln!(
        o,
        "  candidates (share = workspace samples where holding the joint leaves a self-motion interval wider than 0.5 rad):"
    );
    for c in d["redundancy_candidates"].as_array().into_iter().flatten() {
        let _ = writeln!(
            o,
            "    {:<24} share {:>4.0}%  median interval {:.2} rad  conditioning {:.3}  closed form {}  {}",
            text(&c["joint"]),
            100.0 * num(&c["share_of_samples_wider_than_0_5_rad"]),
            num(&c["median_interval_rad"]),
            num(&c["median_conditioning"]),
            if c["closed_form"].as_bool() == Some(true) { "yes" } else { "no" },
            if c["parameterises"].as_bool() == Some(true) { "parameterises" } else { "" }
        );
    }
    o.push_str(&joints_section(d));
    o.push_str(&planes_section(d));
    o.push_str(&drives_section(d));
    let _ = writeln!(
        o,
        "\nIK branches are named s+-e+-w+-: the sign of the shoulder, elbow and wrist roots of the closed form (shoulder = the joints at the base end, wrist = at the tip end)."
    );
    o.push_str(&notes_section(d));
    o
}

/// A JSON value as text (a string without its quotes).
fn text(v: &Value) -> String {
    v.as_str().map_or_else(|| v.to_string(), str::to_string)
}

/// A JSON number (`NaN` for anything else).
fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// The joints' limits, damping and friction, one line a joint.
fn joints_section(d: &Value) -> String {
    use std::fmt::Write as _;
    let mut o = String::new();
    let _ = writeln!(o, "\nJoints (limits from the URDF; damping and friction from <dynamics>):");
    let _ = writeln!(
        o,
        "    {:<24} {:>10} {:>10} {:>14} {:>10} {:>14} {:>10}",
        "name", "lower rad", "upper rad", "velocity rad/s", "effort N m", "damping N m s", "friction N m"
    );
    for j in d["limits"].as_array().into_iter().flatten() {
        let _ = writeln!(
            o,
            "    {:<24} {:>10.4} {:>10.4} {:>14.3} {:>10.1} {:>14.3} {:>10.3}",
            text(&j["name"]),
            num(&j["lower_rad"]),
            num(&j["upper_rad"]),
            num(&j["velocity_rad_s"]),
            num(&j["effort_nm"]),
            num(&j["damping_nm_s_rad"]),
            num(&j["friction_nm"])
        );
    }
    o
}

/// The configuration planes: kind, bias and joints.
fn planes_section(d: &Value) -> String {
    use std::fmt::Write as _;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "\nConfiguration planes (a roll joint, then the swing joints whose axes stay normal to the plane; real = every joint centre in the plane, virtual = offset sideways by bias):"
    );
    for (i, p) in d["planes"].as_array().into_iter().flatten().enumerate() {
        let joints: Vec<String> = p["joints"].as_array().into_iter().flatten().map(text).collect();
        let _ = writeln!(
            o,
            "    P{} {:<8} bias {:+.4} m  {}",
            i + 1,
            text(&p["kind"]),
            num(&p["bias_m"]),
            joints.join(", ")
        );
    }
    o
}

/// The simulator's drive gains and the command interface's limits, per joint.
fn drives_section(d: &Value) -> String {
    use std::fmt::Write as _;
    let mut o = String::new();
    let row = |v: &Value| -> String {
        v.as_array().map_or_else(
            || text(v),
            |a| a.iter().map(|x| format!("{:.4}", num(x))).collect::<Vec<_>>().join(" "),
        )
    };
    let dr = &d["drives"];
    let _ = writeln!(
        o,
        "\nDrives of the simulator, per joint (armature {} kg m^2 added to every joint's inertia):",
        num(&dr["armature_kg_m2"])
    );
    for (label, key, source) in [
        ("impedance stiffness [N m/rad]", "impedance_stiffness_nm_rad", "impedance_stiffness"),
        ("impedance damping [N m s/rad]", "impedance_damping_nm_s_rad", "impedance_damping"),
        ("velocity PI gain [N m s/rad]", "velocity_gain_nm_s_rad", "velocity_gain"),
        ("velocity PI integral [N m/rad]", "velocity_integral_gain_nm_rad", "velocity_integral_gain"),
    ] {
        let _ = writeln!(o, "    {label:<32} {}  ({})", row(&dr[key]), text(&dr["sources"][source]));
    }
    for (label, key) in [
        ("velocity [rad/s]", "interface_velocity_limit_rad_s"),
        ("acceleration [rad/s^2]", "interface_acceleration_limit_rad_s2"),
        ("jerk [rad/s^3]", "interface_jerk_limit_rad_s3"),
    ] {
        let _ = writeln!(o, "    command interface {label:<22} {}", row(&dr[key]));
    }
    o
}

/// What was inferred (not in a settings file) and the warnings.
fn notes_section(d: &Value) -> String {
    use std::fmt::Write as _;
    let mut o = String::new();
    for (label, key) in [("Inferred (not in a settings file)", "inferred"), ("Warnings", "warnings")] {
        let items = d[key].as_array().cloned().unwrap_or_default();
        if !items.is_empty() {
            let _ = writeln!(o, "\n{label}:");
            for i in items {
                let line = if i.is_object() {
                    format!("{} = {} ({})", text(&i["key"]), text(&i["value"]), text(&i["why"]))
                } else {
                    text(&i)
                };
                let _ = writeln!(o, "    {line}");
            }
        }
    }
    o
}
