//! The 3D scene under `world`: the static geometry (foundation, rigid ground, the shapes of the
//! bodies, bogies, wheelsets and pantograph frames) and, at each snapshot, the rail deflection
//! and the poses of the rigid bodies.
//!
//! Coordinates: x along the track from the section entry, y to the left, z up from the rail
//! top, metres. Dynamic displacements (rail deflection, bounce, pitch) are multiplied by the
//! exaggeration factor of [`RecorderConfig`]; the static geometry is drawn to scale.
//!
//! Every rigid body is one entity with its shape logged once (static, centred on the entity's
//! origin) and a [`rerun::Transform3D`] logged at each snapshot that places it in `world`.

use rerun::{
    Angle, Boxes3D, Cylinders3D, FillMode, LineStrips3D, RecordingStream, RotationAxisAngle,
    Transform3D, ViewCoordinates,
};

use super::paths;
use super::{RecorderConfig, RecordingError};
use crate::simulation::{Scene, Snapshot, UnitPose};

/// Dimensions of the drawn train. The simulation has no such geometry (its vehicles are rigid
/// bodies with masses and inertias); these are plausible values of a Shinkansen car so that the
/// scene reads at a glance. Lengths in metres, heights above the rail top.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainDrawing {
    /// Car-body width; 3.38 m (Shinkansen gauge).
    pub body_width: f64,
    /// Height of the car-body floor (box bottom); 1.2 m.
    pub body_bottom: f64,
    /// Height of the roof (box top, where the pantographs stand); 3.65 m (E5 series).
    pub body_top: f64,
    /// Gap left between the drawn bodies of two adjacent units; 0.6 m.
    pub body_gap: f64,
    /// Bogie frame length, width and height; 3.6 m × 2.6 m × 0.35 m.
    pub bogie_size: [f64; 3],
    /// Height of the bogie-frame centre; 0.75 m.
    pub bogie_centre_height: f64,
    /// Wheel radius; 0.43 m (860 mm wheels).
    pub wheel_radius: f64,
    /// Track gauge; 1.435 m.
    pub gauge: f64,
    /// Height of the pantograph head above the roof, nominal; 1.35 m (contact wire at 5.0 m).
    pub pantograph_height: f64,
}

impl Default for TrainDrawing {
    fn default() -> Self {
        Self {
            body_width: 3.38,
            body_bottom: 1.2,
            body_top: 3.65,
            body_gap: 0.6,
            bogie_size: [3.6, 2.6, 0.35],
            bogie_centre_height: 0.75,
            wheel_radius: 0.43,
            gauge: 1.435,
            pantograph_height: 1.35,
        }
    }
}

impl TrainDrawing {
    fn body_centre_height(&self) -> f64 {
        0.5 * (self.body_bottom + self.body_top)
    }
}

/// Colour of a foundation stiffness `k` on a viridis-like map, logarithmic between `k_min`
/// (dark purple: soft) and `k_max` (yellow: stiff). A degenerate range gives the middle colour.
pub fn stiffness_colour(k: f64, k_min: f64, k_max: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let t = if k_min > 0.0 && k_max > k_min && k > 0.0 {
        ((k / k_min).ln() / (k_max / k_min).ln()).clamp(0.0, 1.0)
    } else {
        0.5
    };
    let s = t * (STOPS.len() - 1) as f64;
    let i = (s.floor() as usize).min(STOPS.len() - 2);
    let f = s - i as f64;
    let mut c = [0u8; 3];
    for (j, cj) in c.iter_mut().enumerate() {
        *cj = (STOPS[i][j] + f * (STOPS[i + 1][j] - STOPS[i][j])).round() as u8;
    }
    c
}

const RAIL_COLOUR: [u8; 3] = [200, 200, 210];
const GROUND_COLOUR: [u8; 3] = [120, 120, 120];
const BODY_COLOUR: [u8; 3] = [230, 235, 240];
const BOGIE_COLOUR: [u8; 3] = [70, 90, 110];
const WHEEL_COLOUR: [u8; 3] = [45, 45, 50];
const PANTOGRAPH_COLOUR: [u8; 3] = [255, 140, 0];

fn p3(x: f64, y: f64, z: f64) -> [f32; 3] {
    [x as f32, y as f32, z as f32]
}

fn pitch_rotation(angle: f64) -> RotationAxisAngle {
    RotationAxisAngle::new([0.0, 1.0, 0.0], Angle::from_radians(angle as f32))
}

