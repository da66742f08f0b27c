//! Joint drives: how the command that reaches a joint becomes a torque, at the drive rate.
//!
//! A real arm's joints are torque sources run by firmware at 1 kHz; what a velocity command
//! does to the tool depends on that firmware. `impedance` is the Panda's and the iiwa's joint
//! impedance mode (the command integrated into a position reference, a spring and damper to
//! it, and the model's gravity torques added); `velocity_pi` is the velocity loop of an
//! industrial servo. Both compute the torque from the measured state once per tick and hold
//! it (zero-order hold), exactly as digital firmware does, so their stability depends on the
//! gains against the joint inertia; [`DriveGains::check_stability`] refuses unstable gains
//! with the numbers instead of letting a run blow up.
//!
//! Gains come from the robot settings' `[drive]` section when given (the Panda's file has
//! libfranka's joint impedance example), otherwise from these documented rules. A joint's
//! inertia `I` with the other joints held (mass-matrix diagonal + armature) changes with the
//! configuration, by a factor of 20 for a shoulder joint between the arm folded and stretched,
//! so the rules look at its range over [`INERTIA_SAMPLES`] configurations: the middle of every
//! joint's range and deterministic pseudo-random ones inside the limits (`[-pi, pi]` for a
//! joint without limits):
//! - impedance stiffness `K = effort / 0.145 rad`: the Panda's J1-J4 ratio (87 N m at
//!   600 N m/rad), so that the spring alone reaches the effort limit at 0.145 rad of error;
//! - impedance damping `D = min(2 sqrt(K I_max), 0.5 I_free / 1 ms)`: critical damping at the
//!   heaviest configuration, more than critical elsewhere (sized at the lightest one, the
//!   stretched shoulder of cp7 would ring at a damping ratio of 0.2 in the working pose, and
//!   an outer position loop such as `common`'s or `diffik`'s would excite it), but never more
//!   than half of what a 1 kHz zero-order hold can apply to the joint's lightest free inertia
//!   (`I_free`), where a shoulder of a heavy arm with little armature (cp7's J1 and J2) stays
//!   underdamped at its heaviest;
//! - velocity gain `Kv = I_min * 2 pi * 20 Hz` (a 20 Hz velocity-loop bandwidth at the lightest
//!   configuration, less at heavier ones) and integral gain `Ki = Kv * 2 pi * 4 Hz` (the PI
//!   corner at a fifth of the bandwidth).

use planner::{DOF, JointVector, Model};

use crate::dynamics::RigidBodyModel;
use crate::error::SimError;
use crate::params::DriveKind;

/// Joint error at which the default impedance spring alone reaches the effort limit [rad].
pub const DEFAULT_IMPEDANCE_SATURATION_RAD: f64 = 0.145;
/// Bandwidth of the default velocity loop [Hz].
pub const DEFAULT_VELOCITY_BANDWIDTH_HZ: f64 = 20.0;
/// Corner of the default velocity loop's integral action [Hz].
pub const DEFAULT_VELOCITY_INTEGRAL_CORNER_HZ: f64 = 4.0;

/// The drive tick the default rules are sized for [s] (the 1 kHz of real torque interfaces).
pub const DRIVE_TICK_S: f64 = 0.001;
/// Cap of the default damping, as `D dt / I` on the joint's smallest free inertia: a third of
/// what the stability check allows, so that `drive_gain_scale` can triple it.
pub const MAX_DAMPING_PER_TICK: f64 = 0.5;

/// Configurations the gain rules and the stability check look at.
pub const INERTIA_SAMPLES: usize = 64;

/// Where a gain came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GainSource {
    /// The robot settings' `[drive]` section.
    Settings,
    /// The documented default rule.
    Rule,
}

impl GainSource {
    /// `settings` or `rule`.
    pub fn name(self) -> &'static str {
        match self {
            GainSource::Settings => "settings",
            GainSource::Rule => "rule",
        }
    }
}

