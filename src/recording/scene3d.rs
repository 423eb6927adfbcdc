//! The 3D scene under `world`: the static geometry (foundation, rigid ground, the shapes of the
//! bodies, bogies, wheelsets and pantograph frames; with subsystem (A) the masts and the
//! collector heads) and, at each snapshot, the rail deflection and the poses of the rigid
//! bodies; with (A) also both wires, the droppers, the heads at the contact points and the
//! pantograph frames reaching up to them.
//!
//! The catenary's dynamic displacements (wire motion, head and frame motion) are exaggerated
//! by [`RecorderConfig::catenary_exaggeration`] (default ×10), those of the track and train by
//! [`RecorderConfig::exaggeration`] (default ×100).
//!
//! Coordinates: x along the track from the section entry, y to the left, z up from the rail
//! top, metres. Dynamic displacements (rail deflection, bounce, pitch) are multiplied by the
//! exaggeration factor of [`RecorderConfig`]; the static geometry is drawn to scale.
//!
//! Every rigid body is one entity with its mesh logged once (static, an [`rerun::Asset3D`] of
//! [`super::assets`], centred on the entity's origin) and a [`rerun::Transform3D`] logged at
//! each snapshot that places it in `world`. The foundation is drawn in muted colours, with a
//! label at each stiffness step (`world/track/foundation_steps`).

use rerun::{
    Angle, Asset3D, Boxes3D, FillMode, LineStrips3D, MediaType, Points3D, RecordingStream,
    RotationAxisAngle, ViewCoordinates,
};

use super::assets::{self, Asset, AssetGeometry, FRAME_TOP_X, HEAD_SIZE};
use super::chunks::{send_static, send_static_all, FrameTime, Pose, RowBlock, Strips};
use super::paths;
use super::{RecorderConfig, RecordingError};
use crate::simulation::{
    CatenarySnapshot, Frame, PantographState, Scene, SceneCatenary, Snapshot, UnitPose,
};

/// Dimensions of the drawn train. The simulation has no such geometry (its vehicles are rigid
/// bodies with masses and inertias); these are plausible values of a Shinkansen car so that the
/// scene reads at a glance. Lengths in metres, heights above the rail top. The meshes of
/// [`super::assets`] take these and the vehicle's car length and wheelbase.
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
    /// Length of the leading body's nose, from where its roof starts to come down to the tip;
    /// 5.0 m.
    pub nose_length: f64,
    /// How far the leading body's nose reaches ahead of the front of the other bodies; 2.5 m
    /// (the leading cars of a Shinkansen are longer than the others; the nose then starts
    /// 9.7 m ahead of the body centre, ahead of the default pantograph's base frame over the
    /// leading bogie, 8.75 ± 0.8 m).
    pub nose_extension: f64,
    /// Bogie frame width (over the side frames); 2.6 m.
    pub bogie_width: f64,
    /// Bogie frame height; 0.35 m.
    pub bogie_height: f64,
    /// Bogie frame beyond the wheel rims at each end; 0.12 m (3.6 m frames on the 2.5 m
    /// wheelbase).
    pub bogie_end: f64,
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
            nose_length: 5.0,
            nose_extension: 2.5,
            bogie_width: 2.6,
            bogie_height: 0.35,
            bogie_end: 0.12,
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

/// Colour of a foundation stiffness `k` on a muted map, logarithmic between `k_min` (ochre:
/// soft ground) and `k_max` (slate grey: stiff), neither bright nor saturated, so that the
/// step shows without drawing the eye from the train. A degenerate range gives the middle
/// colour.
pub fn stiffness_colour(k: f64, k_min: f64, k_max: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 2] = [SOFT_GROUND_COLOUR, STIFF_GROUND_COLOUR];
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

/// Colour of the softest foundation segment (sRGB).
const SOFT_GROUND_COLOUR: [f64; 3] = [156.0, 122.0, 82.0];
/// Colour of the stiffest foundation segment (sRGB).
const STIFF_GROUND_COLOUR: [f64; 3] = [96.0, 106.0, 118.0];
/// Colour of the stiffness step's marker and label.
const STEP_COLOUR: [u8; 3] = [215, 215, 200];
const RAIL_COLOUR: [u8; 3] = [200, 200, 210];
const GROUND_COLOUR: [u8; 3] = [120, 120, 120];
const BODY_LABEL_COLOUR: [u8; 3] = [230, 235, 240];
const HEAD_LABEL_COLOUR: [u8; 3] = [255, 80, 40];
const MESSENGER_COLOUR: [u8; 3] = [140, 160, 220];
const CONTACT_WIRE_COLOUR: [u8; 3] = [0, 215, 255];

/// Drawn height of the contact wire's registration level above the rail top [m] (drawing
/// only: the physics of (A) works with heights from that level and displacements from the
/// static equilibrium).
pub const CONTACT_WIRE_HEIGHT: f64 = 5.0;
const DROPPER_COLOUR: [u8; 3] = [190, 190, 190];
const SLACK_DROPPER_COLOUR: [u8; 3] = [230, 30, 30];
const MAST_COLOUR: [u8; 3] = [110, 110, 120];

/// Class id of a taut dropper in `world/catenary/droppers`.
pub const DROPPER_TAUT: u16 = 0;
/// Class id of a slack dropper in `world/catenary/droppers` (drawn red and thicker).
pub const DROPPER_SLACK: u16 = 1;

/// Lateral position of the drawn masts (to the left of the track, y > 0, the side away from
/// the default camera) [m].
const MAST_Y: f64 = 3.5;

fn p3(x: f64, y: f64, z: f64) -> [f32; 3] {
    [x as f32, y as f32, z as f32]
}

fn pitch_rotation(angle: f64) -> RotationAxisAngle {
    RotationAxisAngle::new([0.0, 1.0, 0.0], Angle::from_radians(angle as f32))
}

