//! Independent reference computations for the operator tests: per-frame
//! cotangent stiffness from edge lengths (law of cosines), barycentric areas,
//! synthetic sequences and error measures. Nothing here calls the library's
//! dual or quadrature code.
#![allow(dead_code)]

use std::sync::Arc;

use meshseq::geometry::{Vec3, cross, dot, norm, sub};
use meshseq::{Laplacian, MeshSequence, SequenceOptions};
use rayon::prelude::*;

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

/// Test-side reference for one triangle's half interval: `[int A, int cot_c/2]`
/// by recursive bisection of a 16-node Gauss–Legendre rule until two levels
/// agree to an absolute `1e-12 * (width / 1/2)` or to the rounding floor
/// `100 eps int s (1 + 4 s)`, `s = (l0^2+l1^2+l2^2)/(8A)`, of the piece
/// (cotangents by the law of cosines from interpolated positions; the factor
/// `1 + 4 s` is the amplification of the cotangent's rounding by the area's,
/// which matters only where a triangle nearly collapses or flips). The rounding floor matters near a cotangent spike,
/// where no width-proportional criterion converges: the library's relative
/// rule cannot be tightened much below its default either (at 1e-12 it no
/// longer converges on elastic-cow).
pub fn reference_half(q0: [Vec3; 3], q1: [Vec3; 3], l0: f64, l1: f64) -> [f64; 4] {
    // Relative to corner 0, so that rounding is relative to the edges, not to
    // the distance from the origin (the difference is exact math, p_c - p_0
    // interpolates linearly too).
    let local = |q: [Vec3; 3]| q.map(|p| [p[0] - q[0][0], p[1] - q[0][1], p[2] - q[0][2]]);
    let (q0, q1) = (local(q0), local(q1));
    let f = |l: f64| {
        let p = [0, 1, 2].map(|c| [0, 1, 2].map(|x| (1.0 - l) * q0[c][x] + l * q1[c][x]));
        let e = |i: usize, j: usize| [p[j][0] - p[i][0], p[j][1] - p[i][1], p[j][2] - p[i][2]];
        let sq = |v: Vec3| dot(v, v);
        let n = cross(e(0, 1), e(0, 2));
        let area = 0.5 * norm(n);
        let len2 = [sq(e(1, 2)), sq(e(2, 0)), sq(e(0, 1))];
        let cot = |c: usize| (len2[(c + 1) % 3] + len2[(c + 2) % 3] - len2[c]) / (4.0 * area);
        // Scale of the terms each value is computed from (its rounding is
        // relative to it), times the amplification by the area's own rounding
        // (relative error ~ eps l^2 / A) where the triangle nearly collapses
        // or flips: cot = X / (4A) then errs by ~ |cot| eps l^2 / A as well.
        let scale = (len2[0] + len2[1] + len2[2]) / (8.0 * area);
        let terms = scale * (1.0 + 4.0 * scale);
        [
            area,
            cot(0) / 2.0,
            cot(1) / 2.0,
            cot(2) / 2.0,
            area,
            terms,
            terms,
            terms,
        ]
    };
    let g = gauss_legendre(16);
    fn refine(
        g: &(Vec<f64>, Vec<f64>),
        f: &impl Fn(f64) -> [f64; 8],
        a: f64,
        b: f64,
        whole: [f64; 8],
        depth: u32,
    ) -> [f64; 4] {
        let m = 0.5 * (a + b);
        let (left, right) = (integrate(g, f, a, m), integrate(g, f, m, b));
        let fine: [f64; 4] = [0, 1, 2, 3].map(|c| left[c] + right[c]);
        // Rounding floor: 100 eps times the integral of the terms' scale over the piece.
        let ok = (0..4).all(|c| {
            (fine[c] - whole[c]).abs()
                <= (1e-12 * (b - a) / 0.5).max(100.0 * f64::EPSILON * whole[4 + c])
        });
        if ok || depth == 40 {
            assert!(
                ok,
                "reference did not converge on [{a}, {b}]: fine {fine:?} whole {whole:?}"
            );
            return fine;
        }
        let (l, r) = (
            refine(g, f, a, m, left, depth + 1),
            refine(g, f, m, b, right, depth + 1),
        );
        [0, 1, 2, 3].map(|c| l[c] + r[c])
    }
    refine(&g, &f, l0, l1, integrate(&g, &f, l0, l1), 0)
}

/// Reference mass and cotangent weights of `seq` (beta = 1) from [`reference_half`].
pub fn reference_measures(seq: &MeshSequence) -> (Vec<f64>, Vec<f64>) {
    let (v, nf, nt) = (seq.n_vertices(), seq.n_frames(), seq.n_triangles());
    let conn = seq.connectivity();
    let ne = conn.n_edges();
    let t = seq.times();
    let halves: Vec<[[f64; 4]; 2]> = (0..(nf - 1) * nt)
        .into_par_iter()
        .map(|idx| {
            let (k, f) = (idx / nt, idx % nt);
            let tri = conn.triangles()[f];
            let (q0, q1) = (
                tri.map(|x| seq.frame(k)[x as usize]),
                tri.map(|x| seq.frame(k + 1)[x as usize]),
            );
            [
                reference_half(q0, q1, 0.0, 0.5),
                reference_half(q0, q1, 0.5, 1.0),
            ]
        })
        .collect();
    let h = |k: usize, i: usize| {
        let d = [0, 1, 2].map(|x| seq.frame(k + 1)[i][x] - seq.frame(k)[i][x]);
        ((t[k + 1] - t[k]).powi(2) + dot(d, d)).sqrt()
    };
    let (mut m, mut w) = (vec![0.0; nf * v], vec![0.0; nf * ne]);
    for k in 0..nf - 1 {
        for (f, tri) in conn.triangles().iter().enumerate() {
            let big_h = tri.iter().map(|&i| h(k, i as usize)).sum::<f64>() / 3.0;
            for (half, frame) in [(0, k), (1, k + 1)] {
                let r = halves[k * nt + f][half];
                for &i in tri {
                    m[frame * v + i as usize] += big_h * r[0] / 3.0;
                }
                for c in 0..3 {
                    w[frame * ne + conn.triangle_edges()[f][c] as usize] += big_h * r[1 + c];
                }
            }
        }
    }
    (m, w)
}
