//! The meshes of the 3D view: a car body, the leading car body with its nose, a bogie, a
//! wheelset, the pantograph frame and the collector head, low-poly binary glTF made by
//! [`generate`] from the vehicle's dimensions ([`AssetGeometry`]: the car length and the
//! wheelbase of the scenario, the rest from [`TrainDrawing`]).
//!
//! For the default vehicle (the paper's Shinkansen unit, `VehicleParams::default()`, and
//! `TrainDrawing::default()`) the meshes are the files of the top-level `assets/` folder,
//! written by `cargo run --release --example make_assets` and embedded in the binary with
//! `include_bytes!`; `tests/assets.rs` checks that the files are what [`generate`] gives. A
//! scenario with another car length or wheelbase (or a recorder with another drawing) gets its
//! meshes generated at run time by the same function, so that every mesh is drawn to its
//! vehicle's dimensions instead of being stretched.
//!
//! Each mesh is centred on the origin of its entity, in the entity's coordinates (x forwards,
//! y to the left, z up, metres), as [`super::scene3d`] places them:
//!
//! | asset | entity | origin |
//! |---|---|---|
//! | [`Asset::CarBody`], [`Asset::CarBodyLeading`] | `world/train/unit_<u>/body` | body centre: mid-length, mid-height between floor and roof |
//! | [`Asset::Bogie`] | `world/train/unit_<u>/bogie_<b>` | bogie centre at [`TrainDrawing::bogie_centre_height`] |
//! | [`Asset::Wheelset`] | `world/train/unit_<u>/wheelset_<w>` | axle centre (one wheel radius above the rail) |
//! | [`Asset::PantographFrame`] | `world/pantograph_<p>/frame` | base centre on the roof |
//! | [`Asset::PantographHead`] | `world/pantograph_<p>/head` | head centre, [`HEAD_SIZE`]`[2]/2` below the contact |

use std::borrow::Cow;

use super::glb::{Mesh, V3};
use super::scene3d::TrainDrawing;
use crate::simulation::Scene;
use crate::train_track::params::VehicleParams;

/// Length (x), width (y) and height (z) of the collector head [m]: its box in the head's
/// entity, the contact at the top.
pub const HEAD_SIZE: [f64; 3] = [0.3, 1.9, 0.08];

/// Where the pantograph frame's upper arm ends at nominal height, forwards of the base centre
/// [m] (the head sits above it).
pub const FRAME_TOP_X: f64 = -0.1;

/// Half length (x) and half width (y) of the pantograph's base frame on the roof [m].
pub const FRAME_BASE_HALF: [f64; 2] = [0.8, 0.6];

/// Height of the flange above the wheel's tread radius [m] (drawing only).
pub const FLANGE_HEIGHT: f64 = 0.03;

/// Width of a wheel [m] (drawing only; 135 mm, the standard wheel width).
const WHEEL_WIDTH: f64 = 0.135;

/// Width (y) of a bogie's side frame [m].
const SIDE_FRAME_WIDTH: f64 = 0.28;

const BODY_COLOUR: [u8; 3] = [232, 236, 240];
const WINDOW_COLOUR: [u8; 3] = [40, 48, 62];
const STRIPE_COLOUR: [u8; 3] = [30, 90, 170];
const BOGIE_COLOUR: [u8; 3] = [70, 90, 110];
const AXLE_BOX_COLOUR: [u8; 3] = [50, 56, 62];
const AIR_SPRING_COLOUR: [u8; 3] = [30, 30, 34];
const WHEEL_COLOUR: [u8; 3] = [62, 62, 68];
const STEEL_COLOUR: [u8; 3] = [150, 150, 158];
const PANTOGRAPH_COLOUR: [u8; 3] = [255, 140, 0];
const INSULATOR_COLOUR: [u8; 3] = [215, 205, 185];
const BASE_FRAME_COLOUR: [u8; 3] = [80, 80, 90];
const HEAD_COLOUR: [u8; 3] = [255, 80, 40];
const CARBON_COLOUR: [u8; 3] = [35, 35, 40];

