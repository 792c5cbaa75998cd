//! The C ABI (see `include/meshseq.h`, generated from this module by cbindgen).
//!
//! This module is the only place with `unsafe` code and raw pointers. Every
//! entry point runs through the panic boundary in [`boundary`]: errors become
//! `meshseq_status` codes with a thread-local detail message, panics become
//! `MESHSEQ_ERR_INTERNAL` and poison the handle involved.
#![allow(non_camel_case_types)]

pub mod arap;
mod boundary;
pub mod factor;
pub mod key_frame;
pub mod laplacian;
mod last_error;
mod raw;
pub mod sequence;
pub mod status;
mod threads;

use std::ffi::c_char;

use boundary::call;
pub use boundary::inject_panic;
use status::meshseq_status;

/// Major version of this header (`MAJOR.MINOR.PATCH`).
pub const MESHSEQ_VERSION_MAJOR: u32 = 0;
/// Minor version of this header; while MAJOR is 0, a new MINOR may break the ABI.
pub const MESHSEQ_VERSION_MINOR: u32 = 1;
/// Patch version of this header.
pub const MESHSEQ_VERSION_PATCH: u32 = 0;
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
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_status_str(status: meshseq_status) -> *const c_char {
    status::describe(status).as_ptr().cast()
}

/// The detail message of the calling thread's last failed call (which face,
/// which frame, which argument), or "" if none failed yet. Never NULL; valid
/// until the next failing call on this thread.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_last_error_message() -> *const c_char {
    last_error::as_ptr()
}

/// Copies the calling thread's last error message into `buf`.
///
/// @param buf    Out: `len` chars; receives the NUL-terminated message. May be NULL when `len` is 0.
/// @param len    Capacity of `buf` in chars.
/// @param needed Out (may be NULL): the size the message needs, NUL included.
/// @return MESHSEQ_OK, or MESHSEQ_ERR_BUFFER_TOO_SMALL (then `buf` is untouched; `needed` is set).
///         This call does not change the last error message.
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
/// @return MESHSEQ_OK or MESHSEQ_ERR_INTERNAL (the threads could not be started).
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_set_num_threads(n: usize) -> meshseq_status {
    call("meshseq_set_num_threads", || threads::set_num_threads(n))
}

/// The number of threads parallel work uses now.
///
/// @param out Out: the thread count. Must not be NULL.
/// @return MESHSEQ_OK or MESHSEQ_ERR_NULL_ARGUMENT.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_get_num_threads(out: *mut usize) -> meshseq_status {
    call("meshseq_get_num_threads", || {
        raw::write(out, threads::num_threads(), "out")
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn header_version_matches_the_crate() {
        let v = format!(
            "{}.{}.{}",
            super::MESHSEQ_VERSION_MAJOR,
            super::MESHSEQ_VERSION_MINOR,
            super::MESHSEQ_VERSION_PATCH
        );
        assert_eq!(v, env!("CARGO_PKG_VERSION"));
    }
}
