//! The sweep axes of a scenario: every combination of the lists in `[method]`, `[sim]` and
//! `[task]`, each labelled with the keys that vary, and the check that every `[method]` key is
//! read by some method of the sweep. Does not: decide which runs a method needs (`crate::sweep`).

use std::fmt;

use anyhow::bail;
use planner::methods::{MethodKind, MethodSettings};

use super::method_section::MethodSection;
use super::schema::{
    DriveName, InterfaceName, MotorModelName, OneOrMany, SimSection, TaskSection, TaskVariant,
};
use super::variant::Variant;

/// Checks the `[method]` keys against the methods of the sweep: a key that no method of the
/// sweep reads is refused (it would change nothing), a list that some of them do not read is
/// a warning (their runs are not repeated per value), except for the axis a `[study]` table
/// varies (`study_axis`: the study compares the methods that read it with those that do not
/// on purpose). Returns the warnings.
///
/// # Errors
/// The first key no method of the sweep reads, with its line.
pub fn check_tunables(
    section: &MethodSection,
    methods: &[MethodKind],
    study_axis: Option<&str>,
    at: &dyn Fn(&str, &str) -> String,
) -> anyhow::Result<Vec<String>> {
    let names = |ms: &[MethodKind]| ms.iter().map(|m| m.name()).collect::<Vec<_>>().join(", ");
    let mut warnings = Vec::new();
    for (key, values) in section.given() {
        let (readers, others): (Vec<MethodKind>, Vec<MethodKind>) =
            methods.iter().partition(|m| m.reads(key));
        if readers.is_empty() {
            let wanted: Vec<&str> =
                MethodKind::ALL.iter().filter(|m| m.reads(key)).map(|m| m.name()).collect();
            bail!(
                "{}: no method of the sweep ({}) reads it; it is read by {} (each method's tunables: scenarios/README.md, section \"Each method's tunables\")",
                at("method", key),
                names(methods),
                wanted.join(", ")
            );
        }
        if values > 1 && !others.is_empty() && study_axis != Some(key) {
            warnings.push(format!(
                "{}: the list applies to {} only; {} {} not read it (their runs are not repeated per value)",
                at("method", key),
                names(&readers),
                names(&others),
                if others.len() == 1 { "does" } else { "do" }
            ));
        }
    }
    Ok(warnings)
}

/// Every combination of the `[sim]` lists of `m`, labelled like [`method_settings_axis_of`].
pub fn sim_axis_of(m: &SimSection) -> Vec<(Variant, sim::SimParams)> {
    let d = sim::SimParams::default();
    let model_name = |v: sim::MotorModel| match v {
        sim::MotorModel::AccelerationBased => MotorModelName::Acceleration,
        sim::MotorModel::ForceBased => MotorModelName::Force,
    };
    let mut out = vec![(Variant::new(), d)];
    out = axis(out, "physics_step_s", m.physics_step_s.as_ref(), d.dt_s, |s, v| s.dt_s = v);
    out = axis(out, "solver_iterations", m.solver_iterations.as_ref(), d.solver_iterations, |s, v| {
        s.solver_iterations = v
    });
    out =
        axis(out, "pgs_iterations", m.pgs_iterations.as_ref(), d.pgs_iterations, |s, v| s.pgs_iterations = v);
    out = axis(out, "motor_model", m.motor_model.as_ref(), model_name(d.motor_model), |s, v| {
        s.motor_model = match v {
            MotorModelName::Acceleration => sim::MotorModel::AccelerationBased,
            MotorModelName::Force => sim::MotorModel::ForceBased,
        };
    });
    out = axis(out, "motor_damping", m.motor_damping.as_ref(), d.motor_damping, |s, v| s.motor_damping = v);
    out =
        axis(out, "armature_kg_m2", m.armature_kg_m2.as_ref(), d.armature_kg_m2, |s, v| s.armature_kg_m2 = v);
    out = axis(out, "gravity", m.gravity.as_ref(), d.gravity, |s, v| s.gravity = v);
    out = axis(out, "drive", m.drive.as_ref(), DriveName(d.drive), |s, v| s.drive = v.0);
    out = axis(out, "interface", m.interface.as_ref(), InterfaceName(d.interface), |s, v| s.interface = v.0);
    out =
        axis(out, "drive_period_s", m.drive_period_s.as_ref(), d.drive_period_s, |s, v| s.drive_period_s = v);
    out = axis(out, "command_delay_s", m.command_delay_s.as_ref(), d.command_delay_s, |s, v| {
        s.command_delay_s = v
    });
    out = axis(out, "joint_noise_rad", m.joint_noise_rad.as_ref(), d.joint_noise_rad, |s, v| {
        s.joint_noise_rad = v
    });
    out = axis(out, "noise_seed", m.noise_seed.as_ref(), d.noise_seed, |s, v| s.noise_seed = v);
    out = axis(out, "drive_gain_scale", m.drive_gain_scale.as_ref(), d.gain_scale, |s, v| s.gain_scale = v);
    out
}

