//! # meshseq
//!
//! A space-time (3D+t) Laplace–Beltrami operator for temporally coherent
//! triangle mesh sequences — triangle mesh animations whose frames share one
//! connectivity — built with discrete exterior calculus, and space-time
//! as-rigid-as-possible (ARAP) editing on top of it.
//!
//! The sequence is a 3D cell complex in 4D space-time with the metric
//! `diag(beta, 1, 1, 1)`: `beta` trades geometry against motion (large `beta`
//! decouples the frames, small `beta` lets the motion dominate). The
//! mathematics is specified in the repository's `SPEC.md`.
//!
//! ## The working set
//!
//! * [`MeshSequence`]: the validated rest sequence (`V` vertices, `F`
//!   triangles, `K >= 2` frames, positions frame-major).
//! * [`Laplacian`]: the operator `W` (stiffness), `M` (mass), `L` and
//!   `Delta_u`, all `VK x VK` ([`LaplacianOptions`]).
//! * [`Factor`]: sparse Cholesky of `alpha M - W + diag(d)`, optionally on a
//!   subset of the unknowns, solving many right-hand sides at once
//!   ([`SystemSpec`], [`FactorOptions`]). [`Laplacian::new_with_progress`]
//!   and [`Factor::new_with_progress`] report their stages and can be
//!   cancelled ([`LaplacianProgress`], [`FactorProgress`]).
//! * [`ArapSession`]: space-time ARAP editing — region of interest, frame
//!   window, [`KeyFrame`]s, [`deform`](ArapSession::deform), `reset`
//!   ([`ArapOptions`]); [`FrameEditor`] edits one frame statically.
//! * [`Spectrum`]: the `k` smallest eigenpairs of `-W phi = lambda M phi`
//!   (shift-invert block Lanczos on the factor, [`SpectrumOptions`]), with
//!   spectral filtering, heat-kernel signatures and projection coefficients.
//! * [`smooth`]: space-time smoothing of the positions, `(M - t W) X' = M X`
//!   ([`SmoothingOptions`], held vertices and frames in [`Held`]).
//! * [`Noise`]: seeded synthetic capture noise (i.i.d. or along normals) for
//!   robustness tests.
//! * [`Error`] with a stable [`ErrorKind`] and a message naming the culprit.
//! * [`io`] reads and writes OBJ frames; [`BarShape`] makes procedural test
//!   sequences; [`geometry`] has the `[f64; 3]` point type.
//!
//! Conventions: positions are `f64`; every `VK`-sized vector or matrix uses
//! the global index `k*V + i` for vertex `i` of frame `k`. Results do not
//! depend on the number of threads (rayon's global pool).
//!
//! ## Example
//!
//! Sequence → Laplacian → factor solve → ARAP edit, on a procedural bar:
//!
//! ```
//! use std::sync::Arc;
//! use meshseq::{
//!     ArapOptions, ArapSession, BarShape, Diagonal, Factor, FactorOptions, KeyFrame,
//!     KeyFrameMethod, Laplacian, LaplacianOptions, SystemSpec,
//! };
//!
//! # fn main() -> Result<(), meshseq::Error> {
//! // A bar of 8 x 6 rings (50 vertices) bending over 5 frames.
//! let bar = BarShape { n_around: 8, n_along: 6, ..BarShape::default() };
//! let seq = Arc::new(bar.bending_sequence(5, 0.5)?);
//! let (v, k) = (seq.n_vertices(), seq.n_frames());
//!
//! // The 3D+t operator at beta = 1: W and M are (V K) x (V K).
//! let lap = Laplacian::new(seq.clone(), &LaplacianOptions { beta: 1.0, ..Default::default() })?;
//! assert_eq!(lap.n(), v * k);
//!
//! // Implicit smoothing step (M - 0.01 W) x = M b for one column b.
//! let spec = SystemSpec {
//!     stiffness: lap.stiffness(),
//!     mass: lap.mass(),
//!     alpha: 100.0, // (alpha M - W) / alpha = M - W / alpha
//!     diagonal: Diagonal::None,
//!     free: None,
//!     n_vertices: Some(v),
//! };
//! let factor = Factor::new(&spec, &FactorOptions::default())?;
//! let b: Vec<f64> = lap.mass().iter().map(|m| 100.0 * m).collect();
//! let x = factor.solve(&b, 1)?;
//! // Constants are in the kernel of W: the solution of (alpha M - W) x = alpha M 1 is 1.
//! assert!(x.iter().all(|xi| (xi - 1.0).abs() < 1e-9));
//!
//! // Space-time ARAP: push the top ring of frame 2 sideways by 0.05.
//! let mut session = ArapSession::new(seq.clone(), ArapOptions::default())?;
//! let frame = seq.frame(2);
//! let top = (v - 1) as u32; // the top cap's centre vertex
//! let target = [frame[top as usize][0] + 0.05, frame[top as usize][1], frame[top as usize][2]];
//! session.add_key_frame(KeyFrame::Handles {
//!     frame: 2,
//!     handles: vec![(top, target), (0, frame[0])],
//!     method: KeyFrameMethod::Arap,
//! })?;
//! let stats = session.deform(None)?;
//! let moved = session.frame(2)[top as usize];
//! assert!((moved[0] - target[0]).abs() < 1e-3, "the handle reaches its target");
//! assert!(stats.objective.windows(2).all(|w| w[1] <= w[0] * (1.0 + 1e-12)));
//! # Ok(())
//! # }
//! ```
//!
//! The C ABI over this library is the separate crate `meshseq-capi`
//! (`capi/` in the repository; header `include/meshseq.h`).