/// Per-joint gains of the torque drives, before the scenario's `drive_gain_scale`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveGains {
    /// Impedance stiffness K [N m/rad].
    pub stiffness_nm_rad: [f64; DOF],
    /// Impedance damping D [N m s/rad].
    pub damping_nm_s_rad: [f64; DOF],
    /// Velocity-loop proportional gain Kv [N m s/rad].
    pub velocity_gain_nm_s_rad: [f64; DOF],
    /// Velocity-loop integral gain Ki [N m/rad].
    pub integral_gain_nm_rad: [f64; DOF],
    /// Sources of K, D, Kv and Ki, in that order.
    pub sources: [GainSource; 4],
    /// Largest inertia of every joint with the others held over the samples (mass-matrix
    /// diagonal + armature) [kg m^2]: what D is sized for.
    pub heaviest_inertia_kg_m2: [f64; DOF],
    /// Smallest one [kg m^2]: what Kv is sized for.
    pub lightest_inertia_kg_m2: [f64; DOF],
    /// Smallest inertia a joint shows with the other joints free, over the samples, which
    /// bounds the stability of a zero-order-hold controller [kg m^2].
    pub free_inertia_kg_m2: [f64; DOF],
}

/// The configurations of [`INERTIA_SAMPLES`]: the middle of the ranges first, then
/// pseudo-random ones from a fixed seed.
pub fn inertia_samples(model: &Model) -> Vec<JointVector> {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_pcg::Pcg64::seed_from_u64(0x5eed_d21e);
    let mut out = vec![reference_configuration(model)];
    while out.len() < INERTIA_SAMPLES {
        out.push(JointVector::from_fn(|i, _| {
            let l = model.limits(i);
            let (lo, hi) = if l.lower.is_finite() && l.upper.is_finite() {
                (l.lower, l.upper)
            } else {
                (-std::f64::consts::PI, std::f64::consts::PI)
            };
            rng.random_range(lo..=hi)
        }));
    }
    out
}

/// The configuration where the default rules are evaluated: the middle of every joint's
/// range, 0 for joints without limits [rad].
pub fn reference_configuration(model: &Model) -> JointVector {
    JointVector::from_fn(|i, _| {
        let l = model.limits(i);
        if l.lower.is_finite() && l.upper.is_finite() { 0.5 * (l.lower + l.upper) } else { 0.0 }
    })
}

impl DriveGains {
    /// The gains of `model`: its settings' values where given, the rules elsewhere.
    pub fn of(model: &Model, bodies: &RigidBodyModel, armature_kg_m2: f64) -> Self {
        let mut heaviest = [0.0f64; DOF];
        let mut lightest = [f64::INFINITY; DOF];
        let mut free = [f64::INFINITY; DOF];
        for q in inertia_samples(model) {
            let held = bodies.held_inertia(&q, armature_kg_m2);
            let f = bodies.free_inertia(&q, armature_kg_m2);
            for i in 0..DOF {
                heaviest[i] = heaviest[i].max(held[i]);
                lightest[i] = lightest[i].min(held[i]);
                free[i] = free[i].min(f[i]);
            }
        }
        let d = model.drive_settings();
        let (stiffness, k_source) = match d.impedance_stiffness_nm_rad {
            Some(k) => (k, GainSource::Settings),
            // A joint without an effort limit gets 0 here; `check` refuses it for a torque drive.
            None => (
                std::array::from_fn(|i| model.limits(i).effort.max(0.0) / DEFAULT_IMPEDANCE_SATURATION_RAD),
                GainSource::Rule,
            ),
        };
        let (damping, d_source) = match d.impedance_damping_nm_s_rad {
            Some(v) => (v, GainSource::Settings),
            None => (
                std::array::from_fn(|i| {
                    (2.0 * (stiffness[i] * heaviest[i]).sqrt())
                        .min(MAX_DAMPING_PER_TICK * free[i] / DRIVE_TICK_S)
                }),
                GainSource::Rule,
            ),
        };
        let w = 2.0 * std::f64::consts::PI * DEFAULT_VELOCITY_BANDWIDTH_HZ;
        let (kv, kv_source) = match d.velocity_gain_nm_s_rad {
            Some(v) => (v, GainSource::Settings),
            None => (std::array::from_fn(|i| lightest[i] * w), GainSource::Rule),
        };
        let wi = 2.0 * std::f64::consts::PI * DEFAULT_VELOCITY_INTEGRAL_CORNER_HZ;
        let (ki, ki_source) = match d.velocity_integral_gain_nm_rad {
            Some(v) => (v, GainSource::Settings),
            None => (std::array::from_fn(|i| kv[i] * wi), GainSource::Rule),
        };
        Self {
            stiffness_nm_rad: stiffness,
            damping_nm_s_rad: damping,
            velocity_gain_nm_s_rad: kv,
            integral_gain_nm_rad: ki,
            sources: [k_source, d_source, kv_source, ki_source],
            heaviest_inertia_kg_m2: heaviest,
            lightest_inertia_kg_m2: lightest,
            free_inertia_kg_m2: free,
        }
    }

