//! glTF 2.0 binary (`.glb`) export of a mesh sequence: one mesh whose base
//! shape is frame 0 and which has one morph target per frame (target `k`
//! holds `frame k - frame 0`, so target 0 is zero), plus an animation of the
//! morph weights: at time `t_k` weight `k` is 1 and the others 0, linearly
//! interpolated in between — exactly the linear vertex motion between frames
//! that the library assumes. Blender imports the targets as shape keys,
//! three.js as morph attributes; both play the animation.
//!
//! Positions are stored as f32 (the only float type glTF allows for them).

use meshseq::geometry::Vec3;
use serde_json::{Value, json};

/// Frames per sequence time unit used for the animation clock (sequence
/// times are frame indices unless given otherwise).
pub const FRAMES_PER_SECOND: f64 = 24.0;

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;

/// The `.glb` bytes of the sequence: `positions` is `K x V` points
/// (frame-major), `times` has `K` increasing entries.
pub fn glb_bytes(positions: &[Vec3], triangles: &[[u32; 3]], times: &[f64], name: &str) -> Vec<u8> {
    let k = times.len();
    let v = positions.len() / k.max(1);
    let mut bin = BinBuilder::default();
    let mut accessors = Vec::new();
    let mut views = Vec::new();

    let base = &positions[..v];
    let (view, len) = bin.push_f32(base.iter().flatten().map(|&x| x as f32));
    views.push(buffer_view(view, len, Some(ARRAY_BUFFER)));
    accessors.push(vec3_accessor(
        views.len() - 1,
        base.iter().map(|&p| p.map(|x| x as f32)),
    ));

    let indices: Vec<u32> = triangles.iter().flatten().copied().collect();
    let (view, len) = bin.push_u32(&indices);
    views.push(buffer_view(view, len, Some(ELEMENT_ARRAY_BUFFER)));
    accessors.push(json!({
        "bufferView": views.len() - 1, "componentType": UNSIGNED_INT,
        "count": indices.len(), "type": "SCALAR",
    }));

    let mut targets = Vec::with_capacity(k);
    for f in 0..k {
        let delta: Vec<[f32; 3]> = positions[f * v..(f + 1) * v]
            .iter()
            .zip(base)
            .map(|(p, b)| [0, 1, 2].map(|d| (p[d] - b[d]) as f32))
            .collect();
        let (view, len) = bin.push_f32(delta.iter().flatten().copied());
        views.push(buffer_view(view, len, Some(ARRAY_BUFFER)));
        accessors.push(vec3_accessor(views.len() - 1, delta.iter().copied()));
        targets.push(json!({ "POSITION": accessors.len() - 1 }));
    }

    // Animation clock: seconds from the first frame.
    let clock: Vec<f32> = times
        .iter()
        .map(|t| ((t - times[0]) / FRAMES_PER_SECOND) as f32)
        .collect();
    let (view, len) = bin.push_f32(clock.iter().copied());
    views.push(buffer_view(view, len, None));
    accessors.push(json!({
        "bufferView": views.len() - 1, "componentType": FLOAT, "count": k, "type": "SCALAR",
        "min": [clock[0]], "max": [clock[k - 1]],
    }));
    let input = accessors.len() - 1;
    // Weights: K keyframes of K weights, the identity matrix.
    let weights = (0..k * k).map(|e| if e / k == e % k { 1.0f32 } else { 0.0 });
    let (view, len) = bin.push_f32(weights);
    views.push(buffer_view(view, len, None));
    accessors.push(json!({
        "bufferView": views.len() - 1, "componentType": FLOAT, "count": k * k, "type": "SCALAR",
    }));
    let output = accessors.len() - 1;

    let target_names: Vec<String> = (0..k).map(|f| format!("frame-{f:03}")).collect();
    let doc = json!({
        "asset": { "version": "2.0", "generator": concat!("meshseq-cli ", env!("CARGO_PKG_VERSION")) },
        "scene": 0,
        "scenes": [ { "nodes": [0] } ],
        "nodes": [ { "name": name, "mesh": 0 } ],
        "meshes": [ {
            "name": name,
            "primitives": [ {
                "attributes": { "POSITION": 0 },
                "indices": 1,
                "material": 0,
                "mode": 4,
                "targets": targets,
            } ],
            "weights": vec![0.0; k],
            "extras": { "targetNames": target_names },
        } ],
        "materials": [ {
            "name": "surface",
            "doubleSided": true,
            "pbrMetallicRoughness": {
                "baseColorFactor": [0.72, 0.74, 0.78, 1.0],
                "metallicFactor": 0.0, "roughnessFactor": 0.8,
            },
        } ],
        "animations": [ {
            "name": "sequence",
            "samplers": [ { "input": input, "output": output, "interpolation": "LINEAR" } ],
            "channels": [ { "sampler": 0, "target": { "node": 0, "path": "weights" } } ],
        } ],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [ { "byteLength": bin.bytes.len() } ],
    });
    container(&doc, bin.bytes)
}

