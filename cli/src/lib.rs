//! The experiments of the `meshseq` command-line tool, as a library so that
//! the tool's tests can check what it prints against them. They are not part
//! of the `meshseq` library: see [`experiments`].

pub mod experiments;