/// Logs the static part of the scene: view coordinates, foundation and its steps, rigid ground
/// and the meshes of all bodies and pantographs ([`super::assets`]: the embedded files of
/// `assets/` for the default vehicle, else generated for the scene's).
pub(crate) fn log_static_scene(
    rec: &RecordingStream,
    scene: &Scene,
    config: &RecorderConfig,
) -> Result<(), RecordingError> {
    let d = &config.drawing;
    send_static(rec, paths::WORLD, &ViewCoordinates::RIGHT_HAND_Z_UP())?;

    // Foundation: one slab per segment on each side of the rail (the rail itself stays visible
    // when its exaggerated deflection takes it below the ground), in muted colours by
    // stiffness, each segment's values on its far slab; a marker and a label at each step.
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
            centres.push(p3(0.5 * (seg.start + end), side * side_offset, -0.05));
            half_sizes.push(p3(0.5 * (end - seg.start), 0.8, 0.05));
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
        send_static(
            rec,
            paths::FOUNDATION,
            &Boxes3D::from_centers_and_half_sizes(centres, half_sizes)
                .with_colors(colours)
                .with_labels(labels)
                .with_fill_mode(FillMode::Solid),
        )?;
    }
    log_foundation_steps(rec, scene, side_offset + 0.8)?;

    // The rail's style (its shape comes with every snapshot), or with subsystem (B) off the
    // rail itself, undeflected.
    let rail_style = LineStrips3D::update_fields()
        .with_radii([0.05])
        .with_colors([RAIL_COLOUR])
        .with_labels([format!(
            "rail (deflection ×{})",
            super::text::format_number(config.exaggeration)
        )]);
    if scene.track_dynamics {
        send_static(rec, paths::RAIL, &rail_style)?;
    } else {
        let flat = vec![0.0; scene.rail_x.len()];
        send_static(
            rec,
            paths::RAIL,
            &rail_style.with_strips([rail_strip(scene, &flat, config.exaggeration)]),
        )?;
    }

    // Rigid ground before and after the section, long enough for the whole train.
    let approach = scene.units as f64 * scene.car_length + 20.0;
    send_static(
        rec,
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

    // The meshes of the rigid bodies (assets/), centred on their entity origins, each logged
    // once; the bodies' and heads' labels on an invisible point at the origin (a mesh has
    // none).
    let geometry = AssetGeometry::of(scene, d);
    let asset = |a: Asset| {
        Asset3D::from_file_contents(
            assets::bytes(a, &geometry).into_owned(),
            Some(MediaType::glb()),
        )
    };
    let (body, leading, bogie, wheelset) = (
        asset(Asset::CarBody),
        asset(Asset::CarBodyLeading),
        asset(Asset::Bogie),
        asset(Asset::Wheelset),
    );
    for u in 0..scene.units {
        let label = label_point(format!("unit {}", u + 1), BODY_LABEL_COLOUR);
        let shape = if u == 0 { &leading } else { &body };
        send_static_all(rec, paths::body(u), &[shape, &label])?;
        for b in 0..2 {
            send_static(rec, paths::bogie(u, b), &bogie)?;
        }
        for w in 0..4 {
            send_static(rec, paths::wheelset(u, w), &wheelset)?;
        }
    }

    // Pantograph frames: the mesh at nominal height; with (A) each snapshot's pose stretches
    // it up to the head.
    let frame = asset(Asset::PantographFrame);
    for p in 0..scene.pantographs.len() {
        send_static(rec, paths::pantograph_frame(p), &frame)?;
    }
    if let Some(c) = &scene.catenary {
        log_static_catenary(rec, scene, c, config, &asset(Asset::PantographHead))?;
        log_evaluation_window(rec, c)?;
    }
    Ok(())
}

/// A point at the entity's origin, too small to see, that carries `label` (meshes have no
/// labels).
fn label_point(label: String, colour: [u8; 3]) -> Points3D {
    Points3D::new([[0.0_f32; 3]])
        .with_radii([0.001])
        .with_colors([colour])
        .with_labels([label])
}

/// The label text of the stiffness step from `before` to `after` at `x` along the track.
pub fn step_label(x: f64, before: f64, after: f64) -> String {
    let n = super::text::format_number;
    let change = if after < before {
        format!("softer ÷{}", n(before / after))
    } else {
        format!("stiffer ×{}", n(after / before))
    };
    format!(
        "stiffness step at {} m: k_f {} → {} N/m² ({change})",
        n(x),
        n(before),
        n(after)
    )
}

/// `world/track/foundation_steps` (static, none on a uniform foundation): at each change of
/// the foundation's stiffness a line across both slabs (out to `half_width` from the rail)
/// and a post on the camera's side (y < 0) carrying [`step_label`].
fn log_foundation_steps(
    rec: &RecordingStream,
    scene: &Scene,
    half_width: f64,
) -> Result<(), RecordingError> {
    let mut strips = Vec::new();
    let mut labels = Vec::new();
    for pair in scene.segments.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        if a.stiffness == b.stiffness {
            continue;
        }
        let x = b.start;
        strips.push(vec![p3(x, -half_width, 0.01), p3(x, half_width, 0.01)]);
        labels.push(String::new());
        strips.push(vec![p3(x, -half_width, 0.0), p3(x, -half_width, 1.6)]);
        labels.push(step_label(x, a.stiffness, b.stiffness));
    }
    if strips.is_empty() {
        return Ok(());
    }
    send_static(
        rec,
        paths::FOUNDATION_STEPS,
        &LineStrips3D::new(strips)
            .with_radii([0.04])
            .with_colors([STEP_COLOUR])
            .with_labels(labels),
    )
}

/// Colour of the evaluation window's posts: the contact force plot's blue.
const WINDOW_COLOUR: [u8; 3] = [90, 160, 230];

