//! The meshes of `assets/`: the checked-in files are what the generator
//! (`ctsim::recording::assets::generate`, run by `examples/make_assets.rs`) makes for the
//! default vehicle, so they cannot drift; each is a well-formed binary glTF 2.0 file whose
//! bounding box is the vehicle dimension it claims (`VehicleParams::default()` for the car
//! length and wheelbase, `TrainDrawing::default()` for the rest); and they stay small.
//!
//! The files are read by a minimal parser here, independent of the writer in
//! `src/recording/glb.rs`.

use std::path::Path;

use ctsim::recording::assets::{
    generate, Asset, AssetGeometry, FLANGE_HEIGHT, FRAME_BASE_HALF, HEAD_SIZE,
};
use ctsim::recording::TrainDrawing;
use ctsim::train_track::params::VehicleParams;
use serde_json::Value;

fn checked_in(asset: Asset) -> Vec<u8> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets")
        .join(asset.file_name());
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn checked_in_assets_are_the_generator_output() {
    let g = AssetGeometry::default_vehicle();
    for asset in Asset::ALL {
        let file = checked_in(asset);
        assert!(
            file == generate(asset, &g),
            "assets/{} differs from the generator: run `cargo run --release --example \
             make_assets` and rebuild",
            asset.file_name()
        );
        assert!(
            file == asset.embedded(),
            "the binary embeds another assets/{} (rebuild)",
            asset.file_name()
        );
    }
}

/// The JSON chunk of a GLB and its binary chunk, after checking the header and chunk layout.
fn parse_glb(name: &str, glb: &[u8]) -> (Value, Vec<u8>) {
    let u32_at = |i: usize| u32::from_le_bytes(glb[i..i + 4].try_into().expect("4 bytes")) as usize;
    assert_eq!(&glb[0..4], b"glTF", "{name}: magic");
    assert_eq!(u32_at(4), 2, "{name}: glTF version 2");
    assert_eq!(u32_at(8), glb.len(), "{name}: total length");
    let json_len = u32_at(12);
    assert_eq!(&glb[16..20], b"JSON", "{name}: first chunk is JSON");
    assert_eq!(json_len % 4, 0, "{name}: JSON chunk padded to 4 bytes");
    let json: Value = serde_json::from_slice(&glb[20..20 + json_len]).expect("JSON parses");
    let bin_at = 20 + json_len;
    let bin_len = u32_at(bin_at);
    assert_eq!(
        &glb[bin_at + 4..bin_at + 8],
        b"BIN\0",
        "{name}: second chunk is BIN"
    );
    assert_eq!(bin_at + 8 + bin_len, glb.len(), "{name}: nothing after BIN");
    (json, glb[bin_at + 8..].to_vec())
}

/// The bounding box of every POSITION in the file (from the vertices themselves, checked
/// against the accessors' min/max), and the number of triangles.
fn bounds(name: &str, glb: &[u8]) -> ([f32; 3], [f32; 3], usize) {
    let (json, bin) = parse_glb(name, glb);
    assert_eq!(json["asset"]["version"], "2.0");
    assert_eq!(
        json["buffers"][0]["byteLength"].as_u64(),
        Some(bin.len() as u64)
    );
    let accessors = json["accessors"].as_array().expect("accessors");
    let views = json["bufferViews"].as_array().expect("bufferViews");
    let read = |accessor: usize| -> (&Value, &[u8]) {
        let a = &accessors[accessor];
        let view = &views[a["bufferView"].as_u64().expect("view") as usize];
        let offset = view["byteOffset"].as_u64().unwrap_or(0) as usize;
        let len = view["byteLength"].as_u64().expect("length") as usize;
        assert_eq!(offset % 4, 0, "{name}: aligned view");
        (a, &bin[offset..offset + len])
    };
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    let mut triangles = 0;
    let primitives = json["meshes"][0]["primitives"]
        .as_array()
        .expect("primitives");
    assert!(!primitives.is_empty(), "{name}: no primitive");
    for p in primitives {
        let (pa, positions) =
            read(p["attributes"]["POSITION"].as_u64().expect("POSITION") as usize);
        let (na, normals) = read(p["attributes"]["NORMAL"].as_u64().expect("NORMAL") as usize);
        let count = pa["count"].as_u64().expect("count") as usize;
        assert_eq!(positions.len(), 12 * count, "{name}: positions");
        assert_eq!(na["count"].as_u64(), Some(count as u64), "{name}: normals");
        assert_eq!(normals.len(), 12 * count);
        let floats: Vec<f32> = positions
            .chunks(4)
            .map(|b| f32::from_le_bytes(b.try_into().expect("4 bytes")))
            .collect();
        for (k, (claimed_lo, claimed_hi)) in pa["min"]
            .as_array()
            .expect("min")
            .iter()
            .zip(pa["max"].as_array().expect("max"))
            .enumerate()
        {
            let column = floats.iter().skip(k).step_by(3);
            let (l, h) = column.fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), &x| {
                (l.min(x), h.max(x))
            });
            // Written as the shortest decimal of the f32: read back as f32.
            assert_eq!(
                claimed_lo.as_f64().map(|x| x as f32),
                Some(l),
                "{name}: min"
            );
            assert_eq!(
                claimed_hi.as_f64().map(|x| x as f32),
                Some(h),
                "{name}: max"
            );
            lo[k] = lo[k].min(l);
            hi[k] = hi[k].max(h);
        }
        for n in normals.chunks(12) {
            let n: Vec<f32> = n
                .chunks(4)
                .map(|b| f32::from_le_bytes(b.try_into().expect("4 bytes")))
                .collect();
            let length = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            assert!(
                (length - 1.0).abs() < 1e-4,
                "{name}: normal of length {length}"
            );
        }
        let (ia, indices) = read(p["indices"].as_u64().expect("indices") as usize);
        assert_eq!(
            ia["componentType"].as_u64(),
            Some(5123),
            "{name}: u16 indices"
        );
        let n = ia["count"].as_u64().expect("count") as usize;
        assert_eq!(n % 3, 0);
        triangles += n / 3;
        for b in indices[..2 * n].chunks(2) {
            let i = u16::from_le_bytes([b[0], b[1]]) as usize;
            assert!(i < count, "{name}: index {i} of {count} vertices");
        }
        let material = p["material"].as_u64().expect("material") as usize;
        assert!(json["materials"][material]["pbrMetallicRoughness"]["baseColorFactor"].is_array());
    }
    (lo, hi, triangles)
}

