//! Independent reference computations for the operator tests: per-frame
//! cotangent stiffness from edge lengths (law of cosines), barycentric areas,
//! synthetic sequences and error measures. Nothing here calls the library's
//! dual or quadrature code.
#![allow(dead_code)]

use std::sync::Arc;

use meshseq::geometry::{Vec3, cross, dot, norm, sub};
use meshseq::{Laplacian, MeshSequence, SequenceOptions};

/// SPEC's error: `max |x - ref| / max |ref|`.
pub fn rel_err(x: &[f64], reference: &[f64]) -> f64 {
    assert_eq!(x.len(), reference.len());
    let scale = reference.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    let diff = x
        .iter()
        .zip(reference)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    diff / scale
}

fn area(p: [Vec3; 3]) -> f64 {
    0.5 * norm(cross(sub(p[1], p[0]), sub(p[2], p[0])))
}

/// Per-edge cotangent weight `C_e = sum over triangles of cot(opposite angle)/2`,
/// with `cot = (b^2 + c^2 - a^2) / (4 A)` (law of cosines).
pub fn cotangent_weights(seq: &MeshSequence, frame: &[Vec3]) -> Vec<f64> {
    let conn = seq.connectivity();
    let mut c = vec![0.0; conn.n_edges()];
    for (f, t) in conn.triangles().iter().enumerate() {
        let p = t.map(|v| frame[v as usize]);
        let a = area(p);
        let sq: Vec<f64> = (0..3)
            .map(|k| {
                let e = sub(p[(k + 2) % 3], p[(k + 1) % 3]);
                dot(e, e)
            })
            .collect();
        for k in 0..3 {
            let cot = (sq[(k + 1) % 3] + sq[(k + 2) % 3] - sq[k]) / (4.0 * a);
            c[conn.triangle_edges()[f][k] as usize] += cot / 2.0;
        }
    }
    c
}

/// Barycentric vertex areas `A_i = sum over incident triangles of A_f / 3`.
pub fn barycentric_areas(seq: &MeshSequence, frame: &[Vec3]) -> Vec<f64> {
    let mut a = vec![0.0; seq.n_vertices()];
    for t in seq.connectivity().triangles() {
        let af = area(t.map(|v| frame[v as usize]));
        for &v in t {
            a[v as usize] += af / 3.0;
        }
    }
    a
}

/// Off-diagonal entries of `A^-1/2 C A^-1/2` per edge: frame's own normalised
/// cotangent Laplacian.
pub fn normalised_cotangent(seq: &MeshSequence, frame: &[Vec3]) -> Vec<f64> {
    let (c, a) = (cotangent_weights(seq, frame), barycentric_areas(seq, frame));
    seq.connectivity()
        .edges()
        .iter()
        .zip(&c)
        .map(|(&[i, j], &w)| w / (a[i as usize] * a[j as usize]).sqrt())
        .collect()
}

/// Off-diagonal entries of the spatial block `L^(k)` per edge (edge order).
pub fn block_offdiagonal(lap: &Laplacian, k: usize) -> Vec<f64> {
    let block = lap.spatial_block(k);
    lap.sequence()
        .connectivity()
        .edges()
        .iter()
        .map(|&[i, j]| block.get(i as usize, j as usize))
        .collect()
}

/// A sequence with the given frames (each `V` points) on `base`'s connectivity.
pub fn with_frames(
    base: &MeshSequence,
    frames: &[Vec<Vec3>],
    times: Option<Vec<f64>>,
) -> Arc<MeshSequence> {
    let positions = frames.iter().flatten().copied().collect();
    Arc::new(
        MeshSequence::with_connectivity(
            base.connectivity().clone(),
            frames.len(),
            positions,
            times,
            SequenceOptions::default(),
        )
        .expect("valid sequence"),
    )
}

/// Frame `k` of `seq` as an owned vector.
pub fn frame(seq: &MeshSequence, k: usize) -> Vec<Vec3> {
    seq.frame(k).to_vec()
}

/// Small deterministic pseudo-random numbers (xorshift), uniform in [0, 1).
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [-1, 1).
    pub fn signed(&mut self) -> f64 {
        2.0 * self.next() - 1.0
    }
    pub fn vec3(&mut self) -> Vec3 {
        [self.signed(), self.signed(), self.signed()]
    }
}

/// An `n x n` grid of squares split into triangles, on `V = (n+1)^2` vertices.
pub fn grid_triangles(n: usize) -> Vec<[u32; 3]> {
    let id = |r: usize, c: usize| (r * (n + 1) + c) as u32;
    let mut t = Vec::new();
    for r in 0..n {
        for c in 0..n {
            t.push([id(r, c), id(r, c + 1), id(r + 1, c + 1)]);
            t.push([id(r, c), id(r + 1, c + 1), id(r + 1, c)]);
        }
    }
    t
}

/// The `n`-point Gauss–Legendre rule on `[-1, 1]` (nodes increasing), by
/// Newton's method on the Legendre polynomial: independent of the library's
/// own nodes.
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut nodes, mut weights) = (vec![0.0; n], vec![0.0; n]);
    for i in 0..n {
        // Chebyshev-like start, then Newton on P_n.
        let mut x = -(std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                (p0, p1) = (p1, p2);
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let step = p1 / dp;
            x -= step;
            if step.abs() < 1e-16 {
                break;
            }
        }
        nodes[i] = x;
        weights[i] = 2.0 / ((1.0 - x * x) * dp * dp);
    }
    (nodes, weights)
}

/// `sum_q w_q f(x_q)` of a rule from [`gauss_legendre`] for `N` components on `[a, b]`.
pub fn integrate<const N: usize>(
    rule: &(Vec<f64>, Vec<f64>),
    f: &impl Fn(f64) -> [f64; N],
    a: f64,
    b: f64,
) -> [f64; N] {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    let mut sum = [0.0; N];
    for (&x, &w) in rule.0.iter().zip(&rule.1) {
        let v = f(mid + half * x);
        for c in 0..N {
            sum[c] += w * v[c];
        }
    }
    sum.map(|s| s * half)
}
