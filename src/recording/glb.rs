//! A small writer of binary glTF 2.0 (`.glb`) meshes, enough for the low-poly meshes of
//! [`super::assets`]: one node, one mesh, one primitive per colour (positions, normals, `u16`
//! indices), a plain material per primitive. Flat faces get their own vertices and face
//! normals; the sides of a cylinder share their normals around it.
//!
//! The output is a pure function of the faces added: the JSON is written with sorted keys and
//! numbers as Rust prints them, so the same mesh always gives the same bytes (the checked-in
//! files of `assets/` are compared with it, `tests/assets.rs`).

use serde_json::json;

/// A point or a direction [m], f32 as glTF stores them.
pub type V3 = [f32; 3];

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn scale(a: V3, s: f32) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

fn dot(a: V3, b: V3) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalised(a: V3) -> V3 {
    let n = dot(a, a).sqrt();
    if n > 0.0 {
        scale(a, 1.0 / n)
    } else {
        a
    }
}

/// The vertices and triangles of one colour.
#[derive(Debug, Clone, Default)]
struct Primitive {
    colour: [u8; 3],
    positions: Vec<V3>,
    normals: Vec<V3>,
    indices: Vec<u16>,
}

/// A mesh under construction: faces added per colour (sRGB, as the rest of the scene's
/// colours), one glTF primitive each.
#[derive(Debug, Clone, Default)]
pub struct Mesh {
    primitives: Vec<Primitive>,
}

impl Mesh {
    /// An empty mesh.
    pub fn new() -> Self {
        Self::default()
    }

    fn primitive(&mut self, colour: [u8; 3]) -> &mut Primitive {
        let i = match self.primitives.iter().position(|p| p.colour == colour) {
            Some(i) => i,
            None => {
                self.primitives.push(Primitive {
                    colour,
                    ..Primitive::default()
                });
                self.primitives.len() - 1
            }
        };
        &mut self.primitives[i]
    }

    /// A flat convex polygon (at least 3 corners in order around it), turned so that its normal
    /// points away from `inside` (a point behind the face, e.g. the solid's centre).
    pub fn face(&mut self, colour: [u8; 3], corners: &[V3], inside: V3) {
        if corners.len() < 3 {
            return;
        }
        let centre = scale(
            corners.iter().fold([0.0; 3], |s, &c| add(s, c)),
            1.0 / corners.len() as f32,
        );
        // Newell's normal: robust for any planar polygon.
        let mut n = [0.0_f32; 3];
        for (i, &a) in corners.iter().enumerate() {
            let b = corners[(i + 1) % corners.len()];
            n = add(n, cross(a, b));
        }
        let mut corners = corners.to_vec();
        if dot(n, sub(centre, inside)) < 0.0 {
            corners.reverse();
            n = scale(n, -1.0);
        }
        let n = normalised(n);
        let p = self.primitive(colour);
        let base = p.positions.len() as u16;
        for &c in &corners {
            p.positions.push(c);
            p.normals.push(n);
        }
        for i in 1..corners.len() as u16 - 1 {
            p.indices.extend_from_slice(&[base, base + i, base + i + 1]);
        }
    }

    /// A box with its centre and half sizes along the axes.
    pub fn cuboid(&mut self, colour: [u8; 3], centre: V3, half: V3) {
        let [cx, cy, cz] = centre;
        let [hx, hy, hz] = half;
        let corner = |sx: f32, sy: f32, sz: f32| [cx + sx * hx, cy + sy * hy, cz + sz * hz];
        let faces = [
            [(1., -1., -1.), (1., 1., -1.), (1., 1., 1.), (1., -1., 1.)],
            [
                (-1., -1., -1.),
                (-1., 1., -1.),
                (-1., 1., 1.),
                (-1., -1., 1.),
            ],
            [(-1., 1., -1.), (1., 1., -1.), (1., 1., 1.), (-1., 1., 1.)],
            [
                (-1., -1., -1.),
                (1., -1., -1.),
                (1., -1., 1.),
                (-1., -1., 1.),
            ],
            [(-1., -1., 1.), (1., -1., 1.), (1., 1., 1.), (-1., 1., 1.)],
            [
                (-1., -1., -1.),
                (1., -1., -1.),
                (1., 1., -1.),
                (-1., 1., -1.),
            ],
        ];
        for f in faces {
            let corners = f.map(|(a, b, c)| corner(a, b, c));
            self.face(colour, &corners, centre);
        }
    }

