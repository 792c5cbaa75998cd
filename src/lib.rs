//! # meshseq
//!
//! A space-time (3D+t) Laplace–Beltrami operator for temporally coherent
//! triangle mesh sequences, built with discrete exterior calculus, and
//! space-time as-rigid-as-possible editing on top of it.
//!
//! The Rust core ([`sequence`], [`connectivity`], [`io`], ...) knows nothing of
//! C; [`ffi`] is the C ABI and the only module with `unsafe` code.
//!
//! Conventions: positions are `f64`, frame-major (vertex `i` of frame `k` is
//! entry `k*V + i`); every `V*K`-sized matrix uses that global index.

#![deny(unsafe_op_in_unsafe_fn)]

// Every module but `ffi` is marked `cbindgen:ignore`: the C header is
// generated from `ffi` alone, so core items never leak into it.

/// cbindgen:ignore
pub mod arap;
/// cbindgen:ignore
pub mod comparison;
/// cbindgen:ignore
pub mod connectivity;
/// cbindgen:ignore
pub mod distortion;
/// cbindgen:ignore
pub mod duals;
/// cbindgen:ignore
pub mod error;
/// cbindgen:ignore
pub mod factor;
pub mod ffi;
/// cbindgen:ignore
pub mod geometry;
/// cbindgen:ignore
pub mod io;
/// cbindgen:ignore
pub mod operator;
/// cbindgen:ignore
pub mod quadrature;
/// cbindgen:ignore
pub mod sequence;
/// cbindgen:ignore
pub mod sparse;
/// cbindgen:ignore
pub mod synthetic;
/// cbindgen:ignore
pub mod weighting;

pub use duals::SpatialDual;
pub use error::{Error, ErrorKind, Result};
pub use operator::{Laplacian, LaplacianOptions};
pub use quadrature::Quadrature;
pub use sequence::{DegeneratePolicy, MeshSequence, SequenceOptions};
pub use weighting::Weighting;
