//! Chunks built on the recorder thread, so that a recording does not depend on thread timing.
//!
//! Rerun orders the chunks of a recording by their ids, which are time-based and made by the
//! thread that creates a chunk. Rows logged with `RecordingStream::log` become chunks on
//! Rerun's batcher thread, at a moment that depends on scheduling, while `send_columns` makes
//! its chunk on the calling thread at once; mixing the two interleaves differently from run to
//! run. The recorder therefore builds every chunk itself, in program order: static data one
//! chunk per entity ([`send_static`]), snapshot rows and events collected per entity in a
//! [`RowBlock`] and sent in blocks (the snapshot rows in columns, with `send_columns`), the time
//! series with `send_columns` ([`super::series`]). Rerun's batcher only passes the chunks on.

use std::collections::HashMap;

use rerun::datatypes::Mat3x3;
use rerun::external::re_chunk_store::external::re_chunk::ChunkBuilder;
use rerun::log::{Chunk, RowId};
use rerun::{
    AsComponents, EntityPath, LineStrips3D, RecordingStream, RotationAxisAngle,
    SerializedComponentColumn, TimeCell, TimeColumn, TimePoint, Transform3D,
};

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

/// The time of a frame on the three timelines of the contract, as stored (`step`, `sim_time`
/// in nanoseconds, `position` in millimetres).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct FrameTime {
    step: i64,
    nanos: i64,
    position: i64,
}

impl FrameTime {
    /// The time of the frame at `step`, simulated `time` [s] and `position` [m].
    pub(crate) fn of(step: u64, time: f64, position: f64) -> Self {
        Self {
            step: i64::try_from(step).unwrap_or(i64::MAX),
            nanos: sim_time_nanos(time),
            position: position_mm(position),
        }
    }

    /// As a time point, for a row.
    fn time_point(self) -> TimePoint {
        TimePoint::from([
            (paths::STEP, TimeCell::from_sequence(self.step)),
            (paths::SIM_TIME, TimeCell::from_duration_nanos(self.nanos)),
            (paths::POSITION, TimeCell::from_sequence(self.position)),
        ])
    }
}

/// The pose of a rigid body at a snapshot: the components that the `Transform3D` constructor
/// named in each variant gives one row in Rerun 0.36.3. Its `Transform3D::new()` leaves every
/// field out (none is cleared), so a row holds the translation and, per variant, the axis–angle
/// rotation or the 3×3 matrix, each one instance; nothing else.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Pose {
    /// `Transform3D::from_translation`.
    Translation([f32; 3]),
    /// `Transform3D::from_translation_rotation` with an axis–angle rotation.
    TranslationRotation([f32; 3], RotationAxisAngle),
    /// `Transform3D::from_translation_mat3x3`.
    TranslationMat3x3([f32; 3], Mat3x3),
}

impl Pose {
    /// The archetype of one row, as the constructor of the variant makes it.
    #[cfg(test)]
    fn archetype(self) -> Transform3D {
        match self {
            Self::Translation(t) => Transform3D::from_translation(t),
            Self::TranslationRotation(t, r) => Transform3D::from_translation_rotation(t, r),
            Self::TranslationMat3x3(t, m) => Transform3D::from_translation_mat3x3(t, m),
        }
    }
}

/// The line strips of one row: `LineStrips3D::new(strips)` with, if given, one radius, colour
/// and class id per strip (`with_radii`, `with_colors`, `with_class_ids`).
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct Strips {
    pub(crate) strips: Vec<Vec<[f32; 3]>>,
    pub(crate) radii: Option<Vec<f32>>,
    pub(crate) colours: Option<Vec<[u8; 3]>>,
    pub(crate) class_ids: Option<Vec<u16>>,
}

impl Strips {
    /// Strips without radii, colours or class ids (those are static).
    pub(crate) fn shapes(strips: Vec<Vec<[f32; 3]>>) -> Self {
        Self {
            strips,
            ..Self::default()
        }
    }

    /// The archetype of one row.
    #[cfg(test)]
    fn archetype(self) -> LineStrips3D {
        let mut a = LineStrips3D::new(self.strips);
        if let Some(r) = self.radii {
            a = a.with_radii(r);
        }
        if let Some(c) = self.colours {
            a = a.with_colors(c);
        }
        if let Some(k) = self.class_ids {
            a = a.with_class_ids(k);
        }
        a
    }

    /// Which optional components the row has.
    fn layout(&self) -> [bool; 3] {
        [
            self.radii.is_some(),
            self.colours.is_some(),
            self.class_ids.is_some(),
        ]
    }
}

