//! The C ABI of meshseq: `libmeshseq.so` / `libmeshseq.a` and the header
//! `include/meshseq.h`, generated from this crate by cbindgen.
//!
//! This crate is for C callers only: its library is built as a `cdylib` and
//! a `staticlib`, so it has no Rust API (Rust code uses the `meshseq` crate
//! itself). It is the one place with raw pointers: they become slices and
//! references in [`raw`] and [`boundary`], under the contract each entry point
//! documents. Every entry point runs through the panic boundary in
//! [`boundary`]: errors become `meshseq_status` codes with a thread-local
//! detail message ([`error`], [`last_error`]), panics become
//! `MESHSEQ_ERR_INTERNAL` and poison the handle involved.
//!
//! One file per handle: [`sequence`], [`laplacian`], [`factor`], [`arap`]
//! (with [`key_frame`]'s options), and [`smoothing`] (a new sequence); [`status`] holds the codes and [`threads`]
//! the thread pool.
#![allow(non_camel_case_types)]

pub mod arap;
mod boundary;
mod error;
pub mod factor;
pub mod key_frame;
pub mod laplacian;
mod last_error;
mod raw;
pub mod sequence;
pub mod smoothing;
pub mod spectrum;
pub mod status;
mod threads;
mod user_data;
mod versioned;

#[cfg(test)]
mod tests;

use std::ffi::c_char;

use boundary::call;
#[cfg(test)]
pub(crate) use boundary::inject_panic;
use status::meshseq_status;

/// Major version of this header (`MAJOR.MINOR.PATCH`).
pub const MESHSEQ_VERSION_MAJOR: u32 = 0;
/// Minor version of this header; while MAJOR is 0, a new MINOR may break the ABI.
pub const MESHSEQ_VERSION_MINOR: u32 = 1;
/// Patch version of this header.
pub const MESHSEQ_VERSION_PATCH: u32 = 0;
/// meshseq_set_num_threads() accepts at most this many threads per core.
pub const MESHSEQ_MAX_THREADS_PER_CORE: usize = 4;
/// ABI version of this header: compare with meshseq_abi_version() at start-up.
/// It is also the shared library's SONAME suffix (libmeshseq.so.N).
pub const MESHSEQ_ABI_VERSION: u32 = 1;

/// The library's version as a static NUL-terminated string "MAJOR.MINOR.PATCH".
/// Never NULL; valid for the life of the process.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

/// The library's ABI version (MESHSEQ_ABI_VERSION of the header it was built with).
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_abi_version() -> u32 {
    MESHSEQ_ABI_VERSION
}

/// A static NUL-terminated description of `status` ("unknown status code"
/// for a value that is not a status). Never NULL.
///
/// @param status Any value, a meshseq_status or not.
/// @return The description: static storage, valid for the life of the process, never to be freed.
///         This call cannot fail and does not change the last error message.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_status_str(status: meshseq_status) -> *const c_char {
    status::describe(status).as_ptr().cast()
}

/// The detail message of the calling thread's last failed call (which face,
/// which frame, which argument), or "" if none failed yet. Never NULL.
///
/// @return A NUL-terminated string owned by the library (thread-local, never to be freed), valid
///         until the next failing call on this thread. This call cannot fail.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_last_error_message() -> *const c_char {
    last_error::as_ptr()
}

/// Copies the calling thread's last error message into `buf`. A size query is
/// `meshseq_last_error_copy(NULL, 0, &needed)`. This call does not change the last error message.
///
/// @param buf    Out: `len` chars; receives the NUL-terminated message, written only on MESHSEQ_OK.
///               May be NULL when `len` is 0.
/// @param len    Capacity of `buf` in chars, NUL included.
/// @param needed Out (may be NULL): the size the message needs in chars, NUL included. Written
///               whatever the status (so that a size query works).
/// @return MESHSEQ_OK; MESHSEQ_ERR_BUFFER_TOO_SMALL (`len` < the size needed; `buf` untouched);
///         MESHSEQ_ERR_NULL_ARGUMENT (`buf` NULL with a `len` large enough; `buf` untouched).
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_last_error_copy(
    buf: *mut c_char,
    len: usize,
    needed: *mut usize,
) -> meshseq_status {
    let message = last_error::with(|m| m.as_bytes_with_nul().to_vec());
    raw::write_optional(needed, message.len());
    if len < message.len() {
        return status::MESHSEQ_ERR_BUFFER_TOO_SMALL;
    }
    let bytes: Vec<c_char> = message.iter().map(|&b| b as c_char).collect();
    match raw::copy_out(&bytes, buf, len, "buf") {
        Ok(()) => status::MESHSEQ_OK,
        Err(_) => status::MESHSEQ_ERR_NULL_ARGUMENT,
    }
}

/// Sets the number of threads used by parallel work (assembly, factorisation,
/// ARAP); 0 means one per core. Results never depend on it. Thread-safe;
/// calls already running keep their pool.
///
/// @param n Number of worker threads, 0 for one per core; at most MESHSEQ_MAX_THREADS_PER_CORE
///          times the number of cores (the available parallelism).
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (n above the cap, which the message gives;
///         the previous pool stays in use) or MESHSEQ_ERR_INTERNAL (the threads could not be
///         started; the previous pool stays in use).
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_set_num_threads(n: usize) -> meshseq_status {
    call("meshseq_set_num_threads", || threads::set_num_threads(n))
}

/// The number of threads parallel work uses now.
///
/// @param out Out: the thread count. Must not be NULL.
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_get_num_threads(out: *mut usize) -> meshseq_status {
    call("meshseq_get_num_threads", || {
        raw::write(out, threads::num_threads(), "out")
    })
}

#[cfg(test)]
mod version_tests {
    #[test]
    fn header_version_matches_the_crate() {
        let v = format!(
            "{}.{}.{}",
            crate::MESHSEQ_VERSION_MAJOR,
            crate::MESHSEQ_VERSION_MINOR,
            crate::MESHSEQ_VERSION_PATCH
        );
        assert_eq!(v, env!("CARGO_PKG_VERSION"));
    }
}