/// Logs the static part of the scene: view coordinates, foundation, rigid ground and the shapes
/// of all bodies.
pub(crate) fn log_static_scene(
    rec: &RecordingStream,
    scene: &Scene,
    config: &RecorderConfig,
) -> Result<(), RecordingError> {
    let d = &config.drawing;
    rec.log_static(paths::WORLD, &ViewCoordinates::RIGHT_HAND_Z_UP())?;

    // Foundation: one slab per segment on each side of the rail (the rail itself stays visible
    // when its exaggerated deflection takes it below the ground), coloured by stiffness.
    let (k_min, k_max) = scene
        .segments
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), s| {
            (lo.min(s.stiffness), hi.max(s.stiffness))
        });
    let mut centres = Vec::new();
    let mut half_sizes = Vec::new();
    let mut colours = Vec::new();
    let mut labels = Vec::new();
    let side_offset = 0.5 * d.gauge + 1.2;
    for (i, seg) in scene.segments.iter().enumerate() {
        let end = scene
            .segments
            .get(i + 1)
            .map_or(scene.track_length, |next| next.start);
        let colour = stiffness_colour(seg.stiffness, k_min, k_max);
        for side in [1.0, -1.0] {
            centres.push(p3(0.5 * (seg.start + end), side * side_offset, -0.1));
            half_sizes.push(p3(0.5 * (end - seg.start), 0.8, 0.1));
            colours.push(colour);
            labels.push(if side > 0.0 {
                format!(
                    "k_f = {} N/m², c_f = {} N·s/m²",
                    super::text::format_number(seg.stiffness),
                    super::text::format_number(seg.damping)
                )
            } else {
                String::new()
            });
        }
    }
    if !centres.is_empty() {
        rec.log_static(
            paths::FOUNDATION,
            &Boxes3D::from_centers_and_half_sizes(centres, half_sizes)
                .with_colors(colours)
                .with_labels(labels)
                .with_fill_mode(FillMode::Solid),
        )?;
    }

    // Rigid ground before and after the section, long enough for the whole train.
    let approach = scene.units as f64 * scene.car_length + 20.0;
    rec.log_static(
        paths::RIGID_GROUND,
        &LineStrips3D::new([
            vec![p3(-approach, 0.0, 0.0), p3(0.0, 0.0, 0.0)],
            vec![
                p3(scene.track_length, 0.0, 0.0),
                p3(scene.track_length + approach, 0.0, 0.0),
            ],
        ])
        .with_radii([0.04])
        .with_colors([GROUND_COLOUR]),
    )?;

    // Shapes of the rigid bodies, centred on their entity origins.
    let body_half = p3(
        0.5 * (scene.car_length - d.body_gap).max(1.0),
        0.5 * d.body_width,
        0.5 * (d.body_top - d.body_bottom),
    );
    let bogie_half = p3(
        0.5 * d.bogie_size[0],
        0.5 * d.bogie_size[1],
        0.5 * d.bogie_size[2],
    );
    let wheel_y = 0.5 * d.gauge + 0.07;
    let axle_rotation = RotationAxisAngle::new([1.0, 0.0, 0.0], Angle::from_degrees(90.0));
    let wheelset = Cylinders3D::from_lengths_and_radii(
        [0.135_f32, 0.135, (d.gauge + 0.3) as f32],
        [d.wheel_radius as f32, d.wheel_radius as f32, 0.08],
    )
    .with_centers([
        p3(0.0, wheel_y, 0.0),
        p3(0.0, -wheel_y, 0.0),
        p3(0.0, 0.0, 0.0),
    ])
    .with_rotation_axis_angles([axle_rotation; 3])
    .with_colors([WHEEL_COLOUR])
    .with_fill_mode(FillMode::Solid);
    for u in 0..scene.units {
        rec.log_static(
            paths::body(u),
            &Boxes3D::from_half_sizes([body_half])
                .with_colors([BODY_COLOUR])
                .with_labels([format!("unit {}", u + 1)])
                .with_fill_mode(FillMode::Solid),
        )?;
        for b in 0..2 {
            rec.log_static(
                paths::bogie(u, b),
                &Boxes3D::from_half_sizes([bogie_half])
                    .with_colors([BOGIE_COLOUR])
                    .with_fill_mode(FillMode::Solid),
            )?;
        }
        for w in 0..4 {
            rec.log_static(paths::wheelset(u, w), &wheelset)?;
        }
    }

    // Pantograph frames: base plate on the roof, lower and upper arm up to the nominal head.
    let h = d.pantograph_height;
    let frame = LineStrips3D::new([
        vec![
            p3(-0.8, -0.6, 0.0),
            p3(0.8, -0.6, 0.0),
            p3(0.8, 0.6, 0.0),
            p3(-0.8, 0.6, 0.0),
            p3(-0.8, -0.6, 0.0),
        ],
        vec![
            p3(-0.6, 0.0, 0.05),
            p3(0.7, 0.0, 0.55 * h),
            p3(-0.1, 0.0, h),
        ],
    ])
    .with_radii([0.03])
    .with_colors([PANTOGRAPH_COLOUR]);
    for p in 0..scene.pantographs.len() {
        rec.log_static(paths::pantograph_frame(p), &frame)?;
    }
    Ok(())
}