    /// A straight bar of rectangular section from `from` to `to`: `width` along the unit
    /// vector `across` (perpendicular to the bar), `thickness` along the third direction.
    pub fn bar(
        &mut self,
        colour: [u8; 3],
        (from, to): (V3, V3),
        across: V3,
        width: f32,
        thickness: f32,
    ) {
        let along = normalised(sub(to, from));
        // `across` made perpendicular to the bar.
        let across = sub(across, scale(along, dot(across, along)));
        let w = scale(normalised(across), 0.5 * width);
        let t = scale(normalised(cross(along, across)), 0.5 * thickness);
        let at = |p: V3, sw: f32, st: f32| add(add(p, scale(w, sw)), scale(t, st));
        let centre = scale(add(from, to), 0.5);
        let ring = |p: V3| {
            [
                at(p, -1., -1.),
                at(p, 1., -1.),
                at(p, 1., 1.),
                at(p, -1., 1.),
            ]
        };
        let (a, b) = (ring(from), ring(to));
        for i in 0..4 {
            let j = (i + 1) % 4;
            self.face(colour, &[a[i], a[j], b[j], b[i]], centre);
        }
        self.face(colour, &a, centre);
        self.face(colour, &b, centre);
    }

    /// A cylinder of `radius` from `from` to `to` with `segments` sides: smooth sides (shared
    /// normals around it), flat ends.
    pub fn cylinder(&mut self, colour: [u8; 3], (from, to): (V3, V3), radius: f32, segments: u16) {
        let axis = normalised(sub(to, from));
        // Two unit vectors across the axis.
        let helper = if axis[2].abs() < 0.9 {
            [0.0, 0.0, 1.0]
        } else {
            [1.0, 0.0, 0.0]
        };
        let u = normalised(cross(axis, helper));
        let v = cross(axis, u);
        let radial = |k: u16| {
            let a = std::f32::consts::TAU * f32::from(k) / f32::from(segments);
            add(scale(u, a.cos()), scale(v, a.sin()))
        };
        let p = self.primitive(colour);
        let base = p.positions.len() as u16;
        for k in 0..segments {
            let r = radial(k);
            p.positions.push(add(from, scale(r, radius)));
            p.normals.push(r);
            p.positions.push(add(to, scale(r, radius)));
            p.normals.push(r);
        }
        for k in 0..segments {
            let (a0, a1) = (base + 2 * k, base + 2 * k + 1);
            let next = (k + 1) % segments;
            let (b0, b1) = (base + 2 * next, base + 2 * next + 1);
            // Counter-clockwise seen from outside: u → v turns about the axis.
            p.indices.extend_from_slice(&[a0, b0, b1, a0, b1, a1]);
        }
        let centre = scale(add(from, to), 0.5);
        let end = |c: V3| -> Vec<V3> {
            (0..segments)
                .map(|k| add(c, scale(radial(k), radius)))
                .collect()
        };
        self.face(colour, &end(from), centre);
        self.face(colour, &end(to), centre);
    }

    /// The smallest and largest coordinates of all vertices, or `None` for an empty mesh.
    pub fn bounds(&self) -> Option<(V3, V3)> {
        bounds(
            self.primitives
                .iter()
                .flat_map(|p| p.positions.iter().copied()),
        )
    }

    /// Number of triangles.
    pub fn triangles(&self) -> usize {
        self.primitives.iter().map(|p| p.indices.len() / 3).sum()
    }

