//! The paper's Fig. 4 claim on the unevenly tessellated bending bar: the DEC
//! weights distort edge lengths less than the uniform schemes, and the
//! comparison does not depend on the thread count.

use std::sync::Arc;

use meshseq::Weighting;
use meshseq::{BarShape, BarTessellation};
use meshseq_cli::experiments::weighting_comparison::WeightingComparison;

fn gaussian(sigma: f64, radius: usize) -> Weighting {
    Weighting::UniformGaussianTime { sigma, radius }
}

/// The three distortions of Fig. 4 (dec, uniform, Gaussian) on `cmp`'s bar.
fn fig4(cmp: &WeightingComparison) -> [f64; 3] {
    let seq = Arc::new(cmp.sequence().unwrap());
    let diag = seq.bounding_box_diagonal();
    WeightingComparison::weightings().map(|w| {
        let r = cmp.run(&seq, w).unwrap();
        assert!(r.stats.converged, "{w:?} did not converge");
        // The rigid key-frame edit is met.
        assert!(
            r.stats.constraint_residual <= 1e-4 * diag,
            "{w:?}: residual {:e}",
            r.stats.constraint_residual
        );
        r.distortion
    })
}

#[test]
fn fig4_dec_distorts_edges_less_than_the_uniform_schemes() {
    let graded = WeightingComparison::default();
    let [dec, uniform, gauss] = fig4(&graded);
    eprintln!(
        "graded bar: distortion dec {dec:.6}, uniform {uniform:.6}, gaussian time {gauss:.6}"
    );
    assert!(dec < uniform, "dec {dec} vs uniform {uniform}");
    assert!(dec < gauss, "dec {dec} vs gaussian {gauss}");
    // The same edit of an evenly tessellated bar: the uneven cells raise the
    // uniform schemes' distortion (paper: artifacts where the tessellation is
    // non-uniform); DEC stays below both on both bars.
    let even = WeightingComparison {
        shape: BarShape {
            tessellation: BarTessellation::Uniform,
            ..graded.shape
        },
        ..graded
    };
    let [dec_even, uniform_even, gauss_even] = fig4(&even);
    eprintln!(
        "even bar: distortion dec {dec_even:.6}, uniform {uniform_even:.6}, gaussian time {gauss_even:.6}"
    );
    assert!(uniform > uniform_even, "{uniform} vs {uniform_even}");
    assert!(gauss > gauss_even, "{gauss} vs {gauss_even}");
    assert!(dec_even < uniform_even && dec_even < gauss_even);
}

#[test]
fn fig4_holds_for_several_sigmas() {
    // The paper tried several sigma for the Gaussian scheme; DEC stays below
    // each of them here, although a narrower Gaussian (weaker temporal
    // coupling) distorts much less than a wide one.
    let cmp = WeightingComparison::default();
    let seq = Arc::new(cmp.sequence().unwrap());
    let dec = cmp.run(&seq, Weighting::Dec).unwrap().distortion;
    let mut previous = 0.0;
    for (sigma, radius) in [(0.5, 1), (1.0, 2), (2.0, 4)] {
        let g = cmp.run(&seq, gaussian(sigma, radius)).unwrap().distortion;
        eprintln!("sigma {sigma}, radius {radius}: distortion {g:.6} (dec {dec:.6})");
        assert!(dec < g, "sigma {sigma}: dec {dec} vs {g}");
        assert!(g > previous, "sigma {sigma}: {g} after {previous}");
        previous = g;
    }
}

#[test]
fn the_comparison_does_not_depend_on_the_thread_count() {
    let cmp = WeightingComparison {
        shape: BarShape {
            n_around: 6,
            n_along: 5,
            ..WeightingComparison::default().shape
        },
        n_frames: 6,
        key_frame: 3,
        ..WeightingComparison::default()
    };
    let seq = Arc::new(cmp.sequence().unwrap());
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                WeightingComparison::weightings().map(|w| {
                    let r = cmp.run(&seq, w).unwrap();
                    let bits: Vec<u64> =
                        r.positions.iter().flatten().map(|x| x.to_bits()).collect();
                    (bits, r.distortion.to_bits())
                })
            })
    };
    assert_eq!(run(1), run(2));
}