/// `world/catenary/evaluation_window` (static): at each end of the evaluation window a post on
/// the far side of the track (y = −3.5 m, opposite the masts) up to the contact wire's height,
/// and a line across the track at the contact wire, labelled "evaluation window from 30 m" and
/// "… to 270 m": where the statistics and the plots' initial ranges start and end.
fn log_evaluation_window(rec: &RecordingStream, c: &SceneCatenary) -> Result<(), RecordingError> {
    let (from, to) = c.evaluation;
    let mut strips = Vec::new();
    let mut labels = Vec::new();
    for (x, label) in [
        (
            from,
            format!(
                "evaluation window from {} m",
                super::text::format_number(from)
            ),
        ),
        (
            to,
            format!("evaluation window to {} m", super::text::format_number(to)),
        ),
    ] {
        strips.push(vec![p3(x, -3.5, 0.0), p3(x, -3.5, CONTACT_WIRE_HEIGHT)]);
        labels.push(label);
        strips.push(vec![
            p3(x, -3.5, CONTACT_WIRE_HEIGHT),
            p3(x, 3.5, CONTACT_WIRE_HEIGHT),
        ]);
        labels.push(String::new());
    }
    send_static(
        rec,
        paths::EVALUATION_WINDOW,
        &LineStrips3D::new(strips)
            .with_radii([0.03])
            .with_colors([WINDOW_COLOUR])
            .with_labels(labels),
    )
}

/// The static part of subsystem (A): the masts with cantilever and steady arm at every
/// support, and the mesh `head` of each collector head.
fn log_static_catenary(
    rec: &RecordingStream,
    scene: &Scene,
    c: &SceneCatenary,
    config: &RecorderConfig,
    head: &Asset3D,
) -> Result<(), RecordingError> {
    // The wires' style; their shapes come with every snapshot.
    let exaggerated = format!(
        "×{}",
        super::text::format_number(config.catenary_exaggeration)
    );
    if !c.sections.is_empty() {
        log_static_line(rec, c, &exaggerated)?;
        for p in 0..scene.pantographs.len() {
            let label = label_point(format!("pantograph {}", p + 1), HEAD_LABEL_COLOUR);
            send_static_all(rec, paths::pantograph_head(p), &[head, &label])?;
        }
        return Ok(());
    }
    send_static(
        rec,
        paths::CONTACT_WIRE,
        &LineStrips3D::update_fields()
            .with_radii([0.025])
            .with_colors([CONTACT_WIRE_COLOUR])
            .with_labels([format!("contact wire (uplift {exaggerated})")]),
    )?;
    send_static(
        rec,
        paths::MESSENGER,
        &LineStrips3D::update_fields()
            .with_radii([0.02])
            .with_colors([MESSENGER_COLOUR])
            .with_labels([format!("messenger (motion {exaggerated})")]),
    )?;
    let top = CONTACT_WIRE_HEIGHT + c.messenger_support_height;
    let wire = CONTACT_WIRE_HEIGHT;
    let mut strips = Vec::new();
    for &x in &c.supports {
        // Mast, cantilever to the messenger, steady arm to the contact wire.
        strips.push(vec![p3(x, MAST_Y, 0.0), p3(x, MAST_Y, top + 0.4)]);
        strips.push(vec![p3(x, MAST_Y, top), p3(x, 0.0, top)]);
        strips.push(vec![p3(x, MAST_Y, wire), p3(x, 0.3, wire)]);
    }
    if !strips.is_empty() {
        let radii: Vec<f32> = (0..strips.len())
            .map(|i| if i % 3 == 0 { 0.12 } else { 0.04 })
            .collect();
        send_static(
            rec,
            paths::SUPPORTS,
            &LineStrips3D::new(strips)
                .with_radii(radii)
                .with_colors([MAST_COLOUR]),
        )?;
    }
    for p in 0..scene.pantographs.len() {
        let label = label_point(format!("pantograph {}", p + 1), HEAD_LABEL_COLOUR);
        send_static_all(rec, paths::pantograph_head(p), &[head, &label])?;
    }
    Ok(())
}

/// Lateral stagger of a line's drawn sections [m]: section s at y = −0.1 m for even s, +0.1 m
/// for odd s, so that the two contact wires of an overlap (consecutive sections) are drawn
/// side by side, 0.2 m apart (a drawing choice: the model has no lateral positions).
pub const LINE_STAGGER: f64 = 0.1;

/// The lateral position of a line's section `s` in the drawing ([`LINE_STAGGER`]).
pub fn section_y(s: usize) -> f64 {
    if s.is_multiple_of(2) {
        -LINE_STAGGER
    } else {
        LINE_STAGGER
    }
}

/// The contact wire's colour of a line's section `s`: the cyan of the one-section drawing for
/// even s, a deeper blue for odd s (both wires of an overlap tell apart).
fn section_contact_colour(s: usize) -> [u8; 3] {
    if s.is_multiple_of(2) {
        CONTACT_WIRE_COLOUR
    } else {
        [40, 140, 255]
    }
}

/// How much a span of a line's section must have moved since it was last drawn to be drawn
/// again [m of wire displacement]: 0.5 mm, 5 mm in the drawing at the default ×10, a tenth of
/// the contact wire's drawn radius. A span closer than that to its last drawing, or not
/// stepped at all, is left as drawn.
pub const SPAN_MOVE_TOLERANCE: f64 = 5e-4;

/// The stretch of a line around the pantographs whose spans are drawn at every snapshot they
/// have moved in [m]: from this far behind the last pantograph (its wake)...
pub const LINE_WINDOW_BEHIND: f64 = 120.0;
/// ... to this far ahead of the leading one (the wave running ahead of it).
pub const LINE_WINDOW_AHEAD: f64 = 60.0;
/// Outside that window a moved span is drawn again at most once per this much simulated time
/// [s]: far from the train (and the camera that follows it) the wires' waves are small and
/// seen from afar, and a stepped section moves everywhere, so drawing all of it at the display
/// rate would make the recording grow with the sections' length.
pub const LINE_FAR_EVERY_S: f64 = 1.0;