/// Rows of one entity kept typed until the block is sent, then serialised once per component
/// (`send_columns`); every row has the same components.
#[derive(Debug)]
enum Columns {
    Poses {
        /// The variant of every row (`std::mem::discriminant` of its [`Pose`]).
        layout: std::mem::Discriminant<Pose>,
        translations: Vec<[f32; 3]>,
        rotations: Vec<RotationAxisAngle>,
        matrices: Vec<Mat3x3>,
    },
    Strips {
        layout: [bool; 3],
        /// Instances per row of the strips, radii, colours and class ids.
        lengths: [Vec<usize>; 4],
        strips: Vec<Vec<[f32; 3]>>,
        radii: Vec<f32>,
        colours: Vec<[u8; 3]>,
        class_ids: Vec<u16>,
    },
}

/// A run of rows of one entity that go into one chunk.
enum Pending {
    /// Typed rows with their times on the three timelines.
    Columns {
        steps: Vec<i64>,
        nanos: Vec<i64>,
        positions: Vec<i64>,
        columns: Columns,
    },
    /// Rows of any archetype (the events), serialised as they come: they are rare.
    Rows(ChunkBuilder),
}

impl Pending {
    fn columns(time: FrameTime, columns: Columns) -> Self {
        Self::Columns {
            steps: vec![time.step],
            nanos: vec![time.nanos],
            positions: vec![time.position],
            columns,
        }
    }

    fn push_time(&mut self, time: FrameTime) {
        if let Self::Columns {
            steps,
            nanos,
            positions,
            ..
        } = self
        {
            steps.push(time.step);
            nanos.push(time.nanos);
            positions.push(time.position);
        }
    }

    /// Sends the rows as one chunk of `entity`.
    fn send(self, rec: &RecordingStream, entity: &EntityPath) -> Result<(), RecordingError> {
        let (steps, nanos, positions, columns) = match self {
            Self::Rows(b) => {
                rec.send_chunk(b.build()?);
                return Ok(());
            }
            Self::Columns {
                steps,
                nanos,
                positions,
                columns,
            } => (steps, nanos, positions, columns),
        };
        let times = [
            TimeColumn::new_sequence(paths::STEP, steps),
            TimeColumn::new_duration_nanos(paths::SIM_TIME, nanos),
            TimeColumn::new_sequence(paths::POSITION, positions),
        ];
        let columns: Vec<SerializedComponentColumn> = match columns {
            Columns::Poses {
                translations,
                rotations,
                matrices,
                ..
            } => {
                let mut t = Transform3D::new().with_many_translation(translations);
                if !rotations.is_empty() {
                    t = t.with_many_rotation_axis_angle(rotations);
                }
                if !matrices.is_empty() {
                    t = t.with_many_mat3x3(matrices);
                }
                t.columns_of_unit_batches()?.collect()
            }
            Columns::Strips {
                layout,
                lengths: [l_strips, l_radii, l_colours, l_class_ids],
                strips,
                radii,
                colours,
                class_ids,
            } => {
                // Each component partitioned by its own instance counts; those left out of the
                // rows (`layout`) are left out of the chunk.
                let mut out: Vec<_> = LineStrips3D::new(strips).columns(l_strips)?.collect();
                if layout[0] {
                    out.extend(
                        LineStrips3D::update_fields()
                            .with_radii(radii)
                            .columns(l_radii)?,
                    );
                }
                if layout[1] {
                    out.extend(
                        LineStrips3D::update_fields()
                            .with_colors(colours)
                            .columns(l_colours)?,
                    );
                }
                if layout[2] {
                    out.extend(
                        LineStrips3D::update_fields()
                            .with_class_ids(class_ids)
                            .columns(l_class_ids)?,
                    );
                }
                out
            }
        };
        rec.send_columns(entity.clone(), times, columns)?;
        Ok(())
    }
}

/// Temporal rows collected per entity and sent as one chunk per entity, in the order in which
/// the entities first appeared (an entity whose rows change components within a block, e.g. a
/// pose variant, gets one chunk per run of rows with the same components).
///
/// The snapshot rows ([`Self::push_pose`], [`Self::push_strips`]) are kept typed and sent with
/// `send_columns`: serialising each of the ~60 rows of a snapshot on its own (a `ChunkBuilder`
/// row with its arrow arrays, fields and allocations) cost more than the rest of the recorder.
#[derive(Default)]
pub(crate) struct RowBlock {
    index: HashMap<String, usize>,
    entities: Vec<(EntityPath, Vec<Pending>)>,
    /// Send the snapshot rows too row by row, each through its archetype (as they were sent
    /// before the columns), to check that both give the same content.
    #[cfg(test)]
    rows: bool,
}

impl RowBlock {
    /// A block that sends the snapshot rows through their archetypes, row by row.
    #[cfg(test)]
    pub(crate) fn rows() -> Self {
        Self {
            rows: true,
            ..Self::default()
        }
    }

