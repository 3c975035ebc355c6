//! A [`Digest`] from a recording, read with Rerun's own decoder one message at a time (memory
//! grows with the steps' tips, not with the file): the selected tips (`world/<model>/tip`), the
//! marker errors (`plots/tip_error_mm/<model>`), and the static summary (equilibria, labels,
//! snaps) and parameter documents.

use super::{Digest, Trace};
use crate::recording::paths;
use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use rerun::StoreKind;
use std::collections::BTreeMap;

/// Why a recording cannot be read.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum RecordingError {
    /// Not an .rrd stream at all.
    #[error("not a Rerun recording: {0}")]
    NotRrd(String),
    /// The stream ends or breaks in the middle.
    #[error("the recording is truncated or corrupt after {messages} messages: {reason}")]
    Broken {
        /// Messages read before the break.
        messages: usize,
        /// The decoder's words.
        reason: String,
    },
    /// Not a recording of a scene run (e.g. a study's, or another program's).
    #[error("holds no model tips (`world/<model>/tip`): not a recording of `cannula render`")]
    NoTips,
}

/// Reads the digest of a recording from `reader`.
pub fn digest(reader: impl std::io::BufRead) -> Result<Digest, RecordingError> {
    let mut decoder = DecoderApp::decode_eager(reader).map_err(|e| RecordingError::NotRrd(e.to_string()))?;
    let mut d = Digest { source: "recording", ..Digest::default() };
    let mut summary: Option<String> = None;
    let mut messages = 0;
    for msg in decoder.by_ref() {
        let msg = msg.map_err(|e| RecordingError::Broken { messages, reason: e.to_string() })?;
        messages += 1;
        let LogMsg::ArrowMsg(store, arrow) = msg else { continue };
        if store.kind() != StoreKind::Recording {
            continue;
        }
        let chunk =
            Chunk::from_arrow_msg(&arrow).map_err(|e| RecordingError::Broken { messages, reason: e.to_string() })?;
        read_chunk(&chunk, &mut d, &mut summary);
    }
    if messages == 0 {
        return Err(RecordingError::NotRrd("no Rerun message in it".into()));
    }
    // A recording that was closed properly ends with a footer (its manifest); a stream cut in
    // the middle just stops.
    if decoder.rrd_manifests().map_or(true, |m| m.is_empty()) {
        return Err(RecordingError::Broken {
            messages,
            reason: "the stream ends without its footer (cut short, or its writer was stopped)".into(),
        });
    }
    if d.models.values().all(|t| t.tips.is_empty()) {
        return Err(RecordingError::NoTips);
    }
    d.input_unit =
        d.parameters.as_ref().and_then(|p| p.get("actuation.sweep.unit")).map(|u| u.trim_matches('"').to_string());
    match summary {
        Some(md) => read_summary(&md, &mut d),
        None => d.gaps.push("no summary document: equilibria, labels and snaps not compared".into()),
    }
    Ok(d)
}

fn text(chunk: &Chunk) -> Option<String> {
    let id = rerun::TextDocument::descriptor_text().component;
    chunk.iter_component::<rerun::components::Text>(id).flat_map(|b| b.to_vec()).last().map(|t| t.as_str().to_string())
}

fn read_chunk(c: &Chunk, d: &mut Digest, summary: &mut Option<String>) {
    let path = c.entity_path().to_string();
    let path = path.trim_start_matches('/');
    if path == paths::SUMMARY {
        *summary = text(c).or(summary.take());
        return;
    }
    if path == paths::PARAMETERS {
        if let Some(t) = text(c) {
            let map: BTreeMap<String, String> =
                t.lines().filter_map(|l| l.split_once(" = ")).map(|(k, v)| (k.to_string(), v.to_string())).collect();
            d.parameters = Some(map);
        }
        return;
    }
    let Some(timeline) = c.timelines().keys().next().copied() else { return };
    let parts: Vec<&str> = path.split('/').collect();
    match parts.as_slice() {
        ["world", model, "tip"] => {
            let id = rerun::Points3D::descriptor_positions().component;
            let times: Vec<i64> = c.iter_component_indices(timeline, id).map(|(t, _)| t.as_i64()).collect();
            let tips = c.iter_component::<rerun::components::Position3D>(id).map(|b| b.first().map(|p| p.0 .0));
            let t: &mut Trace = d.models.entry((*model).to_string()).or_default();
            for (k, p) in times.into_iter().zip(tips) {
                if let Some(p) = p {
                    t.tips.insert(k, [f64::from(p[0]), f64::from(p[1]), f64::from(p[2])]);
                }
            }
        }
        ["plots", "tip_error_mm", model] => {
            let id = rerun::Scalars::descriptor_scalars().component;
            let times: Vec<i64> = c.iter_component_indices(timeline, id).map(|(t, _)| t.as_i64()).collect();
            let vals = c.iter_component::<rerun::components::Scalar>(id).map(|b| b.first().map(|s| s.0 .0));
            let t = d.models.entry((*model).to_string()).or_default();
            for (k, v) in times.into_iter().zip(vals) {
                if let Some(v) = v {
                    t.marker_error_mm.insert(k, v);
                }
            }
        }
        _ => {}
    }
}

/// The summary document: `# scene`, the table `| step | model | x | y | z | equilibria | stable
/// | residual |` and the snaps table `| step | at | energy |` (at in SI).
fn read_summary(md: &str, d: &mut Digest) {
    let mut in_snaps = false;
    for line in md.lines() {
        if let Some(name) = line.strip_prefix("# ") {
            d.scene = name.trim().to_string();
        }
        if line.starts_with("## snaps") {
            in_snaps = true;
        }
        let cells: Vec<&str> = line.trim().trim_matches('|').split('|').map(str::trim).collect();
        let Ok(step) = cells[0].parse::<i64>() else { continue };
        if in_snaps && cells.len() == 3 {
            if let Ok(at) = cells[1].parse::<f64>() {
                d.snaps.push((step, at));
            }
        } else if !in_snaps && cells.len() == 8 {
            let t = d.models.entry(cells[1].to_string()).or_default();
            if let Ok(n) = cells[5].parse() {
                t.equilibria.insert(step, n);
            }
            if let Ok(s) = cells[6].parse() {
                t.stable.insert(step, s);
            }
        }
    }
}
