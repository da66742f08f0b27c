//! The methods' tunables, declared once: [`MethodSettings`] and [`DESCRIPTORS`] are generated
//! from one table below (each entry: the field and its type, its default, its bounds, the
//! methods that read it, whether a scenario may give it as a list, and its doc comment). Every
//! consumer reads the table: the settings' `get`/`set` by name and their range check
//! ([`MethodSettings::validate`]), [`super::MethodKind::tunables`], the scenario's `[method]`
//! schema and its sweep axes (the harness), the runs.csv columns, Table 5's labels, the tuner's
//! search space, Python's `tunables` and the docs table (a test keeps them in step). A new
//! tunable is one entry here and the code that reads it.

use super::tunable::{Bounds, TunableKind, TunableValue};
use super::{Closure, StartRule, ViaRule};

/// One tunable as every consumer sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tunable {
    /// The scenario key, the field's name, the runs.csv column and the label's key.
    pub key: &'static str,
    /// What values it takes.
    pub kind: TunableKind,
    /// The numbers it may take (`None` for a switch or a choice).
    pub bounds: Option<Bounds>,
    /// The built-in methods that read it (`common`, `cp`, `cp-opt`, `diffik`).
    pub methods: &'static [&'static str],
    /// Whether `[method]` may give a list of values (a sweep axis); otherwise one value for
    /// every run.
    pub axis: bool,
    /// Its doc comment, the line the docs table shows.
    pub doc: &'static str,
}

impl Tunable {
    /// Its unit, read off its name as every key carries it (`s`, `m`, `rad/s`, `rad/s^2`,
    /// `1/s`; `""` for a plain number, a switch or a choice).
    pub fn unit(&self) -> &'static str {
        super::tunable::unit_of(self.key)
    }

    /// Its default value.
    pub fn default_value(&self) -> TunableValue {
        MethodSettings::default().get(self.key).expect("every descriptor is a field")
    }

    /// Whether built-in method `name` reads it.
    pub fn read_by(&self, name: &str) -> bool {
        self.methods.contains(&name)
    }
}

/// A field type a tunable may have: its kind and the conversion to and from a value.
pub trait TunableField: Sized + Copy {
    /// The kind of value.
    const KIND: TunableKind;
    /// As a value.
    fn to_value(self) -> TunableValue;
    /// From a value of its kind (`None` for another kind or an out-of-type number).
    fn from_value(v: &TunableValue) -> Option<Self>;
}

impl TunableField for f64 {
    const KIND: TunableKind = TunableKind::Real;
    fn to_value(self) -> TunableValue {
        TunableValue::Real(self)
    }
    fn from_value(v: &TunableValue) -> Option<Self> {
        if let TunableValue::Real(x) = v { Some(*x) } else { None }
    }
}

impl TunableField for bool {
    const KIND: TunableKind = TunableKind::Bool;
    fn to_value(self) -> TunableValue {
        TunableValue::Bool(self)
    }
    fn from_value(v: &TunableValue) -> Option<Self> {
        if let TunableValue::Bool(x) = v { Some(*x) } else { None }
    }
}

impl TunableField for usize {
    const KIND: TunableKind = TunableKind::Integer;
    fn to_value(self) -> TunableValue {
        TunableValue::Integer(i64::try_from(self).unwrap_or(i64::MAX))
    }
    fn from_value(v: &TunableValue) -> Option<Self> {
        if let TunableValue::Integer(x) = v { usize::try_from(*x).ok() } else { None }
    }
}

impl TunableField for u8 {
    const KIND: TunableKind = TunableKind::Integer;
    fn to_value(self) -> TunableValue {
        TunableValue::Integer(i64::from(self))
    }
    fn from_value(v: &TunableValue) -> Option<Self> {
        if let TunableValue::Integer(x) = v { u8::try_from(*x).ok() } else { None }
    }
}