/// The meshes of the 3D view.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Asset {
    /// A car body: the box of the unit's length with a rounded roof, a window band and a
    /// stripe; both ends flat.
    CarBody,
    /// The leading car body: [`Asset::CarBody`] with a nose at the front (+x), which reaches
    /// [`TrainDrawing::nose_extension`] beyond the unit's length.
    CarBodyLeading,
    /// A bogie: two side frames over the wheels, the bolster across, four axle boxes and the
    /// two air springs of the secondary suspension up to the car floor.
    Bogie,
    /// A wheelset: two wheels with their flanges on an axle reaching the axle boxes.
    Wheelset,
    /// A single-arm pantograph frame at nominal height: insulators and base frame on the roof,
    /// the lower arm, the upper arm and its cross tube under the head.
    PantographFrame,
    /// The collector head: two carbon strips on their carriers, the cross members joining
    /// them and a horn at each end of each strip.
    PantographHead,
}

impl Asset {
    /// Every asset, in the order of the `assets/` listing.
    pub const ALL: [Self; 6] = [
        Self::CarBody,
        Self::CarBodyLeading,
        Self::Bogie,
        Self::Wheelset,
        Self::PantographFrame,
        Self::PantographHead,
    ];

    /// The file name in `assets/`.
    pub fn file_name(self) -> &'static str {
        match self {
            Self::CarBody => "car_body.glb",
            Self::CarBodyLeading => "car_body_leading.glb",
            Self::Bogie => "bogie.glb",
            Self::Wheelset => "wheelset.glb",
            Self::PantographFrame => "pantograph_frame.glb",
            Self::PantographHead => "pantograph_head.glb",
        }
    }

    /// The file of `assets/` embedded in the binary (the mesh of the default vehicle).
    pub fn embedded(self) -> &'static [u8] {
        match self {
            Self::CarBody => include_bytes!("../../assets/car_body.glb"),
            Self::CarBodyLeading => include_bytes!("../../assets/car_body_leading.glb"),
            Self::Bogie => include_bytes!("../../assets/bogie.glb"),
            Self::Wheelset => include_bytes!("../../assets/wheelset.glb"),
            Self::PantographFrame => include_bytes!("../../assets/pantograph_frame.glb"),
            Self::PantographHead => include_bytes!("../../assets/pantograph_head.glb"),
        }
    }

    /// The mesh's name inside the file (the file name without `.glb`).
    pub fn name(self) -> &'static str {
        self.file_name().trim_end_matches(".glb")
    }
}

/// The dimensions the meshes are made from: the scenario's vehicle geometry (car length and
/// wheelbase; the bogie and wheelset positions come with the poses) and the drawing.
#[derive(Debug, Clone, PartialEq)]
pub struct AssetGeometry {
    /// Car length over the ends [m] (`[train.vehicle] car_length_m`).
    pub car_length: f64,
    /// Bogie centre to wheelset [m] (`[train.vehicle] half_wheelbase_m`).
    pub half_wheelbase: f64,
    /// The drawn dimensions the simulation has not got.
    pub drawing: TrainDrawing,
}

impl AssetGeometry {
    /// The default vehicle (`VehicleParams::default()`: 25 m cars, 2.5 m wheelbase) with the
    /// default drawing: the geometry of the files in `assets/`.
    pub fn default_vehicle() -> Self {
        let v = VehicleParams::default();
        Self {
            car_length: v.car_length,
            half_wheelbase: v.half_wheelbase,
            drawing: TrainDrawing::default(),
        }
    }

    /// The geometry of `scene`'s vehicle drawn with `drawing`.
    pub fn of(scene: &Scene, drawing: &TrainDrawing) -> Self {
        Self {
            car_length: scene.car_length,
            half_wheelbase: scene.half_wheelbase,
            drawing: drawing.clone(),
        }
    }

    /// Drawn length of a car body: the car length less the gap between two bodies, at least
    /// 1 m [m].
    pub fn body_length(&self) -> f64 {
        (self.car_length - self.drawing.body_gap).max(1.0)
    }

