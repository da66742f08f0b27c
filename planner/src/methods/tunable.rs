//! The tunables of [`MethodSettings`] by scenario key: what kind of value each takes, and
//! reading and writing one by name. The scenario loader writes `[method]` through its own
//! typed schema; a search over the settings (`harness tune`) needs them by name, and this table
//! is the one place that maps a name to a field.

use std::fmt;

use super::{Closure, MethodSettings, StartRule, ViaRule};

/// What values a tunable takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TunableKind {
    /// A real number (in the key's unit).
    Real,
    /// A whole number.
    Integer,
    /// `true` or `false`.
    Bool,
    /// One of these names.
    Choice(&'static [&'static str]),
}

impl fmt::Display for TunableKind {
    /// What a value of this kind is, for messages (`a whole number >= 0`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TunableKind::Real => f.write_str("a number"),
            TunableKind::Integer => f.write_str("a whole number >= 0"),
            TunableKind::Bool => f.write_str("true or false"),
            TunableKind::Choice(names) => write!(f, "one of {}", names.join(", ")),
        }
    }
}

/// One tunable's value; as JSON (serde) a number, a switch or a name.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(untagged)]
pub enum TunableValue {
    /// A real number.
    Real(f64),
    /// A whole number.
    Integer(i64),
    /// A switch.
    Bool(bool),
    /// A name (`via`).
    Choice(String),
}

impl fmt::Display for TunableValue {
    /// As a TOML value (`0.5`, `3`, `true`, `"rest"`); reals in Rust's shortest round-trip
    /// form, so that a value written out reads back to the same bits.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TunableValue::Real(v) if v.fract() == 0.0 && v.abs() < 1e15 => write!(f, "{v:.1}"),
            TunableValue::Real(v) => write!(f, "{v}"),
            TunableValue::Integer(v) => write!(f, "{v}"),
            TunableValue::Bool(v) => write!(f, "{v}"),
            TunableValue::Choice(v) => write!(f, "\"{v}\""),
        }
    }
}

impl TunableValue {
    /// As a CSV cell: numbers and switches as [`fmt::Display`] writes them, names unquoted.
    pub fn cell(&self) -> String {
        match self {
            TunableValue::Choice(name) => name.clone(),
            v => v.to_string(),
        }
    }

    /// Reads `text` as a value of `kind` (`0.5`, `3`, `true`, `rest`).
    ///
    /// # Errors
    /// Text that is not such a value, in words.
    pub fn parse(kind: TunableKind, text: &str) -> Result<Self, String> {
        let t = text.trim();
        let bad = || format!("{t:?} is not {kind}");
        match kind {
            TunableKind::Real => {
                t.parse::<f64>().ok().filter(|v| v.is_finite()).map(TunableValue::Real).ok_or_else(bad)
            }
            TunableKind::Integer => {
                t.parse::<u32>().map(|v| TunableValue::Integer(i64::from(v))).map_err(|_| bad())
            }
            TunableKind::Bool => t.parse::<bool>().map(TunableValue::Bool).map_err(|_| bad()),
            TunableKind::Choice(names) => {
                let t = t.trim_matches('"');
                names
                    .iter()
                    .find(|n| **n == t)
                    .map(|n| TunableValue::Choice((*n).to_string()))
                    .ok_or_else(bad)
            }
        }
    }
}

/// Every tunable key (the step period excluded: it is a sweep axis of its own) and its kind.
pub const TUNABLES: [(&str, TunableKind); 18] = [
    ("control_tick_s", TunableKind::Real),
    ("compensation_gain", TunableKind::Real),
    ("acceleration_adjustment", TunableKind::Bool),
    ("psi_rate_max_rad_s", TunableKind::Real),
    ("psi_accel_max_rad_s2", TunableKind::Real),
    ("lookahead_s", TunableKind::Real),
    ("end_of_step_corrections", TunableKind::Integer),
    ("safety_distance_m", TunableKind::Real),
    ("polynomial_degree", TunableKind::Integer),
    ("via", TunableKind::Choice(&["heuristic", "rest", "path"])),
    ("common_closure", TunableKind::Choice(&["p1", "start"])),
    ("start_rule", TunableKind::Choice(&["margin", "limits"])),
    ("kp_per_s", TunableKind::Real),
    ("diffik_kp_per_s", TunableKind::Real),
    ("diffik_damping", TunableKind::Real),
    ("diffik_influence_m", TunableKind::Real),
    ("diffik_null_gain", TunableKind::Real),
    ("diffik_at_step_period", TunableKind::Bool),
];

