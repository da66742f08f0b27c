//! The tunables of [`MethodSettings`] by scenario key: what kind of value each takes, and
//! reading and writing one by name. The scenario loader writes `[method]` through its own
//! typed schema; a search over the settings (`harness tune`) needs them by name, and this table
//! is the one place that maps a name to a field.

use std::fmt;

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
    /// As a run's label writes it (`compensation_gain=0.5`, `via=rest`): reals in Rust's
    /// shortest round-trip form (`1.0`, `1e-7`), names unquoted.
    pub fn label(&self) -> String {
        match self {
            TunableValue::Real(v) => format!("{v:?}").to_lowercase(),
            TunableValue::Choice(name) => name.clone(),
            v => v.to_string(),
        }
    }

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
    /// The only whole numbers allowed within those (empty: every one).
    pub only: &'static [i64],
    /// In words, as messages say it (`> 0`, `[0, 2]`, `5 or 7`).
    pub text: &'static str,
}

impl Bounds {
    /// Whether `x` is within them (a number that is not finite never is).
    pub fn holds(&self, x: f64) -> bool {
        let above = match self.min {
            Some(m) if self.min_exclusive => x > m,
            Some(m) => x >= m,
            None => true,
        };
        x.is_finite()
            && above
            && self.max.is_none_or(|m| x <= m)
            && (self.only.is_empty() || self.only.iter().any(|&v| v as f64 == x))
    }
}

/// The unit of tunable `key`, read off its name as every key carries it (`s`, `m`, `rad/s`,
/// `rad/s^2`, `1/s`; `""` for a plain number, a switch or a choice).
pub fn unit_of(key: &str) -> &'static str {
    [("_rad_s2", "rad/s^2"), ("_rad_s", "rad/s"), ("_per_s", "1/s"), ("_s", "s"), ("_m", "m")]
        .into_iter()
        .find(|(suffix, _)| key.ends_with(suffix))
        .map_or("", |(_, unit)| unit)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::MethodSettings;
    use crate::methods::settings::{DESCRIPTORS, Tunable, bounds_of, kind_of};

    #[test]
    fn every_tunable_reads_back_what_was_set() {
        for &Tunable { key, kind, .. } in DESCRIPTORS {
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
        for &Tunable { key, kind, .. } in DESCRIPTORS {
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
