//! A [`Digest`] from the JSON of `cannula solve --format json` (schema version 1).

use super::{Digest, Trace};
use crate::report::schema::SCHEMA_VERSION;

/// Why a report cannot be read.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ReportError {
    /// Not JSON.
    #[error("not a JSON report: {0}")]
    Json(String),
    /// Another schema version.
    #[error("a report of schema_version {found}; this cannula reads schema_version {SCHEMA_VERSION}")]
    Schema {
        /// The version found (or "none").
        found: String,
    },
    /// A field missing or of the wrong type.
    #[error("field {0} is missing or not what schema_version 1 says")]
    Field(String),
}

/// Reads the digest of a report's text.
pub fn digest(text: &str) -> Result<Digest, ReportError> {
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| ReportError::Json(e.to_string()))?;
    match v.get("schema_version").and_then(|x| x.as_u64()) {
        Some(n) if n == u64::from(SCHEMA_VERSION) => {}
        other => return Err(ReportError::Schema { found: other.map_or("none".into(), |n| n.to_string()) }),
    }
    let field = |name: &str| ReportError::Field(name.to_string());
    let mut d = Digest {
        scene: v["scene"].as_str().ok_or_else(|| field("scene"))?.to_string(),
        source: "report",
        input_unit: v["input_unit"].as_str().map(str::to_string),
        ..Digest::default()
    };
    for st in v["steps"].as_array().ok_or_else(|| field("steps"))? {
        let k = st["index"].as_i64().ok_or_else(|| field("steps[].index"))?;
        for m in st["models"].as_array().ok_or_else(|| field("steps[].models"))? {
            let name = m["model"].as_str().ok_or_else(|| field("steps[].models[].model"))?;
            let eqs = m["equilibria"].as_array().ok_or_else(|| field("steps[].models[].equilibria"))?;
            let sel = m["selected"].as_u64().ok_or_else(|| field("steps[].models[].selected"))? as usize;
            let e = eqs.get(sel).ok_or_else(|| field("steps[].models[].selected"))?;
            let tip: Vec<f64> = e["tip_m"].as_array().into_iter().flatten().filter_map(|x| x.as_f64()).collect();
            let tip: [f64; 3] = tip.try_into().map_err(|_| field("steps[].models[].equilibria[].tip_m"))?;
            let t: &mut Trace = d.models.entry(name.to_string()).or_default();
            t.tips.insert(k, tip);
            t.equilibria.insert(k, eqs.len());
            if let Some(s) = e["stable"].as_bool() {
                t.stable.insert(k, s);
            }
            if let Some(err) = m["tip_error_mm"].as_f64() {
                t.marker_error_mm.insert(k, err);
            }
        }
    }
    for s in v["snaps"].as_array().ok_or_else(|| field("snaps"))? {
        d.snaps.push((s["step"].as_i64().unwrap_or(-1), s["at"].as_f64().ok_or_else(|| field("snaps[].at"))?));
    }
    d.parameters = v["scene_parameters"]
        .as_object()
        .map(|o| o.iter().map(|(k, v)| (k.clone(), v.as_str().unwrap_or_default().to_string())).collect());
    Ok(d)
}