    /// Length of a bogie frame: over the wheels of both wheelsets and
    /// [`TrainDrawing::bogie_end`] beyond them at each end [m].
    pub fn bogie_length(&self) -> f64 {
        2.0 * (self.half_wheelbase + self.drawing.wheel_radius + self.drawing.bogie_end)
    }

    /// Where the leading body's nose starts, from the body centre [m]: the nose ends
    /// [`TrainDrawing::nose_extension`] ahead of the other bodies' front and is
    /// [`TrainDrawing::nose_length`] long (never starting behind the body's rear end).
    pub fn nose_start(&self) -> f64 {
        let half = 0.5 * self.body_length();
        (half + self.drawing.nose_extension - self.drawing.nose_length).max(-half)
    }

    /// Lateral position of the bogie side frames and the axle ends [m].
    fn side_frame_y(&self) -> f64 {
        0.5 * (self.drawing.bogie_width - SIDE_FRAME_WIDTH)
    }

    /// Height of the pantograph frame's top (the head's underside) above the roof at nominal
    /// height [m].
    pub fn frame_top(&self) -> f64 {
        self.drawing.pantograph_height - HEAD_SIZE[2]
    }
}

/// The bytes of `asset` for `geometry`: the embedded file of `assets/` when `geometry` is the
/// default vehicle's, else the mesh generated for it.
pub fn bytes(asset: Asset, geometry: &AssetGeometry) -> Cow<'static, [u8]> {
    if *geometry == AssetGeometry::default_vehicle() {
        Cow::Borrowed(asset.embedded())
    } else {
        Cow::Owned(generate(asset, geometry))
    }
}

/// `asset` for `geometry` as a binary glTF file (the same bytes for the same input).
pub fn generate(asset: Asset, geometry: &AssetGeometry) -> Vec<u8> {
    mesh(asset, geometry).to_glb(asset.name())
}

/// `asset` for `geometry` as a mesh.
pub fn mesh(asset: Asset, g: &AssetGeometry) -> Mesh {
    match asset {
        Asset::CarBody => car_body(g, false),
        Asset::CarBodyLeading => car_body(g, true),
        Asset::Bogie => bogie(g),
        Asset::Wheelset => wheelset(g),
        Asset::PantographFrame => pantograph_frame(g),
        Asset::PantographHead => pantograph_head(),
    }
}

fn v(x: f64, y: f64, z: f64) -> V3 {
    [x as f32, y as f32, z as f32]
}

/// The body's cross-section around the x axis, (y, z) in body coordinates: floor, vertical
/// sides, rounded roof; convex.
fn body_profile(d: &TrainDrawing) -> Vec<[f64; 2]> {
    let h = 0.5 * d.body_width;
    let height = d.body_top - d.body_bottom;
    let (zb, zt) = (-0.5 * height, 0.5 * height);
    let left = [
        [0.55 * h, zt],
        [0.85 * h, zt - 0.08 * height],
        [h, zt - 0.25 * height],
        [h, zb + 0.25 * height],
        [0.9 * h, zb],
    ];
    let mut ring: Vec<[f64; 2]> = left.to_vec();
    ring.extend(left.iter().rev().map(|&[y, z]| [-y, z]));
    ring
}

