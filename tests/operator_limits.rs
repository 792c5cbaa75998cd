//! SPEC §4.1 items 2 and 3: large beta (`H -> sqrt(beta) dt`, `D` decaying like
//! `1/beta`, first-order convergence of `L^(k)` to frame k's cotangent Laplacian
//! under time refinement) and small beta (temporal coefficients dominating,
//! ratio growing like `(edge/motion)^2`).

mod common;
mod operator_support;

use std::sync::Arc;

use meshseq::BarShape;
use meshseq::geometry::{Vec3, add, norm, scale, sub};
use meshseq::{Laplacian, LaplacianOptions, MeshSequence};
use operator_support::{block_offdiagonal, frame, normalised_cotangent, rel_err, with_frames};

fn lap(seq: &Arc<MeshSequence>, beta: f64) -> Laplacian {
    let o = LaplacianOptions {
        beta,
        ..Default::default()
    };
    Laplacian::new(seq.clone(), &o).unwrap()
}

/// All `D^(k)` entries, frame-major.
fn all_d(l: &Laplacian) -> Vec<f64> {
    (0..l.sequence().n_frames() - 1)
        .flat_map(|k| l.temporal_block(k))
        .collect()
}

fn check_large_beta(seq: &Arc<MeshSequence>, name: &str) {
    let (b1, b2) = (1e7, 1e8);
    let (l1, l2) = (lap(seq, b1), lap(seq, b2));
    let (d1, d2) = (all_d(&l1), all_d(&l2));
    let worst_slope = d1
        .iter()
        .zip(&d2)
        .map(|(a, b)| ((b / a).ln() / (b2 / b1).ln() + 1.0).abs())
        .fold(0.0, f64::max);
    // H -> sqrt(beta) dt.
    let t = seq.times();
    let f = seq.n_triangles();
    let worst_h = l2
        .measures()
        .expect("DEC operator")
        .prism_lengths()
        .iter()
        .enumerate()
        .map(|(idx, h)| (h / (b2.sqrt() * (t[idx / f + 1] - t[idx / f])) - 1.0).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "large beta {name}: |slope(D) + 1| <= {worst_slope:.1e}, |H/(sqrt(beta) dt) - 1| <= {worst_h:.1e}"
    );
    assert!(
        worst_slope <= 1e-6,
        "{name}: D slope off by {worst_slope:e}"
    );
    assert!(
        worst_h <= 1e-6,
        "{name}: H/(sqrt(beta) dt) off by {worst_h:e}"
    );
}

#[test]
fn temporal_blocks_decay_like_one_over_beta() {
    let bar = Arc::new(BarShape::default().bending_sequence(5, 1.5).unwrap());
    check_large_beta(&bar, "bar");
    for name in common::SEQUENCES {
        let Some(seq) = common::load_frames(name, 5) else {
            return;
        };
        check_large_beta(&seq, name);
    }
}

/// `seq` with `r - 1` linearly interpolated frames inserted in every interval.
fn refined(seq: &MeshSequence, r: usize) -> Arc<MeshSequence> {
    let nf = seq.n_frames();
    let t = seq.times();
    let mut frames = Vec::new();
    let mut times = Vec::new();
    for k in 0..nf - 1 {
        for s in 0..r {
            let l = s as f64 / r as f64;
            frames.push(
                seq.frame(k)
                    .iter()
                    .zip(seq.frame(k + 1))
                    .map(|(&a, &b)| add(scale(1.0 - l, a), scale(l, b)))
                    .collect::<Vec<Vec3>>(),
            );
            times.push(t[k] + l * (t[k + 1] - t[k]));
        }
    }
    frames.push(frame(seq, nf - 1));
    times.push(t[nf - 1]);
    with_frames(seq, &frames, Some(times))
}