/// A choice field: its names, its name and the value of a name.
macro_rules! choice_field {
    ($ty:ty, [$($name:literal),+]) => {
        impl TunableField for $ty {
            const KIND: TunableKind = TunableKind::Choice(&[$($name),+]);
            fn to_value(self) -> TunableValue {
                TunableValue::Choice(self.name().to_string())
            }
            fn from_value(v: &TunableValue) -> Option<Self> {
                if let TunableValue::Choice(x) = v { x.parse().ok() } else { None }
            }
        }
    };
}
choice_field!(ViaRule, ["heuristic", "rest", "path"]);
choice_field!(Closure, ["p1", "start"]);
choice_field!(StartRule, ["margin", "limits"]);

/// The table: generates [`MethodSettings`], its `Default`, [`DESCRIPTORS`] and the field
/// access by name.
macro_rules! tunables {
    ($(
        $(#[doc = $doc:literal])+
        $key:ident: $ty:ty = $default:expr, $bounds:expr, axis $axis:literal, read by [$($m:literal),+];
    )+) => {
        /// Every tunable of the methods, with its default. Scenario keys carry the same names.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct MethodSettings {
            /// Step period T of `cp` and `cp-opt` [s] (default 0.75, the paper's): a sweep axis
            /// of its own (`[sweep] step_periods_s`), not a `[method]` tunable.
            pub step_period_s: f64,
            $( $(#[doc = $doc])+ pub $key: $ty, )+
        }

        impl Default for MethodSettings {
            fn default() -> Self {
                Self { step_period_s: 0.75, $( $key: $default, )+ }
            }
        }

        /// Every tunable's key, in the table's order.
        pub const KEYS: &[&str] = &[$(stringify!($key)),+];

        /// Every tunable, in the order of the runs.csv columns and of the sweep's axes.
        pub const DESCRIPTORS: &[Tunable] = &[$(
            Tunable {
                key: stringify!($key),
                kind: <$ty as TunableField>::KIND,
                bounds: $bounds,
                methods: &[$($m),+],
                axis: $axis,
                doc: concat!($($doc, "\n"),+),
            },
        )+];

        impl MethodSettings {
            /// The value of tunable `key`, or `None` for an unknown key.
            pub fn get(&self, key: &str) -> Option<TunableValue> {
                match key {
                    $( stringify!($key) => Some(TunableField::to_value(self.$key)), )+
                    _ => None,
                }
            }

            /// Sets field `key` from `v`: `None` for an unknown key, `Some(false)` for a value
            /// of another kind.
            fn set_field(&mut self, key: &str, v: &TunableValue) -> Option<bool> {
                match key {
                    $( stringify!($key) => Some(match <$ty as TunableField>::from_value(v) {
                        Some(x) => {
                            self.$key = x;
                            true
                        }
                        None => false,
                    }), )+
                    _ => None,
                }
            }
        }
    };
}

/// Bounds `> 0`.
const POSITIVE: Option<Bounds> =
    Some(Bounds { min: Some(0.0), min_exclusive: true, max: None, only: &[], text: "> 0" });
/// Bounds `>= 0`.
const NON_NEGATIVE: Option<Bounds> =
    Some(Bounds { min: Some(0.0), min_exclusive: false, max: None, only: &[], text: ">= 0" });

tunables! {
    /// Control tick of `common`'s tracking loop and of `diffik` [s] (default 0.01).
    control_tick_s: f64 = 0.01, POSITIVE, axis true, read by ["common", "diffik"];
    /// Gain on the error at the interpolation point (paper Fig. 8): the command adds
    /// `gain * error / T` (default 1.0).
    compensation_gain: f64 = 1.0,
        Some(Bounds { min: Some(0.0), min_exclusive: false, max: Some(2.0), only: &[], text: "[0, 2]" }),
        axis true, read by ["cp", "cp-opt"];
    /// Command the mean velocity over the step, `s' + T/2 s''` (paper Fig. 9; default true).
    acceleration_adjustment: bool = true, None, axis true, read by ["cp", "cp-opt"];
    /// Bound on the planned psi rate of `cp-opt` [rad/s] (default 0.2).
    psi_rate_max_rad_s: f64 = 0.2, POSITIVE, axis true, read by ["cp-opt"];
    /// Bound on the planned psi acceleration of `cp-opt` [rad/s^2] (default 0.1).
    psi_accel_max_rad_s2: f64 = 0.1, POSITIVE, axis true, read by ["cp-opt"];
    /// How far ahead `cp-opt` starts moving psi towards an obstacle's requirement [s]
    /// (default 10).
    lookahead_s: f64 = 10.0, POSITIVE, axis true, read by ["cp-opt"];
    /// Correction iterations of `cp-opt`'s end-of-step landing of `FK(q + qdot T)` on the path
    /// (default 0: the paper describes no such step; ours, opt-in and labelled,
    /// [`super::provenance`]).
    end_of_step_corrections: usize = 0,
        Some(Bounds { min: Some(0.0), min_exclusive: false, max: Some(10.0), only: &[], text: "0 to 10" }),
        axis true, read by ["cp-opt"];
    /// Distance kept between link surfaces and obstacles by the in-plane check [m]
    /// (default 0.02); every method's start is chosen by it.
    safety_distance_m: f64 = 0.02, NON_NEGATIVE, axis true, read by ["common", "cp", "cp-opt", "diffik"];
    /// Degree of `common`'s polynomials, 5 or 7 (default 5).
    polynomial_degree: u8 = 5,
        Some(Bounds { min: Some(5.0), min_exclusive: false, max: Some(7.0), only: &[5, 7], text: "5 or 7" }),
        axis true, read by ["common"];
    /// Via-point rule of `common` (default heuristic).
    via: ViaRule = ViaRule::Heuristic, None, axis true, read by ["common"];
    /// How `common` closes the turn (default [`Closure::P1`]).
    common_closure: Closure = Closure::P1, None, axis true, read by ["common"];
    /// How every method's start is chosen on the feasibility map when `[task] start_psi_rad`
    /// does not pin it (default [`StartRule::Margin`]).
    start_rule: StartRule = StartRule::Margin, None, axis true, read by ["common", "cp", "cp-opt", "diffik"];
    /// Position gain of `common`'s tracking loop [1/s] (default 5).
    kp_per_s: f64 = 5.0, NON_NEGATIVE, axis true, read by ["common"];
    /// Position and orientation gain of `diffik` [1/s] (default 10; at most `1 / tick` is used).
    diffik_kp_per_s: f64 = 10.0, POSITIVE, axis true, read by ["diffik"];
    /// Largest damping `lambda_max` of `diffik`'s least-squares inverse, reached at a singular
    /// configuration (default 0.04; the damping is zero while the smallest singular value of the
    /// Jacobian stays above [`super::diffik::SINGULAR_REGION`]).
    diffik_damping: f64 = 0.04, NON_NEGATIVE, axis true, read by ["diffik"];
    /// Distance from an obstacle within which `diffik`'s null-space task pushes a link away [m]
    /// (default 0.1).
    diffik_influence_m: f64 = 0.1, POSITIVE, axis true, read by ["diffik"];
    /// Joint speed of `diffik`'s null-space task at full activation (a link touching an
    /// obstacle, a joint at its limit) [rad/s] (default 0.5; 0 turns the task off).
    diffik_null_gain: f64 = 0.5, NON_NEGATIVE, axis true, read by ["diffik"];
    /// Also run `diffik` with its tick at every step period of the sweep, beside the servo
    /// rate `control_tick_s` (default true).
    diffik_at_step_period: bool = true, None, axis false, read by ["diffik"];
}

/// The bounds of tunable `key` (`None` for a switch, a choice or an unknown key).
pub fn bounds_of(key: &str) -> Option<Bounds> {
    descriptor(key).and_then(|d| d.bounds)
}

/// The kind of tunable `key`, or `None` when no method has such a tunable.
pub fn kind_of(key: &str) -> Option<TunableKind> {
    descriptor(key).map(|d| d.kind)
}

/// Every tunable key, in the table's order.
pub fn keys() -> impl Iterator<Item = &'static str> {
    DESCRIPTORS.iter().map(|d| d.key)
}

/// The descriptor of tunable `key` (`None` when no method has such a tunable).
pub fn descriptor(key: &str) -> Option<&'static Tunable> {
    DESCRIPTORS.iter().find(|d| d.key == key)
}

