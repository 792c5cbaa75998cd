//! Property (SPEC §3.4 rev 3): on small randomly noised and randomly flipped
//! sequences, every sequence that passes validation gets an operator (no
//! quadrature failure, either dual), and its mass and cotangent weights are
//! within 1e-10 of the fine test-side reference.

mod operator_support;

use std::sync::Arc;

use meshseq::geometry::{Vec3, add, dot, scale, sub};
use meshseq::{
    BarShape, Laplacian, LaplacianOptions, MeshSequence, Noise, NoiseModel, NoiseRng,
    SequenceOptions, SpatialDual,
};
use operator_support::{reference_measures, rel_err};

/// Reflects corner `c` of triangle `t` across the line through the other two
/// corners: the triangle's normal reverses, its area is kept.
fn flip(p: &mut [Vec3], t: [u32; 3], c: usize) {
    let [o, a, b] = [t[c], t[(c + 1) % 3], t[(c + 2) % 3]].map(|v| v as usize);
    let e = sub(p[b], p[a]);
    let r = sub(p[o], p[a]);
    let foot = add(p[a], scale(dot(r, e) / dot(e, e), e));
    p[o] = sub(scale(2.0, foot), p[o]);
}

/// One random small sequence: a bending bar, noised, with a few flipped
/// triangles in random frames. `None` when it does not pass validation.
fn random_sequence(rng: &mut NoiseRng) -> (Option<MeshSequence>, usize) {
    let shape = BarShape {
        n_around: 4 + (rng.uniform() * 4.0) as usize,
        n_along: 3 + (rng.uniform() * 3.0) as usize,
        ..Default::default()
    };
    let frames = 2 + (rng.uniform() * 3.0) as usize;
    let clean = shape
        .bending_sequence(frames, 2.0 * rng.uniform())
        .expect("a valid bar");
    let noise = Noise {
        model: if rng.uniform() < 0.5 {
            NoiseModel::Isotropic
        } else {
            NoiseModel::AlongNormals
        },
        level: 0.05 + 0.55 * rng.uniform(),
        seed: rng.next_u64(),
    };
    let mut p: Vec<Vec3> = clean
        .positions()
        .iter()
        .zip(noise.offsets(&clean).unwrap())
        .map(|(&x, d)| add(x, d))
        .collect();
    let v = clean.n_vertices();
    let tris = clean.connectivity().triangles();
    let n_flips = (rng.uniform() * 3.0) as usize;
    for _ in 0..n_flips {
        let k = (rng.uniform() * frames as f64) as usize;
        let f = (rng.uniform() * tris.len() as f64) as usize;
        let c = (rng.uniform() * 3.0) as usize;
        flip(&mut p[k * v..(k + 1) * v], tris[f], c);
    }
    (
        clean.with_positions(p, SequenceOptions::default()).ok(),
        n_flips,
    )
}

#[test]
fn every_validated_noisy_sequence_gets_an_accurate_operator() {
    let mut rng = NoiseRng::new(2026);
    let (mut tried, mut built, mut flipped, mut worst) = (0, 0, 0, 0.0f64);
    for _ in 0..300 {
        tried += 1;
        let (seq, n_flips) = random_sequence(&mut rng);
        let Some(seq) = seq else { continue };
        let seq = Arc::new(seq);
        built += 1;
        if n_flips > 0 {
            flipped += 1;
        }
        let (m_ref, w_ref) = reference_measures(&seq);
        for dual in [SpatialDual::Cotangent, SpatialDual::Barycentric] {
            let opts = LaplacianOptions {
                spatial_dual: dual,
                ..Default::default()
            };
            let lap = Laplacian::new(seq.clone(), &opts).unwrap_or_else(|e| {
                panic!(
                    "{dual:?}, V={} K={}, {n_flips} flips: {e}",
                    seq.n_vertices(),
                    seq.n_frames()
                )
            });
            let m = rel_err(lap.mass(), &m_ref);
            let w = if dual == SpatialDual::Cotangent {
                rel_err(lap.spatial_weights(), &w_ref)
            } else {
                0.0
            };
            worst = worst.max(m).max(w);
            assert!(m <= 1e-10 && w <= 1e-10, "{dual:?}: w {w:e}, m {m:e}");
        }
    }
    eprintln!(
        "{built} of {tried} random noisy sequences validated ({flipped} with flips); worst error vs reference {worst:.1e}"
    );
    // The property was exercised on flipped sequences, not only on clean ones.
    assert!(
        built >= 100 && flipped >= 100,
        "{built} validated, {flipped} flipped"
    );
}