/// The numbers a real or whole tunable may take, as [`MethodSettings::validate`] checks them
/// (a test holds the two together).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Smallest value (`None`: unbounded).
    pub min: Option<f64>,
    /// Whether `min` itself is refused (`> 0` rather than `>= 0`).
    pub min_exclusive: bool,
    /// Largest value (`None`: unbounded).
    pub max: Option<f64>,
    /// In words, as messages say it (`> 0`, `[0, 2]`, `5 or 7`).
    pub text: &'static str,
}

/// The bounds of tunable `key` (`None` for a switch, a choice or an unknown key).
pub fn bounds_of(key: &str) -> Option<Bounds> {
    let b = |min: f64, min_exclusive: bool, max: Option<f64>, text: &'static str| Bounds {
        min: Some(min),
        min_exclusive,
        max,
        text,
    };
    Some(match key {
        "control_tick_s"
        | "psi_rate_max_rad_s"
        | "psi_accel_max_rad_s2"
        | "lookahead_s"
        | "diffik_kp_per_s"
        | "diffik_influence_m" => b(0.0, true, None, "> 0"),
        "compensation_gain" => b(0.0, false, Some(2.0), "[0, 2]"),
        "end_of_step_corrections" => b(0.0, false, Some(10.0), "0 to 10"),
        "safety_distance_m" | "kp_per_s" | "diffik_damping" | "diffik_null_gain" => {
            b(0.0, false, None, ">= 0")
        }
        "polynomial_degree" => b(5.0, false, Some(7.0), "5 or 7"),
        _ => return None,
    })
}

/// The unit of tunable `key`, read off its name as every key carries it (`s`, `m`, `rad/s`,
/// `rad/s^2`, `1/s`; `""` for a plain number, a switch or a choice).
pub fn unit_of(key: &str) -> &'static str {
    [("_rad_s2", "rad/s^2"), ("_rad_s", "rad/s"), ("_per_s", "1/s"), ("_s", "s"), ("_m", "m")]
        .into_iter()
        .find(|(suffix, _)| key.ends_with(suffix))
        .map_or("", |(_, unit)| unit)
}

/// The kind of tunable `key`, or `None` when no method has such a tunable.
pub fn kind_of(key: &str) -> Option<TunableKind> {
    TUNABLES.iter().find(|(k, _)| *k == key).map(|(_, kind)| *kind)
}

impl MethodSettings {
    /// The value of tunable `key`, or `None` for an unknown key.
    pub fn get(&self, key: &str) -> Option<TunableValue> {
        use TunableValue::{Bool, Choice, Integer, Real};
        Some(match key {
            "control_tick_s" => Real(self.control_tick_s),
            "compensation_gain" => Real(self.compensation_gain),
            "acceleration_adjustment" => Bool(self.acceleration_adjustment),
            "psi_rate_max_rad_s" => Real(self.psi_rate_max_rad_s),
            "psi_accel_max_rad_s2" => Real(self.psi_accel_max_rad_s2),
            "lookahead_s" => Real(self.lookahead_s),
            "end_of_step_corrections" => Integer(self.end_of_step_corrections as i64),
            "safety_distance_m" => Real(self.safety_distance_m),
            "polynomial_degree" => Integer(i64::from(self.polynomial_degree)),
            "via" => Choice(self.via.name().to_string()),
            "common_closure" => Choice(self.common_closure.name().to_string()),
            "start_rule" => Choice(self.start_rule.name().to_string()),
            "kp_per_s" => Real(self.kp_per_s),
            "diffik_kp_per_s" => Real(self.diffik_kp_per_s),
            "diffik_damping" => Real(self.diffik_damping),
            "diffik_influence_m" => Real(self.diffik_influence_m),
            "diffik_null_gain" => Real(self.diffik_null_gain),
            "diffik_at_step_period" => Bool(self.diffik_at_step_period),
            _ => return None,
        })
    }