/// The binary buffer being filled; every view starts 4-byte aligned.
#[derive(Default)]
struct BinBuilder {
    bytes: Vec<u8>,
}

impl BinBuilder {
    /// Appends f32 values; returns (offset, length in bytes).
    fn push_f32(&mut self, values: impl Iterator<Item = f32>) -> (usize, usize) {
        let start = self.bytes.len();
        values.for_each(|x| self.bytes.extend_from_slice(&x.to_le_bytes()));
        (start, self.bytes.len() - start)
    }

    fn push_u32(&mut self, values: &[u32]) -> (usize, usize) {
        let start = self.bytes.len();
        values
            .iter()
            .for_each(|x| self.bytes.extend_from_slice(&x.to_le_bytes()));
        (start, self.bytes.len() - start)
    }
}

fn buffer_view(offset: usize, length: usize, target: Option<u32>) -> Value {
    let mut v = json!({ "buffer": 0, "byteOffset": offset, "byteLength": length });
    if let Some(t) = target {
        v["target"] = json!(t);
    }
    v
}

/// A VEC3 float accessor with the min/max glTF requires for positions.
fn vec3_accessor(view: usize, points: impl Iterator<Item = [f32; 3]>) -> Value {
    let mut lo = [f32::MAX; 3];
    let mut hi = [f32::MIN; 3];
    let mut count = 0;
    for p in points {
        for d in 0..3 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
        count += 1;
    }
    json!({
        "bufferView": view, "componentType": FLOAT, "count": count, "type": "VEC3",
        "min": lo, "max": hi,
    })
}

/// The GLB container: 12-byte header, JSON chunk (space-padded), BIN chunk
/// (zero-padded), each chunk a multiple of 4 bytes.
fn container(doc: &Value, mut bin: Vec<u8>) -> Vec<u8> {
    let mut json = serde_json::to_vec(doc).expect("JSON of plain values");
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_frame_triangle_parses_back() {
        let positions = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 0.5],
            [1.0, 0.0, 0.5],
            [0.0, 1.0, 0.5],
        ];
        let bytes = glb_bytes(&positions, &[[0, 1, 2]], &[0.0, 1.0], "t");
        assert_eq!(bytes.len() % 4, 0);
        let gltf = gltf::Gltf::from_slice(&bytes).unwrap();
        let blob = gltf.blob.clone().unwrap();
        let mesh = gltf.meshes().next().unwrap();
        let prim = mesh.primitives().next().unwrap();
        let reader = prim.reader(|_| Some(&blob));
        let base: Vec<[f32; 3]> = reader.read_positions().unwrap().collect();
        assert_eq!(base[1], [1.0, 0.0, 0.0]);
        let targets: Vec<Vec<[f32; 3]>> = reader
            .read_morph_targets()
            .map(|(p, _, _)| p.unwrap().collect())
            .collect();
        assert_eq!(targets.len(), 2);
        assert_eq!(targets[1][2], [0.0, 0.0, 0.5]);
        assert_eq!(gltf.animations().count(), 1);
    }
}