/// The static part of a line: the style of every span's wires (their shapes come with the
/// snapshots that move them), the masts at every support, and per section the cantilever to
/// its messenger and the steady arm to its contact wire at each of its supports, at the
/// section's stagger and static heights (an overlap's out-running wire raised at its anchor).
fn log_static_line(
    rec: &RecordingStream,
    c: &SceneCatenary,
    exaggerated: &str,
) -> Result<(), RecordingError> {
    use paths::SpanPart;
    let mut strips = Vec::new();
    let mut radii = Vec::new();
    for &x in &c.supports {
        strips.push(vec![p3(x, MAST_Y, 0.0), p3(x, MAST_Y, 0.0)]);
        radii.push(0.12);
    }
    let mut mast_top = vec![0.0_f64; c.supports.len()];
    for (s, sec) in c.sections.iter().enumerate() {
        let y = section_y(s);
        // The first span carries the section's labels; every span's rows carry their own
        // radius and colour (a static style per span would cost a chunk per entity).
        if sec.support_samples.len() > 1 {
            for (part, what) in [
                (SpanPart::ContactWire, "contact wire (uplift"),
                (SpanPart::Messenger, "messenger (motion"),
            ] {
                send_static(
                    rec,
                    paths::section_span(s, 0, part),
                    &LineStrips3D::update_fields()
                        .with_labels([format!("section {}: {what} {exaggerated})", s + 1)]),
                )?;
            }
        }
        for (&x, &k) in sec.supports.iter().zip(&sec.support_samples) {
            let top = CONTACT_WIRE_HEIGHT + sec.messenger_static[k];
            let wire = CONTACT_WIRE_HEIGHT + sec.contact_static[k];
            strips.push(vec![p3(x, MAST_Y, top), p3(x, y, top)]);
            strips.push(vec![p3(x, MAST_Y, wire), p3(x, y + 0.3, wire)]);
            radii.extend([0.04, 0.04]);
            let m = c.supports.partition_point(|&xs| xs < x - 1e-9);
            if let Some(t) = mast_top.get_mut(m) {
                *t = t.max(top + 0.4);
            }
        }
    }
    for (i, &t) in mast_top.iter().enumerate() {
        strips[i][1][2] = t as f32;
    }
    send_static(
        rec,
        paths::SUPPORTS,
        &LineStrips3D::new(strips)
            .with_radii(radii)
            .with_colors([MAST_COLOUR]),
    )
}

/// What the recorder last drew of each span of a line's sections, to draw a span again only
/// when it has moved ([`SPAN_MOVE_TOLERANCE`]); and the spans' entity paths.
pub(crate) struct LineSpans {
    sections: Vec<SectionSpans>,
}

/// What was drawn of a span: the dynamic displacements of its sample points (contact wire,
/// messenger) and its droppers' states.
#[derive(Clone)]
struct SpanDrawing {
    uplift: Vec<f64>,
    motion: Vec<f64>,
    slack: Vec<bool>,
}

struct SectionSpans {
    /// Per span: the entities of its contact wire, messenger and droppers.
    paths: Vec<[String; 3]>,
    /// Per span: its droppers (indices in the section's order).
    droppers: Vec<std::ops::Range<usize>>,
    /// Per span: the dynamic displacements of its sample points (contact wire, messenger) and
    /// its droppers' states when it was last drawn; `None` before it is drawn.
    drawn: Vec<Option<SpanDrawing>>,
    /// Per span: the simulated time it was last drawn at [s].
    drawn_at: Vec<f64>,
}

impl LineSpans {
    /// The spans of the scene's line (none for one section or without subsystem (A)).
    pub(crate) fn of(scene: &Scene) -> Self {
        let sections = scene.catenary.as_ref().map_or(&[][..], |c| &c.sections);
        Self {
            sections: sections
                .iter()
                .enumerate()
                .map(|(s, sec)| {
                    let spans = sec.support_samples.len().saturating_sub(1);
                    SectionSpans {
                        paths: (0..spans)
                            .map(|j| {
                                paths::SpanPart::ALL.map(|part| paths::section_span(s, j, part))
                            })
                            .collect(),
                        droppers: (0..spans)
                            .map(|j| {
                                let (a, b) = (sec.supports[j], sec.supports[j + 1]);
                                let from = sec.dropper_x.partition_point(|&x| x <= a);
                                let to = sec.dropper_x.partition_point(|&x| x < b);
                                from..to
                            })
                            .collect(),
                        drawn: vec![None; spans],
                        drawn_at: vec![f64::NEG_INFINITY; spans],
                    }
                })
                .collect(),
        }
    }
}

