//! Reading JSON documents with errors that name the field path (`agents[2].mu: ...`), inside
//! internally tagged objects too (`controller.k1: ...`).

/// Parse a JSON document that must be an object (`what`, e.g. "a scenario"), with errors that
/// name the field path (`agents[2].mu: invalid type: ...`): a leading UTF-8 byte-order mark is
/// skipped, and any other top-level value is refused as such.
pub fn from_json_object<T: serde::de::DeserializeOwned>(
    text: &str,
    what: &str,
) -> Result<T, String> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let first = text.trim_start().chars().next();
    if first != Some('{') {
        let got = match first {
            None => "an empty document".to_string(),
            Some('[') => "an array".to_string(),
            Some('"') => "a string".to_string(),
            Some(c) if c == '-' || c.is_ascii_digit() => "a number".to_string(),
            Some('t' | 'f') => "a boolean".to_string(),
            Some('n') => "null".to_string(),
            Some(c) => format!("text starting with {c:?}"),
        };
        return Err(format!("{what} must be a JSON object {{ ... }}, got {got}"));
    }
    let mut de = serde_json::Deserializer::from_str(text);
    let v: T = serde_path_to_error::deserialize(&mut de).map_err(path_message)?;
    de.end().map_err(|e| e.to_string())?;
    Ok(v)
}

/// The message of a deserialization error with its field path (`agents[2].mu: invalid type:
/// ...`), the path inside an internally tagged object included (`controller.k1: ...`).
pub fn path_message(e: serde_path_to_error::Error<serde_json::Error>) -> String {
    let outer = e.path().to_string();
    let outer = if outer == "." { String::new() } else { outer };
    let inner = e.into_inner().to_string();
    let (path, message) = match inner
        .strip_prefix(tagged::INNER_PATH)
        .and_then(|rest| rest.split_once("`: "))
    {
        Some((inside, message)) => (
            match (outer.is_empty(), inside.starts_with('[')) {
                (true, _) => inside.to_string(),
                (false, true) => format!("{outer}{inside}"),
                (false, false) => format!("{outer}.{inside}"),
            },
            message.to_string(),
        ),
        None => (outer, inner),
    };
    if path.is_empty() {
        message
    } else {
        format!("{path}: {message}")
    }
}

/// Internally tagged objects (`{"law": "orca", ...}`, `{"model": ...}`) read in two steps: the
/// object and its tag, then the variant's own struct with the field path tracked. (serde's
/// derive for internally tagged enums buffers the object and loses the path of an error inside
/// it: `controller: invalid type ...` instead of `controller.k1: invalid type ...`.)
pub mod tagged {
    use serde::de::{DeserializeOwned, Deserializer, Error};
    use serde_json::{Map, Value};

    /// Prefix of an error message that carries the path inside a variant; [`path_message`](super::path_message)
    /// appends it to the path of the object.
    pub const INNER_PATH: &str = "field `";

    /// A variant without parameters (`{"law": "paper"}`): nothing else is accepted.
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct NoFields {}

    /// An object's fields; a field given twice is refused (as serde's derive refuses it), not
    /// overwritten by its last value.
    struct Fields;

    impl<'de> serde::de::Visitor<'de> for Fields {
        type Value = Map<String, Value>;

        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a map")
        }

        fn visit_map<A: serde::de::MapAccess<'de>>(
            self,
            mut a: A,
        ) -> Result<Self::Value, A::Error> {
            let mut map = Map::new();
            while let Some(k) = a.next_key::<String>()? {
                let v: Value = a.next_value()?;
                if map.contains_key(&k) {
                    return Err(A::Error::custom(format!(
                        "{INNER_PATH}{k}`: duplicate field `{k}`"
                    )));
                }
                map.insert(k, v);
            }
            Ok(map)
        }
    }

    /// The object's fields without its tag, and the tag.
    pub fn object<'de, D: Deserializer<'de>>(
        d: D,
        tag: &'static str,
    ) -> Result<(String, Map<String, Value>), D::Error> {
        let mut map = d.deserialize_map(Fields)?;
        match map.remove(tag) {
            Some(Value::String(s)) => Ok((s, map)),
            Some(other) => {
                let got = match other {
                    Value::Null => "null".to_string(),
                    Value::Bool(b) => format!("boolean `{b}`"),
                    Value::Number(n) => format!("number {n}"),
                    Value::String(s) => format!("string {s:?}"),
                    Value::Array(_) => "a sequence".to_string(),
                    Value::Object(_) => "a map".to_string(),
                };
                Err(D::Error::custom(format!(
                    "{INNER_PATH}{tag}`: invalid type: {got}, expected a string"
                )))
            }
            None => Err(D::Error::missing_field(tag)),
        }
    }

    /// A tag naming no variant, reported at the tag's field (`controller.law: unknown variant`).
    pub fn unknown<E: Error>(tag: &str, got: &str, variants: &'static [&'static str]) -> E {
        let inner = <serde_json::Error as Error>::unknown_variant(got, variants);
        E::custom(format!("{INNER_PATH}{tag}`: {inner}"))
    }

    /// The variant's struct from the object's other fields; an error names its path inside.
    pub fn variant<T: DeserializeOwned, E: Error>(fields: Map<String, Value>) -> Result<T, E> {
        serde_path_to_error::deserialize(Value::Object(fields)).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            if path.is_empty() || path == "." {
                E::custom(inner)
            } else {
                E::custom(format!("{INNER_PATH}{path}`: {inner}"))
            }
        })
    }
}
