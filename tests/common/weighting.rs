//! Shared helpers of the weighting tests: a bar with graded cells and the
//! options of each weighting.
#![allow(dead_code)]

use std::sync::Arc;

use meshseq::{BarShape, BarTessellation};
use meshseq::{LaplacianOptions, MeshSequence, Weighting};

/// A small bar whose cells are graded 5:1 along and 3:1 around.
pub fn graded_bar() -> BarShape {
    BarShape {
        n_around: 6,
        n_along: 5,
        tessellation: BarTessellation::Graded {
            along: 5.0,
            around: 3.0,
        },
        ..BarShape::default()
    }
}

/// The graded bar bending over `k` frames.
pub fn bending(k: usize) -> Arc<MeshSequence> {
    Arc::new(graded_bar().bending_sequence(k, 1.2).unwrap())
}

/// The Gaussian temporal weighting with `sigma` (frames) and `radius`.
pub fn gaussian(sigma: f64, radius: usize) -> Weighting {
    Weighting::UniformGaussianTime { sigma, radius }
}

/// Default operator options with `weighting`.
pub fn with(weighting: Weighting) -> LaplacianOptions {
    LaplacianOptions {
        weighting,
        ..LaplacianOptions::default()
    }
}
