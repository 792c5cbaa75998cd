//! The operator on small randomly noised and randomly flipped sequences
//! (SPEC §3.4 rev 3): every sequence that passes validation gets an operator
//! with both duals at the default tolerance — never a quadrature failure —
//! and it is compared with the same sequence integrated at a 1000 times
//! tighter tolerance (100 or 10 times where rounding next to a spike does not
//! allow that; no comparison when none of those converges).
//!
//! Not asserted: that the mass and the spatial weights are within 1e-10
//! (SPEC error, `max |x - ref| / max |ref|`) of that reference. It does not
//! hold everywhere. Two seeds of the corpus are counterexamples found by
//! this target, both at beta 0.01, where the references at 1e-11 … 1e-14
//! agree with each other to 2e-16:
//! * `flip-spike-weights-6e-10-from-reference` (a bar of 7 x 2 segments, 3
//!   frames, one corner flipped in frame 2, noise 0.57 mean edge lengths
//!   along the normals): cotangent weights 6.0e-10 from the reference;
//! * `noise-mass-2e-10-from-reference` (7 x 5 segments, 3 frames, i.i.d.
//!   noise 0.29, no flip): mass 2.05e-10 from the reference.
//!
//! SPEC §3.4 rev 3's acceptance rule at 1e-10 accepts pieces whose error is
//! larger than their estimate there (in the first seed, one half interval
//! accepted whole at depth 0 with `|Q8 - Q4|` = 1.5e-11 while Q8 is 3.1e-9
//! off; docs/RELIABILITY.md). The errors are printed (on stderr) when
//! above 1e-10, so that a run shows how far they go.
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
        let (k, t, c) = (
            k as usize % frames,
            tris[f as usize % tris.len()],
            c as usize % 3,
        );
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
        // A tighter tolerance than the default is not what the library
        // promises to converge at: when none of them does (seen on noise of
        // 0.57 mean edge lengths at beta 10), there is no reference.
        let Some(fine) = [1e-13, 1e-12, 1e-11]
            .iter()
            .find_map(|&t| Laplacian::new(seq.clone(), &opts(t)).ok())
        else {
            eprintln!("{dual:?} beta {beta}: no reference converged");
            continue;
        };
        let (m, w) = (
            rel_err(lap.mass(), fine.mass()),
            rel_err(lap.spatial_weights(), fine.spatial_weights()),
        );
        assert!(
            m.is_finite() && w.is_finite(),
            "{dual:?} beta {beta}: m {m:e}, w {w:e}"
        );
        if m > 1e-10 || w > 1e-10 {
            eprintln!("{dual:?} beta {beta}: m {m:e}, w {w:e} from the reference");
        }
    }
});
