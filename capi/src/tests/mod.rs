//! The C ABI's tests, calling the entry points as C would (raw pointers,
//! status codes, the last error message). The C and C++ side of the same
//! contract is the CMake suite in `cpp_tests/` (run by `tests/cpp_suite.rs`).

mod arap;
mod boundary;
mod concurrency;
mod faults;
mod oom;
mod operator;
mod smoothing;
mod struct_size;
mod support;
mod weighting;