#![deny(unsafe_code)]
#![warn(missing_docs)]

mod arap;
mod connectivity;
mod duals;
mod error;
mod factor;
pub mod geometry;
pub mod io;
mod noise;
mod operator;
mod quadrature;
mod sequence;
mod smoothing;
mod sparse;
mod spectrum;
mod synthetic;
#[cfg(test)]
mod test_data;
mod weighting;

pub use arap::{
    ArapOptions, ArapSession, ArapStats, ArapWeights, DEFAULT_ANDERSON_HISTORY,
    DEFAULT_KAPPA_SCALE, DEFAULT_MAX_ITERATIONS, DEFAULT_OBJECTIVE_TOLERANCE,
    DEFAULT_RELATIVE_TOLERANCE, DEFAULT_SR_ALPHA, FrameEditOptions, FrameEditor, KeyFrame,
    KeyFrameMethod, MAX_ANDERSON_HISTORY, Progress, SetupProgress, SetupStage, StopReason,
    TimeMode,
};
pub use connectivity::{Connectivity, NO_TRIANGLE};
pub use duals::{DualMeasures, QuadratureStats, SpatialDual};
pub use error::{Error, ErrorKind, Result};
pub use factor::{
    Diagonal, Factor, FactorOptions, FactorProgress, FactorStage, Ordering, SystemSpec,
    prepare_dense_kernel_scratch,
};
pub use noise::{Noise, NoiseModel, NoiseRng, vertex_normals};
pub use operator::{
    Laplacian, LaplacianOptions, LaplacianProgress, LaplacianStage, space_time_pattern,
};
pub use quadrature::Quadrature;
pub use sequence::{Degeneracies, DegeneratePolicy, MeshSequence, SequenceOptions};
pub use smoothing::{
    Held, Restoration, Smoothed, SmoothingOptions, SmoothingProgress, SmoothingStage,
    SmoothingStep, frame_area, frame_volume, smooth, smooth_with_progress,
};
pub use sparse::{CsrMatrix, SparsityPattern};
pub use spectrum::{
    DEFAULT_BLOCK_SIZE, DEFAULT_MAX_RESTARTS, DEFAULT_SHIFT_SCALE, DEFAULT_SPECTRUM_TOLERANCE,
    Spectrum, SpectrumOptions, SpectrumProgress, SpectrumReport,
};
pub use synthetic::{BarShape, BarTessellation};
pub use weighting::{DEFAULT_GAUSSIAN_RADIUS, DEFAULT_GAUSSIAN_SIGMA, TemporalBand, Weighting};

/// Internal kernels timed by the benchmarks in `benches/` (feature
/// `bench-internals`, off by default; not part of the API).
#[cfg(feature = "bench-internals")]
#[doc(hidden)]
pub mod bench_internals {
    pub use crate::arap::cotangent_weights;
    pub use crate::arap::rotation::{Mat, best_rotation, identity, svd_rotation};
}
