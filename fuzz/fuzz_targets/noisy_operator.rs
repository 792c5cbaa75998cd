//! The operator on small randomly noised and randomly flipped sequences
//! (SPEC §3.4 rev 3): every sequence that passes validation gets an operator
//! with both duals — never a quadrature failure — and its mass and spatial
//! weights are within 1e-10 (SPEC error, `max |x - ref| / max |ref|`) of the
//! same sequence integrated at a 1000 times tighter tolerance (100 or 10
//! times where rounding next to a spike does not allow that).
#![no_main]

use std::sync::Arc;

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use meshseq::geometry::{add, dot, scale, sub};
use meshseq::{
    BarShape, Laplacian, LaplacianOptions, Noise, NoiseModel, Quadrature, SequenceOptions,
    SpatialDual,
};

#[derive(Arbitrary, Debug)]
struct Input {
    n_around: u8,
    n_along: u8,
    n_frames: u8,
    bend: u8,
    along_normals: bool,
    level: u8,
    seed: u64,
    /// (frame, triangle, corner) of each flip: the corner is reflected
    /// across the line of the other two.
    flips: Vec<(u8, u16, u8)>,
    beta_exponent: i8,
}

fn rel_err(x: &[f64], reference: &[f64]) -> f64 {
    let scale = reference.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    let diff = x
        .iter()
        .zip(reference)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    diff / scale
}

fuzz_target!(|input: Input| {
    let shape = BarShape {
        n_around: 3 + input.n_around as usize % 6,
        n_along: 2 + input.n_along as usize % 4,
        ..Default::default()
    };
    let frames = 2 + input.n_frames as usize % 3;
    // Bent far enough, the clean bar itself has triangles that collapse
    // between frames (a real degeneracy, refused by validation).
    let Ok(clean) = shape.bending_sequence(frames, f64::from(input.bend) / 64.0) else {
        return;
    };
    let noise = Noise {
        model: if input.along_normals {
            NoiseModel::AlongNormals
        } else {
            NoiseModel::Isotropic
        },
        // 0 .. 0.6 mean edge lengths.
        level: f64::from(input.level) / 255.0 * 0.6,
        seed: input.seed,
    };
    let mut p: Vec<_> = clean
        .positions()
        .iter()
        .zip(noise.offsets(&clean).expect("valid level"))
        .map(|(&x, d)| add(x, d))
        .collect();
    let v = clean.n_vertices();
    let tris = clean.connectivity().triangles();
    for &(k, f, c) in input.flips.iter().take(4) {
        let (k, t, c) = (k as usize % frames, tris[f as usize % tris.len()], c as usize % 3);
        let [o, a, b] = [t[c], t[(c + 1) % 3], t[(c + 2) % 3]].map(|i| k * v + i as usize);
        let e = sub(p[b], p[a]);
        let foot = add(p[a], scale(dot(sub(p[o], p[a]), e) / dot(e, e), e));
        p[o] = sub(scale(2.0, foot), p[o]);
    }
    let Ok(seq) = clean.with_positions(p, SequenceOptions::default()) else {
        return;
    };
    let seq = Arc::new(seq);
    let beta = 10f64.powi(i32::from(input.beta_exponent % 5));
    for dual in [SpatialDual::Cotangent, SpatialDual::Barycentric] {
        let opts = |tol| LaplacianOptions {
            beta,
            spatial_dual: dual,
            quadrature: Quadrature::Adaptive { tol },
            ..Default::default()
        };
        let lap = Laplacian::new(seq.clone(), &opts(Quadrature::DEFAULT_TOLERANCE))
            .unwrap_or_else(|e| panic!("{dual:?}, beta {beta}: a validated sequence failed: {e}"));
        // The reference: the tightest of 1000, 100 and 10 times the default
        // tolerance that converges. Next to a spike (a triangle flipping
        // between frames) the cotangent is only as accurate as the cross
        // product it divides by, and a tight acceptance asks pieces ~1e-9
        // wide for more than that: the bisections run out.
        let fine = [1e-13, 1e-12]
            .iter()
            .find_map(|&t| Laplacian::new(seq.clone(), &opts(t)).ok())
            .map_or_else(|| Laplacian::new(seq.clone(), &opts(1e-11)), Ok)
            .unwrap_or_else(|e| panic!("{dual:?}, beta {beta}: the reference failed: {e}"));
        let (m, w) = (
            rel_err(lap.mass(), fine.mass()),
            rel_err(lap.spatial_weights(), fine.spatial_weights()),
        );
        assert!(m <= 1e-10 && w <= 1e-10, "{dual:?} beta {beta}: m {m:e}, w {w:e}");
    }
});