/// A car body of [`AssetGeometry::body_length`], with a nose at the front if `nose`.
fn car_body(g: &AssetGeometry, nose: bool) -> Mesh {
    let d = &g.drawing;
    let mut m = Mesh::new();
    let profile = body_profile(d);
    let height = d.body_top - d.body_bottom;
    let zb = -0.5 * height;
    let half = 0.5 * g.body_length();
    let rear = -half;
    let front = if nose { g.nose_start() } else { half };
    let ring_at = |x: f64, ws: f64, hs: f64| -> Vec<V3> {
        profile
            .iter()
            .map(|&[y, z]| v(x, y * ws, zb + (z - zb) * hs))
            .collect()
    };
    // The straight part: sides and the rear end (and the front end without a nose).
    let a = ring_at(rear, 1.0, 1.0);
    let b = ring_at(front, 1.0, 1.0);
    let n = profile.len();
    let axis = |x: f64| v(x, 0.0, 0.0);
    for i in 0..n {
        let j = (i + 1) % n;
        m.face(
            BODY_COLOUR,
            &[a[i], a[j], b[j], b[i]],
            axis(0.5 * (rear + front)),
        );
    }
    m.face(BODY_COLOUR, &a, axis(rear + 1.0));
    if nose {
        nose_rings(&mut m, g, &ring_at, front);
    } else {
        m.face(BODY_COLOUR, &b, axis(front - 1.0));
    }
    // Window band and stripe on both sides, just outside the wall.
    let h = 0.5 * d.body_width + 0.005;
    let (x0, x1) = (rear + 1.0, if nose { front - 0.3 } else { half - 1.0 });
    if x1 > x0 {
        for (colour, lo, hi) in [(WINDOW_COLOUR, 0.56, 0.70), (STRIPE_COLOUR, 0.46, 0.50)] {
            for side in [1.0, -1.0] {
                let y = side * h;
                let (z0, z1) = (zb + lo * height, zb + hi * height);
                m.face(
                    colour,
                    &[v(x0, y, z0), v(x1, y, z0), v(x1, y, z1), v(x0, y, z1)],
                    v(0.5 * (x0 + x1), 0.0, 0.5 * (z0 + z1)),
                );
            }
        }
    }
    m
}

/// Width and height of the nose's tip relative to the body's section.
const NOSE_TIP: [f64; 2] = [0.35, 0.3];
/// Rings of the nose (the tip is the last).
const NOSE_RINGS: usize = 6;

/// The nose from `start` (body coordinates) to the tip: rings of the body's section narrowed
/// and lowered towards the floor along a quarter ellipse, a windscreen on the roof faces of the
/// third segment, the tip closed flat.
fn nose_rings(
    m: &mut Mesh,
    g: &AssetGeometry,
    ring_at: &dyn Fn(f64, f64, f64) -> Vec<V3>,
    start: f64,
) {
    let tip = 0.5 * g.body_length() + g.drawing.nose_extension;
    let height = g.drawing.body_top - g.drawing.body_bottom;
    let rings: Vec<(f64, Vec<V3>)> = (0..=NOSE_RINGS)
        .map(|k| {
            // Stations closer together near the tip, where the ellipse turns.
            let s = (std::f64::consts::FRAC_PI_2 * k as f64 / NOSE_RINGS as f64).sin();
            let e = (1.0 - s * s).max(0.0).sqrt();
            let x = start + s * (tip - start);
            let ws = NOSE_TIP[0] + (1.0 - NOSE_TIP[0]) * e;
            let hs = NOSE_TIP[1] + (1.0 - NOSE_TIP[1]) * e;
            (x, ring_at(x, ws, hs))
        })
        .collect();
    let n = rings[0].1.len();
    // The roof faces: the flat middle and the shoulders either side (the profile's last,
    // first and second-to-last edges).
    let roof = |i: usize| i == n - 1 || i == 0 || i == n - 2;
    for (k, pair) in rings.windows(2).enumerate() {
        let ((xa, a), (xb, b)) = (&pair[0], &pair[1]);
        let centre = v(0.5 * (xa + xb), 0.0, -0.5 * height + 0.3 * height);
        for i in 0..n {
            let j = (i + 1) % n;
            let colour = if k == 2 && roof(i) {
                WINDOW_COLOUR
            } else {
                BODY_COLOUR
            };
            m.face(colour, &[a[i], a[j], b[j], b[i]], centre);
        }
    }
    let (x_tip, last) = &rings[NOSE_RINGS];
    m.face(BODY_COLOUR, last, v(x_tip - 1.0, 0.0, -0.3 * height));
}