    /// The mesh as a binary glTF 2.0 file named `name` (the glTF node's and mesh's name).
    pub fn to_glb(&self, name: &str) -> Vec<u8> {
        let mut bin: Vec<u8> = Vec::new();
        let mut views = Vec::new();
        let mut accessors = Vec::new();
        let mut primitives = Vec::new();
        let mut materials = Vec::new();
        let mut view = |bin: &mut Vec<u8>, bytes: &[u8], target: u32| -> usize {
            while !bin.len().is_multiple_of(4) {
                bin.push(0);
            }
            let offset = bin.len();
            bin.extend_from_slice(bytes);
            views.push(json!({
                "buffer": 0, "byteOffset": offset, "byteLength": bytes.len(), "target": target,
            }));
            views.len() - 1
        };
        for p in self.primitives.iter().filter(|p| !p.indices.is_empty()) {
            let floats = |vs: &[V3]| -> Vec<u8> {
                vs.iter().flatten().flat_map(|f| f.to_le_bytes()).collect()
            };
            const ARRAY_BUFFER: u32 = 34962;
            const ELEMENT_ARRAY_BUFFER: u32 = 34963;
            const FLOAT: u32 = 5126;
            const UNSIGNED_SHORT: u32 = 5123;
            let (lo, hi) = bounds(p.positions.iter().copied()).unwrap_or(([0.0; 3], [0.0; 3]));
            let pv = view(&mut bin, &floats(&p.positions), ARRAY_BUFFER);
            accessors.push(json!({
                "bufferView": pv, "componentType": FLOAT, "count": p.positions.len(),
                "type": "VEC3", "min": lo, "max": hi,
            }));
            let nv = view(&mut bin, &floats(&p.normals), ARRAY_BUFFER);
            accessors.push(json!({
                "bufferView": nv, "componentType": FLOAT, "count": p.normals.len(), "type": "VEC3",
            }));
            let indices: Vec<u8> = p.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
            let iv = view(&mut bin, &indices, ELEMENT_ARRAY_BUFFER);
            accessors.push(json!({
                "bufferView": iv, "componentType": UNSIGNED_SHORT, "count": p.indices.len(),
                "type": "SCALAR",
            }));
            let a = accessors.len();
            primitives.push(json!({
                "attributes": { "POSITION": a - 3, "NORMAL": a - 2 },
                "indices": a - 1,
                "material": materials.len(),
            }));
            let [r, g, b] = p.colour.map(srgb_to_linear);
            materials.push(json!({
                "pbrMetallicRoughness": {
                    "baseColorFactor": [r, g, b, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.8,
                },
            }));
        }
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let gltf = json!({
            "asset": { "version": "2.0", "generator": "ctsim (src/recording/glb.rs)" },
            "scene": 0,
            "scenes": [ { "nodes": [0] } ],
            "nodes": [ { "mesh": 0, "name": name } ],
            "meshes": [ { "name": name, "primitives": primitives } ],
            "materials": materials,
            "accessors": accessors,
            "bufferViews": views,
            "buffers": [ { "byteLength": bin.len() } ],
        });
        let mut text = gltf.to_string().into_bytes();
        while !text.len().is_multiple_of(4) {
            text.push(b' ');
        }
        let total = 12 + 8 + text.len() + 8 + bin.len();
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(text.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&text);
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
        out
    }
}

/// glTF's base colours are linear; the scene's colours are sRGB.
fn srgb_to_linear(c: u8) -> f64 {
    let c = f64::from(c) / 255.0;
    let linear = if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    };
    // Rounded, so that the JSON does not depend on the last bits of powf.
    (linear * 1e4).round() / 1e4
}

fn bounds(points: impl Iterator<Item = V3>) -> Option<(V3, V3)> {
    points.fold(None, |acc, p| {
        let (mut lo, mut hi) = acc.unwrap_or((p, p));
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
        Some((lo, hi))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_is_a_valid_glb_with_outward_faces() {
        let mut m = Mesh::new();
        m.cuboid([255, 0, 0], [1.0, 0.0, 0.0], [1.0, 2.0, 3.0]);
        assert_eq!(m.triangles(), 12);
        assert_eq!(m.bounds(), Some(([0.0, -2.0, -3.0], [2.0, 2.0, 3.0])));
        let p = &m.primitives[0];
        // Every triangle turns counter-clockwise seen from outside: its normal points away
        // from the centre.
        for t in p.indices.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| p.positions[t[k] as usize]);
            let n = cross(sub(b, a), sub(c, a));
            assert!(dot(n, sub(a, [1.0, 0.0, 0.0])) > 0.0);
        }
        let glb = m.to_glb("box");
        assert_eq!(&glb[0..4], b"glTF");
        assert_eq!(
            u32::from_le_bytes(glb[8..12].try_into().unwrap()) as usize,
            glb.len()
        );
        assert_eq!(glb.len() % 4, 0);
        assert_eq!(m.to_glb("box"), glb, "the same mesh gives the same bytes");
    }

    #[test]
    fn cylinder_sides_face_outwards() {
        let mut m = Mesh::new();
        m.cylinder([0, 0, 0], ([0.0, -1.0, 0.0], [0.0, 1.0, 0.0]), 0.5, 12);
        let p = &m.primitives[0];
        for t in p.indices.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| p.positions[t[k] as usize]);
            let n = cross(sub(b, a), sub(c, a));
            let centre = scale(add(add(a, b), c), 1.0 / 3.0);
            // The ends face along ±y, the sides away from the axis.
            let out = if n[1].abs() > 0.9 * dot(n, n).sqrt() {
                [0.0, centre[1], 0.0]
            } else {
                [centre[0], 0.0, centre[2]]
            };
            assert!(dot(n, out) > 0.0, "{t:?}");
        }
        let (lo, hi) = m.bounds().unwrap();
        assert!((hi[0] - 0.5).abs() < 1e-6 && (lo[2] + 0.5).abs() < 1e-3);
    }

    #[test]
    fn linear_colour_ends() {
        assert_eq!(srgb_to_linear(0), 0.0);
        assert_eq!(srgb_to_linear(255), 1.0);
        assert_eq!(srgb_to_linear(128), 0.2159);
    }
}