    /// The gains multiplied by `scale` (the scenario's `drive_gain_scale`).
    pub fn scaled(&self, scale: f64) -> Self {
        let s = |a: [f64; DOF]| a.map(|x| x * scale);
        Self {
            stiffness_nm_rad: s(self.stiffness_nm_rad),
            damping_nm_s_rad: s(self.damping_nm_s_rad),
            velocity_gain_nm_s_rad: s(self.velocity_gain_nm_s_rad),
            integral_gain_nm_rad: s(self.integral_gain_nm_rad),
            ..*self
        }
    }

    /// Refuses what a torque drive of `kind` cannot run: a joint without an effort limit
    /// (`effort`, the URDF's, which the torque saturates at), and gains that a zero-order-hold
    /// controller at tick `dt_s` cannot run stably on the joint's smallest inertia `I` (other
    /// joints free, over the samples). For the joint alone, semi-implicit Euler with the torque
    /// held over the tick is stable exactly when `b = D dt / I < 2` and `a + 2 b < 4`, with
    /// `a = K dt^2 / I` (Jury's test on its characteristic polynomial `z^2 - (2 - a - b) z +
    /// 1 - b`); the check asks for three quarters of that, `b < 1.5` and `a + 2 b < 3`, and the
    /// velocity loop's `Kv dt / I < 1.5` likewise.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] naming the joint and the numbers.
    pub fn check(
        &self,
        kind: DriveKind,
        dt_s: f64,
        effort: &[f64; DOF],
        names: &[String],
    ) -> Result<(), SimError> {
        for i in 0..DOF {
            if !(effort[i] > 0.0) && matches!(kind, DriveKind::Impedance | DriveKind::VelocityPi) {
                return Err(SimError::InvalidParameter {
                    key: "drive",
                    reason: format!(
                        "joint {}: the URDF gives no effort limit, which the {} drive saturates its torque at",
                        names[i],
                        kind.name()
                    ),
                });
            }
            let inertia = self.free_inertia_kg_m2[i];
            let (what, ratio, bound) = match kind {
                DriveKind::Impedance => {
                    let b = self.damping_nm_s_rad[i] * dt_s / inertia;
                    let a = self.stiffness_nm_rad[i] * dt_s * dt_s / inertia;
                    // Report whichever is nearer its bound.
                    if b / 1.5 >= (a + 2.0 * b) / 3.0 {
                        ("D dt / I", b, 1.5)
                    } else {
                        ("K dt^2 / I + 2 D dt / I", a + 2.0 * b, 3.0)
                    }
                }
                DriveKind::VelocityPi => ("Kv dt / I", self.velocity_gain_nm_s_rad[i] * dt_s / inertia, 1.5),
                DriveKind::Ideal | DriveKind::Passive => return Ok(()),
            };
            if !(ratio < bound) {
                return Err(SimError::InvalidParameter {
                    key: "drive",
                    reason: format!(
                        "joint {}: the {} gains are unstable at the {} s drive tick on its {:.4} kg m^2 of inertia ({what} = {ratio:.3}, must stay below {bound}); add armature, lower the gains or shorten the tick",
                        names[i],
                        kind.name(),
                        dt_s,
                        inertia
                    ),
                });
            }
        }
        Ok(())
    }
}