/// A line's sections at a snapshot at time `t` with the pantographs at `heads` along the
/// track: of every section in it, the spans that moved since they were last drawn (all at
/// their first snapshot), those outside the window around the pantographs
/// ([`LINE_WINDOW_BEHIND`], [`LINE_WINDOW_AHEAD`]) at most every [`LINE_FAR_EVERY_S`]; each
/// drawn at its section's stagger ([`section_y`]), with its droppers between the drawn wires.
#[allow(clippy::too_many_arguments)]
fn log_line(
    out: &mut RowBlock,
    time: FrameTime,
    c: &SceneCatenary,
    f: f64,
    (step, t): (u64, f64),
    heads: &[f64],
    snap: &CatenarySnapshot,
    spans: &mut LineSpans,
) -> Result<(), RecordingError> {
    let (lead, last) = heads
        .iter()
        .fold((f64::NEG_INFINITY, f64::INFINITY), |(a, b), &x| {
            (a.max(x), b.min(x))
        });
    let window = (last - LINE_WINDOW_BEHIND, lead + LINE_WINDOW_AHEAD);
    for shape in &snap.sections {
        let (Some(sec), Some(state)) = (
            c.sections.get(shape.section),
            spans.sections.get_mut(shape.section),
        ) else {
            return Err(RecordingError::SnapshotLayout {
                step,
                what: format!(
                    "section {} of a line of {}",
                    shape.section + 1,
                    c.sections.len()
                ),
            });
        };
        let n = sec.sample_x.len();
        if shape.contact_wire.len() != n
            || shape.messenger.len() != n
            || shape.contact_wire_uplift.len() != n
            || shape.droppers.len() != sec.dropper_x.len()
            || shape.slack.len() != sec.dropper_x.len()
        {
            return Err(RecordingError::SnapshotLayout {
                step,
                what: format!(
                    "section {} of {} contact-wire, {} messenger, {} uplift heights, {} droppers \
                     and {} dropper states for {} sample points and {} droppers",
                    shape.section + 1,
                    shape.contact_wire.len(),
                    shape.messenger.len(),
                    shape.contact_wire_uplift.len(),
                    shape.droppers.len(),
                    shape.slack.len(),
                    n,
                    sec.dropper_x.len()
                ),
            });
        }
        let y = section_y(shape.section);
        for j in 0..state.paths.len() {
            let (k0, k1) = (sec.support_samples[j], sec.support_samples[j + 1]);
            let points = k0..k1 + 1;
            let uplift = &shape.contact_wire_uplift[points.clone()];
            let motion: Vec<f64> = shape.messenger[points.clone()]
                .iter()
                .zip(&sec.messenger_static[points.clone()])
                .map(|(z, z0)| z - z0)
                .collect();
            let droppers = state.droppers[j].clone();
            let slack = &shape.slack[droppers.clone()];
            // Every pantograph past the section's end: its last snapshot (its state stays as
            // it is), drawn whole.
            let left = last >= sec.supports[sec.supports.len() - 1];
            let near = sec.supports[j + 1] >= window.0 && sec.supports[j] <= window.1;
            if !near && !left && t - state.drawn_at[j] < LINE_FAR_EVERY_S - 1e-9 {
                continue;
            }
            let moved = match &state.drawn[j] {
                None => true,
                Some(d) => {
                    d.slack[..] != slack[..]
                        || d.uplift
                            .iter()
                            .zip(uplift)
                            .chain(d.motion.iter().zip(&motion))
                            .any(|(a, b)| (a - b).abs() > SPAN_MOVE_TOLERANCE)
                }
            };
            if !moved {
                continue;
            }
            let xs = &sec.sample_x[points.clone()];
            let contact: Vec<f64> = shape.contact_wire[points.clone()]
                .iter()
                .zip(uplift)
                .map(|(z, u)| CONTACT_WIRE_HEIGHT + z + (f - 1.0) * u)
                .collect();
            let messenger: Vec<f64> = sec.messenger_static[points.clone()]
                .iter()
                .zip(&motion)
                .map(|(z0, m)| CONTACT_WIRE_HEIGHT + z0 + f * m)
                .collect();
            let strip = |zs: &[f64]| -> Vec<[f32; 3]> {
                xs.iter().zip(zs).map(|(&x, &z)| p3(x, y, z)).collect()
            };
            let [cw, ms, dr] = &state.paths[j];
            let wire = |z: &[f64], radius: f32, colour: [u8; 3]| Strips {
                strips: vec![strip(z)],
                radii: Some(vec![radius]),
                colours: Some(vec![colour]),
                class_ids: None,
            };
            let colour = section_contact_colour(shape.section);
            out.push_strips(cw, time, wire(&contact, 0.025, colour));
            out.push_strips(ms, time, wire(&messenger, 0.02, MESSENGER_COLOUR));
            if !droppers.is_empty() {
                let mut d = Strips {
                    strips: Vec::with_capacity(droppers.len()),
                    radii: Some(Vec::with_capacity(droppers.len())),
                    colours: Some(Vec::with_capacity(droppers.len())),
                    class_ids: Some(Vec::with_capacity(droppers.len())),
                };
                for (&(x, _, _), &slack) in shape.droppers[droppers.clone()].iter().zip(slack) {
                    let top = interpolate(xs, &messenger, x);
                    let bottom = interpolate(xs, &contact, x);
                    d.strips.push(vec![p3(x, y, top), p3(x, y, bottom)]);
                    push_dropper_style(&mut d, slack);
                }
                out.push_strips(dr, time, d);
            }
            state.drawn[j] = Some(SpanDrawing {
                uplift: uplift.to_vec(),
                motion,
                slack: slack.to_vec(),
            });
            state.drawn_at[j] = t;
        }
    }
    Ok(())
}

/// A dropper's radius, colour and class: taut grey and thin, slack red and thick.
fn push_dropper_style(d: &mut Strips, slack: bool) {
    if let (Some(r), Some(c), Some(k)) = (&mut d.radii, &mut d.colours, &mut d.class_ids) {
        r.push(if slack { 0.05 } else { 0.012 });
        c.push(if slack {
            SLACK_DROPPER_COLOUR
        } else {
            DROPPER_COLOUR
        });
        k.push(if slack { DROPPER_SLACK } else { DROPPER_TAUT });
    }
}

/// Linear interpolation of `values` sampled at the increasing `xs`, clamped at the ends.
fn interpolate(xs: &[f64], values: &[f64], x: f64) -> f64 {
    let n = xs.len().min(values.len());
    if n == 0 {
        return 0.0;
    }
    let i = xs[..n].partition_point(|&xi| xi <= x);
    if i == 0 {
        return values[0];
    }
    if i >= n {
        return values[n - 1];
    }
    let (x0, x1) = (xs[i - 1], xs[i]);
    let t = if x1 > x0 { (x - x0) / (x1 - x0) } else { 0.0 };
    values[i - 1] + t * (values[i] - values[i - 1])
}