/// Every combination of the `[task]` lists, with a label of the keys that vary
/// (`speed_m_s=0.02,teaching_points=4`; empty when nothing varies).
pub fn task_axis_of(t: &TaskSection) -> Vec<(Variant, TaskVariant)> {
    let mut out = Vec::new();
    // The minor axis: the radius scale on the circle, the acceleration on another path.
    let circle = t.path == super::schema::PathName::Circle;
    let scales = &t.radius_scale.0;
    let accels: Vec<Option<f64>> =
        t.accel_m_s2.as_ref().map_or_else(|| vec![None], |a| a.0.iter().map(|x| Some(*x)).collect());
    let minors = if circle { scales.len() } else { accels.len() };
    for (si, speed) in t.speed_m_s.0.iter().enumerate() {
        for ki in 0..minors {
            let (scale, accel) = if circle { (scales[ki], None) } else { (1.0, accels[ki]) };
            for n in &t.teaching_points.0 {
                let mut label = Variant::new();
                if t.speed_m_s.0.len() > 1 {
                    label = label.with("speed_m_s", fmt_value(speed));
                }
                if circle && scales.len() > 1 {
                    label = label.with("radius_scale", fmt_value(&scale));
                }
                if let Some(a) = accel.filter(|_| accels.len() > 1) {
                    label = label.with("accel_m_s2", fmt_value(&a));
                }
                if t.teaching_points.0.len() > 1 {
                    label = label.with("teaching_points", n.to_string());
                }
                let variant = TaskVariant {
                    path: si * minors + ki,
                    speed_m_s: *speed,
                    radius_scale: scale,
                    accel_m_s2: accel,
                    teaching_points: *n,
                };
                out.push((label, variant));
            }
        }
    }
    out
}

/// Every combination of the `[method]` lists of `m`, with a label of the keys that vary
/// (`via=rest,compensation_gain=0.5`; empty when nothing varies), key by key in the table's
/// order (`planner::methods::settings::DESCRIPTORS`). The step period is set per run.
pub fn method_settings_axis_of(m: &MethodSection) -> Vec<(Variant, MethodSettings)> {
    let mut out = vec![(Variant::new(), MethodSettings::default())];
    for d in planner::methods::settings::DESCRIPTORS {
        let Some(values) = m.values(d.key) else { continue };
        let varies = values.len() > 1;
        out = out
            .into_iter()
            .flat_map(|(labels, s)| {
                values.iter().map(move |v| {
                    let mut s = s;
                    s.set(d.key, v).expect("the section holds values of the key's kind");
                    (if varies { labels.clone().with(d.key, v.label()) } else { labels.clone() }, s)
                })
            })
            .collect();
    }
    out
}

/// Multiplies `combinations` by the values of one key (its default when the key is absent);
/// a key with several values adds `key=value` to the labels.
fn axis<S: Copy, V: Clone + fmt::Debug>(
    combinations: Vec<(Variant, S)>,
    key: &str,
    values: Option<&OneOrMany<V>>,
    default: V,
    set: impl Fn(&mut S, V),
) -> Vec<(Variant, S)> {
    let values = values.cloned().unwrap_or_else(|| OneOrMany::one(default));
    let varies = values.0.len() > 1;
    combinations
        .into_iter()
        .flat_map(|(labels, s)| {
            values
                .0
                .iter()
                .map(|v| {
                    let mut s = s;
                    set(&mut s, v.clone());
                    let labels = if varies { labels.clone().with(key, fmt_value(v)) } else { labels.clone() };
                    (labels, s)
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

/// Formats a scenario value for labels.
pub fn fmt_value<T: fmt::Debug>(v: &T) -> String {
    let s = format!("{v:?}");
    s.to_lowercase()
}