#[test]
fn spatial_blocks_converge_to_first_order_under_refinement() {
    // Large-beta limit on a smoothly bending bar.
    let beta = 1e12;
    let base = BarShape::default().bending_sequence(5, 1.0).unwrap();
    let original = normalised_cotangent(&base, base.frame(2));
    let levels = [1usize, 2, 4, 8, 16, 32];
    let mut at_original = Vec::new();
    let mut at_inserted = Vec::new();
    for &r in &levels {
        let seq = refined(&base, r);
        let l = lap(&seq, beta);
        at_original.push(rel_err(&block_offdiagonal(&l, 2 * r), &original));
        if r >= 2 {
            // The frame at t = 2.5, inserted from level 2 on.
            let k = 2 * r + r / 2;
            at_inserted.push(rel_err(
                &block_offdiagonal(&l, k),
                &normalised_cotangent(&seq, seq.frame(k)),
            ));
        }
    }
    let order = |e: &[f64]| {
        e.windows(2)
            .map(|w| (w[0] / w[1]).log2())
            .collect::<Vec<_>>()
    };
    let (o1, o2) = (order(&at_original), order(&at_inserted));
    let fmt = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.2e}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    eprintln!(
        "refinement r={levels:?}\n  original frame errors [{}] orders {o1:.3?}\n  inserted frame errors [{}] orders {o2:.3?}",
        fmt(&at_original),
        fmt(&at_inserted)
    );
    // First order at the original frames (SPEC measured 0.98-1.06): the error is
    // c1 h + c2 h^2, so the observed order rises towards 1; the finest two
    // levels must be within 0.05 of it. Second order at inserted frames.
    assert!(
        o1.windows(2).all(|w| w[0] < w[1] + 1e-3),
        "orders {o1:?} do not settle"
    );
    for o in &o1[o1.len() - 2..] {
        assert!((o - 1.0).abs() <= 0.05, "order {o} at an original frame");
    }
    for o in &o2[1..] {
        assert!((o - 2.0).abs() <= 0.2, "order {o} at an inserted frame");
    }
}

/// Mean of `D^(k)` over the ratio to the mean `|L^(k)|` off-diagonal entry.
fn temporal_dominance(l: &Laplacian) -> f64 {
    let nf = l.sequence().n_frames();
    let d = all_d(l);
    let d_mean = d.iter().sum::<f64>() / d.len() as f64;
    let off: Vec<f64> = (0..nf)
        .flat_map(|k| block_offdiagonal(l, k))
        .map(f64::abs)
        .collect();
    d_mean / (off.iter().sum::<f64>() / off.len() as f64)
}

/// Frames `p0 + eps k delta`, `k = 0..3`.
fn small_motion(base: &MeshSequence, p0: &[Vec3], delta: &[Vec3], eps: f64) -> Arc<MeshSequence> {
    let frames: Vec<Vec<Vec3>> = (0..3)
        .map(|k| {
            p0.iter()
                .zip(delta)
                .map(|(&p, &d)| add(p, scale(eps * k as f64, d)))
                .collect()
        })
        .collect();
    with_frames(base, &frames, None)
}

fn check_small_beta(base: &MeshSequence, p0: &[Vec3], delta: &[Vec3], name: &str) {
    let min_move = delta.iter().map(|&d| norm(d)).fold(f64::INFINITY, f64::min);
    let (e1, e2) = (1e-4, 1e-5);
    // beta dt^2 far below the smallest squared motion.
    let beta = 1e-12 * (e2 * min_move).powi(2);
    let r1 = temporal_dominance(&lap(&small_motion(base, p0, delta, e1), beta));
    let r2 = temporal_dominance(&lap(&small_motion(base, p0, delta, e2), beta));
    let slope = (r2 / r1).ln() / (e1 / e2).ln();
    eprintln!(
        "small beta {name}: ratio {r1:.3e} at eps {e1:e}, {r2:.3e} at eps {e2:e}, slope {slope:.5}"
    );
    assert!(
        r2 > 1e6,
        "{name}: temporal coefficients do not dominate ({r2:e})"
    );
    assert!((slope - 2.0).abs() <= 1e-3, "{name}: slope {slope}");
}

#[test]
fn temporal_coefficients_dominate_at_small_beta() {
    let bar = BarShape::default().bending_sequence(2, 1.0).unwrap();
    let (p0, p1) = (frame(&bar, 0), frame(&bar, 1));
    let delta: Vec<Vec3> = p1
        .iter()
        .zip(&p0)
        .enumerate()
        .map(|(i, (&b, &a))| add(sub(b, a), [0.01 * (i % 7) as f64, 0.02, -0.01]))
        .collect();
    check_small_beta(&bar, &p0, &delta, "bar");
    for name in common::SEQUENCES {
        let Some(seq) = common::load_frames(name, 2) else {
            return;
        };
        let (p0, p1) = (frame(&seq, 0), frame(&seq, 1));
        // The real motion between frames 0 and 1, plus a small uniform drift so that every vertex moves.
        let delta: Vec<Vec3> = p1
            .iter()
            .zip(&p0)
            .map(|(&b, &a)| add(sub(b, a), [1e-3, 2e-3, 0.0]))
            .collect();
        check_small_beta(&seq, &p0, &delta, name);
    }
}