/// A bogie of [`AssetGeometry::bogie_length`] and [`TrainDrawing::bogie_width`].
fn bogie(g: &AssetGeometry) -> Mesh {
    let d = &g.drawing;
    let mut m = Mesh::new();
    let half_length = 0.5 * g.bogie_length();
    let yf = g.side_frame_y();
    let hz = 0.5 * d.bogie_height;
    for side in [1.0, -1.0] {
        m.cuboid(
            BOGIE_COLOUR,
            v(0.0, side * yf, 0.0),
            v(half_length, 0.5 * SIDE_FRAME_WIDTH, hz),
        );
    }
    // The bolster across, between the side frames.
    m.cuboid(
        BOGIE_COLOUR,
        v(0.0, 0.0, 0.0),
        v(0.3, yf - 0.5 * SIDE_FRAME_WIDTH, 0.9 * hz),
    );
    // Axle boxes over the axle ends, from the frame down to the axle.
    let axle_z = d.wheel_radius - d.bogie_centre_height;
    for x in [g.half_wheelbase, -g.half_wheelbase] {
        for side in [1.0, -1.0] {
            // From just inside the frame's underside to below the axle.
            let (top, bottom) = (-hz + 0.05, axle_z - 0.12);
            m.cuboid(
                AXLE_BOX_COLOUR,
                v(x, side * yf, 0.5 * (top + bottom)),
                v(0.2, 0.13, 0.5 * (top - bottom)),
            );
        }
    }
    // Air springs from the side frames up to the car floor.
    let floor = d.body_bottom - d.bogie_centre_height;
    if floor > hz {
        for side in [1.0, -1.0] {
            let y = side * (yf - 0.15);
            m.cylinder(
                AIR_SPRING_COLOUR,
                (v(0.0, y, hz), v(0.0, y, floor)),
                0.28,
                12,
            );
        }
    }
    m
}

/// A wheelset: wheels of [`TrainDrawing::wheel_radius`] on the gauge, flanges inside.
fn wheelset(g: &AssetGeometry) -> Mesh {
    let d = &g.drawing;
    let mut m = Mesh::new();
    let yw = 0.5 * d.gauge + 0.07;
    let r = d.wheel_radius;
    for side in [1.0, -1.0] {
        let (inner, outer) = (
            side * (yw - 0.5 * WHEEL_WIDTH),
            side * (yw + 0.5 * WHEEL_WIDTH),
        );
        m.cylinder(
            WHEEL_COLOUR,
            (v(0.0, inner, 0.0), v(0.0, outer, 0.0)),
            r as f32,
            12,
        );
        // The flange on the inner side, a millimetre proud of the wheel's inner face.
        let flange_out = side * (yw - 0.5 * WHEEL_WIDTH + 0.03);
        m.cylinder(
            STEEL_COLOUR,
            (v(0.0, inner - side * 0.001, 0.0), v(0.0, flange_out, 0.0)),
            (r + FLANGE_HEIGHT) as f32,
            12,
        );
    }
    let ya = g.side_frame_y();
    m.cylinder(STEEL_COLOUR, (v(0.0, -ya, 0.0), v(0.0, ya, 0.0)), 0.09, 8);
    m
}

/// A single-arm pantograph frame at nominal height, its top at [`AssetGeometry::frame_top`].
fn pantograph_frame(g: &AssetGeometry) -> Mesh {
    let mut m = Mesh::new();
    let [bx, by] = FRAME_BASE_HALF;
    let insulator = 0.22;
    let base_z = insulator + 0.04;
    for x in [bx - 0.2, -(bx - 0.2)] {
        for y in [by - 0.06, -(by - 0.06)] {
            m.cylinder(
                INSULATOR_COLOUR,
                (v(x, y, 0.0), v(x, y, insulator)),
                0.06,
                8,
            );
        }
    }
    // The base frame's bars, their outer edges at ±FRAME_BASE_HALF.
    for y in [by - 0.04, -(by - 0.04)] {
        m.cuboid(BASE_FRAME_COLOUR, v(0.0, y, base_z), v(bx, 0.04, 0.04));
    }
    for x in [bx - 0.04, -(bx - 0.04)] {
        m.cuboid(BASE_FRAME_COLOUR, v(x, 0.0, base_z), v(0.04, by, 0.04));
    }
    let top = g.frame_top();
    let hinge = v(-0.6, 0.0, base_z + 0.04);
    let knee = v(0.7, 0.0, 0.55 * top);
    let y = [0.0, 1.0, 0.0];
    for side in [1.0_f32, -1.0] {
        m.bar(
            PANTOGRAPH_COLOUR,
            (
                [hinge[0], side * 0.3, hinge[2]],
                [knee[0], side * 0.06, knee[2]],
            ),
            y,
            0.07,
            0.07,
        );
    }
    let tube = 0.05;
    let crown = v(FRAME_TOP_X, 0.0, top - 0.5 * tube);
    m.bar(
        PANTOGRAPH_COLOUR,
        (knee, crown),
        y,
        tube as f32,
        tube as f32,
    );
    // The cross tube under the head, its top at `top`.
    m.cuboid(PANTOGRAPH_COLOUR, crown, v(0.5 * tube, 0.35, 0.5 * tube));
    m
}

