//! Reading a recording back with Rerun's own decoder.

use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use rerun::StoreKind;
use std::io::BufReader;
use std::path::Path;

/// Every chunk of the recording store (the blueprint store is skipped), and the store ids seen.
pub fn read_chunks(path: &Path) -> (Vec<Chunk>, Vec<String>) {
    let file = std::fs::File::open(path).unwrap();
    let decoder = DecoderApp::decode_eager(BufReader::new(file)).unwrap();
    let mut chunks = Vec::new();
    let mut ids = Vec::new();
    for msg in decoder {
        match msg.unwrap() {
            LogMsg::ArrowMsg(store_id, arrow_msg) if store_id.kind() == StoreKind::Recording => {
                let id = format!("{store_id:?}");
                if !ids.contains(&id) {
                    ids.push(id);
                }
                chunks.push(Chunk::from_arrow_msg(&arrow_msg).unwrap());
            }
            _ => {}
        }
    }
    (chunks, ids)
}

pub fn entity<'a>(chunks: &'a [Chunk], path: &'a str) -> impl Iterator<Item = &'a Chunk> + 'a {
    let p = rerun::EntityPath::from(path);
    chunks.iter().filter(move |c| c.entity_path() == &p)
}

/// (time on `timeline`, positions) of every Points3D row at `path`, sorted by time.
pub fn points(chunks: &[Chunk], path: &str, timeline: &str) -> Vec<(i64, Vec<[f32; 3]>)> {
    let id = rerun::Points3D::descriptor_positions().component;
    let tl = rerun::TimelineName::try_new(timeline).unwrap();
    let mut out = Vec::new();
    for c in entity(chunks, path) {
        let times: Vec<i64> = c.iter_component_indices(tl, id).map(|(t, _)| t.as_i64()).collect();
        let vals: Vec<Vec<[f32; 3]>> = c
            .iter_component::<rerun::components::Position3D>(id)
            .map(|b| b.iter().map(|p| p.0.into()).collect())
            .collect();
        out.extend(times.into_iter().zip(vals));
    }
    out.sort_by_key(|(t, _)| *t);
    out
}
