//! The key a place in a TOML text belongs to, as a path (`collision.allowed[0].links`), from
//! the spans of toml's own parse: a key read off the text's line was `collision.{ links` for
//! an inline table inside an array, and nothing for a table's header. Does not: parse for
//! values (the callers deserialise).

use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// The dotted path of the deepest key whose key or value holds byte `offset` of `text`, when
/// the text parses as TOML (a value of the wrong type or shape does; a syntax error does not).
pub fn key_path_at(text: &str, offset: usize) -> Option<String> {
    let table = DeTable::parse(text).ok()?;
    let mut path = Vec::new();
    in_table(table.get_ref(), offset, &mut path).then(|| join(&path))
}

/// `a.b[2].c`.
fn join(path: &[Step]) -> String {
    let mut out = String::new();
    for step in path {
        match step {
            Step::Key(k) => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(k);
            }
            Step::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

enum Step {
    Key(String),
    Index(usize),
}

fn holds<T>(s: &Spanned<T>, offset: usize) -> bool {
    s.span().contains(&offset)
}

/// Whether `offset` lies in an entry of `table`; `path` extended to the deepest such entry.
/// Tables and arrays are searched even where their own span does not hold the offset: a
/// `[header]` table's span is its header, not its body.
fn in_table(table: &DeTable<'_>, offset: usize, path: &mut Vec<Step>) -> bool {
    for (key, value) in table {
        path.push(Step::Key(key.get_ref().to_string()));
        if holds(key, offset) || in_value(value, offset, path) {
            return true;
        }
        path.pop();
    }
    false
}

fn in_value(value: &Spanned<DeValue<'_>>, offset: usize, path: &mut Vec<Step>) -> bool {
    let deeper = match value.get_ref() {
        DeValue::Table(t) => in_table(t, offset, path),
        DeValue::Array(items) => items.iter().enumerate().any(|(i, item)| {
            path.push(Step::Index(i));
            let found = in_value(item, offset, path);
            if !found {
                path.pop();
            }
            found
        }),
        _ => false,
    };
    deeper || holds(value, offset)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(text: &str, needle: &str) -> Option<String> {
        key_path_at(text, text.find(needle).unwrap())
    }

    #[test]
    fn a_place_is_named_by_its_whole_key_path() {
        let text = "top = 1\n[collision]\nallowed = [\n  { links = [\"a\", \"b\"] },\n  { links = [\"c\"], reason = \"x\" },\n]\n[[task.segments]]\nto_m = [1, 2]\n[[task.segments]]\nto_m = [3]\n";
        assert_eq!(at(text, "1\n").as_deref(), Some("top"));
        assert_eq!(at(text, "[\"c\"]").as_deref(), Some("collision.allowed[1].links"));
        assert_eq!(at(text, "\"x\"").as_deref(), Some("collision.allowed[1].reason"));
        assert_eq!(at(text, "[3]").as_deref(), Some("task.segments[1].to_m"));
        assert_eq!(at(text, "2]").as_deref(), Some("task.segments[0].to_m[1]"));
        assert_eq!(key_path_at("a = = 1", 4), None);
    }
}
