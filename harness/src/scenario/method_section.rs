//! `[method]` of a scenario: the methods' tunables by key, read through the planner's one
//! table of them (`planner::methods::settings::DESCRIPTORS`): a key is known, a value is of
//! its kind and a list is allowed exactly as the table says, with serde's own messages (file,
//! line, column and key added by the TOML reader). Does not: check ranges
//! (`MethodSettings::validate`, per combination) or make the sweep's axes (`super::axes`).

use std::fmt;

use planner::methods::settings::{DESCRIPTORS, KEYS, Tunable, descriptor};
use planner::methods::{TunableKind, TunableValue};
use serde::Deserialize;
use serde::de::{self, DeserializeSeed, Deserializer, MapAccess, Visitor};

use super::one_or_many::OneOrMany;

/// `[method]`: every key given, with its values (a list is a sweep axis), in the table's order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MethodSection(Vec<(&'static Tunable, Vec<TunableValue>)>);

impl MethodSection {
    /// The keys written in the section, each with its number of values (a list is an axis).
    pub fn given(&self) -> Vec<(&'static str, usize)> {
        self.0.iter().map(|(d, v)| (d.key, v.len())).collect()
    }

    /// The values given for `key` (`None` when the section does not name it).
    pub fn values(&self, key: &str) -> Option<&[TunableValue]> {
        self.0.iter().find(|(d, _)| d.key == key).map(|(_, v)| v.as_slice())
    }
}

impl<'de> Deserialize<'de> for MethodSection {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Section;
        impl<'de> Visitor<'de> for Section {
            type Value = MethodSection;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a table of the methods' tunables")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<MethodSection, A::Error> {
                let mut out = Vec::new();
                while let Some(key) = map.next_key::<String>()? {
                    let Some(d) = descriptor(&key) else {
                        return Err(de::Error::unknown_field(&key, KEYS));
                    };
                    let values = map.next_value_seed(Values(d))?;
                    out.push((d, values));
                }
                let order = |d: &Tunable| DESCRIPTORS.iter().position(|x| x.key == d.key);
                out.sort_by_key(|(d, _)| order(d));
                Ok(MethodSection(out))
            }
        }
        d.deserialize_map(Section)
    }
}

/// The values of one key, read as its descriptor says.
struct Values(&'static Tunable);

impl<'de> DeserializeSeed<'de> for Values {
    type Value = Vec<TunableValue>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        let t = self.0;
        if !t.axis {
            // One value for every run: not a list.
            return one_of_kind(t, d).map(|v| vec![v]);
        }
        let values: Vec<TunableValue> = match t.kind {
            TunableKind::Real => {
                OneOrMany::<f64>::deserialize(d)?.0.into_iter().map(TunableValue::Real).collect()
            }
            TunableKind::Integer => OneOrMany::<u32>::deserialize(d)?
                .0
                .into_iter()
                .map(|v| TunableValue::Integer(i64::from(v)))
                .collect(),
            TunableKind::Bool => {
                OneOrMany::<bool>::deserialize(d)?.0.into_iter().map(TunableValue::Bool).collect()
            }
            TunableKind::Choice(names) => OneOrMany::<String>::deserialize(d)?
                .0
                .into_iter()
                .map(|v| choice(t.key, names, v))
                .collect::<Result<_, String>>()
                .map_err(de::Error::custom)?,
        };
        Ok(values)
    }
}

/// One value of `t`'s kind.
fn one_of_kind<'de, D: Deserializer<'de>>(t: &Tunable, d: D) -> Result<TunableValue, D::Error> {
    Ok(match t.kind {
        TunableKind::Real => TunableValue::Real(f64::deserialize(d)?),
        TunableKind::Integer => TunableValue::Integer(i64::from(u32::deserialize(d)?)),
        TunableKind::Bool => TunableValue::Bool(bool::deserialize(d)?),
        TunableKind::Choice(names) => {
            choice(t.key, names, String::deserialize(d)?).map_err(de::Error::custom)?
        }
    })
}

/// The choice `v` of `key`, one of `names`.
fn choice(key: &str, names: &[&str], v: String) -> Result<TunableValue, String> {
    if names.contains(&v.as_str()) {
        Ok(TunableValue::Choice(v))
    } else {
        Err(format!("unknown {key} {v:?}; expected one of {}", names.join(", ")))
    }
}

#[cfg(test)]
mod tests {
    use super::MethodSection;
    use planner::methods::TunableValue;

    #[test]
    fn a_section_reads_by_the_table_with_the_keys_in_its_order() {
        let s: MethodSection =
            toml::from_str("via = [\"rest\", \"path\"]\ncompensation_gain = 0.5\n").unwrap();
        assert_eq!(s.given(), vec![("compensation_gain", 1), ("via", 2)]);
        assert_eq!(s.values("compensation_gain"), Some(&[TunableValue::Real(0.5)][..]));
        for (text, says) in [
            (
                "compensation_gainx = 1",
                "unknown field `compensation_gainx`, expected one of `control_tick_s`",
            ),
            ("compensation_gain = \"a\"", "invalid type: string \"a\", expected f64"),
            ("via = \"sideways\"", "unknown via \"sideways\"; expected one of heuristic, rest, path"),
            ("diffik_at_step_period = [true, false]", "invalid type: sequence, expected a boolean"),
            ("end_of_step_corrections = -1", "invalid value: integer `-1`, expected u32"),
        ] {
            let e = toml::from_str::<MethodSection>(text).unwrap_err().to_string();
            assert!(e.contains(says), "{text}: {e}");
        }
    }
}