fn close(got: f32, want: f64, tol: f64, what: &str) {
    assert!(
        (f64::from(got) - want).abs() <= tol,
        "{what}: {got} m, expected {want} m"
    );
}

#[test]
fn mesh_bounding_boxes_are_the_vehicle_dimensions() {
    let v = VehicleParams::default();
    let d = TrainDrawing::default();
    let exact = 1e-5;
    // Car body: the unit's length less the gap between bodies, the drawn width (the window
    // band 5 mm proud of the side), floor to roof.
    let half = 0.5 * (v.car_length - d.body_gap);
    let height = d.body_top - d.body_bottom;
    for asset in [Asset::CarBody, Asset::CarBodyLeading] {
        let (lo, hi, _) = bounds(asset.file_name(), &checked_in(asset));
        close(lo[0], -half, exact, "body rear");
        close(lo[1], -0.5 * d.body_width, 0.006, "body right side");
        close(hi[1], 0.5 * d.body_width, 0.006, "body left side");
        close(lo[2], -0.5 * height, exact, "body floor");
        close(hi[2], 0.5 * height, exact, "body roof");
        let front = if asset == Asset::CarBodyLeading {
            half + d.nose_extension
        } else {
            half
        };
        close(hi[0], front, exact, "body front");
    }
    // Bogie: over both wheelsets' wheels (the wheelbase of the vehicle) and the frame's ends;
    // the drawn width; up to the car floor.
    let (lo, hi, _) = bounds("bogie", &checked_in(Asset::Bogie));
    let bogie_half = v.half_wheelbase + d.wheel_radius + d.bogie_end;
    close(lo[0], -bogie_half, exact, "bogie rear");
    close(hi[0], bogie_half, exact, "bogie front");
    close(hi[1], 0.5 * d.bogie_width, exact, "bogie width");
    close(
        hi[2],
        d.body_bottom - d.bogie_centre_height,
        exact,
        "air springs up to the floor",
    );
    assert!(
        f64::from(lo[2]) < d.wheel_radius - d.bogie_centre_height,
        "axle boxes reach the axle"
    );
    // Wheelset: the wheel radius (+ flange) about the axle centre.
    let (lo, hi, _) = bounds("wheelset", &checked_in(Asset::Wheelset));
    for k in [0, 2] {
        close(lo[k], -(d.wheel_radius + FLANGE_HEIGHT), 1e-4, "flange");
        close(hi[k], d.wheel_radius + FLANGE_HEIGHT, 1e-4, "flange");
    }
    assert!(
        f64::from(hi[1]) > 0.5 * d.gauge + 0.1,
        "the wheels stand on the gauge"
    );
    // Pantograph frame: base frame on the roof, top under the nominal head.
    let (lo, hi, _) = bounds("pantograph_frame", &checked_in(Asset::PantographFrame));
    close(lo[2], 0.0, exact, "frame on the roof");
    close(
        hi[2],
        d.pantograph_height - HEAD_SIZE[2],
        exact,
        "frame top under the head",
    );
    close(hi[0], FRAME_BASE_HALF[0], exact, "base frame length");
    close(hi[1], FRAME_BASE_HALF[1], exact, "base frame width");
    // Collector head: in its box, the contact at the top.
    let (lo, hi, _) = bounds("pantograph_head", &checked_in(Asset::PantographHead));
    close(hi[2], 0.5 * HEAD_SIZE[2], exact, "contact strips on top");
    close(lo[2], -0.5 * HEAD_SIZE[2], 0.002, "head underside");
    close(hi[0], 0.5 * HEAD_SIZE[0], exact, "head length");
    close(hi[1], 0.5 * HEAD_SIZE[1], 0.02, "horns");
    assert!(f64::from(hi[1]) <= 0.5 * HEAD_SIZE[1]);
}

#[test]
fn assets_are_low_poly_and_small() {
    let mut total = 0;
    for asset in Asset::ALL {
        let file = checked_in(asset);
        let (_, _, triangles) = bounds(asset.file_name(), &file);
        assert!(
            triangles <= 300,
            "{}: {triangles} triangles",
            asset.file_name()
        );
        assert!(
            file.len() <= 12_000,
            "{}: {} bytes",
            asset.file_name(),
            file.len()
        );
        total += file.len();
    }
    assert!(total <= 60_000, "{total} bytes");
}

#[test]
fn another_vehicle_is_drawn_to_its_own_dimensions() {
    let mut g = AssetGeometry::default_vehicle();
    g.car_length = 20.0;
    g.half_wheelbase = 1.5;
    let (lo, hi, _) = bounds("body", &generate(Asset::CarBody, &g));
    close(hi[0] - lo[0], 20.0 - g.drawing.body_gap, 1e-5, "20 m car");
    let (lo, hi, _) = bounds("bogie", &generate(Asset::Bogie, &g));
    close(
        hi[0] - lo[0],
        2.0 * (1.5 + g.drawing.wheel_radius + g.drawing.bogie_end),
        1e-5,
        "3 m wheelbase",
    );
}
