//! Field paths into a TOML document: `speed_rpm`, `defects[0].length`,
//! `noise.snr_db`, `model.sets[0].preload.force` (the `model.` prefix is resolved by the
//! caller).

use toml::{Table, Value};

/// One step of a field path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Segment {
    /// A table key.
    Key(String),
    /// An array index.
    Index(usize),
}

/// Parses `a.b[2].c` into segments; the error says what is wrong with `path`.
pub fn parse(path: &str) -> Result<Vec<Segment>, String> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (key, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(format!("field path \"{path}\": \"{part}\" is not a field name (letters, digits, _)"));
        }
        out.push(Segment::Key(key.to_string()));
        while !rest.is_empty() {
            let close = rest.find(']').ok_or_else(|| format!("field path \"{path}\": unclosed '['"))?;
            let idx: usize = rest[1..close]
                .parse()
                .map_err(|_| format!("field path \"{path}\": \"{}\" is not an index", &rest[1..close]))?;
            out.push(Segment::Index(idx));
            rest = &rest[close + 1..];
            if !rest.is_empty() && !rest.starts_with('[') {
                return Err(format!("field path \"{path}\": unexpected \"{rest}\""));
            }
        }
    }
    Ok(out)
}

/// Sets the field at `path` in `doc` to `value`. Tables on the way are created when
/// missing (e.g. `noise.snr_db` on a case without noise); an array index must exist
/// (`defects[1]` on a case with one defect is an error naming the path).
pub fn set(doc: &mut Table, path: &[Segment], value: Value, shown: &str) -> Result<(), String> {
    match path.split_first() {
        None => Err(format!("empty field path \"{shown}\"")),
        Some((Segment::Index(i), _)) => Err(format!("field path \"{shown}\": [{i}] is not inside an array")),
        Some((Segment::Key(k), [])) => {
            doc.insert(k.clone(), value);
            Ok(())
        }
        Some((Segment::Key(k), rest)) => {
            let slot = doc.entry(k.clone()).or_insert_with(|| Value::Table(Table::new()));
            set_in(slot, rest, value, shown)
        }
    }
}

fn set_in(cur: &mut Value, path: &[Segment], value: Value, shown: &str) -> Result<(), String> {
    let Some((seg, rest)) = path.split_first() else {
        *cur = value;
        return Ok(());
    };
    let slot = match (seg, cur) {
        (Segment::Key(k), Value::Table(t)) => t.entry(k.clone()).or_insert_with(|| Value::Table(Table::new())),
        (Segment::Index(i), Value::Array(a)) => {
            let n = a.len();
            a.get_mut(*i)
                .ok_or_else(|| format!("field path \"{shown}\": index {i} is out of range (the array has {n})"))?
        }
        (Segment::Key(k), _) => return Err(format!("field path \"{shown}\": \"{k}\" is not inside a table")),
        (Segment::Index(i), _) => return Err(format!("field path \"{shown}\": [{i}] is not inside an array")),
    };
    set_in(slot, rest, value, shown)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_sets_nested_fields() {
        let mut doc: Table = toml::from_str("a = 1\n[[d]]\nx = 2\n[[d]]\nx = 3\n").unwrap();
        set(&mut doc, &parse("d[1].x").unwrap(), Value::Float(4.5), "d[1].x").unwrap();
        set(&mut doc, &parse("n.snr").unwrap(), Value::Integer(7), "n.snr").unwrap();
        assert_eq!(doc["d"].as_array().unwrap()[1]["x"].as_float(), Some(4.5));
        assert_eq!(doc["d"].as_array().unwrap()[0]["x"].as_integer(), Some(2));
        assert_eq!(doc["n"]["snr"].as_integer(), Some(7));
        let e = set(&mut doc, &parse("d[2].x").unwrap(), Value::Float(1.0), "d[2].x").unwrap_err();
        assert!(e.contains("index 2 is out of range (the array has 2)"), "{e}");
        let e = set(&mut doc, &parse("a.b").unwrap(), Value::Float(1.0), "a.b").unwrap_err();
        assert!(e.contains("not inside a table"), "{e}");
        assert!(parse("a[x]").unwrap_err().contains("not an index"));
        assert!(parse("a..b").is_err());
        assert!(parse("a[1").is_err());
    }
}
