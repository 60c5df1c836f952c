//! `/metrics`: one `sonarq.WindowMetrics` per window, from any serde-serialisable row.
//!
//! The recorder keeps no figures of its own: the caller passes its row (the facade's window row),
//! which must serialise to a JSON object. The channel's JSON Schema is derived from the first
//! row: every field is required, with the JSON type it had there (`integer`, `number` or `null`
//! as a nullable number, `boolean`, `string`, `array`, `object`). Later rows must have the same
//! fields. Non-finite numbers are written as `null`.

use serde::Serialize;
use serde_json::{Map, Value, json};

use crate::error::{RecordError, Result};
use crate::topics::json::{JsonTime, time_schema};

/// Schema name of `/metrics`.
pub const WINDOW_METRICS: &str = "sonarq.WindowMetrics";

/// A metrics row as JSON, checked to be an object without a `timestamp` field of its own.
pub(crate) fn row_object(row: &impl Serialize) -> Result<Map<String, Value>> {
    let value = serde_json::to_value(row)?;
    let Value::Object(fields) = value else {
        return Err(RecordError::input(
            "metrics row",
            format!("serialises to {}, not a JSON object with named fields", json_kind(&value)),
        ));
    };
    if fields.contains_key("timestamp") {
        return Err(RecordError::input("metrics row", "has a field `timestamp`, which /metrics sets itself"));
    }
    Ok(fields)
}

/// Checks that `fields` has exactly the fields of the first row, `first`.
pub(crate) fn check_same_fields(first: &[String], fields: &Map<String, Value>) -> Result<()> {
    if let Some(missing) = first.iter().find(|k| !fields.contains_key(k.as_str())) {
        return Err(RecordError::input(
            format!("metrics row field `{missing}`"),
            "is missing: every row must have the fields of the first",
        ));
    }
    if let Some(extra) = fields.keys().find(|k| !first.contains(k)) {
        return Err(RecordError::input(
            format!("metrics row field `{extra}`"),
            "is new: every row must have the fields of the first",
        ));
    }
    Ok(())
}

/// The JSON Schema of `/metrics` for rows shaped like `first`.
pub(crate) fn metrics_schema(first: &Map<String, Value>) -> Value {
    let mut properties = Map::new();
    properties.insert("timestamp".to_owned(), time_schema("Simulated time of the window's last step"));
    for (key, value) in first {
        properties.insert(key.clone(), field_schema(key, value));
    }
    let mut required = vec![Value::from("timestamp")];
    required.extend(first.keys().map(|k| Value::from(k.as_str())));
    json!({
        "title": WINDOW_METRICS,
        "description": "Figures of one window of policy steps: the fields of the caller's row, typed \
                        as they were in the first row",
        "type": "object",
        "properties": properties,
        "required": required
    })
}

fn field_schema(key: &str, value: &Value) -> Value {
    let kind = match value {
        // `null` comes from a non-finite float.
        Value::Null => json!(["number", "null"]),
        Value::Number(n) if n.is_f64() => json!(["number", "null"]),
        other => json!(json_kind(other)),
    };
    json!({ "type": kind, "description": format!("`{key}` of the row") })
}

fn json_kind(value: &Value) -> &'static str {
    match value {
        Value::Null => "null",
        Value::Bool(_) => "boolean",
        Value::Number(n) if n.is_f64() => "number",
        Value::Number(_) => "integer",
        Value::String(_) => "string",
        Value::Array(_) => "array",
        Value::Object(_) => "object",
    }
}

/// `sonarq.WindowMetrics` as serialised: the timestamp, then the row's fields.
#[derive(Debug, Serialize)]
pub(crate) struct TimedRow<'a> {
    pub timestamp: JsonTime,
    #[serde(flatten)]
    pub fields: &'a Map<String, Value>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Row {
        window: u64,
        distance_m: f64,
        coverage: f64,
        note: &'static str,
    }

    #[test]
    fn the_schema_types_each_field_as_the_first_row_had_it() {
        let row =
            row_object(&Row { window: 2, distance_m: 10.0, coverage: f64::NAN, note: "x" }).expect("object");
        let schema = metrics_schema(&row);
        assert_eq!(schema["title"], WINDOW_METRICS);
        assert_eq!(schema["properties"]["window"]["type"], "integer");
        assert_eq!(
            schema["properties"]["distance_m"]["type"],
            json!(["number", "null"]),
            "floats may be null"
        );
        assert_eq!(schema["properties"]["coverage"]["type"], json!(["number", "null"]), "NaN came as null");
        assert_eq!(schema["properties"]["note"]["type"], "string");
        let required: Vec<&str> =
            schema["required"].as_array().expect("list").iter().filter_map(Value::as_str).collect();
        assert_eq!(required, ["timestamp", "coverage", "distance_m", "note", "window"], "all fields");
    }

    #[test]
    fn rows_that_are_not_objects_or_change_their_fields_are_named_errors() {
        let err = row_object(&3.5).expect_err("a number");
        assert!(err.to_string().contains("serialises to number"), "{err}");
        let err = row_object(&json!({ "timestamp": 1 })).expect_err("own timestamp");
        assert!(err.to_string().contains("timestamp"), "{err}");
        let first = vec!["a".to_owned(), "b".to_owned()];
        let err =
            check_same_fields(&first, &row_object(&json!({ "a": 1 })).expect("obj")).expect_err("b missing");
        assert!(err.to_string().contains("`b`") && err.to_string().contains("missing"), "{err}");
        let err = check_same_fields(&first, &row_object(&json!({ "a": 1, "b": 2, "c": 3 })).expect("obj"))
            .expect_err("c new");
        assert!(err.to_string().contains("`c`") && err.to_string().contains("new"), "{err}");
        check_same_fields(&first, &row_object(&json!({ "b": 1.5, "a": 2 })).expect("obj"))
            .expect("same fields");
    }
}