/// The catenary at a snapshot: both wires with their dynamic part exaggerated, and the
/// droppers between the drawn wires (slack ones red, thicker, class [`DROPPER_SLACK`]).
fn log_catenary(
    out: &mut RowBlock,
    time: FrameTime,
    c: &SceneCatenary,
    f: f64,
    step: u64,
    snap: &CatenarySnapshot,
) -> Result<(), RecordingError> {
    let n = c.sample_x.len();
    if snap.contact_wire.len() != n
        || snap.messenger.len() != n
        || snap.contact_wire_uplift.len() != n
        || c.messenger_static.len() != n
        || snap.slack.len() != snap.droppers.len()
    {
        return Err(RecordingError::SnapshotLayout {
            step,
            what: format!(
                "catenary of {} contact-wire, {} messenger, {} uplift heights and {} dropper \
                 states for {} sample points, {} static messenger heights and {} droppers",
                snap.contact_wire.len(),
                snap.messenger.len(),
                snap.contact_wire_uplift.len(),
                snap.slack.len(),
                n,
                c.messenger_static.len(),
                snap.droppers.len()
            ),
        });
    }
    // Drawn height = registration height + static + f × dynamic = + actual + (f − 1) × dynamic.
    let contact: Vec<f64> = snap
        .contact_wire
        .iter()
        .zip(&snap.contact_wire_uplift)
        .map(|(z, u)| CONTACT_WIRE_HEIGHT + z + (f - 1.0) * u)
        .collect();
    let messenger: Vec<f64> = snap
        .messenger
        .iter()
        .zip(&c.messenger_static)
        .map(|(z, z0)| CONTACT_WIRE_HEIGHT + z0 + f * (z - z0))
        .collect();
    let strip = |zs: &[f64]| -> Vec<[f32; 3]> {
        c.sample_x
            .iter()
            .zip(zs)
            .map(|(&x, &z)| p3(x, 0.0, z))
            .collect()
    };
    // Radius, colour and label are static (log_static_catenary).
    out.push_strips(
        paths::CONTACT_WIRE,
        time,
        Strips::shapes(vec![strip(&contact)]),
    );
    out.push_strips(
        paths::MESSENGER,
        time,
        Strips::shapes(vec![strip(&messenger)]),
    );
    let mut strips = Vec::with_capacity(snap.droppers.len());
    let mut radii = Vec::with_capacity(snap.droppers.len());
    let mut colours = Vec::with_capacity(snap.droppers.len());
    let mut classes = Vec::with_capacity(snap.droppers.len());
    for (&(x, _, _), &slack) in snap.droppers.iter().zip(&snap.slack) {
        let top = interpolate(&c.sample_x, &messenger, x);
        let bottom = interpolate(&c.sample_x, &contact, x);
        strips.push(vec![p3(x, 0.0, top), p3(x, 0.0, bottom)]);
        radii.push(if slack { 0.05 } else { 0.012 });
        colours.push(if slack {
            SLACK_DROPPER_COLOUR
        } else {
            DROPPER_COLOUR
        });
        classes.push(if slack { DROPPER_SLACK } else { DROPPER_TAUT });
    }
    out.push_strips(
        paths::DROPPERS,
        time,
        Strips {
            strips,
            radii: Some(radii),
            colours: Some(colours),
            class_ids: Some(classes),
        },
    );
    Ok(())
}

/// The entity paths of a snapshot's rigid bodies, made once per run: formatting the ~60 paths
/// again at every snapshot cost about as much as collecting its rows.
pub(crate) struct SnapshotPaths {
    units: Vec<UnitPaths>,
    frames: Vec<String>,
    heads: Vec<String>,
    /// A line's spans and what was last drawn of them.
    line: LineSpans,
}

/// The entity paths of one unit's body, bogies and wheelsets.
struct UnitPaths {
    body: String,
    bogies: [String; 2],
    wheelsets: [String; 4],
}

impl SnapshotPaths {
    /// The paths of every unit and pantograph of `scene`.
    pub(crate) fn of(scene: &Scene) -> Self {
        Self {
            units: (0..scene.units)
                .map(|u| UnitPaths {
                    body: paths::body(u),
                    bogies: [0, 1].map(|b| paths::bogie(u, b)),
                    wheelsets: [0, 1, 2, 3].map(|w| paths::wheelset(u, w)),
                })
                .collect(),
            frames: (0..scene.pantographs.len())
                .map(paths::pantograph_frame)
                .collect(),
            heads: (0..scene.pantographs.len())
                .map(paths::pantograph_head)
                .collect(),
            line: LineSpans::of(scene),
        }
    }
}

/// Logs one snapshot of `frame` at `time`: the rail, the poses of all bodies and pantograph
/// frames, and with subsystem (A) the catenary and the pantograph heads; `names` are the
/// scene's [`SnapshotPaths`] (with what was last drawn of a line's spans).
pub(crate) fn log_snapshot(
    out: &mut RowBlock,
    time: FrameTime,
    names: &mut SnapshotPaths,
    scene: &Scene,
    config: &RecorderConfig,
    frame: &Frame,
    snapshot: &Snapshot,
) -> Result<(), RecordingError> {
    let step = frame.step;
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

    if scene.track_dynamics {
        // Radius, colour and label are static (log_static_scene); without subsystem (B) the
        // undeflected rail is static too.
        out.push_strips(
            paths::RAIL,
            time,
            Strips::shapes(vec![rail_strip(scene, &snapshot.rail_deflection, f)]),
        );
    }

    for (unit, pose) in names.units.iter().zip(&snapshot.units) {
        log_unit_pose(out, time, scene, d, f, unit, pose);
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
        let pose = if let (Some(c), Some(contact)) = (&scene.catenary, frame.contact.get(p)) {
            let top = AssetGeometry::of(scene, d).frame_top();
            let head = &names.heads[p];
            log_pantograph_a(out, time, config, c, head, ([x, z], theta, top), contact)
        } else {
            Pose::TranslationRotation(p3(x, 0.0, z), pitch_rotation(theta))
        };
        out.push_pose(&names.frames[p], time, pose);
    }
    if let (Some(c), Some(snap)) = (&scene.catenary, &snapshot.catenary) {
        if !c.sections.is_empty() {
            let f = config.catenary_exaggeration;
            let heads: Vec<f64> = frame.contact.iter().map(|p| c.start + p.position).collect();
            let at = (step, frame.time);
            return log_line(out, time, c, f, at, &heads, &snap.shape(), &mut names.line);
        }
        log_catenary(
            out,
            time,
            c,
            config.catenary_exaggeration,
            step,
            &snap.shape(),
        )?;
    }
    Ok(())
}

