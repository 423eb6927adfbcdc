//! Decoding of a saved `.rrd` with Rerun's own decoder (`re_log_encoding`, as the viewer
//! does), reduced to what the tests check.

use std::collections::{BTreeMap, BTreeSet};
use std::io::BufReader;
use std::path::Path;

use rerun::external::re_log_encoding::rrd::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use rerun::StoreKind;

/// What a decoded `.rrd` holds, reduced to what the tests check.
#[derive(Debug, Default)]
pub struct Decoded {
    /// (kind, application id) of every SetStoreInfo.
    pub stores: Vec<(StoreKind, String)>,
    /// make_active of every blueprint activation command.
    pub activations: Vec<bool>,
    /// Number of RRD footers/manifests found.
    pub manifests: usize,
    /// Entity paths (without the leading slash) of recording-store chunks.
    pub entities: BTreeSet<String>,
    /// Entities with static data.
    pub static_entities: BTreeSet<String>,
    /// (entity, component) of the static data.
    pub static_components: BTreeSet<(String, String)>,
    /// Timelines of the temporal chunks of the recording store.
    pub timelines: BTreeSet<String>,
    /// Temporal rows per (entity, component) of the recording store.
    pub rows: BTreeMap<(String, String), usize>,
    /// Raw `step` values per (entity, component), in file order.
    pub steps: BTreeMap<(String, String), Vec<i64>>,
    /// Entity paths of the blueprint store.
    pub blueprint_entities: BTreeSet<String>,
    /// Every string of the text components (`…:text`, `…:level`, `…:names`, `…:labels`,
    /// `…:media_type`) per (entity, component) of the recording store, static and temporal, in
    /// file order.
    pub texts: BTreeMap<(String, String), Vec<String>>,
    /// Every blob (`…:blob`, e.g. the mesh file of an `Asset3D`) per (entity, component) of the
    /// recording store, in file order.
    pub blobs: BTreeMap<(String, String), Vec<Vec<u8>>>,
}

pub fn decode(path: &Path) -> Decoded {
    let file = std::fs::File::open(path).expect("the recording file exists");
    let mut messages = DecoderApp::decode_lazy(BufReader::new(file));
    let mut out = Decoded::default();
    for msg in messages.by_ref() {
        match msg.expect("every message decodes") {
            LogMsg::SetStoreInfo(info) => out.stores.push((
                info.info.store_id.kind(),
                info.info.store_id.application_id().to_string(),
            )),
            LogMsg::BlueprintActivationCommand(cmd) => out.activations.push(cmd.make_active),
            LogMsg::ArrowMsg(store_id, arrow) => {
                let chunk = Chunk::from_arrow_msg(&arrow).expect("chunk decodes");
                let entity = chunk.entity_path().to_string();
                let entity = entity.trim_start_matches('/').to_owned();
                if store_id.kind() == StoreKind::Blueprint {
                    out.blueprint_entities.insert(entity);
                    continue;
                }
                out.entities.insert(entity.clone());
                for descriptor in chunk.component_descriptors() {
                    let name = descriptor.component.as_str();
                    if name.ends_with(":blob") {
                        let blobs = out
                            .blobs
                            .entry((entity.clone(), name.to_owned()))
                            .or_default();
                        for row in chunk.iter_slices::<&[u8]>(descriptor.component) {
                            blobs.extend(row.iter().map(|b| b.to_vec()));
                        }
                    }
                    if [":text", ":level", ":names", ":labels", ":media_type"]
                        .iter()
                        .any(|suffix| name.ends_with(suffix))
                    {
                        let strings = out
                            .texts
                            .entry((entity.clone(), name.to_owned()))
                            .or_default();
                        for batch in chunk.iter_slices::<String>(descriptor.component) {
                            strings.extend(batch.iter().map(|s| s.as_str().to_owned()));
                        }
                    }
                }
                if chunk.is_static() {
                    for descriptor in chunk.component_descriptors() {
                        out.static_components
                            .insert((entity.clone(), descriptor.component.as_str().to_owned()));
                    }
                    out.static_entities.insert(entity);
                    continue;
                }
                for name in chunk.timelines().keys() {
                    out.timelines.insert(name.as_str().to_owned());
                }
                for descriptor in chunk.component_descriptors() {
                    let key = (entity.clone(), descriptor.component.as_str().to_owned());
                    *out.rows.entry(key.clone()).or_default() += chunk.num_rows();
                    if let Some(col) = chunk.timelines().get(&"step".into()) {
                        out.steps
                            .entry(key)
                            .or_default()
                            .extend_from_slice(col.times_raw());
                    }
                }
            }
        }
    }
    out.manifests = messages.rrd_manifests().expect("manifests decode").len();
    out
}

/// The chunks of the recording store and of the blueprint store of a saved `.rrd`, each in
/// file order.
pub fn chunks(path: &Path) -> (Vec<Chunk>, Vec<Chunk>) {
    let file = std::fs::File::open(path).expect("the recording file exists");
    let mut recording = Vec::new();
    let mut blueprint = Vec::new();
    for msg in DecoderApp::decode_lazy(BufReader::new(file)) {
        if let LogMsg::ArrowMsg(store_id, arrow) = msg.expect("every message decodes") {
            let chunk = Chunk::from_arrow_msg(&arrow).expect("chunk decodes");
            match store_id.kind() {
                StoreKind::Blueprint => blueprint.push(chunk),
                _ => recording.push(chunk),
            }
        }
    }
    (recording, blueprint)
}

/// The first difference between two chunk lists compared in order, if any, as `rerun rrd
/// compare` judges them (Rerun's own `Chunk::ensure_similar`, which ignores row and chunk ids and
/// the recording's start time), and `sim_time` equal too.
pub fn difference(a: &[Chunk], b: &[Chunk]) -> Option<String> {
    if a.len() != b.len() {
        return Some(format!("{} chunks vs {}", a.len(), b.len()));
    }
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        if let Err(err) = Chunk::ensure_similar(x, y) {
            return Some(format!("chunk {i} ({}): {err:#}", x.entity_path()));
        }
        // `ensure_similar` leaves out `sim_time` (it allows small differences); ours must be
        // equal too.
        let times = |c: &Chunk| {
            c.timelines()
                .get(&"sim_time".into())
                .map(|t| t.times_raw().to_vec())
        };
        if times(x) != times(y) {
            return Some(format!("chunk {i} ({}): sim_time differs", x.entity_path()));
        }
    }
    None
}
