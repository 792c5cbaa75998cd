//! The C ABI's tests, calling the entry points as C would (raw pointers,
//! status codes, the last error message). The C and C++ side of the same
//! contract is the CMake suite in `cpp_tests/` (run by `tests/cpp_suite.rs`).

mod arap;
mod boundary;
mod busy;
mod concurrency;
mod faults;
mod hostile;
mod messages;
mod oom;
mod operator;
mod progress;
mod smoothing;
mod spectrum;
mod struct_size;
mod support;
mod weighting;
