//! Experiments behind the tool's comparison commands, kept out of the
//! library: the weighting comparison of the paper's Fig. 4
//! ([`weighting_comparison`]) and the edge-length distortion it reports
//! ([`distortion`]), and the smoothing quality benchmark
//! ([`smoothing_quality`]).

pub mod distortion;
pub mod smoothing_quality;
pub mod weighting_comparison;
