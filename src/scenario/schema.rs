//! The JSON Schema (draft 2020-12) of the scenario file, generated from the document types of
//! [`format`](super::format) (schemars): the fields, their types, defaults and descriptions,
//! and the single-field limits of validation (from the constants of [`limits`](crate::limits)).
//! `cavoid scenario --schema` prints it; `docs/src/scenario.schema.json` is the committed copy.
//!
//! What a schema cannot state is left to [`Scenario::validate`](super::Scenario::validate) and
//! named in the descriptions: relations between fields (r* <= r < R, h < R - Delta, vector
//! lengths equal to `dimension`, a horizon that is a whole number of steps, agent indices below
//! N) and sizes that depend on several fields (a sensing table's numbers).

use super::Scenario;
use schemars::generate::SchemaSettings;
use serde_json::Value;

/// The schema of [`Scenario`], as a JSON value.
pub fn scenario_schema() -> Value {
    let generator = SchemaSettings::draft2020_12().into_generator();
    let schema = generator.into_root_schema_for::<Scenario>();
    let mut v = schema.to_value();
    bound_numbers(&mut v);
    plain_descriptions(&mut v);
    if let Value::Object(o) = &mut v {
        o.insert("title".into(), Value::String("cavoid scenario".into()));
    }
    v
}

/// The schema as `cavoid scenario --schema` prints it: pretty JSON with a final newline.
pub fn scenario_schema_text() -> String {
    let mut s = serde_json::to_string_pretty(&scenario_schema()).expect("a schema serializes");
    s.push('\n');
    s
}

/// Gives every number without a bound of its own the bounds of `field::finite`.
fn bound_numbers(v: &mut Value) {
    let is_number = match v.get("type") {
        Some(Value::String(t)) => t == "number",
        Some(Value::Array(ts)) => ts.iter().any(|t| t == "number"),
        _ => false,
    };
    if is_number {
        if let Ok(s) = <&mut schemars::Schema>::try_from(&mut *v) {
            crate::field::schema::finite(s);
        }
    }
    match v {
        Value::Object(o) => o.values_mut().for_each(bound_numbers),
        Value::Array(a) => a.iter_mut().for_each(bound_numbers),
        _ => {}
    }
}

/// Descriptions come from the doc comments: their lines joined, and rustdoc links
/// (`` [`X`](crate::path) ``) reduced to their text, for an editor's tooltip.
fn plain_descriptions(v: &mut Value) {
    match v {
        Value::Object(o) => {
            for (k, x) in o.iter_mut() {
                match x {
                    Value::String(text) if k == "description" => *text = plain(text),
                    _ => plain_descriptions(x),
                }
            }
        }
        Value::Array(a) => a.iter_mut().for_each(plain_descriptions),
        _ => {}
    }
}

fn plain(doc: &str) -> String {
    let joined = doc
        .split("\n\n")
        .map(|p| p.split_whitespace().collect::<Vec<_>>().join(" "))
        .collect::<Vec<_>>()
        .join("\n\n");
    let mut out = String::with_capacity(joined.len());
    let mut rest = joined.as_str();
    while let Some(k) = rest.find("](") {
        let (head, tail) = rest.split_at(k);
        match (head.rfind('['), tail.find(')')) {
            (Some(open), Some(close)) => {
                out.push_str(&head[..open]);
                out.push_str(&head[open + 1..]);
                rest = &tail[close + 1..];
            }
            _ => {
                out.push_str(head);
                out.push_str("](");
                rest = &tail[2..];
            }
        }
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::plain;

    #[test]
    fn descriptions_lose_rustdoc_links_and_line_breaks() {
        assert_eq!(
            plain("at most [`MAX_X`](crate::limits::MAX_X)\n(L: the extent)."),
            "at most `MAX_X` (L: the extent)."
        );
        assert_eq!(plain("a [b] c"), "a [b] c");
    }
}