    /// Sets tunable `key` to `value` (not range-checked: [`MethodSettings::validate`] does).
    ///
    /// # Errors
    /// An unknown key, or a value of the wrong kind for it (a real for an integer key, an
    /// unknown `via` name, a negative count).
    pub fn set(&mut self, key: &str, value: &TunableValue) -> Result<(), String> {
        use TunableValue::{Bool, Choice, Integer, Real};
        let wrong = || match kind_of(key) {
            Some(kind) => format!("{key} cannot take {value}: {kind} expected"),
            None => format!("{key} is not a tunable"),
        };
        match (key, value) {
            ("control_tick_s", Real(v)) => self.control_tick_s = *v,
            ("compensation_gain", Real(v)) => self.compensation_gain = *v,
            ("acceleration_adjustment", Bool(v)) => self.acceleration_adjustment = *v,
            ("psi_rate_max_rad_s", Real(v)) => self.psi_rate_max_rad_s = *v,
            ("psi_accel_max_rad_s2", Real(v)) => self.psi_accel_max_rad_s2 = *v,
            ("lookahead_s", Real(v)) => self.lookahead_s = *v,
            ("end_of_step_corrections", Integer(v)) => {
                self.end_of_step_corrections = usize::try_from(*v).map_err(|_| wrong())?;
            }
            ("safety_distance_m", Real(v)) => self.safety_distance_m = *v,
            ("polynomial_degree", Integer(v)) => {
                self.polynomial_degree = u8::try_from(*v).map_err(|_| wrong())?;
            }
            ("via", Choice(v)) => self.via = v.parse::<ViaRule>()?,
            ("common_closure", Choice(v)) => self.common_closure = v.parse::<Closure>()?,
            ("start_rule", Choice(v)) => self.start_rule = v.parse::<StartRule>()?,
            ("kp_per_s", Real(v)) => self.kp_per_s = *v,
            ("diffik_kp_per_s", Real(v)) => self.diffik_kp_per_s = *v,
            ("diffik_damping", Real(v)) => self.diffik_damping = *v,
            ("diffik_influence_m", Real(v)) => self.diffik_influence_m = *v,
            ("diffik_null_gain", Real(v)) => self.diffik_null_gain = *v,
            ("diffik_at_step_period", Bool(v)) => self.diffik_at_step_period = *v,
            _ if kind_of(key).is_none() => return Err(format!("{key} is not a tunable")),
            _ => return Err(wrong()),
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_tunable_reads_back_what_was_set() {
        for (key, kind) in TUNABLES {
            let mut s = MethodSettings::default();
            let value = match kind {
                TunableKind::Real => TunableValue::Real(0.123),
                TunableKind::Integer => TunableValue::Integer(7),
                TunableKind::Bool => {
                    TunableValue::Bool(!matches!(s.get(key), Some(TunableValue::Bool(true))))
                }
                TunableKind::Choice(names) => TunableValue::Choice(names[1].to_string()),
            };
            assert_ne!(s.get(key).as_ref(), Some(&value), "{key}: the test value differs from the default");
            s.set(key, &value).unwrap();
            assert_eq!(s.get(key), Some(value), "{key}");
        }
        let mut s = MethodSettings::default();
        assert!(s.set("compensation_gain", &TunableValue::Integer(1)).is_err());
        assert!(s.set("no_such_key", &TunableValue::Real(1.0)).is_err());
        assert!(s.set("via", &TunableValue::Choice("sideways".into())).is_err());
        assert_eq!(TunableValue::Real(2.0).to_string(), "2.0");
        assert_eq!(TunableValue::parse(TunableKind::Integer, "3"), Ok(TunableValue::Integer(3)));
        assert!(TunableValue::parse(TunableKind::Integer, "-1").is_err());
        assert_eq!(
            TunableValue::parse(TunableKind::Choice(&["rest", "path"]), "path"),
            Ok(TunableValue::Choice("path".into()))
        );
        assert!(TunableValue::parse(TunableKind::Real, "fast").unwrap_err().contains("a number"));
        assert_eq!(TunableValue::Real(0.1).to_string(), "0.1");
    }

    #[test]
    fn the_bounds_are_the_ones_validate_checks() {
        for (key, kind) in TUNABLES {
            let Some(b) = bounds_of(key) else {
                assert!(matches!(kind, TunableKind::Bool | TunableKind::Choice(_)), "{key} has no bounds");
                continue;
            };
            let step = if kind == TunableKind::Integer { 1.0 } else { 1e-9 };
            let checks = |v: f64| {
                let mut s = MethodSettings::default();
                let value = if kind == TunableKind::Integer {
                    TunableValue::Integer(v as i64)
                } else {
                    TunableValue::Real(v)
                };
                s.set(key, &value).is_ok() && s.validate().is_ok()
            };
            let min = b.min.expect("every bounded tunable has a least value");
            if b.min_exclusive {
                assert!(!checks(min) && checks(min + step), "{key}: > {min}");
            } else {
                assert!(checks(min) && !checks(min - step), "{key}: >= {min}");
            }
            match b.max {
                Some(max) => assert!(checks(max) && !checks(max + step), "{key}: <= {max}"),
                None => assert!(checks(1e6), "{key}: unbounded above"),
            }
        }
        assert_eq!(unit_of("psi_accel_max_rad_s2"), "rad/s^2");
        assert_eq!(unit_of("diffik_null_gain"), "");
        assert_eq!(unit_of("kp_per_s"), "1/s");
    }

    #[test]
    fn every_key_a_method_reads_is_in_the_table() {
        for m in super::super::MethodKind::ALL {
            for key in m.tunables() {
                assert!(kind_of(key).is_some(), "{m}: {key}");
            }
        }
    }
}
