//! The comparison weightings of the operator (paper §5.5): the uniform
//! operator's entries exactly, the Gaussian temporal band and its generalised
//! pattern and nnz, pattern sharing, refused parameters, band accessors.

use std::sync::Arc;

use meshseq::space_time_pattern;
use meshseq::{DEFAULT_GAUSSIAN_RADIUS, DEFAULT_GAUSSIAN_SIGMA, TemporalBand};
use meshseq::{ErrorKind, Laplacian, LaplacianOptions, MeshSequence, Weighting};

#[path = "common/weighting.rs"]
mod weighting_common;
use weighting_common::{bending, gaussian, graded_bar, with};

/// `V K + 2 E K + 2 V sum_{d=1..R} (K - d)`.
fn band_nnz(seq: &MeshSequence, radius: usize) -> usize {
    let (v, k, e) = (
        seq.n_vertices(),
        seq.n_frames(),
        seq.connectivity().n_edges(),
    );
    v * k + 2 * e * k + 2 * v * (1..=radius).map(|d| k - d).sum::<usize>()
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// Exact symmetry of the stored values.
fn assert_symmetric(lap: &Laplacian) {
    for m in [lap.stiffness(), lap.symmetric()] {
        assert!(m.pattern().is_symmetric());
        assert_eq!(bits(m.values()), bits(m.transpose(true).values()));
    }
}

/// Degree of every vertex in the mesh.
fn degrees(seq: &MeshSequence) -> Vec<usize> {
    let mut deg = vec![0; seq.n_vertices()];
    for &[i, j] in seq.connectivity().edges() {
        deg[i as usize] += 1;
        deg[j as usize] += 1;
    }
    deg
}

#[test]
fn uniform_operator_entries_are_exactly_one() {
    let seq = bending(5);
    let (v, nf) = (seq.n_vertices(), seq.n_frames());
    let lap = Laplacian::new(seq.clone(), &with(Weighting::Uniform)).unwrap();
    assert_eq!(lap.band().radius(), 1);
    assert!(lap.measures().is_none());
    assert_eq!(lap.quadrature_stats(), Default::default());
    assert!(lap.spatial_weights().iter().all(|&w| w == 1.0));
    assert_eq!(lap.temporal_weights().len(), (nf - 1) * v);
    assert!(lap.temporal_weights().iter().all(|&w| w == 1.0));
    assert_eq!(lap.mass().len(), v * nf);
    assert!(lap.mass().iter().all(|&m| m == 1.0));
    let w = lap.stiffness();
    assert_eq!(w.nnz(), band_nnz(&seq, 1));
    let deg = degrees(&seq);
    for k in 0..nf {
        for &[i, j] in seq.connectivity().edges() {
            let (a, b) = (k * v + i as usize, k * v + j as usize);
            assert_eq!((w.get(a, b), w.get(b, a)), (1.0, 1.0));
        }
        for (i, &di) in deg.iter().enumerate() {
            let a = k * v + i;
            if k + 1 < nf {
                assert_eq!(w.get(a, a + v), 1.0);
                assert_eq!(w.get(a + v, a), 1.0);
            }
            let temporal = usize::from(k > 0) + usize::from(k + 1 < nf);
            assert_eq!(w.get(a, a), -((di + temporal) as f64));
        }
    }
    // W 1 = 0 exactly: every row sums small integers.
    let mut y = vec![f64::NAN; v * nf];
    w.mul_dense(&vec![1.0; v * nf], &mut y, 1).unwrap();
    assert!(y.iter().all(|&r| r == 0.0), "W 1 = {y:?}");
    assert_symmetric(&lap);
    // Mass 1: L = Delta_u = W.
    assert_eq!(bits(lap.symmetric().values()), bits(w.values()));
    assert_eq!(bits(lap.unsymmetric().values()), bits(w.values()));
}

#[test]
fn uniform_weights_use_no_geometry_and_no_beta() {
    let moving = bending(4);
    let still = Arc::new(graded_bar().static_sequence(4).unwrap());
    let reference = Laplacian::new(moving.clone(), &with(Weighting::Uniform)).unwrap();
    for (seq, beta) in [(&moving, 1e-3), (&moving, 1e3), (&still, 1.0)] {
        for weighting in [Weighting::Uniform, gaussian(0.7, 2)] {
            let opts = LaplacianOptions {
                beta,
                ..with(weighting)
            };
            let a = Laplacian::new(seq.clone(), &opts).unwrap();
            let b = Laplacian::new(moving.clone(), &with(weighting)).unwrap();
            assert_eq!(bits(a.stiffness().values()), bits(b.stiffness().values()));
            assert_eq!(a.mass(), b.mass());
        }
    }
    // The DEC operator of the same sequence does depend on beta (sanity of the above).
    let d1 = Laplacian::new(moving.clone(), &with(Weighting::Dec)).unwrap();
    let d2 = d1
        .with_options(&LaplacianOptions {
            beta: 4.0,
            ..with(Weighting::Dec)
        })
        .unwrap();
    assert_ne!(bits(d1.temporal_weights()), bits(d2.temporal_weights()));
    assert_ne!(bits(reference.mass()), bits(d1.mass()));
}

#[test]
fn gaussian_band_entries_and_generalised_nnz() {
    let seq = bending(6);
    let (v, nf) = (seq.n_vertices(), seq.n_frames());
    let (sigma, radius) = (0.8, 3);
    let lap = Laplacian::new(seq.clone(), &with(gaussian(sigma, radius))).unwrap();
    let w = lap.stiffness();
    assert_eq!(lap.band().radius(), 3);
    assert_eq!(w.nnz(), band_nnz(&seq, 3));
    assert_eq!(
        lap.temporal_weights().len(),
        v * ((nf - 1) + (nf - 2) + (nf - 3))
    );
    let weight = |d: usize| (-((d * d) as f64) / (2.0 * sigma * sigma)).exp();
    // exp(-d^2 / (2 sigma^2)) at d = 1, 2, 3: 0.458, 0.0439, 0.000876.
    assert!((weight(1) - 0.457_833_361_771_614).abs() < 1e-15);
    for d in 1..=radius {
        let at = lap.temporal_weights_at(d);
        assert_eq!(at.len(), (nf - d) * v);
        assert!(at.iter().all(|&x| x == weight(d)), "offset {d}");
    }
    let deg = degrees(&seq);
    let p = w.pattern();
    for k in 0..nf {
        for (i, &di) in deg.iter().enumerate() {
            let a = k * v + i;
            for d in 1..=radius {
                if k + d < nf {
                    let b = (k + d) * v + i;
                    assert_eq!((w.get(a, b), w.get(b, a)), (weight(d), weight(d)));
                }
            }
            // Nothing beyond the band.
            if k + radius + 1 < nf {
                assert_eq!(p.position(a, a + (radius + 1) * v), None);
            }
            // The diagonal is minus the row's off-diagonal sum.
            let row = &w.values()[p.indptr()[a]..p.indptr()[a + 1]];
            let off: f64 = row.iter().sum::<f64>() - w.get(a, a);
            let temporal: f64 = (1..=radius)
                .filter(|&d| d <= k)
                .map(weight)
                .chain((1..=radius).filter(|&d| k + d < nf).map(weight))
                .sum();
            let want = di as f64 + temporal;
            assert!((off - want).abs() <= 8.0 * f64::EPSILON * want, "row {a}");
            assert!((w.get(a, a) + want).abs() <= 8.0 * f64::EPSILON * want);
        }
    }
    let mut y = vec![0.0; v * nf];
    w.mul_dense(&vec![1.0; v * nf], &mut y, 1).unwrap();
    let worst = y.iter().map(|x| x.abs()).fold(0.0, f64::max);
    assert!(worst <= 16.0 * f64::EPSILON, "|W 1| = {worst:e}");
    assert_symmetric(&lap);
    // Blocks of L read from the band layout.
    for k in 0..nf {
        let block = lap.spatial_block(k);
        for &[i, j] in seq.connectivity().edges() {
            let (i, j) = (i as usize, j as usize);
            assert_eq!(block.get(i, j), lap.symmetric().get(k * v + i, k * v + j));
        }
        for i in 0..v {
            assert_eq!(block.get(i, i), lap.symmetric().get(k * v + i, k * v + i));
        }
        for d in (1..=radius).filter(|&d| k + d < nf) {
            let dk = lap.temporal_block_at(k, d);
            for (i, &x) in dk.iter().enumerate() {
                assert_eq!(x, lap.symmetric().get(k * v + i, (k + d) * v + i));
                assert_eq!(x, weight(d));
            }
        }
        if k + 1 < nf {
            assert_eq!(lap.temporal_block(k), lap.temporal_block_at(k, 1));
        }
    }
}

#[test]
fn band_radius_is_clamped_to_the_frames_that_exist() {
    let seq = bending(4);
    let lap = Laplacian::new(seq.clone(), &with(gaussian(1.0, 10))).unwrap();
    assert_eq!(lap.band().radius(), 3);
    assert_eq!(lap.stiffness().nnz(), band_nnz(&seq, 3));
    // radius 5 and 10 give the same band on 4 frames: the pattern is reused.
    let other = lap.with_options(&with(gaussian(2.0, 5))).unwrap();
    assert!(Arc::ptr_eq(lap.pattern(), other.pattern()));
}

#[test]
fn accessors_of_offsets_outside_the_band_refuse() {
    let seq = bending(5);
    let lap = Laplacian::new(seq.clone(), &with(gaussian(1.0, 2))).unwrap();
    let panics = |f: &dyn Fn()| std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).is_err();
    assert!(panics(&|| {
        lap.temporal_weights_at(3);
    }));
    assert!(panics(&|| {
        lap.temporal_weights_at(0);
    }));
    assert!(panics(&|| {
        lap.temporal_block_at(0, 3);
    }));
    // Frames 3 and 3+2 = 5 do not exist (K = 5).
    assert!(panics(&|| {
        lap.temporal_block_at(3, 2);
    }));
    assert_eq!(lap.temporal_block_at(2, 2).len(), seq.n_vertices());
    let dec = Laplacian::new(seq, &with(Weighting::Dec)).unwrap();
    assert!(panics(&|| {
        dec.temporal_weights_at(2);
    }));
}