impl MethodSettings {
    /// Sets tunable `key` to `value` (not range-checked: [`MethodSettings::validate`] does).
    ///
    /// # Errors
    /// An unknown key, or a value of the wrong kind for it (a real for an integer key, an
    /// unknown `via` name, a negative count).
    pub fn set(&mut self, key: &str, value: &TunableValue) -> Result<(), String> {
        match self.set_field(key, value) {
            Some(true) => Ok(()),
            None => Err(format!("{key} is not a tunable")),
            Some(false) => match (descriptor(key).map(|d| d.kind), value) {
                (Some(TunableKind::Choice(names)), TunableValue::Choice(v)) => {
                    Err(format!("{key} cannot take {v:?}; expected one of {}", names.join(", ")))
                }
                (Some(kind), _) => Err(format!("{key} cannot take {value}: {kind} expected")),
                (None, _) => Err(format!("{key} is not a tunable")),
            },
        }
    }

    /// Checks every number against its tunable's bounds, and the step period; the message
    /// names the scenario key (`must be in [0, 2], got 3`).
    ///
    /// # Errors
    /// `(key, reason)` of the first setting out of range.
    pub fn validate(&self) -> std::result::Result<(), (&'static str, String)> {
        if !(self.step_period_s > 0.0 && self.step_period_s.is_finite()) {
            return Err(("step_period_s", format!("must be > 0, got {}", self.step_period_s)));
        }
        for d in DESCRIPTORS {
            let Some(b) = d.bounds else { continue };
            let (x, shown) = match self.get(d.key) {
                Some(TunableValue::Real(x)) => (x, x.to_string()),
                Some(TunableValue::Integer(x)) => (x as f64, x.to_string()),
                _ => continue,
            };
            if !b.holds(x) {
                let words =
                    if b.text.starts_with('[') { format!("in {}", b.text) } else { b.text.to_string() };
                return Err((d.key, format!("must be {words}, got {shown}")));
            }
        }
        Ok(())
    }
}