/// A pantograph of subsystem (A): logs the head (entity `head`) at the contact point, at the contact wire's
/// static height there (to scale, as the wire is drawn) plus the head's motion from it × the
/// catenary exaggeration, and returns the pose of the frame `world/pantograph_<p>/frame`:
/// its base at `base` on the roof with the roof's pitch `theta`, the mesh (nominal top at
/// `top` above the roof) stretched upwards and sheared along the track so that its top meets
/// the head's underside ([`frame_pose`]).
fn log_pantograph_a(
    out: &mut RowBlock,
    time: FrameTime,
    config: &RecorderConfig,
    c: &SceneCatenary,
    head: &str,
    (base, theta, top): ([f64; 2], f64, f64),
    contact: &PantographState,
) -> Pose {
    // As the wire is drawn: its static height to scale, the motion from it exaggerated.
    let fc = config.catenary_exaggeration;
    let head_z =
        CONTACT_WIRE_HEIGHT + contact.wire_static + (contact.head - contact.wire_static) * fc;
    let x = c.start + contact.position;
    out.push_pose(
        head,
        time,
        Pose::Translation(p3(x, 0.0, head_z - 0.5 * HEAD_SIZE[2])),
    );
    // The head in the frame's rotated coordinates (R(−θ) about y).
    let (dx, dz) = (x - base[0], head_z - HEAD_SIZE[2] - base[1]);
    let lx = dx * theta.cos() - dz * theta.sin();
    let lz = dx * theta.sin() + dz * theta.cos();
    frame_pose(base, theta, top, [lx, lz])
}

/// The pose of a pantograph frame whose mesh has its top (the cross tube under the head) at
/// ([`FRAME_TOP_X`], 0, `top`): the base at `base` (x, z) pitched by `theta`, the mesh first
/// stretched in z and sheared in x (both in proportion to the height, so the base stays on the
/// roof) to put that top at `head` (x, z in the roof's coordinates). The stretch is kept at
/// 5 % or more, so that a head drawn at or below the roof still gives an invertible pose.
fn frame_pose(base: [f64; 2], theta: f64, top: f64, head: [f64; 2]) -> Pose {
    let columns = frame_matrix(theta, top, head).map(|[x, y, z]| p3(x, y, z));
    Pose::TranslationMat3x3(
        p3(base[0], 0.0, base[1]),
        rerun::datatypes::Mat3x3::from(columns),
    )
}

/// The columns of the linear part of [`frame_pose`]: R_y(θ) · [[1, 0, shear], [0, 1, 0],
/// [0, 0, sz]].
fn frame_matrix(theta: f64, top: f64, head: [f64; 2]) -> [[f64; 3]; 3] {
    let sz = (head[1] / top).max(0.05);
    let shear = (head[0] - FRAME_TOP_X) / top;
    let (s, c) = theta.sin_cos();
    [
        [c, 0.0, -s],
        [0.0, 1.0, 0.0],
        [c * shear + s * sz, 0.0, -s * shear + c * sz],
    ]
}

fn log_unit_pose(
    out: &mut RowBlock,
    time: FrameTime,
    scene: &Scene,
    d: &TrainDrawing,
    f: f64,
    names: &UnitPaths,
    pose: &UnitPose,
) {
    out.push_pose(
        &names.body,
        time,
        Pose::TranslationRotation(
            p3(pose.x, 0.0, d.body_centre_height() + pose.body_bounce * f),
            pitch_rotation(pose.body_pitch * f),
        ),
    );
    for b in 0..2 {
        let sign = if b == 0 { 1.0 } else { -1.0 };
        let x = pose.x + sign * scene.bogie_half_spacing;
        out.push_pose(
            &names.bogies[b],
            time,
            Pose::TranslationRotation(
                p3(x, 0.0, d.bogie_centre_height + pose.bogie_bounce[b] * f),
                pitch_rotation(pose.bogie_pitch[b] * f),
            ),
        );
        for k in 0..2 {
            let w = 2 * b + k;
            let wheel_sign = if k == 0 { 1.0 } else { -1.0 };
            let xw = x + wheel_sign * scene.half_wheelbase;
            out.push_pose(
                &names.wheelsets[w],
                time,
                Pose::Translation(p3(xw, 0.0, d.wheel_radius + pose.wheelset_bounce[w] * f)),
            );
        }
    }
}

/// Height tolerance of the drawn rail [m, in the drawing]: nodes whose drawn heights stay
/// within this of the first node of their run are drawn as one straight segment. 0.1 mm in
/// the drawing is 1 µm of deflection at ×100 and 1/500 of the drawn rail's 50 mm radius:
/// invisible, while the rail ahead of the train and behind it, flat to that tolerance, needs
/// two points instead of hundreds.
const RAIL_FLAT_TOLERANCE: f32 = 1e-4;

/// The drawn rail: the beam nodes at their deflection (down) × `f`, with the rail profile
/// (`[track.irregularity]`, up) at the same exaggeration, each run of nodes flat to
/// [`RAIL_FLAT_TOLERANCE`] drawn through its two ends only.
fn rail_strip(scene: &Scene, deflection: &[f64], f: f64) -> Vec<[f32; 3]> {
    let profile = |i: usize| scene.rail_profile.get(i).copied().unwrap_or(0.0);
    let points: Vec<[f32; 3]> = scene
        .rail_x
        .iter()
        .zip(deflection)
        .enumerate()
        .map(|(i, (&x, &w))| p3(x, 0.0, (profile(i) - w) * f))
        .collect();
    flat_runs_to_ends(&points, RAIL_FLAT_TOLERANCE)
}