/// Torque drive state of one arm: the reference or integral of every joint, the torque being
/// held, and its counters.
#[derive(Clone, Debug)]
pub(crate) struct Drive {
    kind: DriveKind,
    gains: DriveGains,
    effort: [f64; DOF],
    dt_s: f64,
    q_ref: JointVector,
    integral: JointVector,
    /// Torque held since the last tick [N m].
    pub(crate) torque: JointVector,
    /// Ticks at which at least one joint's torque was clipped to its effort.
    pub(crate) saturations: u64,
    /// Per joint, the ticks at which its torque was clipped.
    pub(crate) saturated_ticks: [u64; DOF],
    /// Drive ticks run.
    pub(crate) ticks: u64,
    /// Largest |torque| / effort over every joint and tick, before clipping (the ideal drive:
    /// of the gravity torque it holds, [`Drive::hold`]).
    pub(crate) max_torque_ratio: f64,
}

impl Drive {
    pub(crate) fn new(kind: DriveKind, gains: DriveGains, effort: [f64; DOF], dt_s: f64) -> Self {
        Self {
            kind,
            gains,
            effort,
            dt_s,
            q_ref: JointVector::zeros(),
            integral: JointVector::zeros(),
            torque: JointVector::zeros(),
            saturations: 0,
            saturated_ticks: [0; DOF],
            ticks: 0,
            max_torque_ratio: 0.0,
        }
    }

    /// The ideal drive's tick: it moves the joints at the command whatever it takes, so only
    /// what it would have needed is recorded: the gravity torque at `q` against the effort
    /// (the steady part of a real drive's torque; the velocity steps an ideal source makes at
    /// every command would take unbounded torque, and the inertial and Coriolis torques of
    /// the harness's slow motions are a small fraction of gravity's).
    pub(crate) fn hold(&mut self, gravity: &JointVector) {
        self.ticks += 1;
        for i in 0..DOF {
            if self.effort[i] > 0.0 {
                self.max_torque_ratio = self.max_torque_ratio.max(gravity[i].abs() / self.effort[i]);
            }
        }
    }

    /// Puts the reference at `q` with no integral (the arm at rest there).
    pub(crate) fn reset(&mut self, q: &JointVector) {
        self.q_ref = *q;
        self.integral = JointVector::zeros();
        self.torque = JointVector::zeros();
    }

    /// The torque of this tick for the command `command` [rad/s], the measured state and the
    /// model's gravity torques; clipped at the effort and recorded.
    pub(crate) fn update(
        &mut self,
        command: &JointVector,
        q: &JointVector,
        qdot: &JointVector,
        gravity: &JointVector,
    ) -> JointVector {
        let g = &self.gains;
        let raw = match self.kind {
            DriveKind::Impedance => {
                self.q_ref += command * self.dt_s;
                JointVector::from_fn(|i, _| {
                    g.stiffness_nm_rad[i] * (self.q_ref[i] - q[i])
                        + g.damping_nm_s_rad[i] * (command[i] - qdot[i])
                        + gravity[i]
                })
            }
            DriveKind::VelocityPi => JointVector::from_fn(|i, _| {
                let e = command[i] - qdot[i];
                g.velocity_gain_nm_s_rad[i] * e
                    + g.integral_gain_nm_rad[i] * (self.integral[i] + e * self.dt_s)
                    + gravity[i]
            }),
            DriveKind::Ideal | DriveKind::Passive => JointVector::zeros(),
        };
        let mut saturated = false;
        self.ticks += 1;
        let torque = JointVector::from_fn(|i, _| {
            let ratio = raw[i].abs() / self.effort[i];
            self.max_torque_ratio = self.max_torque_ratio.max(ratio);
            if ratio > 1.0 {
                saturated = true;
                self.saturated_ticks[i] += 1;
                raw[i].clamp(-self.effort[i], self.effort[i])
            } else {
                raw[i]
            }
        });
        if self.kind == DriveKind::VelocityPi {
            // Conditional integration (anti-windup): a saturated joint stops integrating.
            for i in 0..DOF {
                if raw[i].abs() <= self.effort[i] {
                    self.integral[i] += (command[i] - qdot[i]) * self.dt_s;
                }
            }
        }
        self.saturations += u64::from(saturated);
        self.torque = torque;
        torque
    }
}
