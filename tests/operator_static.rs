//! SPEC §4.1 items 1 and 2 (held frames): static sequences and held frames
//! reproduce the per-frame cotangent Laplacian exactly, at any beta.

mod common;
mod operator_support;

use std::sync::Arc;

use meshseq::BarShape;
use meshseq::{Laplacian, LaplacianOptions, MeshSequence, SpatialDual};
use operator_support::{
    barycentric_areas, block_offdiagonal, cotangent_weights, frame, normalised_cotangent, rel_err,
    with_frames,
};

/// "Exactly (to rounding)": the independent implementation measured <= 6.9e-13.
const ROUNDING: f64 = 1e-12;
const BETAS: [f64; 3] = [1e-4, 1.0, 1e4];

/// Checks identity 1 on `seq` (static: all frames equal, any times).
fn check_static(seq: Arc<MeshSequence>, name: &str) {
    let (v, nf) = (seq.n_vertices(), seq.n_frames());
    let t = seq.times().to_vec();
    let p0 = frame(&seq, 0);
    let c = cotangent_weights(&seq, &p0);
    let a = barycentric_areas(&seq, &p0);
    let lc = normalised_cotangent(&seq, &p0);
    let dt = |k: usize| t[k + 1] - t[k];
    for beta in BETAS {
        let opts = LaplacianOptions {
            beta,
            ..Default::default()
        };
        let lap = Laplacian::new(seq.clone(), &opts).unwrap();
        let sb = beta.sqrt();
        let mut worst = [0.0f64; 4];
        for k in 0..nf {
            let span =
                (if k > 0 { dt(k - 1) } else { 0.0 }) + (if k + 1 < nf { dt(k) } else { 0.0 });
            let m_ref: Vec<f64> = a.iter().map(|ai| sb * ai * span / 2.0).collect();
            let w_ref: Vec<f64> = c.iter().map(|ci| sb * ci * span / 2.0).collect();
            let e = c.len();
            worst[0] = worst[0].max(rel_err(&lap.mass()[k * v..(k + 1) * v], &m_ref));
            worst[1] = worst[1].max(rel_err(&lap.spatial_weights()[k * e..(k + 1) * e], &w_ref));
            worst[2] = worst[2].max(rel_err(&block_offdiagonal(&lap, k), &lc));
            if k + 1 < nf {
                let wt_ref: Vec<f64> = a.iter().map(|ai| ai / (sb * dt(k))).collect();
                worst[3] = worst[3].max(rel_err(
                    &lap.temporal_weights()[k * v..(k + 1) * v],
                    &wt_ref,
                ));
            }
        }
        eprintln!(
            "static {name} beta={beta:e}: errors m {:.1e}, w {:.1e}, L offdiag {:.1e}, wt {:.1e}",
            worst[0], worst[1], worst[2], worst[3]
        );
        for (what, err) in ["m", "w", "L^(k) offdiag", "wt"].iter().zip(worst) {
            assert!(err <= ROUNDING, "{name} beta={beta}: {what} error {err:e}");
        }
    }
}

/// `K` copies of frame 0 of `seq` at uneven times.
fn static_copy(seq: &MeshSequence, n_frames: usize) -> Arc<MeshSequence> {
    let p0 = frame(seq, 0);
    let times: Vec<f64> = (0..n_frames)
        .map(|k| k as f64 + 0.3 * (k * k % 3) as f64)
        .collect();
    with_frames(seq, &vec![p0; n_frames], Some(times))
}

#[test]
fn static_bar_is_the_cotangent_laplacian() {
    let bar = BarShape::default();
    check_static(static_copy(&bar.static_sequence(2).unwrap(), 5), "bar");
}

#[test]
fn static_shared_sequences_are_the_cotangent_laplacian() {
    for name in common::SEQUENCES {
        let Some(seq) = common::load_frames(name, 2) else {
            return;
        };
        check_static(static_copy(&seq, 4), name);
    }
}

/// Frames k-1, k, k+1 coincide inside a moving sequence: `L^(k)` off-diagonal
/// entries equal frame k's own, for both the cotangent and (vs the cotangent
/// reference) nothing else.
fn check_held(seq: &MeshSequence, name: &str) {
    // Moving frames 0, 1, then frame 2 held three times, then frames 3, 4.
    let frames = vec![
        frame(seq, 0),
        frame(seq, 1),
        frame(seq, 2),
        frame(seq, 2),
        frame(seq, 2),
        frame(seq, 3),
        frame(seq, 4),
    ];
    let held = with_frames(seq, &frames, None);
    let lc = normalised_cotangent(&held, &frames[3]);
    for beta in BETAS {
        let opts = LaplacianOptions {
            beta,
            ..Default::default()
        };
        let lap = Laplacian::new(held.clone(), &opts).unwrap();
        let err = rel_err(&block_offdiagonal(&lap, 3), &lc);
        // A moving frame is not its own cotangent Laplacian (a control).
        let moving = rel_err(
            &block_offdiagonal(&lap, 1),
            &normalised_cotangent(&held, &frames[1]),
        );
        eprintln!("held {name} beta={beta:e}: held frame {err:.1e}, moving frame {moving:.1e}");
        assert!(
            err <= ROUNDING,
            "{name} beta={beta}: held frame error {err:e}"
        );
        assert!(
            moving > 1e3 * ROUNDING,
            "{name}: moving frame unexpectedly exact ({moving:e})"
        );
    }
}

#[test]
fn held_frames_are_their_own_cotangent_laplacian() {
    let bar = BarShape::default();
    check_held(&bar.bending_sequence(5, 1.2).unwrap(), "bar");
    for name in common::SEQUENCES {
        let Some(seq) = common::load_frames(name, 5) else {
            return;
        };
        check_held(&seq, name);
    }
}

#[test]
fn barycentric_dual_of_a_static_sequence_is_positive_and_scales_with_sqrt_beta() {
    // Not an identity of SPEC §4.1, but its definition: for a static sequence
    // w = sqrt(beta) (dt-span/2) * sum_f |s_f| / l, independent of beta otherwise.
    let bar = BarShape::default();
    let seq = static_copy(&bar.static_sequence(2).unwrap(), 3);
    let opts = |beta| LaplacianOptions {
        beta,
        spatial_dual: SpatialDual::Barycentric,
        ..Default::default()
    };
    let w1 = Laplacian::new(seq.clone(), &opts(1.0)).unwrap();
    let w4 = Laplacian::new(seq.clone(), &opts(1e4)).unwrap();
    assert!(w1.spatial_weights().iter().all(|&w| w > 0.0));
    let scaled: Vec<f64> = w1.spatial_weights().iter().map(|w| 100.0 * w).collect();
    assert!(rel_err(w4.spatial_weights(), &scaled) <= ROUNDING);
}