    /// The index of `path` in `entities`, a new entity at the end.
    fn entity(&mut self, path: &str) -> usize {
        match self.index.get(path) {
            Some(&i) => i,
            None => {
                self.index.insert(path.to_owned(), self.entities.len());
                self.entities.push((EntityPath::from(path), Vec::new()));
                self.entities.len() - 1
            }
        }
    }

    /// The typed rows of `path`'s last pending chunk with `time` added, if that chunk `fits`
    /// (the same kind of columns and layout); else a new chunk of `empty()` columns at `time`.
    fn columns_for(
        &mut self,
        path: &str,
        time: FrameTime,
        fits: impl Fn(&Columns) -> bool,
        empty: impl FnOnce() -> Columns,
    ) -> &mut Columns {
        let i = self.entity(path);
        let chunks = &mut self.entities[i].1;
        let fits = matches!(chunks.last(), Some(Pending::Columns { columns, .. }) if fits(columns));
        match chunks.last_mut() {
            Some(last) if fits => last.push_time(time),
            _ => chunks.push(Pending::columns(time, empty())),
        }
        match chunks.last_mut() {
            Some(Pending::Columns { columns, .. }) => columns,
            _ => unreachable!("the last pending chunk of the entity holds columns"),
        }
    }

    /// Adds one row of `archetype` at `time` to the chunk of `path`.
    pub(crate) fn push(&mut self, path: &str, time: FrameTime, archetype: &dyn AsComponents) {
        let i = self.entity(path);
        let (entity, chunks) = &mut self.entities[i];
        let builder = match chunks.pop() {
            Some(Pending::Rows(b)) => b,
            other => {
                chunks.extend(other);
                Chunk::builder(entity.clone())
            }
        };
        chunks.push(Pending::Rows(builder.with_serialized_batches(
            RowId::new(),
            time.time_point(),
            archetype.as_serialized_batches(),
        )));
    }

    /// Adds the pose `pose` at `time` to the chunk of `path` (a `Transform3D` row).
    pub(crate) fn push_pose(&mut self, path: &str, time: FrameTime, pose: Pose) {
        #[cfg(test)]
        if self.rows {
            return self.push(path, time, &pose.archetype());
        }
        let layout = std::mem::discriminant(&pose);
        let columns = self.columns_for(
            path,
            time,
            |c| matches!(c, Columns::Poses { layout: l, .. } if *l == layout),
            || Columns::Poses {
                layout,
                translations: Vec::new(),
                rotations: Vec::new(),
                matrices: Vec::new(),
            },
        );
        if let Columns::Poses {
            translations,
            rotations,
            matrices,
            ..
        } = columns
        {
            match pose {
                Pose::Translation(t) => translations.push(t),
                Pose::TranslationRotation(t, r) => {
                    translations.push(t);
                    rotations.push(r);
                }
                Pose::TranslationMat3x3(t, m) => {
                    translations.push(t);
                    matrices.push(m);
                }
            }
        }
    }

    /// Adds the line strips `strips` at `time` to the chunk of `path` (a `LineStrips3D` row).
    pub(crate) fn push_strips(&mut self, path: &str, time: FrameTime, strips: Strips) {
        #[cfg(test)]
        if self.rows {
            return self.push(path, time, &strips.archetype());
        }
        let layout = strips.layout();
        let columns = self.columns_for(
            path,
            time,
            |c| matches!(c, Columns::Strips { layout: l, .. } if *l == layout),
            || Columns::Strips {
                layout,
                lengths: Default::default(),
                strips: Vec::new(),
                radii: Vec::new(),
                colours: Vec::new(),
                class_ids: Vec::new(),
            },
        );
        if let Columns::Strips {
            lengths,
            strips: all,
            radii,
            colours,
            class_ids,
            ..
        } = columns
        {
            lengths[0].push(strips.strips.len());
            all.extend(strips.strips);
            lengths[1].push(strips.radii.as_ref().map_or(0, Vec::len));
            radii.extend(strips.radii.into_iter().flatten());
            lengths[2].push(strips.colours.as_ref().map_or(0, Vec::len));
            colours.extend(strips.colours.into_iter().flatten());
            lengths[3].push(strips.class_ids.as_ref().map_or(0, Vec::len));
            class_ids.extend(strips.class_ids.into_iter().flatten());
        }
    }

    /// Sends one chunk per entity with rows, in the order the entities first appeared.
    pub(crate) fn flush(&mut self, rec: &RecordingStream) -> Result<(), RecordingError> {
        for (entity, pending) in &mut self.entities {
            for p in pending.drain(..) {
                p.send(rec, entity)?;
            }
        }
        Ok(())
    }
}