/// The docs' table of the tunables (docs/outputs.md, between `<!-- tunables -->` and
/// `<!-- /tunables -->`; a test keeps it the generated one): per key its default, unit, bounds,
/// the built-in methods that read it, whether it may be a list, and its doc comment.
pub fn markdown_table() -> String {
    let mut out = String::from(
        "| key | default | unit | allowed | read by | list | what |\n| --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for d in DESCRIPTORS {
        let allowed = match (d.kind, d.bounds) {
            (TunableKind::Choice(names), _) => names.join(", "),
            (TunableKind::Bool, _) => "true, false".to_string(),
            (_, Some(b)) => b.text.to_string(),
            (_, None) => String::new(),
        };
        // Rustdoc links read as code in the docs.
        let doc =
            d.doc.split_whitespace().collect::<Vec<_>>().join(" ").replace("[`", "`").replace("`]", "`");
        let what = doc.trim_end_matches('.');
        let methods = d.methods.iter().map(|m| format!("`{m}`")).collect::<Vec<_>>().join(", ");
        out.push_str(&format!(
            "| `{}` | {} | {} | {allowed} | {methods} | {} | {} |\n",
            d.key,
            d.default_value().label(),
            d.unit(),
            if d.axis { "yes" } else { "no" },
            what.replace('|', "\\|"),
        ));
    }
    out
}