/// The collector head in its box of [`HEAD_SIZE`] (centred; the contact at the top).
fn pantograph_head() -> Mesh {
    let mut m = Mesh::new();
    let [hx, hy, hz] = HEAD_SIZE.map(|s| 0.5 * s);
    let strip_half = 0.62;
    for x in [0.09, -0.09] {
        // Carbon strip on its carrier.
        m.cuboid(
            CARBON_COLOUR,
            v(x, 0.0, hz - 0.015),
            v(0.035, strip_half, 0.015),
        );
        m.cuboid(
            HEAD_COLOUR,
            v(x, 0.0, hz - 0.05),
            v(0.05, strip_half + 0.02, 0.02),
        );
    }
    // Cross members joining the carriers, down to the head's underside.
    for y in [0.35, -0.35] {
        m.cuboid(HEAD_COLOUR, v(0.0, y, -hz + 0.02), v(hx, 0.03, 0.02));
    }
    // The horns: out from each strip's ends and down.
    let x_axis = [1.0, 0.0, 0.0];
    for x in [0.09, -0.09] {
        for side in [1.0, -1.0] {
            let a = v(x, side * strip_half, hz - 0.04);
            let b = v(x, side * (hy - 0.15), hz - 0.05);
            let c = v(x, side * (hy - 0.015), -hz + 0.015);
            m.bar(HEAD_COLOUR, (a, b), x_axis, 0.05, 0.03);
            m.bar(HEAD_COLOUR, (b, c), x_axis, 0.05, 0.03);
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_asset_is_a_small_glb() {
        let g = AssetGeometry::default_vehicle();
        for asset in Asset::ALL {
            let glb = generate(asset, &g);
            assert_eq!(&glb[..4], b"glTF", "{asset:?}");
            assert!(glb.len() < 12_000, "{asset:?}: {} bytes", glb.len());
            assert!(mesh(asset, &g).triangles() > 10, "{asset:?}");
        }
    }

    #[test]
    fn another_vehicle_gets_generated_meshes() {
        let mut g = AssetGeometry::default_vehicle();
        assert!(matches!(bytes(Asset::Bogie, &g), Cow::Borrowed(_)));
        g.half_wheelbase = 1.5;
        let longer = bytes(Asset::Bogie, &g);
        assert!(matches!(longer, Cow::Owned(_)));
        let (lo, hi) = mesh(Asset::Bogie, &g).bounds().unwrap();
        assert!((f64::from(hi[0] - lo[0]) - g.bogie_length()).abs() < 1e-5);
        assert!((g.bogie_length() - 2.0 * (1.5 + 0.43 + 0.12)).abs() < 1e-12);
    }

    #[test]
    fn the_nose_starts_ahead_of_the_default_pantograph_base() {
        let g = AssetGeometry::default_vehicle();
        let pantograph_front = VehicleParams::default().bogie_half_spacing + FRAME_BASE_HALF[0];
        assert!(g.nose_start() > pantograph_front, "{}", g.nose_start());
    }
}