#[test]
fn the_pattern_is_shared_per_connectivity_and_band() {
    let seq = bending(5);
    let conn = seq.connectivity();
    let dec = Laplacian::new(seq.clone(), &with(Weighting::Dec)).unwrap();
    let uniform = dec.with_options(&with(Weighting::Uniform)).unwrap();
    assert!(Arc::ptr_eq(dec.pattern(), uniform.pattern()));
    let g1 = dec.with_options(&with(gaussian(1.0, 2))).unwrap();
    assert!(!Arc::ptr_eq(dec.pattern(), g1.pattern()));
    assert_eq!(**g1.pattern(), *space_time_pattern(conn, 5, 2).unwrap());
    assert_eq!(**dec.pattern(), *space_time_pattern(conn, 5, 1).unwrap());
    let g2 = g1.with_options(&with(gaussian(3.0, 2))).unwrap();
    assert!(Arc::ptr_eq(g1.pattern(), g2.pattern()));
    // Back to radius 1 from a radius-2 operator: the radius-1 pattern.
    let back = g1.with_options(&with(Weighting::Dec)).unwrap();
    assert_eq!(**back.pattern(), **dec.pattern());
    assert_eq!(back.stiffness(), dec.stiffness());
    // Another sequence with the same connectivity: the same pattern.
    let still = Arc::new(graded_bar().static_sequence(5).unwrap());
    let g3 = Laplacian::new(still, &with(gaussian(1.0, 2))).unwrap();
    assert_eq!(**g3.pattern(), **g1.pattern());
    assert!(space_time_pattern(conn, 5, 0).is_err());
}

#[test]
fn bad_sigma_and_radius_are_refused() {
    let seq = bending(3);
    for sigma in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = Laplacian::new(seq.clone(), &with(gaussian(sigma, 2))).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidArgument);
        assert!(e.message().contains("sigma"), "{}", e.message());
    }
    let e = Laplacian::new(seq.clone(), &with(gaussian(1.0, 0))).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidArgument);
    assert!(e.message().contains("radius"), "{}", e.message());
    let lap = Laplacian::new(seq.clone(), &with(Weighting::Dec)).unwrap();
    let e = lap.with_options(&with(gaussian(1.0, 0))).unwrap_err();
    assert!(e.message().contains("radius"), "{}", e.message());
    assert!(TemporalBand::new(3, 4, 0).is_err());
    assert_eq!(
        Weighting::uniform_gaussian_time(),
        gaussian(DEFAULT_GAUSSIAN_SIGMA, DEFAULT_GAUSSIAN_RADIUS)
    );
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let seq = bending(6);
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let lap = Laplacian::new(seq.clone(), &with(gaussian(1.3, 3))).unwrap();
                bits(lap.stiffness().values())
            })
    };
    assert_eq!(run(1), run(2));
}