/// `points` (a line along x) with every maximal run of consecutive points whose heights (z)
/// stay within `tolerance` of the run's first point reduced to the run's first and last
/// point; the drawn line then deviates from every dropped point by at most 2 × `tolerance`.
fn flat_runs_to_ends(points: &[[f32; 3]], tolerance: f32) -> Vec<[f32; 3]> {
    let mut out = Vec::with_capacity(points.len());
    let mut i = 0;
    while i < points.len() {
        let z0 = points[i][2];
        let mut j = i;
        while j + 1 < points.len() && (points[j + 1][2] - z0).abs() <= tolerance {
            j += 1;
        }
        out.push(points[i]);
        if j > i {
            out.push(points[j]);
        }
        i = j + 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stiffness_colour_spans_soft_to_stiff() {
        assert_eq!(stiffness_colour(1.0, 1.0, 100.0), [156, 122, 82]);
        assert_eq!(stiffness_colour(100.0, 1.0, 100.0), [96, 106, 118]);
        // log scale: 10 is half-way.
        assert_eq!(stiffness_colour(10.0, 1.0, 100.0), [126, 114, 100]);
        // out of range clamps.
        assert_eq!(stiffness_colour(1e9, 1.0, 100.0), [96, 106, 118]);
    }

    #[test]
    fn foundation_colours_are_muted() {
        // No channel far from the others (saturation) and none bright: at most half apart
        // and below 170 of 255, where the old map's stiff end was (253, 231, 37).
        for k in [1.0, 3.0, 10.0, 30.0, 100.0] {
            let c = stiffness_colour(k, 1.0, 100.0);
            let (lo, hi) = (*c.iter().min().unwrap(), *c.iter().max().unwrap());
            assert!(
                hi < 170 && f64::from(hi - lo) < 0.5 * f64::from(hi),
                "{c:?}"
            );
        }
        // Still distinct: the two ends differ clearly.
        let (soft, stiff) = (
            stiffness_colour(1.0, 1.0, 50.0),
            stiffness_colour(50.0, 1.0, 50.0),
        );
        let distance: i32 = soft
            .iter()
            .zip(stiff)
            .map(|(&a, b)| (i32::from(a) - i32::from(b)).abs())
            .sum();
        assert!(distance > 80, "{soft:?} {stiff:?}");
    }

    #[test]
    fn the_frame_pose_puts_the_mesh_top_under_the_head() {
        let apply = |m: [[f64; 3]; 3], p: [f64; 3]| -> [f64; 3] {
            [0, 1, 2].map(|r| m[0][r] * p[0] + m[1][r] * p[1] + m[2][r] * p[2])
        };
        let top = 1.27;
        // Nominal height, no pitch: the identity.
        let m = frame_matrix(0.0, top, [FRAME_TOP_X, top]);
        assert_eq!(m, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        // Pitched roof, head higher and a little ahead: the mesh's top lands on the head (in
        // world axes: R_y(θ) of the roof coordinates), the base (z = 0) stays on the roof.
        let (theta, head) = (0.02, [0.05, 1.9]);
        let m = frame_matrix(theta, top, head);
        let got = apply(m, [FRAME_TOP_X, 0.0, top]);
        let (s, c) = theta.sin_cos();
        let want = [head[0] * c + head[1] * s, 0.0, -head[0] * s + head[1] * c];
        for k in 0..3 {
            assert!((got[k] - want[k]).abs() < 1e-12, "{got:?} {want:?}");
        }
        let corner = apply(m, [0.8, 0.6, 0.0]);
        assert!((corner[0] - 0.8 * c).abs() < 1e-12 && (corner[2] + 0.8 * s).abs() < 1e-12);
        // A head below the roof still gives an invertible (positive) stretch.
        assert!(frame_matrix(0.0, top, [0.0, -0.5])[2][2] > 0.0);
    }

    #[test]
    fn step_labels_say_where_and_which_way() {
        assert_eq!(
            step_label(150.0, 1.1e8, 2.2e6),
            "stiffness step at 150 m: k_f 1.100e8 → 2.200e6 N/m² (softer ÷50)"
        );
        assert_eq!(
            step_label(150.0, 2.2e6, 1.1e8),
            "stiffness step at 150 m: k_f 2.200e6 → 1.100e8 N/m² (stiffer ×50)"
        );
    }

    #[test]
    fn interpolation_is_linear_and_clamped() {
        let xs = [0.0, 1.0, 3.0];
        let v = [0.0, 10.0, 30.0];
        assert_eq!(interpolate(&xs, &v, 0.5), 5.0);
        assert_eq!(interpolate(&xs, &v, 2.0), 20.0);
        assert_eq!(interpolate(&xs, &v, -1.0), 0.0);
        assert_eq!(interpolate(&xs, &v, 9.0), 30.0);
        assert_eq!(interpolate(&[], &[], 1.0), 0.0);
    }

    #[test]
    fn flat_runs_keep_their_ends_only() {
        let line = |zs: &[f32]| -> Vec<[f32; 3]> {
            zs.iter()
                .enumerate()
                .map(|(i, &z)| [i as f32, 0.0, z])
                .collect()
        };
        let zs = [0.0, 0.0, 1e-5, -1.0, -2.0, -2.0, -2.0, -0.0, 0.0];
        let kept = flat_runs_to_ends(&line(&zs), 1e-4);
        let xs: Vec<f32> = kept.iter().map(|p| p[0]).collect();
        assert_eq!(xs, [0.0, 2.0, 3.0, 4.0, 6.0, 7.0, 8.0]);
        assert_eq!(flat_runs_to_ends(&line(&[1.0, 2.0]), 1e-4).len(), 2);
        assert_eq!(flat_runs_to_ends(&line(&[5.0; 10]), 1e-4).len(), 2);
        // A slow slope is not flattened: each run is measured from its first point.
        let slope: Vec<f32> = (0..100).map(|i| i as f32 * 0.6e-4).collect();
        let kept = flat_runs_to_ends(&line(&slope), 1e-4);
        for (i, p) in line(&slope).iter().enumerate() {
            let k = kept.partition_point(|q| q[0] <= p[0]).max(1) - 1;
            let (a, b) = (kept[k], kept[(k + 1).min(kept.len() - 1)]);
            let drawn = if b[0] > a[0] {
                a[2] + (p[0] - a[0]) / (b[0] - a[0]) * (b[2] - a[2])
            } else {
                a[2]
            };
            assert!(
                (drawn - p[2]).abs() <= 2e-4,
                "point {i}: {drawn} vs {}",
                p[2]
            );
        }
    }

    #[test]
    fn uniform_foundation_gets_the_middle_colour() {
        assert_eq!(stiffness_colour(1.1e8, 1.1e8, 1.1e8), [126, 114, 100]);
    }
}
