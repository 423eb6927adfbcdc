//! Chunks built on the recorder thread, so that a recording does not depend on thread timing.
//!
//! Rerun orders the chunks of a recording by their ids, which are time-based and made by the
//! thread that creates a chunk. Rows logged with `RecordingStream::log` become chunks on
//! Rerun's batcher thread, at a moment that depends on scheduling, while `send_columns` makes
//! its chunk on the calling thread at once; mixing the two interleaves differently from run to
//! run. The recorder therefore builds every chunk itself, in program order: static data one
//! chunk per entity ([`send_static`]), snapshot rows and events collected per entity in a
//! [`RowBlock`] and sent in blocks, the time series with `send_columns`
//! ([`super::series`]). Rerun's batcher only passes the chunks on.

use std::collections::HashMap;

use rerun::external::re_chunk_store::external::re_chunk::ChunkBuilder;
use rerun::log::{Chunk, RowId};
use rerun::{AsComponents, EntityPath, RecordingStream, TimeCell, TimePoint};

use super::series::{position_mm, sim_time_nanos};
use super::{paths, RecordingError};

/// Sends `archetype` as the static data of `path`, one chunk.
pub(crate) fn send_static(
    rec: &RecordingStream,
    path: impl Into<EntityPath>,
    archetype: &dyn AsComponents,
) -> Result<(), RecordingError> {
    let chunk = Chunk::builder(path)
        .with_archetype(RowId::new(), TimePoint::default(), archetype)
        .build()?;
    rec.send_chunk(chunk);
    Ok(())
}

/// Sends the components of all `archetypes` as the static data of `path`, one chunk (e.g. a
/// mesh and the point that carries its label).
pub(crate) fn send_static_all(
    rec: &RecordingStream,
    path: impl Into<EntityPath>,
    archetypes: &[&dyn AsComponents],
) -> Result<(), RecordingError> {
    let batches = archetypes
        .iter()
        .flat_map(|a| a.as_serialized_batches())
        .collect::<Vec<_>>();
    let chunk = Chunk::builder(path)
        .with_serialized_batches(RowId::new(), TimePoint::default(), batches)
        .build()?;
    rec.send_chunk(chunk);
    Ok(())
}

/// Sends `values` as the recording property `name` (static, under `/__properties`), as
/// `RecordingStream::send_property` does.
pub(crate) fn send_property(
    rec: &RecordingStream,
    name: &str,
    values: &dyn AsComponents,
) -> Result<(), RecordingError> {
    send_static(
        rec,
        EntityPath::properties().join(&EntityPath::from(name)),
        values,
    )
}

/// The time point of a frame on the three timelines of the contract.
pub(crate) fn time_point(step: u64, time: f64, position: f64) -> TimePoint {
    TimePoint::from([
        (
            paths::STEP,
            TimeCell::from_sequence(i64::try_from(step).unwrap_or(i64::MAX)),
        ),
        (
            paths::SIM_TIME,
            TimeCell::from_duration_nanos(sim_time_nanos(time)),
        ),
        (
            paths::POSITION,
            TimeCell::from_sequence(position_mm(position)),
        ),
    ])
}

/// Temporal rows collected per entity and sent as one chunk per entity, in the order in which
/// the entities first appeared.
#[derive(Default)]
pub(crate) struct RowBlock {
    index: HashMap<String, usize>,
    entities: Vec<(EntityPath, Option<ChunkBuilder>)>,
}

impl RowBlock {
    /// Adds one row of `archetype` at `time` to the chunk of `path`.
    pub(crate) fn push(&mut self, path: &str, time: &TimePoint, archetype: &dyn AsComponents) {
        self.push_all(path, time, &[archetype]);
    }

    /// Adds one row with the components of all `archetypes` at `time` to the chunk of `path`.
    pub(crate) fn push_all(
        &mut self,
        path: &str,
        time: &TimePoint,
        archetypes: &[&dyn AsComponents],
    ) {
        let i = match self.index.get(path) {
            Some(&i) => i,
            None => {
                self.index.insert(path.to_owned(), self.entities.len());
                self.entities.push((EntityPath::from(path), None));
                self.entities.len() - 1
            }
        };
        let (entity, builder) = &mut self.entities[i];
        let b = builder
            .take()
            .unwrap_or_else(|| Chunk::builder(entity.clone()));
        let batches = archetypes
            .iter()
            .flat_map(|a| a.as_serialized_batches())
            .collect::<Vec<_>>();
        *builder = Some(b.with_serialized_batches(RowId::new(), time.clone(), batches));
    }

    /// Sends one chunk per entity with rows, in the order the entities first appeared.
    pub(crate) fn flush(&mut self, rec: &RecordingStream) -> Result<(), RecordingError> {
        for (_, builder) in &mut self.entities {
            if let Some(b) = builder.take() {
                rec.send_chunk(b.build()?);
            }
        }
        Ok(())
    }
}