/// Logs one snapshot (the stream's time must be set by the caller): the rail and the poses of
/// all bodies and pantograph frames.
pub(crate) fn log_snapshot(
    rec: &RecordingStream,
    scene: &Scene,
    config: &RecorderConfig,
    step: u64,
    snapshot: &Snapshot,
) -> Result<(), RecordingError> {
    let f = config.exaggeration;
    let d = &config.drawing;
    if snapshot.rail_deflection.len() != scene.rail_x.len() {
        return Err(RecordingError::SnapshotLayout {
            step,
            what: format!(
                "{} rail deflections for {} rail nodes",
                snapshot.rail_deflection.len(),
                scene.rail_x.len()
            ),
        });
    }
    if snapshot.units.len() > scene.units {
        return Err(RecordingError::SnapshotLayout {
            step,
            what: format!(
                "{} unit poses for {} units",
                snapshot.units.len(),
                scene.units
            ),
        });
    }

    let rail: Vec<[f32; 3]> = scene
        .rail_x
        .iter()
        .zip(&snapshot.rail_deflection)
        .map(|(&x, &w)| p3(x, 0.0, -w * f))
        .collect();
    rec.log(
        paths::RAIL,
        &LineStrips3D::new([rail])
            .with_radii([0.05])
            .with_colors([RAIL_COLOUR])
            .with_labels([format!(
                "rail (deflection ×{})",
                super::text::format_number(f)
            )]),
    )?;

    for (u, pose) in snapshot.units.iter().enumerate() {
        log_unit_pose(rec, scene, d, f, u, pose)?;
    }

    for (p, pantograph) in scene.pantographs.iter().enumerate() {
        let Some(pose) = snapshot.units.get(pantograph.unit) else {
            continue;
        };
        let theta = pose.body_pitch * f;
        let (dx, dz) = (
            pantograph.offset_from_body_centre,
            0.5 * (d.body_top - d.body_bottom),
        );
        let x = pose.x + dx * theta.cos() + dz * theta.sin();
        let z = d.body_centre_height() + pose.body_bounce * f - dx * theta.sin() + dz * theta.cos();
        rec.log(
            paths::pantograph_frame(p),
            &Transform3D::from_translation_rotation(p3(x, 0.0, z), pitch_rotation(theta)),
        )?;
    }
    Ok(())
}

fn log_unit_pose(
    rec: &RecordingStream,
    scene: &Scene,
    d: &TrainDrawing,
    f: f64,
    u: usize,
    pose: &UnitPose,
) -> Result<(), RecordingError> {
    rec.log(
        paths::body(u),
        &Transform3D::from_translation_rotation(
            p3(pose.x, 0.0, d.body_centre_height() + pose.body_bounce * f),
            pitch_rotation(pose.body_pitch * f),
        ),
    )?;
    for b in 0..2 {
        let sign = if b == 0 { 1.0 } else { -1.0 };
        let x = pose.x + sign * scene.bogie_half_spacing;
        rec.log(
            paths::bogie(u, b),
            &Transform3D::from_translation_rotation(
                p3(x, 0.0, d.bogie_centre_height + pose.bogie_bounce[b] * f),
                pitch_rotation(pose.bogie_pitch[b] * f),
            ),
        )?;
        for k in 0..2 {
            let w = 2 * b + k;
            let wheel_sign = if k == 0 { 1.0 } else { -1.0 };
            let xw = x + wheel_sign * scene.half_wheelbase;
            rec.log(
                paths::wheelset(u, w),
                &Transform3D::from_translation(p3(
                    xw,
                    0.0,
                    d.wheel_radius + pose.wheelset_bounce[w] * f,
                )),
            )?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stiffness_colour_spans_soft_to_stiff() {
        assert_eq!(stiffness_colour(1.0, 1.0, 100.0), [68, 1, 84]);
        assert_eq!(stiffness_colour(100.0, 1.0, 100.0), [253, 231, 37]);
        // log scale: 10 is half-way, the middle stop.
        assert_eq!(stiffness_colour(10.0, 1.0, 100.0), [33, 145, 140]);
        // out of range clamps.
        assert_eq!(stiffness_colour(1e9, 1.0, 100.0), [253, 231, 37]);
    }

    #[test]
    fn uniform_foundation_gets_the_middle_colour() {
        assert_eq!(stiffness_colour(1.1e8, 1.1e8, 1.1e8), [33, 145, 140]);
    }
}
