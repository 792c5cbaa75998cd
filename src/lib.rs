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

pub mod arap;
pub mod connectivity;
pub mod duals;
pub mod error;
pub mod factor;
pub mod ffi;
pub mod geometry;
pub mod io;
pub mod operator;
pub mod quadrature;
pub mod sequence;
pub mod sparse;
pub mod synthetic;

pub use duals::SpatialDual;
pub use error::{Error, ErrorKind, Result};
pub use operator::{Laplacian, LaplacianOptions};
pub use quadrature::Quadrature;
pub use sequence::{DegeneratePolicy, MeshSequence, SequenceOptions};
