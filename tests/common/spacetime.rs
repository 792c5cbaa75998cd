//! A stand-in space-time stiffness and mass for factorisation tests and
//! benchmarks, with the pattern of the real operator (SPEC §4): frame-major
//! unknowns `k*V + i`, `V x V` spatial blocks holding each frame's own
//! cotangent weights, diagonal temporal couplings between frames `k` and
//! `k+1` weighted `1 / (1 + |motion|)`, diagonal = minus the row sum (so
//! `-W` is positive semi-definite with the constants as kernel). The mass is
//! each frame's barycentric vertex area.
//!
//! It is shared by `tests/factor.rs` and `benches/factor.rs`; once the real
//! operator exists, `meshseq::Laplacian::new(seq, &opts)?` gives
//! the same two arrays through `.stiffness()` and `.mass()`.
#![allow(dead_code)]

use std::sync::Arc;

use meshseq::MeshSequence;
use meshseq::geometry::{Vec3, cross, dot, norm, sub};
use meshseq::{CsrMatrix, SparsityPattern};

/// Stiffness `W` (`VK x VK`, negative semi-definite) and mass (`VK` entries).
pub struct SpaceTime {
    pub stiffness: CsrMatrix,
    pub mass: Vec<f64>,
    pub n_vertices: usize,
    pub n_frames: usize,
}

/// Cotangent of the angle between `u` and `v`.
fn cot(u: Vec3, v: Vec3) -> f64 {
    dot(u, v) / norm(cross(u, v))
}

/// The sorted one-rings (each vertex included in its own).
fn rings(seq: &MeshSequence) -> Vec<Vec<u32>> {
    let v = seq.n_vertices();
    let mut rings: Vec<Vec<u32>> = (0..v as u32).map(|i| vec![i]).collect();
    for &[a, b] in seq.connectivity().edges() {
        rings[a as usize].push(b);
        rings[b as usize].push(a);
    }
    for r in &mut rings {
        r.sort_unstable();
        r.dedup();
    }
    rings
}

/// Builds [`SpaceTime`] for `seq`; with `cut_after = Some(k)` the temporal
/// weights between frames `k` and `k+1` are explicit zeros (two components).
pub fn space_time(seq: &MeshSequence, cut_after: Option<usize>) -> SpaceTime {
    let (v, kf) = (seq.n_vertices(), seq.n_frames());
    let n = v * kf;
    let rings = rings(seq);
    let mut indptr = vec![0usize];
    let mut indices = Vec::new();
    for k in 0..kf {
        for (i, ring) in rings.iter().enumerate() {
            if k > 0 {
                indices.push(((k - 1) * v + i) as u32);
            }
            indices.extend(ring.iter().map(|&j| (k * v) as u32 + j));
            if k + 1 < kf {
                indices.push(((k + 1) * v + i) as u32);
            }
            indptr.push(indices.len());
        }
    }
    let pattern = Arc::new(SparsityPattern::new(n, indptr, indices).expect("valid pattern"));
    let mut values = vec![0.0; pattern.nnz()];
    let mut mass = vec![0.0; n];
    let add = |i: usize, j: usize, w: f64, values: &mut [f64]| {
        let p = pattern.position(i, j).expect("in pattern");
        values[p] += w;
    };
    for k in 0..kf {
        let x = seq.frame(k);
        for &[a, b, c] in seq.connectivity().triangles() {
            let (a, b, c) = (a as usize, b as usize, c as usize);
            for (p, q, r) in [(a, b, c), (b, c, a), (c, a, b)] {
                // Edge p-q, opposite corner r.
                let w = 0.5 * cot(sub(x[p], x[r]), sub(x[q], x[r]));
                add(k * v + p, k * v + q, w, &mut values);
                add(k * v + q, k * v + p, w, &mut values);
            }
            let area = 0.5 * norm(cross(sub(x[b], x[a]), sub(x[c], x[a])));
            for i in [a, b, c] {
                mass[k * v + i] += area / 3.0;
            }
        }
        if k + 1 < kf {
            let y = seq.frame(k + 1);
            for i in 0..v {
                let w = if cut_after == Some(k) {
                    0.0
                } else {
                    1.0 / (1.0 + norm(sub(y[i], x[i])))
                };
                add(k * v + i, (k + 1) * v + i, w, &mut values);
                add((k + 1) * v + i, k * v + i, w, &mut values);
            }
        }
    }
    for r in 0..n {
        let range = pattern.indptr()[r]..pattern.indptr()[r + 1];
        let off: f64 = range
            .clone()
            .filter(|&p| pattern.indices()[p] as usize != r)
            .map(|p| values[p])
            .sum();
        let d = pattern.position(r, r).expect("diagonal");
        values[d] = -off;
    }
    SpaceTime {
        stiffness: CsrMatrix::new(pattern, values).expect("values match pattern"),
        mass,
        n_vertices: v,
        n_frames: kf,
    }
}
