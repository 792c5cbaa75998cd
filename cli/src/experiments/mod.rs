//! Experiments behind the tool's comparison commands, kept out of the
//! library: the weighting comparison of the paper's Fig. 4
//! ([`weighting_comparison`]) and the edge-length distortion it reports
//! ([`distortion`]).

pub mod distortion;
pub mod weighting_comparison;
